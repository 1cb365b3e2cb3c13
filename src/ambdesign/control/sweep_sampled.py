"""The sampled-loop gates of a bandwidth sweep, every design at once (:mod:`.sampled_loop`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.lti import StateSpace

FloatArray = NDArray[Any]


@dataclass(frozen=True)
class SampledSettings:
    """How the sweep samples each design (:mod:`ambdesign.control.sampled_loop`).

    Attributes
    ----------
    plant : StateSpace
        Continuous loop plant (:func:`ambdesign.control.sampled_loop.loop_plant`).
    sample_rate : float
        [Hz].
    delay : int
        [samples].
    prewarp : bool
        Tustin prewarped at each design's continuous crossover.
    """

    plant: StateSpace
    sample_rate: float
    delay: int = 1
    prewarp: bool = False


@dataclass(frozen=True, eq=False)
class SampledGates:
    """Sampled-loop figures of every swept design (shape (k,) each).

    Attributes
    ----------
    radius : ndarray
        Largest closed-loop pole magnitude (< 1 stable).
    gain_margin : ndarray
        ``min(upper, 1 / lower)`` (NaN when unstable).
    phase_margin : ndarray
        [rad] (NaN when unstable).
    delay_margin : ndarray
        [s] (NaN when unstable).
    peak_sensitivity : ndarray
        (NaN when unstable).
    passed : ndarray of bool
        Stable, gain margin >= 2, phase margin >= 30 deg, delay margin >= one sample,
        peak sensitivity <= 3 (the gates' defaults).
    sample_rate : float
    delay : int
    """

    radius: FloatArray
    gain_margin: FloatArray
    phase_margin: FloatArray
    delay_margin: FloatArray
    peak_sensitivity: FloatArray
    passed: NDArray[np.bool_]
    sample_rate: float
    delay: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "sample_rate": self.sample_rate,
            "delay": self.delay,
            "radius": self.radius.tolist(),
            "gain_margin": self.gain_margin.tolist(),
            "phase_margin": self.phase_margin.tolist(),
            "delay_margin": self.delay_margin.tolist(),
            "peak_sensitivity": self.peak_sensitivity.tolist(),
            "passed": self.passed.tolist(),
        }


#: ISO 14839-3 A/B, the peak-sensitivity gate's default limit.
PEAK_SENSITIVITY_LIMIT = 3.0


def sampled_gates(A_K: FloatArray, B_K: FloatArray, C_K: FloatArray, settings: SampledSettings,
                  grid: FloatArray) -> SampledGates:
    """Tustin-discretise ``k`` controllers and judge their sampled loops at once."""
    from ambdesign.control import sampled_loop as sl
    from ambdesign.control.loop import balance_stack
    from ambdesign.control.margins import Factor, Loop, margins

    A, B, C = balance_stack(A_K, B_K, C_K)
    dt = 1.0 / settings.sample_rate
    prewarp = None
    if settings.prewarp:
        p = settings.plant
        cont = margins(Loop((Factor.from_matrices(p.A, p.B, p.C, p.D),
                             Factor.from_matrices(A, B, C, np.zeros(A.shape[0])))), grid)
        prewarp = 2 * np.pi * cont.crossover
    Ad, Bd, Cd, Dd = sl.tustin_stack(A, B, C, np.zeros((1, 1, 1)), dt, prewarp=prewarp)
    radius, _, m = sl.evaluate_discrete(settings.plant, Ad, Bd, Cd, Dd, dt=dt,
                                        delay=settings.delay, frequency=grid)
    stable = radius < 1.0
    with np.errstate(divide="ignore"):
        gm = np.minimum(m.gain_margin_upper, np.where(m.gain_margin_lower > 0,
                                                      1.0 / m.gain_margin_lower, np.inf))
    nan = np.full(radius.shape, np.nan)
    gm, pm = np.where(stable, gm, nan), np.where(stable, m.phase_margin, nan)
    dm, ps = np.where(stable, m.delay_margin, nan), np.where(stable, m.peak_sensitivity, nan)
    with np.errstate(invalid="ignore"):
        ok = (stable & (gm >= sl.GAIN_MARGIN) & (pm >= sl.PHASE_MARGIN)
              & (dm >= sl.DELAY_MARGIN_SAMPLES * dt) & (ps <= PEAK_SENSITIVITY_LIMIT))
    return SampledGates(radius, gm, pm, dm, ps, ok, settings.sample_rate, settings.delay)
