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


class SpecError(AmbDesignError, ValueError):
    """The spec (or a file it names) is invalid; carries every problem found."""

    def __init__(self, problems: list[Problem] | Problem | str) -> None:
        if isinstance(problems, str):
            problems = [Problem("<spec>", None, None, "", problems)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems: tuple[Problem, ...] = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class DataError(AmbDesignError, ValueError):
    """A data file (CSV of measurements) is unreadable or inconsistent."""


class DesignError(AmbDesignError, RuntimeError):
    """A calculation cannot be carried out for this design (e.g. no stabilising controller)."""

    exit_code = 1


class OutputExistsError(AmbDesignError, FileExistsError):
    """Refusing to overwrite a file without ``--force``."""
