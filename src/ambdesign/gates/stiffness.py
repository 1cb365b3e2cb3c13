"""Static stability and the stiffness-bound gates (physics notes sec. 2; paper sec. 2 and 3).

``static-stability``: the smallest eigenvalue of the full stiffness matrix
(:mod:`ambdesign.rotor.stability`; as the pencil ``Kc phi = lambda Mc phi``,
in 1/s^2) against zero. Every other rotor gate fails with "rotor unstable
(see static-stability)" when it fails: a divergent rotor has no steady
amplitude, no run-up peak and no meaningful critical speed. Its "Fix:"
names only remedies :mod:`ambdesign.gates.remedies` has applied to a copy of
the design and re-evaluated (written when the sentence is read, so a design
study that records verdicts only does not pay for them).

Each compares the design's bearing totals (passive bearings plus the active
bearing's contributions) with a bound of :mod:`ambdesign.rotor.bounds`: the
paper's fixed-point formulas (eq. 1-5), said so in every explanation when the
free rigid rotor is the model. ``tilt-stability`` reads the free rotor's
tilting stiffness with translation free, ``k_t - c^2 / k_r`` (the Schur
complement of :mod:`ambdesign.rotor.stability`), against m g L; the radial
gates fail with "rotor unstable (see static-stability)" when the rotor is
statically unstable. The crossing-free tilt gate takes its crossings from the
Campbell diagram (:mod:`ambdesign.gates.rotor`).
"""

from __future__ import annotations

import math
from typing import Any

from ambdesign.gates import Measure, because, gate
from ambdesign.model import Design

_RPM = 60.0 / (2.0 * math.pi)


def um_text(x: float) -> str:
    return f"{x * 1e6:,.0f} um"


def rpm_text(w: float) -> str:
    return f"{w * _RPM:,.0f} rpm"


#: what every rotor gate of a statically unstable rotor says (its ``because``: static-stability)
UNSTABLE = "a divergent rotor"


def limit_of(design: Design, gid: str, default: float) -> float:
    """The limit the framework will apply (the spec's override or the default)."""
    cfg = design.gates.get(gid)
    return default if cfg is None or cfg.limit is None else cfg.limit


def assumption(results: Any) -> str:
    """`` Assumed: fixed-point model ...`` when the fixed-point model is used, else ``""``."""
    s = results["static_stability"]
    return f" {s.note}" if s.model == "fixed-point" else ""


def unstable(results: Any, limit: float, what: str) -> Measure | None:
    """The failing measure of a dependent gate when the rotor is statically unstable, else None.

    ``because static-stability fails: a divergent rotor has no <what>``: the
    cause is explained once, in static-stability.
    """
    s = results["static_stability"]
    if s.stable:
        return None
    return because("static-stability", limit, f"{UNSTABLE} has no {what}")


@gate(
    "static-stability",
    title="Rotor statically stable (stiffness matrix positive definite)",
    unit="1/s^2",
    sense="min",
)
def static_stability(design: Design, results: Any) -> Measure:
    """Smallest eigenvalue of ``Kc phi = lambda Mc phi`` > 0 (Sylvester; :mod:`ambdesign.rotor.stability`)."""
    s = results["static_stability"]
    lam = s.smallest_eigenvalue
    free = s.model == "free"
    about = (
        f"k_t - m g L - c^2/k_r = {s.free_tilt_stiffness:.4g} N m/rad about z = "
        f"{s.coupling_free_point * 1e3:.4g} mm where the coupling c = sum k_i z_i = {s.coupling:,.4g} N/rad "
        "vanishes"
        if free and math.isfinite(s.free_tilt_stiffness)
        else ""
    )
    if s.stable:
        f = math.sqrt(lam) / (2 * math.pi)
        stable_text = (
            f"The stiffness matrix is positive definite: the softest non-spinning mode is at {f:.4g} Hz "
            f"(k_r = {s.radial_stiffness:,.0f} N/m, k_t - m g L = {s.tilt_stiffness:.4g} N m/rad"
            + (f", {about}" if about else "")
            + ")."
        )
        return Measure(lam, 0.0, stable_text + assumption(results))
    if s.cause == "negative radial stiffness":
        cause = f"the total radial stiffness k_r = {s.radial_stiffness:,.4g} N/m is not positive"
    elif s.cause == "k_t < m g L":
        cause = f"the tilting stiffness is below m g L (k_t - m g L = {s.tilt_stiffness:.4g} N m/rad)"
    else:
        cause = (
            f"the coupling outweighs k_r (k_t - m g L) although both are positive (k_r = "
            f"{s.radial_stiffness:,.0f} N/m, k_t - m g L = {s.tilt_stiffness:.4g} N m/rad): {about}"
        )
    lo, hi = s.spin_unstable_speeds
    if math.isfinite(lo):
        spin = (
            f"Spinning does not rescue it: an eigenvalue of the spinning rotor has a positive real part "
            f"from {rpm_text(lo)} to {rpm_text(hi)} (largest {s.max_real_part:.4g} 1/s)"
        )
    else:
        spin = (
            "The spinning rotor's eigenvalues have no positive real part on the speed grid: gyroscopic "
            "stabilisation, which damping in the stationary frame destroys (Kelvin-Tait-Chetaev)"
        )
    head = (
        f"Statically unstable by {lam:.4g} 1/s^2 (a divergent mode, growing as "
        f"e^(t/{1e3 / s.growth_rate:.3g} ms)): {cause}."
    )

    def text() -> str:
        # the remedies are applied to copies of the design and evaluated when the sentence is read
        from ambdesign.gates import remedies

        found = remedies.check(
            design, results, "static-stability", remedies.stability_candidates(design, results)
        )
        if found:
            fix = (
                " Fix (checked: applied to a copy of the design, static-stability passes; smallest first by "
                "the relative change of one spec value): "
                + " ".join(f"({i}) {c.text(design)}." for i, c in enumerate(found, 1))
            )
        else:
            fix = " No remedy the tool could check (radial stiffness added, a plane moved, tilt stiffness)."
        return f"{head}{fix} {spin}.{assumption(results)}"

    return Measure(lam, 0.0, text)


