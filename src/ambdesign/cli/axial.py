"""``ambdesign actuator`` (force law, linearisation, fit, plant) and ``ambdesign budget``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from ambdesign.cli.common import (
    FORCE_OPT,
    JSON_OPT,
    SPEC_ARG,
    console,
    display,
    fmt,
    info,
    load_design,
    print_gates,
    spec_label,
)

if TYPE_CHECKING:
    from ambdesign.axial.actuator import ForceData
    from ambdesign.model import Design

#: gate ids of ambdesign.gates.axial, in table order
AXIAL_GATES = ("actuator-direction", "steady-current", "coil-power", "current-headroom", "zero-current-gap")

#: currents drawn when no data are given [A]
DEFAULT_CURRENTS = (-1.0, 0.0, 1.0, 2.0)


def register(app: typer.Typer) -> None:
    """Add ``actuator`` and ``budget`` to the app."""
    app.command("actuator")(actuator)
    app.command("budget")(budget)


def actuator(
    spec: Path = SPEC_ARG,
    *,
    fit: Path = typer.Option(
        None,
        "--fit",
        metavar="CSV",
        help="Fit the leakage factor to force-against-gap data (columns current_a, gap_mm, force_n); "
        "default: the spec's measured.actuator_force when it names one.",
    ),
    correction: str = typer.Option(
        "auto", "--correction", help="Extra correction of the fit: auto, none or current_factor."
    ),
    max_error: float = typer.Option(
        0.03, "--max-error", help="Largest relative fit error accepted (exit 1 above it)."
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Figure 7 style plot (.png/.svg/.pdf)."),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """The active bearing: force law, linearisation, plant and force fit (paper eq. 6-8)."""
    import dataclasses

    from ambdesign.analyses import Results
    from ambdesign.axial import actuator as act
    from ambdesign.errors import SpecError

    if correction not in ("auto", "none", "current_factor"):
        raise SpecError(
            f"--correction: expected auto, none or current_factor, instead received {correction!r}"
        )
    from ambdesign.io import check_outputs

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    results = Results(design)
    lin = results["actuator"]
    plant = results["plant"]
    data_path = str(fit) if fit is not None else design.measured.actuator_force
    fit_result = None
    data: ForceData | None = None
    if data_path is not None:
        from ambdesign.axial.actuator_data import read_force_data

        if fit is not None:
            from ambdesign.cli.common import check_input_file

            check_input_file(fit, option="--fit")
        data, _ = read_force_data(data_path, quote=fit is not None or design.measured.quote_content)
        fit_result = act.fit_force(design.active_bearing, data, correction=correction)  # type: ignore[arg-type]

    if json_out != "-":
        _print_actuator(design, lin, plant, fit_result, spec)
    if json_out is not None:
        from ambdesign.io import write_json

        write_json(
            json_out,
            {
                "spec": spec_label(spec),
                "actuator": lin.to_dict(),
                "plant": _plant_summary(plant),
                "fit": None if fit_result is None else fit_result.to_dict(),
            },
            force=force,
        )
    if plot is not None:
        import numpy as np

        from ambdesign.io import save_figure
        from ambdesign.plots.actuator import plot_force_curves

        ab = design.active_bearing
        if fit_result is not None:
            ab = dataclasses.replace(
                ab, leakage_factor=fit_result.leakage_factor, current_factor=fit_result.current_factor
            )
        currents = np.unique(data.current) if data is not None else np.array(DEFAULT_CURRENTS)
        gaps = _gap_grid(design, data)
        fig = plot_force_curves(act.force_curves(ab, currents, gaps), data=data)
        save_figure(fig, plot, force=force)
        info(f"wrote {plot}")
    if fit_result is not None and fit_result.max_error > max_error:
        raise typer.Exit(1)


def budget(
    spec: Path = SPEC_ARG,
    *,
    plot: Path = typer.Option(
        None, "--plot", metavar="FILE", help="Pull against gap with the budget's required pull."
    ),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """The axial force and stiffness budget at the nominal gap and its gates (exit 1: an error gate fails)."""
    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.io import check_outputs

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    results = Results(design)
    b = results["budget"]
    gates = evaluate(design, results, only=set(AXIAL_GATES))
    if json_out != "-":
        _print_budget(design, b, gates, spec)
    if json_out is not None:
        from ambdesign.io import write_json

        write_json(
            json_out,
            {"spec": spec_label(spec), "budget": b.to_dict(), "gates": [g.to_dict() for g in gates]},
            force=force,
        )
    if plot is not None:
        from ambdesign.axial.budget import budget_force_curves
        from ambdesign.io import save_figure
        from ambdesign.plots.actuator import plot_force_curves

        save_figure(plot_force_curves(budget_force_curves(design, b), budget=b), plot, force=force)
        info(f"wrote {plot}")
    if any(g.blocking for g in gates):
        raise typer.Exit(1)


def _gap_grid(design: Design, data: ForceData | None) -> Any:
    import numpy as np

    z0 = design.active_bearing.nominal_gap
    top = max(5 * z0, 1e-3) if data is None else float(data.gap.max()) * 1.05
    bottom = 0.25 * z0 if data is None else float(data.gap.min()) * 0.8
    return np.linspace(bottom, top, 200)


def _plant_summary(plant: Any) -> dict[str, Any]:
    d = plant.to_dict()
    for key in ("nominal", "physics", "identified"):
        d.pop(key)
    return d


def _print_actuator(design: Design, lin: Any, plant: Any, fit: Any, spec: Path | None) -> None:
    from rich.markup import escape
    from rich.table import Table

    con = console()
    ab = design.active_bearing
    t = Table(
        title=f"active bearing at z0 = {ab.nominal_gap * 1e3:g} mm, eta = {ab.leakage_factor:g}"
        f"  [dim]({escape(spec_label(spec))})[/dim]",
        title_justify="left",
    )
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_column("meaning", overflow="fold")
    t.add_row("bias force F_b", f"{fmt(lin.bias_force)} N", "magnet's pull at i = 0 (down)")
    t.add_row("current gain k_i", f"{fmt(lin.current_gain)} N/A", "dF/di, pull per ampere")
    t.add_row("negative stiffness k_s", f"{fmt(lin.negative_stiffness)} N/m", "-dF/dz, destabilising")
    con.print(t)

    p = Table(title="axial plant G(s) = z/i (eq. 8; z up, i adds pull)", title_justify="left")
    p.add_column("")
    p.add_column("physics (eq. 8)", justify="right")
    p.add_column("identified", justify="right")
    ident = plant.identified is not None
    p.add_row(
        "G(s)",
        f"{fmt(-plant.current_gain)} / ({fmt(plant.mass)} s^2 - {fmt(plant.total_stiffness)})",
        "spec" + (" (sign flipped to match)" if plant.identified_sign_flipped else "") if ident else "-",
    )
    p.add_row(
        "static gain G(0)",
        f"{fmt(plant.physics_dcgain)} m/A",
        f"{fmt(plant.identified_dcgain)} m/A" if ident else "-",
    )
    p.add_row(
        "unstable pole",
        f"{fmt(plant.physics_unstable_pole)} rad/s",
        f"{fmt(plant.identified_unstable_pole)} rad/s" if ident else "-",
    )
    if ident:
        p.add_row("|G_id(0)| / |G_ph(0)|", "", fmt(plant.gain_ratio))
        p.add_row("pole ratio id / ph", "", fmt(plant.pole_ratio))
        p.add_row(
            "largest |G_id - G_ph| / |G_ph|",
            "",
            f"{fmt(plant.response_difference)} at {fmt(plant.response_difference_frequency)} Hz",
        )
    p.add_row("design plant", f"[bold]{plant.source}[/bold]", "")
    con.print(p)

    if fit is not None:
        f = Table(title=f"force fit to {escape(fit.source)} ({fit.points} points)", title_justify="left")
        f.add_column("quantity")
        f.add_column("value", justify="right")
        f.add_row("leakage factor eta", f"{fit.leakage_factor:.4f} +- {fit.leakage_factor_std:.4f}")
        if fit.correction == "current_factor":
            f.add_row("coil factor kappa", f"{fit.current_factor:.4f} +- {fit.current_factor_std:.4f}")
        else:
            f.add_row("coil factor kappa", "not needed (1)")
        if fit.p_value is not None:
            f.add_row("F-test p for kappa", f"{fit.p_value:.3g}")
        f.add_row(
            "largest error",
            f"{fit.max_error:.2%} at {fit.max_error_current:g} A, {fit.max_error_gap * 1e3:.3g} mm",
        )
        f.add_row("rms error", f"{fit.rms_error:.2%}")
        f.add_row(f"largest error with the spec's eta = {ab.leakage_factor:g}", f"{fit.max_error_design:.2%}")
        con.print(f)


def _print_budget(design: Design, b: Any, gates: list[Any], spec: Path | None) -> None:
    import math

    from rich.markup import escape
    from rich.table import Table

    con = console()
    t = Table(
        title=f"axial forces at z0 = {b.gap * 1e3:g} mm (+ up)  [dim]({escape(spec_label(spec))})[/dim]",
        title_justify="left",
    )
    t.add_column("force")
    t.add_column("F_z", justify="right")
    t.add_column("direction")
    t.add_column("source", style="dim")
    for f in b.forces:
        t.add_row(escape(f.name), f"{fmt(f.force)} N", f.direction, escape(f.source))
    t.add_row("[bold]sum at i = 0[/bold]", f"[bold]{fmt(b.net_force_zero_current)} N[/bold]", "", "")
    coil = -b.net_force_zero_current
    t.add_row(
        "coil at steady current",
        f"{fmt(coil)} N",
        "down" if coil < 0 else "up (less pull)" if coil > 0 else "none",
        "eq. 6",
    )
    con.print(t)

    s = Table(title="axial stiffnesses dF_z/dz (+ destabilising)", title_justify="left")
    s.add_column("stiffness")
    s.add_column("k", justify="right")
    s.add_column("source", style="dim")
    for k in b.stiffnesses:
        s.add_row(escape(k.name), f"{fmt(k.stiffness)} N/m", escape(k.source))
    s.add_row("[bold]total k_s + k_p[/bold]", f"[bold]{fmt(b.total_stiffness)} N/m[/bold]", "eq. 8")
    con.print(s)

    r = Table(title="equilibria (nonlinear eq. 6)", title_justify="left")
    r.add_column("quantity")
    r.add_column("value", justify="right")
    r.add_row("pull the actuator must exert", f"{fmt(b.required_pull)} N (down)")
    if b.pulls_one_way:
        r.add_row(
            "steady current", f"{fmt(b.steady_current)} A  (linear eq. 7: {fmt(b.steady_current_linear)} A)"
        )
        r.add_row("coil power I^2 R", f"{fmt(b.coil_power)} W  (R = {fmt(b.coil_resistance)} ohm)")
        r.add_row("current headroom", f"{fmt(b.current_headroom)} A of {fmt(b.current_limit)} A")
    else:  # no current holds the rotor: the quantities of a held rotor do not exist (said once, here)
        r.add_row("steady current, coil power, headroom",
                  "- (the actuator would have to push: see actuator-direction)")
    if math.isfinite(b.zero_current_gap):
        r.add_row(
            "zero-current gap",
            f"{display(b.zero_current_gap, 'm')}  ({b.zero_current_shift * 1e6:+.3g} um)",
        )
    else:
        r.add_row("zero-current gap", "- (the static forces balance nowhere short of contact)")
    if b.pulls_one_way:
        lo, hi = b.target_gap_range
        r.add_row(
            f"set-point gaps for |i| <= {fmt(b.target_current)} A",
            f"{display(lo, 'm')} - {display(hi, 'm')}  (shift {b.target_gap_shift * 1e6:+.3g} um)",
        )
        flo, fhi = b.target_gap_range_fixed_passive
        r.add_row("  same, stator shimmed (rotor fixed)", _gap_range(flo, fhi))
    con.print(r)

    print_gates(gates, title="axial gates")


def _gap_range(lo: float, hi: float) -> str:
    """``lo - hi`` of set-point gaps [m] as shown; ``-`` with the reason when no such gap exists."""
    import math

    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "- (no set-point gap within the current limit)"
    return f"{display(lo, 'm')} - {display(hi, 'm')}"
