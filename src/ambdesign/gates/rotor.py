"""Rotor-dynamics gates: critical-speed separation, unbalance amplitude, run-up amplitude.

- ``critical-speed-separation``: every crossing of a whirl branch with an
  excitation line (:mod:`ambdesign.rotor.campbell`) keeps the API 684 separation
  margin from the operating range. Backward crossings count too
  (conservative: an isotropic rotor's unbalance does not drive them, but
  support anisotropy or a rub does).
- ``unbalance-amplitude``: the steady unbalance response at the checked
  planes stays within ``Rotor.vibration_limit`` at rated speed and over the
  operating range outside the transient resonances the run-up passes
  (:func:`ambdesign.rotor.unbalance.transient_bands`).
- ``runup-amplitude``: with the spec's run-up acceleration the peak during
  the run-up and the dwell at rated speed stays within the run-up limit
  (default the radial bearing gap: no contact, the paper's criterion for an
  accepted resonance; see :func:`ambdesign.rotor.runup.runup_limit`). This is the
  gate that checks the paper's "as long as the rotor accelerates fast
  enough" when the crossing-free tilt gate is relaxed.
"""

from __future__ import annotations

import math
from typing import Any

from ambdesign.gates import Measure, gate
from ambdesign.model import Design

_RPM = 60.0 / (2.0 * math.pi)


def _um(x: float) -> str:
    return f"{x * 1e6:,.0f} um" if math.isfinite(x) else "inf"


@gate(
    "critical-speed-separation",
    title="Critical speeds keep the API 684 separation margin",
    unit="1",
    sense="min",
)
def critical_speed_separation(design: Design, results: Any) -> Measure:
    c = results["campbell"]
    cfg = design.gates.get("critical-speed-separation")
    override = cfg.limit if cfg is not None else None
    lo, hi = c.operating_range
    span = f"{lo * _RPM:,.0f}-{hi * _RPM:,.0f} rpm"
    if not c.critical_speeds:
        return Measure(
            math.inf,
            0.0,
            f"No whirl branch crosses an excitation line up to {c.speed[-1] * _RPM:,.0f} rpm.",
        )

    def shortfall(cs: Any) -> float:
        req = cs.required_margin if override is None else override
        return float(cs.margin - req)

    worst = min(c.critical_speeds, key=shortfall)
    inside = sum(1 for cs in c.critical_speeds if cs.margin < 0)
    af = (
        "undamped"
        if not math.isfinite(worst.amplification_factor)
        else f"AF {worst.amplification_factor:.1f}"
    )
    return Measure(
        worst.margin,
        worst.required_margin,
        f"Worst: {worst.branch} x{worst.harmonic:g} at {worst.speed * _RPM:,.0f} rpm ({af}), "
        f"margin {worst.margin:+.1%} from the operating range {span}; "
        f"{len(c.critical_speeds)} critical speed(s), {inside} inside the range (API 684).",
    )


@gate(
    "unbalance-amplitude",
    title="Steady unbalance amplitude within the vibration limit",
    unit="m",
    sense="max",
)
def unbalance_amplitude(design: Design, results: Any) -> Measure:
    u = results["unbalance"]
    bands = ", ".join(f"{a * _RPM:,.0f}-{b * _RPM:,.0f} rpm" for a, b in u.excluded)
    skip = f"; transient resonance band(s) {bands} left to the run-up gate" if bands else ""
    return Measure(
        u.worst,
        design.rotor.vibration_limit,
        f"Largest steady amplitude {_um(u.worst)} at plane {u.worst_plane} at "
        f"{u.worst_speed * _RPM:,.0f} rpm ({_um(u.at_rated)} at rated speed){skip}.",
    )


@gate(
    "runup-amplitude",
    title="Run-up through resonance stays within the clearance",
    unit="m",
    sense="max",
)
def runup_amplitude(design: Design, results: Any) -> Measure | None:
    r = results["runup"]
    m = r.minimum
    need = (
        "no acceleration in the search range keeps it"
        if not math.isfinite(m.acceleration)
        else f"needs >= {m.acceleration:,.0f} rad/s^2"
        + (f" and <= {m.maximum:,.0f} rad/s^2" if math.isfinite(m.maximum) else "")
    )
    if r.acceleration is None:
        crossed = [
            cs
            for cs in results["campbell"].critical_speeds
            if cs.unbalance_excited and cs.speed < design.rotor.rated_speed
        ]
        if not crossed:
            return None
        return Measure(
            math.nan,
            r.limit,
            f"The run-up passes {crossed[0].branch} at {crossed[0].speed * _RPM:,.0f} rpm but the spec "
            f"gives no runup acceleration or motor torque; within {_um(r.limit)} it {need}.",
        )
    return Measure(
        r.peak_displacement,
        r.limit,
        f"At {r.acceleration:,.4g} rad/s^2 (0 to rated in {r.duration:.2g} s) the peak is "
        f"{_um(r.peak_displacement)} at plane {r.peak_plane} near {r.peak_speed * _RPM:,.0f} rpm "
        f"(tilt {r.peak_tilt * 1e3:.3g} mrad); within {_um(r.limit)} it {need}.",
    )
