"""Shared CLI pieces: state, consoles, spec loading, output helpers.

Imported by every command module, so it stays light: no numpy, no
matplotlib, no pydantic at import time.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ambdesign.display import display, fmt, gate_margin, margin_text  # re-exported to the commands

if TYPE_CHECKING:
    from rich.console import Console

    from ambdesign.model import Design


import typer

#: options every command shares (one definition, the same help everywhere)
SPEC_ARG = typer.Argument(None, help="Spec file (default: the bundled fan).", show_default=False)
JSON_OPT = typer.Option(None, "--json", metavar="FILE", help="Write results as JSON ('-' = stdout).")
FORCE_OPT = typer.Option(False, "--force", help="Overwrite existing output files.")
QUIET_OPT = typer.Option(
    False, "--quiet", "-q", help="No progress or info lines on stderr (results and warnings stay)."
)
#: where a study's or a design's chunks run (``study``, ``design``; checked by :func:`backend_where`)
WORKERS_OPT = typer.Option(
    None, "--workers", min=1, metavar="N", help="Start a local Dask cluster of N worker processes."
)
SCHEDULER_OPT = typer.Option(
    None, "--scheduler", metavar="ADDRESS", help="Use a running Dask scheduler (tcp://host:8786)."
)


def backend_where(workers: int | None, scheduler: str | None) -> str:
    """Check ``--workers``/``--scheduler`` before any work (one of them, a well-formed address); in words.

    Raises
    ------
    AmbDesignError
        Both given, or a malformed scheduler address (exit 2).
    """
    from ambdesign.errors import AmbDesignError

    if workers is not None and scheduler is not None:
        raise AmbDesignError("expected one of --workers or --scheduler, instead received both")
    if scheduler is not None:
        from ambdesign.study.backends import scheduler_address

        scheduler_address(scheduler)
        return f"Dask scheduler {scheduler}"
    if workers is not None:
        return f"{workers} local Dask worker{'s' if workers != 1 else ''}"
    return "in-process"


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

        # The terminal's width; when piped, COLUMNS if set (CI logs, `COLUMNS=80 ambdesign check | less`),
        # else 120 (get_terminal_size falls back to it when stdout is no terminal).
        width = None if sys.stdout.isatty() else shutil.get_terminal_size((120, 24)).columns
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
    from ambdesign.io import printable

    return printable(str(spec)) if spec is not None else "fan.yaml (bundled)"


def warn(message: str) -> None:
    """Print a yellow warning line on stderr."""
    from rich.markup import escape

    from ambdesign.io import printable

    err_console().print(
        f"[yellow]warning:[/yellow] {escape(printable(message))}", markup=True, highlight=False
    )


def info(message: str) -> None:
    """Print an informational line on stderr unless --quiet."""
    if not STATE.quiet:
        from ambdesign.io import printable

        err_console().print(printable(message), markup=False, highlight=False)


def stdout_is_tty() -> bool:
    """Whether stdout is a terminal (progress bars only then)."""
    return sys.stdout.isatty()


def show_progress() -> bool:
    """Whether to draw progress: stderr is a terminal and not --quiet."""
    return not STATE.quiet and err_console().is_terminal


@contextlib.contextmanager
def progress(description: str, total: int | None = None) -> Iterator[Callable[..., None]]:
    """A transient rich progress line on stderr (terminal only, not --quiet).

    Yields ``step(label=None, advance=1)``: ``label`` replaces the description,
    ``advance`` moves a bar of ``total`` steps (``total`` None: a spinner with
    the elapsed time). A no-op when progress is not shown.
    """
    if not show_progress():
        yield lambda label=None, advance=1: None
        return
    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    columns: list[Any] = [SpinnerColumn(), TextColumn("{task.description}")]
    if total is not None:
        columns += [BarColumn(), TextColumn("{task.completed}/{task.total}")]
    columns.append(TimeElapsedColumn())
    with Progress(*columns, console=err_console(), transient=True) as bar:
        task = bar.add_task(description, total=total)

        def step(label: str | None = None, advance: int = 1) -> None:
            if label is not None:
                bar.update(task, description=f"{description}: {label}")
            if total is not None and advance:
                bar.advance(task, advance)

        yield step


class PipeSafe:
    """A text stream around stdout for which a closed reader (``check | head``) is not an error.

    The first write or flush that meets a broken pipe points the file
    descriptor at the null device and drops the rest of the output, so the
    command finishes and exits with its own code and Python's flush at exit
    stays quiet.
    """

    def __init__(self, stream: Any) -> None:
        self._stream = stream
        self.closed_reader = False

    def _drop(self) -> None:
        import os

        self.closed_reader = True
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, self._stream.fileno())
            os.close(devnull)
        except (OSError, ValueError, AttributeError):  # no file descriptor (captured stream)
            pass

    def write(self, text: str) -> int:
        if self.closed_reader:
            return len(text)
        try:
            return int(self._stream.write(text))
        except BrokenPipeError:
            self._drop()
            return len(text)

    def flush(self) -> None:
        if self.closed_reader:
            return
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._drop()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def with_quiet(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` with a ``-q/--quiet`` option (every command has one; the same as ``ambdesign -q``)."""
    import functools
    import inspect

    sig = inspect.signature(fn)
    if "quiet" in sig.parameters:
        return fn

    @functools.wraps(fn)
    def wrapper(*args: Any, quiet: bool = False, **kwargs: Any) -> Any:
        if quiet:
            STATE.quiet = True
        return fn(*args, **kwargs)

    param = inspect.Parameter("quiet", inspect.Parameter.KEYWORD_ONLY, default=QUIET_OPT, annotation=bool)
    wrapper.__signature__ = sig.replace(parameters=[*sig.parameters.values(), param])  # type: ignore[attr-defined]
    wrapper.__annotations__ = {**getattr(fn, "__annotations__", {}), "quiet": bool}
    return wrapper


