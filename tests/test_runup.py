"""Steady unbalance response (ambdesign.rotor.unbalance), run-up through resonance.

Run-up: ambdesign.rotor.runup.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign.analyses import Results
from ambdesign.cli.app import app
from ambdesign.gates import evaluate
from ambdesign.magnets.bearings import totals
from ambdesign.model import Design, GateConfig, RunUp
from ambdesign.rotor import bounds, runup, unbalance
from ambdesign.rotor.rigid import assemble
from runup_reference import ramp_rhs

RPM = 60 / (2 * np.pi)


def with_rotor(design: Design, **kw: float) -> Design:
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, **kw))


def model_of(design: Design):
    return assemble(design, totals(design))


# --- steady unbalance response -------------------------------------------------------------


def test_undamped_radial_response_is_eq_1(fan_fixed: Design) -> None:
    d = with_rotor(fan_fixed, damping_ratio=0.0)
    b = totals(d)
    w = np.linspace(10.0, 600.0, 97)
    u = unbalance.steady_response(model_of(d), w)
    expected = [bounds.unbalance_amplitude(d.rotor, b.radial_stiffness, x) for x in w]
    np.testing.assert_allclose(np.abs(u[:, 0]), expected, rtol=1e-10)


def test_undamped_tilt_response_resonates_at_the_forward_crossing(fan_fixed: Design) -> None:
    """The unbalance moment drives the forward whirl: |theta| = m e W^2 L / |K - (I_t - I_a) W^2|."""
    d = with_rotor(fan_fixed, damping_ratio=0.0)
    r = d.rotor
    b = totals(d)
    K = b.tilt_stiffness - bounds.tilt_stability_bound(r)
    w = np.linspace(10.0, 600.0, 97)
    u = unbalance.steady_response(model_of(d), w)
    expected = (
        r.mass
        * r.eccentricity
        * w**2
        * r.cg_to_pivot
        / np.abs(K - (r.inertia_transverse - r.inertia_polar) * w**2)
    )
    np.testing.assert_allclose(np.abs(u[:, 1]), expected, rtol=1e-10)


def test_unbalance_analysis_and_gate_for_the_fan(fan_fixed: Design) -> None:
    res = Results(fan_fixed)
    u = res["unbalance"]
    # the spec's clearances: bearing II's radial air gap at both ends of its stacks' overlap
    assert u.plane_names == ("II bottom", "II top")
    # one transient band, around the forward tilt critical speed (3,201 rpm)
    (band,) = u.excluded
    assert band[0] < 3201 / RPM < band[1]
    assert u.worst == pytest.approx(u.at_rated)
    # at rated speed: |U_r + z U_phi| of the steady response at each plane's height
    U = unbalance.steady_response(model_of(fan_fixed), np.array([fan_fixed.rotor.rated_speed]))[0]
    np.testing.assert_allclose(u.rated_displacement, np.abs(U[0] + np.array(u.plane_z) * U[1]), rtol=1e-12)
    assert u.at_rated == u.rated_displacement.max()
    (g,) = evaluate(fan_fixed, res, only={"unbalance-amplitude"})
    assert g.passed
    assert g.limit == pytest.approx(0.25e-3)  # half the paper's 0.5 mm gap (sec. 2)


def test_unbalance_gate_fails_when_the_limit_shrinks(fan_fixed: Design) -> None:
    d = with_rotor(fan_fixed, vibration_limit=0.1e-3)  # planes' limits 0.1 / 0.5 of 0.5 mm: 100 um < 116 um
    (g,) = evaluate(d, Results(d), only={"unbalance-amplitude"})
    assert not g.passed


def test_plot_unbalance_draws_the_planes(fan_fixed: Design) -> None:
    from ambdesign.plots.rotor import plot_unbalance

    u = Results(fan_fixed)["unbalance"]
    ax = plot_unbalance(u).axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    np.testing.assert_allclose(lines["plane II top (z = 28.1 mm)"].get_ydata(), u.displacement[:, 1] * 1e6)
    np.testing.assert_allclose(lines["limit 250 um"].get_ydata(), [250.0, 250.0])


# --- the integrator ----------------------------------------------------------------------------


@pytest.mark.parametrize("rpm", [1500.0, 3000.0, 3201.0, 4000.0])
def test_constant_speed_reproduces_the_steady_response(fan_fixed: Design, rpm: float) -> None:
    model = model_of(fan_fixed)
    w = rpm / RPM
    traj = runup.constant_speed(model, w, 3.0, steps=3000)
    steady = unbalance.plane_amplitudes(model, unbalance.steady_response(model, np.array([w])))[0]
    tail = traj.displacement[0, -500:]
    np.testing.assert_allclose(tail.max(axis=0), steady, rtol=1e-2)
    np.testing.assert_allclose(tail.min(axis=0), steady, rtol=1e-2)


def _rk45_peak(design: Design, alpha: float) -> tuple[float, float]:
    """Reference: the real 4-DOF equations with the alpha G q term, scipy's RK45, dense sampling.

    Peaks of the radial displacement at the model's two clearance planes."""
    from scipy.integrate import solve_ivp

    model = model_of(design)
    r = design.rotor
    rhs = ramp_rhs(model, r, alpha)

    t_end = r.rated_speed / alpha
    t = np.linspace(0, t_end, 40_000)
    sol = solve_ivp(rhs, (0, t_end), np.zeros(8), t_eval=t, rtol=1e-9, atol=1e-13, method="RK45")
    x, y, tx, ty = sol.y[:4]
    z0, z1 = (p.z for p in model.planes)
    return (
        float(np.abs(x + 1j * y + z0 * (ty - 1j * tx)).max()),
        float(np.abs(x + 1j * y + z1 * (ty - 1j * tx)).max()),
    )