def _paper(results: Any) -> str:
    """How the bound relates to the model in use: the end of the gate's sentence(s)."""
    if results["static_stability"].model == "free":
        return " (the paper's fixed-point bound; the free rotor's crossings: critical-speed-separation)."
    return "." + assumption(results)


@gate(
    "radial-resonance-free",
    title="Radial stiffness above the resonance-free bound",
    unit="N/m",
    sense="min",
)
def radial_resonance_free(design: Design, results: Any) -> Measure:
    """Total radial stiffness >= m W_r^2: no radial resonance up to rated speed (paper eq. 1-2)."""
    b = results["bounds"]
    bad = unstable(results, b.radial_resonance_free, "resonance-free speed range")
    if bad is not None:
        return bad
    lim = limit_of(design, "radial-resonance-free", b.radial_resonance_free)
    crit = "none" if b.radial_resonance is None else f"{b.radial_resonance * _RPM:,.0f} rpm"
    rated = f"{design.rotor.rated_speed * _RPM:,.0f} rpm"
    if b.radial_stiffness >= lim:
        text = f"k_r >= m W_r^2 keeps the radial critical speed ({crit}) above the rated {rated} (eq. 1)"
    else:
        text = (
            f"k_r is {lim - b.radial_stiffness:,.0f} N/m short of m W_r^2: the radial critical speed "
            f"({crit}) lies below the rated {rated}, the rotor runs supercritical (eq. 1)"
        )
    return Measure(b.radial_stiffness, b.radial_resonance_free, text + _paper(results))


@gate(
    "radial-unbalance",
    title="Radial stiffness meets the unbalance-amplitude bound",
    unit="N/m",
    sense="min",
)
def radial_unbalance(design: Design, results: Any) -> Measure:
    """Total radial stiffness >= m W_r^2 (1 + e/X): undamped unbalance amplitude within X at rated speed."""
    b = results["bounds"]
    bad = unstable(results, b.radial_unbalance, "unbalance amplitude")
    if bad is not None:
        return bad
    lim = limit_of(design, "radial-unbalance", b.radial_unbalance)
    amp = f"{b.unbalance_amplitude * 1e6:,.1f} um"
    x = f"{design.rotor.vibration_limit * 1e6:,.1f} um"
    if b.radial_stiffness >= lim:
        text = f"k_r >= m W_r^2 (1 + e/X) keeps the undamped unbalance amplitude at rated speed ({amp})"
        text += f" within {x}"
    else:
        text = (
            f"k_r is {lim - b.radial_stiffness:,.0f} N/m short of m W_r^2 (1 + e/X): the undamped unbalance "
            f"amplitude at rated speed ({amp}) exceeds {x}"
        )
    return Measure(
        b.radial_stiffness, b.radial_unbalance, text + " (undamped, eq. 1)" + _paper(results)
    )


@gate("tilt-stability", title="Tilting stiffness above m g L", unit="N*m/rad", sense="min")
def tilt_stability(design: Design, results: Any) -> Measure:
    """Tilting stiffness > m g L (paper sec. 2, after eq. 4); the free rotor's with translation free."""
    b = results["bounds"]
    s = results["static_stability"]
    lim = limit_of(design, "tilt-stability", b.tilt_stability)
    if s.model == "free":
        if s.radial_stiffness <= 0:
            return because(
                "static-stability", b.tilt_stability,
                "with k_r <= 0 no tilt stiffness with translation free exists",
            )
        value = s.free_tilt_stiffness + b.tilt_stability
        what = (
            f"k_t - c^2/k_r = {value:.4g} N m/rad (k_t = {b.tilt_stiffness:.4g} N m/rad about O less the "
            f"coupling c = {s.coupling:,.4g} N/rad squared over k_r: the tilt stiffness about z = "
            f"{s.coupling_free_point * 1e3:.4g} mm with translation free)"
        )
    else:
        value = b.tilt_stiffness
        what = f"k_t = {value:.4g} N m/rad"
    if value > lim:
        text = f"{what} exceeds m g L = {lim:.4g} N m/rad: the tilt is statically stable against gravity"
        text += " (eq. 3-4)."
    else:
        text = (
            f"{what} falls {lim - value:.4g} N m/rad short of m g L = {lim:.4g} N m/rad: the rotor tips over "
            "(eq. 3-4; see static-stability)."
        )
    return Measure(value, b.tilt_stability, text + assumption(results))
