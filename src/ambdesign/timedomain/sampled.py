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
    r = amp.rate
    if r <= 0:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)))
    return StateSpace(np.full((1, 1), -r), np.full((1, 1), r), np.ones((1, 1)), np.zeros((1, 1)))


def series(first: StateSpace, second: StateSpace) -> StateSpace:
    """``second`` after ``first`` (SISO, continuous): y = second(first(u))."""
    n1, n2 = first.order, second.order
    A = np.block([[first.A, np.zeros((n1, n2))], [second.B @ first.C, second.A]])
    B = np.vstack([first.B, second.B @ first.D])
    C = np.hstack([second.D @ first.C, second.C])
    D = second.D @ first.D
    return StateSpace(A, B, C, D)


def simulated_plant(design: Design, results: Any, amp: Amplifier) -> StateSpace:
    """The linearisation of what the simulation integrates: coil lag, then eq. 8 (physics).

    Input current command [A], output position z [m]. It differs from the
    design plant (``results["plant"].nominal``) when the spec designs on an
    identified model.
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
                   sample_rate: float | None = None) -> StateSpace:
    """The controller to simulate: the LTR design's continuous form, or its Tustin form.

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
    if sample_rate is None or math.isclose(sample_rate, design_ltr.sample_rate, rel_tol=1e-12):
        discrete: StateSpace = design_ltr.discrete
        return discrete
    if sample_rate <= 0:
        raise DesignError(f"expected a positive sample rate, instead received {sample_rate!r} Hz")
    from ambdesign.control import loop

    return loop.tustin(
        design_ltr.controller, 1.0 / sample_rate, prewarp_frequency=design_ltr.prewarp_frequency
    )


def sampled_loop_radius(plant: StateSpace, controller: StateSpace) -> float:
    """Spectral radius of the sampled loop: ZOH plant and discrete controller, u = -K y.

    Parameters
    ----------
    plant : StateSpace
        Continuous plant (current command [A] -> position [m]).
    controller : StateSpace
        Discrete controller (``dt > 0``).

    Returns
    -------
    float
        Largest |eigenvalue| of the closed loop; > 1 is unstable.

    References
    ----------
    Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed.
    (1998), sec. 4.3.3 (ZOH equivalent via the matrix exponential of
    ``[[A, B], [0, 0]] T``).
    """
    from scipy.linalg import expm

    T = controller.dt
    if T <= 0:
        raise DesignError(f"expected a discrete controller, instead received dt = {T!r}")
    n = plant.order
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = plant.A
    M[:n, n:] = plant.B
    E = expm(M * T)
    Ad, Bd = E[:n, :n], E[:n, n:]
    C, Dp = plant.C, plant.D
    Ak, Bk, Ck, Dk = controller.A, controller.B, controller.C, controller.D
    if np.any(Dp != 0):
        raise DesignError("expected a strictly proper plant, instead received a direct feed-through")
    top = np.hstack([Ad - Bd @ Dk @ C, -Bd @ Ck])
    bottom = np.hstack([Bk @ C, Ak])
    return float(np.max(np.abs(np.linalg.eigvals(np.vstack([top, bottom])))))