def gate_mark(passed: bool, severity: str, *, ran: bool = True) -> str:
    """``pass`` / ``FAIL`` / ``warn`` / ``n/a`` (not run) in rich markup."""
    if not ran:
        return "[dim]n/a[/dim]"
    if passed:
        return "[green]pass[/green]"
    return "[bold red]FAIL[/bold red]" if severity == "error" else "[yellow]warn[/yellow]"


def value_cell(g: Any) -> str:
    """The value of a gate as shown: the number and unit, ``unbounded``, ``-`` (none exists), ``not run``."""
    if getattr(g, "not_run", None) is not None:
        return "not run"
    if g.value is None:
        return "unbounded" if g.missing == "unbounded" else "-"
    return display(g.value, g.unit)


def limit_cell(g: Any) -> str:
    """``>= 2.000``, ``<= 250.0 um``; empty for a gate that did not run without a limit in the spec."""
    if g.limit is None:
        return ""
    return f"{'>=' if g.sense == 'min' else '<='} {display(g.limit, g.unit)}"


def _gate_cells(g: Any) -> tuple[str, str, str, str, str]:
    """result, gate id, value, limit, margin of one gate (plain text but the result's markup)."""
    from rich.markup import escape

    ran = getattr(g, "not_run", None) is None
    margin = gate_margin(g) if ran else ""
    return (
        gate_mark(g.passed, g.severity, ran=ran),
        escape(g.id),
        escape(value_cell(g)),
        escape(limit_cell(g)),
        escape(margin),
    )


def _bare(x: float | None, unit: str) -> str:
    """A number in the display unit, without the unit (the compact table's unit column has it)."""
    from ambdesign.display import display_unit

    if x is None:
        return "-"
    return fmt(x * display_unit(unit)[1])


def _compact_cells(g: Any) -> tuple[str, str, str, str, str, str]:
    """result, gate id, value, limit, unit, margin: the units in their own column (80 columns)."""
    from rich.markup import escape

    from ambdesign.display import display_unit

    ran = getattr(g, "not_run", None) is None
    value = _bare(g.value, g.unit) if ran and g.value is not None else value_cell(g)
    sense = ">=" if g.sense == "min" else "<="
    limit = "" if g.limit is None else f"{sense} {_bare(g.limit, g.unit)}"
    if not ran:
        margin = ""
    elif g.margin is not None:
        margin = margin_text(g.margin)
    elif g.difference is not None:
        margin = ("+" if g.difference >= 0 else "-") + _bare(abs(g.difference), g.unit)
    else:
        margin = "-"
    return (
        gate_mark(g.passed, g.severity, ran=ran),
        escape(g.id),
        escape(value),
        escape(limit),
        escape(display_unit(g.unit)[0]),
        escape(margin),
    )


