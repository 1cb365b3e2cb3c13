"""Rotor-dynamics gates: static stability, critical-speed separation, unbalance and run-up amplitude.

- ``tilt-crossing-free``: the lowest 1x crossing of a tilt (conical) whirl
  branch in the Campbell diagram of the active model stays above rated speed
  (for the fixed-point model these are eq. 5's crossings).
- ``critical-speed-separation``: every crossing of a whirl branch with an
  excitation line in the Campbell diagram of the active model
  (:mod:`ambdesign.rotor.campbell`) keeps the API 684 separation margin from
  the operating range. Backward crossings count too (conservative: an
  isotropic rotor's unbalance does not drive them, but support anisotropy or
  a rub does).
- ``unbalance-amplitude``: the steady unbalance orbit at every clearance
  plane (:mod:`ambdesign.rotor.clearance`) stays within that plane's limit at
  rated speed and over the operating range outside the transient resonances
  the run-up passes (:func:`ambdesign.rotor.unbalance.transient_bands`). The
  value is the binding plane's orbit, the plane where orbit / limit is
  largest, and the limit is that plane's.
- ``runup-amplitude``: with the spec's run-up acceleration the peak during
  the run-up and the dwell at rated speed stays within each plane's radial
  clearance (no contact, the paper's criterion for an accepted resonance;
  see :func:`ambdesign.rotor.runup.runup_limits`), binding plane as above. This is the
  gate that checks the paper's "as long as the rotor accelerates fast
  enough" when the crossing-free tilt gate is relaxed.

Every gate here fails with "rotor unstable (see static-stability)" when the
rotor is statically unstable (:mod:`ambdesign.gates.stiffness`). Each
explanation follows the outcome: a failing gate says what fails and by
how much; the fixed-point model is named as an assumption when it is used.
"""

from __future__ import annotations

import math
from typing import Any

from ambdesign.gates import Measure, NotRun, because, gate
from ambdesign.gates.stiffness import UNSTABLE, assumption, limit_of, unstable
from ambdesign.gates.stiffness import rpm_text as _rpm
from ambdesign.gates.stiffness import um_text as _um
from ambdesign.model import Design

_RPM = 60.0 / (2.0 * math.pi)


def _tilt_type(mode_type: str) -> bool:
    return mode_type.startswith(("tilt", "conical"))


@gate(
    "tilt-crossing-free",
    title="Tilt whirl never crosses 1x up to rated speed",
    unit="rad/s",
    sense="min",
)
def tilt_crossing_free(design: Design, results: Any) -> Measure:
    """Lowest 1x crossing of a tilt (conical) whirl branch in the active model's Campbell diagram >= rated."""
    rated = design.rotor.rated_speed
    bad = unstable(results, rated, "whirl crossing")
    if bad is not None:
        return bad
    c = results["campbell"]
    cross = [cs for cs in c.critical(harmonic=1.0) if _tilt_type(cs.mode_type)]
    top = float(c.speed[-1])
    limit = limit_of(design, "tilt-crossing-free", rated)
    kind = "tilt" if c.assembly == "fixed-point" else "conical"
    if not cross:
        value = top
        if top >= limit:
            text = f"No {kind} whirl branch crosses 1x up to {_rpm(top)} ({c.assembly} model's Campbell)."
        else:
            text = f"The Campbell diagram ends at {_rpm(top)}, below {_rpm(limit)}: crossing-free not shown."
    else:
        first = cross[0]
        value = first.speed
        listed = ", ".join(f"{cs.branch} at {_rpm(cs.speed)}" for cs in cross)
        if value >= limit:
            text = f"The first {kind} crossing of 1x is above {_rpm(limit)}: {listed} ({c.assembly} model)."
        else:
            text = (
                f"{len([x for x in cross if x.speed < limit])} {kind} crossing(s) of 1x below {_rpm(limit)}, "
                "the "
                f"first {_rpm(limit - value)} below: {listed} ({c.assembly} model's Campbell diagram)."
            )
    return Measure(value, rated, text + assumption(results))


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
    if not results["static_stability"].stable:
        from ambdesign.rotor.campbell import required_margin

        # no crossing to take it from: API 684's margin for the rotor's damping (AF = 1 / (2 zeta))
        zeta = design.rotor.damping_ratio
        amplification = 1.0 / (2.0 * zeta) if zeta > 0 else math.inf
        bad = unstable(results, required_margin(amplification, below=False), "critical speed")
        if bad is not None:
            return bad
    lo, hi = c.operating_range
    span = f"{lo * _RPM:,.0f}-{hi * _RPM:,.0f} rpm"
    if not c.critical_speeds:
        return Measure(
            math.inf,
            0.0,
            f"No whirl branch crosses an excitation line up to {_rpm(float(c.speed[-1]))} "
            f"({c.assembly} model).{assumption(results)}",
        )

    def required(cs: Any) -> float:
        return float(cs.required_margin if override is None else override)

    worst = min(c.critical_speeds, key=lambda cs: cs.margin - required(cs))
    short = [cs for cs in c.critical_speeds if cs.margin < required(cs)]
    inside = sum(1 for cs in c.critical_speeds if cs.margin < 0)
    af = (
        "undamped"
        if not math.isfinite(worst.amplification_factor)
        else f"AF {worst.amplification_factor:.1f}"
    )
    head = (
        f"{worst.branch} x{worst.harmonic:g} at {_rpm(worst.speed)} ({af}): margin {worst.margin:+.1%} "
        f"from the operating range {span} against {required(worst):.0%} required"
    )
    if short:
        text = (
            f"{len(short)} of {len(c.critical_speeds)} critical speed(s) short of the API 684 margin "
            f"({inside} inside the range); worst {head}, short by {required(worst) - worst.margin:.1%}"
        )
    else:
        text = f"All {len(c.critical_speeds)} critical speed(s) keep the API 684 margin; closest {head}"
    return Measure(worst.margin, worst.required_margin, f"{text} ({c.assembly} model).{assumption(results)}")


