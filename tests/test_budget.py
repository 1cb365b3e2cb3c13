"""Tests of the axial force and stiffness budget (ambdesign.axial.budget) and its gates."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.constants import g

from ambdesign.analyses import Results
from ambdesign.axial import actuator, budget
from ambdesign.errors import OutputExistsError
from ambdesign.gates import evaluate
from ambdesign.model import Design, GateConfig, PassiveBearing, StatedBearingProperties
from axial_fixtures import G0, eq6_current, eq6_force, eq7, fan_design

# The fan's numbers, derived here from Table 1 and eq. 6-7 written out (tests/axial_fixtures.py):
AB = fan_design().active_bearing
F_B, K_I, K_S = eq7(AB)  # 21.153 N, 16.246 N/A, 21,314 N/m at z0 = 0.2 mm, eta = 0.946
K_P = 26_300.0 + 74_400.0  # Table 1 axial instabilities
REQUIRED_PULL = 49.44 - 21.2 - 0.2 * G0  # Table 1 forces less the weight: 26.279 N
STEADY_CURRENT = eq6_current(AB, REQUIRED_PULL, AB.nominal_gap)  # 0.2984 A


def _gap_where(current: float, *, passive_moves: bool = True) -> float:
    """The gap [m] where eq. 6 at ``current`` balances the required pull (and the passive slope k_p)."""
    from scipy.optimize import brentq

    def residual(z: float) -> float:
        need = REQUIRED_PULL + (K_P * (z - AB.nominal_gap) if passive_moves else 0.0)
        return eq6_force(AB, current, z) - need

    return float(brentq(residual, 1e-6, 1e-3, xtol=1e-15, rtol=1e-14))

AXIAL = {"actuator-direction", "steady-current", "coil-power", "current-headroom", "zero-current-gap"}


@pytest.fixture(scope="module")
def fan() -> budget.AxialBudget:
    return Results(fan_design())["budget"]


def _with_bearing_I_force(force: float) -> Design:
    d = fan_design()
    stated = StatedBearingProperties(8000.0, 16.62, 26_300.0, force)
    return dataclasses.replace(d, passive_bearings=(PassiveBearing("I", stated), d.passive_bearings[1]))


# --- signs and directions -------------------------------------------------------------------------


def test_every_force_is_listed_with_its_direction(fan: budget.AxialBudget) -> None:
    names = [f.name for f in fan.forces]
    assert names == ["passive I", "passive II", "weight", "actuator magnet bias (i = 0)"]
    for f in fan.forces:
        assert f.direction == ("up" if f.force > 0 else "down")
    forces = {f.name: f.force for f in fan.forces}
    assert forces["passive I"] == 49.44
    assert forces["passive II"] == -21.2
    assert forces["weight"] == pytest.approx(-0.2 * g, rel=1e-15)
    assert forces["actuator magnet bias (i = 0)"] == pytest.approx(-F_B, rel=1e-12)
    assert fan.net_force_zero_current == pytest.approx(sum(forces.values()), rel=1e-14)


def test_every_stiffness_is_listed_destabilising_positive(fan: budget.AxialBudget) -> None:
    k = {s.name: s.stiffness for s in fan.stiffnesses}
    assert k["passive I"] == 26_300.0
    assert k["passive II"] == 74_400.0
    assert k["actuator negative stiffness"] == pytest.approx(K_S, rel=1e-12)
    assert fan.passive_stiffness == 100_700.0
    assert fan.total_stiffness == pytest.approx(sum(k.values()), rel=1e-14)


# --- the fan's numbers (nonlinear eq. 6) ------------------------------------------------------------


def test_fan_steady_current_power_and_headroom(fan: budget.AxialBudget) -> None:
    # 49.44 - 21.2 - m g = 26.279 N of pull against a 21.153 N magnet bias
    assert fan.required_pull == pytest.approx(REQUIRED_PULL, rel=1e-14)
    assert fan.pulls_one_way
    assert fan.steady_current == pytest.approx(STEADY_CURRENT, rel=1e-9)
    assert fan.steady_current == pytest.approx(0.2984, abs=5e-5)  # the value printed on the validation page
    # eq. 7's straight line overestimates the current by 6 %: (F_req - F_b) / k_i
    assert fan.steady_current_linear == pytest.approx((REQUIRED_PULL - F_B) / K_I, rel=1e-12)
    assert fan.coil_power == pytest.approx(STEADY_CURRENT**2 * 2.0, rel=1e-9)  # I^2 R, R = 2 ohm
    assert fan.current_headroom == pytest.approx(3.0 - STEADY_CURRENT, rel=1e-9)
    assert fan.headroom_fraction == pytest.approx((3.0 - STEADY_CURRENT) / 3.0, rel=1e-9)


def test_steady_current_closes_the_budget(fan: budget.AxialBudget) -> None:
    ab = fan_design().active_bearing
    pull = float(actuator.force(ab, fan.steady_current, fan.gap))
    assert pull == pytest.approx(fan.required_pull, rel=1e-12)
    assert float(budget.residual_force(fan, ab, fan.steady_current, fan.gap)) == pytest.approx(0, abs=1e-10)


def test_zero_current_gap(fan: budget.AxialBudget) -> None:
    ab = fan_design().active_bearing
    expected = _gap_where(0.0)  # 0.158 mm: eq. 6 at i = 0 against the pull and k_p (scipy brentq)
    assert fan.zero_current_gap == pytest.approx(expected, rel=1e-9)
    assert fan.zero_current_shift == pytest.approx(expected - ab.nominal_gap, rel=1e-7)
    assert float(budget.residual_force(fan, ab, 0.0, fan.zero_current_gap)) == pytest.approx(0, abs=1e-9)
    # linear estimate -net / (k_s + k_p) is within 1 um
    assert fan.zero_current_shift == pytest.approx(
        -fan.net_force_zero_current / fan.total_stiffness, abs=1e-6
    )


def test_gap_that_brings_the_steady_current_below_the_papers_tenth_of_an_ampere(
    fan: budget.AxialBudget,
) -> None:
    ab = fan_design().active_bearing
    lo, hi = fan.target_gap_range
    assert fan.target_current == 0.1
    assert hi == pytest.approx(_gap_where(0.1), rel=1e-9)  # 0.172 mm
    assert lo == pytest.approx(_gap_where(-0.1), rel=1e-9)
    assert fan.target_gap_shift == pytest.approx(hi - fan.gap, rel=1e-14)
    assert fan.target_gap_shift == pytest.approx(-27.9e-6, abs=0.1e-6)
    np.testing.assert_allclose(budget.steady_current_at(fan, ab, [lo, hi]), [-0.1, 0.1], atol=1e-10)
    inside = np.linspace(lo, hi, 7)
    assert np.all(np.abs(budget.steady_current_at(fan, ab, inside)) <= 0.1 + 1e-12)
    # shimming the stator alone (rotor and passive forces fixed) would need a gap of 64 um
    flo, fhi = fan.target_gap_range_fixed_passive
    np.testing.assert_allclose(actuator.force(ab, [-0.1, 0.1], [flo, fhi]), fan.required_pull, rtol=1e-12)
    assert fhi == pytest.approx(_gap_where(0.1, passive_moves=False), rel=1e-9)  # 64 um


# --- invariants and limits ---------------------------------------------------------------------------


def test_equilibrium_gap_without_passive_stiffness_is_closed_form() -> None:
    ab = fan_design().active_bearing
    c, a, mmf0, kN = actuator.law_constants(ab)
    i = np.array([-0.5, 0.0, 0.7])
    gaps = budget.equilibrium_gap(ab, i, required_pull=25.0, passive_stiffness=0.0)
    np.testing.assert_allclose(gaps, np.sqrt(c * (kN * i + mmf0) ** 2 / 25.0) - a, rtol=1e-12)


def test_equilibrium_gap_is_nan_when_no_gap_balances() -> None:
    ab = fan_design().active_bearing
    # nothing to pull against and no stiffness: no finite gap balances a positive magnet pull
    assert np.isnan(budget.equilibrium_gap(ab, 0.0, required_pull=-1.0, passive_stiffness=0.0)[0])


def test_linear_and_nonlinear_current_agree_for_a_small_imbalance() -> None:
    # bearing I trimmed so that only 0.05 N is left for the coil: the zero-current net force is
    # 49.44 - 21.2 - m g - F_b, so bearing I gives 49.44 - (that) + 0.05
    d = _with_bearing_I_force(49.44 - (REQUIRED_PULL - F_B) + 0.05)
    b = Results(d)["budget"]
    assert b.net_force_zero_current == pytest.approx(0.05, abs=1e-5)
    assert b.steady_current == pytest.approx(b.steady_current_linear, rel=2e-3)


def test_push_needed_fails_the_direction_gate() -> None:
    d = _with_bearing_I_force(10.0)  # 10 - 21.2 - 1.96 < 0: the rotor needs an upward force
    results = Results(d)
    b = results["budget"]
    assert not b.pulls_one_way
    assert b.required_pull < 0
    assert np.isnan(b.steady_current)
    gates = {gt.id: gt for gt in evaluate(d, results, only=AXIAL)}
    assert not gates["actuator-direction"].passed
    assert gates["actuator-direction"].blocking
    assert "cannot" in gates["actuator-direction"].explanation
    assert not gates["steady-current"].passed


# --- gates -----------------------------------------------------------------------------------------


def test_fan_gates_tell_the_truth() -> None:
    d = fan_design()
    gates = {gt.id: gt for gt in evaluate(d, Results(d), only=AXIAL)}
    assert set(gates) == AXIAL
    assert gates["actuator-direction"].passed
    assert gates["current-headroom"].passed
    assert gates["coil-power"].passed
    assert gates["zero-current-gap"].passed
    # the printed parameters need 0.30 A, not the measured < 0.1 A
    steady = gates["steady-current"]
    assert not steady.passed
    assert steady.severity == "warning"
    assert not steady.blocking
    assert steady.value == pytest.approx(STEADY_CURRENT, rel=1e-9)
    assert "-27.9 um" in steady.explanation


def test_steady_current_gate_limit_from_spec_changes_the_advice() -> None:
    d = dataclasses.replace(fan_design(), gates={"steady-current": GateConfig(limit=0.35)})
    gates = {gt.id: gt for gt in evaluate(d, Results(d), only={"steady-current"})}
    assert gates["steady-current"].passed
    assert gates["steady-current"].limit == 0.35
    assert "within +-0.35 A" in gates["steady-current"].explanation


def test_budget_to_dict_is_json_ready(fan: budget.AxialBudget) -> None:
    import json

    from ambdesign.io import dumps_json

    doc = json.loads(dumps_json(fan.to_dict()))
    assert doc["forces"][0]["direction"] == "up"
    assert doc["linearisation"]["current_gain"] == pytest.approx(K_I, rel=1e-12)


# --- the bundled spec and the CLI -------------------------------------------------------------------


def test_bundled_spec_gives_the_fixture_budget(fan_path: Path, fan: budget.AxialBudget) -> None:
    from ambdesign.spec import load_spec

    b = Results(load_spec(fan_path))["budget"]
    assert b.steady_current == pytest.approx(fan.steady_current, rel=1e-9)
    assert b.zero_current_gap == pytest.approx(fan.zero_current_gap, rel=1e-9)


def test_cli_budget_table_and_json(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    runner = CliRunner()
    result = runner.invoke(app, ["budget"])
    assert result.exit_code == 0, result.output
    for text in ("passive I", "weight", "actuator magnet bias", "down", "steady current", "0.2984 A"):
        assert text in result.output
    out = tmp_path / "budget.json"
    assert runner.invoke(app, ["budget", "--json", str(out)]).exit_code == 0
    doc = json.loads(out.read_text())
    assert doc["budget"]["steady_current"] == pytest.approx(STEADY_CURRENT, rel=1e-9)
    assert {g["id"] for g in doc["gates"]} == AXIAL
    again = runner.invoke(app, ["budget", "--json", str(out)])
    assert isinstance(again.exception, OutputExistsError)  # main() turns it into exit 2
    assert runner.invoke(app, ["budget", "--json", str(out), "--force"]).exit_code == 0


def test_cli_budget_plot(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    png = tmp_path / "budget.png"
    result = CliRunner().invoke(app, ["budget", "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_budget_exits_1_when_the_actuator_would_have_to_push(
    tmp_path: Path, fan_path: Path, write_spec: Any
) -> None:
    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    text = fan_path.read_text().replace("axial_force: 49.44 N", "axial_force: 10 N")
    assert "axial_force: 10 N" in text
    spec = write_spec(tmp_path, text, "push.yaml")
    result = CliRunner().invoke(app, ["budget", str(spec)])
    assert result.exit_code == 1, result.output
    assert "FAIL" in result.output


def test_budget_force_curves_show_the_holding_current(fan_design: Design) -> None:
    b = Results(fan_design)["budget"]
    curves = budget.budget_force_curves(fan_design, b)
    assert np.any(np.isclose(curves.current, round(b.steady_current, 3)))
    z0 = fan_design.active_bearing.nominal_gap
    assert curves.gap[0] == pytest.approx(0.25 * z0)
    assert curves.gap[-1] >= 1.5 * z0
    assert curves.force.shape == (curves.current.size, curves.gap.size)
