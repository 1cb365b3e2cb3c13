"""Robust stability (ambdesign.control.robust) and FRF reading (ambdesign.control.frf_data).

The synthetic fan FRF (configs/fan-frf.csv, made by configs/make_fan_frf.py) is the nominal
eq. 10 plus known structural modes, so the "true" plant behind it is known: where the
small-gain test passes, that plant must be stabilised (the test is sufficient, not necessary).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import re
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from ambdesign.control import frf_data as frf_io
from ambdesign.control import ltr, robust
from ambdesign.errors import DataError, DesignError
from ambdesign.lti import StateSpace, feedback_negative, tf2ss
from ambdesign.model import StructuralMode

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "configs" / "fan-frf.csv"
GRID = np.geomspace(1.0, 1e4, 2000)


def _generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_fan_frf", ROOT / "configs" / "make_fan_frf.py")
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GEN = _generator()
MODES = tuple(StructuralMode(f, z, g) for f, z, g in GEN.MODES)


def nominal() -> StateSpace:
    """Eq. 10 in the project's sign convention (G(0) > 0), as the generator uses."""
    return tf2ss(-np.array([10 / 5027, 10.0]), np.polymul([0.21, 0.0, -1e5], [1 / 942, 1.0]))


@pytest.fixture(scope="module")
def error() -> robust.ModellingError:
    frf = frf_io.read_frf(CSV)
    return robust.error_from_measured(nominal(), frf.frequency, frf.response)


@pytest.fixture(scope="module")
def sweep(error: robust.ModellingError) -> robust.Sweep:
    return robust.evaluate_bandwidths(
        nominal(), error, robust.sweep_bandwidths(10.0, 100.0, step=2.0), grid=GRID
    )


# ----------------------------------------------------------------- the example data


def test_example_data_is_reproducible_and_copied() -> None:
    assert GEN.csv_text() == CSV.read_text(encoding="utf-8")
    assert (ROOT / "src" / "ambdesign" / "data" / "fan-frf.csv").read_bytes() == CSV.read_bytes()
    assert "SYNTHETIC" in CSV.read_text(encoding="utf-8").splitlines()[0]


def test_paper_story_50_hz_passes_60_hz_fails(error: robust.ModellingError) -> None:
    s = robust.evaluate_bandwidths(nominal(), error, np.array([50.0, 60.0]), grid=GRID)
    assert s.stable.all()
    assert s.passed.tolist() == [True, False]
    # both decided at the first structural mode (paper: "intersect ... at the first structural
    # frequency")
    assert s.worst_frequency == pytest.approx([200.0, 200.0], rel=0.02)


def test_sweep_largest_passing_and_bisection_agree(error: robust.ModellingError, sweep: robust.Sweep) -> None:
    assert sweep.largest_passing is not None
    assert 50.0 <= sweep.largest_passing < 60.0
    b = robust.bisect_bandwidth(nominal(), error, 10.0, 100.0, grid=GRID, tolerance=0.05)
    assert b.method == "bisect"
    assert b.largest_passing is not None
    assert sweep.largest_passing <= b.largest_passing < sweep.largest_passing + 2.0


def test_safety_factor_lowers_the_largest_bandwidth(error: robust.ModellingError) -> None:
    b = robust.sweep_bandwidths(10.0, 100.0, step=5.0)
    plain = robust.evaluate_bandwidths(nominal(), error, b, grid=GRID)
    safe = robust.evaluate_bandwidths(nominal(), error, b, grid=GRID, safety_factor=1.1)
    assert np.allclose(safe.ratio, plain.ratio / 1.1)
    assert (safe.largest_passing or 0.0) < (plain.largest_passing or 0.0)
    with pytest.raises(DesignError, match="safety factor"):
        robust.evaluate_bandwidths(nominal(), error, b, grid=GRID, safety_factor=0.5)


def test_vectorised_sweep_equals_one_design_at_a_time(
    error: robust.ModellingError, sweep: robust.Sweep
) -> None:
    for i in (0, 20, 45):
        d = ltr.ltr_design(nominal(), bandwidth=float(sweep.bandwidths[i]), sample_rate=10e3, frequency=GRID)
        assert d.recovery == pytest.approx(sweep.recovery[i], rel=1e-4)  # batched LAPACK rounding
        K = d.controller.freqresp(error.frequency)
        inv_ks = np.abs(1 + error.nominal * K) / np.abs(K)
        assert np.allclose(sweep.inverse_ks[i], inv_ks, rtol=1e-6)


def test_passing_designs_stabilise_the_true_plant(sweep: robust.Sweep) -> None:
    true = robust.true_plant(nominal(), MODES)
    checked = 0
    for b, passed in zip(sweep.bandwidths, sweep.passed, strict=True):
        if not passed:
            continue
        d = ltr.ltr_design(nominal(), bandwidth=float(b), sample_rate=10e3, frequency=GRID)
        poles = feedback_negative(true, d.controller).poles()
        assert np.all(poles.real < 0), f"{b} Hz passes the small-gain test but destabilises"
        checked += 1
    assert checked >= 10


