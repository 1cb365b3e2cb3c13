"""Stiffness bounds of the rigid rotor about the fixed point O.

Model (paper eq. 1-4, with the extraction's ``theta_y'`` in eq. 3 read as
the gyroscopic coupling of the other axis)::

    m x'' + k_r x = m e W^2 sin(W t)
    I_t tx'' + I_a W ty' + (k_t - m g L) tx = m e W^2 L sin(W t)
    I_t ty'' - I_a W tx' + (k_t - m g L) ty = m e W^2 L cos(W t)

Bounds, all at the rated speed W_r:

- resonance-free radial: k_r > m W_r^2 (paper sec. 2: 35,092 N/m);
- unbalance amplitude: |x| = m e W^2 / |k_r - m W^2| <= X gives
  k_r >= m W_r^2 (1 + e / X) (paper: "47,000 N/m"; exactly 47,023);
- tilt stability: k_t > m g L;
- crossing-free tilt: the whirl frequencies (eq. 5, square-rooted)
  w = (+-I_a W + sqrt(I_a^2 W^2 + 4 I_t K)) / (2 I_t), K = k_t - m g L,
  cross the synchronous line w = W at W_f^2 = K / (I_t - I_a) (forward,
  none when I_a >= I_t) and W_b^2 = K / (I_t + I_a) (backward). No crossing
  up to W_r needs K > W_r^2 (I_t - I_a) forward and K > W_r^2 (I_t + I_a)
  backward.

The paper's "55 N m/rad" and "resonance at 2,200 rpm" follow from
I_a = 1.4e-5 kg m^2, not the printed 1.4e-4 (which gives 28.1 / 77.2 N m/rad
and crossings at 3,201 / 1,930 rpm); see docs/validation.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ambdesign.constants import GRAVITY
from ambdesign.model import Design, Rotor

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StiffnessBounds:
    """Stiffness bounds and the design's totals against them.

    Attributes
    ----------
    radial_resonance_free : float
        m W_r^2 [N/m].
    radial_unbalance : float
        m W_r^2 (1 + e / X) [N/m].
    tilt_stability : float
        m g L [N m/rad].
    tilt_crossing_free_forward : float
        m g L + W_r^2 (I_t - I_a) [N m/rad]; 0 when I_a >= I_t (no forward crossing at all).
    tilt_crossing_free_backward : float
        m g L + W_r^2 (I_t + I_a) [N m/rad].
    radial_stiffness, tilt_stiffness : float
        The design's totals [N/m], [N m/rad].
    crossing_forward, crossing_backward : float or None
        Synchronous crossing speeds of the design's tilt stiffness [rad/s]
        (None: no crossing exists; crossings beyond rated are still reported).
    radial_resonance : float or None
        sqrt(k_r / m) [rad/s], the radial critical speed of the design.
    unbalance_amplitude : float
        Radial unbalance amplitude at rated speed, m e W^2 / |k_r - m W^2| [m].
    """

    radial_resonance_free: float
    radial_unbalance: float
    tilt_stability: float
    tilt_crossing_free_forward: float
    tilt_crossing_free_backward: float
    radial_stiffness: float
    tilt_stiffness: float
    crossing_forward: float | None
    crossing_backward: float | None
    radial_resonance: float | None
    unbalance_amplitude: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return asdict(self)


def radial_resonance_free_bound(rotor: Rotor) -> float:
    """Smallest radial stiffness with no radial resonance below rated speed, m W_r^2 [N/m].

    References
    ----------
    Yeh (2015), eq. 1-2 and sec. 2 ("k_r has to be larger than 35,092 N/m").
    """
    return rotor.mass * rotor.rated_speed**2


def radial_unbalance_bound(rotor: Rotor) -> float:
    """Smallest radial stiffness keeping the unbalance amplitude within the limit at rated speed.

    From |x| = m e W^2 / (k_r - m W^2) <= X (stiffness above resonance):
    k_r >= m W_r^2 (1 + e / X) [N/m].

    References
    ----------
    Yeh (2015), eq. 1 and sec. 2 ("raised to 47,000 N/m").
    """
    return rotor.mass * rotor.rated_speed**2 * (1.0 + rotor.eccentricity / rotor.vibration_limit)


def tilt_stability_bound(rotor: Rotor) -> float:
    """Smallest tilting stiffness that is statically stable, m g L [N m/rad].

    References
    ----------
    Yeh (2015), eq. 3-4 and sec. 2 ("if k_theta > m g L, the rotor is stable").
    """
    return rotor.mass * GRAVITY * rotor.cg_to_pivot


def tilt_crossing_free_bounds(rotor: Rotor) -> tuple[float, float]:
    """Smallest tilting stiffness with no synchronous crossing up to rated speed.

    Returns
    -------
    forward, backward : float
        m g L + W_r^2 (I_t - I_a) (0 when I_a >= I_t: the forward branch
        never meets the 1x line) and m g L + W_r^2 (I_t + I_a) [N m/rad].

    References
    ----------
    Yeh (2015), eq. 5 and Figure 4; the crossing conditions follow from
    setting w = W in the square root of eq. 5.
    """
    mgl = tilt_stability_bound(rotor)
    w2 = rotor.rated_speed**2
    it, ia = rotor.inertia_transverse, rotor.inertia_polar
    forward = mgl + w2 * (it - ia) if it > ia else 0.0
    return forward, mgl + w2 * (it + ia)


def tilt_crossings(rotor: Rotor, tilt_stiffness: float) -> tuple[float | None, float | None]:
    """Synchronous crossing speeds of the tilt whirl for a given tilting stiffness.

    Returns
    -------
    forward, backward : float or None
        sqrt(K / (I_t - I_a)) and sqrt(K / (I_t + I_a)) [rad/s], K = k_t - m g L;
        None when no crossing exists (K <= 0, or I_a >= I_t for forward).
    """
    K = tilt_stiffness - tilt_stability_bound(rotor)
    it, ia = rotor.inertia_transverse, rotor.inertia_polar
    if K <= 0:
        return None, None
    fwd = math.sqrt(K / (it - ia)) if it > ia else None
    return fwd, math.sqrt(K / (it + ia))


def tilt_whirl(rotor: Rotor, tilt_stiffness: float, speed: float) -> tuple[float, float]:
    """Forward and backward tilt whirl frequencies at one spin speed [rad/s].

    w = (+-I_a W + sqrt(I_a^2 W^2 + 4 I_t K)) / (2 I_t), the positive roots of eq. 5.
    """
    K = tilt_stiffness - tilt_stability_bound(rotor)
    it, ia = rotor.inertia_transverse, rotor.inertia_polar
    root = math.sqrt((ia * speed) ** 2 + 4.0 * it * K)
    return (ia * speed + root) / (2 * it), (-ia * speed + root) / (2 * it)


def unbalance_amplitude(rotor: Rotor, radial_stiffness: float, speed: float) -> float:
    """Undamped radial unbalance response amplitude m e W^2 / |k_r - m W^2| [m] (eq. 1)."""
    d = abs(radial_stiffness - rotor.mass * speed**2)
    return math.inf if d == 0 else rotor.mass * rotor.eccentricity * speed**2 / d


def bound_arrays(
    *,
    mass: ArrayLike,
    rated_speed: ArrayLike,
    eccentricity: ArrayLike,
    vibration_limit: ArrayLike,
    cg_to_pivot: ArrayLike,
    inertia_transverse: ArrayLike,
    inertia_polar: ArrayLike,
    radial_stiffness: ArrayLike,
    tilt_stiffness: ArrayLike,
) -> dict[str, FloatArray]:
    """Every bound and the totals against them, broadcast over a leading axis of variants.

    The formulas of :func:`radial_resonance_free_bound`, :func:`radial_unbalance_bound`,
    :func:`tilt_stability_bound`, :func:`tilt_crossing_free_bounds`,
    :func:`tilt_crossings` and :func:`unbalance_amplitude` (paper eq. 1-5), in
    numpy form so that one call serves ``check`` (shape (1,)) and a study
    (shape (n,)).

    Parameters
    ----------
    mass, rated_speed, eccentricity, vibration_limit, cg_to_pivot : array_like, shape (n,)
        [kg], [rad/s], [m], [m], [m].
    inertia_transverse, inertia_polar : array_like, shape (n,)
        [kg m^2].
    radial_stiffness, tilt_stiffness : array_like, shape (n,)
        The design totals [N/m], [N m/rad].

    Returns
    -------
    dict of ndarray, shape (n,)
        Keyed by the :class:`StiffnessBounds` field names; NaN marks "None"
        (no crossing, no radial resonance).

    References
    ----------
    Yeh (2015), eq. 1-5 and sec. 2.
    """
    m, W, e, X, L, it, ia, kr, kt = (
        np.asarray(v, dtype=float)
        for v in (
            mass, rated_speed, eccentricity, vibration_limit, cg_to_pivot,
            inertia_transverse, inertia_polar, radial_stiffness, tilt_stiffness,
        )
    )
    w2 = W**2
    mgl = m * GRAVITY * L
    K = kt - mgl
    crossing = K > 0
    forward_exists = it > ia
    d = np.abs(kr - m * w2)
    with np.errstate(divide="ignore", invalid="ignore"):
        amplitude = np.where(d == 0, np.inf, m * e * w2 / np.where(d == 0, 1.0, d))
        return {
            "radial_resonance_free": m * w2,
            "radial_unbalance": m * w2 * (1.0 + e / X),
            "tilt_stability": mgl,
            "tilt_crossing_free_forward": np.where(forward_exists, mgl + w2 * (it - ia), 0.0),
            "tilt_crossing_free_backward": mgl + w2 * (it + ia),
            "radial_stiffness": kr + 0.0 * m,
            "tilt_stiffness": kt + 0.0 * m,
            "crossing_forward": np.where(
                crossing & forward_exists, np.sqrt(np.where(crossing, K, 0.0) / (it - ia)), np.nan
            ),
            "crossing_backward": np.where(crossing, np.sqrt(np.where(crossing, K, 0.0) / (it + ia)), np.nan),
            "radial_resonance": np.where(kr > 0, np.sqrt(np.where(kr > 0, kr, 0.0) / m), np.nan),
            "unbalance_amplitude": amplitude,
        }


_OPTIONAL = ("crossing_forward", "crossing_backward", "radial_resonance")


def _unstack(arrays: dict[str, FloatArray], i: int) -> StiffnessBounds:
    row: dict[str, Any] = {k: float(v[i]) for k, v in arrays.items()}
    for k in _OPTIONAL:
        if math.isnan(row[k]):
            row[k] = None
    return StiffnessBounds(**row)


def stiffness_bounds_batch(
    rotors: Sequence[Rotor], *, radial_stiffness: ArrayLike, tilt_stiffness: ArrayLike
) -> list[StiffnessBounds]:
    """:func:`stiffness_bounds` of many rotors in one vectorised evaluation (:func:`bound_arrays`)."""
    arrays = bound_arrays(
        **{f: np.array([getattr(r, f) for r in rotors], dtype=float) for f in _ROTOR_FIELDS},
        radial_stiffness=radial_stiffness,
        tilt_stiffness=tilt_stiffness,
    )
    return [_unstack(arrays, i) for i in range(len(rotors))]


_ROTOR_FIELDS = (
    "mass", "rated_speed", "eccentricity", "vibration_limit", "cg_to_pivot",
    "inertia_transverse", "inertia_polar",
)


def stiffness_bounds(
    rotor: Rotor, *, radial_stiffness: float, tilt_stiffness: float
) -> StiffnessBounds:
    """All bounds of the rotor, and the given totals against them (a batch of one)."""
    return stiffness_bounds_batch(
        [rotor], radial_stiffness=[radial_stiffness], tilt_stiffness=[tilt_stiffness]
    )[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[StiffnessBounds]:
    """Batch entry point ``bounds`` (:data:`ambdesign.analyses.BATCHED`): one evaluation for all variants."""
    totals = [r["bearings"] for r in results]
    return stiffness_bounds_batch(
        [d.rotor for d in designs],
        radial_stiffness=np.array([t.radial_stiffness for t in totals], dtype=float),
        tilt_stiffness=np.array([t.tilt_stiffness for t in totals], dtype=float),
    )


def analyse(design: Design, results: Any) -> StiffnessBounds:
    """Analysis entry point: bounds against the bearing totals (the batch entry point on one design)."""
    return analyse_batch([design], [results])[0]
