"""Run-up through resonance: the rotor accelerating from rest to rated speed.

The paper accepts a tilt resonance below rated speed "as long as the rotor
accelerates fast enough" (Yeh 2015, sec. 3). This module integrates the
equations of :mod:`ambdesign.rotor.rigid` with the spin speed ramping from 0 to
rated at a constant angular acceleration alpha (from the spec, or motor
torque / I_a), the unbalance phase being phi(t) = integral of W dt =
W^2 / (2 alpha), followed by a dwell at rated speed long enough for the
post-resonance beating to show. It reports the peak radial and tilt
amplitudes and the peak displacement at the checked planes, and the minimum
acceleration that keeps that peak within the vibration limit.

Integrator
----------
State ``w = [u, p]`` with ``p = Mc u' + W Gc u`` (complex coordinates of
:mod:`ambdesign.rotor.rigid`); in it the equations read ``w' = A(W) w + B f(t)``
with A depending on the speed only (the alpha Gc u term is absorbed). The
speed axis is cut into steps of equal speed increment; over each step A is
frozen at the step's mid speed and the forcing is the exponential
``Fc (W_m^2 - j alpha) e^{j (phi_k + W_m tau)}`` (the mid-point rule is
exact for the phase of a linear speed ramp). Each step is then solved
exactly in the eigenbasis of A (an exponential integrator; Hochbruck and
Ostermann, Acta Numerica 19, 2010, sec. 2):

    z(dt) = e^{Lambda dt} z(0) + (e^{j W_m dt} - e^{Lambda dt}) / (j W_m - Lambda) beta

so the step is not limited by the whirl period, only by how fast the speed
changes. All eigen-decompositions are one batched solve shared by every
acceleration (A depends on W only), and many rotors and accelerations run at
once: the integrator, written in the frame rotating with the unbalance, is
:mod:`ambdesign.rotor.ramp`, the lockstep search
:mod:`ambdesign.rotor.runup_search`. The dwell at rated speed is evaluated in
closed form at its sample times.

The complex coordinate gives the whirl radius directly: ``|u_r + z u_phi|``
is the instantaneous radial displacement at height z, so the sampled
values are the envelope.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor import ramp, runup_search
from ambdesign.rotor.rigid import RotorModel
from ambdesign.rotor.runup_search import (  # the search's results, re-exported here where they are read
    DeferredMinimum,
    DeferredSearch,
    MinimumAcceleration,
    SearchSettings,
    minima,
)

# numpy's dtype inference through exp/broadcast_to is looser than float64/complex128
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]
IntArray = NDArray[Any]
BoolArray = NDArray[Any]

#: speed steps of the ramp (accuracy: see tests/test_runup.py against an RK45 reference)
RAMP_STEPS = 400
#: bracket of the minimum-acceleration search [rad/s^2]
SEARCH_RANGE = (1e-1, 1e6)


@dataclass(frozen=True)
class Trajectory:
    """Time histories of one or several run-ups (leading axis: acceleration).

    Attributes
    ----------
    acceleration : ndarray, shape (K,)
        [rad/s^2].
    time : ndarray, shape (K, n)
        [s] at the step ends.
    speed : ndarray, shape (K, n)
        [rad/s].
    u : ndarray, shape (K, n, 2)
        Complex ``[u_r, u_phi]`` [m, rad].
    displacement : ndarray, shape (K, n, p)
        Radial displacement at the planes [m].
    """

    acceleration: FloatArray
    time: FloatArray
    speed: FloatArray
    u: ComplexArray
    displacement: FloatArray


@dataclass(frozen=True, eq=False)
class Plan:
    """What every run-up of one rotor shares: the speed steps and their eigen-decompositions.

    Build with :func:`plan`; :func:`simulate` then costs only the step
    operators and the recursion.
    """

    model: RotorModel
    rated_speed: float
    steps: int
    basis: ramp.Basis
    dwell: float
    dwell_steps: int


def dwell_settings(model: RotorModel, speed: float) -> tuple[float, int]:
    """Dwell duration and step count at a constant speed (:func:`ambdesign.rotor.ramp.dwell_settings`).

    Three periods of the slowest beat between the forcing and a whirl mode
    (capped at 5 s), sampled at 12 points per period of the fastest beat.

    Returns
    -------
    duration : float
        [s]
    steps : int
    """
    stack = ramp.Stack.of([model])
    rated = np.array([speed], float)
    duration, steps = ramp.dwell_settings(ramp.rated_eigenvalues(stack, rated)[0], rated)
    return float(duration[0]), int(steps[0])


def plan(
    model: RotorModel, rated_speed: float, *, steps: int = RAMP_STEPS, dwell: tuple[float, int] | None = None
) -> Plan:
    """Prepare run-ups of ``model`` from rest to ``rated_speed`` in ``steps`` equal speed steps.

    Parameters
    ----------
    dwell : (float, int), optional
        Dwell duration [s] and steps at rated speed (default :func:`dwell_settings`).
    """
    settings = None if dwell is None else (np.array([float(dwell[0])]), np.array([int(dwell[1])]))
    basis = ramp.prepare(ramp.Stack.of([model]), np.array([rated_speed], float), steps=steps, dwell=settings)
    return Plan(model, rated_speed, steps, basis, float(basis.dwell[0]), int(basis.dwell_steps[0]))


def _history_axes(
    rated: float, steps: int, dwell: float, dwell_steps: int, acceleration: float
) -> tuple[FloatArray, FloatArray]:
    """Sample times [s] and speeds [rad/s]: the ramp's step ends, then the dwell's samples."""
    dw = rated / steps
    w_end = np.arange(steps) * dw + dw
    hdt = dwell / dwell_steps
    time = np.concatenate([w_end / acceleration, rated / acceleration + hdt * (1 + np.arange(dwell_steps))])
    speed = np.concatenate([w_end, np.full(dwell_steps, rated)])
    return time, speed


def simulate(
    model: RotorModel | Plan,
    accelerations: FloatArray,
    rated_speed: float | None = None,
    *,
    steps: int = RAMP_STEPS,
) -> Trajectory:
    """Run-ups from rest to rated speed at each acceleration, then a dwell at rated speed.

    Parameters
    ----------
    model : RotorModel or Plan
        A plan (from :func:`plan`) avoids repeating the eigen-solves.
    accelerations : ndarray, shape (K,)
        Constant spin accelerations [rad/s^2] (> 0).
    rated_speed : float
        [rad/s] (taken from the plan when one is given).
    steps : int
        Equal speed steps of the ramp (without a plan).

    Returns
    -------
    Trajectory
        ``u`` in the fixed frame (the rotating-frame solution of
        :mod:`ambdesign.rotor.ramp` times ``e^{j phi}``).
    """
    pl = _plan_of(model, rated_speed, steps, "simulate")
    acc = _accelerations(accelerations)
    runs = ramp.run(pl.basis, np.zeros(acc.size, int), acc, keep=range(acc.size))
    wr, n = pl.rated_speed, pl.steps
    axes = [_history_axes(wr, n, pl.dwell, pl.dwell_steps, a) for a in acc]
    time = np.array([t for t, _ in axes])
    speed = np.array([w for _, w in axes])
    rotating = np.array([runs.history[k] for k in range(acc.size)])  # (K, N, 2)
    dw = wr / n
    phase = np.concatenate(
        [
            ((np.arange(n) * dw + dw)[None, :] ** 2) / (2 * acc[:, None]),
            wr**2 / (2 * acc[:, None]) + wr * (time[:, n:] - (wr / acc)[:, None]),
        ],
        axis=1,
    )
    return Trajectory(acc, time, speed, rotating * np.exp(1j * phase)[..., None], _planes(pl.model, rotating))


def _plan_of(model: RotorModel | Plan, rated_speed: float | None, steps: int, caller: str) -> Plan:
    if isinstance(model, Plan):
        return model
    if rated_speed is None:
        raise TypeError(f"{caller}: expected rated_speed with a RotorModel, instead received None")
    return plan(model, rated_speed, steps=steps)


def _accelerations(accelerations: FloatArray) -> FloatArray:
    acc = np.atleast_1d(np.asarray(accelerations, dtype=float))
    if np.any(acc <= 0):
        from ambdesign.errors import DesignError

        raise DesignError(f"run-up: expected accelerations > 0 rad/s^2, instead received {acc.tolist()!r}")
    return acc


def _planes(model: RotorModel, u: ComplexArray) -> FloatArray:
    """|u_r + z u_phi| at the model's planes, (..., 2) -> (..., p)."""
    z = np.array([pl.z for pl in model.planes])
    out: FloatArray = np.abs(u[..., :1] + z * u[..., 1:2])
    return out


