"""Axial lift-off of the rotor on the active bearing: a nonlinear time simulation.

The paper (sec. 5, Figures 11 and 12) lifts the rotor off its touchdown stop
by making the LTR controller track a critically damped second-order
trajectory to the nominal gap; the displacement settles within 0.3 s, the
coil current peaks below 2.5 A and settles below 0.1 A. This module
simulates that manoeuvre with the nonlinear force law, so that a designer can
gate on it before building anything.

Equation of motion (z up, forces up +, model.py conventions)
-----------------------------------------------------------
The state is the actuator gap ``g`` (it grows when the rotor moves up, the
active bearing pulls down) and its rate ``v = dg/dt``::

    m g'' = F_p + k_p (g - z0) - m g_0 - F_a(i, g) + F_d(t)

- ``F_p``, ``k_p``: the passive bearings' total axial force at the nominal
  pose and their total axial instability (``results["bearings"]``); the
  passive force moves with the gap by its stiffness (a linear model: the
  travel is a fraction of a millimetre).
- ``m g_0``: the weight (``scipy.constants.g``).
- ``F_a(i, g)``: the downward pull of the active bearing,
  :func:`ambdesign.axial.actuator.force` (paper eq. 6 with the leakage factor).
- ``F_d``: an optional disturbance force (used by :mod:`ambdesign.timedomain.disturbance`).

Touchdown stop. At rest the rotor lies on a stop at the gap
``LiftOff.touchdown_gap``. Which way it falls follows from the force balance
at zero current: the axial equilibrium at ``i = 0`` is unstable (stiffness
``k_s + k_p > 0``), so the rotor runs away from it to whichever side it
starts on. For the fan the passive bearing I pulls harder than weight, bias
pull and bearing II together (Table 1: +49.44 - 21.2 - 1.96 - 21.15 = +5.1 N
at the nominal gap), so the rotor falls **up**, away from the actuator,
against a stop at a gap larger than nominal; lift-off then pulls it down to
the nominal gap. A touchdown gap above the nominal gap is an upper stop
(``g <= touchdown_gap``), one below it a lower stop (``g >= touchdown_gap``);
the actuator face (``g = 0``) is always a lower stop. Contacts are
inelastic: the rotor stays on a stop while the net force presses it there.
:attr:`LiftOffResult.rests_on_stop` says whether the stated stop is where
the rotor actually rests at zero current.

Controller. The controller acts on the position error relative to the
reference, ``u = -K (z - z_ref)`` with ``z = g - z0`` the position measured
from the linearisation point, and the current command is the operating
point of the linearisation (``i = 0`` at ``z0``, eq. 7) plus ``u``. The LTR
controller carries an integrator (paper sec. 4.2), so it finds the steady
current itself; no feed-forward is added. It runs either in continuous
time, integrated together with the rotor, or as the discrete controller
(Tustin, :mod:`ambdesign.control.ltr`) with sample-and-hold: the measurement is
sampled at the sample instants and the command held until the next one.

Amplifier and coil. The discrete controller is the exported one as the DSP
runs it (:mod:`ambdesign.control.dsp`): its command is clipped at the
amplifier's current limit, with conditional-integration anti-windup on the
integrator, and written ``controller.delay`` samples after the measurement; a
controller passed in as a plain state space (or the continuous one) is only
clipped, without anti-windup. Without coil inductance the
current equals the clipped command (and never exceeds ``V/R`` when a supply
voltage is given). With inductance ``L`` the coil obeys
``L di/dt = v - R i``, driven by ``v = R i_c + L w_a (i_c - i)`` (clipped at
the supply voltage when given), ``w_a = 2 pi current_loop_bandwidth``:
``w_a = 0`` is a voltage-mode drive, in which the current follows the
command with the coil's own time constant ``L/R``; ``w_a > 0`` a
proportional current loop, rate ``w_a + R/L``. Either way the unsaturated
coil is the lag ``r / (s + r)``, ``r = w_a + R/L``
(:func:`coil_model`). The motional EMF of the thrust-disk magnet is
neglected.

Sensor noise is white, one Gaussian draw per controller sample (per
integration step for the continuous controller), from a seeded generator so
that every run is reproducible.

Numerics. Fixed-step RK4 in plain Python floats. Within one step the force
is the affine expansion of ``F_a`` about the state at the step's start
(one batched call of the force law per step); the neglected second-order
term is of order ``(dg / (g + eta l / mu_r))^2``, below 1e-8 for the fan at
10 kHz. The step is a fraction of the fastest time constant (plant,
controller, coil). No ``scipy.integrate`` (its import alone costs about
0.6 s on the ``ambdesign check`` path).

References
----------
T.-J. Yeh, "Design, Analysis and Control of a Semi-active Magnetic Bearing
System for Rotating Machine Applications", ICINCO 2015, sec. 4-5, eq. 6-8,
Figures 11-12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace
from ambdesign.timedomain.integrator import (
    JSON_SERIES_POINTS,
    RIPPLE_FRACTION,
    STEADY_FRACTION,
    Amplifier,
    FloatArray,
    ForceLaw,
    Mode,
    amplifier,
    axial_dynamics,
    overshoot,
    pull_law,
    settling_time,
    simulate_axial,
)
from ambdesign.timedomain.sampled import (
    controller_for,
    dsp_for,
    sampled_loop_radius,
    simulated_plant,
)

if TYPE_CHECKING:
    from ambdesign.model import Design



# --------------------------------------------------------------------------- metrics


# --------------------------------------------------------------------------- the design level


@dataclass(frozen=True, eq=False)
class LiftOffResult:
    """The lift-off of a design (paper Figures 11-12).

    Attributes
    ----------
    mode : {"discrete", "continuous"}
        Controller used.
    sample_rate : float or None
        Controller sample rate [Hz] (None for the continuous controller).
    force_law : {"nonlinear", "linear"}
        Actuator force law simulated (eq. 6, or its linearisation eq. 7).
    time : ndarray, shape (n,)
        [s].
    gap, gap_reference : ndarray, shape (n,)
        Actuator gap and its reference [m].
    current : ndarray, shape (n,)
        Coil current [A].
    current_command : ndarray, shape (n,)
        Controller command before the limit [A].
    touchdown_gap, nominal_gap : float
        Start (stop) and target gap [m].
    stop_side : {"upper", "lower"}
        Which side of the nominal gap the touchdown stop is on.
    rests_on_stop : bool
        Whether the zero-current net force presses the rotor onto that stop
        (otherwise the stated stop is not where the rotor rests).
    rest_force : float
        Net upward force at the touchdown gap with zero current [N].
    lift_off_time : float or None
        When the rotor leaves the stop [s].
    settling_band : float
        Band as a fraction of the travel.
    settling_time : float
        [s] (inf: not settled within the duration).
    overshoot : float
        Fraction of the travel.
    peak_current : float
        Largest |coil current| [A]: the current the coil carries, never above
        ``current_limit`` (the amplifier clips the command).
    peak_command : float
        Largest |command| [A], what the controller asked for before the limit
        (above ``peak_current`` when the limit clipped it).
    steady_current : float
        Mean coil current over the last 10 % of the record [A]: the steady
        current the integrator finds, when :attr:`current_settled`.
    current_ripple : float
        Peak-to-peak current over the last 10 % [A]; large when the loop
        limit-cycles (a sampled loop unstable at this rate, held by the limit).
    current_limit : float
        The amplifier's effective limit [A].
    saturated_time : float
        Time the amplifier spent at its limit [s]: the command beyond
        ``current_limit`` (clipped), summed over the record.
    saturation_intervals : tuple of (float, float)
        Start and end [s] of each stretch of the record with the amplifier at
        its limit (for a plot to shade; empty when it never saturated). The
        end is the first sample off the limit (the record's end when it stays).
    steady_saturated_fraction : float
        Fraction of the last 10 % of the record with the amplifier at its limit
        (0: the steady current is the controller's own; > 0: the integrator is
        held by the limit, not settled).
    final_gap : float
        Mean gap over the last 10 % [m].
    sensor_noise : float
        Noise standard deviation [m].
    step : float
        Integration step [s].
    notes : tuple of str
        Modelling notes.
    """

    mode: Mode
    sample_rate: float | None
    force_law: ForceLaw
    time: FloatArray
    gap: FloatArray
    gap_reference: FloatArray
    current: FloatArray
    current_command: FloatArray
    touchdown_gap: float
    nominal_gap: float
    stop_side: Literal["upper", "lower"]
    rests_on_stop: bool
    rest_force: float
    lift_off_time: float | None
    settling_band: float
    settling_time: float
    overshoot: float
    peak_current: float
    peak_command: float
    steady_current: float
    current_ripple: float
    current_limit: float
    saturated_time: float
    final_gap: float
    sensor_noise: float
    step: float
    notes: tuple[str, ...] = field(default=())
    saturation_intervals: tuple[tuple[float, float], ...] = ()
    steady_saturated_fraction: float = 0.0

    @property
    def settled(self) -> bool:
        """True when the gap settled within the duration."""
        return math.isfinite(self.settling_time)

    @property
    def limit_cycling(self) -> bool:
        """The current still swings more than 5 % of the limit peak-to-peak at the end (a limit cycle)."""
        return self.current_ripple > RIPPLE_FRACTION * self.current_limit

    @property
    def current_settled(self) -> bool:
        """The coil current reached a steady value of the controller's own.

        The gap settled, the amplifier is off its limit over the last 10 % of
        the record and the current does not limit-cycle there: only then is
        :attr:`steady_current` the current the integrator settles at.
        """
        return self.settled and self.steady_saturated_fraction == 0.0 and not self.limit_cycling

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI); the time series every ``series_stride``-th sample.

        The series are thinned to at most :data:`JSON_SERIES_POINTS` points
        (the metrics are computed on every sample).
        """
        stride = max(1, math.ceil(self.time.size / JSON_SERIES_POINTS))
        return {
            "mode": self.mode,
            "sample_rate": self.sample_rate,
            "force_law": self.force_law,
            "touchdown_gap": self.touchdown_gap,
            "nominal_gap": self.nominal_gap,
            "stop_side": self.stop_side,
            "rests_on_stop": self.rests_on_stop,
            "rest_force": self.rest_force,
            "lift_off_time": self.lift_off_time,
            "settling_band": self.settling_band,
            "settling_time": self.settling_time,
            "settled": self.settled,
            "overshoot": self.overshoot,
            "peak_current": self.peak_current,
            "peak_command": self.peak_command,
            "steady_current": self.steady_current,
            "current_ripple": self.current_ripple,
            "current_limit": self.current_limit,
            "saturated_time": self.saturated_time,
            "saturation_intervals": [list(x) for x in self.saturation_intervals],
            "steady_saturated_fraction": self.steady_saturated_fraction,
            "current_settled": self.current_settled,
            "final_gap": self.final_gap,
            "sensor_noise": self.sensor_noise,
            "step": self.step,
            "notes": list(self.notes),
            "series_stride": stride,
            "time": self.time[::stride].tolist(),
            "gap": self.gap[::stride].tolist(),
            "gap_reference": self.gap_reference[::stride].tolist(),
            "current": self.current[::stride].tolist(),
            "current_command": self.current_command[::stride].tolist(),
        }


def liftoff(
    design: Design,
    results: Any,
    *,
    mode: Mode = "discrete",
    sample_rate: float | None = None,
    duration: float | None = None,
    force_law: ForceLaw = "nonlinear",
    sensor_noise: float | None = None,
    seed: int = 0,
    current_loop_bandwidth: float | None = None,
    controller: StateSpace | None = None,
) -> LiftOffResult:
    """Simulate the lift-off of ``design`` (paper sec. 5, Figures 11-12).

    Parameters
    ----------
    design : Design
        Needs a ``liftoff`` section.
    results : Results
        Uses ``bearings``, ``plant`` and ``controller``.
    mode : {"discrete", "continuous"}
        Discrete controller with sample-and-hold (default) or the continuous one.
    sample_rate : float, optional
        Override of the spec's sample rate [Hz] (discrete mode).
    duration : float, optional
        Override of ``liftoff.duration`` [s].
    force_law : {"nonlinear", "linear"}
        Eq. 6 or its linearisation.
    sensor_noise : float, optional
        Override of ``liftoff.sensor_noise`` [m].
    seed : int
        Seed of the sensor noise.
    current_loop_bandwidth : float, optional
        Override of ``active_bearing.current_loop_bandwidth`` [Hz] (0 =
        voltage-mode drive).
    controller : StateSpace, optional
        Simulate this controller (plain state space, clipped by the amplifier only) instead
        of the exported one (discrete mode: :func:`dsp_for`, with its saturation,
        anti-windup and delay).

    Returns
    -------
    LiftOffResult

    Raises
    ------
    DesignError
        No ``liftoff`` section, or a touchdown gap equal to the nominal gap.
    """
    lo = design.liftoff
    if lo is None:
        raise DesignError("expected a liftoff section in the spec (touchdown_gap, time_constant), "
                          "instead received none")
    active = design.active_bearing
    g0, gt = active.nominal_gap, lo.touchdown_gap
    if gt == g0:
        raise DesignError(f"expected liftoff.touchdown_gap different from the nominal gap {g0:g} m, "
                          f"instead received {gt!r} m")
    dynamics = axial_dynamics(design, results)
    amp = amplifier(design, current_loop_bandwidth=current_loop_bandwidth)
    pull = pull_law(active, force_law)
    dsp = None
    if controller is not None:
        K = controller
    elif mode == "discrete":
        dsp = dsp_for(design, results, sample_rate=sample_rate)
        K = dsp.linear()
    else:
        K = controller_for(design, results, mode=mode)
    run_mode: Mode = "discrete" if K.dt > 0 else "continuous"
    noise = lo.sensor_noise if sensor_noise is None else sensor_noise
    resp = simulate_axial(
        dynamics, pull, K, amp,
        start_gap=gt, target_gap=g0, time_constant=lo.time_constant,
        duration=lo.duration if duration is None else duration,
        stop_gap=gt, sensor_noise=noise, seed=seed, dsp=dsp,
    )
    side: Literal["upper", "lower"] = "upper" if gt > g0 else "lower"
    rest_force = float(dynamics.net_force(pull, np.zeros(1), np.array([gt]))[0])
    rests = rest_force > 0 if side == "upper" else rest_force < 0
    n = resp.time.size
    tail = slice(n - max(1, round(STEADY_FRACTION * n)), n)
    ilim = amp.effective_current_limit
    dt = float(resp.time[1] - resp.time[0]) if n > 1 else resp.step
    at_limit = np.abs(resp.current_command) > ilim
    saturated = float(np.count_nonzero(at_limit) * dt)
    intervals = saturation_intervals(resp.time, at_limit)
    settle = settling_time(resp.time, resp.gap, start=gt, target=g0, band=lo.settling_band)
    ripple = float(np.ptp(resp.current[tail]))
    notes = _notes(design, results, rests=rests, rest_force=rest_force, side=side,
                   saturated=saturated, settled=math.isfinite(settle), amp=amp, ripple=ripple)
    return LiftOffResult(
        mode=run_mode,
        sample_rate=1.0 / K.dt if K.dt > 0 else None,
        force_law=force_law,
        time=resp.time,
        gap=resp.gap,
        gap_reference=resp.gap_reference,
        current=resp.current,
        current_command=resp.current_command,
        touchdown_gap=gt,
        nominal_gap=g0,
        stop_side=side,
        rests_on_stop=bool(rests),
        rest_force=rest_force,
        lift_off_time=resp.lift_off_time,
        settling_band=lo.settling_band,
        settling_time=settle,
        overshoot=overshoot(resp.gap, start=gt, target=g0),
        peak_current=float(np.max(np.abs(resp.current))),
        peak_command=float(np.max(np.abs(resp.current_command))),
        steady_current=float(np.mean(resp.current[tail])),
        current_ripple=ripple,
        current_limit=ilim,
        saturated_time=saturated,
        final_gap=float(np.mean(resp.gap[tail])),
        sensor_noise=noise,
        step=resp.step,
        notes=notes,
        saturation_intervals=intervals,
        steady_saturated_fraction=float(np.mean(at_limit[tail])),
    )


def saturation_intervals(time: FloatArray, at_limit: NDArray[np.bool_]) -> tuple[tuple[float, float], ...]:
    """The stretches of a record during which ``at_limit`` holds, as (start, end) times [s].

    A stretch starts at its first sample at the limit and ends at the first
    sample off it (the last time of the record when it lasts to the end).

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], increasing.
    at_limit : ndarray of bool, shape (n,)
        Whether the amplifier is at its limit at each sample.
    """
    flags = np.concatenate([[False], np.asarray(at_limit, bool), [False]])
    edges = np.flatnonzero(np.diff(flags.astype(np.int8)))
    starts, ends = edges[::2], edges[1::2]
    last = time.size - 1
    return tuple((float(time[a]), float(time[min(b, last)])) for a, b in zip(starts, ends, strict=True))


def _notes(design: Design, results: Any, *, rests: bool, rest_force: float, side: str,
           saturated: float, settled: bool, amp: Amplifier, ripple: float) -> tuple[str, ...]:
    notes: list[str] = []
    if ripple > RIPPLE_FRACTION * amp.effective_current_limit:
        notes.append(
            f"The current still swings {ripple:.3g} A peak-to-peak at the end: the loop limit-cycles, "
            "held only by the current limit (a sampled loop unstable at this rate: "
            "`ambdesign simulate sample-rates`)."
        )
    if not rests:
        notes.append(
            f"At zero current the net force at the touchdown gap is {rest_force:+.3g} N: it pulls "
            f"the rotor off this {side} stop, so the rotor would rest on the other side."
        )
    if saturated > 0:
        notes.append(f"The amplifier was at its {amp.effective_current_limit:g} A limit for "
                     f"{saturated * 1e3:.3g} ms: the controller asked for more current than the coil "
                     "could carry.")
    if not settled:
        notes.append("The gap did not settle within the simulated time.")
    plant = results["plant"]
    if plant.source == "identified":
        notes.append(
            "The controller was designed on the identified plant; the simulation integrates the "
            "physics (eq. 6 force law, passive stiffnesses"
            + (", coil lag" if amp.rate > 0 else ", no coil lag") + "), a different plant: "
            f"static gain ratio identified/physics {plant.gain_ratio:.3g}."
        )
    return tuple(notes)


def analyse(design: Design, results: Any) -> LiftOffResult:
    """Analysis ``liftoff``: the spec's lift-off with the discrete controller at the spec's rate."""
    return liftoff(design, results)


# --------------------------------------------------------------------------- sample rate


@dataclass(frozen=True, eq=False)
class SampleRateStudy:
    """Lift-off against the controller sample rate.

    Attributes
    ----------
    sample_rate : ndarray, shape (k,)
        [Hz].
    loop_radius : ndarray, shape (k,)
        Spectral radius of the linearised sampled loop (> 1 unstable) on the
        simulated plant (:func:`simulated_plant`).
    settled : ndarray of bool, shape (k,)
        The nonlinear lift-off settled.
    settling_time, peak_current, final_error : ndarray, shape (k,)
        [s], [A], and the RMS tracking error (gap - reference) over the last
        10 % of the record [m].
    current_ripple : ndarray, shape (k,)
        Peak-to-peak current over the last 10 % [A] (a limit cycle shows here
        even when the gap stays inside the settling band).
    """

    sample_rate: FloatArray
    loop_radius: FloatArray
    settled: NDArray[np.bool_]
    settling_time: FloatArray
    peak_current: FloatArray
    final_error: FloatArray
    current_ripple: FloatArray

    @property
    def lowest_stable_rate(self) -> float | None:
        """Lowest studied rate from which every higher one has a stable sampled loop [Hz]."""
        order = np.argsort(self.sample_rate)
        ok = self.loop_radius[order] < 1.0
        if not ok[-1]:
            return None
        k = len(ok) - 1
        while k > 0 and ok[k - 1]:
            k -= 1
        return float(self.sample_rate[order][k])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "sample_rate": self.sample_rate.tolist(),
            "loop_radius": self.loop_radius.tolist(),
            "settled": self.settled.tolist(),
            "settling_time": self.settling_time.tolist(),
            "peak_current": self.peak_current.tolist(),
            "final_error": self.final_error.tolist(),
            "current_ripple": self.current_ripple.tolist(),
            "lowest_stable_rate": self.lowest_stable_rate,
        }


