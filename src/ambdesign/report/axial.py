"""Report sections of the axial loop: budget, plant, controller, robust stability, lift-off, stiffness.

Numbers from the ``actuator``, ``budget``, ``plant``, ``controller``,
``robust``, ``bandwidth_sweep``, ``liftoff`` and ``disturbance`` analyses;
figures from the owners' plot modules.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from ambdesign.report.document import Block, Body, Figure, Note, Omit, Paragraph, Table
from ambdesign.report.sections import Context, q, rpm, section

#: what the report says once where a rotor the actuator would have to push has no held quantity
PUSHING = "the actuator would have to push: see actuator-direction"


@section("budget", title="Active bearing and axial budget", analyses=("actuator", "budget"))
def _budget(ctx: Context) -> Body:
    b = ctx.results["budget"]
    lin = b.linearisation
    ab = ctx.design.active_bearing
    forces = tuple((f.name, q(f.force, "N"), f.direction, f.source) for f in b.forces)
    stiff = tuple((k.name, q(k.stiffness, "N/m"), k.source) for k in b.stiffnesses)
    lo, hi = b.target_gap_range
    held: tuple[tuple[str, str], ...]
    if b.pulls_one_way:
        held = (
            ("steady current (nonlinear law)", q(b.steady_current, "A")),
            ("steady current (linearised, for comparison)", q(b.steady_current_linear, "A")),
            ("coil power", q(b.coil_power, "W")),
            (
                "current headroom for control",
                f"{q(b.current_headroom, 'A')} ({b.headroom_fraction:.0%} of {q(b.current_limit, 'A')})",
            ),
        )
    else:  # no current holds the rotor: the quantities of a held rotor do not exist (said once)
        held = (("steady current, coil power, headroom", f"- ({PUSHING})"),)
    zero = (
        f"{q(b.zero_current_gap, 'mm', scale=1e3)} ({q(b.zero_current_shift, 'um', scale=1e6)} from nominal)"
        if math.isfinite(b.zero_current_gap)
        else "- (the static forces balance nowhere short of contact)"
    )
    gaps = (
        f"{q(lo, 'mm', scale=1e3)} to {q(hi, 'mm', scale=1e3)}"
        if math.isfinite(lo) and math.isfinite(hi)
        else f"- ({PUSHING})" if not b.pulls_one_way else "- (none within the current limit)"
    )
    results = (
        ("required pull of the actuator", q(b.required_pull, "N")),
        ("actuator pulls the way it can", "yes" if b.pulls_one_way else "NO"),
        *held,
        ("zero-current gap", zero),
        (f"gap range with |steady current| <= {q(b.target_current, 'A')}", gaps),
    )
    blocks: list[Block] = [
        Table(
            ("linearisation at the nominal gap", "value"),
            (
                ("nominal gap z0", q(lin.gap, "mm", scale=1e3)),
                ("leakage factor η", q(lin.leakage_factor)),
                ("current gain k_i", q(lin.current_gain, "N/A")),
                ("negative stiffness k_s", q(lin.negative_stiffness, "N/m")),
                ("magnet bias force F_b", q(lin.bias_force, "N")),
            ),
            caption="Active bearing (eq. 6-7)",
        ),
        Table(
            ("axial force", "value", "direction", "source"),
            forces,
            caption="Axial forces on the rotor at the nominal gap",
            numeric=(False, True, False, False),
        ),
        Table(
            ("axial stiffness", "value", "source"),
            stiff,
            caption="Axial stiffnesses (positive = destabilising)",
            numeric=(False, True, False),
        ),
        Table(("budget", "value"), results, caption="The budget, solved on the nonlinear force law"),
    ]
    curves = _force_curves(ctx, b)
    if curves is not None:
        blocks.append(curves)
    fit = ctx.results["actuator_fit"].fit if "actuator_fit" in _analyses() else None
    if fit is not None:
        blocks.append(
            Table(
                ("leakage fit", "value"),
                (
                    ("fitted leakage factor η", f"{fit.leakage_factor:.4g} ± {fit.leakage_factor_std:.2g}"),
                    ("second correction", fit.correction),
                    ("largest relative error", f"{fit.max_error:.2%}"),
                    ("points", str(fit.points)),
                ),
                caption=f"Force-law fit to {fit.source or 'the measured force data'}",
            )
        )
    gt = ctx.gate_table(
        ("actuator-direction", "steady-current", "coil-power", "current-headroom", "zero-current-gap"),
        caption="Axial budget gates",
    )
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=(
            f"steady current {q(b.steady_current, 'A', digits=3)}, "
            f"coil power {q(b.coil_power, 'W', digits=3)}."
            if b.pulls_one_way
            else f"no steady current: {PUSHING}."
        ),
        assumptions=(
            "The actuator pulls the rotor down only; forces positive up.",
            "Passive forces move with the gap by their axial stiffnesses (linear about the nominal pose).",
            f"Leakage factor η = {ab.leakage_factor:g} replaces l by η l in eq. 6 (fit to FEM in the paper).",
            "Steady state: no control current beyond the one that balances the static forces.",
        ),
        equations=(
            "Yeh (2015) eq. 6: F = A2 (µ0 N i + Br η l/µr)² / (2 µ0 (z + η l/µr)² (1 + A2/A1)).",
            "Yeh (2015) eq. 7: F ≈ k_i δi + k_s δz - F_b at i = 0, z = z0.",
            "Yeh (2015) Table 1 and sec. 4.1 (forces and instabilities of the passive bearings).",
        ),
    )


def _analyses() -> dict[str, str]:
    from ambdesign.analyses import ANALYSES

    return ANALYSES


def _force_curves(ctx: Context, budget: Any) -> Figure | Note | None:
    """Figure 7 style: pull against gap for a few currents, the required pull on top."""
    from ambdesign.axial.budget import budget_force_curves

    curves = budget_force_curves(ctx.design, budget)
    return ctx.plot(
        "ambdesign.plots.actuator:plot_force_curves",
        curves,
        name="force",
        caption="Actuator pull against gap for several coil currents (eq. 6, the paper's Figure 7), "
        "with the pull the rotor needs (dashed): equilibria where they cross.",
        budget=budget,
    )


@section("plant", title="Axial plant", analyses=("plant",))
def _plant(ctx: Context) -> Body:
    p = ctx.results["plant"]
    rows = [
        (
            "physics (eq. 8)",
            _poly(p.physics_num),
            _poly(p.physics_den),
            q(p.physics_dcgain, "m/A"),
            q(p.physics_unstable_pole, "rad/s"),
        ),
    ]
    if p.identified_num is not None:
        rows.append(
            (
                "identified (spec, as written)",
                _poly(p.identified_num),
                _poly(p.identified_den),
                q(p.identified_dcgain, "m/A"),
                q(p.identified_unstable_pole, "rad/s"),
            )
        )
    blocks: list[Block] = [
        Paragraph(
            f"The controller is designed on the {p.source} plant. The physics model follows from the "
            f"actuator's k_i = {q(p.current_gain, 'N/A')} and the total axial instability "
            f"k_s + k_p = {q(p.negative_stiffness, 'N/m')} + {q(p.passive_stiffness, 'N/m')} = "
            f"{q(p.total_stiffness, 'N/m')} with the rotor mass {q(p.mass, 'kg')}."
        ),
        Table(
            ("model", "numerator (s, SI)", "denominator (s, SI)", "static gain", "unstable pole"),
            tuple(rows),
            caption="Transfer functions z/i, output position [m] per coil current [A]",
            numeric=(False, False, False, True, True),
        ),
    ]
    if p.identified_num is not None and p.gain_ratio is not None:
        blocks.append(
            Table(
                ("comparison", "value"),
                (
                    ("identified / physics static gain", q(p.gain_ratio, digits=3)),
                    ("identified / physics unstable pole", q(p.pole_ratio, digits=3)),
                    (
                        "largest relative response difference",
                        f"{q(p.response_difference, digits=3)} at {q(p.response_difference_frequency, 'Hz')}",
                    ),
                    (
                        "identified sign flipped to the physics convention",
                        "yes" if p.identified_sign_flipped else "no",
                    ),
                ),
                caption="Identified against physics",
            )
        )
    pole = p.physics_unstable_pole if p.source == "physics" else p.identified_unstable_pole
    return Body(
        blocks=tuple(blocks),
        summary=f"{p.source} plant; unstable pole {q(pole, 'rad/s', digits=3)}.",
        assumptions=(
            "Linearised about i = 0 at the nominal gap; rigid rotor, axial motion only.",
            "Sign convention (ambdesign.axial.plant): z is the rotor's displacement up from the nominal "
            "pose, "
            "which opens the actuator gap; i is the coil current, positive when it increases the "
            "downward pull; then G(0) = k_i / (k_s + k_p) > 0. An identified model with the other "
            "sign (eq. 10's minus sign is lost in extraction) is negated for the design, and the "
            "table says so.",
        ),
        equations=(
            "Yeh (2015) eq. 8: m z'' = (k_s + k_p) z - k_i i, so G(s) = -k_i / (m s² - (k_s + k_p)).",
            "Yeh (2015) eq. 9 (printed numbers) and eq. 10 (identified model).",
        ),
    )


def _poly(coeffs: Sequence[float] | None) -> str:
    if coeffs is None:
        return "-"
    return "[" + ", ".join(f"{c:.4g}" for c in coeffs) + "]"


@section("controller", title="Controller and margins", analyses=("controller", "sampled_loop"))
def _controller(ctx: Context) -> Body:
    c = ctx.results["controller"]
    s = ctx.results["sampled_loop"]
    deg = 180.0 / math.pi
    is_ltr = ctx.design.controller.type == "ltr"
    ltr_rows = (
        ("designated bandwidth", q(c.bandwidth, "Hz")),
        ("fictitious noise intensity µ", f"{c.mu:.4g}"),
        ("recovery weight q", f"{c.recovery:.3g} ({'automatic' if c.recovery_automatic else 'spec'})"),
        ("recovery error at crossover", f"{c.recovery_error:.3g} (limit {c.recovery_error_limit:g})"),
        ("target-loop crossover", q(c.target_crossover, "Hz")),
    ) if is_ltr else (("given controller", f"{c.form} ({c.domain})"),)
    sampled_rows = (
        (f"sampled loop ({q(s.sample_rate, 'Hz')}, delay {s.delay}): largest |z|",
         f"{s.radius:.5f} ({'stable' if s.stable else 'UNSTABLE'})"),
    ) + ((
        ("sampled loop: gain margins", f"x{s.gain_margin_lower:.3g} to x{s.gain_margin_upper:.3g}"),
        ("sampled loop: phase margin", q(s.phase_margin * deg, "deg", digits=3)),
        ("sampled loop: delay margin", q(s.delay_margin * 1e6, "us", digits=3)),
        ("sampled loop: peak sensitivity", f"{s.peak_sensitivity:.3g}, zone {s.sensitivity_zone}"),
    ) if s.stable else ((("sampled loop: remedy", s.remedy()),)))
    rows = (
        *ltr_rows,
        ("achieved crossover", q(c.crossover, "Hz")),
        (
            "gain margin, upper",
            f"x{c.gain_margin_upper:.3g} ({20 * math.log10(c.gain_margin_upper):+.1f} dB)",
        ),
        (
            "gain margin, lower (unstable plant)",
            f"x{c.gain_margin_lower:.3g} ({20 * math.log10(c.gain_margin_lower):+.1f} dB)",
        ),
        ("phase margin", q(c.phase_margin * deg, "deg", digits=3)),
        (
            "peak sensitivity",
            f"{c.peak_sensitivity:.3g} ({20 * math.log10(c.peak_sensitivity):.1f} dB) at "
            f"{q(c.peak_sensitivity_frequency, 'Hz')}, ISO 14839-3 zone {c.sensitivity_zone}",
        ),
        ("peak complementary sensitivity", f"{c.peak_complementary_sensitivity:.3g}"),
        ("closed loop", "stable" if c.closed_loop_stable else "UNSTABLE"),
        ("sample rate, discretisation", f"{q(c.sample_rate, 'Hz')}, {c.discretisation}"),
        ("sampled-loop plant", s.plant_note),
        *sampled_rows,
    )
    zpk = (
        ("zeros [rad/s]", ", ".join(_complex(z) for z in c.controller_zeros)),
        ("poles [rad/s]", ", ".join(_complex(p) for p in c.controller_poles)),
        ("gain", f"{c.controller_gain:.4g}"),
        ("numerator (s)", _poly(tuple(float(x) for x in c.controller_num))),
        ("denominator (s)", _poly(tuple(float(x) for x in c.controller_den))),
        ("closed-loop poles [rad/s]", ", ".join(_complex(p) for p in c.closed_loop_poles)),
    )
    blocks: list[Block] = [
        Table(("design", "value"), rows,
              caption="LQG/LTR design" if is_ltr else "Given controller"),
        Table(
            ("controller K(s), u = -K y", "value"),
            zpk,
            caption="The controller (as eq. 12)",
            numeric=(False, False),
        ),
    ]
    blocks.extend(Note(w, "warning") for w in c.warnings)
    loop = ctx.plot(
        "ambdesign.plots.control:plot_loop",
        c,
        sampled=s,
        name="loop",
        caption="Loop L = G K beside the Kalman-filter target loop, with the sensitivity S and "
        "the complementary sensitivity T (top); phase of L (bottom).",
    )
    blocks.insert(0, loop)
    gt = ctx.gate_table(
        ("closed-loop-stable", "gain-margin", "phase-margin", "delay-margin", "peak-sensitivity",
         "numerical-validity", "recovery-error"),
        caption="Controller gates (the sampled loop; continuous figures in each explanation)",
    )
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=(f"{q(c.bandwidth, 'Hz', digits=3)} designated" if is_ltr else f"given {c.form}")
        + f", crossover {q(c.crossover, 'Hz', digits=3)}, "
        f"phase margin {q(c.phase_margin * deg, 'deg', digits=3)} continuous"
        + (f", {q(s.phase_margin * deg, 'deg', digits=3)} sampled" if s.stable
           else ", sampled loop UNSTABLE") + f", peak |S| {c.peak_sensitivity:.3g}.",
        assumptions=(
            "Integrator at the plant input; LQG/LTR with the fictitious noise shaped so the target loop "
            "is 1/s at the designated bandwidth 1/√µ.",
            "Recovery weight: the smallest q bringing the recovery error at crossover under the limit "
            "unless the spec fixes q.",
            "Design on the nominal plant of the plant section; an unstable plant pole p moves the "
            "achieved crossover towards 1/√µ + 2p.",
        ),
        equations=(
            "Athans (1986); Stein and Athans, IEEE TAC 32(2), 1987 (LQG/LTR).",
            "Yeh (2015) sec. 4.2 and eq. 12 (the paper's controller).",
            "ISO 14839-3: sensitivity zones A/B 3.0, B/C 4.0, C/D 5.0.",
        ),
    )


def _complex(z: complex) -> str:
    z = complex(z)
    if abs(z.imag) < 1e-9 * max(1.0, abs(z.real)):
        return f"{z.real:.4g}"
    return f"{z.real:.4g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.4g}j"


@section("robust", title="Robust stability", analyses=("robust",))
def _robust(ctx: Context) -> Body | Omit:
    r = ctx.results["robust"]
    if not r.available or r.test is None:
        return Omit(
            "the spec gives neither a measured frequency response nor structural modes, so there is "
            "no modelling error to test the small-gain condition (eq. 11) against."
        )
    t = r.test
    rows = [
        ("designated bandwidth", q(r.bandwidth, "Hz")),
        ("modelling error from", str(r.error.source)),
        (
            "small-gain ratio min 1/(sf |dG| |K S|)",
            f"{r.ratio:.3g} at {q(float(t.worst_frequency[0]), 'Hz')}",
        ),
        ("safety factor", f"{r.safety_factor:g}"),
        ("verdict", "passes" if r.passed else "FAILS"),
    ]
    blocks: list[Block] = []
    sweep = ctx.results["bandwidth_sweep"] if "bandwidth_sweep" in _analyses() else None
    if sweep is not None and sweep.sweep is not None:
        s = sweep.sweep
        rows.append(
            (
                f"largest passing bandwidth ({q(float(s.bandwidths[0]), 'Hz')} to "
                f"{q(float(s.bandwidths[-1]), 'Hz')})",
                q(s.largest_passing, "Hz") if s.largest_passing is not None else "none",
            )
        )
        fig = ctx.plot(
            "ambdesign.plots.control:plot_robust",
            s,
            name="small-gain",
            caption="The paper's Figure 9: 1/|K S| for several designated bandwidths against the "
            "modelling error |dG|.",
            chosen=r.bandwidth,
        )
        blocks.append(fig)
    if r.error.source == "measured":
        frf = ctx.results["frf"]
        rows.insert(2, ("measured data read", frf.summary()))
        blocks.insert(
            0,
            ctx.plot(
                "ambdesign.plots.measured:plot_measured_frf",
                r.error,
                name="measured-frf",
                caption="The measured plant response beside the nominal model the controller is designed "
                "for, and their difference dG, the modelling error of the small-gain test.",
                summary=frf.summary(),
            ),
        )
    blocks.insert(0, Table(("small-gain test", "value"), tuple(rows), caption="Robust stability (eq. 11)"))
    blocks.extend(Note(w, "warning") for w in r.error.warnings)
    gt = ctx.gate_table(("robust-stability",), caption="Robust-stability gate")
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=f"small-gain ratio {r.ratio:.3g} at {q(r.bandwidth, 'Hz', digits=3)}: "
        f"{'passes' if r.passed else 'fails'}.",
        assumptions=(
            "Additive modelling error dG = G_measured - G_nominal (or the spec's structural modes).",
            "Sufficient, not necessary: failing the test does not prove instability.",
        ),
        equations=(
            "Yeh (2015) eq. 11: |dG(jω)| < 1 / |K(jω) (1 + K(jω) G(jω))⁻¹| for all ω; Figure 9.",
            "Zhou, Doyle and Glover, Robust and Optimal Control (1996), small-gain theorem.",
        ),
    )


@section("liftoff", title="Lift-off", analyses=("liftoff",))
def _liftoff(ctx: Context) -> Body | Omit:
    if ctx.design.liftoff is None:
        return Omit("the spec has no lift-off settings.")
    if not ctx.results["budget"].pulls_one_way:
        return Omit(f"because actuator-direction fails: no lift-off ends held ({PUSHING}).")
    lo = ctx.results["liftoff"]
    if lo is None:
        return Omit("the spec has no lift-off settings.")
    end = f"never (within the simulated {float(lo.time[-1]):g} s)"

    def when(t: float | None) -> str:  # None or infinite: it never happens within the simulation
        return q(t, "s") if t is not None and math.isfinite(t) else end

    rate = "continuous" if lo.sample_rate is None else f"discrete at {q(lo.sample_rate, 'Hz')}"
    rows = (
        ("controller", f"{rate} ({lo.mode})"),
        ("force law simulated", lo.force_law),
        (
            "from touchdown gap to nominal",
            f"{q(lo.touchdown_gap, 'mm', scale=1e3)} to {q(lo.nominal_gap, 'mm', scale=1e3)}",
        ),
        ("lift-off time", when(lo.lift_off_time)),
        (f"settling time ({lo.settling_band:.0%} band)", when(lo.settling_time)),
        ("overshoot", f"{lo.overshoot:.1%} of the travel"),
        (
            "peak current",
            f"{q(lo.peak_current, 'A')} (command {q(lo.peak_command, 'A')}, "
            f"limit {q(lo.current_limit, 'A')})",
        ),
        ("time at the current limit", q(lo.saturated_time, "ms", scale=1e3)),
        ("steady current", q(lo.steady_current, "A")),
        ("final gap", q(lo.final_gap, "mm", scale=1e3)),
    )
    blocks: list[Block] = [
        ctx.plot(
            "ambdesign.plots.simulate:plot_liftoff",
            lo,
            limits=_reference_limits(ctx, LIFTOFF_LIMITS),
            name="liftoff",
            caption="Lift-off: gap and reference (top) and coil current (bottom) against time "
            "(the paper's Figures 11 and 12).",
        ),
        Table(("lift-off", "value"), rows, caption="Lift-off simulation"),
    ]
    blocks += [Note(n) for n in lo.notes]
    gt = ctx.gate_table(
        ("liftoff-settling", "liftoff-peak-current", "liftoff-steady-current"), caption="Lift-off gates"
    )
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=(
            f"settles in {q(lo.settling_time, 's', digits=3)}" if math.isfinite(lo.settling_time)
            else "does not settle"
        ) + f", peak {q(lo.peak_current, 'A', digits=3)}, steady {q(lo.steady_current, 'A', digits=3)}.",
        assumptions=(
            "Nonlinear axial dynamics: eq. 6 force law with leakage, passive forces moving with the gap "
            "by their stiffnesses, weight, a touchdown stop.",
            "Reference: critically damped second-order trajectory from touchdown to the nominal gap "
            "with the spec's time constant.",
            "Amplifier current limit; coil inductance and sensor noise as in the spec.",
        ),
        equations=(
            "Yeh (2015) eq. 6 and 8; sec. 5, Figures 11-12 (settles within 0.3 s, peak < 2.5 A, "
            "steady < 0.1 A).",
        ),
    )


@section("disturbance", title="Disturbance rejection and axial stiffness", analyses=("disturbance",))
def _disturbance(ctx: Context) -> Body | Omit:
    if not ctx.results["budget"].pulls_one_way:
        return Omit(f"because actuator-direction fails: no operating point to reject disturbances about "
                    f"({PUSHING}).")
    d = ctx.results["disturbance"]
    rows = (
        (f"|k| at {q(d.static_frequency, 'Hz')}", q(d.static_stiffness, "N/m")),
        ("DC stiffness", "unbounded (integrator)" if d.static_unbounded else "finite"),
        ("below which |k| > 1e7 N/m", q(d.paper_stiffness_frequency, "Hz")),
        ("minimum |k| over the band", f"{q(d.minimum_stiffness, 'N/m')} at {q(d.minimum_frequency, 'Hz')}"),
        ("spin speeds", ", ".join(rpm(w) for w in d.speeds) or "-"),
        ("depends on spin speed", "yes" if d.speed_dependent else "no"),
    )
    blocks: list[Block] = [
        ctx.plot(
            "ambdesign.plots.simulate:plot_stiffness",
            d,
            limits=_reference_limits(ctx, ("static-stiffness",)),
            name="stiffness",
            caption="Dynamic axial stiffness |F/z| against frequency (the paper's Figure 13).",
        ),
        Table(("axial stiffness", "value"), rows, caption="Disturbance rejection"),
    ]
    blocks += [Note(n) for n in d.notes]
    gt = ctx.gate_table(("static-stiffness",), caption="Stiffness gate")
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=f"|k| = {q(d.static_stiffness, 'N/m', digits=3)} at {q(d.static_frequency, 'Hz', digits=3)}, "
        f"minimum {q(d.minimum_stiffness, 'N/m', digits=3)}.",
        assumptions=(
            "Linear closed loop on the design plant; the disturbance is a sinusoid injected at the "
            "coil-current command, as in the paper's measurement.",
            "With the integrator the DC stiffness is unbounded: a 'static' value is stated at a low "
            "frequency.",
            "The axial loop has no gyroscopic coupling: the same curve at every spin speed.",
        ),
        equations=(
            "Dynamic stiffness k(jω) = -k_i / T_d(jω), T_d = G / (1 + K G), the disturbance injected "
            "at the coil current and referred to a force by k_i (ambdesign.timedomain.disturbance).",
            "Yeh (2015) sec. 5, Figure 13 (static stiffness > 1e7 N/m); Schweitzer and Maslen, "
            "Magnetic Bearings (2009), sec. 7.3.",
        ),
    )


#: the gates whose limits the lift-off figure can draw
LIFTOFF_LIMITS = ("liftoff-settling", "liftoff-peak-current", "liftoff-steady-current")


def _reference_limits(ctx: Any, gate_ids: tuple[str, ...]) -> Any:
    """The limit lines the figure may draw (the paper's only on the paper's fan)."""
    from ambdesign.plots.limits import reference_limits

    return reference_limits(ctx.design, gate_ids)