def constant_speed(model: RotorModel, speed: float, duration: float, *, steps: int = 2000) -> Trajectory:
    """Response from rest to the unbalance switched on at a constant speed (a check of the integrator).

    The dwell's closed form of :mod:`ambdesign.rotor.ramp` from a rotor at rest.

    Parameters
    ----------
    speed : float
        [rad/s].
    duration : float
        [s].
    steps : int
        Time samples.
    """
    basis = ramp.prepare(
        ramp.Stack.of([model]), np.array([speed]), steps=1, dwell=(np.array([duration]), np.array([steps]))
    )
    _, forced, _ = ramp.dwell_tables(basis, np.zeros(1, int))
    t = duration / steps * np.arange(1, steps + 1)
    u = forced * np.exp(1j * speed * t)[None, :, None]
    return Trajectory(np.zeros(1), t[None, :], np.full((1, steps), speed), u, _planes(model, forced))


def peak_displacement(pl: Plan, accelerations: FloatArray) -> FloatArray:
    """Peak radial displacement over the planes during each run-up and dwell [m], shape (K,)."""
    acc = _accelerations(accelerations)
    out: FloatArray = ramp.run(pl.basis, np.zeros(acc.size, int), acc).peak
    return out


def quasi_static_peak(model: RotorModel, rated_speed: float, *, points: int = 4000) -> float:
    """Largest steady plane amplitude from 0 to rated speed [m]: the run-up peak as alpha -> 0."""
    stack = ramp.Stack.of([model])
    return float(runup_search.quasi_static_peaks(stack, np.array([rated_speed], float), points=points)[0])


