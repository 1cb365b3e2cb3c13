"""The run-up reference equations shared by the integrator tests (scipy integrates them).

The real 4-DOF rigid-rotor equations with the spin ramping at a constant
acceleration alpha: ``M q'' + (D + W G) q' + alpha G q + K q = f(t)``,
``W = alpha t``, the unbalance force of eccentricity e on mass m at the phase
``phi = alpha t^2 / 2`` (``m e (W^2 cos phi + alpha sin phi)`` and its
quadrature; Genta, Dynamics of Rotating Systems, 2005, sec. 3.8), on the
model's real matrices (:meth:`ambdesign.rotor.rigid.RotorModel.real_matrices`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np


def ramp_rhs(model: Any, rotor: Any, alpha: float) -> Callable[[float, np.ndarray], np.ndarray]:
    """``s' = rhs(t, s)`` of the state ``s = [q, q']`` (8 values) during the ramp."""
    M, G, D, K = model.real_matrices()
    minv = np.linalg.inv(M)
    me, L = rotor.mass * rotor.eccentricity, rotor.cg_to_pivot

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        q, v = s[:4], s[4:]
        w, phi = alpha * t, alpha * t * t / 2
        fx = me * (w * w * math.cos(phi) + alpha * math.sin(phi))
        fy = me * (w * w * math.sin(phi) - alpha * math.cos(phi))
        f = np.array([fx, fy, -L * fy, L * fx])
        out: np.ndarray = np.concatenate([v, minv @ (f - (D + w * G) @ v - alpha * G @ q - K @ q)])
        return out

    return rhs
