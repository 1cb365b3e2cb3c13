"""The exception family of ambdesign.

Every error the user can cause is an :class:`AmbDesignError`; the CLI's one
error boundary turns them into a short message and an exit code, and
``--debug`` shows the traceback.
"""

from __future__ import annotations

from dataclasses import dataclass


class AmbDesignError(Exception):
    """Base class of every error ambdesign raises on purpose."""

    exit_code: int = 2


@dataclass(frozen=True)
class Problem:
    """One problem found in a spec or a data file.

    Attributes
    ----------
    file : str
        File the problem is in (as the user named it).
    line, column : int or None
        1-based position of the offending node, when known.
    field : str
        Dotted field path, e.g. ``rotor.mass`` or ``passive_bearings[1].radial_stiffness``.
    message : str
        ``expected ..., instead received ...``.
    """

    file: str
    line: int | None
    column: int | None
    field: str
    message: str

    def __str__(self) -> str:
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        field = f" {self.field}" if self.field else ""
        return f"{where}{field}: {self.message}"


#: problems one error reports, one line each (the rest are counted: 100,000 unknown keys of a
#: 1 MB file would otherwise print 20 MB); listed with the other bounds in ambdesign.limits
MAX_PROBLEMS = 100
#: how the line counting the problems past :data:`MAX_PROBLEMS` begins
_MORE = "and "


class SpecError(AmbDesignError, ValueError):
    """The spec (or a file it names) is invalid; carries every problem found."""

    def __init__(self, problems: list[Problem] | Problem | str) -> None:
        if isinstance(problems, str):
            problems = [Problem("<spec>", None, None, "", problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        problems = list(problems)
        # a re-raised error keeps its count line (the last one, past MAX_PROBLEMS) as it is
        counted = len(problems) == MAX_PROBLEMS + 1 and problems[-1].message.startswith(_MORE)
        if len(problems) > MAX_PROBLEMS and not counted:
            rest = len(problems) - MAX_PROBLEMS
            more = f"{_MORE}{rest:,} more problem{'s' if rest != 1 else ''}, not shown"
            problems = [*problems[:MAX_PROBLEMS],
                        Problem(problems[0].file, None, None, "", f"{more} (the first {MAX_PROBLEMS} are)")]
        self.problems: tuple[Problem, ...] = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class DataError(AmbDesignError, ValueError):
    """A data file (CSV of measurements) is unreadable or inconsistent."""


class DesignError(AmbDesignError, RuntimeError):
    """A calculation cannot be carried out for this design (e.g. no stabilising controller)."""

    exit_code = 1


class OutputExistsError(AmbDesignError, FileExistsError):
    """Refusing to overwrite a file without ``--force``."""


class LimitError(AmbDesignError):
    """Input would make a calculation's work exceed a documented limit (exit 2).

    ``fields`` names the spec fields responsible (dotted paths); the CLI
    locates them in the spec file (docs/security.md lists the limits).
    """

    def __init__(self, message: str, *, fields: tuple[str, ...] = ()) -> None:
        self.fields = fields
        super().__init__(message)


class NumericalError(AmbDesignError, ArithmeticError):
    """Overflow, division by zero or an invalid operation while computing a design.

    Raised instead of letting a numpy warning or a floating-point exception
    reach the user: the inputs' magnitudes are within the documented limits
    but their combination is not computable (exit 2; docs/security.md).
    """


class Interrupted(BaseException):
    """Ctrl-C (SIGINT) or SIGTERM arrived: unwinds like an exception so staged outputs are removed.

    Not a KeyboardInterrupt, which typer would turn into a silent exit 130.
    """

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(signum)


def numerical_error(exc: BaseException) -> NumericalError:
    """A :class:`NumericalError` naming the calculation where ``exc`` arose.

    The calculation is the innermost frame of ambdesign's own code in the
    traceback (e.g. ``ambdesign.control.ltr``).
    """
    where = ""
    tb = exc.__traceback__
    while tb is not None:
        name = tb.tb_frame.f_globals.get("__name__", "")
        if isinstance(name, str) and name.startswith("ambdesign.") and not name.startswith("ambdesign.cli"):
            where = name
        tb = tb.tb_next
    text = str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
    at = f" in {where}" if where else ""
    return NumericalError(
        f"expected a design whose numbers stay finite, instead the calculation{at} failed "
        f"({type(exc).__name__}: {text}); check the magnitudes of the spec's values "
        "(limits: docs/security.md)"
    )


#: exceptions that :func:`numerical_error` turns into a message (see :func:`numerical_types`)
NUMERICAL = (ArithmeticError, RuntimeWarning, UserWarning)


def numerical_types() -> tuple[type[BaseException], ...]:
    """:data:`NUMERICAL` plus numpy's LinAlgError once numpy is loaded (it is not imported here)."""
    import sys

    linalg = sys.modules.get("numpy.linalg")
    extra = (linalg.LinAlgError,) if linalg is not None else ()
    return (*NUMERICAL, *extra)


#: what a calculator raises for a design it cannot take: a study records it for that variant (and a
#: batch that raises falls back to each variant alone); numpy's LinAlgError is a ValueError
CALCULATION: tuple[type[Exception], ...] = (AmbDesignError, ValueError, ArithmeticError)
