"""An independent reading of loop margins from python-control's frequency response (tests only)."""

from __future__ import annotations

import math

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
