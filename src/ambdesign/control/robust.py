"""Robust stability against the modelling error: the small-gain test and the bandwidth sweep.

With a nominal plant ``G``, an additive modelling error ``dG = G_true - G``
and a controller ``K`` stabilising ``G`` (``u = -K y``), the closed loop
with ``G_true`` stays stable if

    |dG(jw)| * safety_factor < 1 / |K(jw) (1 + K(jw) G(jw))^-1|   for all w

(the paper's eq. 11; Zhou, Doyle and Glover, *Robust and Optimal
Control*, 1996, Theorem 9.1, additive uncertainty, SISO). ``dG`` comes from
a measured frequency response (``G_measured - G``) or, before any
measurement exists, from the structural modes of the spec.

The sweep designs the LQG/LTR controller for many designated bandwidths at
once (batched Riccati solutions and modal frequency responses, no Python
loop over designs) and reports the largest bandwidth that passes: the
paper's Figure 9.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.control import loop, lqg, ltr
from ambdesign.control.evidence import Evidence, evidence, loop_band
from ambdesign.control.sharing import BatchKeys, representatives
from ambdesign.control.sweep_sampled import SampledGates, SampledSettings, sampled_gates
from ambdesign.control.uncertainty import (
    ModellingError,
    error_from_measured,
    error_from_modes,
    errors_from_measured,
    errors_from_modes,
    mode_response,
    modelling_error,
    modelling_errors,
    modes_state_space,
    true_plant,
)
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace
from ambdesign.model import Design

__all__ = [
    "Evidence",
    "ModellingError",
    "SampledGates",
    "SampledSettings",
    "error_from_measured",
    "error_from_modes",
    "errors_from_measured",
    "errors_from_modes",
    "evidence",
    "loop_band",
    "mode_response",
    "modelling_error",
    "modelling_errors",
    "modes_state_space",
    "sampled_gates",
    "true_plant",
]

# numpy dtype generics are not tracked precisely by mypy here; shapes and units are in the docs.
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]


# --------------------------------------------------------------------------- batched designs


@dataclass(frozen=True, eq=False)
class Sweep:
    """Small-gain test of LQG/LTR designs over designated bandwidths (Figure 9).

    Attributes
    ----------
    bandwidths : ndarray, shape (k,)
        Designated bandwidths [Hz].
    recovery : ndarray, shape (k,)
        Recovery weight q of each design.
    stable : ndarray of bool, shape (k,)
        Nominal closed loop stable.
    ratio : ndarray, shape (k,)
        ``min_w 1 / (safety_factor |dG| |K S|)``: > 1 passes.
    worst_frequency : ndarray, shape (k,)
        Where the minimum is [Hz].
    passed : ndarray of bool, shape (k,)
        Stable and ``ratio > 1``.
    safety_factor : float
    frequency : ndarray, shape (f,)
        Test frequencies [Hz].
    error_magnitude : ndarray, shape (f,)
        ``|dG|`` [m/A].
    inverse_ks : ndarray, shape (k, f)
        ``1 / |K S|`` [m/A] of each design.
    largest_passing : float or None
        Top of the first contiguous run of passing bandwidths [Hz] (:func:`largest_of_run`).
    method : {"step", "bisect", "single"}
    sampled : SampledGates or None
        The sampled-loop gates of every design (None when not asked for); ``stable``
        and ``passed`` then include them.
    """

    bandwidths: FloatArray
    recovery: FloatArray
    stable: NDArray[np.bool_]
    ratio: FloatArray
    worst_frequency: FloatArray
    passed: NDArray[np.bool_]
    safety_factor: float
    frequency: FloatArray = field(repr=False)
    error_magnitude: FloatArray = field(repr=False)
    inverse_ks: FloatArray = field(repr=False)
    largest_passing: float | None = None
    method: str = "step"
    sampled: SampledGates | None = None
    evidence: Evidence | None = None

    @property
    def margin(self) -> FloatArray:
        """Relative small-gain margin ``ratio - 1`` of each design."""
        out: FloatArray = self.ratio - 1.0
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (curves left out)."""
        return {
            "method": self.method,
            "safety_factor": self.safety_factor,
            "largest_passing": self.largest_passing,
            "bandwidths": self.bandwidths.tolist(),
            "recovery": self.recovery.tolist(),
            "stable": self.stable.tolist(),
            "ratio": self.ratio.tolist(),
            "worst_frequency": self.worst_frequency.tolist(),
            "passed": self.passed.tolist(),
            "sampled": None if self.sampled is None else self.sampled.to_dict(),
            "evidence": None if self.evidence is None else self.evidence.to_dict(),
        }


