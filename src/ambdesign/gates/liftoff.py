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

from ambdesign.gates import Measure, NotRun, gate
from ambdesign.model import Design

#: Paper sec. 5: "the controller can inhibit the transiency to within 0.3 sec" [s].
PAPER_SETTLING_TIME = 0.3
#: Paper sec. 5: "the maximum coil current is less than 2.5 A" [A].
PAPER_PEAK_CURRENT = 2.5


@gate("liftoff-settling", title="Lift-off settles in time", unit="s", sense="max")
def liftoff_settling(design: Design, results: Any) -> Measure | NotRun:
    """Settling time of the simulated lift-off into the settling band (paper: within 0.3 s)."""
    if design.liftoff is None:
        return NotRun("no liftoff: section in the spec")
    r = results["liftoff"]
    rate = f"{r.sample_rate / 1e3:g} kHz" if r.sample_rate else "continuous"
    cfg = design.gates.get("liftoff-settling")
    limit = PAPER_SETTLING_TIME if cfg is None or cfg.limit is None else cfg.limit
    travel = f"{(r.touchdown_gap - r.nominal_gap) * 1e3:.3g} mm travel"
    setup = (f"controller {rate}, reference tau {design.liftoff.time_constant * 1e3:g} ms; "
             "paper Fig. 11: within 0.3 s")
    if not math.isfinite(r.settling_time):
        text = (f"The gap never stays within {r.settling_band:.0%} of the {travel} within the simulated "
                f"{float(r.time[-1]):g} s: the lift-off does not settle ({setup}).")
    elif r.settling_time > limit:
        text = (f"The gap settles within {r.settling_band:.0%} of the {travel} only after "
                f"{r.settling_time * 1e3:.4g} ms, {(r.settling_time - limit) * 1e3:.4g} ms too late "
                f"({setup}).")
    else:
        text = f"The gap reaches and stays within {r.settling_band:.0%} of the {travel} ({setup})."
    return Measure(r.settling_time, PAPER_SETTLING_TIME, text)


@gate("liftoff-peak-current", title="Lift-off peak coil current", unit="A", sense="max")
def liftoff_peak_current(design: Design, results: Any) -> Measure | NotRun:
    """Peak coil current of the lift-off (paper: below 2.5 A); when clipped, the peak command."""
    if design.liftoff is None:
        return NotRun("no liftoff: section in the spec")
    r = results["liftoff"]
    limit = min(PAPER_PEAK_CURRENT, r.current_limit)
    if r.saturated_time > 0:
        value = r.peak_command
        why = (f"the command reached {r.peak_command:.3g} A and the {r.current_limit:g} A "
               f"amplifier clipped it for {r.saturated_time * 1e3:.3g} ms")
    else:
        value = r.peak_current
        why = f"the current stayed below the {r.current_limit:g} A amplifier limit"
    return Measure(value, limit, f"Peak coil current pulling the rotor off the stop; {why} "
                                 "(paper Fig. 12: below 2.5 A).")


@gate("liftoff-steady-current", title="Steady coil current after lift-off", unit="A", sense="max",
      severity="warning")
def liftoff_steady_current(design: Design, results: Any) -> Measure | NotRun:
    """Mean current over the last 10 % of the simulated lift-off: the steady current the integrator finds."""
    from ambdesign.axial.budget import PAPER_STEADY_CURRENT

    if design.liftoff is None:
        return NotRun("no liftoff: section in the spec")
    r = results["liftoff"]
    return Measure(
        abs(r.steady_current), PAPER_STEADY_CURRENT,
        f"The integrator settles at {r.steady_current:+.3g} A: the pull the passive forces and "
        "weight leave to the actuator at the nominal gap (paper: below 0.1 A).",
    )


@gate("static-stiffness", title="Axial stiffness at the stated low frequency", unit="N/m",
      sense="min", severity="warning")
def static_stiffness(design: Design, results: Any) -> Measure:
    """Dynamic stiffness at a stated 1 Hz: with the integrator it is unbounded at DC."""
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
