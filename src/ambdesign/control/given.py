"""A controller the designer already has (``controller.type: pid | tf | ss``), evaluated like the LTR one.

The result :class:`GivenDesign` carries the attributes the gates, the sampled
loop (:mod:`ambdesign.control.digital`), the small-gain test, the simulation,
the export and the report read from an :class:`~ambdesign.control.ltr.LtrDesign`:
the continuous controller ``controller``, its discrete form ``discrete`` (as
exported and run), the continuous loop's margins.

Forms, all used as ``u = -K y`` (rotor position [m] in, coil current [A] out):

- ``pid``: ``K(s) = kp + ki / s + kd s / (tf s + 1)``, realised with the
  integrator state ``x_1' = y`` and the filter state ``x_2' = (y - x_2) / tf``:
  ``K y = ki x_1 + (kd / tf)(y - x_2) + kp y`` (the derivative filter written as
  ``(kd / tf)(1 - 1 / (tf s + 1))``);
- ``tf``: ``num / den`` in s, or in z at the sample time (controllable
  canonical form, :func:`ambdesign.lti.tf2ss`);
- ``ss``: the matrices as given.

A continuous controller is discretised by Tustin (prewarped at the crossover
when ``controller.prewarp``), like the LTR one. A discrete controller is run as
given; its continuous figures are those of the exact inverse of the Tustin map,
``A = k (A_d - I)(A_d + I)^-1``, ``B = k (A_d + I)^-1 B_d``,
``C = 2 C_d (A_d + I)^-1``, ``D = D_d - C_d (A_d + I)^-1 B_d``, ``k = 2 / T``
(solving the forward map of :func:`ambdesign.control.loop.tustin` for
``A, B, C, D``), which the simulation's continuous mode and the disturbance
analysis also use.

References
----------
Franklin, Powell and Workman (1998), Digital Control of Dynamic Systems, 3rd ed.,
sec. 6.3 (Tustin) and sec. 8.2 (PID with a derivative filter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.loop import (
    ISO_14839_ZONES,
    freqresp,
    iso_zone,
    tf_coefficients,
    tustin,
    zpk,
)
from ambdesign.control.lqg import design_frequencies, nominal_plant
from ambdesign.control.margins import Factor, Loop, margins
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace, feedback_negative, tf2ss
from ambdesign.model import Design, GivenController

FloatArray = NDArray[Any]


def pid_state_space(kp: float, ki: float, kd: float, tf: float) -> StateSpace:
    """``kp + ki / s + kd s / (tf s + 1)`` (module docstring); states dropped where a gain is 0."""
    A, B, C = [], [], []
    if ki != 0:
        A.append(0.0)
        B.append(1.0)
        C.append(ki)
    D = kp
    if kd != 0:
        if not tf > 0:
            raise DesignError(
                f"expected a derivative filter tf > 0 with kd = {kd!r}, instead received {tf!r}"
            )
        A.append(-1.0 / tf)
        B.append(1.0 / tf)
        C.append(-kd / tf)
        D += kd / tf
    n = len(A)
    return StateSpace(np.diag(A) if n else np.zeros((0, 0)), np.array(B).reshape(n, 1),
                      np.array(C).reshape(1, n), np.array([[D]]))


def inverse_tustin(K: StateSpace) -> StateSpace:
    """The continuous controller whose Tustin map (no prewarp) is ``K`` (module docstring)."""
    T = K.dt
    n = K.order
    if n == 0:
        return StateSpace(K.A, K.B, K.C, K.D)
    M = K.A + np.eye(n)
    if np.min(np.abs(np.linalg.eigvals(K.A) + 1.0)) < 1e-9:
        raise DesignError("expected a discrete controller without a pole at z = -1 (no continuous "
                          "equivalent), instead received one")
    k = 2.0 / T
    Minv = np.linalg.inv(M)
    A = k * (K.A - np.eye(n)) @ Minv
    B = k * Minv @ K.B
    C = 2.0 * K.C @ Minv
    D = K.D - K.C @ Minv @ K.B
    return StateSpace(A, B, C, D)


def given_state_space(g: GivenController, sample_rate: float) -> StateSpace:
    """The given controller as a state space (``dt = 1 / sample_rate`` when discrete)."""
    dt = 1.0 / sample_rate if g.domain == "discrete" else 0.0
    if g.form == "pid":
        return pid_state_space(g.kp, g.ki, g.kd, g.tf)
    if g.form == "tf":
        try:
            s = tf2ss(g.num, g.den)
        except ValueError as exc:
            raise DesignError(f"expected a proper controller transfer function, instead received "
                              f"num {g.num!r}, den {g.den!r} ({exc})") from None
        return StateSpace(s.A, s.B, s.C, s.D, dt=dt)
    return StateSpace(np.array(g.A, float).reshape(len(g.A), -1), np.array(g.B, float),
                      np.array(g.C, float), np.array(g.D, float), dt=dt)


@dataclass(frozen=True, eq=False)
class GivenDesign:
    """A given controller on the design plant (the fields :class:`~ambdesign.control.ltr.LtrDesign` shares).

    Attributes
    ----------
    form, domain : str
        From the spec.
    plant : StateSpace
        Design plant (coil current [A] -> position [m]).
    controller : StateSpace
        Continuous ``K`` (given, or the inverse Tustin of a discrete one), ``u = -K y``.
    discrete : StateSpace
        What runs: Tustin of ``controller``, or the given discrete one.
    discretisation : str
        ``"tustin"``, ``"tustin-prewarp"`` or ``"given"``.
    prewarp_frequency : float or None
        [Hz].
    sample_rate : float
        [Hz].
    crossover, phase_margin, delay_margin : float
        Continuous loop [Hz], [rad], [s].
    gain_margin_upper, gain_margin_lower : float
    peak_sensitivity, peak_sensitivity_frequency, peak_complementary_sensitivity : float
    sensitivity_zone : str
    sensitivity_zone_limits : tuple of float
    closed_loop_poles : ndarray
        Continuous closed loop [rad/s].
    closed_loop_stable : bool
    controller_zeros, controller_poles : ndarray
        [rad/s] (display).
    controller_gain : float
    controller_num, controller_den : ndarray
        Display forms of ``controller``.
    warnings : tuple of str
    frequency, loop, controller_response : ndarray
        Continuous responses on the analysis grid.
    """

    form: str
    domain: str
    plant: StateSpace
    controller: StateSpace
    discrete: StateSpace
    discretisation: str
    prewarp_frequency: float | None
    sample_rate: float
    crossover: float
    phase_margin: float
    delay_margin: float
    gain_margin_upper: float
    gain_margin_lower: float
    peak_sensitivity: float
    peak_sensitivity_frequency: float
    peak_complementary_sensitivity: float
    sensitivity_zone: str
    sensitivity_zone_limits: tuple[float, float, float]
    closed_loop_poles: NDArray[Any]
    closed_loop_stable: bool
    controller_zeros: NDArray[Any]
    controller_poles: NDArray[Any]
    controller_gain: float
    controller_num: FloatArray
    controller_den: FloatArray
    frequency: FloatArray = field(repr=False)
    loop: NDArray[Any] = field(repr=False)
    controller_response: NDArray[Any] = field(repr=False)
    warnings: tuple[str, ...] = ()
    bandwidth: None = None

    @property
    def phase_margin_deg(self) -> float:
        """[deg]."""
        return math.degrees(self.phase_margin)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        def cx(z: NDArray[Any]) -> list[list[float]]:
            return [[float(v.real), float(v.imag)] for v in np.asarray(z).ravel()]

        return {
            "type": self.form,
            "domain": self.domain,
            "sign_convention": "u = -K y: input rotor position [m], output coil current [A]",
            "crossover": self.crossover,
            "phase_margin": self.phase_margin,
            "delay_margin": self.delay_margin,
            "gain_margin_upper": self.gain_margin_upper,
            "gain_margin_lower": self.gain_margin_lower,
            "peak_sensitivity": self.peak_sensitivity,
            "peak_sensitivity_frequency": self.peak_sensitivity_frequency,
            "peak_complementary_sensitivity": self.peak_complementary_sensitivity,
            "sensitivity_zone": self.sensitivity_zone,
            "closed_loop_stable": self.closed_loop_stable,
            "closed_loop_poles": cx(self.closed_loop_poles),
            "controller": self.controller.to_dict(),
            "discrete": {**self.discrete.to_dict(), "method": self.discretisation},
            "prewarp_frequency": self.prewarp_frequency,
            "sample_rate": self.sample_rate,
            "warnings": list(self.warnings),
        }


def given_design(plant: StateSpace, given: GivenController, *, sample_rate: float,
                 frequency: FloatArray, prewarp: bool = False,
                 zone_limits: tuple[float, float, float] = ISO_14839_ZONES) -> GivenDesign:
    """Evaluate a given controller on ``plant`` (module docstring)."""
    K0 = given_state_space(given, sample_rate)
    if K0.B.shape[1] != 1 or K0.C.shape[0] != 1:
        raise DesignError(f"expected a SISO controller, instead received B {K0.B.shape}, C {K0.C.shape}")
    K = inverse_tustin(K0) if K0.dt > 0 else K0
    closed = feedback_negative(plant, K)
    poles = closed.poles()
    stable = bool(np.all(poles.real < 0))
    warnings = [] if stable else ["the continuous closed loop is unstable"]
    m = margins(Loop((Factor.from_matrices(plant.A, plant.B, plant.C, plant.D),
                      Factor.from_matrices(K.A, K.B, K.C, K.D))), frequency).one()
    if K0.dt > 0:
        discrete, method, pw = K0, "given", None
    else:
        pw = m["crossover"] if prewarp and math.isfinite(m["crossover"]) else None
        discrete = tustin(K, 1.0 / sample_rate,
                          prewarp_frequency=None if pw is None else 2 * math.pi * pw)
        method = "tustin-prewarp" if pw is not None else "tustin"
    loop = freqresp(plant, frequency) * freqresp(K, frequency)
    num, den = tf_coefficients(K)
    z, p, gain = zpk(K)
    return GivenDesign(
        form=given.form, domain=given.domain, plant=plant, controller=K, discrete=discrete,
        discretisation=method, prewarp_frequency=pw, sample_rate=sample_rate,
        crossover=m["crossover"], phase_margin=m["phase_margin"], delay_margin=m["delay_margin"],
        gain_margin_upper=m["gain_margin_upper"], gain_margin_lower=m["gain_margin_lower"],
        peak_sensitivity=m["peak_sensitivity"],
        peak_sensitivity_frequency=m["peak_sensitivity_frequency"],
        peak_complementary_sensitivity=m["peak_complementary_sensitivity"],
        sensitivity_zone=iso_zone(m["peak_sensitivity"], zone_limits),
        sensitivity_zone_limits=zone_limits, closed_loop_poles=poles, closed_loop_stable=stable,
        controller_zeros=z, controller_poles=p, controller_gain=gain, controller_num=num,
        controller_den=den, frequency=frequency, loop=loop,
        controller_response=freqresp(K, frequency), warnings=tuple(warnings),
    )


def analyse(design: Design, results: Any) -> GivenDesign:
    """Analysis ``controller`` for ``controller.type`` pid, tf or ss."""
    c = design.controller
    if c.given is None:
        raise DesignError(f"expected the given controller of type {c.type!r}, instead received none")
    return given_design(nominal_plant(design, results), c.given, sample_rate=c.sample_rate,
                        frequency=design_frequencies(design), prewarp=c.prewarp,
                        zone_limits=c.sensitivity_zones)
