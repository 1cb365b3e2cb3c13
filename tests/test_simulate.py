"""Lift-off simulation (ambdesign.timedomain.liftoff): closed forms, invariants, the paper's Figures 11-12."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign.analyses import Results
from ambdesign.cli.app import app, main
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace
from ambdesign.model import Design, LiftOff
from ambdesign.timedomain import integrator, sampled
from ambdesign.timedomain import liftoff as simulate

#: the identified model's pole at 942 rad/s read as the coil's R/L (R = 2 ohm): L = R / 942 [H]
COIL_LAG_INDUCTANCE = 2.0 / 942.0


def _with_active(design: Design, **changes: float) -> Design:
    return dataclasses.replace(design, active_bearing=dataclasses.replace(design.active_bearing, **changes))


@pytest.fixture(scope="module")
def fan_no_lag(fan_design: Design) -> Design:
    """The fan with a current-driven coil (no inductance)."""
    return _with_active(fan_design, coil_inductance=0.0)


@pytest.fixture(scope="module")
def fan_lag(fan_design: Design) -> Design:
    """The fan with the coil lag of the identified model (L/R = 1/942 s)."""
    return _with_active(fan_design, coil_inductance=COIL_LAG_INDUCTANCE)


@pytest.fixture(scope="module")
def balanced(fan_design: Design) -> Design:
    """The fan with bearing I's force trimmed so that zero current holds the nominal gap."""
    net = Results(fan_design)["budget"].net_force_zero_current
    b = fan_design.passive_bearings[0]
    assert b.stated is not None
    stated = dataclasses.replace(b.stated, axial_force=b.stated.axial_force - net)
    trimmed = dataclasses.replace(b, stated=stated)
    return dataclasses.replace(fan_design, passive_bearings=(trimmed, *fan_design.passive_bearings[1:]))


@pytest.fixture(scope="module")
def lag_results(fan_lag: Design) -> Results:
    return Results(fan_lag)


@pytest.fixture(scope="module")
def lag_liftoff(fan_lag: Design, lag_results: Results) -> simulate.LiftOffResult:
    return simulate.liftoff(fan_lag, lag_results)


@pytest.fixture(scope="module")
def lag_liftoff_continuous(fan_lag: Design, lag_results: Results) -> simulate.LiftOffResult:
    return simulate.liftoff(fan_lag, lag_results, mode="continuous")


def lag_liftoff_design_active(results: Results):  # type: ignore[no-untyped-def]
    return results.design.active_bearing


def _static_controller(gain: float) -> StateSpace:
    """u = -gain y, no states (a stand-in for closed forms)."""
    return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.full((1, 1), gain))


# --------------------------------------------------------------------------- closed forms


def test_reference_is_critically_damped_second_order() -> None:
    tau, start, target = 0.04, 0.5e-3, 0.2e-3
    t = np.linspace(0.0, 1.0, 20001)
    ref = integrator.reference_gap(t, start=start, target=target, time_constant=tau)
    assert ref[0] == pytest.approx(start, abs=1e-15)
    assert ref[-1] == pytest.approx(target, rel=1e-9)
    slope = np.gradient(ref, t)
    assert abs(slope[0]) < 1e-3 * abs(target - start) / tau  # zero initial rate
    assert np.all(np.diff(ref) <= 0)  # monotonic: critically damped, no overshoot
    # 2 % band: the root of (1 + x) exp(-x) = 0.02, x = 5.8339
    from scipy.optimize import brentq

    x = brentq(lambda x: (1 + x) * math.exp(-x) - 0.02, 1.0, 20.0, xtol=1e-12)
    ts = integrator.settling_time(t, ref, start=start, target=target, band=0.02)
    assert ts == pytest.approx(x * tau, abs=t[1])  # to one sample of the grid
    step = integrator.reference_gap(t, start=start, target=target, time_constant=0.0)
    assert step[0] == start
    assert np.all(step[1:] == target)