def largest_of_run(bandwidths: FloatArray, passed: NDArray[np.bool_]) -> float | None:
    """Top of the first contiguous run of passing bandwidths (increasing), None when none passes.

    The small-gain test fails above a boundary; the sampled loop's lower gain margin can
    fail below one (a low bandwidth sits close to the unstable pole), so the run need not
    start at the lowest swept bandwidth.
    """
    idx = np.flatnonzero(passed)
    if idx.size == 0:
        return None
    first = int(idx[0])
    stop = np.flatnonzero(~passed[first:])
    last = first + (int(stop[0]) - 1 if stop.size else passed.size - first - 1)
    return float(bandwidths[last])


def evaluate_bandwidths(
    plant: StateSpace,
    error: ModellingError,
    bandwidths: FloatArray,
    *,
    grid: FloatArray,
    recovery: float | None = None,
    recovery_error: float = 0.1,
    safety_factor: float = 1.0,
    sampled: SampledSettings | None = None,
) -> Sweep:
    """Design and test every bandwidth at once (vectorised over designs).

    Parameters
    ----------
    plant : StateSpace
        Nominal plant.
    error : ModellingError
    bandwidths : ndarray, shape (k,)
        Designated bandwidths [Hz].
    grid : ndarray
        Frequency grid [Hz] on which target crossovers are found.
    recovery : float, optional
        Fixed q for every design (None: smallest meeting ``recovery_error``).
    recovery_error : float
    safety_factor : float
        Factor >= 1 on ``|dG|``.
    sampled : SampledSettings, optional
        Also judge each design's sampled loop (:func:`sampled_gates`); ``stable`` and
        ``passed`` then require it.

    Returns
    -------
    Sweep
        ``largest_passing``: top of the first contiguous run of passing bandwidths
        (:func:`largest_of_run`).
    """
    if safety_factor < 1:
        raise DesignError(f"expected a safety factor >= 1, instead received {safety_factor!r}")
    b = np.atleast_1d(np.asarray(bandwidths, dtype=float))
    aug = lqg.augment(plant)
    A_K, B_K, C_K, q = lqg.batch_designs(
        aug, b, grid=grid, recovery=recovery, recovery_error=recovery_error
    )
    k = b.size
    dg = np.abs(error.error)
    stable, ratio, i, inverse_ks = _small_gain((plant.A, plant.B, plant.C), (A_K, B_K, C_K),
                                               error.frequency, error.nominal[None, :], dg[None, :],
                                               safety_factor=safety_factor)
    passed = stable & (ratio > 1.0)
    gates = None
    if sampled is not None:
        gates = sampled_gates(A_K, B_K, C_K, sampled, grid)
        stable = stable & (gates.radius < 1.0)
        passed = passed & gates.passed & stable
    largest = largest_of_run(b, passed) if np.all(np.diff(b) > 0) else None
    return Sweep(
        bandwidths=b,
        recovery=q,
        stable=stable,
        ratio=ratio,
        worst_frequency=error.frequency[i],
        passed=passed,
        safety_factor=safety_factor,
        frequency=error.frequency,
        error_magnitude=dg,
        inverse_ks=inverse_ks,
        largest_passing=largest,
        method="step" if k > 1 else "single",
        sampled=gates,
    )


