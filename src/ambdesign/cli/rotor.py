"""``ambdesign campbell``, ``unbalance`` and ``runup``: the rotor-dynamics commands.

Each computes one result of the design (the Campbell diagram, the steady
unbalance response, the run-up through resonance), prints a table with its
gate, and optionally writes JSON and a figure. Exit 1 when the gate is an
error and fails.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from ambdesign.cli.common import (
    FORCE_OPT,
    JSON_OPT,
    SPEC_ARG,
    console,
    fmt,
    info,
    load_design,
    print_gates,
    spec_label,
)
from ambdesign.limits import MAX_OVERLAYS, MAX_SPEED_POINTS

if TYPE_CHECKING:
    pass

_RPM = 60.0 / (2.0 * math.pi)


def register(app: typer.Typer) -> None:
    """Add ``campbell``, ``unbalance`` and ``runup`` to the app."""
    app.command("campbell")(campbell)
    app.command("unbalance")(unbalance)
    app.command("runup")(runup)


def _speed(text: str | None, option: str) -> float | None:
    """A speed option: a number in rpm, or a quantity with units ("5000 rpm", "500 rad/s")."""
    if text is None:
        return None
    from ambdesign.errors import SpecError
    from ambdesign.units import UnitError, to_si

    try:
        return float(text) / _RPM
    except ValueError:
        pass
    try:
        return to_si(text, "speed")
    except UnitError as exc:
        raise SpecError(f"{option}: {exc}") from None


def _floats(text: str | None, option: str) -> tuple[float, ...]:
    if not text:
        return ()
    from ambdesign.errors import SpecError

    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError as exc:
        raise SpecError(
            f"{option}: expected comma-separated numbers such as 1,8,18.02, instead received {text!r}"
        ) from exc
    if not values or any(v <= 0 for v in values):
        raise SpecError(f"{option}: expected positive numbers, instead received {text!r}")
    if len(values) > MAX_OVERLAYS:
        raise SpecError(f"{option}: expected at most {MAX_OVERLAYS} values, instead received {len(values):,}")
    return values


def _write(json_out: str | None, payload: dict[str, Any], force: bool) -> None:
    if json_out is not None:
        from ambdesign.io import write_json

        write_json(json_out, payload, force=force)


def _figure(plot: Path | None, fig_fn: Any, result: Any, force: bool) -> None:
    if plot is not None:
        from ambdesign.io import save_figure

        save_figure(fig_fn(result), plot, force=force)
        info(f"wrote {plot}")


def campbell(
    spec: Path = SPEC_ARG,
    *,
    tilt_stiffness: str = typer.Option(
        None,
        "--tilt-stiffness",
        metavar="K1,K2,..",
        help="Overlay the tilt branches for these total tilting stiffnesses [N m/rad] "
        "(1,8,18.02 = the paper's Figure 4).",
    ),
    max_speed: str = typer.Option(
        None,
        "--max-speed",
        metavar="SPEED",
        help="Largest speed, rpm or with units (default: the spec's range).",
    ),
    points: int = typer.Option(
        None, "--points", min=3, max=MAX_SPEED_POINTS, help="Number of speeds (default: the spec's)."
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Campbell diagram (.png/.svg/.pdf)."),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """Whirl frequencies against speed, critical speeds and their API 684 separation margins."""
    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.io import check_outputs
    from ambdesign.plots.rotor import plot_campbell
    from ambdesign.rotor.campbell import campbell_of_design

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    ks = _floats(tilt_stiffness, "--tilt-stiffness")
    wmax = _speed(max_speed, "--max-speed")
    results = Results(design)
    if wmax is not None or points is not None or ks:
        result = campbell_of_design(
            design, results["bearings"], speed_max=wmax, points=points, tilt_stiffnesses=ks
        )
    else:
        result = results["campbell"]
    gates = evaluate(design, results, only={"critical-speed-separation"})
    if json_out != "-":
        _print_campbell(result, spec)
        print_gates(gates)
    _write(
        json_out,
        {"spec": spec_label(spec), "campbell": result.to_dict(), "gates": [g.to_dict() for g in gates]},
        force,
    )
    _figure(plot, plot_campbell, result, force)
    if any(g.blocking for g in gates):
        raise typer.Exit(1)


def _print_campbell(result: Any, spec: Path | None) -> None:
    from rich.markup import escape
    from rich.table import Table

    con = console()
    diagrams = (result, *result.overlays)
    for diag in diagrams:
        t = Table(
            title=f"critical speeds, {diag.assembly} model, k_t = {fmt(diag.tilt_stiffness)} N m/rad"
            f"  [dim]({escape(spec_label(spec))})[/dim]",
            title_justify="left",
        )
        for col in ("branch", "line", "speed", "whirl", "zeta", "AF", "margin", "required", "unbalance"):
            t.add_column(col, justify="left" if col in ("branch", "unbalance") else "right")
        for c in diag.critical_speeds:
            af = "undamped" if not math.isfinite(c.amplification_factor) else f"{c.amplification_factor:.1f}"
            t.add_row(
                c.branch,
                f"{c.harmonic:g}x",
                f"{c.speed * _RPM:,.0f} rpm",
                f"{c.frequency:.4g} Hz",
                f"{c.damping_ratio:.3g}",
                af,
                f"{c.margin:+.1%}",
                f"{c.required_margin:.0%}",
                "driven" if c.unbalance_excited else "-",
            )
        divergent = any(b.direction == "divergent" for b in diag.branches)
        if divergent:
            t.add_row("none", "", "rotor unstable (see static-stability)", "", "", "", "", "", "")
        elif not diag.critical_speeds:
            t.add_row("none up to", "", f"{diag.speed[-1] * _RPM:,.0f} rpm", "", "", "", "", "", "")
        con.print(t)
    if result.note:
        con.print(f"[dim]{escape(result.note)}[/dim]")
    if not result.stable:
        div = [b.name for b in result.branches if b.direction == "divergent"]
        why = (
            f"statically unstable, divergent modes: {', '.join(div)} (see static-stability)"
            if div
            else "a whirl mode grows (an eigenvalue has a positive real part)"
        )
        con.print(f"[bold red]unstable:[/bold red] {escape(why)}")


def unbalance(
    spec: Path = SPEC_ARG,
    *,
    plot: Path = typer.Option(
        None, "--plot", metavar="FILE", help="Response against speed (.png/.svg/.pdf)."
    ),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """Steady unbalance response at the bearing planes against the vibration limit (paper Figure 15)."""
    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.io import check_outputs
    from ambdesign.plots.rotor import plot_unbalance

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    results = Results(design)
    u = results["unbalance"]
    gates = evaluate(design, results, only={"unbalance-amplitude"})
    if json_out != "-":
        _print_unbalance(u, spec)
        print_gates(gates)
    _write(
        json_out,
        {"spec": spec_label(spec), "unbalance": u.to_dict(), "gates": [g.to_dict() for g in gates]},
        force,
    )
    _figure(plot, plot_unbalance, u, force)
    if any(g.blocking for g in gates):
        raise typer.Exit(1)


def _print_unbalance(u: Any, spec: Path | None) -> None:
    import numpy as np
    from rich.markup import escape
    from rich.table import Table

    t = Table(
        title=f"steady unbalance response  [dim]({escape(spec_label(spec))})[/dim]", title_justify="left"
    )
    t.add_column("plane")
    t.add_column("z", justify="right")
    t.add_column("at rated", justify="right")
    t.add_column(f"largest {u.speed[0] * _RPM:,.0f}-{u.speed[-1] * _RPM:,.0f} rpm", justify="right")
    t.add_column("at", justify="right")
    for i, name in enumerate(u.plane_names):
        col = u.displacement[:, i]
        k = int(np.argmax(np.where(np.isfinite(col), col, -1.0)))
        t.add_row(
            name,
            f"{u.plane_z[i] * 1e3:.3g} mm",
            f"{u.rated_displacement[i] * 1e6:,.1f} um",
            f"{col[k] * 1e6:,.1f} um",
            f"{u.speed[k] * _RPM:,.0f} rpm",
        )
    con = console()
    if not u.stable:
        con.print("[bold red]rotor unstable (see static-stability):[/bold red] no steady unbalance amplitude")
        return
    con.print(t)
    for a, b in u.excluded:
        con.print(f"transient resonance band {a * _RPM:,.0f}-{b * _RPM:,.0f} rpm: checked by the run-up gate")


def runup(
    spec: Path = SPEC_ARG,
    *,
    acceleration: str = typer.Option(
        None,
        "--acceleration",
        metavar="ALPHA",
        help="Override the spec's run-up acceleration: rad/s^2, or with units ('2000 rpm/s').",
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Run-up envelope (.png/.svg/.pdf)."),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """Run-up from rest to rated speed through the resonances: peak amplitudes and minimum acceleration."""
    import dataclasses

    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.io import check_outputs
    from ambdesign.model import RunUp
    from ambdesign.plots.rotor import plot_runup

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    if acceleration is not None:
        from ambdesign.errors import SpecError
        from ambdesign.units import UnitError, to_si

        try:
            alpha = float(acceleration)
        except ValueError:
            try:
                alpha = to_si(acceleration, "angular_acceleration")
            except UnitError as exc:
                raise SpecError(f"--acceleration: {exc}") from None
        if not alpha > 0:
            raise SpecError(
                f"--acceleration: expected a positive acceleration, instead received {acceleration!r}"
            )
        design = dataclasses.replace(design, runup=RunUp(acceleration=alpha))
    results = Results(design)
    r = results["runup"]
    gates = evaluate(design, results, only={"runup-amplitude"})
    if json_out != "-":
        _print_runup(r, spec)
        print_gates(gates)
    _write(
        json_out,
        {"spec": spec_label(spec), "runup": r.to_dict(), "gates": [g.to_dict() for g in gates]},
        force,
    )
    _figure(plot, plot_runup, r, force)
    if any(g.blocking for g in gates):
        raise typer.Exit(1)


def _print_runup(r: Any, spec: Path | None) -> None:
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=f"run-up to rated speed  [dim]({escape(spec_label(spec))})[/dim]", title_justify="left")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_column("note", overflow="fold")
    if not r.stable:
        t.add_row("run-up", "-", "rotor unstable (see static-stability): no peak, no minimum acceleration")
        console().print(t)
        return
    if r.acceleration is None:
        t.add_row("acceleration", "-", "the spec gives no runup section")
    else:
        t.add_row("acceleration", f"{fmt(r.acceleration)} rad/s^2", f"from {r.acceleration_source}")
        t.add_row("0 to rated", f"{fmt(r.duration)} s", f"{r.rated_speed * _RPM:,.0f} rpm")
        t.add_row("peak radial (O)", f"{fmt(r.peak_radial * 1e6)} um", "translation of the pivot")
        t.add_row("peak tilt", f"{fmt(r.peak_tilt * 1e3)} mrad", "")
        for i, name in enumerate(r.plane_names):
            peak = fmt(float(r.displacement[:, i].max()) * 1e6)
            t.add_row(f"peak at plane {escape(name)}", f"{peak} um", "")
        t.add_row(
            "peak (all planes)",
            f"{fmt(r.peak_displacement * 1e6)} um",
            f"plane {r.peak_plane} near {r.peak_speed * _RPM:,.0f} rpm",
        )
    t.add_row(
        "run-up limit",
        f"{fmt(r.limit * 1e6)} um",
        "radial clearance (no contact) unless the spec sets the gate limit",
    )
    m = r.minimum
    if m.acceleration == 0:
        note = "even a quasi-static run-up stays within the limit"
    elif not math.isfinite(m.acceleration):
        note = "no acceleration up to 1e6 rad/s^2 keeps the peak within the limit"
    else:
        note = f"bracket {fmt(m.bracket[0])}-{fmt(m.bracket[1])} rad/s^2, {m.evaluations} run-ups"
    t.add_row("minimum acceleration", f"{fmt(m.acceleration)} rad/s^2", note)
    if math.isfinite(m.maximum):
        t.add_row(
            "maximum acceleration",
            f"{fmt(m.maximum)} rad/s^2",
            "faster starts ring the modes near rated speed",
        )
    console().print(t)
