"""Axial-controller gates: nominal stability, margins, recovery and robust stability.

They read the analyses ``controller`` (:mod:`ambdesign.control.ltr`, the LQG/LTR
design at the spec's bandwidth) and ``robust`` (:mod:`ambdesign.control.robust`,
the small-gain test of the paper's eq. 11).
"""

from __future__ import annotations

import math
from typing import Any

from ambdesign.gates import Measure, gate
from ambdesign.model import Design

#: Default smallest gain margin, as a factor in either direction (6 dB).
GAIN_MARGIN = 2.0
#: Default smallest phase margin [rad] (30 deg).
PHASE_MARGIN = math.radians(30.0)


@gate("closed-loop-stable", title="Nominal closed loop stable", unit="1/s", sense="max")
def closed_loop_stable(design: Design, results: Any) -> Measure:
    c = results["controller"]
    worst = float(max(p.real for p in c.closed_loop_poles))
    return Measure(
        worst,
        0.0,
        f"the slowest closed-loop pole of the {c.bandwidth:g} Hz LQG/LTR design on the nominal "
        f"plant has real part {worst:,.4g} 1/s (stable when < 0).",
    )


@gate("gain-margin", title="Gain margin, both directions (factor)", unit="1", sense="min")
def gain_margin(design: Design, results: Any) -> Measure:
    c = results["controller"]
    up, low = c.gain_margin_upper, c.gain_margin_lower
    value = min(up, 1.0 / low if low > 0 else math.inf)
    return Measure(
        value,
        GAIN_MARGIN,
        f"the open-loop unstable plant stays stable for loop gains x{low:.3g} to x{up:.3g} "
        f"({20 * math.log10(low) if low > 0 else -math.inf:.1f} dB to "
        f"+{20 * math.log10(up) if math.isfinite(up) else math.inf:.1f} dB); the gate takes the "
        "nearer edge.",
    )


@gate("phase-margin", title="Phase margin", unit="rad", sense="min")
def phase_margin(design: Design, results: Any) -> Measure:
    c = results["controller"]
    return Measure(
        c.phase_margin,
        PHASE_MARGIN,
        f"phase margin {c.phase_margin_deg:.1f} deg at the {c.crossover:.0f} Hz loop crossover "
        f"(target loop crosses at {c.target_crossover:.0f} Hz).",
    )


@gate(
    "peak-sensitivity",
    title="Peak sensitivity (ISO 14839-3 zone)",
    unit="1",
    sense="max",
)
def peak_sensitivity(design: Design, results: Any) -> Measure:
    c = results["controller"]
    db = 20 * math.log10(c.peak_sensitivity)
    ab, bc, cd = c.sensitivity_zone_limits
    return Measure(
        c.peak_sensitivity,
        ab,  # ISO 14839-3 A/B: newly commissioned machines

        f"max |S| = {c.peak_sensitivity:.3g} ({db:.1f} dB) at {c.peak_sensitivity_frequency:.0f} Hz: "
        f"ISO 14839-3 zone {c.sensitivity_zone} (A/B {ab:g}, B/C {bc:g}, C/D {cd:g}).",
    )


@gate("recovery-error", title="LTR recovery error at crossover", unit="1", sense="max")
def recovery_error(design: Design, results: Any) -> Measure:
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
def robust_stability(design: Design, results: Any) -> Measure | None:
    r = results["robust"]
    if not r.available or r.test is None:
        return None
    t = r.test
    ratio = float(t.ratio[0])
    source = "measured response" if r.error.source == "measured" else "structural modes"
    sf = f" x {r.safety_factor:g} safety factor" if r.safety_factor != 1 else ""
    if not bool(t.stable[0]):
        return Measure(
            0.0,
            1.0,
            f"the {r.bandwidth:g} Hz design does not stabilise the nominal plant: the small-gain "
            "test does not apply.",
        )
    return Measure(
        ratio,
        1.0,
        f"at a designated {r.bandwidth:g} Hz, min 1 / (|dG|{sf} |K S|) = {ratio:.3f} at "
        f"{float(t.worst_frequency[0]):.0f} Hz against the {source} (> 1 passes).",
    )