def test_true_plant_response_is_nominal_plus_modes() -> None:
    f = np.geomspace(10, 1e4, 50)
    true = robust.true_plant(nominal(), MODES)
    assert np.allclose(true.freqresp(f), GEN.nominal(f) + GEN.modes(f), rtol=1e-9)
    assert np.allclose(robust.mode_response(MODES, f), GEN.modes(f), rtol=1e-12)


def test_same_verdict_from_magnitude_phase_and_real_imag(tmp_path: Path) -> None:
    frf = frf_io.read_frf(CSV)
    other = tmp_path / "fan-frf-ri.csv"
    other.write_text(frf_io.format_frf(frf.frequency, frf.response, layout="real-imag"))
    ri = frf_io.read_frf(other)
    assert ri.format == "real-imag"
    assert frf.format == "magnitude-phase"
    assert np.allclose(ri.response, frf.response, rtol=1e-8)
    verdicts = []
    for data in (frf, ri):
        e = robust.error_from_measured(nominal(), data.frequency, data.response)
        s = robust.evaluate_bandwidths(nominal(), e, np.array([50.0, 60.0]), grid=GRID)
        verdicts.append((s.passed.tolist(), np.round(s.ratio, 6).tolist()))
    assert verdicts[0] == verdicts[1]


def test_opposite_sign_convention_is_aligned_with_a_warning() -> None:
    frf = frf_io.read_frf(CSV)
    e = robust.error_from_measured(nominal(), frf.frequency, -frf.response)
    assert e.sign_flipped
    assert "opposite sign" in e.warnings[0]
    plain = robust.error_from_measured(nominal(), frf.frequency, frf.response)
    assert np.allclose(e.error, plain.error)


def test_data_far_from_nominal_rejected() -> None:
    frf = frf_io.read_frf(CSV)
    with pytest.raises(DataError, match="follow the nominal plant"):
        robust.error_from_measured(nominal(), frf.frequency, 5 * frf.response)


def test_structural_modes_give_the_same_story() -> None:
    e = robust.error_from_modes(nominal(), MODES, GRID)
    assert np.any(np.isclose(e.frequency, 200.0))  # resonance added to the grid
    s = robust.evaluate_bandwidths(nominal(), e, np.array([50.0, 60.0]), grid=GRID)
    assert s.passed.tolist() == [True, False]


# ----------------------------------------------------------------- the analyses


def test_fan_analyses_with_measured_data(fan_design) -> None:  # type: ignore[no-untyped-def]
    from ambdesign.analyses import Results

    d = dataclasses.replace(fan_design, measured=dataclasses.replace(fan_design.measured, frf=str(CSV)))
    r = Results(d)
    rob = r["robust"]
    assert rob.available
    assert rob.passed
    assert rob.error.source == "measured"
    assert not rob.error.sign_flipped
    assert rob.to_dict()["worst_frequency"] == pytest.approx(200.0, rel=0.02)
    sw = r["bandwidth_sweep"]
    assert sw.largest_passing is not None
    assert 50 <= sw.largest_passing < 60
    from ambdesign import gates

    g = {x.id: x for x in gates.evaluate(d, r, only={"robust-stability"})}
    assert g["robust-stability"].passed
    assert g["robust-stability"].margin > 0


def test_robust_gate_absent_without_error_model(fan_design) -> None:  # type: ignore[no-untyped-def]
    from ambdesign import gates
    from ambdesign.analyses import Results

    d = dataclasses.replace(
        fan_design,
        measured=dataclasses.replace(fan_design.measured, frf=None),
        plant=dataclasses.replace(fan_design.plant, structural_modes=()),
    )
    (skipped,) = gates.evaluate(d, Results(d), only={"robust-stability"})
    assert skipped.status == "not-run"
    assert "measured.frf" in (skipped.not_run or "")


def test_robust_gate_fails_at_60_hz(fan_design) -> None:  # type: ignore[no-untyped-def]
    from ambdesign import gates
    from ambdesign.analyses import Results

    d = dataclasses.replace(
        fan_design,
        measured=dataclasses.replace(fan_design.measured, frf=str(CSV)),
        controller=dataclasses.replace(fan_design.controller, bandwidth=60.0),
    )
    (g,) = gates.evaluate(d, Results(d), only={"robust-stability"})
    assert not g.passed
    assert g.margin < 0
    assert "200 Hz" in g.explanation


