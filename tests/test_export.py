"""Controller export (ambdesign.control.export), the ``ltr`` command and the loop plot.

The exported matrices are checked as a consumer would use them: read back from JSON, closed
with the exported plant (continuous) or with the plant behind a zero-order hold (discrete);
the C header is compiled and run against the discrete state space.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign.cli.app import app
from ambdesign.control import export, ltr
from ambdesign.errors import OutputExistsError
from ambdesign.lti import StateSpace, feedback_negative

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "configs" / "fan-frf.csv"
runner = CliRunner()


@pytest.fixture(scope="module")
def design(fan_design) -> ltr.LtrDesign:  # type: ignore[no-untyped-def]
    from ambdesign.analyses import Results

    d: ltr.LtrDesign = Results(fan_design)["controller"]
    return d


def _ss(d: dict) -> StateSpace:  # type: ignore[type-arg]
    return StateSpace(
        np.array(d["A"]), np.array(d["B"]), np.array(d["C"]), np.array(d["D"]), dt=d.get("dt", 0.0)
    )


def _zoh(G: StateSpace, dt: float) -> StateSpace:
    import scipy.linalg as sl

    n = G.order
    M = sl.expm(np.block([[G.A, G.B], [np.zeros((1, n + 1))]]) * dt)
    return StateSpace(M[:n, :n], M[:n, n:], G.C, G.D, dt=dt)


def test_json_export_closed_loops_are_stable(design: ltr.LtrDesign) -> None:
    doc = json.loads(json.dumps(export.controller_export(design)))
    assert set(doc) >= {"plant", "continuous", "discrete", "bandwidth_hz", "recovery"}
    assert doc["discrete"]["method"] == "tustin"
    assert doc["bandwidth_hz"] == 50.0
    G, K, Kd = _ss(doc["plant"]), _ss(doc["continuous"]), _ss(doc["discrete"])
    assert np.all(feedback_negative(G, K).poles().real < 0)
    dt = doc["discrete"]["dt"]
    assert dt == pytest.approx(1e-4)
    cl = feedback_negative(_zoh(G, dt), Kd)
    assert np.max(np.abs(np.linalg.eigvals(cl.A))) < 1.0
    # the plant's sign convention: position up per coil current, G(0) > 0 (ambdesign.axial.plant)
    assert G.dcgain() > 0


def test_sections_reproduce_the_discrete_controller(design: ltr.LtrDesign) -> None:
    sos = export.second_order_sections(design.discrete)
    assert sos.shape[1] == 6
    assert np.allclose(sos[:, 3], 1.0)
    f = np.geomspace(1.0, 4900.0, 40)
    assert np.allclose(export.sos_response(sos, f, 1e-4), design.discrete.freqresp(f), rtol=1e-4)


def test_c_header_compiles_and_matches_state_space(design: ltr.LtrDesign, tmp_path: Path) -> None:
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc is not None, "a C compiler is part of the test environment"
    header = export.c_header(design, name="fan_axial", current_limit=3.0, delay=1)
    (tmp_path / "fan_axial.h").write_text(header)
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "fan_axial.h"\n'
        "int main(void) {\n"
        "  fan_axial_state st;\n"
        "  fan_axial_init(&st);\n"
        "  for (int k = 0; k < 200; ++k) {\n"
        "    double y = (k == 0) ? 1e-6 : 0.0;\n"
        '    printf("%.17g\\n", fan_axial_step(&st, y));\n'
        "  }\n  return 0;\n}\n"
    )
    exe = tmp_path / "run"
    subprocess.run(
        [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-O1", "-o", str(exe), str(tmp_path / "main.c")],
        check=True,
    )
    out = np.array(
        [
            float(x)
            for x in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
        ]
    )
    Kd = design.discrete
    x = np.zeros(Kd.order)
    ref = []
    for k in range(200):
        y = 1e-6 if k == 0 else 0.0
        ref.append(-(Kd.C @ x + Kd.D[:, 0] * y)[0])
        x = Kd.A @ x + Kd.B[:, 0] * y
    ref_a = np.array(ref)
    assert np.allclose(out, ref_a, rtol=1e-5, atol=1e-6 * np.abs(ref_a).max())


def test_header_names_are_c_identifiers(design: ltr.LtrDesign) -> None:
    text = export.c_header(design, name="2-fan axial", current_limit=3.0)
    assert "static inline c_2_fan_axial_real c_2_fan_axial_step(c_2_fan_axial_state *s" in text
    assert "#ifndef C_2_FAN_AXIAL_H" in text


def test_ltr_command_exports_json_and_header(tmp_path: Path) -> None:
    out_json = tmp_path / "k.json"
    res = runner.invoke(app, ["ltr", "--frf", str(CSV), "--export", str(out_json)])
    assert res.exit_code == 0, res.output
    assert "K(s) = (" in res.output
    assert "zone A" in res.output
    doc = json.loads(out_json.read_text())
    assert doc["discrete"]["method"] == "tustin"
    res = runner.invoke(app, ["ltr", "--export", str(out_json)])
    assert isinstance(res.exception, OutputExistsError)  # refuses to overwrite: exit 2 in main()
    assert res.exception.exit_code == 2
    res = runner.invoke(app, ["ltr", "--export", str(out_json), "--force"])
    assert res.exit_code == 0
    out_h = tmp_path / "axial.h"
    assert runner.invoke(app, ["ltr", "--export", str(out_h)]).exit_code == 0
    assert "axial_step" in out_h.read_text()
    proc = subprocess.run(
        [sys.executable, "-m", "ambdesign", "ltr", "--export", str(tmp_path / "k.txt")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "expected a file ending in .json or .h" in proc.stderr


def test_ltr_json_has_gate_objects_and_fails_at_60_hz(tmp_path: Path) -> None:
    res = runner.invoke(app, ["ltr", "--frf", str(CSV), "--json", "-"])
    assert res.exit_code == 0
    doc = json.loads(res.stdout)
    ids = [g["id"] for g in doc["gates"]]
    assert ids == [
        "plant-consistency",
        "closed-loop-stable",
        "gain-margin",
        "phase-margin",
        "delay-margin",
        "peak-sensitivity",
        "numerical-validity",
        "recovery-error",
        "robust-stability",
    ]
    assert doc["results"]["controller"]["bandwidth"] == 50.0
    res = runner.invoke(app, ["ltr", "--frf", str(CSV), "--bandwidth", "60", "--json", "-"])
    assert res.exit_code == 1
    doc = json.loads(res.stdout)
    failed = [g["id"] for g in doc["gates"] if not g["passed"]]
    assert failed == ["robust-stability"]


def test_ltr_recovery_option_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "loop.png"
    res = runner.invoke(app, ["ltr", "--recovery", "1e26", "--plot", str(png), "--json", "-"])
    assert res.exit_code in (0, 1)
    doc = json.loads(res.stdout)
    assert doc["results"]["controller"]["recovery"] == 1e26
    assert doc["results"]["controller"]["recovery_automatic"] is False
    assert png.stat().st_size > 10_000


def test_plot_loop_draws_the_loop(design: ltr.LtrDesign) -> None:
    from ambdesign.plots.control import plot_loop

    fig = plot_loop(design)
    mag = fig.axes[0]
    line = next(ln for ln in mag.get_lines() if ln.get_label() == "loop L = G K")
    assert np.allclose(line.get_ydata(), 20 * np.log10(np.abs(design.loop)))
    assert mag.get_ylabel() == "magnitude [dB]"
    assert fig.axes[1].get_xlabel() == "frequency [Hz]"
