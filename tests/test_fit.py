"""FRF fitting (ambdesign.control.fitting), the ``fit`` command and the Figure 8 plot.

Closed forms first (noise-free data of a known model are recovered to rounding), then the
synthetic fan FRF (structural modes and noise: parameters to the accuracy those allow), and
the printed spec block read back by the spec loader.
"""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign.cli.app import app
from ambdesign.control import fitting
from ambdesign.control import frf_data as frf_io
from ambdesign.errors import DataError

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "configs" / "fan-frf.csv"
runner = CliRunner()


def _generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("make_fan_frf", ROOT / "configs" / "make_fan_frf.py")
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GEN = _generator()
F = GEN.FREQUENCY


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_paper_form_recovers_eq10_exactly(sign: float) -> None:
    r = fitting.fit(F, sign * GEN.nominal(F), form="paper")
    p = r.parameters
    assert p["dc_gain"] == pytest.approx(sign * 1e-4, rel=1e-8)
    assert p["unstable_pole"] == pytest.approx(np.sqrt(1e5 / 0.21), rel=1e-8)
    assert p["zero"] == pytest.approx(5027.0, rel=1e-6)
    assert p["pole"] == pytest.approx(942.0, rel=1e-6)
    assert r.rms_relative_error < 1e-8
    assert np.allclose(r.evaluate(F), sign * GEN.nominal(F), rtol=1e-7)


def test_paper_form_on_the_synthetic_measurement() -> None:
    data = frf_io.read_frf(CSV)
    r = fitting.fit(data.frequency, data.response, form="paper")
    p = r.parameters
    # the 200 Hz mode's low-frequency tail and the modes above 500 Hz bias the fit a little
    assert p["dc_gain"] == pytest.approx(1e-4, rel=0.02)
    assert p["unstable_pole"] == pytest.approx(690.07, rel=0.08)
    assert r.median_relative_error < 0.05


@pytest.mark.parametrize("form", ["paper", "rational"])
def test_reported_errors_are_the_rms_and_median_of_the_misfit(form: str) -> None:
    """rms = sqrt(mean(r^2)) and median(r) of r = |fit - data| / |data|, read from the model handed back."""
    data = frf_io.read_frf(CSV)
    r = fitting.fit(data.frequency, data.response, form=form, **({"order": 5} if form == "rational" else {}))
    rel = np.abs(r.evaluate(data.frequency) - data.response) / np.abs(data.response)
    assert np.ptp(rel) > 0.01  # a misfit that varies: rms, mean and median differ
    assert r.rms_relative_error == pytest.approx(np.sqrt(np.mean(rel**2)), rel=1e-9)
    assert r.median_relative_error == pytest.approx(np.median(rel), rel=1e-9)


def test_vector_fitting_recovers_an_unstable_rational_model() -> None:
    s = 2j * np.pi * F
    poles = np.array([690.0, -900.0 + 300j, -900.0 - 300j])
    num = np.array([3e-3, 2.0, 50.0])
    den = np.real(np.poly(poles))
    g = np.polyval(num, s) / np.polyval(den, s)
    r = fitting.fit(F, g, form="rational", order=3)
    assert np.allclose(np.sort_complex(r.poles), np.sort_complex(poles), rtol=1e-6)
    assert r.rms_relative_error < 1e-8
    assert np.allclose(r.evaluate(F), g, rtol=1e-7)


def test_rational_fit_of_the_fan_keeps_the_unstable_pole() -> None:
    data = frf_io.read_frf(CSV)
    r = fitting.fit(data.frequency, data.response, form="rational", order=5)
    unstable = r.poles[r.poles.real > 0]
    assert unstable.size == 1
    assert unstable[0].real == pytest.approx(690.07, rel=0.05)


def test_fit_input_errors() -> None:
    with pytest.raises(DataError, match="--order"):
        fitting.fit(F, GEN.nominal(F), form="rational")
    with pytest.raises(DataError, match="order >= 1"):
        fitting.fit(F, GEN.nominal(F), form="rational", order=0)
    with pytest.raises(DataError, match="at least"):
        fitting.fit(F[:3], GEN.nominal(F[:3]), form="paper")


def test_fit_command_prints_a_spec_block_the_loader_reads(tmp_path: Path) -> None:
    from ambdesign.analyses import Results
    from ambdesign.spec import load_spec

    res = runner.invoke(app, ["fit", str(CSV)])
    assert res.exit_code == 0, res.output
    block = res.stdout[res.stdout.index("plant:") :].split("median relative error")[0]
    fan = (ROOT / "configs" / "fan.yaml").read_text()
    spec_text = re.sub(r"(?ms)^plant:\n.*?(?=^controller:)", block, fan)
    assert spec_text != fan
    spec = tmp_path / "fitted.yaml"
    spec.write_text(spec_text)
    design = load_spec(spec)
    plant = Results(design)["plant"].nominal
    assert plant.dcgain() == pytest.approx(1e-4, rel=0.02)
    assert np.max(plant.poles().real) == pytest.approx(690.07, rel=0.08)


def test_fit_command_json_order_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "fig8.png"
    res = runner.invoke(app, ["fit", str(CSV), "--order", "3", "--json", "-", "--plot", str(png)])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["fit"]["form"] == "rational"
    assert doc["frf"]["points"] == 601
    assert png.stat().st_size > 10_000
    res = runner.invoke(app, ["fit", str(CSV), "--order", "3", "--form", "paper"])
    assert res.exit_code != 0


def test_plot_fit_draws_data_and_fit() -> None:
    from ambdesign.plots.control import plot_fit

    data = frf_io.read_frf(CSV)
    r = fitting.fit(data.frequency, data.response, form="paper")
    fig = plot_fit(r)
    lines = fig.axes[0].get_lines()
    assert np.allclose(lines[0].get_ydata(), np.abs(data.response))
    assert np.allclose(lines[1].get_ydata(), np.abs(r.fitted))
    assert fig.axes[0].get_ylabel() == "magnitude [m/A]"
