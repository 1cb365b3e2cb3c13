"""``ambdesign ltr`` (LQG/LTR design and export), ``sweep`` (Figure 9) and ``fit`` (Figure 8)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from ambdesign.cli.common import (
    FORCE_OPT,
    SPEC_ARG,
    STATE,
    console,
    fmt,
    info,
    load_design,
    print_gates,
    spec_label,
    stdout_is_tty,
    warn,
)

if TYPE_CHECKING:
    from ambdesign.analyses import Results
    from ambdesign.control.ltr import LtrDesign
    from ambdesign.control.robust import Sweep
    from ambdesign.gates.verdict import CheckOutcome
    from ambdesign.model import Design

#: gate ids of ambdesign.gates.control, in table order.
CONTROL_GATES = (
    "plant-consistency",
    "closed-loop-stable",
    "gain-margin",
    "phase-margin",
    "delay-margin",
    "peak-sensitivity",
    "numerical-validity",
    "recovery-error",
    "robust-stability",
)

#: designs evaluated per progress-bar step of a step sweep.
CHUNK = 16


def register(app: typer.Typer) -> None:
    """Add ``ltr``, ``sweep`` and ``fit`` to the app."""
    app.command("ltr")(ltr)
    app.command("sweep")(sweep)
    app.command("fit")(fit)


def _outcome(design: Design, label: str, only: set[str]) -> tuple[CheckOutcome, Results]:
    """Gates ``only`` and the analyses they used, as ``check`` reports them (one Results)."""
    from ambdesign.analyses import Results
    from ambdesign.gates import evaluate
    from ambdesign.gates.verdict import CheckOutcome

    results = Results(design)
    gates = evaluate(design, results, only=only)
    outcome = CheckOutcome(
        spec=label,
        name=design.name,
        gates=tuple(gates),
        results={k: v.to_dict() for k, v in results.computed().items()},
    )
    return outcome, results


def _frequency_option(name: str, text: str | None) -> float | None:
    """A frequency option: a number (Hz, SI) or a quantity string (``"50 Hz"``, ``"0.1 kHz"``)."""
    if text is None:
        return None
    from ambdesign.errors import AmbDesignError
    from ambdesign.units import UnitError, to_si

    try:
        return float(to_si(text, "frequency"))
    except UnitError as exc:
        raise AmbDesignError(f"{name}: {exc}") from None


def _finite_option(name: str, value: float | None, unit: str, *, at_least: float | None = None) -> None:
    """A located error (exit 2) unless ``value`` is None or a positive finite number (>= ``at_least``)."""
    from ambdesign.errors import AmbDesignError

    if value is None:
        return
    if not (math.isfinite(value) and value > 0):
        raise AmbDesignError(f"{name}: expected a positive, finite number{unit}, instead received {value!r}")
    if at_least is not None and value < at_least:
        raise AmbDesignError(f"{name}: expected a number >= {at_least:g}{unit}, instead received {value!r}")


def _below_nyquist(name: str, bandwidth: float, design: Design) -> None:
    from ambdesign.errors import AmbDesignError

    nyq = 0.5 * design.controller.sample_rate
    if not bandwidth < nyq:
        raise AmbDesignError(
            f"{name}: expected a bandwidth below the Nyquist frequency {nyq:g} Hz of the "
            f"{2 * nyq:g} Hz sample rate, instead received {bandwidth!r} Hz"
        )


def _with_controller(design: Design, **changes: Any) -> Design:
    import dataclasses

    changes = {k: v for k, v in changes.items() if v is not None}
    return dataclasses.replace(design, controller=dataclasses.replace(design.controller, **changes))


def _poly_text(coeffs: Any) -> str:
    n = len(coeffs) - 1
    terms = []
    for k, c in enumerate(coeffs):
        p = n - k
        if c == 0:
            continue
        power = "" if p == 0 else ("s" if p == 1 else f"s^{p}")
        mag = f"{abs(c):.4g}" if (abs(c) != 1 or p == 0) else ""
        body = f"{mag} {power}".strip()
        terms.append(("- " if c < 0 else "+ ") + body)
    text = " ".join(terms)
    return text[2:] if text.startswith("+ ") else "-" + text[1:]


def _roots_text(roots: Any) -> str:
    out = []
    for r in sorted(roots, key=lambda z: (abs(z), z.imag)):
        if r.imag < 0:
            continue
        out.append(f"{r.real:.4g}" if r.imag == 0 else f"{r.real:.4g} ± {r.imag:.4g}j")
    return ", ".join(out) or "-"


def _plant_name(plant: Any) -> str:
    """A few words naming the design plant (its full note is in the design table)."""
    if plant.source == "identified":
        return "the identified plant"
    return "eq. 8 behind the coil lag" if plant.coil_rate > 0 else "eq. 8 (no coil inductance)"


def headline(outcome: CheckOutcome, d: Any, s: Any, plant: Any) -> str:
    """The one-line verdict of ``ltr``: the controller gates' verdict, said of the loop that runs.

    PASS or FAIL is ``outcome.passed`` (the same gates ``check`` runs); the line
    names the failing gates, says whether the sampled loop (the exported
    controller on the design plant with its delay) is stable, sets the
    continuous design's figures beside it when they disagree, and ends with
    the remedy the sampled-loop analysis checked (``SampledLoop.remedy``).
    """
    name = (f"the {d.bandwidth:g} Hz LQG/LTR design" if hasattr(d, "recovery_automatic")
            else "the given controller")
    delay = f"{s.delay} sample{'s' if s.delay != 1 else ''} of delay"
    where = f"the sampled loop ({s.sample_rate / 1e3:g} kHz, {delay}, {_plant_name(plant)})"
    errors = [g.id for g in outcome.gates if g.blocking]
    warns = [g.id for g in outcome.gates if g.severity == "warning" and g.ran and not g.passed]
    tail = f"; warning: {', '.join(warns)}" if warns else ""
    if not errors:
        return (f"verdict: PASS: {name} meets every controller gate on {where}: phase margin "
                f"{math.degrees(s.phase_margin):.1f} deg, stable for loop gains x{fmt(s.gain_margin_lower)} "
                f"to x{fmt(s.gain_margin_upper)}, max|S| {fmt(s.peak_sensitivity)}{tail}.")
    cont = ("stable" if d.closed_loop_stable else "unstable")
    cont_pm = (f", phase margin {d.phase_margin_deg:.1f} deg" if d.closed_loop_stable
               and math.isfinite(d.phase_margin) else "")
    if not s.stable:
        state = (f"{where} is UNSTABLE (largest |z| {s.radius:.4f} > 1) while the continuous loop on "
                 f"the design plant is {cont}{cont_pm}")
    elif not s.meets_defaults:
        state = (f"{where} is stable but misses the default margins (phase margin "
                 f"{math.degrees(s.phase_margin):.1f} deg, gain x{fmt(s.gain_margin_lower)} to "
                 f"x{fmt(s.gain_margin_upper)})")
    else:
        state = f"{where} is stable with the default margins"
    remedy = s.remedy()
    fix = f"; {remedy}" if remedy else ""
    n = len(errors)
    return (f"verdict: FAIL: {n} controller gate{'s' if n != 1 else ''} fail{'' if n != 1 else 's'} "
            f"({', '.join(errors)}): {state}{fix}{tail}.")


def _print_design(d: LtrDesign, s: Any = None) -> None:
    from rich.table import Table

    is_ltr = hasattr(d, "recovery_automatic")
    title = (f"LQG/LTR design at a designated {d.bandwidth:g} Hz" if is_ltr
             else f"given controller ({getattr(d, 'form', '?')}, {getattr(d, 'domain', '?')})")
    t = Table(title=title, title_justify="left")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    rows: list[tuple[str, str]] = []
    if is_ltr:
        how = "automatic" if d.recovery_automatic else "given"
        p = ", ".join(f"{z.real:.4g}" for z in d.unstable_poles) or "none"
        rows += [
            ("designated bandwidth f_b (mu = 1/(2 pi f_b)^2)", f"{fmt(d.bandwidth)} Hz"),
            ("unstable plant pole p", f"{p} rad/s"),
            ("target crossover (Kalman loop G_KF)", f"{fmt(d.target_crossover)} Hz"),
            ("estimate (1/sqrt(mu) + 2p) / 2 pi", f"{fmt(d.crossover_estimate)} Hz"),
            (f"recovery weight q ({how})", f"{d.recovery:.4g}"),
            ("recovery error at target crossover", f"{fmt(d.recovery_error)}"),
        ]
    up_db = 20 * math.log10(d.gain_margin_upper) if 0 < d.gain_margin_upper < math.inf else math.inf
    low_db = 20 * math.log10(d.gain_margin_lower) if d.gain_margin_lower > 0 else -math.inf
    rows += [
        ("continuous loop: crossover (L = G K)", f"{fmt(d.crossover)} Hz"),
        (
            "continuous loop: stable for gain factors",
            f"x{fmt(d.gain_margin_lower)} .. x{fmt(d.gain_margin_upper)}  "
            f"({low_db:+.1f} / {up_db:+.1f} dB)",
        ),
        ("continuous loop: phase margin", f"{d.phase_margin_deg:.1f} deg"),
        (
            "continuous loop: max|S| (ISO 14839-3)",
            f"{fmt(d.peak_sensitivity)} ({20 * math.log10(d.peak_sensitivity):.1f} dB) zone "
            f"{d.sensitivity_zone} at {fmt(d.peak_sensitivity_frequency)} Hz",
        ),
        ("continuous loop: max|T|", f"{fmt(d.peak_complementary_sensitivity)}"),
        ("continuous loop on the design plant stable",
         "yes" if d.closed_loop_stable else "[bold red]NO[/bold red]"),
        ("closed-loop poles \\[rad/s]", _roots_text(d.closed_loop_poles)),
        ("controller zeros \\[rad/s]", _roots_text(d.controller_zeros)),
        ("controller poles \\[rad/s]", _roots_text(d.controller_poles)),
        ("controller gain (zpk)", f"{d.controller_gain:.4g}"),
        (
            "discrete",
            f"{d.discretisation} at {fmt(d.sample_rate)} Hz"
            + (f", prewarped at {fmt(d.prewarp_frequency)} Hz" if d.prewarp_frequency else ""),
        ),
    ]
    if s is not None:
        rows.insert(0, ("design plant (the loop that runs)", s.plant_note))
        where = f"sampled loop, {fmt(s.sample_rate)} Hz, delay {s.delay}"
        if s.stable:
            rows += [
                (f"{where}: gain margins",
                 f"x{fmt(s.gain_margin_lower)} .. x{fmt(s.gain_margin_upper)}"),
                (f"{where}: phase margin",
                 f"{math.degrees(s.phase_margin):.1f} deg at {fmt(s.crossover)} Hz"),
                (f"{where}: delay margin", f"{s.delay_margin * 1e6:.4g} us"),
                (f"{where}: max|S|", f"{fmt(s.peak_sensitivity)} zone {s.sensitivity_zone}"),
            ]
        rows.append((f"{where}: largest |z|",
                     f"{s.radius:.5f}" + ("" if s.stable else " [bold red]UNSTABLE[/bold red]")))
    for a, b in rows:
        t.add_row(a, b)
    con = console()
    con.print(t)
    con.print("K(s) = (" + _poly_text(d.controller_num) + ")", soft_wrap=True)
    con.print("       / (" + _poly_text(d.controller_den) + ")", soft_wrap=True)
    con.print("[dim]coil current u = -K(s) y, y = rotor position \\[m] (like the paper's eq. 12)[/dim]")


def ltr(
    spec: Path = SPEC_ARG,
    *,
    bandwidth_text: str = typer.Option(
        None, "--bandwidth", metavar="FREQ",
        help="Designated bandwidth f_b: '50 Hz', or a number in Hz (default: the spec's).",
    ),
    recovery: float = typer.Option(
        None, "--recovery", metavar="Q", help="LTR recovery weight q (default: the spec's or automatic)."
    ),
    frf: Path = typer.Option(None, "--frf", metavar="CSV", help="Measured plant FRF overriding the spec's."),
    export: Path = typer.Option(
        None, "--export", metavar="FILE", help="Write the controller: FILE.json or a C header FILE.h."
    ),
    json_out: str = typer.Option(
        None, "--json", metavar="FILE", help="Write gates and results as JSON ('-' = stdout)."
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Loop Bode plot (.png/.svg/.pdf)."),
    precision: str = typer.Option(
        "double", "--precision", metavar="TYPE", help="C header arithmetic: double or float."
    ),
    force: bool = FORCE_OPT,
) -> None:
    """Design the LQG/LTR axial controller (or evaluate the given one); print margins; export it."""
    from ambdesign.errors import AmbDesignError
    from ambdesign.io import save_figure, write_json, write_text

    if precision not in ("double", "float"):
        raise AmbDesignError(f"--precision: expected double or float, instead received {precision!r}")
    if export is not None and export.suffix.lower() not in (".json", ".h"):
        raise AmbDesignError(
            f"--export: expected a file ending in .json or .h, instead received {str(export)!r}"
        )
    from ambdesign.io import check_outputs

    check_outputs(json_out, plot, export, force=force)
    bandwidth = _frequency_option("--bandwidth", bandwidth_text)
    _finite_option("--bandwidth", bandwidth, " [Hz]")
    _finite_option("--recovery", recovery, "")
    design = _with_controller(load_design(spec, frf=frf), bandwidth=bandwidth, recovery=recovery)
    if design.controller.type == "ltr":
        _below_nyquist("--bandwidth", design.controller.bandwidth, design)
    elif bandwidth is not None or recovery is not None:
        raise AmbDesignError(
            f"--bandwidth/--recovery: expected controller.type 'ltr', instead received "
            f"{design.controller.type!r} (a given controller has neither)"
        )
    outcome, results = _outcome(design, spec_label(spec), set(CONTROL_GATES))
    d = results["controller"]
    for w in d.warnings:
        warn(w)
    rob = results["robust"]
    if rob.error is not None:
        for w in rob.error.warnings:
            warn(w)
    if json_out != "-":
        from rich.markup import escape

        verdict = escape(headline(outcome, d, results["sampled_loop"], results["plant"]))
        style = "green" if outcome.passed else "bold red"
        con = console()
        con.print(f"[{style}]{verdict}[/{style}]", soft_wrap=True)
        _print_design(d, results["sampled_loop"])
        print_gates(list(outcome.gates), title=f"controller gates ({escape(outcome.spec)})")
        if not rob.available:
            info("robust-stability: no measured FRF and no structural modes: not tested")
        con.print(f"[{style}]{verdict}[/{style}]", soft_wrap=True)
    if json_out is not None:
        write_json(json_out, outcome.to_dict(), force=force)
    if export is not None:
        from ambdesign.control import export as exp

        limit = design.active_bearing.current_limit
        delay = design.controller.delay
        if export.suffix.lower() == ".json":
            write_json(export, exp.controller_export(d, current_limit=limit, delay=delay), force=force)
        else:
            write_text(export, exp.c_header(d, name=export.stem, source=outcome.spec,
                                            current_limit=limit, delay=delay,
                                            precision=precision),  # type: ignore[arg-type]
                       force=force)
        info(f"wrote {export}")
    if plot is not None:
        from ambdesign.plots.control import plot_loop

        save_figure(plot_loop(d, sampled=results["sampled_loop"]), plot, force=force)
        info(f"wrote {plot}")
    raise typer.Exit(0 if outcome.passed else 1)


def _run_sweep(
    design: Design, *, low: float, high: float, step: float | None, bisect: bool, safety: float
) -> Sweep:
    """The sweep with a progress bar (tty only, not --quiet)."""
    import numpy as np

    from ambdesign.analyses import Results
    from ambdesign.control import lqg, robust
    from ambdesign.errors import AmbDesignError

    results = Results(design)
    plant = lqg.nominal_plant(design, results)
    error = robust.modelling_error(design, plant, results["frf"])
    if error is None:
        raise AmbDesignError(
            "expected a modelling error for the sweep (measured.frf, --frf or "
            "plant.structural_modes), instead received neither"
        )
    for w in error.warnings:
        warn(w)
    c = design.controller
    kw: dict[str, Any] = {
        "grid": lqg.design_frequencies(design),
        "recovery": c.recovery,
        "recovery_error": c.recovery_error,
        "safety_factor": safety,
        "sampled": robust.sampled_settings(design, results),
    }
    show = stdout_is_tty() and not STATE.quiet
    if bisect:
        if not show:
            return robust.bisect_bandwidth(plant, error, low, high, **kw)
        from rich.progress import Progress

        with Progress(transient=True) as bar:
            task = bar.add_task("bisecting", total=None)
            out = robust.bisect_bandwidth(plant, error, low, high, **kw)
            bar.update(task, completed=1, total=1)
        return out
    bands = robust.sweep_bandwidths(low, high, step=step)
    chunks = [bands[i : i + CHUNK] for i in range(0, bands.size, CHUNK)]
    parts: list[Sweep] = []
    if show:
        from rich.progress import Progress

        with Progress(transient=True) as bar:
            task = bar.add_task(f"{bands.size} designs", total=bands.size)
            for ch in chunks:
                parts.append(robust.evaluate_bandwidths(plant, error, ch, **kw))
                bar.advance(task, ch.size)
    else:
        parts = [robust.evaluate_bandwidths(plant, error, np.asarray(ch), **kw) for ch in chunks]
    return robust.concatenate(parts, method="step")


def _print_sweep(s: Sweep, chosen: float) -> None:
    import numpy as np
    from rich.table import Table

    n = s.bandwidths.size
    keep = set(range(n)) if n <= 25 else set(np.linspace(0, n - 1, 12).round().astype(int).tolist())
    flips = np.flatnonzero(np.diff(s.passed.astype(int)) != 0)
    keep |= set(flips.tolist()) | set((flips + 1).tolist())
    keep.add(int(np.argmin(np.abs(s.bandwidths - chosen))))
    t = Table(
        title=f"small-gain sweep (eq. 11), safety factor {s.safety_factor:g}, {s.method}, {n} designs",
        title_justify="left",
    )
    cols = ["f_b [Hz]", "q", "stable", "min 1/(|dG||KS|)", "at [Hz]"]
    g = s.sampled
    if g is not None:
        cols += ["sampled |z|", "GM", "PM [deg]"]
    for col in [*cols, "verdict"]:
        t.add_column(col, justify="right")
    for i in sorted(keep):
        verdict = "[green]pass[/green]" if s.passed[i] else "[red]fail[/red]"
        row = [
            fmt(s.bandwidths[i]),
            f"{s.recovery[i]:.3g}",
            "yes" if s.stable[i] else "[red]no[/red]",
            fmt(s.ratio[i]),
            fmt(s.worst_frequency[i]),
        ]
        if g is not None:
            row += [f"{g.radius[i]:.4f}", fmt(g.gain_margin[i]),
                    f"{math.degrees(g.phase_margin[i]):.1f}"]
        t.add_row(*row, verdict)
    con = console()
    con.print(t)
    if s.evidence is not None:
        con.print(f"[dim]evidence: {s.evidence.summary()}[/dim]")
    if s.largest_passing is None:
        what = "the small-gain test" + (" and the sampled-loop gates" if g is not None else "")
        con.print(f"[bold red]no swept bandwidth passes {what}[/bold red]")
    else:
        con.print(f"largest passing designated bandwidth: [bold]{fmt(s.largest_passing)} Hz[/bold]")


def sweep(
    spec: Path = SPEC_ARG,
    *,
    low_text: str = typer.Option(
        None, "--from", metavar="FREQ", help="Lowest bandwidth, '10 Hz' or Hz (default: the spec's)."
    ),
    high_text: str = typer.Option(
        None, "--to", metavar="FREQ", help="Highest bandwidth, '100 Hz' or Hz (default: the spec's)."
    ),
    step_text: str = typer.Option(
        None, "--step", metavar="FREQ", help="Step of the sweep, '1 Hz' or Hz (default 1 Hz)."
    ),
    bisect: bool = typer.Option(False, "--bisect", help="Bisect for the largest passing bandwidth instead."),
    safety_factor: float = typer.Option(
        None, "--safety-factor", metavar="X", help="Factor >= 1 on |dG| (default: the spec's)."
    ),
    frf: Path = typer.Option(None, "--frf", metavar="CSV", help="Measured plant FRF overriding the spec's."),
    json_out: str = typer.Option(
        None, "--json", metavar="FILE", help="Write gates and results as JSON ('-' = stdout)."
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Figure 9 plot (.png/.svg/.pdf)."),
    force: bool = FORCE_OPT,
) -> None:
    """Largest designated bandwidth passing the small-gain test (the paper's Figure 9)."""
    from ambdesign.errors import AmbDesignError
    from ambdesign.io import save_figure, write_json

    if bisect and step_text is not None:
        raise AmbDesignError("expected either --step or --bisect, instead received both")
    from ambdesign.io import check_outputs

    check_outputs(json_out, plot, force=force)
    low = _frequency_option("--from", low_text)
    high = _frequency_option("--to", high_text)
    step = _frequency_option("--step", step_text)
    _finite_option("--from", low, " [Hz]")
    _finite_option("--to", high, " [Hz]")
    _finite_option("--step", step, " [Hz]")
    _finite_option("--safety-factor", safety_factor, "", at_least=1.0)
    design = _with_controller(load_design(spec, frf=frf), safety_factor=safety_factor)
    c = design.controller
    lo = c.sweep_from if low is None else low
    hi = c.sweep_to if high is None else high
    if not lo < hi:
        raise AmbDesignError(
            f"--to: expected a bandwidth above --from ({lo:g} Hz), instead received {hi!r} Hz"
        )
    _below_nyquist("--to", hi, design)
    from ambdesign.limits import MAX_SWEEP_POINTS

    if step is not None and not (hi - lo) / step <= MAX_SWEEP_POINTS:
        raise AmbDesignError(
            f"--step: expected at most {MAX_SWEEP_POINTS:,} bandwidths from {lo:g} to {hi:g} Hz, instead "
            f"received a step of {step:g} Hz ({(hi - lo) / step:,.0f} bandwidths; use --bisect)"
        )
    result = _run_sweep(design, low=lo, high=hi, step=step, bisect=bisect, safety=c.safety_factor)
    outcome, results = _outcome(design, spec_label(spec), {"robust-stability"})
    import dataclasses

    from ambdesign.control import lqg, robust

    plant = lqg.nominal_plant(design, results)
    err = robust.modelling_error(design, plant, results["frf"])
    assert err is not None  # _run_sweep raised otherwise
    ev = robust.sweep_evidence(design, plant, err, lo, hi)
    result = dataclasses.replace(result, evidence=ev)
    if not ev.ok:
        warn(f"the sweep's small-gain test cannot pass on this evidence: {ev.problem()} ({ev.summary()})")
    passed = outcome.passed and result.largest_passing is not None and ev.ok
    if json_out != "-":
        _print_sweep(result, c.bandwidth)
        print_gates(list(outcome.gates), title=f"chosen bandwidth {c.bandwidth:g} Hz")
    if json_out is not None:
        doc = outcome.to_dict()
        doc["passed"] = passed
        doc["results"]["bandwidth_sweep"] = {"sweep": result.to_dict()}
        write_json(json_out, doc, force=force)
    if plot is not None:
        from ambdesign.plots.control import plot_robust

        save_figure(plot_robust(result, chosen=c.bandwidth), plot, force=force)
        info(f"wrote {plot}")
    raise typer.Exit(0 if passed else 1)


def frf_file_options(**given: Any) -> Any:
    """The reading options of a measured FRF named on the command line, validated like the spec's
    ``measured.frf`` mapping (the same schema, so the same messages)."""
    from pydantic import ValidationError

    from ambdesign.errors import AmbDesignError
    from ambdesign.model import FrfFile
    from ambdesign.spec.schema import FrfFileSpec

    values = {k: v for k, v in given.items() if v is not None}
    try:
        spec = FrfFileSpec(file="-", **values)
    except ValidationError as exc:
        first = exc.errors()[0]
        option = "--" + str(first["loc"][0]).replace("_", "-") if first["loc"] else "an option"
        message = str(first["msg"]).removeprefix("Value error, ")
        raise AmbDesignError(f"{option}: {message}") from None
    return FrfFile(**spec.model_dump(exclude={"file"}))


def fit(
    frf: Path = typer.Argument(
        ..., metavar="FRF", help="Measured frequency response: CSV with units in its header, .uff or .mat."
    ),
    *,
    frequency_var: str = typer.Option(
        None, "--frequency", metavar="VAR", help=".mat: the frequency variable."
    ),
    frequency_unit: str = typer.Option(
        None, "--frequency-unit", metavar="UNIT",
        help=".mat: its unit (Hz, rad/s); .uff: overrides the label.",
    ),
    response_var: str = typer.Option(
        None, "--response", metavar="VAR", help=".mat: the complex response variable."
    ),
    response_unit: str = typer.Option(
        None, "--response-unit", metavar="UNIT",
        help=".mat: its unit (m/A, um/A); .uff: overrides the labels.",
    ),
    coherence_min: float = typer.Option(
        None, "--coherence-min", metavar="X",
        help="Leave out points whose coherence is below X (default 0.8).",
    ),
    record: int = typer.Option(None, "--record", metavar="N", help=".uff: the dataset 58 to read (1-based)."),
    order: int = typer.Option(
        None, "--order", metavar="N", help="Rational model with N poles (vector fitting)."
    ),
    form: str = typer.Option(
        None, "--form", metavar="FORM", help="'paper': the structure of eq. 10 (default without --order)."
    ),
    json_out: str = typer.Option(
        None, "--json", metavar="FILE", help="Write the fit as JSON ('-' = stdout)."
    ),
    plot: Path = typer.Option(None, "--plot", metavar="FILE", help="Figure 8 plot (.png/.svg/.pdf)."),
    force: bool = FORCE_OPT,
) -> None:
    """Fit a model to a measured response; print it in the spec's plant syntax."""
    from ambdesign.control import fitting
    from ambdesign.control.frf_data import read_frf
    from ambdesign.errors import AmbDesignError
    from ambdesign.io import save_figure, write_json

    if form is not None and form != "paper":
        raise AmbDesignError(f"--form: expected 'paper', instead received {form!r}")
    if form is not None and order is not None:
        raise AmbDesignError("expected either --order or --form paper, instead received both")
    from ambdesign.io import check_outputs

    check_outputs(json_out, plot, force=force)
    options = frf_file_options(
        frequency=frequency_var, frequency_unit=frequency_unit, response=response_var,
        response_unit=response_unit, coherence_min=coherence_min, record=record,
    )
    data = read_frf(frf, options=options)
    info(f"read {data.summary()}")
    from ambdesign.cli.common import progress

    with progress("fit"):
        result = fitting.fit(
            data.frequency, data.response, form="rational" if order is not None else "paper", order=order
        )
    if json_out != "-":
        con = console()
        con.print(result.spec_yaml(), markup=False, highlight=False, end="")
        con.print(
            f"[dim]median relative error {result.median_relative_error:.2%}, "
            f"RMS {result.rms_relative_error:.2%} over {data.frequency.size} points[/dim]"
        )
        if result.form == "paper":
            p = result.parameters
            con.print(
                f"[dim]G(0) = {p['dc_gain']:.4g} m/A, unstable pole {p['unstable_pole']:.4g} rad/s, "
                f"zero {p['zero']:.4g} rad/s, pole {p['pole']:.4g} rad/s[/dim]"
            )
    if json_out is not None:
        write_json(json_out, {"fit": result.to_dict(), "frf": data.to_dict()}, force=force)
    if plot is not None:
        from ambdesign.plots.control import plot_fit

        save_figure(plot_fit(result), plot, force=force)
        info(f"wrote {plot}")
