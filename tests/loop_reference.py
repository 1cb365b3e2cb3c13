"""An independent reading of loop margins from python-control's frequency response (tests only)."""

from __future__ import annotations

import math
from typing import Any

import control as ct
import numpy as np


def dense_margins(L: ct.StateSpace, w: np.ndarray) -> tuple[float, float, float]:
    """(lower GM, upper GM, smallest PM [deg]) read off python-control's response on a dense grid.

    Used where ``stability_margins`` itself is unreliable (it goes through transfer-function
    coefficients, which overflow or lose the roots for these high-order, wide-range loops).
    """
    x = np.exp(1j * w * L.dt) if L.dt else 1j * w
    resp = np.asarray(L(x)).ravel()
    g = np.log(np.abs(resp))
    ic = np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))
    pm = float(np.degrees(np.angle(-resp[ic])).min())
    ir = np.flatnonzero((np.sign(resp.imag[:-1]) != np.sign(resp.imag[1:])) & (resp.real[:-1] < 0))
    k = -1.0 / resp.real[ir]
    if L.dt and resp[-1].real < 0:
        k = np.append(k, -1.0 / resp[-1].real)
    return (float(k[k < 1].max()) if np.any(k < 1) else 0.0,
            float(k[k > 1].min()) if np.any(k > 1) else math.inf, pm)


def sampled_verdict(plant: ct.StateSpace, controller: ct.StateSpace | ct.TransferFunction, fs: float,
                    delay: int, *, prewarp: float | None = None,
                    points: int = 20_000) -> tuple[bool, float, float, float, float]:
    """Whether the sampled loop meets the default margins, computed with python-control and scipy alone.

    The plant is ZOH-discretised and the continuous controller Tustin-discretised (prewarped
    at ``prewarp`` [rad/s] when given) by ``control.c2d``, the delay is the transfer function
    ``z^-d``, the closed-loop poles are those of ``control.feedback``; every crossing of
    ``|L| = 1`` and ``Im L = 0`` bracketed on a dense grid up to Nyquist is refined by
    ``scipy.optimize.brentq`` on python-control's response, and ``z = -1`` is a phase crossover
    when ``L(-1) < 0``.

    Returns
    -------
    (passes, radius, lower GM, upper GM, smallest PM [rad])
        ``passes``: radius < 1, ``min(upper, 1 / lower) >= 2`` and PM >= 30 deg.
    """
    T = 1.0 / fs
    Gd = ct.c2d(ct.ss(plant), T, "zoh")
    Kd = ct.c2d(ct.ss(controller), T, "tustin", prewarp_frequency=prewarp)
    L = Gd * Kd
    if delay:
        L = L * ct.ss(ct.tf([1.0], [1.0] + [0.0] * delay, T))
    radius = float(np.max(np.abs(ct.poles(ct.feedback(L, 1)))))
    nyq = math.pi / T

    def resp(w: float | np.ndarray) -> np.ndarray:
        return np.asarray(L(np.exp(1j * np.asarray(w, float) * T))).ravel()

    low, up, pm = refined_margins(resp, np.geomspace(nyq * 1e-5, nyq, points), end_is_real=True)
    gm = min(up, 1.0 / low if low > 0 else math.inf)
    passes = bool(radius < 1.0 and gm >= 2.0 and pm >= math.radians(30.0))
    return passes, radius, low, up, pm


def refined_margins(resp: Any, w: np.ndarray, *, end_is_real: bool = False) -> tuple[float, float, float]:
    """(lower GM, upper GM, smallest PM [rad]) of the response ``resp(w)`` [w in rad/s].

    Every sign change of ``log|L|`` and of ``Im L`` on the grid ``w`` is refined by
    ``scipy.optimize.brentq`` on ``resp`` itself; with ``end_is_real`` (a discrete loop at
    Nyquist) the last point is a phase crossover when ``L`` is negative there.
    """
    from scipy.optimize import brentq

    r = resp(w)
    g = np.log(np.abs(r))
    pms = []
    for i in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:])):
        wc = brentq(lambda x: float(np.log(np.abs(resp(x)[0]))), w[i], w[i + 1], xtol=1e-14, rtol=1e-14)
        pms.append(float(np.angle(-resp(wc)[0])))
    ks = []
    for i in np.flatnonzero(np.sign(r.imag[:-1]) != np.sign(r.imag[1:])):
        wp = brentq(lambda x: float(resp(x)[0].imag), w[i], w[i + 1], xtol=1e-14, rtol=1e-14)
        v = resp(wp)[0]
        if v.real < 0:
            ks.append(-1.0 / v.real)
    if end_is_real and r[-1].real < 0:
        ks.append(-1.0 / r[-1].real)
    k = np.array(ks)
    low = float(k[k < 1].max()) if np.any(k < 1) else 0.0
    up = float(k[k > 1].min()) if np.any(k > 1) else math.inf
    return low, up, (min(pms) if pms else math.nan)


def continuous_margins(L: ct.StateSpace, w: np.ndarray) -> tuple[float, float, float]:
    """:func:`refined_margins` of a continuous python-control loop on ``j w``."""
    return refined_margins(lambda x: np.asarray(L(1j * np.atleast_1d(np.asarray(x, float)))).ravel(), w)
