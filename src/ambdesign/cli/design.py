"""``ambdesign design PROBLEM.yaml``: constrained design synthesis (docs/design.md).

Runs the problem's optimiser over populations evaluated as study chunks
(in-process, ``--workers N`` on a local Dask cluster, ``--scheduler ADDRESS``),
prints a line per generation, then the best design (or the front) with the
binding gates. The chosen design is written back into the spec text and
checked with ``check`` before it is reported. Outputs are written once the run
has finished, each atomically, none over an existing file without ``--force``.
Exit codes: 0 a feasible design was found, 1 none was (the gates no candidate
passed and the closest candidate's margins are named), 2 invalid input.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from ambdesign.cli.common import (
    FORCE_OPT,
    SCHEDULER_OPT,
    STATE,
    WORKERS_OPT,
    backend_where,
    console,
    display,
    info,
    margin_text,
)

if TYPE_CHECKING:
    from ambdesign.design.evaluate import Evaluated
    from ambdesign.design.outputs import DesignResult


def register(app: typer.Typer) -> None:
    """Add ``design`` to the app."""
    app.command("design")(design)


def design(
    problem_file: Path = typer.Argument(
        None, metavar="PROBLEM.yaml", help="The design problem file.", show_default=False
    ),
    *,
    spec: Path = typer.Option(None, "--spec", metavar="SPEC", help="Design spec (overrides the problem's)."),
    out: Path = typer.Option(
        None, "--out", metavar="BEST.yaml", help="Write the chosen design as a complete spec."
    ),
    json_out: str = typer.Option(
        None, "--json", metavar="FILE", help="Write the result as JSON ('-' = stdout)."
    ),
    table: Path = typer.Option(
        None, "--table", metavar="FILE", help="Write every candidate: .parquet (pyarrow) or .csv."
    ),
    plot: Path = typer.Option(
        None, "--plot", metavar="FILE", help="Plot convergence and the front (.png, .svg, .pdf)."
    ),
    workers: int = WORKERS_OPT,
    scheduler: str = SCHEDULER_OPT,
    schema: bool = typer.Option(False, "--schema", help="Print the problem file's JSON Schema and exit."),
    force: bool = FORCE_OPT,
) -> None:
    """Search for a design that passes; exit 0 feasible, 1 none feasible, 2 invalid input."""
    from ambdesign.errors import AmbDesignError
    from ambdesign.io import check_outputs, write_json

    if schema:
        from ambdesign.design.schema import json_schema

        write_json(json_out or "-", json_schema(), force=force)
        raise typer.Exit(0)
    if problem_file is None:
        raise AmbDesignError("expected a design problem file (PROBLEM.yaml), instead received none")
    where = backend_where(workers, scheduler)
    check_outputs(json_out, out, table, plot, force=force)
    from ambdesign.design.evaluate import backend
    from ambdesign.design.outputs import run_design
    from ambdesign.design.schema import load_problem

    try:
        import pymoo  # noqa: F401 - only to say what is missing before the problem is loaded
    except ImportError:
        raise AmbDesignError(
            "expected pymoo to be installed (pip install 'ambdesign[design]'), "
            "instead received an ImportError"
        ) from None
    problem = load_problem(problem_file, spec=spec, allow_data_outside=STATE.allow_data_outside)
    yc = problem.yield_constraint
    sampled = (
        ""
        if yc is None
        else f", yield of {yc.file} ({yc.study.samples:,} samples per candidate, "
        + ("every feasible candidate" if yc.when == "search" else "on the front")
        + ")"
    )
    info(
        f"{problem.algorithm}: {problem.generations} generations of {problem.population} "
        f"({problem.searched} variable{'s' if problem.searched != 1 else ''}, "
        f"{len(problem.constraint_gates)} gates"
        f"{f', {len(problem.targets)} targets' if problem.targets else ''}{sampled}), "
        f"{where}"
    )
    with backend(workers=workers, scheduler=scheduler) as b:
        result = run_design(problem, b, progress=_Progress())
    _outputs(result, out=out, json_out=json_out, table=table, plot=plot, force=force)
    if json_out != "-":
        _print(result)
    raise typer.Exit(0 if result.feasible else 1)


class _Progress:
    """One line a generation: its feasible count and least violation, and the best so far."""

    def __init__(self) -> None:
        self.feasible = 0
        self.least = float("inf")

    def __call__(self, generation: int, total: int, ev: Evaluated) -> None:
        import numpy as np

        feasible = np.asarray(ev.feasible)
        violation = np.asarray(ev.violation)
        self.feasible += int(feasible.sum())
        line = f"generation {generation}/{total}: {int(feasible.sum())} of {len(feasible)} feasible"
        if self.feasible:
            line += f" ({self.feasible} so far)"
        else:
            least = float(violation.min())
            self.least = min(self.least, least)
            line += f", least violation {least:.3g} (best so far {self.least:.3g})"
        info(line)


def _outputs(
    result: DesignResult,
    *,
    out: Path | None,
    json_out: str | None,
    table: Path | None,
    plot: Path | None,
    force: bool,
) -> None:
    from ambdesign.io import save_figure, write_bytes, write_json

    data = fig = None
    if table is not None:
        from ambdesign.design.outputs import table_bytes

        data = table_bytes(result, table.suffix.lower())
    if plot is not None:
        from ambdesign.plots.design import plot_design

        fig = plot_design(result)
    if json_out is not None:
        write_json(json_out, result.to_dict(), force=force)
    if out is not None:
        if result.feasible:
            _write_spec(result, out, force=force)
        else:
            info(f"not written: {out} (no feasible design)")
    if data is not None and table is not None:
        write_bytes(table, data, force=force)
        info(f"wrote {table}")
    if fig is not None and plot is not None:
        save_figure(fig, plot, force=force)
        info(f"wrote {plot}")


def _write_spec(result: DesignResult, out: Path, *, force: bool) -> None:
    """The chosen spec, with the data files it names copied beside it when it lands elsewhere."""
    from ambdesign.io import Staging, write_text

    p = result.problem
    folder = out.parent if str(out.parent) else Path(".")
    base = p.spec_path.resolve().parent
    data = p.study.spec_data.data.get("measured") or {}
    entries = [data.get(k) for k in ("frf", "actuator_force")]  # a file name, or a mapping {file: ...}
    named = [e.get("file") if isinstance(e, dict) else e for e in entries]
    names = [str(n) for n in named if isinstance(n, str)]
    copies = {n: base / n for n in names if folder.resolve() != base and not Path(n).is_absolute()}
    copies = {n: src for n, src in copies.items() if "/" not in n and src.is_file()}
    if not copies:
        write_text(out, result.spec_text, force=force)
        info(f"wrote {out}")
        return
    with Staging(folder, [out.name, *copies], force=force) as stage:
        stage.write_bytes(out.name, result.spec_text.encode("utf-8"))
        for name, src in copies.items():
            stage.write_bytes(name, src.read_bytes())
        written = stage.commit()
    for w in written:
        info(f"wrote {w}")


def _print(result: DesignResult) -> None:
    from rich.markup import escape
    from rich.table import Table

    from ambdesign.design.optimise import binding
    from ambdesign.design.outputs import constraint_names

    p = result.problem
    ev = result.evaluated
    con = console()
    i = result.choice.best
    rows = list(result.choice.front) if len(p.objectives) > 1 else [i]
    title = "front" if len(rows) > 1 else ("best design" if result.feasible else "closest candidate")
    t = Table(
        title=f"{title}: {escape(p.file)}  [dim]({escape(p.spec_label)}, {len(ev.errors):,} candidates, "
        f"{p.algorithm}, seed {p.seed})[/dim]",
        title_justify="left",
    )
    t.add_column("", no_wrap=True)
    for v in p.variables[: p.searched]:
        t.add_column(escape(_short(v.path)), justify="right", overflow="fold")
    for o in p.objectives:
        t.add_column(f"{o.sense} {escape(_short(o.label))}", justify="right", overflow="fold")
    yc = p.yield_constraint
    if yc is not None:
        t.add_column(f"yield (min {yc.minimum:.1%})", justify="right", no_wrap=True)
    t.add_column("binding gates", overflow="fold")
    if len(rows) > 20:  # an even sample of the front, the chosen design among it
        import numpy as np

        keep = {rows[int(k)] for k in np.linspace(0, len(rows) - 1, 19)} | {i}
        rows = [r for r in rows if r in keep]
    for r in rows:
        cells = ["[bold]>[/bold]" if r == i else ""]
        cells += [
            str(int(ev.values[r, j]))
            if v.kind == "integer"
            else display(float(ev.values[r, j]), v.unit or "1")
            for j, v in enumerate(p.variables[: p.searched])
        ]
        cells += [
            _objective(float(ev.objectives[r, k]), o.unit, o.source) for k, o in enumerate(p.objectives)
        ]
        if yc is not None:
            cells.append(_yield_cell(result, r))
        cells.append(escape(", ".join(binding(p, ev, r)) or "-"))
        t.add_row(*cells)
    con.print(t)
    if len(result.choice.front) > len(rows):
        con.print(
            f"[dim]{len(rows)} of the {len(result.choice.front)} on the front (all: --json, --table); "
            "> the chosen design, nearest the ideal point[/dim]"
        )
    names = constraint_names(p)
    if result.yield_unmet and yc is not None:
        best = result.yields[i]
        con.print(
            f"[bold red]no feasible design[/bold red]: {len(result.yields)} candidate"
            f"{'s' if len(result.yields) != 1 else ''} met every other constraint but none reached the "
            f"yield of {escape(yc.file)} (min {yc.minimum:.1%}, {yc.study.samples:,} samples each); the "
            f"highest, shown with >, is {best[0] / best[1]:.1%} ({best[0]:,} / {best[1]:,})",
            soft_wrap=True,
        )
        return
    if not result.feasible:
        unpassed = [names[j] for j in result.choice.unpassed]
        closest = ", ".join(
            _violated(result, k, names[k]) for k in range(len(names)) if ev.constraints[i, k] > 0
        )
        if not closest:  # feasible in the batched evaluation, not in check on its written spec
            by_id = {g.id: g for g in result.verified.gates}
            differ = [g for g in p.constraint_gates if g in by_id and by_id[g].ran and not by_id[g].passed]
            con.print(
                "[bold red]no feasible design[/bold red]: the candidates that met every constraint in the "
                "batched evaluation did not in check on their written specs"
                + (f" ({escape(', '.join(differ))} fail there)" if differ else "")
                + "; this is a bug, please report it with the problem file",
                soft_wrap=True,
            )
            return
        con.print(
            "[bold red]no feasible design[/bold red]: "
            + (f"no candidate passed {escape(', '.join(unpassed))}; " if unpassed else "")
            + f"the closest candidate (least total violation) fails {escape(closest)}",
            soft_wrap=True,
        )
        return
    checked = result.verified
    con.print(
        "[bold green]feasible[/bold green]: every constraint met; check on the written spec: "
        + (
            "[green]PASS[/green]"
            if checked.passed
            else "[yellow]FAIL[/yellow] (gates outside the constraints)"
        ),
        soft_wrap=True,
    )


def _violated(result: DesignResult, k: int, name: str) -> str:
    """How the closest candidate misses constraint ``k``: a gate's margin, or a target's value."""
    import math

    p = result.problem
    ev = result.evaluated
    i = result.choice.best
    n = len(p.constraint_gates)
    if k < n:
        g = float(ev.constraints[i, k])
        return f"{name} (no margin: not run or no value)" if g >= 1e6 else f"{name} {margin_text(-g)}"
    if k >= n + len(p.targets):  # the yield (when: search)
        yc = p.yield_constraint
        assert yc is not None
        got = f"{result.yields[i][0] / result.yields[i][1]:.1%}" if i in result.yields else "not sampled"
        return f"yield {got} against min {yc.minimum:.1%}"
    t = p.targets[k - n]
    q = float(ev.quantities[i, p.quantities.index(t.quantity)])
    unit = t.unit or "1"
    got = display(q, unit) if math.isfinite(q) else "no value"
    return f"{t.quantity} {got} against {display(t.value, unit)} +- {display(t.tolerance, unit)}"


def _yield_cell(result: DesignResult, r: int) -> str:
    """A candidate's tolerance yield, coloured by whether it reaches the minimum; '-' when not sampled."""
    y = result.yield_of(r)
    if y is None:
        return "-"
    style = "green" if y["met"] else "red"
    return f"[{style}]{y['value']:.1%}[/{style}] ({y['passed']}/{y['count']})"