def _small_gain(plant: tuple[FloatArray, ...], controller: tuple[FloatArray, ...], frequency: FloatArray,
                nominal: ComplexArray, error_magnitude: FloatArray, *,
                safety_factor: float) -> tuple[NDArray[np.bool_], FloatArray, NDArray[np.intp], FloatArray]:
    """Nominal stability and the small-gain ratio (eq. 11) of k controllers on their plants.

    Parameters
    ----------
    plant : (A, B, C)
        Shapes (n, n), (n, 1), (1, n) shared, or (k, n, n), (k, n, 1), (k, 1, n).
    controller : (A_K, B_K, C_K)
        Shapes (k, m, m), (k, m, 1), (1, m) (:func:`lqg.compensator_matrices`).
    frequency : ndarray, shape (f,)
        [Hz].
    nominal, error_magnitude : ndarray, shape (1 or k, f)
        ``G(j w)`` [m/A] and ``|dG|`` [m/A].

    Returns
    -------
    stable, ratio, worst, inverse_ks : shapes (k,), (k,), (k,) indices into ``frequency``, (k, f)
    """
    A, B, C = plant
    A_K, B_K, C_K = controller
    k = A_K.shape[0]
    # Closed-loop A of u = -K y for every design: [[A, -B C_K], [B_K C, A_K]].
    n, m = A.shape[-1], A_K.shape[-1]
    Acl = np.zeros((k, n + m, n + m))
    Acl[:, :n, :n] = A
    Acl[:, :n, n:] = -B @ C_K
    Acl[:, n:, :n] = B_K @ C
    Acl[:, n:, n:] = A_K
    stable = np.max(np.linalg.eigvals(Acl).real, axis=1) < 0
    s = 2j * np.pi * frequency
    K = loop.modal_response(A_K, B_K, C_K, s)  # (k, f)
    ks = np.abs(K / (1.0 + nominal * K))
    inverse_ks = 1.0 / ks
    with np.errstate(divide="ignore"):
        r = inverse_ks / (safety_factor * error_magnitude)
    i = np.argmin(r, axis=1)
    return stable, r[np.arange(k), i], i, inverse_ks


def evaluate_designs(
    plants: Sequence[StateSpace],
    errors: Sequence[ModellingError],
    bandwidth: float,
    recovery: FloatArray,
    *,
    safety_factor: float = 1.0,
) -> list[Sweep]:
    """The small-gain test of one LQG/LTR design per plant, all plants as one stack.

    Plant ``i`` is designed at ``bandwidth`` with its recovery weight ``recovery[i]``
    (the q of its ``controller`` analysis) and tested against ``errors[i]``; the
    Riccati solutions are each member's own (``solve_care(separate=True)``), so each
    result is the test of that plant alone (:func:`evaluate_bandwidths` of its one
    bandwidth). The plants must share an order and the errors one frequency grid.

    Returns
    -------
    list of Sweep
        One single-row sweep per plant.
    """
    if safety_factor < 1:
        raise DesignError(f"expected a safety factor >= 1, instead received {safety_factor!r}")
    f = errors[0].frequency
    if any(not np.array_equal(e.frequency, f) for e in errors):
        raise DesignError("expected modelling errors on one frequency grid for a stack of designs")
    aug, _ = lqg.augment_stack(plants)
    k = len(plants)
    b = np.full(k, float(bandwidth))
    q = np.asarray(recovery, dtype=float).reshape(k)
    H = lqg.kalman_gain(aug, 1.0 / (2 * np.pi * b) ** 2)
    Gc = lqg.regulator_gain(aug, q)
    A_K, B_K, C_K = lqg.compensator_matrices(aug, Gc, H)
    dg = np.abs(np.stack([e.error for e in errors]))
    stable, ratio, i, inverse_ks = _small_gain(
        (np.stack([p.A for p in plants]), np.stack([p.B for p in plants]), np.stack([p.C for p in plants])),
        (A_K, B_K, C_K), f, np.stack([e.nominal for e in errors]), dg, safety_factor=safety_factor)
    passed = stable & (ratio > 1.0)
    out = []
    for j in range(k):
        one = slice(j, j + 1)
        out.append(Sweep(
            bandwidths=b[one], recovery=q[one], stable=stable[one], ratio=ratio[one],
            worst_frequency=f[i[one]], passed=passed[one], safety_factor=safety_factor, frequency=f,
            error_magnitude=dg[j], inverse_ks=inverse_ks[one],
            largest_passing=largest_of_run(b[one], passed[one]), method="single",
        ))
    return out


