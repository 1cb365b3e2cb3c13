"""The axial equation of motion on the active bearing, integrated by fixed-step RK4.

The rotor's gap on the nonlinear force law with the passive bearings, weight,
touchdown stops, amplifier limits and coil, driven by a continuous or a
sampled controller; the settling and overshoot metrics of a response.
The equation of motion and its numerics are stated in
:mod:`ambdesign.timedomain.liftoff`, which runs the paper's lift-off with it.

References
----------
T.-J. Yeh, "Design, Analysis and Control of a Semi-active Magnetic Bearing
System for Rotating Machine Applications", ICINCO 2015, sec. 4-5, eq. 6-8.
J. C. Butcher (2016), Numerical Methods for Ordinary Differential Equations,
3rd ed., sec. 23 (the classical fourth-order Runge-Kutta method).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.dsp import DspController, DspForm
from ambdesign.errors import DesignError, LimitError
from ambdesign.lti import StateSpace

if TYPE_CHECKING:
    from ambdesign.model import ActiveBearing, Design

FloatArray = NDArray[np.float64]
#: ``pull(current, gap) -> downward force`` [A], [m] -> [N], batched.
PullLaw = Callable[[FloatArray, FloatArray], FloatArray]
ForceLaw = Literal["nonlinear", "linear"]
Mode = Literal["discrete", "continuous"]


#: RK4 step as a fraction of the fastest time constant (error ~ x^5 / 120 per step).
_STEP_FRACTION = 0.25


#: Largest integration step [s].
_MAX_STEP = 1.0e-4
#: Most RK4 sub-steps per controller sample (or record period); the fan needs 1.
MAX_SUBSTEPS = 100
#: Most RK4 steps of one simulation, a few seconds of work: 2.4 times the most the bundled
#: fan asks (42,000, a 200 Hz sine dwell recorded at 40 kHz; its lift-off takes 5,000);
#: a check runs at most five simulations (docs/security.md).
MAX_STEPS = 100_000


#: Finite-difference increments of the per-step force expansion.
_DI = 1.0e-3  # [A]


_DG = 1.0e-7  # [m]


#: Fraction of the record at its end over which the steady current is averaged.
STEADY_FRACTION = 0.1


#: Steady peak-to-peak current, as a fraction of the limit, reported as a limit cycle.
RIPPLE_FRACTION = 0.05


#: Largest number of points per time series in ``LiftOffResult.to_dict``.
JSON_SERIES_POINTS = 2000


@dataclass(frozen=True)
class AxialDynamics:
    """Parameters of the rotor's axial equation of motion (module docstring).

    Attributes
    ----------
    mass : float
        Rotor mass m [kg].
    weight : float
        m g_0 [N].
    passive_force : float
        Total passive axial force at the nominal gap F_p [N], positive up.
    passive_instability : float
        Total passive axial instability k_p [N/m] (dF/dz = +k_p).
    nominal_gap : float
        z0 [m], the linearisation point of the controller.
    """

    mass: float
    weight: float
    passive_force: float
    passive_instability: float
    nominal_gap: float

    def net_force(self, pull: PullLaw, current: FloatArray, gap: FloatArray) -> FloatArray:
        """Net upward force without disturbance [N] at ``current`` [A] and ``gap`` [m] (batched)."""
        g = np.asarray(gap, dtype=float)
        return (
            self.passive_force
            + self.passive_instability * (g - self.nominal_gap)
            - self.weight
            - np.asarray(pull(np.asarray(current, dtype=float), g), dtype=float)
        )


@dataclass(frozen=True)
class Amplifier:
    """Amplifier and coil (module docstring).

    Attributes
    ----------
    current_limit : float
        Symmetric current limit [A].
    coil_resistance : float
        R [ohm].
    coil_inductance : float
        L [H]; 0 = the current follows the command instantly.
    supply_voltage : float or None
        Voltage limit [V].
    current_loop_bandwidth : float
        w_a / (2 pi) [Hz] when ``coil_inductance > 0``; 0 = voltage-mode drive.
    """

    current_limit: float
    coil_resistance: float = 0.0
    coil_inductance: float = 0.0
    supply_voltage: float | None = None
    current_loop_bandwidth: float = 0.0

    @property
    def effective_current_limit(self) -> float:
        """Largest current the amplifier can hold [A]: min(limit, V / R)."""
        lim = self.current_limit
        if self.supply_voltage is not None and self.coil_resistance > 0:
            lim = min(lim, self.supply_voltage / self.coil_resistance)
        return lim

    @property
    def rate(self) -> float:
        """Fastest coil rate w_a + R/L [1/s] (0 without inductance)."""
        if self.coil_inductance <= 0:
            return 0.0
        return 2.0 * math.pi * self.current_loop_bandwidth + self.coil_resistance / self.coil_inductance


@dataclass(frozen=True, eq=False)
class AxialResponse:
    """A simulated axial response.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times [s].
    gap : ndarray, shape (n,)
        Actuator gap g [m].
    gap_reference : ndarray, shape (n,)
        Reference gap [m].
    current : ndarray, shape (n,)
        Coil current [A] (held over the sample that starts at ``time``).
    current_command : ndarray, shape (n,)
        Controller command before the current limit [A].
    lift_off_time : float or None
        First time the rotor leaves the stop it started on [s] (None: it never
        started on a stop, or never left it).
    step : float
        Integration step [s].
    """

    time: FloatArray
    gap: FloatArray
    gap_reference: FloatArray
    current: FloatArray
    current_command: FloatArray
    lift_off_time: float | None
    step: float


def reference_gap(
    time: FloatArray, *, start: float, target: float, time_constant: float
) -> FloatArray:
    """Critically damped second-order reference from ``start`` to ``target``.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Times [s] from the start of the manoeuvre.
    start, target : float
        Initial and final gap [m].
    time_constant : float
        tau [s]; 0 gives a step.

    Returns
    -------
    ndarray, shape (n,)
        ``target + (start - target) (1 + t/tau) exp(-t/tau)`` [m]: the response
        of ``1 / (tau s + 1)^2`` to a step, zero initial rate (paper sec. 5,
        "a 2nd-order critically damped trajectory"; model.LiftOff).
    """
    t = np.asarray(time, dtype=float)
    if time_constant <= 0:
        return np.where(t > 0, target, start) if start != target else np.full(t.shape, target)
    x = t / time_constant
    return target + (start - target) * (1.0 + x) * np.exp(-x)


def _step_size(dynamics: AxialDynamics, pull: PullLaw, controller: StateSpace,
               amplifier: Amplifier, period: float) -> int:
    """Number of RK4 sub-steps per ``period`` resolving the fastest dynamics."""
    g0 = dynamics.nominal_gap
    f = dynamics.net_force(pull, np.zeros(2), np.array([g0, g0 + 1e-6]))
    k_open = abs(float(f[1] - f[0]) / 1e-6)
    rates = [math.sqrt(k_open / dynamics.mass), amplifier.rate]
    if controller.dt == 0 and controller.order:
        rates.append(float(np.max(np.abs(controller.poles()))))
    fastest = max(rates)
    if not math.isfinite(fastest):
        raise LimitError(
            "expected finite axial dynamics for the lift-off simulation, instead received a "
            f"rate of {fastest:g} 1/s", fields=("rotor.mass", "active_bearing.coil_inductance"),
        )
    h = min(_MAX_STEP, _STEP_FRACTION / fastest) if fastest > 0 else _MAX_STEP
    n_sub = max(1, math.ceil(period / h - 1e-9))
    if n_sub > MAX_SUBSTEPS:
        coil = amplifier.rate >= fastest
        fields = (
            ("active_bearing.coil_inductance", "active_bearing.coil_resistance")
            if coil else ("rotor.mass",)
        )
        what = "the coil's rate" if coil else "the rotor's axial rate sqrt(k/m)"
        raise LimitError(
            f"expected dynamics the lift-off simulation can step through, at most {MAX_SUBSTEPS:,} "
            f"RK4 sub-steps per {period:g} s sample (docs/security.md), instead {what} of "
            f"{fastest:.3g} 1/s needs {n_sub:,}",
            fields=fields,
        )
    return n_sub


def _check_work(samples: int, n_sub: int, period: float) -> None:
    """Refuse a simulation of more than :data:`MAX_STEPS` RK4 steps (a located exit-2 error)."""
    if samples * n_sub > MAX_STEPS:
        raise LimitError(
            f"expected a simulation of at most {MAX_STEPS:,} RK4 steps (docs/security.md), instead "
            f"{samples:,} samples of {period:g} s with {n_sub:,} sub-steps each need {samples * n_sub:,}",
            fields=("liftoff.duration", "controller.sample_rate"),
        )


def simulate_axial(
    dynamics: AxialDynamics,
    pull: PullLaw,
    controller: StateSpace,
    amplifier: Amplifier,
    *,
    start_gap: float,
    target_gap: float,
    time_constant: float,
    duration: float,
    stop_gap: float | None = None,
    operating_current: float = 0.0,
    sensor_noise: float = 0.0,
    seed: int = 0,
    disturbance: Callable[[FloatArray], FloatArray] | None = None,
    current_disturbance: Callable[[FloatArray], FloatArray] | None = None,
    record_rate: float = 10_000.0,
    controller_state: FloatArray | None = None,
    initial_current: float = 0.0,
    dsp: DspForm | None = None,
) -> AxialResponse:
    """Simulate the rotor's axial motion under feedback (module docstring).

    Parameters
    ----------
    dynamics : AxialDynamics
    pull : callable
        ``pull(current [A], gap [m]) -> downward force [N]``, batched; the
        nonlinear law ``functools.partial(actuator.force, active)`` or its
        linearisation.
    controller : StateSpace
        ``u = -K (z - z_ref)``, input position [m], output current [A];
        ``dt == 0`` continuous, ``dt > 0`` discrete with sample-and-hold.
    amplifier : Amplifier
    start_gap, target_gap : float
        Initial gap and final reference gap [m].
    time_constant : float
        Reference time constant [s] (0 = step).
    duration : float
        Simulated time [s].
    stop_gap : float or None
        Touchdown stop [m] (upper when above ``dynamics.nominal_gap``, lower
        otherwise); None = no touchdown stop (the actuator face still is one).
    operating_current : float
        Current at the controller's linearisation point [A].
    sensor_noise : float
        Standard deviation of the position noise [m].
    seed : int
        Seed of the noise generator.
    disturbance : callable, optional
        ``F_d(t) [s] -> [N]`` upward disturbance force, batched.
    current_disturbance : callable, optional
        ``i_d(t) [s] -> [A]`` added to the current command before the limit
        (the paper's disturbance injection, sec. 4.1 and 5), batched; sampled
        at the sample instants with a discrete controller.
    record_rate : float
        Output rate of the continuous simulation [Hz] (the discrete one
        records every sample).
    controller_state : ndarray, shape (n_k,), optional
        Initial controller state (zero by default).
    initial_current : float
        Initial coil current [A] (matters only with coil inductance).
    dsp : DspForm, optional
        Run this exported controller instead of ``controller``'s matrices (discrete only):
        its saturation, anti-windup and delay (:mod:`ambdesign.control.dsp`).

    Returns
    -------
    AxialResponse
    """
    if duration <= 0:
        raise DesignError(f"expected a positive simulation duration, instead received {duration!r} s")
    if controller.B.shape[1] != 1 or controller.C.shape[0] != 1:
        raise DesignError(
            f"expected a SISO controller, instead received {controller.C.shape[0]} outputs and "
            f"{controller.B.shape[1]} inputs"
        )
    lower, upper = 0.0, math.inf
    if stop_gap is not None:
        if stop_gap > dynamics.nominal_gap:
            upper = stop_gap
        else:
            lower = max(lower, stop_gap)
    if not lower <= start_gap <= upper:
        raise DesignError(
            f"expected a start gap between the stops [{lower:g}, {upper:g}] m, "
            f"instead received {start_gap!r} m"
        )
    x0 = np.zeros(controller.order) if controller_state is None else np.array(controller_state, float)
    run = _Run(dynamics, pull, controller, amplifier, start_gap, target_gap, time_constant,
               duration, lower, upper, operating_current, sensor_noise,
               np.random.default_rng(seed), disturbance, current_disturbance, record_rate, x0,
               initial_current, dsp)
    return _run_discrete(run) if controller.dt > 0 else _run_continuous(run)


@dataclass(frozen=True, eq=False)
class _Run:
    """Everything one simulation needs (internal)."""

    dynamics: AxialDynamics
    pull: PullLaw
    K: StateSpace
    amp: Amplifier
    start: float
    target: float
    tau: float
    duration: float
    lower: float
    upper: float
    i_op: float
    noise_std: float
    rng: np.random.Generator
    disturbance: Callable[[FloatArray], FloatArray] | None
    current_disturbance: Callable[[FloatArray], FloatArray] | None
    record_rate: float
    x0: FloatArray
    i0: float
    dsp: DspForm | None = None

    def expansion(
        self, i: float, g: float, bufs: tuple[FloatArray, FloatArray]
    ) -> tuple[float, float, float]:
        """Net force and its slopes at (i, g): (F [N], dF/di [N/A], dF/dg [N/m]), one batched call."""
        ibuf, gbuf = bufs
        ibuf[0] = ibuf[2] = i
        ibuf[1] = i + _DI
        gbuf[0] = gbuf[1] = g
        gbuf[2] = g + _DG
        p = self.pull(ibuf, gbuf)
        p0, p1, p2 = float(p[0]), float(p[1]), float(p[2])
        d = self.dynamics
        f0 = d.passive_force + d.passive_instability * (g - d.nominal_gap) - d.weight - p0
        return f0, -(p1 - p0) / _DI, d.passive_instability - (p2 - p0) / _DG

    def noise(self, n: int) -> FloatArray:
        """Position noise of ``n`` samples [m]."""
        if self.noise_std > 0:
            out: FloatArray = self.noise_std * self.rng.standard_normal(n)
            return out
        return np.zeros(n)


def _grid(n: int, dt: float) -> FloatArray:
    """``n`` equally spaced times from 0 with spacing ``dt`` [s]."""
    return np.arange(n, dtype=np.float64) * dt


def _coil_rate(amp: Amplifier, icmd: float, ic: float) -> float:
    """di/dt of the inductive coil driven by the amplifier [A/s] (module docstring)."""
    L, R = amp.coil_inductance, amp.coil_resistance
    v = R * icmd + L * 2.0 * math.pi * amp.current_loop_bandwidth * (icmd - ic)
    if amp.supply_voltage is not None:
        v = min(max(v, -amp.supply_voltage), amp.supply_voltage)
    return (v - R * ic) / L


def _run_discrete(run: _Run) -> AxialResponse:
    """Discrete controller with sample-and-hold; RK4 sub-steps of the rotor and coil."""
    K, amp, dynamics = run.K, run.amp, run.dynamics
    Ts = K.dt
    n = max(1, round(run.duration / Ts))
    n_sub = _step_size(dynamics, run.pull, K, amp, Ts)
    _check_work(n, n_sub, Ts)
    h = Ts / n_sub
    time = _grid(n, Ts)
    g0 = dynamics.nominal_gap
    z_ref = reference_gap(time, start=run.start, target=run.target, time_constant=run.tau) - g0
    noise = run.noise(n)
    fd = (np.asarray(run.disturbance(_grid(2 * n * n_sub + 1, h / 2)), dtype=np.float64)
          if run.disturbance is not None else None)
    injected = (np.asarray(run.current_disturbance(time), dtype=np.float64)
                if run.current_disturbance is not None else np.zeros(n))

    Ad, Bd, Cd, Dd = K.A, K.B[:, 0].copy(), K.C[0].copy(), float(K.D[0, 0])
    dsp = DspController(run.dsp) if run.dsp is not None else None
    xk = run.x0.copy()
    # per-step inputs as Python floats: numpy scalars would make every RK4 operation slower
    z_ref_l, noise_l, inj_l = z_ref.tolist(), noise.tolist(), injected.tolist()
    fd_l = fd.tolist() if fd is not None else None
    m = dynamics.mass
    lower, upper = run.lower, run.upper
    ilim = amp.effective_current_limit
    inductive = amp.coil_inductance > 0
    bufs = (np.zeros(3), np.zeros(3))

    gap_out = np.empty(n)
    cur_out = np.empty(n)
    cmd_out = np.empty(n)
    g, v = run.start, 0.0
    ic = run.i0
    started_on_stop = run.start in (lower, upper)
    lift_off: float | None = None
    half = 0.5 * h
    for k in range(n):
        e = g - g0 + noise_l[k] - z_ref_l[k]
        if dsp is not None:  # the exported controller: clipped, anti-windup, delayed
            icmd = run.i_op + dsp.step(e) + inj_l[k]
            demand = run.i_op + dsp.demand + inj_l[k]  # before the DSP's own clip
        else:
            u = float(Cd @ xk) + Dd * e
            xk = Ad @ xk + Bd * e
            icmd = demand = run.i_op - u + inj_l[k]
        ihold = min(max(icmd, -ilim), ilim)
        if not inductive:
            ic = ihold
        gap_out[k] = g
        cur_out[k] = ic
        cmd_out[k] = demand
        F0, Fi, Fg = run.expansion(ic, g, bufs)
        gk, ick = g, ic
        base = 2 * k * n_sub
        for j in range(n_sub):
            d0 = d1 = d2 = 0.0
            if fd_l is not None:
                d0, d1, d2 = fd_l[base + 2 * j], fd_l[base + 2 * j + 1], fd_l[base + 2 * j + 2]
            a1 = (F0 + Fg * (g - gk) + Fi * (ic - ick) + d0) / m
            held = (g <= lower and a1 <= 0.0 and v <= 0.0) or (g >= upper and a1 >= 0.0 and v >= 0.0)
            if inductive:
                c1 = _coil_rate(amp, ihold, ic)
                c2 = _coil_rate(amp, ihold, ic + half * c1)
                c3 = _coil_rate(amp, ihold, ic + half * c2)
                c4 = _coil_rate(amp, ihold, ic + h * c3)
                ic2, ic3, ic4 = ic + half * c1, ic + half * c2, ic + h * c3
            else:
                c1 = c2 = c3 = c4 = 0.0
                ic2 = ic3 = ic4 = ic
            if held:
                v = 0.0
            else:
                v1 = v
                g2, v2 = g + half * v1, v + half * a1
                a2 = (F0 + Fg * (g2 - gk) + Fi * (ic2 - ick) + d1) / m
                g3, v3 = g + half * v2, v + half * a2
                a3 = (F0 + Fg * (g3 - gk) + Fi * (ic3 - ick) + d1) / m
                g4, v4 = g + h * v3, v + h * a3
                a4 = (F0 + Fg * (g4 - gk) + Fi * (ic4 - ick) + d2) / m
                g = g + h / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4)
                v = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
                if g < lower:
                    g, v = lower, 0.0
                elif g > upper:
                    g, v = upper, 0.0
                if started_on_stop and lift_off is None and g != run.start:
                    lift_off = k * Ts + (j + 1) * h
            if inductive:
                ic = ic + h / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
    return AxialResponse(time, gap_out, z_ref + g0, cur_out, cmd_out, lift_off, h)


def _run_continuous(run: _Run) -> AxialResponse:
    """Continuous controller integrated with the rotor (and coil) by one RK4."""
    K, amp, dynamics = run.K, run.amp, run.dynamics
    record_period = 1.0 / run.record_rate
    n_sub = _step_size(dynamics, run.pull, K, amp, record_period)
    h = record_period / n_sub
    n_rec = max(1, round(run.duration / record_period))
    _check_work(n_rec, n_sub, record_period)
    n = n_rec * n_sub
    g0 = dynamics.nominal_gap
    t_half = _grid(2 * n + 1, h / 2)
    z_ref = reference_gap(t_half, start=run.start, target=run.target, time_constant=run.tau) - g0
    noise = run.noise(n)
    fd = (np.asarray(run.disturbance(t_half), dtype=np.float64) if run.disturbance is not None
          else np.zeros(2 * n + 1))
    injected = (np.asarray(run.current_disturbance(t_half), dtype=np.float64)
                if run.current_disturbance is not None else np.zeros(2 * n + 1))

    Ac, Bc, Cc, Dc = K.A, K.B[:, 0].copy(), K.C[0].copy(), float(K.D[0, 0])
    x = run.x0.copy()
    z_ref_l, noise_l, inj_l, fd_l = z_ref.tolist(), noise.tolist(), injected.tolist(), fd.tolist()
    m = dynamics.mass
    lower, upper = run.lower, run.upper
    ilim = amp.effective_current_limit
    inductive = amp.coil_inductance > 0
    i_op = run.i_op
    bufs = (np.zeros(3), np.zeros(3))

    time = _grid(n_rec, record_period)
    gap_out = np.empty(n_rec)
    cur_out = np.empty(n_rec)
    cmd_out = np.empty(n_rec)
    g, v, ic = run.start, 0.0, run.i0
    started_on_stop = run.start in (lower, upper)
    lift_off: float | None = None
    half = 0.5 * h

    def command(xs: FloatArray, gs: float, idx: int, nz: float) -> tuple[float, float, float]:
        """(error, unclipped command, clipped command) at a stage."""
        e = gs - g0 + nz - z_ref_l[idx]
        icmd = i_op - (float(Cc @ xs) + Dc * e) + inj_l[idx]
        return e, icmd, min(max(icmd, -ilim), ilim)

    for step in range(n):
        nz = noise_l[step]
        b = 2 * step
        e1, icmd1, il1 = command(x, g, b, nz)
        i1 = ic if inductive else il1
        if step % n_sub == 0:
            r = step // n_sub
            gap_out[r], cur_out[r], cmd_out[r] = g, i1, icmd1
        F0, Fi, Fg = run.expansion(i1, g, bufs)
        gk, ik = g, i1
        a1 = (F0 + Fi * (i1 - ik) + fd_l[b]) / m
        held = (g <= lower and a1 <= 0.0 and v <= 0.0) or (g >= upper and a1 >= 0.0 and v >= 0.0)
        k1 = Ac @ x + Bc * e1
        c1 = _coil_rate(amp, il1, ic) if inductive else 0.0
        # stage 2
        x2 = x + half * k1
        g2, v2 = (g, 0.0) if held else (g + half * v, v + half * a1)
        ic2 = ic + half * c1
        e2, _, il2 = command(x2, g2, b + 1, nz)
        i2 = ic2 if inductive else il2
        a2 = 0.0 if held else (F0 + Fg * (g2 - gk) + Fi * (i2 - ik) + fd_l[b + 1]) / m
        k2 = Ac @ x2 + Bc * e2
        c2 = _coil_rate(amp, il2, ic2) if inductive else 0.0
        # stage 3
        x3 = x + half * k2
        g3, v3 = (g, 0.0) if held else (g + half * v2, v + half * a2)
        ic3 = ic + half * c2
        e3, _, il3 = command(x3, g3, b + 1, nz)
        i3 = ic3 if inductive else il3
        a3 = 0.0 if held else (F0 + Fg * (g3 - gk) + Fi * (i3 - ik) + fd_l[b + 1]) / m
        k3 = Ac @ x3 + Bc * e3
        c3 = _coil_rate(amp, il3, ic3) if inductive else 0.0
        # stage 4
        x4 = x + h * k3
        g4, v4 = (g, 0.0) if held else (g + h * v3, v + h * a3)
        ic4 = ic + h * c3
        e4, _, il4 = command(x4, g4, b + 2, nz)
        i4 = ic4 if inductive else il4
        a4 = 0.0 if held else (F0 + Fg * (g4 - gk) + Fi * (i4 - ik) + fd_l[b + 2]) / m
        k4 = Ac @ x4 + Bc * e4
        c4 = _coil_rate(amp, il4, ic4) if inductive else 0.0

        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if inductive:
            ic = ic + h / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
        if held:
            v = 0.0
        else:
            g = g + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4)
            v = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            if g < lower:
                g, v = lower, 0.0
            elif g > upper:
                g, v = upper, 0.0
            if started_on_stop and lift_off is None and g != run.start:
                lift_off = (step + 1) * h
    gref = reference_gap(time, start=run.start, target=run.target, time_constant=run.tau)
    return AxialResponse(time, gap_out, gref, cur_out, cmd_out, lift_off, h)


def settling_time(time: FloatArray, value: FloatArray, *, start: float, target: float,
                  band: float, hold: float = STEADY_FRACTION) -> float:
    """Time after which ``value`` stays within ``band * |target - start|`` of ``target`` [s].

    Parameters
    ----------
    time, value : ndarray, shape (n,)
    start, target : float
        Start and target of the manoeuvre.
    band : float
        Band as a fraction of the travel.
    hold : float
        Fraction of the record at its end that must lie inside the band for
        the response to count as settled (a limit cycle can be inside the band
        at the last sample by chance).

    Returns
    -------
    float
        Settling time [s]; ``inf`` when not settled.
    """
    tol = band * abs(target - start)
    outside = np.abs(np.asarray(value) - target) > tol
    n = len(time)
    if not outside.any():
        return float(time[0])
    last = int(np.flatnonzero(outside)[-1])
    if last >= n - max(1, round(hold * n)):
        return math.inf
    return float(time[last + 1])


def overshoot(value: FloatArray, *, start: float, target: float) -> float:
    """Largest excursion past ``target`` in the direction of travel, as a fraction of the travel."""
    travel = target - start
    if travel == 0:
        return 0.0
    past = np.sign(travel) * (np.asarray(value) - target)
    return float(max(0.0, float(np.max(past))) / abs(travel))


def axial_dynamics(design: Design, results: Any) -> AxialDynamics:
    """The axial equation of motion of ``design`` (passive totals from ``results["bearings"]``)."""
    from ambdesign.constants import GRAVITY

    b = results["bearings"]
    return AxialDynamics(
        mass=design.rotor.mass,
        weight=design.rotor.mass * GRAVITY,
        passive_force=b.axial_force,
        passive_instability=b.axial_instability,
        nominal_gap=design.active_bearing.nominal_gap,
    )


def amplifier(design: Design, *, current_loop_bandwidth: float | None = None) -> Amplifier:
    """The amplifier and coil of ``design``'s active bearing.

    Parameters
    ----------
    design : Design
    current_loop_bandwidth : float, optional
        [Hz]; ``ActiveBearing.current_loop_bandwidth`` when omitted
        (0 = voltage-mode drive, module docstring).
    """
    a = design.active_bearing
    bw = a.current_loop_bandwidth if current_loop_bandwidth is None else current_loop_bandwidth
    return Amplifier(
        current_limit=a.current_limit,
        coil_resistance=a.coil_resistance,
        coil_inductance=a.coil_inductance,
        supply_voltage=a.supply_voltage,
        current_loop_bandwidth=bw,
    )


def pull_law(active: ActiveBearing, force_law: ForceLaw = "nonlinear") -> PullLaw:
    """The actuator's downward pull as ``pull(current, gap)``.

    ``"nonlinear"``: :func:`ambdesign.axial.actuator.force` (eq. 6 with leakage);
    ``"linear"``: its linearisation at i = 0 and the nominal gap,
    ``F_b + k_i i - k_s (g - z0)`` (eq. 7, :func:`ambdesign.axial.actuator.linearise`).
    """
    from ambdesign.axial import actuator

    if force_law == "nonlinear":
        return functools.partial(actuator.force, active)
    lin = actuator.linearise(active)

    def linear(current: FloatArray, gap: FloatArray) -> FloatArray:
        out: FloatArray = (lin.bias_force + lin.current_gain * current
                           - lin.negative_stiffness * (gap - lin.gap))
        return out

    return linear
