"""Lift-off and disturbance-rejection gates (paper sec. 5, Figures 11-13).

The lift-off gates read the ``liftoff`` analysis (the nonlinear simulation
with the discrete controller at the spec's sample rate,
:mod:`ambdesign.timedomain.liftoff`); they do not apply to a spec without a
``liftoff`` section. The stiffness gate reads ``disturbance``
(:mod:`ambdesign.timedomain.disturbance`).
"""

from __future__ import annotations

import math
from typing import Any

from ambdesign.gates import Measure, NotRun, because, gate
from ambdesign.gates.axial import pushing
from ambdesign.model import Design

#: Paper sec. 5: "the controller can inhibit the transiency to within 0.3 sec" [s].
PAPER_SETTLING_TIME = 0.3
#: Paper sec. 5: "the maximum coil current is less than 2.5 A" [A].
PAPER_PEAK_CURRENT = 2.5


def _cause(results: Any, limit: float) -> Measure | None:
    """A lift-off needs a pulling actuator and a stable sampled loop: the failing measure when not."""
    bad = pushing(results, limit)
    if bad is None and not results["sampled_loop"].stable:
        bad = because("closed-loop-stable", limit, "an unstable loop has no lift-off to judge")
    return bad


@gate("liftoff-settling", title="Lift-off settles in time", unit="s", sense="max")
def liftoff_settling(design: Design, results: Any) -> Measure | NotRun:
    """Settling time of the simulated lift-off into the settling band (paper: within 0.3 s)."""
    if design.liftoff is None:
        return NotRun("no liftoff: section in the spec")
    bad = _cause(results, PAPER_SETTLING_TIME)
    if bad is not None:
        return bad
    r = results["liftoff"]
    rate = f"{r.sample_rate / 1e3:g} kHz" if r.sample_rate else "continuous"
    cfg = design.gates.get("liftoff-settling")
    limit = PAPER_SETTLING_TIME if cfg is None or cfg.limit is None else cfg.limit
    travel = f"{(r.touchdown_gap - r.nominal_gap) * 1e3:.3g} mm travel"
    setup = (f"controller {rate}, reference tau {design.liftoff.time_constant * 1e3:g} ms; "
             "paper Fig. 11: within 0.3 s")
    sat = _saturation(r)
    held = f"; {sat}" if sat and not r.current_settled else ""
    if not math.isfinite(r.settling_time):
        return Measure(
            None, PAPER_SETTLING_TIME,
            f"The gap never stays within {r.settling_band:.0%} of the {travel} within the simulated "
            f"{float(r.time[-1]):g} s: the lift-off does not settle{held} ({setup}).",
        )
    if r.settling_time > limit:
        text = (f"The gap settles within {r.settling_band:.0%} of the {travel} only after "
                f"{r.settling_time * 1e3:.4g} ms, {(r.settling_time - limit) * 1e3:.4g} ms too late "
                f"({setup}).")
    else:
        text = f"The gap reaches and stays within {r.settling_band:.0%} of the {travel} ({setup})."
    return Measure(r.settling_time, PAPER_SETTLING_TIME, text)


def _saturation(r: Any) -> str:
    """How long and where the amplifier sat at its limit (empty when it never did)."""
    if r.saturated_time <= 0:
        return ""
    spans = r.saturation_intervals
    first, last = spans[0][0], spans[-1][1]
    where = (f"from {first * 1e3:.4g} to {last * 1e3:.4g} ms" if len(spans) == 1 else
             f"in {len(spans)} stretches between {first * 1e3:.4g} and {last * 1e3:.4g} ms")
    return (f"the amplifier was at its {r.current_limit:g} A limit for {r.saturated_time * 1e3:.4g} ms "
            f"({r.saturated_time / float(r.time[-1]):.0%} of the {float(r.time[-1]):.3g} s record, "
            f"{where}); the controller asked for up to {r.peak_command:.3g} A")