def gate_table(gates: Any, *, title: str, titles: bool, width: int) -> Any:
    """The gate table laid out for ``width`` columns; never cuts a gate id or a number.

    Three layouts, the first that fits: the boxed table (with the gates' titles
    as a last, folding column when ``titles``); a borderless table of the
    numbers, one line per gate, the units in their own column (the titles
    left out: ``check`` at 80 columns); one block of lines per gate
    (stacked), titles included.
    """
    from rich import box
    from rich.console import Group
    from rich.markup import escape
    from rich.table import Table
    from rich.text import Text

    rows = [_gate_cells(g) for g in gates]
    heads = ("result", "gate", "value", "limit", "margin")

    def longest(cells: Sequence[tuple[str, ...]], names: tuple[str, ...], i: int) -> int:
        return max([len(names[i])] + [Text.from_markup(r[i]).cell_len for r in cells])

    widths = [longest(rows, heads, i) for i in range(5)]
    # boxed: 5 (or 6) columns, each padded by 1 on both sides, plus the borders
    boxed = sum(widths) + 3 * 5 + 1
    if titles and boxed + 20 + 3 > width:
        titles = False  # the titles' column would be squeezed under 20 characters: leave it out
    if boxed <= width:
        t = Table(title=title, title_justify="left")
        t.add_column("result", no_wrap=True)
        t.add_column("gate", no_wrap=True)
        for col in ("value", "limit", "margin"):
            t.add_column(col, justify="right", no_wrap=True)
        if titles:
            t.add_column("what it checks", overflow="fold", ratio=1, min_width=20)
        for g, r in zip(gates, rows, strict=True):
            t.add_row(*r, *([f"[dim]{escape(g.title)}[/dim]"] if titles else []))
        return t
    cells = [_compact_cells(g) for g in gates]
    cheads = ("result", "gate", "value", "limit", "unit", "margin")
    compact = sum(longest(cells, cheads, i) for i in range(6)) + 5 * 2
    if compact <= width:
        t = Table(
            title=title, title_justify="left", box=box.SIMPLE_HEAD, show_edge=False,
            pad_edge=False, padding=(0, 1), collapse_padding=True,
        )
        t.add_column("result", no_wrap=True)
        t.add_column("gate", no_wrap=True)
        for col in ("value", "limit"):
            t.add_column(col, justify="right", no_wrap=True)
        t.add_column("unit", no_wrap=True)
        t.add_column("margin", justify="right", no_wrap=True)
        for c in cells:
            t.add_row(*c)
        return t
    parts: list[Any] = [Text.from_markup(title)]
    for g, r in zip(gates, rows, strict=True):
        parts.append(Text.from_markup(f"{r[0]}  [bold]{r[1]}[/bold]"))
        for label, cell in (("value", r[2]), ("limit", r[3]), ("margin", r[4])):
            if cell:
                parts.append(Text.from_markup(f"  {label:6} {cell}"))
        if titles:
            parts.append(Text.from_markup(f"  [dim]{escape(g.title)}[/dim]"))
    return Group(*parts)


def print_gates(
    gates: Any, *, title: str = "gates", titles: bool = False, explain: str = "all", relaxations: bool = True
) -> None:
    """Print gates as the one gate table of every command, then their explanations.

    A gate that fails because another fails (``because``) gets no sentence of
    its own: one line per root cause lists them (``because static-stability
    fails: ...``), the cause itself explained once, in its own gate's line.

    Parameters
    ----------
    gates : sequence of ambdesign.gates.Gate
    title : str
        Table title.
    titles : bool
        Add the gates' titles as a last column (``check``) when the terminal
        is wide enough for it (:func:`gate_table`).
    explain : {"all", "failed", "none"}
        Which gates' one-sentence explanations (and relaxation reasons) follow
        the table; ``failed`` includes the gates that did not run.
    relaxations : bool
        Name the relaxed gates among those failing because of another (False: the caller
        lists every relaxation with its reason, as ``check`` does).
    """
    from rich.markup import escape

    con = console()
    con.print(gate_table(gates, title=title, titles=titles, width=con.width))
    if explain == "none":
        return
    quiet_passes = explain == "failed"
    shown = [g for g in gates if not (quiet_passes and g.passed and getattr(g, "not_run", None) is None)]
    dependent: dict[str, list[Any]] = {}
    for g in shown:
        cause = getattr(g, "because", None)
        if cause is not None:
            dependent.setdefault(cause, []).append(g)
    for g in shown:
        if getattr(g, "because", None) is not None:
            continue
        ran = getattr(g, "not_run", None) is None
        style = "dim" if (g.passed or not ran) else ("red" if g.severity == "error" else "yellow")
        con.print(f"[{style}]{escape(g.id)}[/{style}]: {escape(g.explanation)}", soft_wrap=False)
        if g.reason:
            con.print(f"  [dim]relaxed: {escape(g.reason)}[/dim]", soft_wrap=False)
    for cause, deps in dependent.items():
        ids = ", ".join(escape(d.id) for d in deps)
        con.print(f"[red]because {escape(cause)} fails[/red] (no value exists): {ids}.", soft_wrap=False)
        relaxed = [d.id for d in deps if d.reason]
        if relaxed and relaxations:
            names = escape(", ".join(relaxed))
            con.print(f"  [dim]relaxed in the spec (reasons in --json): {names}[/dim]", soft_wrap=False)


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