def bisect_bandwidth(
    plant: StateSpace,
    error: ModellingError,
    low: float,
    high: float,
    *,
    grid: FloatArray,
    recovery: float | None = None,
    recovery_error: float = 0.1,
    safety_factor: float = 1.0,
    tolerance: float = 0.1,
    sampled: SampledSettings | None = None,
) -> Sweep:
    """Largest passing designated bandwidth in ``[low, high]`` by bisection.

    A coarse step of 17 bandwidths finds the first passing run
    (:func:`largest_of_run`; the sampled loop can fail at the lowest
    bandwidths), then bisection refines its top edge, assuming one boundary
    between the run's top and the next coarse point. Returns every evaluated
    design, sorted, with ``largest_passing`` (None when no coarse point
    passes, ``high`` when the run reaches it).

    Parameters
    ----------
    tolerance : float
        Final bracket width [Hz].
    """
    kw: dict[str, Any] = {
        "grid": grid,
        "recovery": recovery,
        "recovery_error": recovery_error,
        "safety_factor": safety_factor,
        "sampled": sampled,
    }
    coarse_b = np.linspace(low, high, 17)
    coarse = evaluate_bandwidths(plant, error, coarse_b, **kw)
    tried = [coarse]
    top = largest_of_run(coarse_b, coarse.passed)
    largest: float | None
    if top is None or top == high:
        largest = top
    else:
        lo = top
        hi = float(coarse_b[np.flatnonzero(coarse_b == top)[0] + 1])
        while hi - lo > tolerance:
            mid = 0.5 * (lo + hi)
            one = evaluate_bandwidths(plant, error, np.array([mid]), **kw)
            tried.append(one)
            lo, hi = (mid, hi) if one.passed[0] else (lo, mid)
        largest = lo
    return concatenate(tried, method="bisect", largest_passing=largest)


def concatenate(
    parts: list[Sweep], *, method: str = "step", largest_passing: float | str | None = "contiguous"
) -> Sweep:
    """One sweep from several (same error and safety factor), sorted by bandwidth.

    ``largest_passing="contiguous"`` recomputes it from the passing run from the lowest bandwidth.
    """
    b = np.concatenate([t.bandwidths for t in parts])
    order = np.argsort(b, kind="stable")

    def cat(name: str) -> Any:
        return np.concatenate([getattr(t, name) for t in parts])[order]

    passed = cat("passed")
    sampled = None
    if all(t.sampled is not None for t in parts):
        sg = [t.sampled for t in parts]

        def cat_s(name: str) -> Any:
            return np.concatenate([getattr(g, name) for g in sg])[order]

        sampled = SampledGates(cat_s("radius"), cat_s("gain_margin"), cat_s("phase_margin"),
                               cat_s("delay_margin"), cat_s("peak_sensitivity"), cat_s("passed"),
                               sg[0].sample_rate, sg[0].delay)  # type: ignore[union-attr]
    if largest_passing == "contiguous":
        largest: float | None = largest_of_run(b[order], passed)
    else:
        largest = None if largest_passing is None else float(largest_passing)
    return Sweep(
        bandwidths=b[order],
        recovery=cat("recovery"),
        stable=cat("stable"),
        ratio=cat("ratio"),
        worst_frequency=cat("worst_frequency"),
        passed=passed,
        safety_factor=parts[0].safety_factor,
        frequency=parts[0].frequency,
        error_magnitude=parts[0].error_magnitude,
        inverse_ks=np.concatenate([t.inverse_ks for t in parts])[order],
        largest_passing=largest,
        method=method,
        sampled=sampled,
    )


def sweep_bandwidths(low: float, high: float, *, step: float | None = None) -> FloatArray:
    """Bandwidths ``low, low + step, ..., high`` [Hz] (default step 1 Hz, at least 2 points)."""
    if not 0 < low < high:
        raise DesignError(
            f"expected 0 < from < to for the bandwidth sweep, instead received {low!r}, {high!r}"
        )
    st = 1.0 if step is None else step
    if not st > 0:
        raise DesignError(f"expected a positive sweep step [Hz], instead received {step!r}")
    n = max(2, math.floor((high - low) / st + 1e-9) + 1)
    out: FloatArray = low + st * np.arange(n)
    return out[out <= high + 1e-9]


# --------------------------------------------------------------------------- the analysis


@dataclass(frozen=True, eq=False)
class Robustness:
    """Analysis ``robust``: the small-gain test of the chosen design.

    Attributes
    ----------
    error : ModellingError or None
        None when the design has neither measured data nor structural modes.
    test : Sweep or None
        The chosen bandwidth (one design, the q of the ``controller`` analysis).
    bandwidth : float
        Chosen designated bandwidth [Hz].
    safety_factor : float
    """

    error: ModellingError | None
    test: Sweep | None
    bandwidth: float
    safety_factor: float
    evidence: Evidence | None = None

    @property
    def available(self) -> bool:
        """Whether a modelling error was available to test against."""
        return self.error is not None

    @property
    def ratio(self) -> float:
        """Small-gain ratio of the chosen design (> 1 passes)."""
        return float(self.test.ratio[0]) if self.test is not None else math.nan

    @property
    def passed(self) -> bool:
        """Whether the chosen design passes."""
        return bool(self.test.passed[0]) if self.test is not None else False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        t = self.test
        return {
            "available": self.available,
            "bandwidth": self.bandwidth if math.isfinite(self.bandwidth) else None,
            "safety_factor": self.safety_factor,
            "error": None if self.error is None else self.error.to_dict(),
            "ratio": None if t is None else float(t.ratio[0]),
            "margin": None if t is None else float(t.ratio[0] - 1.0),
            "worst_frequency": None if t is None else float(t.worst_frequency[0]),
            "passed": None if t is None else bool(t.passed[0]),
            "evidence": None if self.evidence is None else self.evidence.to_dict(),
        }


