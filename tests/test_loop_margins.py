"""Gain margins of a conditionally stable loop against its root locus (ambdesign.control.loop.loop_metrics).

The loop ``L(s) = 10 (s + 1)^3 (s^2/w_z^2 + 2 zeta s/w_z + 1) / (s^3 (s^2/w_p^2 + 2 zeta s/w_p + 1)
(s/200 + 1)^2)`` (w_p = 5, w_z = 7.5 rad/s, zeta = 0.05) crosses the negative real axis three
times with |L| > 1, so it is stable only for gain factors above the largest of the three
crossing gains. The expected margins come from an independent method: the roots of the
closed-loop characteristic polynomial ``den + k num`` (numpy.roots), the stability boundary
found by bisection (scipy brentq) - not from the Nyquist plot the function reads.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from ambdesign.control.loop import loop_metrics

A, WP, WZ, ZETA, K0 = 1.0, 5.0, 7.5, 0.05, 10.0
NUM = K0 * np.polymul(np.poly([-A, -A, -A]), [1 / WZ**2, 2 * ZETA / WZ, 1.0])
MODE = [1 / WP**2, 2 * ZETA / WP, 1.0]
DEN = np.polymul(np.poly([0.0, 0.0, 0.0]), np.polymul(MODE, np.polymul([1 / 200, 1.0], [1 / 200, 1.0])))


def _growth(k: float) -> float:
    """Largest real part of the closed-loop poles at gain factor k [1/s]."""
    return float(np.max(np.roots(np.polyadd(DEN, k * NUM)).real))


def test_the_loop_is_conditionally_stable() -> None:
    assert _growth(1.0) < 0
    assert _growth(0.2) > 0  # too little gain
    assert _growth(0.03) < 0  # a second stable window far below: a min over crossings would land here
    assert _growth(10.0) < 0
    assert _growth(100.0) < 0


def test_lower_gain_margin_is_the_nearest_stability_boundary_below_one() -> None:
    frequency = np.geomspace(1e-3, 1e3, 40_000)
    s = 2j * np.pi * frequency
    m = loop_metrics(frequency, np.polyval(NUM, s) / np.polyval(DEN, s))
    boundary = brentq(_growth, 0.2, 1.0, xtol=1e-12)  # 0.26
    assert m.gain_margin_lower == pytest.approx(boundary, rel=1e-6)
    assert m.gain_margin_upper == np.inf  # relative degree 2: no crossing above k = 1
