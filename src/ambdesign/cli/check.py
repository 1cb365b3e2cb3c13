"""``ambdesign check``, ``init`` and ``schema``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from ambdesign.cli.common import (
    FORCE_OPT,
    STATE,
    console,
    display,
    err_console,
    fmt,
    info,
    print_gates,
    spec_label,
)
from ambdesign.cli.common import warn as print_warning

if TYPE_CHECKING:
    from ambdesign.gates.verdict import CheckOutcome


def register(app: typer.Typer) -> None:
    """Add ``check``, ``init`` and ``schema`` to the app."""
    app.command("check")(check)
    app.command("init")(init)
    app.command("schema")(schema)


def check(
    specs: list[Path] = typer.Argument(
        None, help="Spec files (default: the bundled fan).", show_default=False
    ),
    *,
    json_out: str = typer.Option(
        None, "--json", metavar="FILE", help="Write the verdict as JSON ('-' = stdout)."
    ),
    junit: Path = typer.Option(
        None, "--junit", metavar="FILE", help="Write JUnit XML, one testcase per gate ('-' = stdout)."
    ),
    frf: Path = typer.Option(
        None, "--frf", metavar="CSV", help="Measured plant FRF overriding the spec's."
    ),
    suggest: bool = typer.Option(
        False, "--suggest", help="For a failing spec: search one-value changes that pass (checked)."
    ),
    policy_file: Path = typer.Option(
        None, "--policy", metavar="POLICY.yaml",
        help="The CI job's gate policy: pinned limits and the relaxations a spec may make (README).",
    ),
    force: bool = FORCE_OPT,
) -> None:
    """Check designs against every gate; exit 0 pass, 1 fail, 2 invalid input."""
    from ambdesign.cli.common import located
    from ambdesign.errors import AmbDesignError, LimitError, SpecError, numerical_error, numerical_types
    from ambdesign.gates.verdict import CheckError, run_check
    from ambdesign.io import check_distinct, check_outputs

    if str(junit) == "-" and json_out == "-":
        raise AmbDesignError("--junit: expected a file, or stdout when --json is not, instead received "
                             "'-' with --json -")
    check_distinct(json=json_out, junit=junit)
    check_outputs(json_out, junit, force=force)
    policy = None
    if policy_file is not None:
        from ambdesign.spec.policy import load_policy

        policy = load_policy(policy_file)  # a broken policy stops the run (exit 2): it is the job's
    paths: list[Path | None] = list(specs) if specs else [None]
    outcomes: list[CheckOutcome | CheckError] = []
    worst = 0
    for path in paths:
        label = spec_label(path)
        try:
            from ambdesign.cli.common import load_design

            design = None
            try:
                design = load_design(path, frf=frf)
                outcome = run_check(design, spec_label=label, policy=policy)
            except numerical_types() as exc:
                if STATE.debug:
                    raise
                raise numerical_error(exc) from exc
            except LimitError as exc:
                raise located(exc, design.source if design is not None else None) from None
        except SpecError as exc:
            if STATE.debug:
                raise
            lines = [str(p) for p in exc.problems]
            for line in lines:
                _error(line)
            worst = max(worst, exc.exit_code)
            outcomes.append(CheckError(spec=label, exit_code=exc.exit_code, messages=tuple(lines)))
            continue
        except AmbDesignError as exc:
            if STATE.debug:
                raise
            lines = [f"{label}: {line}" for line in str(exc).splitlines()]
            for line in lines:
                _error(line)
            worst = max(worst, exc.exit_code)
            outcomes.append(CheckError(spec=label, exit_code=exc.exit_code, messages=tuple(lines)))
            continue
        outcomes.append(outcome)
        if json_out != "-" and str(junit) != "-":
            _print_outcome(outcome)
            if suggest and not outcome.passed and frf is None:
                if policy is not None:
                    # a suggestion is checked against the spec's own gate settings, not the policy's
                    info("suggest: not run with --policy (suggestions are checked without the policy)")
                else:
                    from ambdesign.cli.design import print_suggestions

                    print_suggestions(path, label, outcome)
        worst = max(worst, 0 if outcome.passed else 1)

    from ambdesign.io import dumps_json, write_all

    # every output built first and written together (all or nothing); '-' is standard output
    files: list[tuple[str | Path, bytes]] = []
    streamed: list[str] = []
    if json_out is not None:
        doc = outcomes[0].to_dict() if len(paths) == 1 else [o.to_dict() for o in outcomes]
        if json_out == "-":
            streamed.append(dumps_json(doc))
        else:
            files.append((json_out, dumps_json(doc).encode("utf-8")))
    if junit is not None:
        from ambdesign.gates.verdict import junit_xml

        xml = junit_xml(outcomes)
        if str(junit) == "-":
            streamed.append(xml)
        else:
            files.append((junit, xml.encode("utf-8")))
    write_all(files, force=force)
    import sys

    for text in streamed:
        sys.stdout.write(text)
        sys.stdout.flush()
    if junit is not None and str(junit) != "-":
        info(f"wrote {junit}")
    raise typer.Exit(worst)


def _error(line: str) -> None:
    from rich.markup import escape

    from ambdesign.io import printable

    err_console().print(f"[bold red]error:[/bold red] {escape(printable(line))}", soft_wrap=True)


def _print_outcome(outcome: CheckOutcome) -> None:
    from rich.markup import escape

    if STATE.quiet:  # -q: the verdict line and the gates that decide it, and what the spec relaxes
        _print_verdict(outcome, prefix=f"{escape(outcome.spec)}: ")
        # a pull request must not loosen a gate unseen, quiet or not
        _print_relaxations(outcome, explained=False)
        return
    _print_verdict(outcome, first=True)  # the verdict opens the output and ends it (CI logs show the end)
    print_gates(
        outcome.gates,
        title=f"{escape(outcome.name)}  [dim]({escape(outcome.spec)})[/dim]",
        titles=True,
        explain="failed",
        relaxations=False,  # listed below, every one with its reason
    )
    _print_relaxations(outcome)
    _print_key_results(outcome)
    _print_data_files(outcome)
    _print_verdict(outcome)


def _print_data_files(outcome: CheckOutcome) -> None:
    """One line for each measured-data file the gates read: what was understood of it."""
    from rich.markup import escape

    from ambdesign.io import printable

    results = outcome.results
    lines = [results.get("frf", {}).get("summary"), results.get("actuator_fit", {}).get("data")]
    for line in lines:
        if line and not line.startswith("no measured"):
            console().print(f"[dim]data read: {escape(printable(line))}[/dim]")


def _print_verdict(outcome: CheckOutcome, *, prefix: str = "", first: bool = False) -> None:
    """The one verdict line (:attr:`CheckOutcome.summary`), PASS/FAIL coloured.

    ``first``: the line that opens the output (no spec warnings: they come once, before the last).
    """
    from rich.markup import escape

    con = console()
    word, _, rest = outcome.summary.partition(":")
    colour = "green" if outcome.passed else "red"
    line = f"[bold {colour}]{word}[/bold {colour}]:{escape(rest)}"
    if first:
        con.print(f"verdict: {line}")
        return
    for warning in outcome.warnings:
        print_warning(warning)
    if prefix:
        failed = ", ".join(escape(g.id) for g in outcome.gates if g.blocking)
        con.print(f"{prefix}{line}; {len(outcome.gates)} gates" + (f"; failing: {failed}" if failed else ""),
                  soft_wrap=True)
        return
    con.print(f"verdict: {line}\n")


def _print_relaxations(outcome: CheckOutcome, *, explained: bool = True) -> None:
    """Every gate the spec relaxes, with its reason, and what a policy refuses: for the reviewer.

    ``explained``: the failing gates' explanations (with their reasons) were printed above;
    False under ``-q``, where every reason is printed here and no blank line follows.
    """
    from rich.markup import escape

    relaxed = [g for g in outcome.gates if g.relaxation is not None]
    if not relaxed:
        return
    con = console()
    under = f" (policy {escape(outcome.policy)})" if outcome.policy else ""
    con.print(f"[bold]relaxed by the spec[/bold]{under}:")
    for g in relaxed:
        mark = "[bold red]REFUSED[/bold red] " if g.violation else ""
        # a failing or not-run gate's reason is printed under its explanation above (not that of
        # a gate failing because of another: it is listed by name only)
        above = explained and (not g.passed or not g.ran) and g.because is None
        why = "reason above" if above and g.reason else f"reason: {escape(g.reason or 'none given')}"
        con.print(f"  {mark}{escape(g.id)}: {escape(g.relaxation or '')}; {why}")
    if explained:
        con.print()


def _print_key_results(outcome: CheckOutcome) -> None:
    from rich.table import Table

    b = outcome.results.get("bounds")
    if not b:
        return
    t = Table(
        title="stiffness bounds: the paper's fixed-point formulas (eq. 1-5, physics notes sec. 2)",
        title_justify="left",
        show_header=True,
        caption=outcome.model["note"] or None,
        caption_justify="left",
    )
    t.add_column("quantity", overflow="fold")  # fold, never cut, in a narrow terminal
    t.add_column("bound", justify="right", overflow="fold")
    t.add_column("design", justify="right", overflow="fold")
    t.add_row(
        "radial, resonance-free  m W_r^2",
        f"{fmt(b['radial_resonance_free'])} N/m",
        f"{fmt(b['radial_stiffness'])} N/m",
    )
    t.add_row(
        "radial, unbalance  m W_r^2 (1 + e/X)",
        f"{fmt(b['radial_unbalance'])} N/m",
        f"{fmt(b['radial_stiffness'])} N/m",
    )
    t.add_row(
        "tilt, stability  m g L",
        f"{fmt(b['tilt_stability'])} N m/rad",
        f"{fmt(b['tilt_stiffness'])} N m/rad",
    )
    t.add_row(
        "tilt, crossing-free forward",
        f"{fmt(b['tilt_crossing_free_forward'])} N m/rad",
        f"{fmt(b['tilt_stiffness'])} N m/rad",
    )
    t.add_row(
        "tilt, crossing-free backward",
        f"{fmt(b['tilt_crossing_free_backward'])} N m/rad",
        f"{fmt(b['tilt_stiffness'])} N m/rad",
    )
    t.add_row(
        "tilt crossings, eq. 5 (fwd / bwd)",
        "",
        f"{display(b['crossing_forward'], 'rad/s')} / {display(b['crossing_backward'], 'rad/s')}",
    )
    console().print(t)


INIT_GATES_NOTE = (
    "# The bundled fan relaxes these gates for reasons that hold for the paper's numbers only\n"
    "# (its rated speed, Table 1 sums and accepted resonances). They are kept here commented: a\n"
    "# relaxation needs a reason true for YOUR design.\n"
)


def starter_spec(text: str) -> str:
    """The bundled fan as a starting spec: its paper-specific gate relaxations commented out.

    The speed and operating ranges are already derived from ``rated_speed``
    in the bundled spec (absent, shown as comments), so they follow an edit.
    """
    head, sep, gates = text.partition("\ngates:\n")
    if not sep:
        return text
    commented = "".join(f"# {line}\n" if line.strip() else "\n" for line in ("gates:\n" + gates).splitlines())
    return head + "\n" + INIT_GATES_NOTE + commented


def init(
    path: Path = typer.Argument(Path("fan.yaml"), help="Where to write the example spec."),
    force: bool = typer.Option(False, "--force", help="Overwrite existing files."),
) -> None:
    """Write the bundled fan spec (and the data files it names) to start a design from.

    All or nothing: when any of the files exists (without --force) nothing is written.
    """
    from importlib.resources import files

    from ambdesign.io import Staging, check_output
    from ambdesign.spec import load_spec

    check_output(path, force=force)
    data = files("ambdesign") / "data"
    src = data / "fan.yaml"
    design = load_spec(Path(str(src)))
    sources = {path.name: Path(str(src))}
    for name in (design.measured.frf, design.measured.actuator_force):
        if name is not None:
            sources[Path(name).name] = Path(name)
    folder = path.parent if str(path.parent) else Path(".")
    with Staging(folder, list(sources), force=force) as stage:
        for name, source in sources.items():
            data_bytes = source.read_bytes()
            if name == path.name:
                data_bytes = starter_spec(data_bytes.decode("utf-8")).encode("utf-8")
            stage.write_bytes(name, data_bytes)
        written = stage.commit()
    for p in written:
        info(f"wrote {p}")


def schema(
    output: str = typer.Option(
        "-", "--output", "-o", metavar="FILE", help="Where to write ('-' = stdout)."
    ),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing file."),
) -> None:
    """Print the spec's JSON Schema (for the YAML language server in editors)."""
    from ambdesign.io import check_outputs, write_json
    from ambdesign.spec import json_schema

    check_outputs(output, force=force)
    write_json(output, json_schema(), force=force)
