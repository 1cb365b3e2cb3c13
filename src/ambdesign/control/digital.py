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
from ambdesign.control.loop import balance_stack, iso_zone
from ambdesign.control.sampled_loop import (
    evaluate_stack,
    loop_plant,
    meets_defaults,
    passes_defaults,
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
        # printed to 3 digits rounded towards the passing side: the found rate is the lowest
        # that passes and the found bandwidth the largest, so rounding to nearest could print
        # a value just outside (4983 Hz printed as 4.98 kHz failed)
        parts = []
        if self.passing_sample_rate is not None:
            rate = _three_digits(self.passing_sample_rate, up=True)
            parts.append(f"a sample rate of {rate / 1e3:g} kHz")
        if self.passing_bandwidth is not None:
            band = _three_digits(self.passing_bandwidth, up=False)
            parts.append(f"a designated bandwidth of {band:g} Hz")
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


def _three_digits(x: float, *, up: bool) -> float:
    """``x > 0`` to three significant digits, rounded up or down (never to nearest)."""
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return (math.ceil(x / scale) if up else math.floor(x / scale)) * scale


def passing_sample_rates(plants: Sequence[StateSpace], continuous: Sequence[StateSpace], *,
                         sample_rate: float, delay: int, prewarp: Sequence[float | None],
                         frequency: FloatArray) -> list[float | None]:
    """Lowest rate in :data:`RATE_FACTORS` x ``sample_rate`` meeting the defaults, refined by bisection.

    For each loop (plant and continuous controller, re-discretised by the same Tustin map,
    prewarped at ``prewarp`` [rad/s] when given): the first of the rates above
    ``sample_rate`` at which it passes, then 8 geometric bisections between it and the
    rate below. All loops step through the rates together, one stack per rate
    (:func:`_passes_at`); None where no rate up to 64 x passes.
    """
    k = len(plants)
    rates = sample_rate * RATE_FACTORS
    lo: dict[int, float] = {}
    hi: dict[int, float] = {}
    searching = list(range(k))
    for j in range(1, rates.size):
        if not searching:
            break
        fs = float(rates[j])
        ok = _passes_at(plants, continuous, prewarp, searching, [fs] * len(searching), delay=delay,
                        frequency=frequency)
        for i, good in zip(searching, ok, strict=True):
            if good:
                lo[i], hi[i] = float(rates[j - 1]), fs
        searching = [i for i in searching if i not in hi]
    found = sorted(hi)
    for _ in range(8):
        if not found:
            break
        mids = [math.sqrt(lo[i] * hi[i]) for i in found]
        ok = _passes_at(plants, continuous, prewarp, found, mids, delay=delay, frequency=frequency)
        for i, mid, good in zip(found, mids, ok, strict=True):
            if good:
                hi[i] = mid
            else:
                lo[i] = mid
    return [hi.get(i) for i in range(k)]


def _passes_at(plants: Sequence[StateSpace], continuous: Sequence[StateSpace],
               prewarp: Sequence[float | None], members: list[int], rates: list[float], *,
               delay: int, frequency: FloatArray) -> list[bool]:
    """Whether loop ``members[j]``, its controller Tustin-discretised at ``rates[j]`` [Hz], passes.

    Loops at the same rate with the same kind of Tustin map (prewarped or not) and equal
    orders are judged as one stack (:func:`passes_defaults`); a prewarp frequency at or
    above the rate's Nyquist frequency fails.
    """
    out = [False] * len(members)
    groups: dict[tuple[float, bool, int, int], list[int]] = {}
    for j, (i, fs) in enumerate(zip(members, rates, strict=True)):
        pw = prewarp[i]
        if pw is not None and not pw * (1.0 / fs) < math.pi:
            continue
        groups.setdefault((fs, pw is None, plants[i].order, continuous[i].order), []).append(j)
    for (fs, plain, _, _), js in groups.items():
        idx = [members[j] for j in js]
        dt = 1.0 / fs
        K = [continuous[i] for i in idx]
        warp = None if plain else np.array([prewarp[i] for i in idx], float)
        Ad, Bd, Cd, Dd = tustin_stack(np.stack([c.A for c in K]), np.stack([c.B[:, :1] for c in K]),
                                      np.stack([c.C[:1] for c in K]), np.stack([c.D[:1, :1] for c in K]),
                                      dt, prewarp=warp)
        P = [plants[i] for i in idx]
        ok = passes_defaults((np.stack([p.A for p in P]), np.stack([p.B[:, :1] for p in P]),
                              np.stack([p.C[:1] for p in P])), (Ad, Bd, Cd, Dd),
                             dt=dt, delay=delay, frequency=frequency)
        for j, good in zip(js, ok, strict=True):
            out[j] = bool(good)
    return out


def passing_bandwidths(designs: Sequence[Design], design_plants: Sequence[StateSpace],
                       loop_plants: Sequence[StateSpace], *, sample_rate: float, delay: int,
                       frequency: FloatArray, tops: Sequence[float]) -> list[float | None]:
    """Largest LQG/LTR bandwidth below ``tops[i]`` meeting the defaults at ``sample_rate``.

    For each design: 39 bandwidths from ``min(sweep_from, top / 2)`` to below ``top``,
    designed on its design plant, every design's bandwidths in one stack
    (:func:`lqg.batch_designs` on :func:`lqg.stack_augmented` plants), then every
    design's loops on its loop plant judged as one stack (:func:`passes_defaults`,
    each loop on its own grid).
    """
    bands = []
    for design, top in zip(designs, tops, strict=True):
        low = min(design.controller.sweep_from, 0.5 * top)
        bands.append(np.geomspace(low, top, 40)[:-1])
    # one LQG/LTR stack per recovery setting and plant order: design i's bandwidths on plant i
    stacks: list[Any] = [None] * len(bands)
    settings: dict[tuple[Any, float, int], list[int]] = {}
    for i, (design, p) in enumerate(zip(designs, design_plants, strict=True)):
        c = design.controller
        settings.setdefault((c.recovery, c.recovery_error, p.order), []).append(i)
    for (recovery, recovery_error, _), idx in settings.items():
        augs = [lqg.augment(design_plants[i]) for i in idx]
        aug = lqg.stack_augmented([a for a, i in zip(augs, idx, strict=True) for _ in bands[i]])
        A_K, B_K, C_K, _ = lqg.batch_designs(aug, np.concatenate([bands[i] for i in idx]),
                                             grid=frequency, recovery=recovery,
                                             recovery_error=recovery_error)
        A_K, B_K, C_K = balance_stack(A_K, B_K, C_K)
        ends = np.cumsum([bands[i].size for i in idx])
        for i, a, b in zip(idx, np.concatenate([[0], ends[:-1]]), ends, strict=True):
            stacks[i] = (A_K[a:b], B_K[a:b], C_K[a:b])
    out: list[float | None] = [None] * len(bands)
    groups: dict[tuple[int, int], list[int]] = {}
    for i, (st, p) in enumerate(zip(stacks, loop_plants, strict=True)):
        groups.setdefault((st[0].shape[-1], p.order), []).append(i)
    for idx in groups.values():
        A_K = np.concatenate([stacks[i][0] for i in idx])
        B_K = np.concatenate([stacks[i][1] for i in idx])
        C_K = np.concatenate([stacks[i][2] for i in idx])
        dt = 1.0 / sample_rate
        Ad, Bd, Cd, Dd = tustin_stack(A_K, B_K, C_K, np.zeros((1, 1, 1)), dt)
        Dd = np.broadcast_to(Dd, (Ad.shape[0], 1, 1))
        counts = [bands[i].size for i in idx]
        P = [loop_plants[i] for i, n in zip(idx, counts, strict=True) for _ in range(n)]
        ok = passes_defaults((np.stack([p.A for p in P]), np.stack([p.B[:, :1] for p in P]),
                              np.stack([p.C[:1] for p in P])), (Ad, Bd, Cd, Dd),
                             dt=dt, delay=delay, frequency=frequency)
        for i, part in zip(idx, np.split(ok, np.cumsum(counts)[:-1]), strict=True):
            out[i] = float(bands[i][part][-1]) if part.any() else None
    return out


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


def _inputs(design: Design, results: Any, keys: BatchKeys,
            figures: dict[int, dict[str, float]]) -> tuple[Any, ...]:
    """Everything the analysis reads of a design and its results (what variants must share exactly).

    ``keys`` and ``figures`` hold what the batch made already: the frequency grids and
    exact keys, the continuous figures of each controller result. The loop plant is the
    design plant (:func:`loop_plant`).
    """
    c = results["controller"]
    plant, note = loop_plant(design, results)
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
    inputs = [_inputs(d, r, keys, figures) for d, r in zip(designs, results, strict=True)]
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
    # the remedies of the failing loops: a passing sample rate, a passing LQG/LTR bandwidth
    fail = [(j, i) for j, i in enumerate(members) if not good[j]]
    by_rate = [(j, i) for j, i in fail if inputs[i][2] is not None]
    rates = passing_sample_rates(
        [inputs[i][8] for _, i in by_rate], [inputs[i][2] for _, i in by_rate],
        sample_rate=sample_rate, delay=delay,
        prewarp=[None if inputs[i][3] is None else 2 * math.pi * inputs[i][3] for _, i in by_rate],
        frequency=freq)
    by_band = [(j, i) for j, i in fail if inputs[i][4] and inputs[i][5]]
    bands = passing_bandwidths(
        [designs[i] for _, i in by_band], [inputs[i][6] for _, i in by_band],
        [inputs[i][8] for _, i in by_band], sample_rate=sample_rate, delay=delay, frequency=freq,
        tops=[inputs[i][4] for _, i in by_band])
    rate_of = {j: r for (j, _), r in zip(by_rate, rates, strict=True)}
    band_of = {j: b for (j, _), b in zip(by_band, bands, strict=True)}
    out = []
    for j, i in enumerate(members):
        design = designs[i]
        (_, rate_hz, _, _, _, _, _, figures, plant, note, _, _) = inputs[i]
        mj = m.one(j)
        rate, bandwidth = rate_of.get(j), band_of.get(j)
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
