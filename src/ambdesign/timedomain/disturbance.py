"""Disturbance rejection: the dynamic axial stiffness of the levitated rotor.

The paper (sec. 5, Figure 13) measures the active bearing's disturbance
rejection at 0, 2000 and 4000 rpm with the identification set-up of sec. 4.1:
a sinusoid injected at the coil-current command, the rotor position
measured. Referred to a force by the current gain k_i (``F = -k_i i_d``, a
positive current pulls down), the dynamic stiffness is

    k(jw) = F / z = -k_i / T_d(jw),   T_d = G / (1 + K G)

with ``T_d`` the closed loop from the input disturbance to the position
(:func:`ambdesign.lti.feedback_negative`), ``G`` the plant and ``K`` the
controller (``u = -K y``). For the physics plant without coil lag, the
injected current and an external force are the same thing; with a coil lag
they differ above its corner frequency.

Limits. Far below the crossover ``|K G| >> 1`` and ``k ~ k_i |K(jw)|``,
the plant drops out; the LTR controller holds an integrator
(``K = K_LQG / s``), so ``k`` grows like ``1/f`` and the static (DC)
stiffness is unbounded: a "static stiffness" is only meaningful at a stated
frequency, here :data:`STATIC_FREQUENCY`. Far above it ``k -> -k_i / G``, the
rotor's inertia ``m w^2`` less the negative stiffness. In between the
stiffness has a minimum near the crossover: the number that matters for
rejecting disturbances.

Speed. The axial loop of this model has no gyroscopic coupling: the rigid
rotor's axial translation is decoupled from radial and tilt motion (paper
eq. 1-4 and 8), and nothing in ``G`` or ``K`` depends on the spin speed. The
model therefore predicts the same dynamic stiffness at every speed; the
paper found it "fairly consistent" over 0-4000 rpm, which agrees. The
result holds one curve and lists the speeds it applies to.

References
----------
T.-J. Yeh, "Design, Analysis and Control of a Semi-active Magnetic Bearing
System for Rotating Machine Applications", ICINCO 2015, sec. 4.1, 5,
Figure 13 ("the static axial stiffness is greater than 10^7 N/m").
G. Schweitzer and E. H. Maslen (eds.), *Magnetic Bearings*, Springer 2009,
sec. 7.3 (dynamic stiffness and compliance of a controlled bearing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace, feedback_negative

if TYPE_CHECKING:
    from ambdesign.model import Design

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: The stated "static" frequency of the static-stiffness figure [Hz].
STATIC_FREQUENCY = 1.0
#: The paper's static axial stiffness, "greater than 10^7 N/m" (sec. 5) [N/m].
PAPER_STATIC_STIFFNESS = 1.0e7
#: Sine-dwell frequencies of the time-domain check [Hz].
DWELL_FREQUENCIES = (20.0, 50.0, 100.0, 200.0)


def dynamic_stiffness(plant: StateSpace, controller: StateSpace, current_gain: float,
                      frequency: FloatArray) -> ComplexArray:
    """Dynamic stiffness ``k = -k_i / T_d`` against frequency (module docstring).

    Parameters
    ----------
    plant : StateSpace
        Current [A] -> position [m].
    controller : StateSpace
        Continuous, ``u = -K y``.
    current_gain : float
        k_i [N/A] referring the injected current to a force.
    frequency : ndarray, shape (k,)
        [Hz].

    Returns
    -------
    ndarray of complex, shape (k,)
        [N/m].
    """
    closed = feedback_negative(plant, controller)
    t_d = closed.freqresp(np.asarray(frequency, dtype=np.float64))
    return np.asarray(-current_gain / t_d, dtype=np.complex128)


def crossing_frequency(frequency: FloatArray, stiffness: FloatArray, level: float) -> float | None:
    """Highest frequency below the stiffness minimum at which |k| falls through ``level`` [Hz].

    None when |k| stays above (or below) ``level`` over the low-frequency side.
    """
    k_min = int(np.argmin(stiffness))
    f, k = frequency[: k_min + 1], stiffness[: k_min + 1]
    above = k >= level
    if above.all() or not above.any():
        return None
    j = int(np.flatnonzero(above)[-1])
    if j + 1 >= len(f):
        return None
    # log-log interpolation between the bracketing points
    t = math.log(level / k[j]) / math.log(k[j + 1] / k[j])
    return float(math.exp(math.log(f[j]) + t * math.log(f[j + 1] / f[j])))


@dataclass(frozen=True, eq=False)
class DisturbanceResult:
    """Dynamic axial stiffness of a design (paper Figure 13).

    Attributes
    ----------
    frequency : ndarray, shape (k,)
        [Hz].
    stiffness : ndarray, shape (k,)
        |k(jw)| on the design plant (``results["plant"].nominal``) [N/m].
    compliance : ndarray, shape (k,)
        1 / |k| [m/N].
    stiffness_simulated : ndarray, shape (k,)
        |k| on the plant the time simulation integrates, linearised at its
        operating point (physics eq. 8 at the steady current, coil lag) [N/m]:
        the curve the sine dwell checks.
    current_gain : float
        k_i referring current to force [N/A] (actuator at i = 0, z0).
    static_frequency : float
        The stated low frequency [Hz].
    static_stiffness : float
        |k| there [N/m].
    static_unbounded : bool
        The controller has an integrator: |k| -> inf as f -> 0.
    paper_stiffness_frequency : float or None
        Frequency below which |k| exceeds the paper's 1e7 N/m [Hz].
    minimum_stiffness : float
        Smallest |k| over the frequency range [N/m].
    minimum_frequency : float
        Where [Hz].
    speeds : tuple of float
        Spin speeds the curve applies to [rad/s].
    speed_dependent : bool
        False: the axial model has no gyroscopic coupling (module docstring).
    notes : tuple of str
    """

    frequency: FloatArray
    stiffness: FloatArray
    compliance: FloatArray
    stiffness_simulated: FloatArray
    current_gain: float
    static_frequency: float
    static_stiffness: float
    static_unbounded: bool
    paper_stiffness_frequency: float | None
    minimum_stiffness: float
    minimum_frequency: float
    speeds: tuple[float, ...]
    speed_dependent: bool
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "frequency": self.frequency.tolist(),
            "stiffness": self.stiffness.tolist(),
            "compliance": self.compliance.tolist(),
            "stiffness_simulated": self.stiffness_simulated.tolist(),
            "current_gain": self.current_gain,
            "static_frequency": self.static_frequency,
            "static_stiffness": self.static_stiffness,
            "static_unbounded": self.static_unbounded,
            "paper_stiffness_frequency": self.paper_stiffness_frequency,
            "minimum_stiffness": self.minimum_stiffness,
            "minimum_frequency": self.minimum_frequency,
            "speeds": list(self.speeds),
            "speed_dependent": self.speed_dependent,
            "notes": list(self.notes),
        }


def has_integrator(controller: StateSpace, *, tol: float = 1e-9) -> bool:
    """True when the continuous controller has a pole at s = 0 (relative to its fastest pole)."""
    poles = controller.poles()
    if poles.size == 0:
        return False
    scale = max(float(np.max(np.abs(poles))), 1.0)
    return bool(np.any(np.abs(poles) <= tol * scale))


def operating_point_plant(design: Design, results: Any, *,
                          current_loop_bandwidth: float | None = None) -> StateSpace:
    """The simulated plant linearised where the rotor hovers: steady current, nominal gap.

    The plant analysis linearises eq. 6 at i = 0 (paper eq. 7); the rotor
    hovers at the budget's steady current, where k_i and k_s are larger.
    Slopes by central differences of :func:`ambdesign.axial.actuator.force`;
    eq. 8 from :func:`ambdesign.axial.plant.physics_plant`; then the coil lag
    (:func:`ambdesign.timedomain.sampled.coil_model`).
    """
    from ambdesign.axial import actuator
    from ambdesign.axial.plant import physics_plant, series
    from ambdesign.timedomain.integrator import amplifier
    from ambdesign.timedomain.sampled import coil_model

    active = design.active_bearing
    i0 = float(results["budget"].steady_current)
    g0 = active.nominal_gap
    di, dg = 1e-4, 1e-8
    f = actuator.force(active, np.array([i0 + di, i0 - di, i0, i0]),
                       np.array([g0, g0, g0 + dg, g0 - dg]))
    k_i = float(f[0] - f[1]) / (2 * di)
    k_s = -float(f[2] - f[3]) / (2 * dg)
    k_p = float(results["bearings"].axial_instability)
    amp = amplifier(design, current_loop_bandwidth=current_loop_bandwidth)
    return series(coil_model(amp), physics_plant(design.rotor.mass, k_i, k_s + k_p))


def _frequencies(design: Design) -> FloatArray:
    an = design.analysis
    out: FloatArray = np.geomspace(an.frequency_min, an.frequency_max, an.frequency_points)
    return out


def analyse(design: Design, results: Any) -> DisturbanceResult:
    """Analysis ``disturbance``: dynamic stiffness on the design plant with the LTR controller."""
    from ambdesign.timedomain.sampled import designed_ltr

    ltr_design = designed_ltr(design, results)
    K: StateSpace = ltr_design.controller
    plant: StateSpace = results["plant"].nominal
    k_i = float(results["actuator"].current_gain)
    f = _frequencies(design)
    if not np.any(f <= STATIC_FREQUENCY) and f[0] > STATIC_FREQUENCY:
        f = np.concatenate([[STATIC_FREQUENCY], f])
    k = np.abs(dynamic_stiffness(plant, K, k_i, f))
    k_sim = np.abs(dynamic_stiffness(operating_point_plant(design, results), K, k_i, f))
    k_static = float(np.abs(dynamic_stiffness(plant, K, k_i, np.array([STATIC_FREQUENCY])))[0])
    j = int(np.argmin(k))
    unbounded = has_integrator(K)
    speeds = design.analysis.disturbance_speeds or (0.0,)
    notes = [
        "The axial loop has no gyroscopic coupling: the model predicts the same stiffness at every "
        "speed (" + ", ".join(f"{w * 60 / (2 * math.pi):,.0f}" for w in speeds) + " rpm).",
    ]
    if unbounded:
        notes.append(
            "The controller holds an integrator: the stiffness grows like 1/f below the crossover and "
            f"is unbounded at DC; the 'static' value is stated at {STATIC_FREQUENCY:g} Hz."
        )
    # the crossing of 1e7 N/m usually lies below the analysis range: search down to 1 mHz
    f_low = np.geomspace(min(1e-3, f[0]), f[j], 600)
    paper_f = crossing_frequency(f_low, np.abs(dynamic_stiffness(plant, K, k_i, f_low)),
                                 PAPER_STATIC_STIFFNESS)
    if paper_f is not None:
        notes.append(f"|k| exceeds the paper's 1e7 N/m below {paper_f:.3g} Hz.")
    return DisturbanceResult(
        frequency=f,
        stiffness=k,
        compliance=1.0 / k,
        stiffness_simulated=k_sim,
        current_gain=k_i,
        static_frequency=STATIC_FREQUENCY,
        static_stiffness=k_static,
        static_unbounded=unbounded,
        paper_stiffness_frequency=paper_f,
        minimum_stiffness=float(k[j]),
        minimum_frequency=float(f[j]),
        speeds=tuple(float(w) for w in speeds),
        speed_dependent=False,
        notes=tuple(notes),
    )


# --------------------------------------------------------------------------- sine dwell


@dataclass(frozen=True, eq=False)
class SineDwellResult:
    """Dynamic stiffness from time simulations at single frequencies.

    Attributes
    ----------
    frequency : ndarray, shape (k,)
        [Hz].
    stiffness_time : ndarray, shape (k,)
        k_i * amplitude / position amplitude from the nonlinear simulation [N/m].
    stiffness_frequency : ndarray, shape (k,)
        |k| of the frequency-domain curve on the same (simulated) plant [N/m].
    relative_error : ndarray, shape (k,)
        stiffness_time / stiffness_frequency - 1.
    amplitude : float
        Injected current amplitude [A].
    periods : int
        Periods fitted after the transient.
    """

    frequency: FloatArray
    stiffness_time: FloatArray
    stiffness_frequency: FloatArray
    relative_error: FloatArray
    amplitude: float
    periods: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "frequency": self.frequency.tolist(),
            "stiffness_time": self.stiffness_time.tolist(),
            "stiffness_frequency": self.stiffness_frequency.tolist(),
            "relative_error": self.relative_error.tolist(),
            "amplitude": self.amplitude,
            "periods": self.periods,
        }


def equilibrium_state(controller: StateSpace, current: float) -> FloatArray:
    """Controller state holding ``current`` [A] with zero error: A x = 0, -C x = current.

    For a controller with an integrator this is the integrator's state at the
    steady current (the hover condition the sine dwell starts from).
    """
    n = controller.order
    M = np.block([[controller.A, controller.B], [-controller.C, -controller.D]])
    rhs = np.zeros(n + 1)
    rhs[n] = current
    sol, *_ = np.linalg.lstsq(M, rhs, rcond=None)
    out: FloatArray = sol[:n]
    return out


def sine_dwell(
    design: Design,
    results: Any,
    frequencies: FloatArray | tuple[float, ...] = DWELL_FREQUENCIES,
    *,
    amplitude: float = 0.01,
    periods: int = 4,
    settle: float = 0.06,
    current_loop_bandwidth: float | None = None,
) -> SineDwellResult:
    """Sine-dwell check of the dynamic stiffness by the nonlinear time simulation.

    The rotor hovers at the nominal gap with the continuous controller at
    its equilibrium; a current sinusoid ``amplitude sin(2 pi f t)`` is added to
    the command; after ``settle`` seconds (and a whole number of periods) the
    position's first harmonic is fitted over ``periods`` periods by least
    squares, and ``k = k_i amplitude / |z_1|``.

    Parameters
    ----------
    design, results
    frequencies : sequence of float
        [Hz].
    amplitude : float
        [A] (small: the check is of the linear behaviour).
    periods : int
        Periods fitted.
    settle : float
        Transient allowed before the fit [s].
    current_loop_bandwidth : float, optional
        [Hz] (:func:`ambdesign.timedomain.integrator.amplifier`).

    Returns
    -------
    SineDwellResult
    """
    from ambdesign.timedomain.integrator import amplifier, axial_dynamics, pull_law, simulate_axial
    from ambdesign.timedomain.sampled import controller_for

    if amplitude <= 0 or periods < 1:
        raise DesignError(f"expected a positive amplitude and periods >= 1, instead received "
                          f"{amplitude!r} A, {periods!r}")
    K = controller_for(design, results, mode="continuous")
    k_i = float(results["actuator"].current_gain)
    amp = amplifier(design, current_loop_bandwidth=current_loop_bandwidth)
    dynamics = axial_dynamics(design, results)
    pull = pull_law(design.active_bearing)
    g0 = design.active_bearing.nominal_gap
    i_ss = float(results["budget"].steady_current)
    x0 = equilibrium_state(K, i_ss)
    freqs = np.asarray(frequencies, dtype=np.float64)
    measured = np.empty(freqs.size)
    for n, f in enumerate(freqs):
        period = 1.0 / f
        t_fit0 = math.ceil(settle / period) * period
        duration = t_fit0 + periods * period
        w = 2.0 * math.pi * f
        record_rate = max(10_000.0, 200.0 * f)

        def injected(t: FloatArray, w: float = w) -> FloatArray:
            out: FloatArray = amplitude * np.sin(w * t)
            return out

        resp = simulate_axial(dynamics, pull, K, amp, start_gap=g0, target_gap=g0, time_constant=0.0,
                              duration=duration, controller_state=x0, initial_current=i_ss,
                              current_disturbance=injected, record_rate=record_rate)
        sel = resp.time >= t_fit0 - 1e-12
        t, z = resp.time[sel], resp.gap[sel] - g0
        basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
        coef, *_ = np.linalg.lstsq(basis, z, rcond=None)
        measured[n] = k_i * amplitude / math.hypot(coef[0], coef[1])
    plant = operating_point_plant(design, results, current_loop_bandwidth=current_loop_bandwidth)
    expected = np.abs(dynamic_stiffness(plant, K, k_i, freqs))
    return SineDwellResult(freqs, measured, expected, measured / expected - 1.0, amplitude, periods)