def _short(path: str) -> str:
    """A column title: ``passive_bearings[II].stated.radial_stiffness`` -> ``II radial_stiffness``."""
    import re

    m = re.match(r"^passive_bearings\[([^\]]+)\]\.(?:stated\.)?(.+)$", path)
    return f"{m.group(1)} {m.group(2)}" if m else path


def _objective(x: float, unit: str, source: str) -> str:
    import math

    if not math.isfinite(x):
        return "-"
    if source == "gate-margin":
        return margin_text(x)
    return display(x, unit or "1")


def print_suggestions(path: Path | None, label: str, outcome: object) -> None:
    """``check --suggest``: the verified one-value changes, as spec lines to paste."""
    import time

    from rich.markup import escape

    from ambdesign.cli.common import default_spec_path
    from ambdesign.design.suggest import suggest

    spec_path = path if path is not None else default_spec_path()
    failing = [g.id for g in getattr(outcome, "gates", ()) if g.blocking]
    t0 = time.perf_counter()
    found = suggest(
        spec_path,
        label=label,
        spec_text=spec_path.read_text(encoding="utf-8"),
        failing=failing,
        allow_data_outside=STATE.allow_data_outside,
    )
    took = time.perf_counter() - t0
    con = console()
    if not found:
        con.print(
            f"suggest: no single change of the values {escape(', '.join(failing))} depend on makes every "
            f"error gate pass (searched x0.25 to x4 each, {took:.1f} s); `ambdesign design` searches several "
            "at once (docs/design.md)",
            soft_wrap=True,
        )
        return
    con.print(
        f"suggest: {len(found)} change{'s' if len(found) != 1 else ''} each making every error gate "
        f"pass (each checked; {took:.1f} s), the smallest first; paste one line into {escape(label)}:"
    )
    for s in found:
        con.print(f"  [dim]line {s.line}, {escape(s.path)} {s.relative:+.1%}:[/dim]", soft_wrap=True)
        con.print(f"  {escape(s.text.strip())}", soft_wrap=True, highlight=False)
