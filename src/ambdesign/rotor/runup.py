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
acceleration (A depends on W only), and several accelerations run at once.

The complex coordinate gives the whirl radius directly: ``|u_r + z u_phi|``
is the instantaneous radial displacement at height z, so the sampled
values are the envelope.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor.rigid import RotorModel, eig_blocks

# numpy's dtype inference through exp/broadcast_to is looser than float64/complex128
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]

#: speed steps of the ramp (accuracy: see tests/test_runup.py against an RK45 reference)
RAMP_STEPS = 400
#: bracket of the minimum-acceleration search [rad/s^2]
SEARCH_RANGE = (1e-1, 1e6)


@dataclass(frozen=True, eq=False)
class _Grid:
    """Eigen-decomposition of A(W) at a set of step speeds (shared by all accelerations)."""

    speed: FloatArray  # (n,) step (mid) speeds [rad/s]
    lam: ComplexArray  # (n, 4) eigenvalues
    vec: ComplexArray  # (n, 4, 4) eigenvectors V
    vinv: ComplexArray  # (n, 4, 4) V^-1
    beta: ComplexArray  # (n, 4) V^-1 B Fc

    def repeat(self, n: int) -> _Grid:
        """The same single-speed grid for n steps."""
        return _Grid(
            np.broadcast_to(self.speed[:1], (n,)),
            np.broadcast_to(self.lam[:1], (n, 4)),
            np.broadcast_to(self.vec[:1], (n, 4, 4)),
            np.broadcast_to(self.vinv[:1], (n, 4, 4)),
            np.broadcast_to(self.beta[:1], (n, 4)),
        )


def _grid(model: RotorModel, speed: FloatArray) -> _Grid:
    a = model.momentum_state_matrices(speed)
    lam, vec = eig_blocks(a, decoupled=model.decoupled)
    vinv = np.linalg.inv(vec)
    bf = np.concatenate([np.zeros(2), model.unbalance]).astype(complex)
    return _Grid(np.asarray(speed, float), lam, vec, vinv, vinv @ bf)