def test_settling_and_overshoot_on_known_signals() -> None:
    t = np.linspace(0.0, 1.0, 1001)
    value = 1.0 - np.exp(-t / 0.1) * np.cos(30 * t)
    ts = integrator.settling_time(t, value, start=0.0, target=1.0, band=0.02)
    assert np.all(np.abs(value[t >= ts] - 1.0) <= 0.02)
    assert abs(value[t < ts][-1] - 1.0) > 0.02
    assert integrator.overshoot(value, start=0.0, target=1.0) == pytest.approx(np.max(value) - 1.0)
    # a sustained oscillation inside the band at the last sample is not settled
    osc = 1.0 + 0.5 * np.sin(2 * np.pi * 7.3 * t)
    osc[-1] = 1.0
    assert integrator.settling_time(t, osc, start=0.0, target=1.0, band=0.02) == math.inf


def test_coil_current_follows_the_command_with_its_time_constant(fan_no_lag: Design) -> None:
    """Voltage-mode drive: i = i_c (1 - exp(-t R/L)); with a supply voltage the slew is capped."""
    results = Results(fan_no_lag)
    dyn = integrator.axial_dynamics(fan_no_lag, results)
    pull = integrator.pull_law(fan_no_lag.active_bearing)
    L, R = 5e-3, 2.0
    amp = integrator.Amplifier(current_limit=3.0, coil_resistance=R, coil_inductance=L)
    # the rotor stays on its upper stop: 0.5 A of pull is far from enough to lift it off
    r = integrator.simulate_axial(dyn, pull, _static_controller(0.0), amp, start_gap=0.5e-3,
                                target_gap=0.5e-3, time_constant=0.0, duration=0.02,
                                stop_gap=0.5e-3, operating_current=0.5)
    expected = 0.5 * (1.0 - np.exp(-r.time * R / L))
    assert np.max(np.abs(r.current - expected)) < 1e-6
    assert np.all(r.gap == 0.5e-3)
    assert r.lift_off_time is None
    capped = dataclasses.replace(amp, supply_voltage=1.2)
    rc = integrator.simulate_axial(dyn, pull, _static_controller(0.0), capped, start_gap=0.5e-3,
                                 target_gap=0.5e-3, time_constant=0.0, duration=0.02,
                                 stop_gap=0.5e-3, operating_current=0.5)
    # v = R i_c = 1.0 V < 1.2 V: same response; at V = 0.5 V the current ends at V/R
    assert np.max(np.abs(rc.current - expected)) < 1e-6
    low = dataclasses.replace(amp, supply_voltage=0.5)
    rl = integrator.simulate_axial(dyn, pull, _static_controller(0.0), low, start_gap=0.5e-3,
                                 target_gap=0.5e-3, time_constant=0.0, duration=0.05,
                                 stop_gap=0.5e-3, operating_current=0.5)
    assert rl.current[-1] == pytest.approx(0.25, rel=1e-3)


# --------------------------------------------------------------------------- invariants


def test_nonlinear_and_linear_agree_for_small_steps(balanced: Design) -> None:
    """Within 1 % of the step for a 10 um move from the balanced operating point (i = 0)."""
    results = Results(balanced)
    assert abs(results["budget"].steady_current) < 1e-9
    dyn = integrator.axial_dynamics(balanced, results)
    amp = integrator.amplifier(balanced)
    g0 = balanced.active_bearing.nominal_gap
    for mode in ("continuous", "discrete"):
        K = sampled.controller_for(balanced, results, mode=mode)
        if mode == "discrete":  # the physics plant needs the coil lag at 10 kHz (see fan tests)
            amp = integrator.Amplifier(3.0, 2.0, COIL_LAG_INDUCTANCE)
        runs = {}
        for law in ("nonlinear", "linear"):
            runs[law] = integrator.simulate_axial(
                dyn, integrator.pull_law(balanced.active_bearing, law), K, amp,  # type: ignore[arg-type]
                start_gap=g0, target_gap=g0 + 10e-6, time_constant=5e-3, duration=0.06)
        diff = np.max(np.abs(runs["nonlinear"].gap - runs["linear"].gap)) / 10e-6
        assert diff < 0.01, mode
        assert runs["linear"].gap[-1] == pytest.approx(g0 + 10e-6, rel=1e-4)


