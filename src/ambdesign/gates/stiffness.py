"""Stiffness-bound gates (physics notes sec. 2; paper sec. 2 and 3).

Each compares the design's bearing totals (passive bearings plus the active
bearing's contributions) with a bound of :mod:`ambdesign.rotor.bounds`.
"""

from __future__ import annotations

import math
from typing import Any

from ambdesign.gates import Measure, gate
from ambdesign.model import Design

_RPM = 60.0 / (2.0 * math.pi)


@gate(
    "radial-resonance-free",
    title="Radial stiffness above the resonance-free bound",
    unit="N/m",
    sense="min",
)
def radial_resonance_free(design: Design, results: Any) -> Measure:
    """Total radial stiffness >= m W_r^2: no radial resonance up to rated speed (paper eq. 1-2)."""
    b = results["bounds"]
    crit = "none" if b.radial_resonance is None else f"{b.radial_resonance * _RPM:,.0f} rpm"
    return Measure(
        b.radial_stiffness,
        b.radial_resonance_free,
        f"k_r > m W_r^2 keeps the radial critical speed ({crit}) above the rated "
        f"{design.rotor.rated_speed * _RPM:,.0f} rpm (paper eq. 1).",
    )


@gate(
    "radial-unbalance",
    title="Radial stiffness meets the unbalance-amplitude bound",
    unit="N/m",
    sense="min",
)
def radial_unbalance(design: Design, results: Any) -> Measure:
    """Total radial stiffness >= m W_r^2 (1 + e/X): undamped unbalance amplitude within X at rated speed."""
    b = results["bounds"]
    return Measure(
        b.radial_stiffness,
        b.radial_unbalance,
        f"k_r >= m W_r^2 (1 + e/X) keeps the undamped unbalance amplitude at rated speed "
        f"({b.unbalance_amplitude * 1e6:,.1f} um) within {design.rotor.vibration_limit * 1e6:,.1f} um "
        "(undamped, eq. 1).",
    )


@gate("tilt-stability", title="Tilting stiffness above m g L", unit="N*m/rad", sense="min")
def tilt_stability(design: Design, results: Any) -> Measure:
    """Total tilting stiffness > m g L (paper sec. 2, after eq. 4)."""
    b = results["bounds"]
    return Measure(
        b.tilt_stiffness,
        b.tilt_stability,
        "k_t > m g L makes the tilt statically stable against gravity with the CG above O (eq. 3-4).",
    )


@gate(
    "tilt-crossing-free",
    title="Tilt whirl never crosses 1x up to rated speed",
    unit="N*m/rad",
    sense="min",
)
def tilt_crossing_free(design: Design, results: Any) -> Measure:
    """Total tilting stiffness above both crossing-free bounds (eq. 5, Figure 4): the larger is the limit."""
    b = results["bounds"]
    limit = max(b.tilt_crossing_free_forward, b.tilt_crossing_free_backward)
    parts = []
    for name, w in (("forward", b.crossing_forward), ("backward", b.crossing_backward)):
        if w is not None and w <= design.rotor.rated_speed:
            parts.append(f"{name} at {w * _RPM:,.0f} rpm")
    crossing = ", ".join(parts) if parts else "no crossing below rated speed"
    return Measure(
        b.tilt_stiffness,
        limit,
        f"Crossing-free needs {b.tilt_crossing_free_forward:.3g} (forward) and "
        f"{b.tilt_crossing_free_backward:.3g} N m/rad (backward); this design: {crossing} (eq. 5).",
    )
