"""The sampled axial loop: the controller on the DSP and the plant it drives.

The discrete controller (Tustin at the spec's sample rate), the coil lag in
series with the plant, and the spectral radius of the sampled closed loop.

References
----------
G. F. Franklin, J. D. Powell and M. L. Workman (1998), Digital Control of
Dynamic Systems, 3rd ed., ch. 4 and 6 (zero-order-hold equivalents, Tustin).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ambdesign.axial.plant import coil_lag, series
from ambdesign.control.dsp import DspForm, dsp_form
from ambdesign.control.sampled_loop import evaluate_discrete, with_delay
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace
from ambdesign.timedomain.integrator import (
    Amplifier,
    Mode,
)

if TYPE_CHECKING:
    from ambdesign.model import Design


def coil_model(amp: Amplifier) -> StateSpace:
    """The unsaturated coil from current command to current: ``r / (s + r)``, or 1 without inductance."""
    return coil_lag(amp.rate)


def simulated_plant(design: Design, results: Any, amp: Amplifier) -> StateSpace:
    """The linearisation of what the simulation integrates: coil lag, then eq. 8 (physics).

    Input current command [A], output position z [m]. It is the design plant
    (``results["plant"].nominal``) of ``plant.source: physics`` with the
    spec's amplifier (``amp`` may override the current-loop bandwidth); it
    differs when the spec designs on an identified model.
    """
    physics: StateSpace = results["plant"].physics
    return series(coil_model(amp), physics)


def designed_ltr(design: Design, results: Any) -> Any:
    """The LTR design: ``results["controller"]`` (or computed here while not registered)."""
    from ambdesign.analyses import ANALYSES

    if "controller" in ANALYSES:
        return results["controller"]
    from ambdesign.control import ltr

    return ltr.analyse(design, results)


def controller_for(design: Design, results: Any, *, mode: Mode = "discrete",
                   sample_rate: float | None = None, delay: int | None = None) -> StateSpace:
    """The controller to simulate: the continuous form, or the exported discrete form with its delay.

    The discrete controller is ``z^-d K_d`` (:func:`ambdesign.control.sampled_loop.with_delay`),
    ``d = controller.delay`` unless ``delay`` is given: the loop the gates judge.

    Parameters
    ----------
    design, results
    mode : {"discrete", "continuous"}
    sample_rate : float, optional
        [Hz]; the spec's rate when omitted (``LtrDesign.discrete``), otherwise
        :func:`ambdesign.control.loop.tustin` at this rate with the design's prewarp frequency.
    """
    design_ltr = designed_ltr(design, results)
    if mode == "continuous":
        continuous: StateSpace = design_ltr.controller
        return continuous
    d = design.controller.delay if delay is None else delay
    if sample_rate is None or math.isclose(sample_rate, design_ltr.sample_rate, rel_tol=1e-12):
        discrete: StateSpace = design_ltr.discrete
        return with_delay(discrete, d)
    if not (math.isfinite(sample_rate) and sample_rate > 0):
        raise DesignError(f"expected a positive sample rate (finite), instead received {sample_rate!r} Hz")
    if design_ltr.controller is None:
        raise DesignError("expected a controller with a continuous form to re-discretise at "
                          f"{sample_rate:g} Hz, instead received a discrete-only controller")
    from ambdesign.control import loop

    pw = design_ltr.prewarp_frequency
    return with_delay(loop.tustin(
        design_ltr.controller, 1.0 / sample_rate,
        prewarp_frequency=None if pw is None else 2 * math.pi * pw), d)


def dsp_for(design: Design, results: Any, *, sample_rate: float | None = None) -> DspForm:
    """The exported controller as the DSP runs it (:func:`ambdesign.control.dsp.dsp_form`).

    Discrete form at the spec's rate (or re-discretised at ``sample_rate``), output
    clipped at the amplifier's current limit, anti-windup, the spec's delay.
    """
    K = controller_for(design, results, mode="discrete", sample_rate=sample_rate, delay=0)
    a = design.active_bearing
    limit = a.current_limit
    if a.supply_voltage is not None and a.coil_resistance > 0:
        limit = min(limit, a.supply_voltage / a.coil_resistance)
    return dsp_form(K, current_limit=limit, delay=design.controller.delay)


def sampled_loop_radius(plant: StateSpace, controller: StateSpace) -> float:
    """Spectral radius of the sampled loop: ZOH plant and discrete controller, u = -K y.

    Parameters
    ----------
    plant : StateSpace
        Continuous plant (current command [A] -> position [m]).
    controller : StateSpace
        Discrete controller (``dt > 0``), its delay included.

    Returns
    -------
    float
        Largest |eigenvalue| of the closed loop; > 1 is unstable
        (:func:`ambdesign.control.sampled_loop.evaluate_discrete`).
    """
    T = controller.dt
    if T <= 0:
        raise DesignError(f"expected a discrete controller, instead received dt = {T!r}")
    radius, _, _ = evaluate_discrete(
        plant, controller.A[None], controller.B[None, :, :1], controller.C[None, :1],
        controller.D[None, :1, :1], dt=T, delay=0, frequency=np.array([1.0, 0.25 / T]))
    return float(radius[0])
