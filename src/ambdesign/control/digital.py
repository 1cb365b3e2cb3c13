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
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control import lqg
from ambdesign.control.loop import iso_zone
from ambdesign.control.sampled_loop import (
    coil_rate,
    evaluate_discrete,
    evaluate_stack,
    loop_plant,
    meets_defaults,
    tustin_stack,
)
from ambdesign.control.sharing import BatchKeys, representatives
from ambdesign.errors import DesignError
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
    """Analysis ``sampled_loop`` (module docstring): the batch entry point on one design."""
    return analyse_batch([design], [results])[0]


def _inputs(design: Design, results: Any, keys: BatchKeys, figures: dict[int, dict[str, float]],
            plants: dict[Any, tuple[StateSpace, str]]) -> tuple[Any, ...]:
    """Everything the analysis reads of a design and its results (what variants must share exactly).

    ``keys``, ``figures`` and ``plants`` hold what the batch made already: the frequency
    grids and exact keys, the continuous figures of each controller result, the loop plant
    of each distinct plant analysis and coil (:func:`loop_plant` reads ``plant.source``,
    the identified or physics model and the coil rate).
    """
    c = results["controller"]
    p = results["plant"]
    plant_key = keys.key((p.source, p.nominal if p.source == "identified" else p.physics,
                          coil_rate(design)))
    made = plants.get(plant_key)
    if made is None:  # the same loop_plant inputs give the same plant and note: made once
        made = plants[plant_key] = loop_plant(design, results)
    plant, note = made
    if np.any(plant.D != 0):
        raise DesignError("expected a strictly proper plant, instead received a direct feed-through")
    freq = keys.frequencies(design)
    fig = figures.get(id(c))
    if fig is None:
        fig = figures[id(c)] = continuous_figures(c)
    return (c.discrete, c.sample_rate, getattr(c, "controller", None), c.prewarp_frequency,
            getattr(c, "bandwidth", None), hasattr(c, "recovery_error_limit"), c.plant,
            fig, plant, note, design.controller, freq)


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[SampledLoop]:
    """Batch entry point ``sampled_loop``: distinct loops evaluated together, equal ones shared.

    Variants whose inputs (:func:`_inputs`: the discrete controller, the loop plant,
    delay, grid, zones ...) are bit-identical share one result; the distinct loops of
    equal sample time, delay, orders and grid are evaluated as one stack
    (:func:`evaluate_stack`: stacked ZOH, closed-loop eigenvalues and margins, each
    loop with the numbers it has alone). The search for a passing sample rate or
    bandwidth of a failing loop is per loop.
    """
    keys = BatchKeys()  # the designs, results and inputs keep every keyed object alive
    figures: dict[int, dict[str, float]] = {}
    plants: dict[Any, tuple[StateSpace, str]] = {}
    inputs = [_inputs(d, r, keys, figures, plants) for d, r in zip(designs, results, strict=True)]
    rep, distinct = representatives([keys.key(x) for x in inputs])
    groups: dict[Any, list[int]] = {}
    for i in distinct:
        K, plant, freq = inputs[i][0], inputs[i][8], inputs[i][11]
        shape = (K.dt, inputs[i][1], designs[i].controller.delay, plant.order, K.order,
                 keys.key(freq))
        groups.setdefault(shape, []).append(i)
    done = {i: loop for members in groups.values()
            for i, loop in zip(members, _evaluate(designs, inputs, members), strict=True)}
    return [done[r] for r in rep]


def _evaluate(designs: Sequence[Design], inputs: list[tuple[Any, ...]],
              members: list[int]) -> list[SampledLoop]:
    """The sampled loops of ``members`` (equal sample time, delay, orders and grid) as one stack."""
    Ks = [inputs[i][0] for i in members]
    plants = [inputs[i][8] for i in members]
    first = designs[members[0]]
    delay = first.controller.delay
    freq = inputs[members[0]][11]
    dt = Ks[0].dt
    radius, poles, m, lp = evaluate_stack(
        (np.stack([p.A for p in plants]), np.stack([p.B[:, :1] for p in plants]),
         np.stack([p.C[:1] for p in plants])),
        (np.stack([K.A for K in Ks]), np.stack([K.B[:, :1] for K in Ks]),
         np.stack([K.C[:1] for K in Ks]), np.stack([K.D[:1, :1] for K in Ks])),
        dt=dt, delay=delay, frequency=freq)
    good = meets_defaults(radius, m)
    sample_rate = inputs[members[0]][1]
    f = freq[freq < 0.5 * sample_rate]
    resp = lp.response(f)
    out = []
    for j, i in enumerate(members):
        design = designs[i]
        (_, rate_hz, cont, pw, bw, has_ltr, c_plant, figures, plant, note, _, _) = inputs[i]
        mj = m.one(j)
        rate = bandwidth = None
        if not good[j]:
            if cont is not None:
                rate = passing_sample_rate(plant, cont, sample_rate=rate_hz, delay=delay,
                                           prewarp=None if pw is None else 2 * math.pi * pw,
                                           frequency=freq)
            if bw and has_ltr:
                bandwidth = passing_bandwidth(design, c_plant, plant, sample_rate=rate_hz,
                                              delay=delay, frequency=freq, top=bw)
        r = float(radius[j])
        out.append(SampledLoop(
            sample_rate=rate_hz, delay=delay, plant=plant, plant_note=note,
            radius=r, stable=r < 1.0, closed_loop_poles=poles[j],
            crossover=mj["crossover"], phase_margin=mj["phase_margin"],
            delay_margin=mj["delay_margin"],
            gain_margin_upper=mj["gain_margin_upper"], gain_margin_lower=mj["gain_margin_lower"],
            upper_frequency=mj["upper_frequency"], lower_frequency=mj["lower_frequency"],
            peak_sensitivity=mj["peak_sensitivity"],
            peak_sensitivity_frequency=mj["peak_sensitivity_frequency"],
            peak_complementary_sensitivity=mj["peak_complementary_sensitivity"],
            sensitivity_zone=iso_zone(mj["peak_sensitivity"], design.controller.sensitivity_zones),
            meets_defaults=bool(good[j]), passing_sample_rate=rate, passing_bandwidth=bandwidth,
            continuous=figures, frequency=f, response=resp[j],
        ))
    return out
