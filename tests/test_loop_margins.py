"""Margins of a conditionally stable loop against independent methods (ambdesign.control.margins).

The loop ``L(s) = 10 (s + 1)^3 (s^2/w_z^2 + 2 zeta s/w_z + 1) / (s^3 (s^2/w_p^2 + 2 zeta s/w_p + 1)
(s/200 + 1)^2)`` (w_p = 5, w_z = 7.5 rad/s, zeta = 0.05) crosses the negative real axis three
times with |L| > 1, so it is stable only for gain factors above the largest of the three
crossing gains. Expected values, each by a method the code under test does not use:

- gain margins: the roots of the closed-loop characteristic polynomial ``den + k num``
  (numpy.roots), the stability boundary found by bisection (scipy brentq);
- crossover and phase margin: ``|L(j w)| = 1`` solved by brentq on the polynomials, then
  ``pi + arg L``; the delay margin ``PM / w_c`` (Skogestad and Postlethwaite 2005, sec. 2.4.3);
- peak sensitivity: the maximum of ``|1 / (1 + L)|`` on a dense grid refined by scipy's bounded
  scalar minimiser.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from ambdesign.control.margins import Loop, margins, stack
from ambdesign.lti import tf2ss

A, WP, WZ, ZETA, K0 = 1.0, 5.0, 7.5, 0.05, 10.0
NUM = K0 * np.polymul(np.poly([-A, -A, -A]), [1 / WZ**2, 2 * ZETA / WZ, 1.0])
MODE = [1 / WP**2, 2 * ZETA / WP, 1.0]
DEN = np.polymul(np.poly([0.0, 0.0, 0.0]), np.polymul(MODE, np.polymul([1 / 200, 1.0], [1 / 200, 1.0])))


def _L(f: float) -> complex:
    s = 2j * math.pi * f
    return complex(np.polyval(NUM, s) / np.polyval(DEN, s))


def _growth(k: float) -> float:
    """Largest real part of the closed-loop poles at gain factor k [1/s]."""
    return float(np.max(np.roots(np.polyadd(DEN, k * NUM)).real))


@pytest.fixture(scope="module")
def result():  # type: ignore[no-untyped-def]
    loop = Loop((stack([tf2ss(tuple(NUM), tuple(DEN))]),))
    return margins(loop, np.geomspace(1e-3, 1e3, 2000)).one()


def test_the_loop_is_conditionally_stable() -> None:
    assert _growth(1.0) < 0
    assert _growth(0.2) > 0  # too little gain
    assert _growth(0.03) < 0  # a second stable window far below: a min over crossings would land here
    assert _growth(10.0) < 0
    assert _growth(100.0) < 0


def test_lower_gain_margin_is_the_nearest_stability_boundary_below_one(result: dict[str, float]) -> None:
    boundary = brentq(_growth, 0.2, 1.0, xtol=1e-12)  # 0.26
    assert result["gain_margin_lower"] == pytest.approx(boundary, rel=1e-6)
    assert result["gain_margin_upper"] == math.inf  # relative degree 2: no crossing above k = 1
    # the crossing: where L is real and negative, at -1 / boundary
    assert _L(result["lower_frequency"]) == pytest.approx(-1.0 / boundary, rel=1e-6)


def test_crossover_phase_and_delay_margin(result: dict[str, float]) -> None:
    """Every gain crossover (the resonance adds some): the highest, the smallest PM, min PM_i / w_i."""
    grid = np.geomspace(1e-3, 1e3, 20_001)
    mag = np.array([abs(_L(f)) for f in grid])
    brackets = np.flatnonzero(np.diff(np.sign(np.log(mag))))
    fcs = [brentq(lambda f: math.log(abs(_L(f))), grid[i], grid[i + 1], xtol=1e-14) for i in brackets]
    pms = [float(np.angle(-_L(f))) for f in fcs]
    assert len(fcs) >= 1
    assert result["crossover"] == pytest.approx(max(fcs), rel=1e-8)
    assert result["phase_margin"] == pytest.approx(min(pms), abs=1e-8)
    assert 0 < min(pms) < math.pi / 2
    delay = min((pm % (2 * math.pi)) / (2 * math.pi * f) for pm, f in zip(pms, fcs, strict=True))
    assert result["delay_margin"] == pytest.approx(delay, rel=1e-6)


def test_peak_sensitivity(result: dict[str, float]) -> None:
    grid = np.geomspace(1e-3, 1e3, 20_001)
    sens = np.array([abs(1 / (1 + _L(f))) for f in grid])
    j = int(np.argmax(sens))
    best = minimize_scalar(lambda x: -abs(1 / (1 + _L(math.exp(x)))),
                           bounds=(math.log(grid[j - 1]), math.log(grid[j + 1])), method="bounded",
                           options={"xatol": 1e-12})
    assert result["peak_sensitivity"] == pytest.approx(-best.fun, rel=1e-6)
    assert result["peak_sensitivity_frequency"] == pytest.approx(math.exp(best.x), rel=1e-3)
