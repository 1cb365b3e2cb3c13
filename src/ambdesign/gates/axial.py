"""Gates on the axial budget: direction of pull, steady current, coil power, headroom.

Default limits and why:

- ``actuator-direction`` (error): the pull the actuator must exert at the
  nominal gap is >= 0 N. The bearing can only pull the rotor down (eq. 6 is
  a square); a negative value means no current holds the rotor.
- ``current-headroom`` (error): at least half of the amplifier's current
  range is left for control after the steady current (lift-off in the paper
  peaks below 2.5 A, sec. 5).
- ``steady-current`` (warning): |i| <= 0.1 A, the paper's measured steady
  current ("less than 0.1 A", sec. 5), the point of a semi-active bearing
  (almost zero levitation power). A design target, not a safety limit, hence
  a warning; the explanation says how far the nominal gap must move to meet it.
- ``coil-power`` (warning): I^2 R <= 0.5 W, about a tenth of what a
  127 mm fan draws (a few watts); the paper's claim is 14.7 % less power than
  the ball-bearing fan, so levitation must cost a small fraction of the input.
- ``zero-current-gap`` (warning): the gap where the static forces balance
  with no current, as a fraction of z0, is positive: a zero-power set-point
  exists short of contact (no value, failing, when it does not).
- The gates that need a pulling actuator (steady current, coil power,
  headroom, the lift-off and stiffness gates of :mod:`ambdesign.gates.liftoff`)
  fail ``because actuator-direction`` when it fails (:func:`pushing`).
"""

from __future__ import annotations

from typing import Any

from ambdesign.gates import Measure, because, gate
from ambdesign.model import Design

#: default limits (SI, the gates' units)
STEADY_CURRENT_LIMIT = 0.1
COIL_POWER_LIMIT = 0.5
HEADROOM_FRACTION_LIMIT = 0.5


def pushing(results: Any, limit: float) -> Measure | None:
    """The failing measure of a gate that needs a pulling actuator when it would have to push, else None.

    ``because actuator-direction fails``: no current holds the rotor at z0, so
    there is no steady current, coil power, headroom or lift-off to judge; the
    cause is explained once, in actuator-direction.
    """
    if results["budget"].pulls_one_way:
        return None
    return because("actuator-direction", limit, "no current holds a rotor the actuator would have to push")


def _limit(design: Design, gate_id: str, default: float) -> float:
    cfg = design.gates.get(gate_id)
    return default if cfg is None or cfg.limit is None else cfg.limit


@gate("actuator-direction", title="Actuator must pull, not push", unit="N", sense="min")
def actuator_direction(design: Design, results: Any) -> Measure:
    """Pull the actuator must exert at z0 (passive forces minus weight), >= 0."""
    b = results["budget"]
    if b.pulls_one_way:
        text = (
            f"The passive bearings and the weight leave {b.required_pull:.3g} N up, which the "
            f"actuator balances by pulling down (magnet bias {b.linearisation.bias_force:.3g} N, eq. 6)."
        )
    else:
        text = (
            f"The rotor needs {-b.required_pull:.3g} N of upward force, which a pulling-only "
            "actuator cannot give (eq. 6 is a square): shift force between the passive bearings."
        )
    return Measure(b.required_pull, 0.0, text)


@gate("steady-current", title="Steady coil current", unit="A", sense="max", severity="warning")
def steady_current(design: Design, results: Any) -> Measure:
    """|steady current| holding the rotor at z0 (nonlinear force law)."""
    from ambdesign.axial.budget import equilibrium_gap

    b = results["budget"]
    limit = _limit(design, "steady-current", STEADY_CURRENT_LIMIT)
    value = abs(b.steady_current)
    bad = pushing(results, STEADY_CURRENT_LIMIT)
    if bad is not None:
        return bad
    if limit == b.target_current:
        # the budget solved the same equations (its target gaps), element by element
        lo, hi = b.target_gap_range
    else:
        lo, hi = equilibrium_gap(
            design.active_bearing,
            [-limit, limit],
            required_pull=b.required_pull,
            passive_stiffness=b.passive_stiffness,
        )
    z0 = b.gap
    if value <= limit:
        text = (
            f"{b.steady_current:.3g} A holds the rotor at {z0 * 1e3:.3g} mm; the current stays within "
            f"+-{limit:.3g} A for set-points {lo * 1e3:.4g}-{hi * 1e3:.4g} mm (nonlinear eq. 6)."
        )
    else:
        target = hi if b.steady_current > 0 else lo
        text = (
            f"{b.steady_current:.3g} A holds the rotor at {z0 * 1e3:.3g} mm; moving the set-point by "
            f"{(target - z0) * 1e6:+.3g} um to {target * 1e3:.4g} mm brings it to {limit:.3g} A "
            f"(zero current at {b.zero_current_gap * 1e3:.4g} mm; paper sec. 5: below 0.1 A)."
        )
    return Measure(value, limit, text)


@gate("coil-power", title="Steady coil power I^2 R", unit="W", sense="max", severity="warning")
def coil_power(design: Design, results: Any) -> Measure:
    """Steady coil power at z0."""
    b = results["budget"]
    bad = pushing(results, COIL_POWER_LIMIT)
    if bad is not None:
        return bad
    text = (
        f"{b.steady_current:.3g} A through {b.coil_resistance:.3g} ohm dissipates "
        f"{b.coil_power:.3g} W while levitating."
    )
    return Measure(b.coil_power, COIL_POWER_LIMIT, text)


@gate("current-headroom", title="Current headroom for control", unit="1", sense="min")
def current_headroom(design: Design, results: Any) -> Measure:
    """Fraction of the amplifier current limit left after the steady current."""
    b = results["budget"]
    bad = pushing(results, HEADROOM_FRACTION_LIMIT)
    if bad is not None:
        return bad
    text = (
        f"{b.current_headroom:.3g} A of the {b.current_limit:.3g} A limit is left for control "
        f"after the steady {b.steady_current:.3g} A."
    )
    return Measure(b.headroom_fraction, HEADROOM_FRACTION_LIMIT, text)


@gate(
    "zero-current-gap",
    title="Zero-current equilibrium gap / nominal gap",
    unit="1",
    sense="min",
    severity="warning",
)
def zero_current_gap(design: Design, results: Any) -> Measure:
    """Gap where the static forces balance with no current, as a fraction of z0 (> 0: it exists)."""
    import math

    b = results["budget"]
    if not math.isfinite(b.zero_current_gap):
        return Measure(None, 0.0, "With no current the static forces balance nowhere short of contact.")
    text = (
        f"With no current the forces balance at {b.zero_current_gap * 1e3:.4g} mm, "
        f"{b.zero_current_shift * 1e6:+.3g} um from the nominal {b.gap * 1e3:.3g} mm "
        "(the passive forces following the rotor)."
    )
    return Measure(b.zero_current_gap / b.gap, 0.0, text)
