"""Sampled-loop margins and delays against closed forms, at and near the Nyquist frequency.

The loop ``L(z) = k T / (z - 1) z^-d`` (a ZOH-sampled integrator ``1/s`` under a
gain ``k``, ``d`` samples of delay) has every margin in closed form. With
``z = e^{j theta}``, ``theta = 2 pi f T``:

- ``|z - 1| = 2 sin(theta / 2)`` and ``arg 1/(z - 1) = -(pi + theta) / 2``, so the
  phase of ``L`` is ``-pi/2 - theta/2 - d theta``;
- without delay that phase reaches ``-pi`` only at ``theta = pi``: the Nyquist
  point ``z = -1`` is the only phase crossover, ``L(-1) = -k T / 2``, so the
  upper gain margin is ``2 / (k T)`` exactly; the gain crossover is at
  ``theta_c = 2 asin(k T / 2)`` with phase margin ``pi/2 - theta_c / 2``;
  ``|S| = |z - 1| / |z - 1 + k T|`` is largest at ``z = -1``: ``2 / (2 - k T)``;
  ``|T| = k T / |z - (1 - k T)|`` is largest at ``z = -1`` when ``k T > 1``;
- with ``d`` samples of delay the phase crossovers are at ``theta = (2 n + 1) pi /
  (2 d + 1)``, ``n = 0, 1, ...`` (``theta = pi`` among them when ``d`` is even),
  where ``|L| = k T / (2 sin(theta / 2))``;
- the closed loop's poles are the roots of ``z^d (z - 1) + k T`` (numpy's
  companion-matrix ``roots``, an independent computation of the state-space
  eigenvalues).

Sample rates 2.5, 3, 7 and 8 kHz as the issue asks (at 10 kHz rounding once hid a
Nyquist point never taken as a crossover), and ``k T`` up to 1.99, where the gain
crossover sits at 94 % of Nyquist. Tolerances 1e-9 relative: the crossings are
refined by regula falsi to 1e-12 in log frequency and the response is exact, so
nothing but rounding separates the two sides (a 1 % tolerance would hide a grid
one point short).
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from ambdesign.control import sampled_loop
from ambdesign.control.margins import Factor, Loop, margins
from ambdesign.lti import StateSpace

RATES = [2500.0, 3000.0, 7000.0, 8000.0]
#: An analysis grid of the kind the designs use, ending well below every Nyquist frequency.
GRID = np.geomspace(1.0, 1000.0, 300)


def _loop(kT: float, fs: float, delay: int) -> Loop:
    """``k T / (z - 1) z^-d`` as one discrete factor (A = 1, B = 1, C = k T)."""
    f = Factor.from_matrices(np.ones((1, 1)), np.ones((1, 1)), np.full((1, 1), kT), 0.0)
    return Loop((f,), dt=1.0 / fs, delay=delay)


@pytest.mark.parametrize("fs", RATES)
@pytest.mark.parametrize("kT", [0.2, 1.0, 1.5, 1.9, 1.99])
def test_only_phase_crossover_at_nyquist(fs: float, kT: float) -> None:
    m = margins(_loop(kT, fs, 0), GRID).one()
    theta_c = 2 * math.asin(kT / 2)
    assert m["gain_margin_upper"] == pytest.approx(2 / kT, rel=1e-12)
    assert m["upper_frequency"] == pytest.approx(fs / 2, rel=1e-12)  # 0.5 / dt, to rounding
    assert m["gain_margin_lower"] == 0.0  # no phase crossover below gain 1
    assert m["crossover"] == pytest.approx(theta_c * fs / (2 * math.pi), rel=1e-9)
    assert m["phase_margin"] == pytest.approx(math.pi / 2 - theta_c / 2, rel=1e-9)
    assert m["delay_margin"] == pytest.approx(m["phase_margin"] / (2 * math.pi * m["crossover"]), rel=1e-12)
    assert m["peak_sensitivity"] == pytest.approx(2 / (2 - kT), rel=1e-9)
    assert m["peak_sensitivity_frequency"] == pytest.approx(fs / 2, rel=1e-6)
    if kT > 1:
        assert m["peak_complementary_sensitivity"] == pytest.approx(kT / (2 - kT), rel=1e-9)


@pytest.mark.parametrize("fs", RATES)
@pytest.mark.parametrize("delay", [1, 2, 3])
def test_delayed_integrator_phase_crossovers(fs: float, delay: int) -> None:
    kT = 0.1
    m = margins(_loop(kT, fs, delay), GRID).one()
    thetas = [(2 * n + 1) * math.pi / (2 * delay + 1) for n in range(delay + 1)]
    gains = [2 * math.sin(t / 2) / kT for t in thetas]  # the factor that puts a pole on |z| = 1 there
    j = int(np.argmin(gains))
    assert m["gain_margin_upper"] == pytest.approx(gains[j], rel=1e-9)
    assert m["upper_frequency"] == pytest.approx(thetas[j] * fs / (2 * math.pi), rel=1e-9)
    # one more sample of delay than the loop has: the phase margin shrinks by theta_c
    theta_c = 2 * math.asin(kT / 2)
    assert m["phase_margin"] == pytest.approx(math.pi / 2 - theta_c / 2 - delay * theta_c, rel=1e-9)


@pytest.mark.parametrize("fs", RATES)
@pytest.mark.parametrize("delay", [0, 1, 2, 3])
def test_delay_line_poles_are_the_roots_of_the_characteristic_polynomial(fs: float, delay: int) -> None:
    """evaluate_stack on the integrator plant: poles = roots of z^d (z - 1) + k T (and 0 of K's state)."""
    kT = 0.3
    T = 1.0 / fs
    k = kT / T
    plant = (np.zeros((1, 1, 1)), np.ones((1, 1, 1)), np.ones((1, 1, 1)))  # 1/s: ZOH gives T / (z - 1)
    # K(z) = k with one inert state (a pole at z = 0 that nothing reaches)
    K = (np.zeros((1, 1, 1)), np.zeros((1, 1, 1)), np.zeros((1, 1, 1)), np.full((1, 1, 1), k))
    radius, poles, _, _ = sampled_loop.evaluate_stack(plant, K, dt=T, delay=delay, frequency=GRID)
    # z^d (z - 1) + k T: the coefficients of z^(d+1) - z^d, plus k T in the constant term
    expected = np.roots(np.polyadd(np.polymul([1.0, -1.0], [1.0] + [0.0] * delay), [kT]))
    ours = poles[0][np.abs(poles[0]) > 1e-12]
    assert ours.size == expected.size
    np.testing.assert_allclose(np.sort_complex(ours), np.sort_complex(expected), rtol=1e-9, atol=1e-12)
    assert radius[0] == pytest.approx(np.max(np.abs(expected)), rel=1e-9)


@pytest.mark.parametrize("delay", [2, 3])
def test_with_delay_is_z_to_the_minus_d(delay: int) -> None:
    """The simulation's delay line against python-control's z^-d in series, on the unit circle."""
    T = 1e-4
    K = StateSpace(np.array([[0.5, 0.1], [0.0, 0.2]]), np.array([[1.0], [0.3]]), np.array([[0.7, -1.1]]),
                   np.array([[0.4]]), dt=T)
    ours = sampled_loop.with_delay(K, delay)
    ref = ct.ss(K.A, K.B, K.C, K.D, T) * ct.tf([1.0], [1.0] + [0.0] * delay, T)
    z = np.exp(2j * np.pi * np.geomspace(1.0, 4999.0, 50) * T)
    np.testing.assert_allclose(ours.evaluate(z), np.asarray(ref(z)).ravel(), rtol=1e-12)
    # and at DC: the delay changes no gain
    assert ours.evaluate(np.array([1.0 + 0j]))[0] == pytest.approx(K.evaluate(np.array([1.0 + 0j]))[0])
    # with_delay is the stacked delay line on a stack of one: a stack of two controllers, the second
    # another one, each against its own python-control reference
    K2 = StateSpace(np.array([[-0.3, 0.0], [0.6, 0.1]]), np.array([[0.2], [-1.0]]), np.array([[1.5, 0.4]]),
                    np.array([[-0.2]]), dt=T)
    A, B, C, D = sampled_loop.delay_line(np.stack([K.A, K2.A]), np.stack([K.B, K2.B]), np.stack([K.C, K2.C]),
                                         np.stack([K.D, K2.D]), delay)
    for i, Ki in enumerate((K, K2)):
        refi = ct.ss(Ki.A, Ki.B, Ki.C, Ki.D, T) * ct.tf([1.0], [1.0] + [0.0] * delay, T)
        stacked = StateSpace(A[i], B[i], C[i], D[i], dt=T)
        np.testing.assert_allclose(stacked.evaluate(z), np.asarray(refi(z)).ravel(), rtol=1e-12)