def sample_rate_study(design: Design, results: Any, sample_rates: FloatArray, *,
                      duration: float | None = None,
                      current_loop_bandwidth: float | None = None) -> SampleRateStudy:
    """Simulate the lift-off at several sample rates and compare with the sampled loop's stability.

    Parameters
    ----------
    design, results
    sample_rates : ndarray, shape (k,)
        [Hz].
    duration : float, optional
        Override of ``liftoff.duration`` [s].
    current_loop_bandwidth : float, optional
        [Hz] (:func:`amplifier`).

    Returns
    -------
    SampleRateStudy
    """
    rates = np.asarray(sample_rates, dtype=np.float64)
    plant = simulated_plant(design, results, amplifier(design, current_loop_bandwidth=current_loop_bandwidth))
    radius, settled, t_s, peak, err, ripple = [], [], [], [], [], []
    for fs in rates:
        K = controller_for(design, results, mode="discrete", sample_rate=float(fs))
        radius.append(sampled_loop_radius(plant, K))
        r = liftoff(design, results, sample_rate=float(fs), duration=duration,
                    current_loop_bandwidth=current_loop_bandwidth)
        settled.append(r.settled)
        t_s.append(r.settling_time)
        peak.append(r.peak_current)
        n = r.gap.size
        tail = slice(n - max(1, round(STEADY_FRACTION * n)), n)
        err.append(float(np.sqrt(np.mean((r.gap[tail] - r.gap_reference[tail]) ** 2))))
        ripple.append(r.current_ripple)
    return SampleRateStudy(rates, np.array(radius), np.array(settled, dtype=bool),
                           np.array(t_s), np.array(peak), np.array(err), np.array(ripple))