def _operators(grid: _Grid, dt: FloatArray, amp: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Step transition matrices and forced increments.

    Parameters
    ----------
    grid : _Grid
        n steps.
    dt : ndarray, shape (K, n)
        Step durations [s].
    amp : ndarray, shape (K, n)
        Complex forcing factor ``(W_m^2 - j alpha) e^{j phi_k}`` of each step.

    Returns
    -------
    P : ndarray, shape (K, n, 4, 4)
    c : ndarray, shape (K, n, 4)
        ``w_{k+1} = P_k w_k + c_k``.
    """
    lam = grid.lam[None]  # (1, n, 4)
    h = dt[..., None]
    e = np.exp(lam * h)
    jw = 1j * grid.speed[None, :, None]
    x = (jw - lam) * h
    small = np.abs(x) < 1e-4
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(
            small,
            h * e * (1.0 + x / 2.0 + x * x / 6.0),  # phi_1 series: no cancellation at resonance
            (np.exp(jw * h) - e) / np.where(small, 1.0, jw - lam),
        )
    p = (grid.vec[None] * e[:, :, None, :]) @ grid.vinv[None]
    c = (grid.vec[None] @ (g * grid.beta[None] * amp[..., None])[..., None])[..., 0]
    return p, c


def _propagate(p: ComplexArray, c: ComplexArray, w0: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Run the affine recursion ``w_{k+1} = P_k w_k + c_k`` (the only sequential part).

    Returns
    -------
    u : ndarray, shape (K, n, 2)
        Displacement part at the step ends.
    w : ndarray, shape (K, 4)
        Final state.
    """
    k_cases, n = c.shape[:2]
    out = np.empty((n, k_cases, 2), complex)
    pt = np.ascontiguousarray(np.moveaxis(p, 1, 0))  # (n, K, 4, 4)
    ct = np.ascontiguousarray(np.moveaxis(c, 1, 0))[..., None]  # (n, K, 4, 1)
    w = w0[..., None].copy()
    for k in range(n):
        w = pt[k] @ w + ct[k]
        out[k] = w[:, :2, 0]
    return np.moveaxis(out, 0, 1), w[..., 0]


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
    ramp: _Grid
    hold: _Grid
    dwell: float
    dwell_steps: int


def dwell_settings(model: RotorModel, speed: float) -> tuple[float, int]:
    """Dwell duration and step count at a constant speed.

    Three periods of the slowest beat between the forcing and a whirl mode
    (capped at 5 s), sampled at 12 points per period of the fastest beat.

    Returns
    -------
    duration : float
        [s]
    steps : int
    """
    lam, _ = eig_blocks(model.momentum_state_matrices(np.array([speed])), decoupled=model.decoupled)
    beat = np.abs(lam[0].imag - speed)
    beat = beat[beat > 1e-9]
    if beat.size == 0:
        return 1.0, 200
    duration = min(5.0, 3.0 * 2 * math.pi / float(beat.min()))
    dt = 2 * math.pi / float(beat.max()) / 12.0
    return duration, int(min(4000, max(50, math.ceil(duration / dt))))


def plan(
    model: RotorModel, rated_speed: float, *, steps: int = RAMP_STEPS, dwell: tuple[float, int] | None = None
) -> Plan:
    """Prepare run-ups of ``model`` from rest to ``rated_speed`` in ``steps`` equal speed steps.

    Parameters
    ----------
    dwell : (float, int), optional
        Dwell duration [s] and steps at rated speed (default :func:`dwell_settings`).
    """
    dw = rated_speed / steps
    w_mid = (np.arange(steps) + 0.5) * dw
    duration, n_dwell = dwell if dwell is not None else dwell_settings(model, rated_speed)
    return Plan(
        model,
        rated_speed,
        steps,
        _grid(model, w_mid),
        _grid(model, np.array([rated_speed])),
        duration,
        n_dwell,
    )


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
    """
    if isinstance(model, Plan):
        pl = model
    else:
        if rated_speed is None:
            raise TypeError("simulate: expected rated_speed with a RotorModel, instead received None")
        pl = plan(model, rated_speed, steps=steps)
    acc = np.atleast_1d(np.asarray(accelerations, dtype=float))
    if np.any(acc <= 0):
        from ambdesign.errors import DesignError

        raise DesignError(f"run-up: expected accelerations > 0 rad/s^2, instead received {acc.tolist()!r}")
    wr, n = pl.rated_speed, pl.steps
    dw = wr / n
    w_start = np.arange(n) * dw
    w_mid = w_start + dw / 2
    dt = np.broadcast_to(dw / acc[:, None], (acc.size, n))
    phase = w_start[None, :] ** 2 / (2 * acc[:, None])  # integral of W dt from rest
    amp = (w_mid[None, :] ** 2 - 1j * acc[:, None]) * np.exp(1j * phase)
    p, c = _operators(pl.ramp, dt, amp)
    u_ramp, w_end = _propagate(p, c, np.zeros((acc.size, 4), complex))

    hdt = pl.dwell / pl.dwell_steps
    t_end = wr / acc
    t_hold = hdt * np.arange(pl.dwell_steps)
    amp_h = wr**2 * np.exp(1j * (wr**2 / (2 * acc[:, None]) + wr * t_hold[None, :]))
    ph, ch = _operators(pl.hold.repeat(pl.dwell_steps), np.full((acc.size, pl.dwell_steps), hdt), amp_h)
    u_hold, _ = _propagate(ph, ch, w_end)

    u = np.concatenate([u_ramp, u_hold], axis=1)
    time = np.concatenate(
        [
            (w_start[None, :] + dw) / acc[:, None],
            t_end[:, None] + hdt * (1 + np.arange(pl.dwell_steps))[None, :],
        ],
        axis=1,
    )
    speed = np.concatenate(
        [np.broadcast_to(w_start + dw, (acc.size, n)), np.full((acc.size, pl.dwell_steps), wr)], axis=1
    )
    return Trajectory(acc, time, speed, u, _planes(pl.model, u))


def _planes(model: RotorModel, u: ComplexArray) -> FloatArray:
    """|u_r + z u_phi| at the model's planes, (..., 2) -> (..., p)."""
    z = np.array([pl.z for pl in model.planes])
    out: FloatArray = np.abs(u[..., :1] + z * u[..., 1:2])
    return out


def constant_speed(model: RotorModel, speed: float, duration: float, *, steps: int = 2000) -> Trajectory:
    """Response from rest to the unbalance switched on at a constant speed (a check of the integrator).

    Parameters
    ----------
    speed : float
        [rad/s].
    duration : float
        [s].
    steps : int
        Time steps.
    """
    grid = _grid(model, np.array([speed])).repeat(steps)
    dt = duration / steps
    t0 = dt * np.arange(steps)
    amp = (speed**2 * np.exp(1j * speed * t0))[None, :]
    p, c = _operators(grid, np.full((1, steps), dt), amp)
    u, _ = _propagate(p, c, np.zeros((1, 4), complex))
    return Trajectory(np.zeros(1), (t0 + dt)[None, :], np.full((1, steps), speed), u, _planes(model, u))


def peak_displacement(pl: Plan, accelerations: FloatArray) -> FloatArray:
    """Peak radial displacement over the planes during each run-up and dwell [m], shape (K,)."""
    out: FloatArray = simulate(pl, accelerations).displacement.max(axis=(1, 2))
    return out


def quasi_static_peak(model: RotorModel, rated_speed: float, *, points: int = 4000) -> float:
    """Largest steady plane amplitude from 0 to rated speed [m]: the run-up peak as alpha -> 0."""
    from ambdesign.rotor.unbalance import plane_amplitudes, steady_response

    w = np.linspace(0.0, rated_speed, points)
    return float(plane_amplitudes(model, steady_response(model, w)).max())


@dataclass(frozen=True)
class MinimumAcceleration:
    """Result of :func:`minimum_acceleration`.

    Attributes
    ----------
    acceleration : float
        Smallest constant acceleration [rad/s^2] keeping the peak within
        ``limit``: 0 when even a quasi-static run-up does (no resonance of
        concern), inf when none in the search range does.
    maximum : float
        Upper end of that passing window [rad/s^2]: a very fast start also
        rings the modes near rated speed; inf when every faster acceleration
        of the search grid passes too.
    limit : float
        [m].
    bracket : (float, float)
        Final bracket of ``acceleration`` [rad/s^2] (failing, passing).
    evaluations : int
        Run-ups integrated.
    """

    acceleration: float
    maximum: float
    limit: float
    bracket: tuple[float, float]
    evaluations: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "acceleration": self.acceleration,
            "maximum": self.maximum,
            "limit": self.limit,
            "bracket": list(self.bracket),
            "evaluations": self.evaluations,
        }


