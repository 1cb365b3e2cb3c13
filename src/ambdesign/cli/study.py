"""``ambdesign study STUDY.yaml``: tolerance yield and design-space exploration.

Evaluates the study's variants in chunks (in-process, ``--workers N`` on a
local Dask cluster, or ``--scheduler ADDRESS`` on a running one), prints the
yield per gate and overall with confidence intervals, the parameters that
drive the failures and the worst samples. Outputs are written only once the
study has finished, each atomically: Ctrl-C leaves nothing half-written.
Exit codes: 0, 1 when ``--min-yield`` is not met by the lower confidence
bound, 2 invalid input, 130 aborted.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Literal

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
    stdout_is_tty,
)
from ambdesign.limits import MAX_SAMPLES, MAX_SAMPLES_CEILING

if TYPE_CHECKING:
    from ambdesign.study.aggregate import StudyResult
    from ambdesign.study.evaluate import ChunkResult
    from ambdesign.study.schema import Study


def register(app: typer.Typer) -> None:
    """Add ``study`` to the app."""
    app.command("study")(study)


def study(
    study_file: Path = typer.Argument(None, metavar="STUDY.yaml", help="The study file.", show_default=False),
    *,
    spec: Path = typer.Option(
        None, "--spec", metavar="SPEC", help="Design spec (overrides the study's spec)."
    ),
    json_out: str = typer.Option(
        None, "--json", metavar="FILE", help="Write the yields as JSON ('-' = stdout)."
    ),
    table: Path = typer.Option(
        None, "--table", metavar="FILE", help="Write every sample: .parquet (pyarrow) or .csv."
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Plot the study (.png, .svg, .pdf)."),
    min_yield: float = typer.Option(
        None,
        "--min-yield",
        metavar="FRACTION",
        min=0.0,
        max=1.0,
        help="Exit 1 when the overall yield's lower confidence bound is below this (CI gate).",
    ),
    interval: str = typer.Option("wilson", "--interval", help="Confidence interval: wilson or exact."),
    workers: int = WORKERS_OPT,
    scheduler: str = SCHEDULER_OPT,
    max_samples: int = typer.Option(
        None,
        "--max-samples",
        min=1,
        max=MAX_SAMPLES_CEILING,
        metavar="N",
        help=f"Accept a study of up to N samples or grid points (default {MAX_SAMPLES:,}; docs/security.md).",
    ),
    schema: bool = typer.Option(False, "--schema", help="Print the study file's JSON Schema and exit."),
    force: bool = FORCE_OPT,
) -> None:
    """Evaluate a tolerance or exploration study; exit 1 below --min-yield."""
    from ambdesign.errors import AmbDesignError
    from ambdesign.study.schema import json_schema

    if schema:
        from ambdesign.io import write_json

        write_json(json_out or "-", json_schema(), force=force)
        raise typer.Exit(0)
    if study_file is None:
        raise AmbDesignError("expected a study file (STUDY.yaml), instead received none")

    if interval not in ("wilson", "exact"):
        raise AmbDesignError(f"--interval: expected wilson or exact, instead received {interval!r}")
    backend_where(workers, scheduler)  # a malformed address stops the run before any work
    _check_outputs(json_out=json_out, table=table, plot=plot, force=force)
    result = run_study(study_file, spec=spec, workers=workers, scheduler=scheduler,
                       method="wilson" if interval == "wilson" else "exact", max_samples=max_samples)
    _outputs(result, json_out=json_out, table=table, plot=plot, force=force)
    if json_out != "-":
        _print(result)
    overall = result.overall()
    if min_yield is not None and not overall.low >= min_yield:
        if json_out != "-":
            console().print(
                f"[bold red]FAIL[/bold red] overall yield lower bound {overall.low:.4f} "
                f"< --min-yield {min_yield:g}"
            )
        raise typer.Exit(1)
    raise typer.Exit(0)


def run_study(
    study_file: Path,
    *,
    spec: Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    method: Literal["wilson", "exact"] = "wilson",
    max_samples: int | None = None,
) -> StudyResult:
    """Load a study and evaluate it with the progress bar (shared with ``report --study``)."""
    from ambdesign.study.aggregate import combine
    from ambdesign.study.schema import load_study

    s = load_study(
        study_file, spec=spec, allow_data_outside=STATE.allow_data_outside, max_samples=max_samples
    )
    return combine(s, _run(s, workers=workers, scheduler=scheduler), method=method)


def _check_outputs(
    *, json_out: str | None, table: Path | None, plot: Path | None, force: bool
) -> None:
    """Every output checked before the (long) run: suffix, folder, writable, distinct, new."""
    from ambdesign.errors import AmbDesignError
    from ambdesign.io import FIGURE_SUFFIXES, check_distinct, check_outputs, check_suffix

    check_suffix(table, (".parquet", ".csv"), option="--table")
    check_suffix(plot, FIGURE_SUFFIXES, option="--plot")
    check_distinct(json=json_out, table=table, plot=plot)
    check_outputs(json_out, table, plot, force=force)
    if table is not None and table.suffix.lower() == ".parquet":
        import importlib.util

        if importlib.util.find_spec("pyarrow") is None:
            raise AmbDesignError(
                "--table: expected pyarrow for Parquet (pip install 'ambdesign[study]'), or a .csv "
                "file, instead received a Python without pyarrow"
            )


def _run(s: Study, *, workers: int | None, scheduler: str | None) -> list[ChunkResult]:
    from ambdesign.study.backends import run_chunks

    where = backend_where(workers, scheduler)
    info(f"{s.samples:,} variants in {s.chunks} chunk{'s' if s.chunks != 1 else ''}, {where}")
    if not (stdout_is_tty() and not STATE.quiet):
        return run_chunks(s, workers=workers, scheduler=scheduler)
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(
        TextColumn("chunks"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), transient=True
    ) as bar:
        task = bar.add_task("study", total=s.chunks)
        return run_chunks(
            s,
            workers=workers,
            scheduler=scheduler,
            progress=lambda done, total: bar.update(task, completed=done),
        )


def _outputs(
    result: StudyResult, *, json_out: str | None, table: Path | None, plot: Path | None, force: bool
) -> None:
    """Build every output in memory, then write them together (all or nothing, io.write_all)."""
    from ambdesign.io import dumps_json, write_all, write_json

    items: list[tuple[str | Path, bytes]] = []
    if table is not None:
        from ambdesign.study.aggregate import table_bytes

        items.append((table, table_bytes(result, table.suffix.lower())))
    if plot is not None:
        from ambdesign.io import figure_bytes
        from ambdesign.plots.study import plot_study

        items.append((plot, figure_bytes(plot_study(result), plot)))
    if json_out is not None and json_out != "-":
        items.append((json_out, dumps_json(result.to_dict()).encode("utf-8")))
    write_all(items, force=force)
    for path, _ in items:
        if path != json_out:
            info(f"wrote {path}")
    if json_out == "-":
        write_json("-", result.to_dict())


def _print(result: StudyResult) -> None:
    import math

    from rich.markup import escape
    from rich.table import Table

    from ambdesign.gates import definitions
    from ambdesign.io import printable

    s = result.study
    defs = definitions()
    pct = f"{s.confidence:.0%}"
    con = console()
    t = Table(
        title=f"study {escape(printable(s.file))}  [dim]({escape(printable(s.spec_label))}, "
        f"{len(result.index):,} "
        f"{'samples, ' + s.sampler if s.mode == 'montecarlo' else 'grid points'})[/dim]",
        title_justify="left",
    )
    for col, just in (
        ("gate", "left"),
        ("severity", "left"),
        ("yield", "right"),
        (f"{pct} interval", "right"),
        ("passed", "right"),
        ("worst value", "right"),
        ("worst margin", "right"),
    ):
        t.add_column(col, justify=just, no_wrap=True)  # type: ignore[arg-type]
    for j, gid in enumerate(s.gates):
        y = result.gate_yield(j)
        if y.count == 0:
            t.add_row(escape(gid), s.severity[j], "n/a", "", "0 / 0", "", "")
            continue
        m = result.margin[:, j]
        have = ~__import__("numpy").isnan(m)
        k = int(__import__("numpy").nanargmin(m)) if have.any() else None
        style = "green" if y.value == 1.0 else ("red" if s.severity[j] == "error" else "yellow")
        t.add_row(
            escape(gid),
            s.severity[j],
            f"[{style}]{y.value:.2%}[/{style}]",
            f"{y.low:.2%} - {y.high:.2%}",
            f"{y.passed:,} / {y.count:,}",
            _shown(float(result.value[k, j]), defs[gid].unit) if k is not None else "",
            margin_text(float(m[k]) if math.isfinite(m[k]) else None) if k is not None else "",
        )
    con.print(t)
    o = result.overall()
    style = "green" if o.value == 1.0 else "red"
    con.print(
        f"overall yield ({_judged(result)}): [bold {style}]{o.value:.2%}[/bold {style}]  "
        f"{pct} interval {o.low:.2%} - {o.high:.2%}  ({o.passed:,} / {o.count:,}"
        f"{', interval ' + result.method if result.method != 'wilson' else ''})"
    )
    bad = sum(1 for e in result.errors if e)
    if bad:
        first = next(e for e in result.errors if e)
        con.print(
            f"[red]{bad:,} sample(s) could not be evaluated (counted as failing)[/red], e.g. {escape(first)}"
        )
    sens = [x for x in result.sensitivity() if not math.isnan(x["rho"])]
    if sens:
        st = Table(
            title="what drives the worst error-gate margin (Spearman rank correlation)", title_justify="left"
        )
        st.add_column("parameter")
        st.add_column("rho", justify="right")
        st.add_column("p-value", justify="right")
        st.add_column("failing gate it moves most", justify="left")
        for x in sens:
            gates = {g: r for g, r in x["gates"].items() if not math.isnan(r)}
            top = x["drives"] or ""
            st.add_row(
                escape(x["path"]),
                f"{x['rho']:+.3f}",
                f"{x['p_value']:.2g}",
                f"{escape(top)} ({gates[top]:+.2f})" if top else "",
            )
        con.print(st)
    worst = [w for w in result.worst(3) if not w["passed"]]
    for w in worst:
        vals = ", ".join(f"{p.path} = {display(w['values'][p.path], _unit(p.kind))}" for p in s.parameters)
        why = w["error"] or (
            f"{w['gate']} margin {margin_text(w['margin'])}" if math.isfinite(w["margin"])
            else f"{w['gate']} fails without a value (see its explanation in check)"
        )
        con.print(f"[dim]worst sample {w['sample']}: {escape(why)}; {escape(vals)}[/dim]", soft_wrap=True)


def _judged(result: StudyResult) -> str:
    """Which gates the overall yield is over, in words."""
    if result.judged_severity == "error":
        return "every error gate"
    return "every gate named, all warnings: the study names no error gate"


def _unit(kind: str) -> str:
    from ambdesign.units import KINDS

    return KINDS[kind].si


def _shown(value: float, unit: str) -> str:
    """A value of the study's arrays, where NaN marks a gate without a value: ``-``."""
    import math

    return display(value if math.isfinite(value) else None, unit)
