"""Rigid-rotor validity gates: the shaft's bending modes against the rigid analyses.

- ``rigid-body-validity`` (error): every rotor analysis of ambdesign takes the
  rotor as a rigid body. With ``rotor.shaft`` the beam model
  (:mod:`ambdesign.rotor.bending`) checks two things: (1) the first bending
  critical speed lies above the maximum operating speed by the separation
  margin API 617 asks for its amplification factor (API 617's lateral
  analysis rule, the same as API 684 sec. 2.3 and computed by the same code as the
  ``critical-speed-separation`` gate: SM = min(26, 10 + 17 (1 - 1/(AF - 1.5)))
  %, 26 % for an undamped mode); (2) the rigid model's whirl eigenvalues at
  rest and at the maximum operating speed lie within
  :data:`RIGID_TOLERANCE` of the beam model's rigid-body eigenvalues (the
  shaft's flexibility and the stated mass properties do not move them).
  The value is the smaller excess of the two, ``min(margin - required,
  RIGID_TOLERANCE - difference)``, which must be >= 0 (the limit; a spec
  may lower it with a reason). Without ``rotor.shaft`` the gate is not run.
- ``shaft-mass-properties`` (warning): the mass, transverse and polar
  inertias of the shaft and disks against the stated ``rotor`` ones
  (relative), and their CG heights (difference over the shaft length):
  the largest within :data:`MASS_TOLERANCE`.
"""

from __future__ import annotations

from typing import Any

from ambdesign.gates import Measure, NotRun, gate
from ambdesign.gates.stiffness import limit_of
from ambdesign.gates.stiffness import rpm_text as _rpm
from ambdesign.model import Design

#: largest relative difference of a rigid-model eigenvalue from the beam model's rigid-body one:
#: a fifth of the smallest API 684 / 617 separation margin a damped mode may need (16 %, rounded
#: down), so that the rigid analyses' margins stay meaningful to about one part in five
RIGID_TOLERANCE = 0.03
#: largest relative difference between the geometry's and the stated mass properties
MASS_TOLERANCE = 0.05


def _af(c: Any) -> str:
    import math

    return "undamped" if not math.isfinite(c.amplification_factor) else f"AF {c.amplification_factor:.1f}"


@gate(
    "rigid-body-validity",
    title="Rotor rigid: first bending critical speed clear, rigid modes as the beam model's",
    unit="1",
    sense="min",
)
def rigid_body_validity(design: Design, results: Any) -> Measure | NotRun:
    b = results["bending"]
    if b.reason is not None:
        return NotRun(b.reason)
    limit = limit_of(design, "rigid-body-validity", 0.0)
    first = b.first
    top = _rpm(b.max_speed)
    rigid_excess = RIGID_TOLERANCE - b.rigid_difference
    rigid_text = (
        f"the rigid model's whirl eigenvalues differ by up to {b.rigid_difference:.2%} from the beam "
        f"model's rigid-body ones at 0 and {top} (tolerance {RIGID_TOLERANCE:.0%})"
    )
    if first is None:
        excess = rigid_excess
        bend_text = "the beam model has no forward synchronous bending critical speed"
    else:
        excess = min(first.margin - first.required_margin, rigid_excess)
        bend_text = (
            f"{first.name} forward critical at {_rpm(first.speed)} ({_af(first)}) is {first.margin:+.1%} "
            f"from the maximum operating speed {top} against {first.required_margin:.0%} required (API 617)"
        )
    shorts = []
    if first is not None and first.margin - first.required_margin < limit:
        shorts.append(f"{first.name} short of its margin by {first.required_margin - first.margin:.1%}")
    if rigid_excess < limit:
        shorts.append(f"rigid modes off by {b.rigid_difference - RIGID_TOLERANCE:.2%} beyond the tolerance")
    where = f" ({b.elements} Timoshenko elements; {b.note})"
    if shorts:
        text = f"The rigid-rotor analyses do not hold: {'; '.join(shorts)}: {bend_text}; {rigid_text}.{where}"
    else:
        text = f"The rotor is rigid for its analyses: {bend_text}; {rigid_text}.{where}"
    return Measure(excess, 0.0, text)


@gate(
    "shaft-mass-properties",
    title="Shaft and disks have the stated mass properties",
    unit="1",
    sense="max",
    severity="warning",
)
def shaft_mass_properties(design: Design, results: Any) -> Measure | NotRun:
    b = results["bending"]
    if b.reason is not None:
        return NotRun(b.reason)
    limit = limit_of(design, "shaft-mass-properties", MASS_TOLERANCE)
    name, worst = max(b.mass_differences, key=lambda kv: abs(kv[1]))
    g, s = b.geometry, b.stated
    listed = (
        f"mass {g.mass * 1e3:.4g} g (stated {s.mass * 1e3:.4g}), I_t {g.inertia_transverse:.4g} "
        f"(stated {s.inertia_transverse:.4g}) kg*m^2, I_a {g.inertia_polar:.4g} (stated "
        f"{s.inertia_polar:.4g}) kg*m^2, CG {g.cg_to_pivot * 1e3:.4g} mm (stated {s.cg_to_pivot * 1e3:.4g})"
    )
    if abs(worst) <= limit:
        text = (
            f"rotor.shaft and rotor.disks agree with the stated rotor within {abs(worst):.2%} ({name}): "
            f"{listed}."
        )
    else:
        text = (
            f"rotor.shaft and rotor.disks differ from the stated rotor by {worst:+.1%} in {name}, "
            f"{abs(worst) - limit:.1%} beyond {limit:.0%}: {listed}; the rigid analyses use the stated "
            "values."
        )
    return Measure(abs(worst), MASS_TOLERANCE, text)