def analyse(design: Design, results: Any) -> Robustness:
    """Analysis ``robust``: the small-gain test (eq. 11) of the chosen controller (a batch of one).

    An LQG/LTR design is re-evaluated through the batched path (its bandwidth and q);
    a given controller through :func:`evaluate_controller`.
    """
    return analyse_batch([design], [results])[0]


def _inputs(design: Design, results: Any, keys: BatchKeys) -> tuple[Any, ...]:
    """What the small-gain test of a design reads (variants with bit-identical inputs share it)."""
    c = design.controller
    chosen = results["controller"]
    measured = results["frf"]
    ltr_design = c.type == "ltr"
    return (c, chosen.plant, chosen.frequency, chosen.loop,
            chosen.recovery if ltr_design else chosen.controller,
            measured is not None and measured.available,
            None if measured is None else measured.frequency,
            None if measured is None else measured.response,
            design.plant.structural_modes, keys.frequencies(design))


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[Robustness]:
    """Batch entry point ``robust``: one small-gain test per distinct set of inputs, stacked.

    The test reads the chosen controller (its plant, loop, q or given controller), the
    measured response or structural modes, the controller settings and the analysis grid
    (:func:`_inputs`); variants whose inputs are bit-identical (a tolerance study of an
    identified plant: all of them) share one result. The distinct LQG/LTR tests that
    share their settings, data and plant order (a study of a physics plant: one plant per
    variant) are one stack (:func:`evaluate_designs`, each plant's test as alone); a
    given controller is tested on its own.
    """
    keys = BatchKeys()  # designs and results keep the keyed objects alive
    inputs = [_inputs(d, r, keys) for d, r in zip(designs, results, strict=True)]
    rep, distinct = representatives([keys.key(x) for x in inputs])
    done: dict[int, Robustness] = {}
    stacks: dict[Any, list[int]] = {}
    for i in distinct:
        if designs[i].controller.type != "ltr":
            done[i] = _analyse_one(designs[i], results[i])
            continue
        c, plant, _, _, _, *data = inputs[i]  # the same inputs but the variant's own plant and design
        stacks.setdefault(keys.key((c, plant.order, *data)), []).append(i)
    for idx in stacks.values():
        made = _analyse_ltr([designs[i] for i in idx], [results[i] for i in idx])
        done.update(zip(idx, made, strict=True))
    return [done[r] for r in rep]


def _analyse_one(design: Design, results: Any) -> Robustness:
    """The small-gain test of one design (:func:`analyse`)."""
    c = design.controller
    if c.type == "ltr":
        return _analyse_ltr([design], [results])[0]
    chosen = results["controller"]
    error = modelling_error(design, chosen.plant, results["frf"])
    if error is None:
        return Robustness(None, None, c.bandwidth, c.safety_factor)
    ev = evidence(error, loop_band(chosen.frequency, chosen.loop))
    test = evaluate_controller(chosen.plant, error, chosen.controller, safety_factor=c.safety_factor)
    return Robustness(error, test, math.nan, c.safety_factor, ev)


def _analyse_ltr(designs: Sequence[Design], results: Sequence[Any]) -> list[Robustness]:
    """The small-gain tests of LQG/LTR designs sharing settings, data and plant order (one stack)."""
    c = designs[0].controller
    chosen = [r["controller"] for r in results]
    errors = modelling_errors(designs[0], [x.plant for x in chosen], results[0]["frf"])
    if errors is None:
        return [Robustness(None, None, c.bandwidth, c.safety_factor) for _ in designs]
    tests = evaluate_designs([x.plant for x in chosen], errors, c.bandwidth,
                             np.array([x.recovery for x in chosen]), safety_factor=c.safety_factor)
    return [Robustness(e, t, c.bandwidth, c.safety_factor, evidence(e, loop_band(x.frequency, x.loop)))
            for e, t, x in zip(errors, tests, chosen, strict=True)]