def test_discrete_matches_continuous_at_the_spec_rate(lag_liftoff: simulate.LiftOffResult,
                                                      lag_liftoff_continuous: simulate.LiftOffResult) -> None:
    d, c = lag_liftoff, lag_liftoff_continuous
    assert d.sample_rate == pytest.approx(10_000.0)
    assert c.sample_rate is None
    travel = d.touchdown_gap - d.nominal_gap
    assert np.max(np.abs(d.gap - c.gap)) / travel < 0.03
    assert d.settling_time == pytest.approx(c.settling_time, rel=0.03)
    assert d.peak_current == pytest.approx(c.peak_current, rel=0.03)
    assert d.steady_current == pytest.approx(c.steady_current, rel=1e-3)


def test_too_slow_a_sample_rate_destabilises(fan_lag: Design, lag_results: Results) -> None:
    """The simulation diverges (limit-cycles) exactly where the sampled loop's radius exceeds 1.

    With the spec's one sample of computation delay the loop needs more than 5 kHz.
    """
    assert fan_lag.controller.delay == 1
    study = simulate.sample_rate_study(fan_lag, lag_results, np.array([1e3, 2e3, 5e3, 1e4]), duration=0.4)
    unstable = study.loop_radius > 1.0
    assert unstable[0]
    assert unstable[1]
    assert unstable[2]
    assert not unstable[3]
    assert np.array_equal(study.settled, ~unstable)
    assert np.all(study.final_error[unstable] > 100 * study.final_error[~unstable].max())
    assert study.lowest_stable_rate == pytest.approx(1e4)
    assert np.array_equal(study.current_ripple > 0.15, unstable)


def test_identified_design_limit_cycles_at_10khz_without_the_coil_lag(fan_no_lag: Design) -> None:
    """Designed on eq. 10, simulated on eq. 6-8 with an ideal current source: 10 kHz is too slow."""
    results = Results(fan_no_lag)
    plant = sampled.simulated_plant(fan_no_lag, results, integrator.amplifier(fan_no_lag))
    K = sampled.controller_for(fan_no_lag, results)
    assert sampled.sampled_loop_radius(plant, K) > 1.0
    r = simulate.liftoff(fan_no_lag, results)
    assert r.saturated_time > 0.01
    assert r.peak_current == pytest.approx(r.current_limit)
    assert r.current_ripple > 1.0
    assert any("limit-cycles" in n for n in r.notes)
    assert any("designed on the identified plant" in n for n in r.notes)
    # the continuous controller lifts it fine
    c = simulate.liftoff(fan_no_lag, results, mode="continuous", duration=0.35)
    assert c.settled
    assert c.saturated_time == 0.0


def test_steady_current_is_the_budget_current(lag_liftoff: simulate.LiftOffResult,
                                              lag_results: Results) -> None:
    """The integrator finds the current the nonlinear budget solves for (no feed-forward).

    At 0.5 s the reference is still 26 nm from the nominal gap (8.6e-5 of the travel), which
    moves the current by 0.2 mA: compare at the simulated gap.
    """
    from ambdesign.axial.budget import steady_current_at

    budget = lag_results["budget"]
    assert lag_liftoff.final_gap == pytest.approx(lag_liftoff.nominal_gap, rel=1e-3)
    at_gap = float(steady_current_at(budget, lag_liftoff_design_active(lag_results), lag_liftoff.final_gap))
    assert lag_liftoff.steady_current == pytest.approx(at_gap, abs=2e-5)
    assert lag_liftoff.steady_current == pytest.approx(budget.steady_current, abs=5e-4)