# ----------------------------------------------------------------- CSV reading


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "expected a header row"),
        ("freq,mag,phase\n1,2,3\n", "bad.csv:1: expected a unit in brackets for every column"),
        ("frequency_hz,magnitude,phase_deg\n10,1e-4,0\n", "at least 2 data rows"),
        ("frequency_hz,magnitude,phase_deg\n10,1e-4,0\n20,x,0\n", "bad.csv:3: expected a number"),
        (
            "frequency_hz,magnitude,phase_deg\n10,1e-4,0\n5,1e-4,0\n",
            "bad.csv:3: expected strictly increasing frequencies",
        ),
        ("frequency_hz,magnitude,phase_deg\n10,1e-4,0\n20,-1,0\n", "bad.csv:3: expected a magnitude >= 0"),
        ("frequency_hz,real,imag\n0,1e-4,0\n20,1,0\n", "bad.csv:2: expected a positive frequency"),
        ("# c\nfrequency_hz,real,imag\n10,1e-4\n20,1,0\n", "bad.csv:3: expected 3 comma-separated"),
        ("frequency_hz,real,imag\n10,nan,0\n20,1,0\n", "bad.csv:2: expected a finite number"),
    ],
)
def test_csv_errors_name_file_and_line(text: str, message: str) -> None:
    with pytest.raises(DataError, match=message.replace("(", r"\(")):
        frf_io.parse_frf(text, name="bad.csv")


def test_missing_file_is_a_data_error(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="missing file"):
        frf_io.read_frf(tmp_path / "nope.csv")


def test_header_comments_kept() -> None:
    frf = frf_io.read_frf(CSV)
    assert frf.header[0].startswith("SYNTHETIC")
    assert frf.to_dict()["points"] == 601
    assert math.isclose(frf.to_dict()["frequency_max"], 1e4)


# ----------------------------------------------------------------- the sweep command and Figure 9


def test_sweep_command_step_and_bisect(tmp_path: Path) -> None:
    import json

    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    runner = CliRunner()
    png = tmp_path / "fig9.png"
    res = runner.invoke(
        app,
        [
            "sweep",
            "--frf",
            str(CSV),
            "--from",
            "40",
            "--to",
            "70",
            "--step",
            "5",
            "--json",
            "-",
            "--plot",
            str(png),
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    sw = doc["results"]["bandwidth_sweep"]["sweep"]
    assert sw["bandwidths"] == [40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0]
    assert sw["largest_passing"] == 55.0
    assert [g["id"] for g in doc["gates"]] == ["robust-stability"]
    assert png.stat().st_size > 10_000
    res = runner.invoke(app, ["sweep", "--frf", str(CSV), "--bisect"])
    assert res.exit_code == 0, res.output
    assert "largest passing designated bandwidth: 55" in res.output
    res = runner.invoke(app, ["sweep", "--frf", str(CSV), "--safety-factor", "1.2"])
    assert res.exit_code == 1  # nothing passes with 20 % on the error
    assert "no swept bandwidth passes" in res.output


def test_sweep_without_error_model_is_an_input_error(
    tmp_path: Path, fan_path: Path, write_spec: Any
) -> None:
    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    # the bundled fan names a measured FRF: drop it (and it has no structural modes)
    text, n = re.subn(r"^  frf: .*\n", "", fan_path.read_text(), flags=re.MULTILINE)
    assert n == 1
    assert "structural_modes" not in text
    spec = write_spec(tmp_path, text, "no-frf.yaml")
    res = CliRunner().invoke(app, ["sweep", str(spec)])
    assert res.exception is not None
    assert "modelling error" in str(res.exception)
    assert getattr(res.exception, "exit_code", None) == 2


def test_plot_robust_draws_the_curves(sweep: robust.Sweep) -> None:
    from ambdesign.plots.control import plot_robust

    fig = plot_robust(sweep, chosen=50.0)
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert np.allclose(lines["|dG|"].get_ydata(), sweep.error_magnitude)
    i = int(np.flatnonzero(sweep.bandwidths == 50.0)[0])
    assert np.allclose(lines["1/|K S|, f_b = 50 Hz (passes)"].get_ydata(), sweep.inverse_ks[i])
    assert ax.get_xlabel() == "frequency [Hz]"
    assert ax.get_ylabel() == "magnitude [m/A]"


def test_check_with_frf_override_runs_the_robust_gate() -> None:
    import json

    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    res = CliRunner().invoke(app, ["check", "--frf", str(CSV), "--json", "-"])
    doc = json.loads(res.stdout)
    (g,) = [g for g in doc["gates"] if g["id"] == "robust-stability"]
    assert g["passed"]
    # regression pin: the small-gain ratio at the designated 50 Hz on the synthetic response (no closed
    # form; docs/validation.md's robust rows state the paper's claim it supports: just above 1)
    assert g["value"] == pytest.approx(1.014, abs=0.003)
    assert doc["results"]["frf"]["points"] == 601
