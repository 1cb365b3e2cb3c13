"""The ``ambdesign`` Typer application and its one error boundary.

Command modules register themselves through ``register(app)``; each imports
only typer and the standard library at top level so that ``ambdesign
--help`` stays fast. Known errors (:class:`~ambdesign.errors.AmbDesignError`)
become a short red message and their exit code; ``--debug`` shows the
traceback.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

import typer

from ambdesign import __version__
from ambdesign.cli.common import STATE, PipeSafe, err_console, with_quiet
from ambdesign.limits import MEMORY_BUDGET_MB

#: command modules, in --help order.
COMMAND_MODULES: tuple[str, ...] = (
    "ambdesign.cli.check",
    "ambdesign.cli.passive",
    "ambdesign.cli.rotor",
    "ambdesign.cli.axial",
    "ambdesign.cli.control",
    "ambdesign.cli.simulate",
    "ambdesign.cli.report",
    "ambdesign.cli.study",
    "ambdesign.cli.design",
)

app = typer.Typer(
    name="ambdesign",
    help=(
        "Design-study tool for rotors on semi-active magnetic bearings: stiffness bounds, "
        "Campbell diagram, axial budget, LQG/LTR control and robust-stability gates. "
        "Every SPEC argument defaults to the bundled 127 mm fan of Yeh (2015)."
    ),
    no_args_is_help=True,
    add_completion=True,  # --install-completion, --show-completion (typer's, for bash/zsh/fish/pwsh)
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain click help: rich's help formatter costs ~0.1 s of start-up
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"ambdesign {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks of errors."),
    quiet: bool = typer.Option(
        False, "--quiet", "-q", help="No progress or info lines on stderr (also after any command)."
    ),
    allow_data_outside: bool = typer.Option(
        False,
        "--allow-data-outside",
        help="Let a spec name data files outside its own folder (off: such a path is an error).",
    ),
    max_memory: float = typer.Option(
        None,
        "--max-memory",
        metavar="MB",
        min=1.0,
        help=f"Memory budget of the analyses of one design or study chunk [MB] (default "
        f"{MEMORY_BUDGET_MB:,}; docs/security.md).",
    ),
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    from ambdesign.limits import set_memory_budget

    STATE.debug = debug
    STATE.quiet = quiet
    STATE.allow_data_outside = allow_data_outside
    set_memory_budget(max_memory)  # every run: an in-process caller's earlier budget does not stay


for _name in COMMAND_MODULES:
    importlib.import_module(_name).register(app)


def _add_quiet(typer_app: typer.Typer) -> None:
    """Give every command (and sub-command) its own ``-q/--quiet``."""
    for info in typer_app.registered_commands:
        if info.callback is not None:
            info.callback = with_quiet(info.callback)
    for group in typer_app.registered_groups:
        if group.typer_instance is not None:
            _add_quiet(group.typer_instance)


_add_quiet(app)


def _click_exceptions() -> tuple[Any, ...]:
    """The usage-error, abort and exit classes, of typer's vendored click and of click itself."""
    classes: list[Any] = [typer.Exit, typer.Abort]
    try:  # typer >= 0.2x vendors click as typer._click
        from typer._click import exceptions as vendored

        classes.append(vendored.ClickException)
    except ImportError:  # pragma: no cover - older typer uses click directly
        pass
    try:
        import click

        classes += [click.exceptions.Exit, click.exceptions.Abort, click.ClickException]
    except ImportError:  # pragma: no cover - click is optional for typer >= 0.2x
        pass
    return tuple(classes)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point with the error boundary.

    Exit codes: 0 success, 1 a gate (or verdict) fails, 2 invalid input or
    usage, 130 aborted. Known errors are one red line each; ``--debug`` adds
    the traceback.
    """
    import warnings

    from ambdesign.errors import AmbDesignError, Interrupted, numerical_error, numerical_types

    args = sys.argv[1:] if argv is None else argv
    STATE.debug = "--debug" in args
    handled = _click_exceptions()
    previous = _on_signals()
    stdout = sys.stdout
    sys.stdout = PipeSafe(stdout)  # `ambdesign check | head` exits as usual
    try:
        with warnings.catch_warnings():
            # numpy's overflow and division warnings (and any other runtime warning of the
            # calculators) become errors with a message, never text on the user's terminal
            warnings.simplefilter("error", RuntimeWarning)
            warnings.simplefilter("error", UserWarning)
            try:
                rv = app(args=args, standalone_mode=False, prog_name="ambdesign")
            except numerical_types() as exc:
                if STATE.debug:
                    raise
                raise numerical_error(exc) from exc
    except AmbDesignError as exc:
        if STATE.debug:
            import traceback

            traceback.print_exc()
        _report(_locate_last(exc))
        sys.exit(exc.exit_code)
    except handled as exc:
        name = type(exc).__name__
        if name == "Abort":
            _aborted()
            sys.exit(130)
        if hasattr(exc, "show"):  # a usage error: click's own message, exit code 2
            exc.show()
        code = getattr(exc, "exit_code", 1)
        sys.exit(code if isinstance(code, int) else 1)
    except MemoryError:
        if STATE.debug:
            raise
        _report(
            AmbDesignError(
                "expected analyses that fit in memory, instead the computer ran out of it: use fewer "
                "points or a smaller chunk_size, or a lower --max-memory budget (docs/security.md)"
            )
        )
        sys.exit(2)
    except KeyboardInterrupt:
        _aborted()
        sys.exit(130)
    except Interrupted as exc:
        import signal

        terminated = exc.signum == signal.SIGTERM
        _aborted("terminated" if terminated else "")
        sys.exit(143 if terminated else 130)
    finally:
        _restore_signals(previous)
        _cache_notes()
        sys.stdout.flush()
        sys.stdout = stdout
    sys.exit(rv if isinstance(rv, int) else 0)


def _cache_notes() -> None:
    """One info line per reason the unit cache was not used (no home folder, a FIFO as its file)."""
    units = sys.modules.get("ambdesign.units")
    if units is None:
        return
    from ambdesign.cli.common import info

    while (note := units.cache_note()) is not None:
        info(f"info: {note}")


def _locate_last(exc: BaseException) -> BaseException:
    """A limit error located in the spec loaded last (commands other than check load one)."""
    from ambdesign.cli.common import located
    from ambdesign.errors import LimitError

    if not isinstance(exc, LimitError):
        return exc
    from ambdesign import spec

    files = list(spec._LOCATED)
    return located(exc, files[-1] if files else None)


def _aborted(how: str = "") -> None:
    """The one line printed on Ctrl-C (exit 130) or SIGTERM (exit 143)."""
    sys.stderr.write(f"aborted{f' ({how})' if how else ''}\n")
    sys.stderr.flush()


def _on_signals() -> dict[int, Any]:
    """Turn Ctrl-C and SIGTERM into :class:`~ambdesign.errors.Interrupted` (main thread only)."""
    import signal
    import threading

    from ambdesign.errors import Interrupted

    if threading.current_thread() is not threading.main_thread():
        return {}

    def _raise(signum: int, frame: Any) -> None:
        raise Interrupted(signum)

    previous: dict[int, Any] = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) is signal.SIG_IGN:
            continue  # started with the signal ignored (nohup, a background job): keep it so
        previous[sig] = signal.signal(sig, _raise)
    return previous


def _restore_signals(previous: dict[int, Any]) -> None:
    import signal

    for sig, handler in previous.items():
        signal.signal(sig, handler)


def _report(exc: BaseException) -> None:
    from rich.markup import escape

    from ambdesign.errors import SpecError

    con = err_console()
    lines = [str(p) for p in exc.problems] if isinstance(exc, SpecError) else str(exc).splitlines()
    from ambdesign.io import printable

    for line in lines:
        con.print(
            f"[bold red]error:[/bold red] {escape(printable(line))}",
            markup=True,
            highlight=False,
            soft_wrap=True,
        )