@gate("liftoff-peak-current", title="Lift-off peak coil current", unit="A", sense="max")
def liftoff_peak_current(design: Design, results: Any) -> Measure | NotRun:
    """Peak coil current of the lift-off (paper: below 2.5 A); saturation is reported beside it.

    The value is the coil current the simulation integrates (never above the
    amplifier's limit), not the controller's command: a command beyond the
    limit is clipped, and the time spent at the limit is said in the
    explanation (``LiftOffResult.saturated_time``, ``saturation_intervals``).
    The limit is the paper's 2.5 A whatever the amplifier's (a coil current
    cannot exceed the amplifier's limit, so that comparison could not fail);
    whether a saturated lift-off still settles is ``liftoff-settling``'s verdict.
    """
    if design.liftoff is None:
        return NotRun("no liftoff: section in the spec")
    bad = _cause(results, PAPER_PEAK_CURRENT)
    if bad is not None:
        return bad
    r = results["liftoff"]
    sat = _saturation(r)
    if sat:
        why = f"{sat}, so there the limit, not the controller, set the coil current"
    else:
        why = (f"the amplifier never reached its {r.current_limit:g} A limit (the command peaked at "
               f"{r.peak_command:.3g} A)")
    return Measure(r.peak_current, PAPER_PEAK_CURRENT,
                   f"The coil current peaked at {r.peak_current:.3g} A pulling the rotor off the stop; "
                   f"{why} (paper Fig. 12: below 2.5 A).")


@gate("liftoff-steady-current", title="Steady coil current after lift-off", unit="A", sense="max",
      severity="warning")
def liftoff_steady_current(design: Design, results: Any) -> Measure | NotRun:
    """Mean coil current over the last 10 % of the lift-off: the steady current the integrator finds.

    It exists only when the current settled (``LiftOffResult.current_settled``:
    the gap settled, the amplifier is off its limit and the current does not
    limit-cycle over the last 10 %); otherwise the value is missing and the
    explanation says what the current does instead.
    """
    from ambdesign.axial.budget import PAPER_STEADY_CURRENT

    if design.liftoff is None:
        return NotRun("no liftoff: section in the spec")
    bad = _cause(results, PAPER_STEADY_CURRENT)
    if bad is not None:
        return bad
    r = results["liftoff"]
    n_tail = "the last 10 % of the record"
    if r.current_settled:
        return Measure(
            abs(r.steady_current), PAPER_STEADY_CURRENT,
            f"The integrator settles at {r.steady_current:+.3g} A: the pull the passive forces and "
            "weight leave to the actuator at the nominal gap (paper: below 0.1 A).",
        )
    if r.steady_saturated_fraction > 0:
        what = (f"over {n_tail} the amplifier is at its {r.current_limit:g} A limit "
                f"{r.steady_saturated_fraction:.0%} of the time (mean {r.steady_current:+.3g} A): the "
                "integrator is held by the limit, not settled")
    elif r.limit_cycling:
        what = (f"over {n_tail} it still swings {r.current_ripple:.3g} A peak-to-peak (mean "
                f"{r.steady_current:+.3g} A): the loop limit-cycles")
    else:
        what = (f"the gap does not settle within the simulated {float(r.time[-1]):.3g} s (mean current "
                f"over {n_tail} {r.steady_current:+.3g} A)")
    budget = results["budget"].steady_current
    held = (f"the budget's steady current at the nominal gap is {budget:+.3g} A (steady-current)"
            if math.isfinite(budget) else "the budget finds no pulling current that holds the nominal gap")
    return Measure(
        None, PAPER_STEADY_CURRENT,
        f"No steady current exists: {what}; {held} (paper: below 0.1 A).",
    )


@gate("static-stiffness", title="Axial stiffness at the stated low frequency", unit="N/m",
      sense="min", severity="warning")
def static_stiffness(design: Design, results: Any) -> Measure:
    """Dynamic stiffness at a stated 1 Hz: with the integrator it is unbounded at DC."""
    bad = _cause(results, 1.0e7)
    if bad is not None:
        return bad
    r = results["disturbance"]
    if r.static_unbounded:
        where = (f"; it exceeds 1e7 N/m below {r.paper_stiffness_frequency:.3g} Hz"
                 if r.paper_stiffness_frequency is not None else "")
        text = (f"With the integrator the DC stiffness is unbounded (~1/f), so it is stated at "
                f"{r.static_frequency:g} Hz{where}; minimum {r.minimum_stiffness:.3g} N/m at "
                f"{r.minimum_frequency:.3g} Hz (paper: static > 1e7 N/m).")
    else:
        text = (f"Stiffness at {r.static_frequency:g} Hz; minimum {r.minimum_stiffness:.3g} N/m at "
                f"{r.minimum_frequency:.3g} Hz (paper: static > 1e7 N/m).")
    return Measure(r.static_stiffness, 1.0e7, text)