def minimum_acceleration(
    model: RotorModel | Plan,
    limit: float,
    *,
    rated_speed: float | None = None,
    rtol: float = 5e-3,
    batch: int = 3,
    grid_points: int = 12,
    steps: int = RAMP_STEPS,
    search_range: tuple[float, float] = SEARCH_RANGE,
) -> MinimumAcceleration:
    """Smallest acceleration keeping the run-up peak within ``limit``: batched bisection.

    A log-spaced grid of accelerations over ``search_range``, integrated
    together, brackets the answer: the first passing acceleration and the
    failing one below it. Each round then splits the bracket at ``batch``
    log-spaced interior points integrated together, until its ratio is below
    ``1 + rtol`` (bisection generalised to ``batch + 1`` parts per round).
    The peak need not fall monotonically with the acceleration: a very fast
    start rings the modes near rated speed, so the upper end of the passing
    window is located the same way. No search when the quasi-static peak
    (:func:`quasi_static_peak`) is within ``limit``. Many rotors at once:
    :func:`ambdesign.rotor.runup_search.search`.

    Parameters
    ----------
    model : RotorModel or Plan
    limit : float
        Allowed peak displacement at the planes [m].
    rated_speed : float
        [rad/s] (taken from the plan when one is given).
    rtol : float
        Relative width of the final bracket.
    batch : int
        Accelerations integrated per refinement round.
    grid_points : int
        Accelerations of the bracketing grid.
    steps : int
        Ramp steps of each run-up.
    search_range : (float, float)
        [rad/s^2].

    Returns
    -------
    MinimumAcceleration
    """
    pl = _plan_of(model, rated_speed, steps, "minimum_acceleration")
    lim = np.array([limit], float)
    settings = SearchSettings(rtol, batch, grid_points, search_range)
    passes = runup_search.quasi_static_passes(pl.basis.stack, pl.basis.rated, lim, points=4000)
    return minima(pl.basis, lim, passes, settings)[0][0]