def test_rotor_rests_on_the_stop_until_the_net_force_lifts_it(fan_lag: Design, lag_results: Results,
                                                              lag_liftoff: simulate.LiftOffResult) -> None:
    r = lag_liftoff
    assert r.stop_side == "upper"
    assert r.rests_on_stop
    assert r.rest_force > 0
    on_stop = r.time < r.lift_off_time
    assert np.all(r.gap[on_stop] == r.touchdown_gap)
    # it leaves when the pull balances the zero-current force at the stop
    from ambdesign.axial import actuator

    k = int(np.searchsorted(r.time, r.lift_off_time)) - 1
    pull = float(actuator.force(fan_lag.active_bearing, r.current[k], r.touchdown_gap))
    dyn = integrator.axial_dynamics(fan_lag, lag_results)
    rest = dyn.passive_force + dyn.passive_instability * (r.touchdown_gap - r.nominal_gap) - dyn.weight
    assert pull == pytest.approx(rest, rel=0.02)


def test_lower_stop_lift_off(fan_lag: Design) -> None:
    """A touchdown gap below the zero-current equilibrium (0.158 mm): the rotor rests on the actuator side."""
    design = dataclasses.replace(fan_lag, liftoff=LiftOff(touchdown_gap=0.1e-3, time_constant=0.02,
                                                           duration=0.3))
    r = simulate.liftoff(design, Results(design))
    assert r.stop_side == "lower"
    assert r.rests_on_stop
    assert r.rest_force < 0
    assert r.settled
    assert np.all(r.gap >= 0.1e-3)


def test_stop_not_where_the_rotor_rests_is_reported(fan_lag: Design) -> None:
    """0.18 mm is above the zero-current equilibrium (0.158 mm): the net force lifts it at once."""
    design = dataclasses.replace(fan_lag, liftoff=LiftOff(touchdown_gap=0.18e-3, time_constant=0.02,
                                                           duration=0.2))
    r = simulate.liftoff(design, Results(design))
    assert not r.rests_on_stop
    assert any("other side" in n for n in r.notes)


def test_current_limit_clips(fan_lag: Design) -> None:
    design = _with_active(fan_lag, current_limit=1.5)
    r = simulate.liftoff(design, Results(design))
    assert r.peak_current == pytest.approx(1.5)
    assert r.peak_command > 1.5
    assert r.saturated_time > 0


def test_sensor_noise_is_seeded(fan_lag: Design, lag_results: Results) -> None:
    a = simulate.liftoff(fan_lag, lag_results, sensor_noise=1e-6, seed=3, duration=0.3)
    b = simulate.liftoff(fan_lag, lag_results, sensor_noise=1e-6, seed=3, duration=0.3)
    c = simulate.liftoff(fan_lag, lag_results, sensor_noise=1e-6, seed=4, duration=0.3)
    assert np.array_equal(a.gap, b.gap)
    assert np.array_equal(a.current, b.current)
    assert not np.array_equal(a.current, c.current)
    quiet = simulate.liftoff(fan_lag, lag_results, duration=0.3)
    assert np.std(a.current[-500:] - quiet.current[-500:]) > 1e-3  # the noise reaches the coil


def test_bad_inputs_raise(fan_lag: Design, lag_results: Results) -> None:
    with pytest.raises(DesignError, match="liftoff section"):
        simulate.liftoff(dataclasses.replace(fan_lag, liftoff=None), lag_results)
    with pytest.raises(DesignError, match="positive sample rate"):
        simulate.liftoff(fan_lag, lag_results, sample_rate=-1.0)
    same = dataclasses.replace(fan_lag, liftoff=LiftOff(0.2e-3, 0.04))
    with pytest.raises(DesignError, match="different from the nominal gap"):
        simulate.liftoff(same, Results(same))


