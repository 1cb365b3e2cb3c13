"""Shared CLI pieces: state, consoles, spec loading, output helpers.

Imported by every command module, so it stays light: no numpy, no
matplotlib, no pydantic at import time.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ambdesign.display import display, fmt, margin_text  # noqa: F401 - re-exported to the commands

if TYPE_CHECKING:
    from rich.console import Console

    from ambdesign.model import Design


import typer

#: options every command shares (one definition, the same help everywhere)
SPEC_ARG = typer.Argument(None, help="Spec file (default: the bundled fan).", show_default=False)
JSON_OPT = typer.Option(None, "--json", metavar="FILE", help="Write results as JSON ('-' = stdout).")
FORCE_OPT = typer.Option(False, "--force", help="Overwrite existing output files.")


@dataclass
class State:
    """Global options (set by the app callback)."""

    debug: bool = False
    quiet: bool = False
    allow_data_outside: bool = False


STATE = State()

_console: Console | None = None
_err_console: Console | None = None


def console() -> Console:
    """Console for results (stdout)."""
    global _console
    if _console is None:
        import shutil

        from rich.console import Console

        # Wide enough for the gate table when piped (CI logs), the terminal's width otherwise.
        width = None if sys.stdout.isatty() else max(shutil.get_terminal_size((120, 24)).columns, 120)
        _console = Console(highlight=False, soft_wrap=False, width=width, emoji=False)
    return _console


def err_console() -> Console:
    """Console for messages and errors (stderr)."""
    global _err_console
    if _err_console is None:
        from rich.console import Console

        _err_console = Console(stderr=True, highlight=False, emoji=False)
    return _err_console


def default_spec_path() -> Path:
    """The bundled fan spec (:func:`ambdesign.spec.bundled_spec_path`)."""
    from ambdesign.spec import bundled_spec_path

    return bundled_spec_path()


def load_design(spec: Path | None, *, frf: Path | None = None) -> Design:
    """Load a spec (the bundled fan when ``spec`` is None); ``frf`` overrides measured.frf.

    Data files the spec names must lie inside its folder unless ``--allow-data-outside``;
    a file named on the command line (``--frf``) is the user's choice, but must be a
    regular file.
    """
    from ambdesign.spec import load_spec

    path = spec if spec is not None else default_spec_path()
    design = load_spec(path, allow_data_outside=STATE.allow_data_outside)
    if frf is not None:
        import dataclasses

        check_input_file(frf, option="--frf")
        design = dataclasses.replace(
            design, measured=dataclasses.replace(design.measured, frf=str(frf.resolve()))
        )
    return design


def check_input_file(path: Path, *, option: str) -> None:
    """A data file named on the command line: an existing regular file (exit 2 otherwise)."""
    import os
    import stat

    from ambdesign.errors import SpecError
    from ambdesign.io import _kind_of, excerpt

    try:
        st = os.stat(path)
    except (OSError, ValueError):
        raise SpecError(
            f"{option}: expected an existing CSV file, instead received {excerpt(str(path))}"
        ) from None
    if not stat.S_ISREG(st.st_mode):
        raise SpecError(
            f"{option}: expected a regular CSV file, instead received {excerpt(str(path))}, "
            f"{_kind_of(st.st_mode)}"
        )


def spec_label(spec: Path | None) -> str:
    """How a spec is named in output (``fan.yaml (bundled)`` for the default)."""
    return str(spec) if spec is not None else "fan.yaml (bundled)"


def warn(message: str) -> None:
    """Print a yellow warning line on stderr."""
    from rich.markup import escape

    err_console().print(f"[yellow]warning:[/yellow] {escape(message)}", markup=True, highlight=False)


def info(message: str) -> None:
    """Print an informational line on stderr unless --quiet."""
    if not STATE.quiet:
        err_console().print(message, markup=False, highlight=False)


def stdout_is_tty() -> bool:
    """Whether stdout is a terminal (progress bars only then)."""
    return sys.stdout.isatty()


def gate_mark(passed: bool, severity: str) -> str:
    """``pass`` / ``FAIL`` / ``warn`` in rich markup."""
    if passed:
        return "[green]pass[/green]"
    return "[bold red]FAIL[/bold red]" if severity == "error" else "[yellow]warn[/yellow]"


def print_gates(gates: Any, *, title: str = "gates", titles: bool = False, explain: str = "all") -> None:
    """Print gates as the one gate table of every command, then their explanations.

    Parameters
    ----------
    gates : sequence of ambdesign.gates.Gate
    title : str
        Table title.
    titles : bool
        Add the gates' titles as a last column (``check``).
    explain : {"all", "failed", "none"}
        Which gates' one-sentence explanations (and relaxation reasons) follow the table.
    """
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=title, title_justify="left")
    t.add_column("result", no_wrap=True)
    t.add_column("gate", no_wrap=True)
    for col in ("value", "limit", "margin"):
        t.add_column(col, justify="right", no_wrap=True)
    if titles:
        t.add_column("what it checks", overflow="fold", ratio=1, min_width=20)
    for g in gates:
        sense = ">=" if g.sense == "min" else "<="
        cells = [
            gate_mark(g.passed, g.severity),
            escape(g.id),
            display(g.value, g.unit),
            f"{sense} {display(g.limit, g.unit)}",
            margin_text(g.margin, limit=g.limit, unit=g.unit),
        ]
        if titles:
            cells.append(f"[dim]{escape(g.title)}[/dim]")
        t.add_row(*cells)
    con = console()
    con.print(t)
    for g in gates:
        if explain == "none" or (explain == "failed" and g.passed):
            continue
        style = "dim" if g.passed else ("red" if g.severity == "error" else "yellow")
        con.print(f"[{style}]{escape(g.id)}[/{style}]: {escape(g.explanation)}", soft_wrap=True)
        if g.reason:
            con.print(f"  [dim]relaxed: {escape(g.reason)}[/dim]", soft_wrap=True)


def reset_consoles() -> None:
    """Forget the consoles, so the next output goes to the then-current streams (tests)."""
    global _console, _err_console
    _console = _err_console = None


def check_report_folder(output: Path, *, force: bool) -> None:
    """Check a report folder before any work: usable, and its files new unless ``force``."""
    from ambdesign.io import Staging, check_output
    from ambdesign.report.build import REPORT_FILES

    check_output(output, force=force, folder=True)
    if output.is_dir():
        Staging(output, list(REPORT_FILES), force=force).check()


def located(exc: BaseException, file: str | None) -> BaseException:
    """A :class:`~ambdesign.errors.LimitError` as a SpecError pointing at its fields in ``file``."""
    from ambdesign.errors import LimitError, Problem, SpecError

    if not isinstance(exc, LimitError) or file is None:
        return exc
    from ambdesign.spec import locate

    fields = exc.fields or ("",)
    line, col = locate(file, fields[0])
    others = f" (with {', '.join(fields[1:])})" if len(fields) > 1 else ""
    return SpecError(Problem(file, line, col, fields[0], f"{exc}{others}"))