@pytest.mark.slow
def test_runup_matches_an_rk45_reference(fan_fixed: Design) -> None:
    alpha = 300.0
    traj = runup.simulate(model_of(fan_fixed), np.array([alpha]), fan_fixed.rotor.rated_speed)
    ramp = traj.time[0] <= fan_fixed.rotor.rated_speed / alpha + 1e-12
    peak_o, peak_cg = traj.displacement[0, ramp].max(axis=0)
    ref_o, ref_cg = _rk45_peak(fan_fixed, alpha)
    assert peak_o == pytest.approx(ref_o, rel=1e-2)
    assert peak_cg == pytest.approx(ref_cg, rel=1e-2)


def test_runup_converges_in_the_number_of_steps(fan_fixed: Design) -> None:
    model = model_of(fan_fixed)
    acc = np.array([30.0, 1000.0])
    coarse = runup.peak_displacement(runup.plan(model, fan_fixed.rotor.rated_speed, steps=300), acc)
    fine = runup.peak_displacement(runup.plan(model, fan_fixed.rotor.rated_speed, steps=2400), acc)
    np.testing.assert_allclose(coarse, fine, rtol=1e-3)


def test_batched_accelerations_equal_single_runs(fan_fixed: Design) -> None:
    model = model_of(fan_fixed)
    pl = runup.plan(model, fan_fixed.rotor.rated_speed)
    acc = np.array([50.0, 400.0, 5000.0])
    batch = runup.peak_displacement(pl, acc)
    single = [runup.peak_displacement(pl, np.array([a]))[0] for a in acc]
    np.testing.assert_allclose(batch, single, rtol=1e-12)


def test_rejects_non_positive_acceleration(fan_fixed: Design) -> None:
    from ambdesign.errors import DesignError

    with pytest.raises(DesignError, match="accelerations > 0"):
        runup.simulate(model_of(fan_fixed), np.array([0.0]), fan_fixed.rotor.rated_speed)


# --- minimum acceleration ---------------------------------------------------------------------


def _min_acc(design: Design, limit: float) -> runup.MinimumAcceleration:
    return runup.minimum_acceleration(model_of(design), limit, rated_speed=design.rotor.rated_speed)


def test_minimum_acceleration_brackets_the_limit(fan_fixed: Design) -> None:
    model = model_of(fan_fixed)
    pl = runup.plan(model, fan_fixed.rotor.rated_speed)
    m = runup.minimum_acceleration(pl, 0.5e-3)
    assert 100 < m.acceleration < 5000
    assert m.maximum == math.inf
    lo, hi = m.bracket
    assert hi / lo - 1 < 5e-3
    peaks = runup.peak_displacement(pl, np.array([lo, hi]))
    assert peaks[0] > 0.5e-3 >= peaks[1]


def test_minimum_acceleration_falls_when_damping_grows(fan_fixed: Design) -> None:
    a = [_min_acc(with_rotor(fan_fixed, damping_ratio=z), 0.5e-3).acceleration for z in (0.02, 0.03, 0.05)]
    assert a[0] > a[1] > a[2]


def test_minimum_acceleration_falls_when_the_limit_grows(fan_fixed: Design) -> None:
    a = [_min_acc(fan_fixed, lim).acceleration for lim in (0.5e-3, 0.6e-3, 0.8e-3)]
    assert a[0] > a[1] > a[2]


def test_minimum_acceleration_limits(fan_fixed: Design) -> None:
    # below the steady amplitude at rated speed nothing helps
    assert _min_acc(fan_fixed, 0.2e-3).acceleration == math.inf
    # a stiff tilt (no crossing below rated) needs no acceleration at all
    pbs = (
        dataclasses.replace(
            fan_fixed.passive_bearings[0],
            stated=dataclasses.replace(fan_fixed.passive_bearings[0].stated, tilt_stiffness=120.0),
        ),
        fan_fixed.passive_bearings[1],
    )
    stiff = dataclasses.replace(fan_fixed, passive_bearings=pbs)
    assert _min_acc(stiff, 0.5e-3).acceleration == 0.0