# --------------------------------------------------------------------------- the paper


def test_fan_liftoff_against_the_paper(fan_lag: Design, lag_liftoff: simulate.LiftOffResult) -> None:
    """Paper sec. 5, Fig. 11-12: settles within 0.3 s, peak current < 2.5 A, steady current < 0.1 A.

    The first two reproduce; the steady current does not: Table 1's forces leave 5.1 N for the
    actuator at the nominal gap, 0.30 A (docs/simulate.md).
    """
    from axial_fixtures import eq6_current

    r = lag_liftoff
    assert r.settling_time < 0.3
    assert r.peak_current < 2.5
    # settled at the nominal gap, the current is eq. 6 solved for Table 1's pull less the weight
    # (0.298 A), the static force balance: an independent method
    pull = 49.44 - 21.2 - fan_lag.rotor.mass * 9.80665
    assert r.steady_current == pytest.approx(eq6_current(fan_lag.active_bearing, pull, 0.2e-3), rel=2e-3)
    assert r.overshoot < 0.01


def test_gates_on_the_fan(fan_lag: Design, lag_results: Results,
                          lag_liftoff: simulate.LiftOffResult) -> None:
    from ambdesign.gates import evaluate

    results = Results(fan_lag, overrides={"liftoff": lag_liftoff})
    gates = {g.id: g for g in evaluate(fan_lag, results,
                                       only={"liftoff-settling", "liftoff-peak-current",
                                             "liftoff-steady-current"})}
    assert gates["liftoff-settling"].passed
    assert gates["liftoff-settling"].value == lag_liftoff.settling_time
    assert gates["liftoff-peak-current"].passed
    assert gates["liftoff-peak-current"].limit == pytest.approx(2.5)
    assert not gates["liftoff-steady-current"].passed
    assert gates["liftoff-steady-current"].severity == "warning"
    no_liftoff = dataclasses.replace(fan_lag, liftoff=None)
    (skipped,) = evaluate(no_liftoff, Results(no_liftoff), only={"liftoff-settling"})
    assert skipped.status == "not-run"
    assert "liftoff:" in (skipped.not_run or "")


def test_liftoff_result_is_json_ready(lag_liftoff: simulate.LiftOffResult) -> None:
    from ambdesign.io import dumps_json

    d = json.loads(dumps_json(lag_liftoff.to_dict()))
    assert d["settled"] is True
    assert d["series_stride"] == 3
    assert len(d["time"]) == len(d["gap"]) == len(d["current"]) == 1667
    assert d["time"][1] == pytest.approx(3e-4)


