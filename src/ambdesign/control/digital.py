"""Analysis ``sampled_loop``: the loop that will run on the DSP, judged with its continuous figures.

The loop model is stated in :mod:`ambdesign.control.sampled_loop`: the
controller exactly as exported (``results["controller"].discrete``), the
spec's computation delay, the ZOH-sampled plant of :func:`loop_plant`. This
analysis adds what the gates need to explain a failure: when the sampled
loop is unstable or misses the default margins it searches the lowest sample
rate at which the same continuous controller would pass (re-discretised by
the same method), and for an LQG/LTR design the largest designated bandwidth
that passes at the spec's rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control import lqg
from ambdesign.control.loop import iso_zone
from ambdesign.control.sampled_loop import (
    evaluate_discrete,
    loop_plant,
    meets_defaults,
    tustin_stack,
)
from ambdesign.lti import StateSpace
from ambdesign.model import Design

FloatArray = NDArray[Any]

#: Sample-rate multiples searched for a passing rate (x1 to x64 the spec's rate).
RATE_FACTORS = np.geomspace(1.0, 64.0, 25)


@dataclass(frozen=True, eq=False)
class SampledLoop:
    """The sampled loop of the design (every frequency [Hz], every margin a ratio or [rad], [s]).

    Attributes
    ----------
    sample_rate : float
        [Hz].
    delay : int
        Computation delay [samples].
    plant : StateSpace
        The continuous plant of the loop (:func:`loop_plant`).
    plant_note : str
        Which plant and why.
    radius : float
        Spectral radius of the closed loop (< 1 stable).
    stable : bool
    closed_loop_poles : ndarray
        z-plane.
    crossover, phase_margin, delay_margin : float
        Sampled-loop gain crossover [Hz], phase margin [rad], delay margin [s].
    gain_margin_upper, gain_margin_lower : float
        Stable gain range around 1.
    upper_frequency, lower_frequency : float
        Phase crossovers bounding it [Hz] (NaN: none below Nyquist).
    peak_sensitivity, peak_sensitivity_frequency, peak_complementary_sensitivity : float
    sensitivity_zone : str
        ISO 14839-3 zone of the sampled peak sensitivity.
    meets_defaults : bool
        Stable with the default gain and phase margins.
    passing_sample_rate : float or None
        Lowest rate found at which the re-discretised controller meets the defaults [Hz]
        (computed only when this loop does not; None: none up to 64 x).
    passing_bandwidth : float or None
        Largest LQG/LTR bandwidth found that meets the defaults at this rate [Hz].
    continuous : dict
        The continuous loop's figures beside these (NaN where the controller is only discrete).
    frequency, response : ndarray
        The loop ``L(e^{j w T})`` on the analysis grid below Nyquist (plots).
    """

    sample_rate: float
    delay: int
    plant: StateSpace
    plant_note: str
    radius: float
    stable: bool
    closed_loop_poles: NDArray[Any]
    crossover: float
    phase_margin: float
    delay_margin: float
    gain_margin_upper: float
    gain_margin_lower: float
    upper_frequency: float
    lower_frequency: float
    peak_sensitivity: float
    peak_sensitivity_frequency: float
    peak_complementary_sensitivity: float
    sensitivity_zone: str
    meets_defaults: bool
    passing_sample_rate: float | None
    passing_bandwidth: float | None
    continuous: dict[str, float]
    frequency: FloatArray = field(repr=False)
    response: NDArray[Any] = field(repr=False)

    @property
    def decay_rate(self) -> float:
        """``ln(radius) * sample_rate`` [1/s]: the slowest pole as an s-plane real part."""
        return math.log(self.radius) * self.sample_rate if self.radius > 0 else -math.inf

    @property
    def sample_period(self) -> float:
        """[s]."""
        return 1.0 / self.sample_rate

    def remedy(self) -> str:
        """What would pass, when this loop does not (empty when it does)."""
        if self.meets_defaults:
            return ""
        parts = []
        if self.passing_sample_rate is not None:
            parts.append(f"a sample rate of {self.passing_sample_rate / 1e3:.3g} kHz")
        if self.passing_bandwidth is not None:
            parts.append(f"a designated bandwidth of {self.passing_bandwidth:.3g} Hz")
        if not parts:
            return ("no sample rate up to 64 x and no smaller bandwidth found passes: "
                    "the controller itself must change")
        return " or ".join(parts) + " would pass (stable, default gain and phase margins)"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        def cx(z: NDArray[Any]) -> list[list[float]]:
            return [[float(v.real), float(v.imag)] for v in np.asarray(z).ravel()]

        return {
            "sample_rate": self.sample_rate,
            "delay": self.delay,
            "plant_note": self.plant_note,
            "plant": self.plant.to_dict(),
            "radius": self.radius,
            "decay_rate": self.decay_rate,
            "stable": self.stable,
            "closed_loop_poles": cx(self.closed_loop_poles),
            "sampled": {
                "crossover": self.crossover,
                "phase_margin": self.phase_margin,
                "delay_margin": self.delay_margin,
                "gain_margin_upper": self.gain_margin_upper,
                "gain_margin_lower": self.gain_margin_lower,
                "upper_frequency": self.upper_frequency,
                "lower_frequency": self.lower_frequency,
                "peak_sensitivity": self.peak_sensitivity,
                "peak_sensitivity_frequency": self.peak_sensitivity_frequency,
                "peak_complementary_sensitivity": self.peak_complementary_sensitivity,
                "sensitivity_zone": self.sensitivity_zone,
            },
            "continuous": dict(self.continuous),
            "meets_defaults": self.meets_defaults,
            "passing_sample_rate": self.passing_sample_rate,
            "passing_bandwidth": self.passing_bandwidth,
        }


def _one(plant: StateSpace, K: StateSpace, delay: int,
         frequency: FloatArray) -> tuple[float, NDArray[Any], dict[str, float]]:
    radius, poles, m = evaluate_discrete(
        plant, K.A[None], K.B[None, :, :1], K.C[None, :1], K.D[None, :1, :1],
        dt=K.dt, delay=delay, frequency=frequency)
    return float(radius[0]), poles[0], m.one()


def _passes(radius: float, m: dict[str, float]) -> bool:
    from ambdesign.control.margins import Margins

    mm = Margins(**{k: np.array([v]) for k, v in m.items()}, frequency_max=0.0)
    return bool(meets_defaults(np.array([radius]), mm)[0])


def passing_sample_rate(plant: StateSpace, continuous: StateSpace, *, sample_rate: float,
                        delay: int, prewarp: float | None, frequency: FloatArray) -> float | None:
    """Lowest rate in :data:`RATE_FACTORS` x ``sample_rate`` meeting the defaults, refined by bisection."""
    rates = sample_rate * RATE_FACTORS

    def ok(fs: float) -> bool:
        dt = 1.0 / fs
        pw = None if prewarp is None else np.array([prewarp])
        if pw is not None and not pw[0] * dt < math.pi:
            return False
        Ad, Bd, Cd, Dd = tustin_stack(continuous.A[None], continuous.B[None, :, :1],
                                      continuous.C[None, :1], continuous.D[None, :1, :1], dt, prewarp=pw)
        K = StateSpace(Ad[0], Bd[0], Cd[0], Dd[0], dt=dt)
        r, _, m = _one(plant, K, delay, frequency)
        return _passes(r, m)

    prev = None
    for fs in rates[1:]:
        if ok(float(fs)):
            lo, hi = (float(prev) if prev is not None else sample_rate), float(fs)
            for _ in range(8):
                mid = math.sqrt(lo * hi)
                lo, hi = (lo, mid) if ok(mid) else (mid, hi)
            return hi
        prev = fs
    return None


def passing_bandwidth(design: Design, plant_design: StateSpace, loop_plant_c: StateSpace, *,
                      sample_rate: float, delay: int, frequency: FloatArray,
                      top: float) -> float | None:
    """Largest LQG/LTR bandwidth below ``top`` meeting the defaults at ``sample_rate`` (batched)."""
    c = design.controller
    low = min(c.sweep_from, 0.5 * top)
    b = np.geomspace(low, top, 40)[:-1]
    aug = lqg.augment(plant_design)
    A_K, B_K, C_K, _ = lqg.batch_designs(aug, b, grid=frequency, recovery=c.recovery,
                                         recovery_error=c.recovery_error)
    A_K, B_K, C_K = balance_stack(A_K, B_K, C_K)
    Ad, Bd, Cd, Dd = tustin_stack(A_K, B_K, C_K, np.zeros((1, 1, 1)), 1.0 / sample_rate)
    radius, _, m = evaluate_discrete(loop_plant_c, Ad, Bd, Cd, Dd, dt=1.0 / sample_rate,
                                     delay=delay, frequency=frequency)
    ok = meets_defaults(radius, m)
    return float(b[ok][-1]) if ok.any() else None


def balance_stack(A: FloatArray, B: FloatArray, C: FloatArray) -> tuple[FloatArray, ...]:
    """Batched :func:`ambdesign.control.loop.balance_realisation` of strictly proper SISO stacks."""
    from ambdesign.control.riccati import balance_matrices

    k, n = A.shape[0], A.shape[-1]
    Cb = np.broadcast_to(C, (k, 1, n))
    M = np.zeros((k, n + 1, n + 1))
    M[:, :n, :n] = A
    M[:, :n, n:] = B
    M[:, n:, :n] = Cb
    d = balance_matrices(M)
    d = d[:, :n] / d[:, n:]
    return A / d[:, :, None] * d[:, None, :], B / d[:, :, None], Cb * d[:, None, :]


def continuous_figures(c: Any) -> dict[str, float]:
    """The continuous loop's figures of a controller result (NaN where it has none)."""
    names = ("crossover", "phase_margin", "delay_margin", "gain_margin_upper", "gain_margin_lower",
             "peak_sensitivity", "peak_sensitivity_frequency", "peak_complementary_sensitivity")
    out = {n: float(getattr(c, n, math.nan)) for n in names}
    poles = getattr(c, "closed_loop_poles", None)
    out["slowest_pole"] = float(np.max(np.real(poles))) if poles is not None and len(poles) else math.nan
    return out