def test_window_of_accelerations(fan_fixed: Design) -> None:
    """At 0.4 mm a slow start fails at the tilt resonance and a very fast one rings near rated."""
    m = _min_acc(fan_fixed, 0.4e-3)
    assert math.isfinite(m.acceleration)
    assert math.isfinite(m.maximum)
    assert m.acceleration < m.maximum


# --- analysis, gate, CLI, plot -----------------------------------------------------------------


def test_runup_analysis_and_gate_for_the_fan(fan_fixed: Design) -> None:
    res = Results(fan_fixed)
    r = res["runup"]
    assert r.acceleration == fan_fixed.runup.acceleration
    assert r.limit == pytest.approx(0.5e-3)  # bearing II's radial air gap, the paper's 0.5 mm
    assert r.peak_plane == "II top"  # the higher end: the tilt's lever arm is longer there
    # past the 3,201 rpm forward tilt resonance: the peak lags the crossing in a fast sweep
    assert 3201 < r.peak_speed * RPM < 4000
    (g,) = evaluate(fan_fixed, res, only={"runup-amplitude"})
    assert g.value == r.peak_displacement
    assert g.passed == (r.acceleration >= r.minimum.acceleration)
    assert not g.passed  # the bundled 700 rad/s^2 is below the ~1,400 rad/s^2 minimum at bearing II
    json.dumps(r.to_dict())
    # a slow run-up (100 rad/s^2) peaks closer to the resonance, higher, and fails the gate
    slow = dataclasses.replace(fan_fixed, runup=RunUp(acceleration=100.0))
    res_slow = Results(slow)
    rs = res_slow["runup"]
    assert 2900 < rs.peak_speed * RPM < 3500
    assert rs.peak_speed < r.peak_speed
    assert rs.peak_displacement > r.peak_displacement
    (gs,) = evaluate(slow, res_slow, only={"runup-amplitude"})
    assert gs.value == rs.peak_displacement
    assert not gs.passed
    assert gs.severity == "error"


def test_motor_torque_gives_the_acceleration(fan_fixed: Design) -> None:
    d = dataclasses.replace(fan_fixed, runup=RunUp(motor_torque=0.14))
    r = Results(d)["runup"]
    assert r.acceleration == pytest.approx(0.14 / fan_fixed.rotor.inertia_polar)
    assert r.acceleration_source == "motor_torque / inertia_polar"


def test_gate_limit_override_drives_the_search(fan_fixed: Design) -> None:
    d = dataclasses.replace(fan_fixed, gates={"runup-amplitude": GateConfig(limit=0.6e-3)})
    r = Results(d)["runup"]
    assert r.limit == 0.6e-3
    assert r.minimum.limit == 0.6e-3


def test_no_runup_section_fails_the_gate_when_a_resonance_is_passed(fan_fixed: Design) -> None:
    d = dataclasses.replace(fan_fixed, runup=None)
    (g,) = evaluate(d, Results(d), only={"runup-amplitude"})
    assert not g.passed
    assert "no runup acceleration" in g.explanation


def test_cli_runup(tmp_path: Path, fan_fixed_path: Path) -> None:
    runner = CliRunner()
    res = runner.invoke(app, ["runup", str(fan_fixed_path), "--plot", str(tmp_path / "r.png")])
    assert res.exit_code == 1, res.output  # the bundled 700 rad/s^2 is below the ~1,400 rad/s^2 minimum
    assert "minimum acceleration" in res.output
    assert (tmp_path / "r.png").stat().st_size > 10_000
    res = runner.invoke(app, ["runup", str(fan_fixed_path), "--acceleration", "100", "--json", "-"])
    assert res.exit_code == 1, res.output  # too slow: the run-up amplitude gate fails
    data = json.loads(res.stdout)
    assert data["runup"]["acceleration"] == 100.0
    assert not data["gates"][0]["passed"]
    res = runner.invoke(app, ["runup", str(fan_fixed_path), "--acceleration", "20000 rpm/s", "--json", "-"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["runup"]["acceleration"] == pytest.approx(20000 / RPM)
    assert data["gates"][0]["passed"]


def test_cli_unbalance(tmp_path: Path, fan_fixed_path: Path) -> None:
    res = CliRunner().invoke(app, ["unbalance", str(fan_fixed_path), "--plot", str(tmp_path / "u.svg")])
    assert res.exit_code == 0, res.output
    assert "transient resonance band" in res.output
    assert (tmp_path / "u.svg").exists()


def test_plot_runup_draws_the_envelope(fan_fixed: Design) -> None:
    from ambdesign.plots.rotor import plot_runup

    r = Results(fan_fixed)["runup"]
    ax = plot_runup(r).axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    np.testing.assert_allclose(lines["plane II top"].get_ydata(), r.displacement[:, 1] * 1e6)
    assert ax.get_xlabel() == "time [s]"
