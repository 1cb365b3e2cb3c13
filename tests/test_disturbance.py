"""Dynamic axial stiffness (ambdesign.timedomain.disturbance).

Closed forms, limits, sine dwell, the paper's Fig. 13.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign.analyses import Results
from ambdesign.axial.plant import physics_plant
from ambdesign.cli.app import app
from ambdesign.lti import tf2ss
from ambdesign.model import Design
from ambdesign.timedomain import disturbance

M, K_I, K_TOT = 0.2, 16.25, 121_000.0


@pytest.fixture(scope="module")
def results(fan_design: Design) -> Results:
    return Results(fan_design)


@pytest.fixture(scope="module")
def result(fan_design: Design, results: Results) -> disturbance.DisturbanceResult:
    return results["disturbance"]


def test_closed_form_with_a_pd_controller() -> None:
    """k(s) = m s^2 - (k_s + k_p) - k_i K(s) for G = -k_i / (m s^2 - k) (module docstring)."""
    G = physics_plant(M, K_I, K_TOT)
    kp, kd, tf = -2.0e4, -20.0, 1e-5  # K = (kp + kd s)/(tf s + 1), negative: G(0) > 0 here
    K = tf2ss([kd, kp], [tf, 1.0])
    f = np.geomspace(1.0, 5e3, 50)
    s = 2j * np.pi * f
    expected = M * s**2 - K_TOT - K_I * (kp + kd * s) / (tf * s + 1.0)
    got = disturbance.dynamic_stiffness(G, K, K_I, f)
    assert np.allclose(got, expected, rtol=1e-9)
    assert not disturbance.has_integrator(K)


def test_low_frequency_stiffness_is_k_i_times_the_controller(result: disturbance.DisturbanceResult,
                                                               results: Results) -> None:
    """Far below crossover |KG| >> 1 and k -> k_i |K|: the plant drops out; the integrator gives 1/f."""
    K = results["controller"].controller
    f = np.array([0.01, 0.1])
    k = np.abs(disturbance.dynamic_stiffness(results["plant"].nominal, K, result.current_gain, f))
    assert k == pytest.approx(result.current_gain * np.abs(K.freqresp(f)), rel=2e-3)
    assert k[0] / k[1] == pytest.approx(10.0, rel=2e-3)  # slope -1: unbounded at DC
    assert result.static_unbounded
    assert disturbance.has_integrator(K)


def test_high_frequency_stiffness_is_the_inertia(results: Results) -> None:
    """Far above crossover k -> -k_i / G = m w^2 + k for the physics plant."""
    K = results["controller"].controller
    f = np.array([2e4, 5e4])
    G = physics_plant(M, K_I, K_TOT)
    k = np.abs(disturbance.dynamic_stiffness(G, K, K_I, f))
    w = 2 * np.pi * f
    assert k == pytest.approx(M * w**2 + K_TOT, rel=0.03)


def test_static_and_minimum(result: disturbance.DisturbanceResult) -> None:
    assert result.static_frequency == disturbance.STATIC_FREQUENCY == 1.0
    i = int(np.argmin(result.stiffness))
    assert result.minimum_stiffness == result.stiffness[i]
    assert result.minimum_frequency == result.frequency[i]
    # the stated 1 Hz value lies on the curve (the curve starts at 1 Hz for the fan)
    assert result.static_stiffness == pytest.approx(result.stiffness[0], rel=1e-9)
    # below paper_stiffness_frequency the stiffness exceeds 1e7 N/m (log-log interpolated crossing)
    f_p = result.paper_stiffness_frequency
    assert f_p is not None
    assert result.static_stiffness * disturbance.STATIC_FREQUENCY / f_p == pytest.approx(1e7, rel=0.01)


def test_crossing_frequency() -> None:
    f = np.geomspace(0.1, 100.0, 301)
    k = 1e7 / f + f**2  # 1/f then rising
    fc = disturbance.crossing_frequency(f, k, 2e6)
    assert fc == pytest.approx(5.0, rel=1e-3)
    assert disturbance.crossing_frequency(f, k, 1e12) is None


def test_speed_does_not_enter(fan_design: Design, result: disturbance.DisturbanceResult) -> None:
    """No gyroscopic coupling in the axial loop: the same curve at 0, 2000 and 4000 rpm."""
    rpm = 2 * np.pi / 60
    assert result.speeds == pytest.approx((0.0, 2000 * rpm, 4000 * rpm))
    assert result.speed_dependent is False
    faster = dataclasses.replace(
        fan_design,
        rotor=dataclasses.replace(fan_design.rotor, rated_speed=2 * fan_design.rotor.rated_speed),
        analysis=dataclasses.replace(fan_design.analysis, disturbance_speeds=(8000 * rpm,)),
    )
    other = Results(faster)["disturbance"]
    assert np.array_equal(other.stiffness, result.stiffness)


def _stiffness_by_hand(results: Results, frequency: np.ndarray) -> np.ndarray:
    """|k(j w)| = |k_i (1 + K G) / G| evaluated here: K and G from their state-space matrices by a
    linear solve per frequency (not through lti.freqresp or feedback_negative)."""

    def response(sys: object, s: complex) -> complex:
        A, B, C, D = (np.asarray(getattr(sys, n), dtype=float) for n in "ABCD")
        return complex((C @ np.linalg.solve(s * np.eye(len(A)) - A, B) + D)[0, 0])

    K = results["controller"].controller
    G = results["plant"].nominal
    k_i = float(results["actuator"].current_gain)
    out = []
    for f in frequency:
        s = 2j * np.pi * f
        g, k = response(G, s), response(K, s)
        out.append(abs(k_i * (1 + k * g) / g))
    return np.array(out)


def test_fan_against_the_paper(results: Results, result: disturbance.DisturbanceResult) -> None:
    """Paper sec. 5: "static axial stiffness is greater than 10^7 N/m" -- only below 0.73 Hz here.

    The expected numbers are k = -k_i / T_d, T_d = G / (1 + K G), evaluated independently
    (``_stiffness_by_hand``); ambdesign gave 7.33e6 N/m at 1 Hz, 1e7 N/m at 0.733 Hz and a minimum
    of 2.63e5 N/m near 52 Hz when this test was written.
    """
    from scipy.optimize import brentq

    (at_1hz,) = _stiffness_by_hand(results, np.array([1.0]))
    assert result.static_frequency == 1.0
    assert result.static_stiffness == pytest.approx(at_1hz, rel=1e-6)
    assert result.static_stiffness < 1e7  # the paper's claim holds only below 1 Hz
    crossing = brentq(lambda f: _stiffness_by_hand(results, np.array([f]))[0] - 1e7, 1e-3, 1.0, xtol=1e-9)
    assert result.paper_stiffness_frequency == pytest.approx(crossing, rel=2e-3)  # log interpolation
    grid = result.frequency
    by_hand = _stiffness_by_hand(results, grid)
    np.testing.assert_allclose(result.stiffness, by_hand, rtol=1e-6)
    assert result.minimum_stiffness == pytest.approx(by_hand.min(), rel=1e-6)
    assert result.minimum_frequency == grid[np.argmin(by_hand)]


def test_sine_dwell_matches_the_frequency_response(fan_design: Design, results: Results) -> None:
    """The nonlinear time simulation's first harmonic against |k(jw)| on the same plant: within 2 %."""
    check = disturbance.sine_dwell(fan_design, results, (50.0, 200.0), periods=3, settle=0.04)
    assert np.all(np.abs(check.relative_error) < 0.02)
    # in fact far closer: the injected 10 mA is a small signal
    assert np.all(np.abs(check.relative_error) < 1e-4)


