"""Axial-controller gates: the plant's consistency, nominal stability, margins, recovery, robustness.

``plant-consistency`` (a warning) asks whether the identified model the
controller may be designed on still describes the rotor the spec states
(:func:`ambdesign.axial.plant.consistency`).

Stability, margins and peak sensitivity judge the loop that will run, the
analysis ``sampled_loop`` (:mod:`ambdesign.control.digital`: the exported discrete
controller, the computation delay and the ZOH-sampled plant with its coil); the
continuous figures of ``controller`` (:mod:`ambdesign.control.ltr`) stand beside them
in each explanation. ``robust`` (:mod:`ambdesign.control.robust`) is the small-gain
test of the paper's eq. 11.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

# the margin limits are the sampled loop's own (the sweep and the passing-rate search use them too)
from ambdesign.control.sampled_loop import DELAY_MARGIN_SAMPLES, GAIN_MARGIN, PHASE_MARGIN
from ambdesign.gates import Measure, NotRun, because, gate
from ambdesign.model import Design


def _gm(up: float, low: float) -> str:
    """``x0.4 to x2.3 (-8.0 dB to +7.1 dB)``; an edge without a crossover is unbounded (no number)."""
    lo = f"x{low:.3g} ({20 * math.log10(low):.1f} dB)" if low > 0 else "x0 (unbounded)"
    hi = f"x{up:.4g} (+{20 * math.log10(up):.1f} dB)" if math.isfinite(up) else "unbounded"
    return f"{lo} to {hi}"


def _where(s: Any) -> str:
    d = f"{s.delay} sample{'s' if s.delay != 1 else ''} of delay"
    return f"the sampled loop ({s.sample_rate / 1e3:g} kHz, {d}, ZOH plant: {s.plant_note})"


def _unstable(s: Any, what: str, limit: float) -> Measure:
    """A margin of an unstable sampled loop: it does not exist, because closed-loop-stable fails."""
    return because("closed-loop-stable", limit, f"an unstable loop has no {what}")


def _fix(design: Design, s: Any, gate_id: str, value: float, default: float) -> str:
    """The checked remedy of a stable sampled loop whose margin ``value`` is short (empty when it is not).

    The remedy is the sampled loop's own search (:meth:`ambdesign.control.digital.SampledLoop.remedy`):
    the rate or bandwidth it names was evaluated and has the default gain and phase margins.
    That passes this gate only when its limit is no stricter than the default (a spec or a
    CI policy can tighten it), so under a stricter limit nothing is printed as a fix.
    """
    cfg = design.gates.get(gate_id)
    limit = default if cfg is None or cfg.limit is None else cfg.limit
    if value >= limit:
        return ""
    if limit > default:
        return (f"; no remedy the tool could check: its search judges the default {default:.4g}, "
                f"below this gate's limit {limit:.4g}")
    fix = s.remedy()
    return f"; {fix}" if fix else ""


def _design_name(c: Any) -> str:
    bw = getattr(c, "bandwidth", None)
    return f"the {bw:g} Hz LQG/LTR design" if bw else "the given controller"


@gate("plant-consistency", title="Identified plant agrees with the physics and FRF", unit="1",
      sense="max", severity="warning")
def plant_consistency(design: Design, results: Any) -> Measure | NotRun:
    """The identified model (eq. 10) against the spec's physics (eq. 8) and the measured response.

    Value: the largest comparison as a fraction of its tolerance (1 = at it):
    the static gain ``k_i / (k_s + k_p)`` within a factor 1.5 either way, the
    unstable pole ``sqrt((k_s + k_p) / m)`` within sqrt(1.5) = 1.22 (one
    factor 1.5 on ``k_s + k_p``, the least certain input), the measured
    response within a median 10 % over its lowest decade, below the
    structural modes (``ambdesign.axial.plant.consistency``; docs/axial.md
    says why). Not run without ``plant.identified``.
    """
    from ambdesign.axial.plant import consistency

    p = results["plant"]
    if p.identified is None:
        return NotRun("no plant.identified in the spec: the physics model is the only plant")
    frf = results["frf"]
    have = frf is not None and frf.available
    c = consistency(p, frf.frequency if have else None, frf.response if have else None)
    usage = c.usage
    value = None if c.pole_mismatch else max(usage.values())  # None: no factor measures a missing pole
    return Measure(value, 1.0, lambda: _consistency_text(design, p, c))


def _factor(ratio: float) -> str:
    """A ratio as a signed percentage (0.751 -> "-24.9 %")."""
    return f"{(ratio - 1) * 100:+.1f} %"


def _consistency_text(design: Design, p: Any, c: Any) -> str:
    """The sentence of ``plant-consistency``: each comparison, in detail where it disagrees."""
    from pathlib import Path

    usage = c.usage
    bad = {k for k, u in usage.items() if u > 1.0} | ({"pole"} if c.pole_mismatch else set())
    m, ki, kt = c.mass, c.current_gain, c.total_stiffness
    parts = []
    gain = f"static gain {_factor(c.gain_ratio)} (x{c.gain_tolerance:.3g} allowed)"
    if "gain" in bad:
        gain = (f"static gain |G(0)| {c.identified_dcgain:.4g} m/A identified against k_i / (k_s + k_p) = "
                f"{ki:.4g} / {kt:,.0f} = {c.physics_dcgain:.4g} m/A, {_factor(c.gain_ratio)}, beyond the "
                f"x{c.gain_tolerance:.3g} allowed (the spec's k_i would need k_s + k_p = "
                f"{c.implied_stiffness:,.0f} N/m)")
    parts.append(gain)
    if c.pole_mismatch:
        has, lacks = (("the identified model", "the physics") if c.identified_pole is not None
                      else ("the physics", "the identified model"))
        parts.append(f"{has} has an unstable pole and {lacks} none (k_s + k_p = {kt:,.0f} N/m)")
    elif c.pole_ratio is not None:
        pole = f"unstable pole {_factor(c.pole_ratio)} (x{c.pole_tolerance:.3g} allowed)"
        if "pole" in bad:
            pole = (f"unstable pole {c.identified_pole:.4g} rad/s identified against sqrt((k_s + k_p) / m) "
                    f"= sqrt({kt:,.0f} N/m / {m:.4g} kg) = {c.physics_pole:.4g} rad/s, "
                    f"{_factor(c.pole_ratio)}, beyond the x{c.pole_tolerance:.3g} allowed")
            if c.implied_mass is not None:
                pole += f" (with the spec's k_s + k_p it implies m = {c.implied_mass:.3g} kg)"
        parts.append(pole)
    if c.frf_difference is not None:
        name = Path(design.measured.frf).name if design.measured.frf else "the measured response"
        frf = (f"measured response {name}: median {c.frf_difference:.1%} over its lowest decade "
               f"({c.frf_tolerance:.0%} allowed; the physics plant {c.frf_physics_difference:.1%})")
        parts.append(frf)
    used = "the design plant" if p.source == "identified" else "not the design plant: plant.source is physics"
    names = {"gain": "static gain", "pole": "unstable pole", "frf": "measured response"}
    if not bad:
        head = f"The identified model ({used}) agrees with the spec's physics"
        if c.frf_difference is not None:
            head += " and the measured response"
        return f"{head}: " + ", ".join(parts) + "."
    what = " and ".join(names[k] for k in ("gain", "pole", "frf") if k in bad)
    head = (f"The identified model ({used}) DISAGREES with the spec ({what}): it describes another "
            "rotor than the spec's (identify this rotor again, `ambdesign fit`, or check the spec's "
            "mass and stiffnesses)")
    if "frf" not in bad and c.frf_difference is not None:
        head += ("; the measured response agrees with the identified model, so it describes that other "
                 "rotor too")
    return f"{head}; " + "; ".join(parts) + "."


@gate("closed-loop-stable", title="Sampled closed loop stable", unit="1/s", sense="max")
def closed_loop_stable(design: Design, results: Any) -> Measure:
    c, s = results["controller"], results["sampled_loop"]
    cont = s.continuous["slowest_pole"]
    beside = (f"; the continuous loop's slowest pole has real part {cont:,.4g} 1/s"
              if math.isfinite(cont) else "")
    if not s.stable:
        return Measure(
            s.decay_rate, 0.0,
            f"{_design_name(c)} at {s.sample_rate / 1e3:g} kHz: {_where(s)} is UNSTABLE, largest "
            f"closed-loop pole magnitude {s.radius:.4f} (> 1, ln|z| fs = {s.decay_rate:,.4g} 1/s)"
            f"{beside}; {s.remedy()}.",
        )
    return Measure(
        s.decay_rate, 0.0,
        f"{_where(s)}: largest closed-loop pole magnitude {s.radius:.5f}, i.e. real part "
        f"ln|z| fs = {s.decay_rate:,.4g} 1/s (stable when < 0){beside}.",
    )


@gate("gain-margin", title="Gain margin, both directions (factor)", unit="1", sense="min")
def gain_margin(design: Design, results: Any) -> Measure:
    s = results["sampled_loop"]
    if not s.stable:
        return _unstable(s, "gain margin", GAIN_MARGIN)
    up, low = s.gain_margin_upper, s.gain_margin_lower
    value = min(up, 1.0 / low if low > 0 else math.inf)
    cu, cl = s.continuous["gain_margin_upper"], s.continuous["gain_margin_lower"]
    beside = f"; continuous loop {_gm(cu, cl)}" if math.isfinite(cl) else ""
    why = ""
    if not math.isfinite(up):
        why = " (no phase crossover above gain 1 up to Nyquist)"
    return Measure(
        value, GAIN_MARGIN,
        f"{_where(s)} stays stable for loop gains {_gm(up, low)}{why}{beside}; the gate takes "
        f"the nearer edge{_fix(design, s, 'gain-margin', value, GAIN_MARGIN)}.",
    )


@gate("phase-margin", title="Phase margin", unit="rad", sense="min")
def phase_margin(design: Design, results: Any) -> Measure:
    s = results["sampled_loop"]
    if not s.stable:
        return _unstable(s, "phase margin", PHASE_MARGIN)
    cpm = s.continuous["phase_margin"]
    beside = (f"; continuous loop {math.degrees(cpm):.1f} deg at {s.continuous['crossover']:.0f} Hz"
              if math.isfinite(cpm) else "")
    return Measure(
        s.phase_margin, PHASE_MARGIN,
        f"{_where(s)}: phase margin {math.degrees(s.phase_margin):.1f} deg at the "
        f"{s.crossover:.0f} Hz crossover{beside}"
        f"{_fix(design, s, 'phase-margin', s.phase_margin, PHASE_MARGIN)}.",
    )


@gate("delay-margin", title="Delay margin (one more sample)", unit="s", sense="min")
def delay_margin(design: Design, results: Any) -> Measure:
    s = results["sampled_loop"]
    limit = DELAY_MARGIN_SAMPLES * s.sample_period
    if not s.stable:
        return _unstable(s, "delay margin", limit)
    cdm = s.continuous["delay_margin"]
    beside = f"; continuous loop {cdm * 1e6:.4g} us" if math.isfinite(cdm) else ""
    return Measure(
        s.delay_margin, limit,
        f"{_where(s)} tolerates {s.delay_margin * 1e6:.4g} us ({s.delay_margin * s.sample_rate:.3g} "
        f"samples) of added delay before it destabilises (phase margin / crossover); the limit is "
        f"one more sample than assumed{beside}.",
    )


@gate(
    "peak-sensitivity",
    title="Peak sensitivity (ISO 14839-3 zone)",
    unit="1",
    sense="max",
)
def peak_sensitivity(design: Design, results: Any) -> Measure:
    s = results["sampled_loop"]
    ab, bc, cd = design.controller.sensitivity_zones
    if not s.stable:
        return _unstable(s, "peak sensitivity", ab)
    db = 20 * math.log10(s.peak_sensitivity)
    cps = s.continuous["peak_sensitivity"]
    beside = f"; continuous loop {cps:.4g}" if math.isfinite(cps) else ""
    return Measure(
        s.peak_sensitivity,
        ab,  # ISO 14839-3 A/B: newly commissioned machines
        f"{_where(s)}: max |S| = {s.peak_sensitivity:.4g} ({db:.1f} dB) at "
        f"{s.peak_sensitivity_frequency:.0f} Hz: ISO 14839-3 zone {s.sensitivity_zone} "
        f"(A/B {ab:g}, B/C {bc:g}, C/D {cd:g}){beside}.",
    )


@gate("numerical-validity", title="Design numerically reliable", unit="1", sense="max")
def numerical_validity(design: Design, results: Any) -> Measure | NotRun:
    from ambdesign.control.ltr import SEPARATION_TOLERANCE

    c = results["controller"]
    err = getattr(c, "separation_error", None)
    if err is None:
        return NotRun(
            f"controller.type {design.controller.type!r}: a given controller has no LQG regulator "
            "and filter whose poles the closed loop must contain"
        )
    verdict = "" if err <= SEPARATION_TOLERANCE else "NUMERICALLY UNRELIABLE: "
    return Measure(
        err, SEPARATION_TOLERANCE,
        f"{verdict}the closed-loop poles of {_design_name(c)} (q = {c.recovery:.3g}) contain the "
        f"separation-principle regulator and filter poles to a relative {err:.2g} (exact "
        f"arithmetic: 0); eigenvector condition of the closed loop {c.eigenvector_condition:.3g}, "
        f"pole magnitudes {np.min(np.abs(c.separation_poles)):.3g} to "
        f"{np.max(np.abs(c.separation_poles)):.3g} rad/s.",
    )


@gate("recovery-error", title="LTR recovery error at crossover", unit="1", sense="max")
def recovery_error(design: Design, results: Any) -> Measure | NotRun:
    if design.controller.type != "ltr":
        return NotRun(
            f"controller.type {design.controller.type!r}: a given controller has no loop-transfer recovery"
        )
    c = results["controller"]
    how = "chosen automatically" if c.recovery_automatic else "from the spec"
    return Measure(
        c.recovery_error,
        design.controller.recovery_error,
        f"|G_KF - G K| / |G_KF| = {c.recovery_error:.3g} at the target crossover "
        f"{c.target_crossover:.0f} Hz with q = {c.recovery:.3g} ({how}).",
    )


@gate(
    "robust-stability",
    title="Small-gain robust stability (eq. 11)",
    unit="1",
    sense="min",
)
def robust_stability(design: Design, results: Any) -> Measure | NotRun:
    r = results["robust"]
    if not r.available or r.test is None:
        return NotRun(
            "no modelling error to test against: the spec gives neither measured.frf "
            "nor plant.structural_modes"
        )
    t = r.test
    ratio = float(t.ratio[0])
    source = "measured response" if r.error.source == "measured" else "structural modes"
    sf = f" x {r.safety_factor:g} safety factor" if r.safety_factor != 1 else ""
    who = (f"the {r.bandwidth:g} Hz design" if math.isfinite(r.bandwidth) else "the given controller")
    if not results["sampled_loop"].stable:
        return because("closed-loop-stable", 1.0, "the small-gain test needs a stable nominal loop")
    if not bool(t.stable[0]):
        return Measure(
            None,
            1.0,
            f"{who} does not stabilise the nominal plant: the small-gain test does not apply.",
        )
    at = f"at a designated {r.bandwidth:g} Hz" if math.isfinite(r.bandwidth) else "for the given controller"
    ev = r.evidence
    if ev is not None and not ev.ok:
        return Measure(
            None, 1.0,
            f"{at}, the small-gain test cannot pass on this evidence: {ev.problem()} ({ev.summary()}); "
            f"on the data it has, min 1 / (|dG|{sf} |K S|) = {ratio:.3f}.",
        )
    band = f" ({ev.summary()})" if ev is not None else ""
    return Measure(
        ratio,
        1.0,
        f"{at}, min 1 / (|dG|{sf} |K S|) = {ratio:.3f} at "
        f"{float(t.worst_frequency[0]):.0f} Hz against the {source} (> 1 passes){band}.",
    )
