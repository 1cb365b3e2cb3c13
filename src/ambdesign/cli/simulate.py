"""``ambdesign simulate``: lift-off, sample-rate study and disturbance rejection."""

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
    from ambdesign.gates import Gate
    from ambdesign.timedomain.liftoff import LiftOffResult

#: gate ids of ambdesign.gates.liftoff, in table order
LIFTOFF_GATES = ("liftoff-settling", "liftoff-peak-current", "liftoff-steady-current")
STIFFNESS_GATES = ("static-stiffness",)
#: sample rates of the study when none are given [Hz]
DEFAULT_RATES = "1 kHz, 2 kHz, 3 kHz, 5 kHz, 10 kHz, 20 kHz"

sim_app = typer.Typer(
    help="Time-domain simulation: lift-off (paper Figures 11-12) and disturbance rejection (Figure 13).",
    no_args_is_help=True,
)


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` sub-app."""
    app.add_typer(sim_app, name="simulate")


def _quantity(value: str | None, kind: str, option: str) -> float | None:
    """A command-line quantity (number = SI, or a string with units) as an SI float."""
    if value is None:
        return None
    from ambdesign.errors import AmbDesignError, SpecError
    from ambdesign.units import to_si

    try:
        return to_si(value, kind)
    except (AmbDesignError, ValueError) as exc:
        raise SpecError(f"{option}: {exc}") from exc


BANDWIDTH_OPT = typer.Option(
    None, "--current-loop-bandwidth", metavar="FREQ",
    help="Override the amplifier's current-loop bandwidth when the coil has inductance "
         "(0 = voltage-mode drive: the current lags with L/R).",
)


@sim_app.command("liftoff")
def liftoff(
    spec: Path = SPEC_ARG,
    *,
    discrete: bool = typer.Option(
        True, "--discrete/--continuous",
        help="Discrete controller with sample-and-hold at the sample rate, or the continuous one.",
    ),
    sample_rate: str = typer.Option(
        None, "--sample-rate", metavar="FREQ", help="Override the spec's controller sample rate."
    ),
    duration: str = typer.Option(None, "--duration", metavar="TIME", help="Override liftoff.duration."),
    compare: bool = typer.Option(
        False, "--compare", help="Also run the other controller (continuous or discrete) and draw both."
    ),
    current_loop_bandwidth: str = BANDWIDTH_OPT,
    seed: int = typer.Option(0, "--seed", help="Seed of the sensor noise."),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Gap and current against time."),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """Nonlinear lift-off from the touchdown stop to the nominal gap (exit 1: an error gate fails)."""
    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.io import check_outputs
    from ambdesign.timedomain.liftoff import liftoff as run_liftoff

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    fs = _quantity(sample_rate, "frequency", "--sample-rate")
    t_end = _quantity(duration, "time", "--duration")
    bw = _quantity(current_loop_bandwidth, "frequency", "--current-loop-bandwidth")
    results = Results(design)
    kw: dict[str, Any] = {"sample_rate": fs, "duration": t_end, "seed": seed, "current_loop_bandwidth": bw}
    from ambdesign.cli.common import progress

    with progress("lift-off", total=2 if compare else 1) as step:
        step("discrete" if discrete else "continuous", advance=0)
        main = run_liftoff(design, results, mode="discrete" if discrete else "continuous", **kw)
        step("continuous" if discrete else "discrete")
        others = []
        if compare:
            others.append(run_liftoff(design, results, mode="continuous" if discrete else "discrete", **kw))
            step()
    gate_results = Results(design, overrides={"liftoff": main})
    gates = evaluate(design, gate_results, only=set(LIFTOFF_GATES))
    radius = _loop_radii(design, results, [main, *others], bw)
    if json_out != "-":
        _print_liftoff(main, others, gates, spec, radius)
    if json_out is not None:
        from ambdesign.io import write_json

        write_json(json_out, {
            "spec": spec_label(spec),
            "liftoff": main.to_dict(),
            "compare": [o.to_dict() for o in others],
            "gates": [g.to_dict() for g in gates],
        }, force=force)
    if plot is not None:
        from ambdesign.io import save_figure
        from ambdesign.plots.limits import reference_limits
        from ambdesign.plots.simulate import plot_liftoff

        limits = reference_limits(design, LIFTOFF_GATES)
        save_figure(plot_liftoff(main, others=others, limits=limits), plot, force=force)
        info(f"wrote {plot}")
    if any(g.blocking for g in gates):
        raise typer.Exit(1)


@sim_app.command("sample-rates")
def sample_rates(
    spec: Path = SPEC_ARG,
    *,
    rates: str = typer.Option(DEFAULT_RATES, "--rates", metavar="LIST",
                              help="Comma-separated sample rates."),
    duration: str = typer.Option(None, "--duration", metavar="TIME", help="Override liftoff.duration."),
    current_loop_bandwidth: str = BANDWIDTH_OPT,
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """Lift-off against the controller sample rate, beside the sampled loop's stability."""
    import numpy as np

    from ambdesign.analyses import Results
    from ambdesign.io import check_outputs
    from ambdesign.timedomain.liftoff import sample_rate_study

    check_outputs(json_out, force=force)
    design = load_design(spec)
    values = [_quantity(r.strip(), "frequency", "--rates") for r in rates.split(",") if r.strip()]
    bw = _quantity(current_loop_bandwidth, "frequency", "--current-loop-bandwidth")
    study = sample_rate_study(design, Results(design), np.array(values, dtype=float),
                              duration=_quantity(duration, "time", "--duration"),
                              current_loop_bandwidth=bw)
    if json_out != "-":
        from rich.markup import escape
        from rich.table import Table

        t = Table(title=f"lift-off against sample rate  [dim]({escape(spec_label(spec))})[/dim]",
                  title_justify="left")
        for col in ("sample rate", "sampled-loop radius", "linear verdict", "gap settled",
                    "settling time", "peak current", "steady ripple", "final RMS tracking error"):
            t.add_column(col, justify="right")
        for k in range(study.sample_rate.size):
            rho = float(study.loop_radius[k])
            t.add_row(
                f"{fmt(study.sample_rate[k] / 1e3)} kHz", f"{rho:.4f}",
                "stable" if rho < 1 else "[red]unstable[/red]",
                "yes" if study.settled[k] else "[red]no[/red]",
                display(float(study.settling_time[k]), "s") if study.settled[k] else "never",
                f"{fmt(study.peak_current[k])} A",
                f"{fmt(study.current_ripple[k])} A",
                display(float(study.final_error[k]), "m"),
            )
        console().print(t)
        low = study.lowest_stable_rate
        console().print(f"lowest stable rate studied: {'none' if low is None else fmt(low / 1e3) + ' kHz'}")
    if json_out is not None:
        from ambdesign.io import write_json

        write_json(json_out, {"spec": spec_label(spec), "sample_rates": study.to_dict()}, force=force)


@sim_app.command("disturbance")
def disturbance(
    spec: Path = SPEC_ARG,
    *,
    dwell: bool = typer.Option(True, "--dwell/--no-dwell",
                               help="Check the curve by sine-dwell time simulations (a few seconds)."),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Dynamic stiffness against frequency."),
    json_out: str = JSON_OPT,
    force: bool = FORCE_OPT,
) -> None:
    """Dynamic axial stiffness from the closed loop, at the spec's disturbance speeds."""
    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.io import check_outputs
    from ambdesign.timedomain.disturbance import sine_dwell

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    results = Results(design)
    # no operating point, or no stable loop about it: the verdict (exit 1), not a calculation error
    cause = ("actuator-direction" if not results["budget"].pulls_one_way
             else "closed-loop-stable" if not results["sampled_loop"].stable else None)
    if cause is not None:
        gates = evaluate(design, results, only={cause, *STIFFNESS_GATES})
        if json_out != "-":
            print_gates(gates)
        if json_out is not None:
            from ambdesign.io import write_json

            write_json(json_out, {"spec": spec_label(spec), "disturbance": None, "sine_dwell": None,
                                  "gates": [g.to_dict() for g in gates]}, force=force)
        raise typer.Exit(1)
    from ambdesign.cli.common import progress

    with progress("disturbance", total=2 if dwell else 1) as step:
        step("closed-loop stiffness", advance=0)
        r = results["disturbance"]
        step("sine dwell (nonlinear time simulation)")
        check = sine_dwell(design, results) if dwell else None
        step()
    gates = evaluate(design, results, only=set(STIFFNESS_GATES))
    if json_out != "-":
        _print_disturbance(r, check, gates, spec)
    if json_out is not None:
        from ambdesign.io import write_json

        write_json(json_out, {
            "spec": spec_label(spec),
            "disturbance": r.to_dict(),
            "sine_dwell": None if check is None else check.to_dict(),
            "gates": [g.to_dict() for g in gates],
        }, force=force)
    if plot is not None:
        from ambdesign.io import save_figure
        from ambdesign.plots.limits import reference_limits
        from ambdesign.plots.simulate import plot_stiffness

        limits = reference_limits(design, STIFFNESS_GATES)
        save_figure(plot_stiffness(r, dwell=check, limits=limits), plot, force=force)
        info(f"wrote {plot}")
    if any(g.blocking for g in gates):
        raise typer.Exit(1)


def _loop_radii(design: Any, results: Any, runs: list[LiftOffResult],
                bw: float | None) -> dict[int, str]:
    """Spectral radius of the linearised sampled loop of each discrete run (by id)."""
    from ambdesign.timedomain.integrator import amplifier
    from ambdesign.timedomain.sampled import controller_for, sampled_loop_radius, simulated_plant

    plant = simulated_plant(design, results, amplifier(design, current_loop_bandwidth=bw))
    out: dict[int, str] = {}
    for run in runs:
        if run.sample_rate:
            K = controller_for(design, results, mode="discrete", sample_rate=run.sample_rate)
            rho = sampled_loop_radius(plant, K)
            out[id(run)] = f"{rho:.4f}" if rho < 1 else f"[red]{rho:.4f}[/red]"
    return out


def _at_limit(x: LiftOffResult) -> str:
    """Time the amplifier spent at its limit, with the limit and the share of the record."""
    if x.saturated_time <= 0:
        return f"none ({fmt(x.current_limit)} A limit)"
    share = x.saturated_time / float(x.time[-1])
    return f"[red]{display(x.saturated_time, 's')}[/red] ({share:.0%}, at {fmt(x.current_limit)} A)"


def _steady(x: LiftOffResult) -> str:
    """The steady coil current, or what the current does instead of settling."""
    if x.current_settled:
        return f"{fmt(x.steady_current)} A"
    if x.steady_saturated_fraction > 0:
        return f"[red]none: at the limit {x.steady_saturated_fraction:.0%} of the last 10 %[/red]"
    if x.limit_cycling:
        return f"[red]none: swings {fmt(x.current_ripple)} A peak-to-peak[/red]"
    return "[red]none: the gap does not settle[/red]"


def _print_liftoff(r: LiftOffResult, others: list[LiftOffResult], gates: list[Gate],
                   spec: Path | None, radius: dict[int, str]) -> None:
    import math

    from rich.markup import escape
    from rich.table import Table

    con = console()
    runs = [r, *others]
    t = Table(title=f"lift-off {r.touchdown_gap * 1e3:g} mm -> {r.nominal_gap * 1e3:g} mm "
                    f"({r.stop_side} stop)  [dim]({escape(spec_label(spec))})[/dim]",
              title_justify="left")
    t.add_column("quantity")
    for run in runs:
        t.add_column(f"{run.sample_rate / 1e3:g} kHz" if run.sample_rate else "continuous",
                     justify="right")
    t.add_column("paper (sec. 5)", justify="right")

    def row(name: str, values: list[str], paper: str = "") -> None:
        t.add_row(name, *values, paper)

    row("rests on this stop at i = 0", ["yes" if x.rests_on_stop else "[red]no[/red]" for x in runs])

    def when(t: float | None) -> str:  # None or infinite: the event never happens within the simulation
        if t is not None and math.isfinite(t):
            return display(t, "s")
        return f"[red]not within {display(float(r.time[-1]), 's')}[/red]"

    row("lift-off", [when(x.lift_off_time) for x in runs])
    row("settling time", [display(x.settling_time, "s") if x.settled
                          else f"[red]not within {display(float(x.time[-1]), 's')}[/red]" for x in runs],
        "< 300 ms")
    row("overshoot", [f"{x.overshoot:.1%}" for x in runs])
    row("peak coil current", [f"{fmt(x.peak_current)} A" for x in runs], "< 2.5 A")
    row("peak command (before the limit)", [f"{fmt(x.peak_command)} A" for x in runs])
    row("time at the current limit", [_at_limit(x) for x in runs])
    row("steady current", [_steady(x) for x in runs], "< 0.1 A")
    row("final gap", [f"{fmt(x.final_gap * 1e3)} mm" for x in runs])
    if radius:
        row("sampled-loop radius (linear)", [radius.get(id(x), "-") for x in runs], "< 1 stable")
    con.print(t)
    print_gates(gates, explain="none")
    for note in r.notes:
        con.print(f"[dim]note:[/dim] {escape(note)}")


def _print_disturbance(r: Any, check: Any, gates: list[Gate], spec: Path | None) -> None:
    import math

    from rich.markup import escape
    from rich.table import Table

    con = console()
    t = Table(title=f"dynamic axial stiffness  [dim]({escape(spec_label(spec))})[/dim]",
              title_justify="left")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    t.add_column("note", overflow="fold")
    t.add_row(f"|k| at {r.static_frequency:g} Hz", f"{fmt(r.static_stiffness)} N/m",
              "paper: static > 1e7 N/m")
    t.add_row("|k| at DC", "unbounded" if r.static_unbounded else "finite",
              "integrator in the controller" if r.static_unbounded else "")
    if r.paper_stiffness_frequency is not None:
        t.add_row("|k| > 1e7 N/m below", f"{fmt(r.paper_stiffness_frequency)} Hz", "")
    t.add_row("minimum |k|", f"{fmt(r.minimum_stiffness)} N/m", f"at {fmt(r.minimum_frequency)} Hz")
    rpm = 60.0 / (2.0 * math.pi)
    t.add_row("speeds", ", ".join(f"{w * rpm:,.0f}" for w in r.speeds) + " rpm",
              "same curve: no gyroscopic coupling in the axial loop")
    t.add_row("current gain k_i", f"{fmt(r.current_gain)} N/A", "injected current -> force")
    con.print(t)
    if check is not None:
        d = Table(title="sine dwell (nonlinear simulation) against the frequency response",
                  title_justify="left")
        for col in ("frequency", "time domain", "frequency domain", "difference"):
            d.add_column(col, justify="right")
        for k in range(check.frequency.size):
            d.add_row(f"{fmt(check.frequency[k])} Hz", f"{fmt(check.stiffness_time[k])} N/m",
                      f"{fmt(check.stiffness_frequency[k])} N/m", f"{check.relative_error[k]:+.2e}")
        con.print(d)
    print_gates(gates, explain="none")
    for note in r.notes:
        con.print(f"[dim]note:[/dim] {escape(note)}")