def _refine(
    pl: Plan, limit: float, a_fail: float, a_pass: float, *, rtol: float, batch: int
) -> tuple[float, float, int]:
    """Shrink a (failing, passing) bracket to ratio 1 + rtol, ``batch`` run-ups per round.

    Works whichever end is the larger (the lower or the upper edge of a passing window).
    """
    evaluations = 0
    while max(a_pass / a_fail, a_fail / a_pass) - 1.0 > rtol:
        inner = np.geomspace(a_fail, a_pass, batch + 2)[1:-1]  # ordered from a_fail to a_pass
        peaks = peak_displacement(pl, inner)
        evaluations += batch
        bad = np.nonzero(peaks > limit)[0]
        if bad.size:
            last = int(bad[-1])
            a_fail = float(inner[last])
            if last + 1 < batch:
                a_pass = float(inner[last + 1])
        else:
            a_pass = float(inner[0])
    return a_fail, a_pass, evaluations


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
    window is located the same way.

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
    lo, hi = search_range
    if isinstance(model, Plan):
        pl = model
    else:
        if rated_speed is None:
            raise TypeError(
                "minimum_acceleration: expected rated_speed with a RotorModel, instead received None"
            )
        pl = plan(model, rated_speed, steps=steps)
    if quasi_static_peak(pl.model, pl.rated_speed) <= limit:
        return MinimumAcceleration(0.0, math.inf, limit, (0.0, lo), 0)
    grid = np.geomspace(lo, hi, grid_points)
    ok = peak_displacement(pl, grid) <= limit
    evaluations = grid_points
    passing = np.nonzero(ok)[0]
    if passing.size == 0:
        return MinimumAcceleration(math.inf, math.inf, limit, (hi, math.inf), evaluations)
    i = int(passing[0])
    if i == 0:
        a_fail, a_pass = 0.0, lo
    else:
        a_fail, a_pass, n = _refine(pl, limit, float(grid[i - 1]), float(grid[i]), rtol=rtol, batch=batch)
        evaluations += n
    maximum = math.inf
    after = np.nonzero(~ok[i:])[0]
    if after.size:
        j = i + int(after[0])
        _, maximum, n = _refine(pl, limit, float(grid[j]), float(grid[j - 1]), rtol=rtol, batch=batch)
        evaluations += n
    return MinimumAcceleration(a_pass, maximum, limit, (a_fail, a_pass), evaluations)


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