@pytest.mark.slow
def test_sine_dwell_with_coil_lag(fan_design: Design) -> None:
    design = dataclasses.replace(
        fan_design, active_bearing=dataclasses.replace(fan_design.active_bearing, coil_inductance=2 / 942)
    )
    check = disturbance.sine_dwell(design, Results(design), (20.0, 100.0))
    assert np.all(np.abs(check.relative_error) < 0.02)


def test_equilibrium_state_holds_the_current(results: Results) -> None:
    K = results["controller"].controller
    x = disturbance.equilibrium_state(K, 0.3)
    assert np.allclose(K.A @ x, 0.0, atol=1e-9 * np.abs(K.A).max() * np.abs(x).max())
    assert float(-(K.C @ x)[0]) == pytest.approx(0.3, rel=1e-9)


def test_plot_stiffness_draws_the_data(result: disturbance.DisturbanceResult) -> None:
    from ambdesign.plots.simulate import plot_stiffness

    fig = plot_stiffness(result)
    ax = fig.axes[0]
    curve = next(ln for ln in ax.get_lines() if str(ln.get_label()).startswith("design plant"))
    assert np.allclose(curve.get_xdata(), result.frequency)
    assert np.allclose(curve.get_ydata(), result.stiffness)
    assert "rpm" in str(curve.get_label())
    assert "[Hz]" in ax.get_xlabel()
    assert "[N/m]" in ax.get_ylabel()


def test_gate_static_stiffness(fan_design: Design, results: Results,
                               result: disturbance.DisturbanceResult) -> None:
    from ambdesign.gates import evaluate

    (g,) = evaluate(fan_design, results, only={"static-stiffness"})
    assert g.value == result.static_stiffness
    assert g.limit == 1e7
    assert g.severity == "warning"
    assert "unbounded" in g.explanation


def test_cli_disturbance_json() -> None:
    res = CliRunner().invoke(app, ["simulate", "disturbance", "--no-dwell", "--json", "-"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["sine_dwell"] is None
    assert out["disturbance"]["static_unbounded"] is True
    assert out["gates"][0]["id"] == "static-stiffness"