def test_check_path_stays_light() -> None:
    """The lift-off analysis imports neither scipy.integrate nor scipy.linalg."""
    code = (
        "import sys\n"
        "from ambdesign.analyses import Results\n"
        "from ambdesign.cli.common import load_design\n"
        "r = Results(load_design(None))\n"
        "r['liftoff']; r['disturbance']\n"
        "print(sorted(m for m in sys.modules if m.startswith('scipy.integrate') "
        "or m.startswith('scipy.linalg') or m == 'control'))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# --------------------------------------------------------------------------- plots and CLI


def test_plot_liftoff_draws_the_data(lag_liftoff: simulate.LiftOffResult,
                                     lag_liftoff_continuous: simulate.LiftOffResult) -> None:
    from ambdesign.plots.simulate import plot_liftoff

    fig = plot_liftoff(lag_liftoff, others=[lag_liftoff_continuous])
    gap_ax, cur_ax = fig.axes[0], fig.axes[1]
    lines = {str(ln.get_label()): ln for ln in gap_ax.get_lines()}
    assert np.allclose(lines["gap, discrete 10 kHz"].get_ydata(), lag_liftoff.gap * 1e3)
    assert np.allclose(lines["gap, continuous"].get_ydata(), lag_liftoff_continuous.gap * 1e3)
    cur = {str(ln.get_label()): ln for ln in cur_ax.get_lines()}
    assert np.allclose(cur["current, discrete 10 kHz"].get_ydata(), lag_liftoff.current)
    assert "[mm]" in gap_ax.get_ylabel()
    assert "[A]" in cur_ax.get_ylabel()
    assert "[s]" in cur_ax.get_xlabel()


runner = CliRunner()


def _main_exit(args: list[str]) -> int:
    """Exit code through main()'s error boundary."""
    with pytest.raises(SystemExit) as exc:
        main(args)
    return int(exc.value.code or 0)


def test_cli_liftoff_json_and_exit_codes(tmp_path, fan_path, write_spec) -> None:  # type: ignore[no-untyped-def]
    # a spec file of its own (beside copies of its data files); the fan's coil has an inductance,
    # so the lift-off simulates the current loop
    from ambdesign.spec import load_spec

    spec = write_spec(tmp_path, fan_path.read_text(encoding="utf-8"), "fan.yaml")
    assert load_spec(spec).active_bearing.coil_inductance == pytest.approx(2.12e-3)
    res = runner.invoke(app, ["simulate", "liftoff", str(spec), "--json", "-", "--duration", "0.4 s"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["liftoff"]["settled"]
    assert out["liftoff"]["sample_rate"] == 10_000.0
    assert {g["id"] for g in out["gates"]} == {"liftoff-settling", "liftoff-peak-current",
                                               "liftoff-steady-current"}
    # a too-slow controller fails the peak-current gate: exit 1
    res = runner.invoke(app, ["simulate", "liftoff", str(spec), "--sample-rate", "1 kHz",
                              "--duration", "0.2 s"])
    assert res.exit_code == 1, res.output
    assert "unstable" in res.output or "FAIL" in res.output
    assert _main_exit(["simulate", "liftoff", str(spec), "--sample-rate", "fast"]) == 2
    png = tmp_path / "lo.png"
    args = ["simulate", "liftoff", str(spec), "--duration", "0.4 s", "--plot", str(png)]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert png.stat().st_size > 0
    assert _main_exit(args) == 2  # refuses to overwrite without --force
    assert _main_exit([*args, "--force"]) == 0


def test_cli_sample_rates(fan_path) -> None:  # type: ignore[no-untyped-def]
    res = runner.invoke(app, ["simulate", "sample-rates", "--rates", "2 kHz, 20 kHz", "--duration", "0.1 s",
                              "--json", "-"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)["sample_rates"]
    assert out["sample_rate"] == [2000.0, 20000.0]
    assert out["loop_radius"][0] > 1.0 > out["loop_radius"][1]


def test_current_loop_bandwidth_comes_from_the_model(fan_lag: Design) -> None:
    """ActiveBearing.current_loop_bandwidth sets the coil rate w_a + R/L; the keyword overrides it."""
    design = _with_active(fan_lag, current_loop_bandwidth=1000.0)
    amp = integrator.amplifier(design)
    assert amp.rate == pytest.approx(2 * math.pi * 1000.0 + 942.0)
    assert integrator.amplifier(design, current_loop_bandwidth=0.0).rate == pytest.approx(942.0)
    coil = sampled.coil_model(amp)
    assert coil.dcgain() == pytest.approx(1.0)
    assert coil.poles()[0].real == pytest.approx(-amp.rate)


def test_cli_liftoff_compare_continuous(tmp_path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "lo.json"
    res = runner.invoke(app, ["simulate", "liftoff", "--continuous", "--compare", "--duration", "0.03 s",
                              "--json", str(out)])
    assert res.exit_code == 1  # not settled in 30 ms: the settling gate fails
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["liftoff"]["mode"] == "continuous"
    assert [c["mode"] for c in data["compare"]] == ["discrete"]
    assert "continuous" in res.output