def evaluate_controller(plant: StateSpace, error: ModellingError, K: StateSpace, *,
                        safety_factor: float = 1.0) -> Sweep:
    """The small-gain test (eq. 11) of one given continuous controller, as a one-row :class:`Sweep`.

    ``bandwidths`` and ``recovery`` are NaN (no LQG/LTR design).
    """
    if safety_factor < 1:
        raise DesignError(f"expected a safety factor >= 1, instead received {safety_factor!r}")
    from ambdesign.lti import feedback_negative

    stable = bool(np.all(feedback_negative(plant, K).poles().real < 0))
    k = loop.freqresp(K, error.frequency)
    inverse_ks = 1.0 / np.abs(k / (1.0 + error.nominal * k))
    dg = np.abs(error.error)
    with np.errstate(divide="ignore"):
        r = inverse_ks / (safety_factor * dg)
    i = int(np.argmin(r))
    nan = np.array([math.nan])
    return Sweep(
        bandwidths=nan, recovery=nan, stable=np.array([stable]), ratio=np.array([r[i]]),
        worst_frequency=np.array([error.frequency[i]]), passed=np.array([stable and r[i] > 1.0]),
        safety_factor=safety_factor, frequency=error.frequency, error_magnitude=dg,
        inverse_ks=inverse_ks[None, :], largest_passing=None, method="single",
    )


def sweep_design(
    design: Design,
    results: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    step: float | None = None,
    method: Literal["step", "bisect"] = "step",
    safety_factor: float | None = None,
) -> Sweep | None:
    """The bandwidth sweep of a design (None without a modelling error).

    Defaults come from ``design.controller`` (sweep range, safety factor,
    recovery settings); every design uses the automatic q unless the spec
    fixes one.
    """
    c = design.controller
    plant = lqg.nominal_plant(design, results)
    error = modelling_error(design, plant, results["frf"])
    if error is None:
        return None
    lo = c.sweep_from if low is None else low
    hi = c.sweep_to if high is None else high
    sf = c.safety_factor if safety_factor is None else safety_factor
    kw: dict[str, Any] = {
        "grid": lqg.design_frequencies(design),
        "recovery": c.recovery,
        "recovery_error": c.recovery_error,
        "safety_factor": sf,
        "sampled": sampled_settings(design, results),
    }
    if method == "bisect":
        out = bisect_bandwidth(plant, error, lo, hi, **kw)
    else:
        out = evaluate_bandwidths(plant, error, sweep_bandwidths(lo, hi, step=step), **kw)
    return dataclasses.replace(out, evidence=sweep_evidence(design, plant, error, lo, hi))


def sweep_evidence(design: Design, plant: StateSpace, error: ModellingError, low: float,
                   high: float) -> Evidence:
    """The evidence of a sweep: the loop band of its lowest and highest bandwidth designs together."""
    c = design.controller
    grid = lqg.design_frequencies(design)
    lows, highs = [], []
    for bw in (low, high):
        d = ltr.ltr_design(plant, bandwidth=bw, sample_rate=c.sample_rate, frequency=grid,
                           recovery=c.recovery, recovery_error=c.recovery_error)
        a, b = loop_band(d.frequency, d.loop)
        lows.append(a)
        highs.append(b)
    return evidence(error, (min(lows), max(highs)))


def sampled_settings(design: Design, results: Any) -> SampledSettings:
    """The spec's sampled loop for the sweep: loop plant, sample rate, delay, prewarp."""
    from ambdesign.control.sampled_loop import loop_plant

    c = design.controller
    plant, _ = loop_plant(design, results)
    return SampledSettings(plant, c.sample_rate, c.delay, c.prewarp)


@dataclass(frozen=True, eq=False)
class BandwidthSweep:
    """Analysis ``bandwidth_sweep``: the spec's sweep range at 1 Hz steps.

    Attributes
    ----------
    sweep : Sweep or None
        None when the design has no modelling error.
    """

    sweep: Sweep | None

    @property
    def largest_passing(self) -> float | None:
        """Largest passing designated bandwidth [Hz]."""
        return None if self.sweep is None else self.sweep.largest_passing

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"sweep": None if self.sweep is None else self.sweep.to_dict()}


def analyse_sweep(design: Design, results: Any) -> BandwidthSweep:
    """Analysis ``bandwidth_sweep`` (kept out of ``check``'s path: about 0.1 s)."""
    return BandwidthSweep(sweep_design(design, results))