def analyse(design: Design, results: Any) -> SampledLoop:
    """Analysis ``sampled_loop`` (module docstring)."""
    c = results["controller"]
    K: StateSpace = c.discrete
    delay = design.controller.delay
    plant, note = loop_plant(design, results)
    freq = lqg.design_frequencies(design)
    radius, poles, m = _one(plant, K, delay, freq)
    good = _passes(radius, m)
    rate = bandwidth = None
    if not good:
        cont = getattr(c, "controller", None)
        if cont is not None:
            pw = c.prewarp_frequency
            rate = passing_sample_rate(plant, cont, sample_rate=c.sample_rate, delay=delay,
                                       prewarp=None if pw is None else 2 * math.pi * pw,
                                       frequency=freq)
        if getattr(c, "bandwidth", None) and hasattr(c, "recovery_error_limit"):
            bandwidth = passing_bandwidth(design, c.plant, plant, sample_rate=c.sample_rate,
                                          delay=delay, frequency=freq, top=c.bandwidth)
    f = freq[freq < 0.5 * c.sample_rate]
    from ambdesign.control.margins import Factor, Loop
    from ambdesign.control.sampled_loop import zoh

    pd = zoh(plant, K.dt)
    resp = Loop((Factor.from_matrices(pd.A, pd.B[:, :1], pd.C[:1], pd.D[0, 0]),
                 Factor.from_matrices(K.A, K.B[:, :1], K.C[:1], K.D[0, 0])),
                dt=K.dt, delay=delay).response(f)[0]
    zones = design.controller.sensitivity_zones
    return SampledLoop(
        sample_rate=c.sample_rate, delay=delay, plant=plant, plant_note=note,
        radius=radius, stable=radius < 1.0, closed_loop_poles=poles,
        crossover=m["crossover"], phase_margin=m["phase_margin"], delay_margin=m["delay_margin"],
        gain_margin_upper=m["gain_margin_upper"], gain_margin_lower=m["gain_margin_lower"],
        upper_frequency=m["upper_frequency"], lower_frequency=m["lower_frequency"],
        peak_sensitivity=m["peak_sensitivity"],
        peak_sensitivity_frequency=m["peak_sensitivity_frequency"],
        peak_complementary_sensitivity=m["peak_complementary_sensitivity"],
        sensitivity_zone=iso_zone(m["peak_sensitivity"], zones),
        meets_defaults=good, passing_sample_rate=rate, passing_bandwidth=bandwidth,
        continuous=continuous_figures(c), frequency=f, response=resp,
    )