def acceleration_of(design: Design) -> tuple[float | None, str]:
    """The run-up acceleration of a design [rad/s^2] and where it comes from.

    ``runup.acceleration``, else ``runup.motor_torque / I_a`` (net torque,
    no aerodynamic drag), else None.
    """
    ru = design.runup
    if ru is None:
        return None, "none"
    if ru.acceleration is not None:
        return ru.acceleration, "acceleration"
    if ru.motor_torque is not None:
        return ru.motor_torque / design.rotor.inertia_polar, "motor_torque / inertia_polar"
    return None, "none"


def runup_limits(design: Design, model: RotorModel) -> FloatArray:
    """Peak displacement the run-up may reach at each clearance plane [m], shape (p,).

    The spec's limit of the ``runup-amplitude`` gate at every plane when set,
    else each plane's radial clearance (:mod:`ambdesign.rotor.clearance`): the
    paper's criterion for an accepted transient resonance is that the rotor
    "will not collide with the stator" (sec. 3). The steady limits apply where
    the rotor dwells (``unbalance-amplitude``).
    """
    cfg = design.gates.get("runup-amplitude")
    if cfg is not None and cfg.limit is not None:
        return np.full(len(model.planes), cfg.limit)
    return np.array([p.radial for p in model.planes], float)


@dataclass(frozen=True)
class RunUp:
    """Result of the ``runup`` analysis.

    Attributes
    ----------
    acceleration : float or None
        Spin acceleration of the spec [rad/s^2] (None: the spec gives none).
    acceleration_source : str
        ``acceleration``, ``motor_torque / inertia_polar`` or ``none``.
    rated_speed : float
        [rad/s].
    duration : float
        Ramp time rated_speed / acceleration [s] (nan without acceleration).
    limit : float
        Peak displacement allowed at the binding plane [m] (:func:`runup_limits`;
        the smallest plane's without a run-up).
    vibration_limit : float
        The steady limit of that plane, for comparison [m].
    peak_radial : float
        Peak radial amplitude of the pivot O [m].
    peak_tilt : float
        Peak tilt amplitude [rad].
    peak_displacement : float
        Peak displacement at the binding plane [m]: the plane whose peak is the
        largest fraction of its limit (not necessarily the largest peak).
    peak_plane : str
        The binding plane.
    peak_speed : float
        Spin speed at that peak [rad/s].
    plane_names : tuple of str
    minimum : MinimumAcceleration or DeferredMinimum
        Minimum acceleration keeping every plane within its own limit
        (searched when first read: :class:`DeferredMinimum`).
    time, speed : ndarray, shape (n,)
        History [s], [rad/s] (empty without acceleration).
    radial, tilt : ndarray, shape (n,)
        Envelopes [m], [rad].
    displacement : ndarray, shape (n, p)
        Plane envelopes [m].
    plane_limits : ndarray, shape (p,)
        Each plane's run-up limit [m].
    plane_peaks : ndarray, shape (p,)
        Each plane's peak [m] (nan without a run-up).
    plane_speeds : ndarray, shape (p,)
        Speed at each plane's peak [rad/s] (nan without a run-up).
    stable : bool
        False when the rotor is statically unstable
        (:mod:`ambdesign.rotor.stability`): then nothing is integrated, every
        peak and the minimum acceleration are nan (no run-up keeps a
        divergent rotor within any limit).
    note : str
        The rotor model's note.
    """

    acceleration: float | None
    acceleration_source: str
    rated_speed: float
    duration: float
    limit: float
    vibration_limit: float
    peak_radial: float
    peak_tilt: float
    peak_displacement: float
    peak_plane: str
    peak_speed: float
    plane_names: tuple[str, ...]
    minimum: MinimumAcceleration | DeferredMinimum
    time: FloatArray
    speed: FloatArray
    radial: FloatArray
    tilt: FloatArray
    displacement: FloatArray
    plane_limits: FloatArray = field(default_factory=lambda: np.zeros(0))
    plane_peaks: FloatArray = field(default_factory=lambda: np.zeros(0))
    plane_speeds: FloatArray = field(default_factory=lambda: np.zeros(0))
    stable: bool = True
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI; histories decimated to at most 500 points)."""
        step = max(1, self.time.size // 500)
        return {
            "stable": self.stable,
            "model": self.note,
            "acceleration": self.acceleration,
            "acceleration_source": self.acceleration_source,
            "rated_speed": self.rated_speed,
            "duration": self.duration,
            "limit": self.limit,
            "vibration_limit": self.vibration_limit,
            "peak_radial": self.peak_radial,
            "peak_tilt": self.peak_tilt,
            "peak_displacement": self.peak_displacement,
            "peak_plane": self.peak_plane,
            "peak_speed": self.peak_speed,
            "planes": [
                {
                    "name": n,
                    "limit": float(lim),
                    "peak": float(pk) if math.isfinite(pk) else None,
                    "speed": float(w) if math.isfinite(w) else None,
                }
                for n, lim, pk, w in zip(
                    self.plane_names, self.plane_limits, self.plane_peaks, self.plane_speeds, strict=True
                )
            ],
            "minimum_acceleration": self.minimum.to_dict(),
            "history": {
                "time": self.time[::step].tolist(),
                "speed": self.speed[::step].tolist(),
                "radial": self.radial[::step].tolist(),
                "tilt": self.tilt[::step].tolist(),
                "displacement": self.displacement[::step].T.tolist(),
            },
        }


def runup(
    model: RotorModel,
    *,
    acceleration: float | None,
    rated_speed: float,
    limit: float,
    vibration_limit: float,
    source: str = "acceleration",
    rtol: float = 2e-3,
) -> RunUp:
    """Run-up at the given acceleration and the minimum acceleration against ``limit`` at every plane."""
    case = _Case(model, acceleration, source, rated_speed, np.full(len(model.planes), limit), vibration_limit)
    return _runups([case], rtol=rtol)[0]


@dataclass(frozen=True, eq=False)
class _Case:
    """What :func:`runup` reads of one rotor."""

    model: RotorModel
    acceleration: float | None
    source: str
    rated_speed: float
    limits: FloatArray
    vibration_limit: float | None

    @property
    def limit(self) -> float:
        """The smallest plane limit [m] (what a result without a binding plane names)."""
        return float(np.min(self.limits))

    def steady(self, p: int) -> float:
        """The steady limit of plane p [m] (the case's when it gives one)."""
        return self.model.planes[p].limit if self.vibration_limit is None else self.vibration_limit


def _runups(cases: Sequence[_Case], *, rtol: float) -> list[RunUp]:
    """:func:`runup` of many rotors: stacked by structure, every rotor's run-ups integrated together."""
    out: list[RunUp | None] = [None] * len(cases)
    groups: dict[tuple[bool, int], list[int]] = {}
    for i, c in enumerate(cases):
        groups.setdefault(ramp.structure(c.model), []).append(i)
    settings = SearchSettings(rtol, 3, 12, SEARCH_RANGE)
    for members in groups.values():
        cs = [cases[i] for i in members]
        rated = np.array([c.rated_speed for c in cs], float)
        limits = np.array([c.limits for c in cs], float)
        # peaks as fractions of each plane's limit: every plane within its own is a peak <= 1
        stack = ramp.Stack.of([c.model for c in cs], limits=limits)
        basis = ramp.prepare(stack, rated, steps=RAMP_STEPS)
        given = [k for k, c in enumerate(cs) if c.acceleration is not None]
        accs = _accelerations(np.array([cs[k].acceleration for k in given], float))
        runs = ramp.run(basis, np.array(given, int), accs, keep=range(len(given)))
        histories = {k: runs.history[e] for e, k in enumerate(given)}
        search = DeferredSearch(basis, np.ones(len(cs)), settings, limits.min(axis=1))
        for k, c in enumerate(cs):
            out[members[k]] = _result(c, basis, k, DeferredMinimum(search, k), histories.get(k))
    return [r for r in out if r is not None]


def _result(
    c: _Case,
    basis: ramp.Basis,
    k: int,
    minimum: MinimumAcceleration | DeferredMinimum,
    history: ComplexArray | None,
) -> RunUp:
    """The RunUp of rotor k of a basis from its rotating-frame history (None: no acceleration)."""
    names = tuple(p.name for p in c.model.planes)
    nan = math.nan
    none = np.full(len(names), nan)
    if c.acceleration is None or history is None:
        empty = np.zeros(0)
        return RunUp(
            None,
            "none",
            c.rated_speed,
            nan,
            c.limit,
            c.steady(int(np.argmin(c.limits))),
            nan,
            nan,
            nan,
            "",
            nan,
            names,
            minimum,
            empty,
            empty,
            empty,
            empty,
            np.zeros((0, len(names))),
            plane_limits=c.limits.copy(),
            plane_peaks=none,
            plane_speeds=none.copy(),
        )
    acceleration = c.acceleration
    time, speed = _history_axes(
        c.rated_speed, basis.steps, float(basis.dwell[k]), int(basis.dwell_steps[k]), acceleration
    )
    disp = _planes(c.model, history)
    radial, tilt = np.abs(history[:, 0]), np.abs(history[:, 1])
    at = np.argmax(disp, axis=0)  # each plane's peak sample
    peaks = disp[at, np.arange(len(names))]
    p = int(np.argmax(peaks / c.limits))  # the binding plane: largest peak / limit
    return RunUp(
        acceleration=acceleration,
        acceleration_source=c.source,
        rated_speed=c.rated_speed,
        duration=c.rated_speed / acceleration,
        limit=float(c.limits[p]),
        vibration_limit=c.steady(p),
        peak_radial=float(radial.max()),
        peak_tilt=float(tilt.max()),
        peak_displacement=float(peaks[p]),
        peak_plane=names[p],
        peak_speed=float(speed[at[p]]),
        plane_names=names,
        minimum=minimum,
        time=time,
        speed=speed,
        radial=radial,
        tilt=tilt,
        displacement=disp,
        plane_limits=c.limits.copy(),
        plane_peaks=peaks,
        plane_speeds=speed[at],
    )


def unstable_runup(
    model: RotorModel,
    *,
    acceleration: float | None,
    source: str,
    rated_speed: float,
    limit: float,
    vibration_limit: float,
    plane_limits: FloatArray | None = None,
) -> RunUp:
    """The run-up result of a statically unstable rotor: no numbers, only the fact."""
    nan = math.nan
    empty = np.zeros(0)
    names = tuple(p.name for p in model.planes)
    lims = np.full(len(names), limit) if plane_limits is None else np.asarray(plane_limits, float)
    return RunUp(
        acceleration,
        source,
        rated_speed,
        rated_speed / acceleration if acceleration else nan,
        limit,
        vibration_limit,
        nan,
        nan,
        nan,
        "",
        nan,
        names,
        MinimumAcceleration(nan, nan, limit, (nan, nan), 0),
        empty,
        empty,
        empty,
        empty,
        np.zeros((0, len(names))),
        plane_limits=lims,
        plane_peaks=np.full(len(names), nan),
        plane_speeds=np.full(len(names), nan),
        stable=False,
        note=model.note,
    )


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[RunUp]:
    """Batch entry point ``runup`` (:data:`ambdesign.analyses.BATCHED`): the stable rotors at once.

    Nothing is integrated for a statically unstable rotor (:func:`unstable_runup`).
    """
    import dataclasses

    from ambdesign.rotor.rigid import analyse_model

    out: list[RunUp | None] = [None] * len(designs)
    stable: list[int] = []
    cases: list[_Case] = []
    for i, (design, res) in enumerate(zip(designs, results, strict=True)):
        acc, source = acceleration_of(design)
        model = analyse_model(design, res)
        case = _Case(model, acc, source, design.rotor.rated_speed, runup_limits(design, model), None)
        if res["static_stability"].stable:
            stable.append(i)
            cases.append(case)
        else:
            out[i] = unstable_runup(
                model,
                acceleration=acc,
                source=source,
                rated_speed=case.rated_speed,
                limit=case.limit,
                vibration_limit=case.steady(int(np.argmin(case.limits))),
                plane_limits=case.limits,
            )
    for i, r, c in zip(stable, _runups(cases, rtol=2e-3), cases, strict=True):
        out[i] = dataclasses.replace(r, note=c.model.note)
    return [r for r in out if r is not None]


def analyse(design: Design, results: Any) -> RunUp:
    """Analysis entry point ``runup``: the batch entry point on one design."""
    return analyse_batch([design], [results])[0]