def runup_limit(design: Design) -> float:
    """Peak displacement the run-up may reach [m].

    The spec's limit of the ``runup-amplitude`` gate when set, else the radial
    bearing gap: the paper's criterion for an accepted transient resonance is
    that the rotor "will not collide with the stator" (sec. 3). The steady
    ``vibration_limit`` applies where the rotor dwells (``unbalance-amplitude``).
    """
    cfg = design.gates.get("runup-amplitude")
    if cfg is not None and cfg.limit is not None:
        return cfg.limit
    return design.rotor.bearing_gap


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
        Peak displacement allowed [m] (:func:`runup_limit`).
    vibration_limit : float
        The steady limit, for comparison [m].
    peak_radial : float
        Peak radial amplitude of the pivot O [m].
    peak_tilt : float
        Peak tilt amplitude [rad].
    peak_displacement : float
        Peak displacement over the planes [m].
    peak_plane : str
    peak_speed : float
        Spin speed at the peak [rad/s].
    plane_names : tuple of str
    minimum : MinimumAcceleration
        Minimum acceleration against ``limit``.
    time, speed : ndarray, shape (n,)
        History [s], [rad/s] (empty without acceleration).
    radial, tilt : ndarray, shape (n,)
        Envelopes [m], [rad].
    displacement : ndarray, shape (n, p)
        Plane envelopes [m].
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
    minimum: MinimumAcceleration
    time: FloatArray
    speed: FloatArray
    radial: FloatArray
    tilt: FloatArray
    displacement: FloatArray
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
            "planes": list(self.plane_names),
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
    """Run-up at the given acceleration and the minimum acceleration against ``limit``."""
    names = tuple(p.name for p in model.planes)
    pl = plan(model, rated_speed)
    minimum = minimum_acceleration(pl, limit, rtol=rtol)
    nan = math.nan
    empty = np.zeros(0)
    if acceleration is None:
        return RunUp(
            None,
            "none",
            rated_speed,
            nan,
            limit,
            vibration_limit,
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
        )
    tr = simulate(pl, np.array([acceleration]))
    disp = tr.displacement[0]
    k, p = np.unravel_index(int(np.argmax(disp)), disp.shape)
    return RunUp(
        acceleration=acceleration,
        acceleration_source=source,
        rated_speed=rated_speed,
        duration=rated_speed / acceleration,
        limit=limit,
        vibration_limit=vibration_limit,
        peak_radial=float(np.abs(tr.u[0, :, 0]).max()),
        peak_tilt=float(np.abs(tr.u[0, :, 1]).max()),
        peak_displacement=float(disp[k, p]),
        peak_plane=names[p],
        peak_speed=float(tr.speed[0, k]),
        plane_names=names,
        minimum=minimum,
        time=tr.time[0],
        speed=tr.speed[0],
        radial=np.abs(tr.u[0, :, 0]),
        tilt=np.abs(tr.u[0, :, 1]),
        displacement=disp,
    )


def unstable_runup(
    model: RotorModel,
    *,
    acceleration: float | None,
    source: str,
    rated_speed: float,
    limit: float,
    vibration_limit: float,
) -> RunUp:
    """The run-up result of a statically unstable rotor: no numbers, only the fact."""
    nan = math.nan
    empty = np.zeros(0)
    names = tuple(p.name for p in model.planes)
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
        stable=False,
        note=model.note,
    )


def analyse(design: Design, results: Any) -> RunUp:
    """Analysis entry point ``runup`` (nothing integrated for a statically unstable rotor)."""
    import dataclasses

    from ambdesign.rotor.rigid import assemble

    acc, source = acceleration_of(design)
    model = assemble(design, results["bearings"])
    if not results["static_stability"].stable:
        return unstable_runup(
            model,
            acceleration=acc,
            source=source,
            rated_speed=design.rotor.rated_speed,
            limit=runup_limit(design),
            vibration_limit=design.rotor.vibration_limit,
        )
    out = runup(
        model,
        acceleration=acc,
        rated_speed=design.rotor.rated_speed,
        limit=runup_limit(design),
        vibration_limit=design.rotor.vibration_limit,
        source=source,
    )
    return dataclasses.replace(out, note=model.note)
