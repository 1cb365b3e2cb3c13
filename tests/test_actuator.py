"""Tests of the active bearing's force law, linearisation and force fit (ambdesign.axial.actuator)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.constants import mu_0

from ambdesign.analyses import Results
from ambdesign.axial import actuator
from ambdesign.axial import actuator_data as actuator_io
from ambdesign.errors import DataError
from ambdesign.model import MeasuredData
from axial_fixtures import active_bearing, eq6_force, eq7, fan_design

# --- tier 1: closed forms -------------------------------------------------------------------


def test_force_is_eq6_written_out() -> None:
    ab = active_bearing()
    i, z = 0.7, 0.35e-3
    a = ab.leakage_factor * ab.magnet_thickness / ab.magnet_mu_r
    expected = (
        ab.pole_area_outer
        * (mu_0 * ab.turns * i + ab.remanence * a) ** 2
        / (2 * mu_0 * (z + a) ** 2 * (1 + ab.pole_area_outer / ab.pole_area_inner))
    )
    assert float(actuator.force(ab, i, z)) == pytest.approx(expected, rel=1e-14)


def test_force_broadcasts_current_against_gap() -> None:
    ab = active_bearing()
    i = np.array([-1.0, 0.0, 1.0, 2.0])[:, None]
    z = np.linspace(0.1e-3, 1e-3, 7)[None, :]
    f = actuator.force(ab, i, z)
    assert f.shape == (4, 7)
    assert f[2, 3] == pytest.approx(float(actuator.force(ab, 1.0, z[0, 3])), rel=1e-15)
    assert np.all(f >= 0)  # pulls one way whatever the current


def test_current_for_force_inverts_the_law() -> None:
    ab = active_bearing()
    i = np.array([-1.5, -0.2, 0.0, 0.3, 2.5])
    z = np.array([0.1e-3, 0.2e-3, 0.3e-3, 0.5e-3, 0.9e-3])
    back = actuator.current_for_force(ab, actuator.force(ab, i, z), z)
    np.testing.assert_allclose(back, i, rtol=0, atol=1e-12)
    assert np.isnan(actuator.current_for_force(ab, -1.0, 0.2e-3))


# --- tier 3: the paper's printed numbers (sec. 4.1, below eq. 7) -----------------------------


def test_bias_force_printed_value_follows_only_from_unit_leakage() -> None:
    # the paper prints F_b = 21.385 N at z0 = 0.2 mm; eta = 1 gives it to 5 digits, eta = 0.946 does not
    printed = 21.385
    unity = actuator.linearise(active_bearing(leakage_factor=1.0))
    corrected = actuator.linearise(active_bearing())
    assert unity.bias_force == pytest.approx(printed, abs=5e-4)
    assert corrected.bias_force == pytest.approx(eq7(active_bearing())[0], rel=1e-12)  # 21.153 N
    assert abs(corrected.bias_force - printed) > 0.2


def test_current_gain_and_stiffness_at_nominal_gap() -> None:
    # eq. 7 below the paper's eq. 7, written out in tests/axial_fixtures.py: 15.54 and 16.25 N/A,
    # 20,496 and 21,314 N/m for eta = 1 and 0.946
    for eta in (1.0, 0.946):
        lin = actuator.linearise(active_bearing(leakage_factor=eta))
        _, k_i, k_s = eq7(active_bearing(leakage_factor=eta))
        assert lin.current_gain == pytest.approx(k_i, rel=1e-12)
        assert lin.negative_stiffness == pytest.approx(k_s, rel=1e-12)


def test_eq9_coefficients_follow_from_unit_leakage_at_half_a_millimetre() -> None:
    # eq. 9 prints 11.9 / (0.2 s^2 - 114,000); at z = 0.5 mm, eta = 1, k_p = 26,300 + 74,400:
    lin = actuator.linearise(active_bearing(leakage_factor=1.0), gap=0.5e-3)
    assert lin.current_gain == pytest.approx(11.9, rel=5e-3)
    assert lin.negative_stiffness + 26_300 + 74_400 == pytest.approx(114_000, rel=5e-3)
    # while at the nominal 0.2 mm neither leakage factor does: k_i is 31 % / 37 % and k_s + k_p
    # 6 % / 7 % above eq. 9 (eq. 7's 1 / (z + a)^2 and 1 / (z + a)^3 scaling, tests/axial_fixtures.py)
    for eta, gain_ratio, stiffness_ratio in ((1.0, 1.3057, 1.0631), (0.946, 1.3652, 1.0703)):
        nominal = actuator.linearise(active_bearing(leakage_factor=eta))
        _, k_i, k_s = eq7(active_bearing(leakage_factor=eta))
        assert nominal.current_gain / 11.9 == pytest.approx(k_i / 11.9, rel=1e-12)
        assert k_i / 11.9 == pytest.approx(gain_ratio, abs=1e-4)
        assert (k_s + 100_700) / 114_000 == pytest.approx(stiffness_ratio, abs=1e-4)
        assert (nominal.negative_stiffness + 100_700) / 114_000 == pytest.approx(stiffness_ratio, abs=1e-4)


# --- tier 2: invariants -----------------------------------------------------------------------


@pytest.mark.parametrize("eta", [1.0, 0.946, 0.8])
@pytest.mark.parametrize("gap", [0.1e-3, 0.2e-3, 0.5e-3])
def test_linearisation_equals_central_differences(eta: float, gap: float) -> None:
    ab = active_bearing(leakage_factor=eta)
    lin = actuator.linearise(ab, gap=gap)
    di, dz = 1e-3, 1e-7
    k_i = (actuator.force(ab, di, gap) - actuator.force(ab, -di, gap)) / (2 * di)
    k_s = -(actuator.force(ab, 0.0, gap + dz) - actuator.force(ab, 0.0, gap - dz)) / (2 * dz)
    assert lin.current_gain == pytest.approx(float(k_i), rel=1e-6)
    assert lin.negative_stiffness == pytest.approx(float(k_s), rel=1e-6)
    assert lin.bias_force == pytest.approx(float(actuator.force(ab, 0.0, gap)), rel=1e-14)


def test_negative_stiffness_scales_as_inverse_cube_of_effective_gap() -> None:
    ab = active_bearing()
    a = ab.leakage_factor * ab.magnet_thickness / ab.magnet_mu_r
    z = np.array([0.1e-3, 0.2e-3, 0.4e-3, 0.8e-3])
    k = np.array([actuator.linearise(ab, gap=g).negative_stiffness for g in z])
    np.testing.assert_allclose(k * (z + a) ** 3, k[0] * (z[0] + a) ** 3, rtol=1e-12)


def test_current_factor_scales_only_the_current_gain() -> None:
    base = actuator.linearise(active_bearing())
    kappa = actuator.linearise(active_bearing(current_factor=0.9))
    assert kappa.current_gain == pytest.approx(0.9 * base.current_gain, rel=1e-14)
    assert kappa.negative_stiffness == base.negative_stiffness
    assert kappa.bias_force == base.bias_force


def test_analysis_returns_linearisation_at_nominal_gap() -> None:
    lin = Results(fan_design())["actuator"]
    assert lin.gap == 0.2e-3
    assert set(lin.to_dict()) >= {"current_gain", "negative_stiffness", "bias_force"}


def test_force_curves_grid() -> None:
    curves = actuator.force_curves(active_bearing(), [0.0, 1.0], np.linspace(1e-4, 1e-3, 5))
    assert curves.force.shape == (2, 5)
    assert np.all(np.diff(curves.force, axis=1) < 0)  # pull falls as the gap opens
    assert np.all(curves.force[1] > curves.force[0])


# --- the fit ------------------------------------------------------------------------------------


def _synthetic(eta: float, kappa: float = 1.0, noise: float = 0.01, seed: int = 5) -> actuator.ForceData:
    truth = active_bearing(leakage_factor=eta, current_factor=kappa)
    i, z = np.meshgrid([-1.0, 0.0, 1.0, 2.0], np.linspace(0.1e-3, 1.0e-3, 10), indexing="ij")
    f = actuator.force(truth, i, z)
    rng = np.random.default_rng(seed)
    f = f * (1 + noise * rng.standard_normal(f.shape))
    return actuator.ForceData(i.ravel(), z.ravel(), f.ravel(), source="synthetic")


def _leakage_sigma(data: actuator.ForceData, eta: float, noise: float) -> float:
    """Standard deviation of a least-squares eta under relative noise ``noise``, from the Fisher information.

    sigma = noise / sqrt(sum_k (d ln F_k / d eta)^2), the derivative by central differences of eq. 6
    written out (tests/axial_fixtures.py): independent of the fit and of its own error estimate.
    """
    d = 1e-6
    up, down = active_bearing(leakage_factor=eta + d), active_bearing(leakage_factor=eta - d)
    slope = [(math.log(eq6_force(up, i, z)) - math.log(eq6_force(down, i, z))) / (2 * d)
             for i, z in zip(data.current, data.gap, strict=True)]
    return noise / math.sqrt(sum(x * x for x in slope))


@pytest.mark.parametrize("seed", [0, 5])  # 5: the F-test alone would (wrongly) keep kappa
def test_fit_recovers_known_leakage_factor_from_noisy_data(seed: int) -> None:
    data = _synthetic(0.946, noise=0.01, seed=seed)
    start = active_bearing(leakage_factor=1.0)
    fit = actuator.fit_force(start, data)
    assert fit.correction == "none"  # eq. 6 data do not ask for the coil factor
    sigma = _leakage_sigma(data, 0.946, 0.01)  # 0.0016 for these 40 points
    assert fit.leakage_factor == pytest.approx(0.946, abs=3 * sigma)
    assert 0.5 * sigma < fit.leakage_factor_std < 2 * sigma  # the fit's own error estimate is right
    assert fit.leakage_factor == pytest.approx(0.946, abs=5e-3)
    assert fit.max_error < 0.04  # 1 % noise over 40 points
    assert fit.max_error_design > fit.max_error  # eta = 1 was worse


def test_fit_noise_free_is_exact() -> None:
    fit = actuator.fit_force(active_bearing(leakage_factor=1.0), _synthetic(0.93, noise=0.0))
    assert fit.leakage_factor == pytest.approx(0.93, rel=1e-7)
    assert fit.max_error < 1e-7


def test_fit_keeps_coil_factor_when_data_ask_for_it() -> None:
    data = _synthetic(0.946, kappa=0.85, noise=0.005)
    fit = actuator.fit_force(active_bearing(), data)
    assert fit.correction == "current_factor"
    assert fit.p_value is not None
    assert fit.p_value < 1e-6
    assert fit.current_factor == pytest.approx(0.85, abs=0.02)
    assert fit.leakage_factor == pytest.approx(0.946, abs=5e-3)
    assert fit.max_error < fit.max_error_leakage_only
    forced_off = actuator.fit_force(active_bearing(), data, correction="none")
    assert forced_off.correction == "none"
    assert forced_off.current_factor == 1.0


def test_fit_rejects_pushes_and_too_few_points() -> None:
    ab = active_bearing()
    with pytest.raises(DataError, match="expected positive"):
        actuator.fit_force(ab, actuator.ForceData([0, 0, 0], [1e-4, 2e-4, 3e-4], [1.0, -1.0, 2.0]))
    with pytest.raises(DataError, match="at least 3"):
        actuator.fit_force(ab, actuator.ForceData([0, 0], [1e-4, 2e-4], [1.0, 2.0]))
    with pytest.raises(DataError, match="one length"):
        actuator.ForceData([0, 0], [1e-4], [1.0, 2.0])


def test_calculator_imports_no_edge_libraries() -> None:
    import ast
    import pathlib

    for module in ("actuator", "budget", "plant"):
        src = pathlib.Path(actuator.__file__).with_name(f"{module}.py").read_text()
        names = {
            alias.name.split(".")[0]
            for node in ast.walk(ast.parse(src))
            if isinstance(node, ast.Import | ast.ImportFrom)
            for alias in (node.names if isinstance(node, ast.Import) else [ast.alias(node.module or "")])
        }
        assert not names & {"typer", "rich", "yaml", "pydantic", "matplotlib"}, module


def test_design_replace_keeps_frozen_model() -> None:
    ab = active_bearing()
    with pytest.raises(dataclasses.FrozenInstanceError):
        ab.leakage_factor = 1.0  # type: ignore[misc]


# --- CSV reading (ambdesign.axial.actuator_data) ------------------------------------------------------------

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "configs" / "actuator-force.csv"


def test_shipped_data_and_package_copy_are_identical() -> None:
    assert SHIPPED.read_bytes() == (ROOT / "src" / "ambdesign" / "data" / "actuator-force.csv").read_bytes()


def test_shipped_data_are_what_the_generator_makes() -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "make_actuator_force", ROOT / "configs" / "make_actuator_force.py"
    )
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.csv_text() == SHIPPED.read_text()


def test_shipped_data_fit_gives_back_the_generating_leakage_factor() -> None:
    data, header = actuator_io.read_force_data(SHIPPED)
    assert any("SYNTHETIC" in h for h in header)
    assert data.size == 40
    assert data.gap.max() == pytest.approx(1e-3)
    fit = actuator.fit_force(active_bearing(leakage_factor=1.0), data)
    assert fit.correction == "none"
    sigma = _leakage_sigma(data, 0.946, 0.01)  # the generator's 1 % noise (the CSV header)
    assert fit.leakage_factor == pytest.approx(0.946, abs=3 * sigma)
    assert fit.max_error < 0.03  # the paper's "less than 3 %"


def test_parse_accepts_gap_in_metres_and_reports_bad_rows() -> None:
    data, _ = actuator_io.parse_force_data("current_a,gap_m,force_n\n0,1e-4,23\n0,2e-4,21\n1,2e-4,40\n")
    np.testing.assert_allclose(data.gap, [1e-4, 2e-4, 2e-4])
    with pytest.raises(
        DataError, match=r"x.csv:3: expected a number in column force_n, instead received 'abc'"
    ):
        actuator_io.parse_force_data("# c\ncurrent_a,gap_mm,force_n\n0,0.1,abc\n", name="x.csv")
    with pytest.raises(DataError, match=r"expected a unit in brackets for column 'current'"):
        actuator_io.parse_force_data("i,z,f\n0,0.1,20\n")
    with pytest.raises(DataError, match="expected columns current, gap and force"):
        actuator_io.parse_force_data("a [A],b [mm],c [N]\n0,0.1,20\n")
    with pytest.raises(DataError, match="expected 3 values"):
        actuator_io.parse_force_data("current_a,gap_mm,force_n\n0,0.1\n")
    with pytest.raises(DataError, match="at least 3 data rows"):
        actuator_io.parse_force_data("current_a,gap_mm,force_n\n0,0.1,20\n")
    with pytest.raises(DataError, match="expected an existing"):
        actuator_io.read_force_data(ROOT / "no-such.csv")


def test_actuator_fit_analysis_reads_the_designs_file() -> None:
    d = dataclasses.replace(fan_design(), measured=MeasuredData(actuator_force=str(SHIPPED)))
    r = Results(d)["actuator_fit"]
    assert r.fit is not None
    assert r.fit.leakage_factor == pytest.approx(0.946, abs=0.01)
    assert Results(fan_design())["actuator_fit"].fit is None


# --- plot ------------------------------------------------------------------------------------------------


def test_plot_draws_the_force_law_and_the_data() -> None:
    from ambdesign.plots.actuator import plot_force_curves

    data, _ = actuator_io.read_force_data(SHIPPED)
    ab = active_bearing()
    curves = actuator.force_curves(ab, np.unique(data.current), np.linspace(1e-4, 1e-3, 50))
    fig = plot_force_curves(curves, data=data, budget=Results(fan_design())["budget"])
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    np.testing.assert_allclose(lines["eq. 6, i = 1 A"].get_ydata(), curves.force[2])
    np.testing.assert_allclose(lines["eq. 6, i = 1 A"].get_xdata(), curves.gap * 1e3)
    np.testing.assert_allclose(lines["data, i = 2 A"].get_ydata(), data.force[data.current == 2.0])
    assert "pull the rotor needs (budget)" in lines
    assert ax.get_xlabel() == "air gap [mm]"
    assert ax.get_ylabel() == "downward pull [N]"


# --- CLI ---------------------------------------------------------------------------------------------------


def test_cli_actuator_with_fit_json_and_plot(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    runner = CliRunner()
    out, png = tmp_path / "a.json", tmp_path / "a.svg"
    result = runner.invoke(app, ["actuator", "--fit", str(SHIPPED), "--json", str(out), "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert "21.15 N" in result.output
    assert "leakage factor eta" in result.output
    doc = json.loads(out.read_text())
    assert doc["actuator"]["bias_force"] == pytest.approx(eq7(active_bearing())[0], rel=1e-9)  # 21.153 N
    assert doc["plant"]["identified_sign_flipped"] is True
    assert doc["fit"]["leakage_factor"] == pytest.approx(0.946, abs=0.01)
    assert png.read_text().lstrip().startswith("<?xml")
    strict = runner.invoke(app, ["actuator", "--fit", str(SHIPPED), "--max-error", "0.001"])
    assert strict.exit_code == 1


def test_cli_actuator_bad_inputs_exit_2(tmp_path: Path) -> None:
    import subprocess
    import sys

    bad = tmp_path / "bad.csv"
    bad.write_text("current_a,gap_mm,force_n\n0,0.1,x\n")
    for args in (["--fit", str(bad)], ["--correction", "sometimes"]):
        proc = subprocess.run(
            [sys.executable, "-m", "ambdesign", "actuator", *args],
            capture_output=True,
            text=True,
            check=False,
        )
        assert proc.returncode == 2, proc.stderr
        assert "expected" in proc.stderr