def _clearance(design: Design, name: str) -> str:
    """``II top (z = 28.07 mm, rotor.clearances)``: a clearance plane and which clearance it is."""
    from ambdesign.rotor.clearance import clearances

    for c in clearances(design):
        if c.name == name:
            return f"{name} (z = {c.z * 1e3:.4g} mm, {c.source})"
    return name


def _planes_text(names: tuple[str, ...], orbits: Any, limits: Any) -> str:
    """``II bottom 116 of 516 um, II top 109 of 516 um``: every clearance plane's orbit against its limit."""
    return ", ".join(
        f"{n} {_um(float(x))} of {_um(float(lim))}" for n, x, lim in zip(names, orbits, limits, strict=True)
    )


@gate(
    "unbalance-amplitude",
    title="Steady unbalance amplitude within the vibration limit",
    unit="m",
    sense="max",
)
def unbalance_amplitude(design: Design, results: Any) -> Measure:
    """Steady orbit at every clearance plane against that plane's limit; the binding plane is reported."""
    limit = design.rotor.vibration_limit
    bad = unstable(results, limit, "steady unbalance amplitude")
    if bad is not None:
        return bad
    u = results["unbalance"]
    lim = u.limit  # the binding plane's (the spec's gate limit at every plane when it sets one)
    bands = ", ".join(f"{a * _RPM:,.0f}-{b * _RPM:,.0f} rpm" for a, b in u.excluded)
    skip = f"; transient resonance band(s) {bands} left to the run-up gate" if bands else ""
    planes = _planes_text(u.plane_names, u.plane_worst, u.plane_limits)
    where = (
        f"at clearance {_clearance(design, u.worst_plane)} at {_rpm(u.worst_speed)} ({_um(u.at_rated)} there "
        "at rated speed; "
        f"every plane: {planes}){skip}"
    )
    if u.worst <= lim:
        text = f"Binding orbit {_um(u.worst)} {where}, within {_um(lim)}."
    else:
        text = f"Steady orbit {_um(u.worst)} exceeds {_um(lim)} by {_um(u.worst - lim)} {where}."
    return Measure(u.worst, lim, text + assumption(results))


@gate(
    "runup-amplitude",
    title="Run-up through resonance stays within the clearance",
    unit="m",
    sense="max",
)
def runup_amplitude(design: Design, results: Any) -> Measure | NotRun:
    """Run-up peak at every clearance plane against its clearance; the binding plane is reported."""
    r = results["runup"]
    if not r.stable:
        if r.acceleration is None and not design.runup:
            return because("static-stability", r.limit, f"no run-up passes {UNSTABLE}")
        return because("static-stability", r.limit, f"{UNSTABLE} has no run-up peak")
    m = r.minimum  # searched only when the sentence is written (DeferredMinimum): no verdict reads it

    def need() -> str:
        if not math.isfinite(m.acceleration):
            return "no acceleration in the search range keeps it"
        if m.acceleration <= 0.0 and not math.isfinite(m.maximum):
            # no search (runup.minimum_acceleration): the quasi-static peak is within the limit
            return "needs no minimum acceleration (the quasi-static run-up stays within every clearance)"
        # the passing end of the search's bracket, rounded outwards so that the printed value passes
        return f"needs >= {math.ceil(m.acceleration):,.0f} rad/s^2" + (
            f" and <= {math.floor(m.maximum):,.0f} rad/s^2" if math.isfinite(m.maximum) else ""
        )

    if r.acceleration is None:
        crossed = [
            cs
            for cs in results["campbell"].critical_speeds
            if cs.unbalance_excited and cs.speed < design.rotor.rated_speed
        ]
        if not crossed:
            return NotRun(
                "no runup: acceleration or motor torque in the spec, and no unbalance-excited "
                "critical speed below rated speed to pass"
            )
        first = crossed[0]
        return Measure(
            None,
            r.limit,
            lambda: (
                f"Not run: the run-up passes {first.branch} at {_rpm(first.speed)} but the spec "
                f"gives no runup acceleration or motor torque; within every clearance it {need()}."
            ),
        )
    lim = r.limit  # the binding plane's (the spec's gate limit at every plane when it sets one)
    planes = _planes_text(r.plane_names, r.plane_peaks, r.plane_limits)
    at = (
        f"At {r.acceleration:,.4g} rad/s^2 (0 to rated in {r.duration:.2g} s) the binding peak is "
        f"{_um(r.peak_displacement)} at clearance {_clearance(design, r.peak_plane)} near "
        f"{_rpm(r.peak_speed)} "
        f"(tilt {r.peak_tilt * 1e3:.3g} mrad; every plane: {planes})"
    )
    note = assumption(results)
    if r.peak_displacement <= lim:
        return Measure(r.peak_displacement, lim, lambda: f"{at}, within {_um(lim)}; it {need()}." + note)
    return Measure(
        r.peak_displacement,
        lim,
        lambda: (
            f"{at}, {_um(r.peak_displacement - lim)} beyond {_um(lim)}; within every clearance it "
            f"{need()}." + note
        ),
    )
