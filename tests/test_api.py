"""The public Python API (docs/api.md): its worked example runs as written, and agrees with the CLI."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ambdesign
from ambdesign.errors import SpecError

ROOT = Path(__file__).resolve().parents[1]
API_DOC = ROOT / "docs" / "api.md"


def _example() -> str:
    text = API_DOC.read_text(encoding="utf-8")
    block = text.split("<!-- api-example:start -->", 1)[1].split("<!-- api-example:end -->", 1)[0]
    m = re.search(r"```python\n(.*?)```", block, flags=re.S)
    assert m, "docs/api.md has no python block between the api-example markers"
    return m.group(1)


def _ltr_json() -> dict[str, Any]:
    """What `ambdesign ltr --json -` reports for the bundled fan (a separate process: the CLI itself)."""
    out = subprocess.run(
        [sys.executable, "-m", "ambdesign", "ltr", "--json", "-"],
        capture_output=True, text=True, check=True,
    )
    doc: dict[str, Any] = json.loads(out.stdout)
    return doc


@pytest.fixture(scope="module")
def example_namespace() -> dict[str, Any]:
    """Run the docs/api.md example as it stands; keep its variables."""
    ns: dict[str, Any] = {"__name__": "api_example"}
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(_example(), str(API_DOC), "exec"), ns)
    ns["_printed"] = buf.getvalue()
    return ns


def test_example_closed_loop_poles_are_those_ltr_reports(example_namespace: dict[str, Any]) -> None:
    """Must show: python-control's feedback(plant, ctrl) has the poles `ambdesign ltr` reports, within 1e-6.

    Source of the expected values: the CLI's own JSON (its eigen-solve of its
    closed-loop matrix), an independent path from python-control's feedback
    interconnection of the two exported StateSpace objects.
    """
    import control

    loop = example_namespace["loop"]
    assert isinstance(loop, control.StateSpace)
    got = np.sort_complex(np.asarray(loop.poles()))
    reported = _ltr_json()["results"]["controller"]["closed_loop_poles"]
    want = np.sort_complex(np.array([complex(re_, im) for re_, im in reported]))
    assert got.shape == want.shape
    # relative 1e-6 of each pole's magnitude (the pair at -690 rad/s is nearly double)
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=0)


def test_example_verdict_is_the_clis(example_namespace: dict[str, Any]) -> None:
    outcome = example_namespace["outcome"]
    out = subprocess.run(
        [sys.executable, "-m", "ambdesign", "check", "--json", "-"],
        capture_output=True, text=True, check=False,
    )
    cli = json.loads(out.stdout)
    assert outcome.passed == cli["passed"]
    assert out.returncode == (0 if cli["passed"] else 1)
    assert [(g.id, g.status) for g in outcome.gates] == [(g["id"], g["status"]) for g in cli["gates"]]
    for g, c in zip(outcome.gates, cli["gates"], strict=True):
        for mine, theirs in ((g.value, c["value"]), (g.limit, c["limit"])):
            if theirs is None:  # not run, or no such quantity (an unstable rotor): None in both
                assert mine is None
            else:
                assert mine == pytest.approx(float(theirs), rel=1e-12)
    # a failing warning gate is "warn" in the API, the JSON and the CLI's table alike
    warned = [g.id for g in outcome.gates if g.status == "warn"]
    assert warned
    assert all(not g.passed and g.severity == "warning" for g in outcome.gates if g.id in warned)
    table = subprocess.run(
        [sys.executable, "-m", "ambdesign", "check"], capture_output=True, text=True, check=False,
        env={**os.environ, "COLUMNS": "200"},
    ).stdout
    for gid in warned:
        assert any(line.split()[:4] == ["│", "warn", "│", gid] for line in table.splitlines()), gid
    assert f"verdict: {outcome.summary}" in example_namespace["_printed"]
    assert f"verdict: {outcome.summary}" in table.splitlines()[0]


def test_plant_and_controller_units_and_sign(fan_design: Any) -> None:
    """Plant DC gain is eq. 10's 10 / -1e5 = -1e-4 m/A (negated to the project's sign, upward
    position): |G(0)| = 1e-4 m/A; the controller is continuous and its discrete form has dt = 1/10 kHz."""
    import control

    plant = ambdesign.plant(fan_design)
    P = plant.to_control()
    assert P.dt == 0
    assert P.ninputs == 1
    assert P.noutputs == 1
    assert P.input_labels == ["i"]
    assert P.output_labels == ["z"]
    assert abs(float(np.real(control.dcgain(P)))) == pytest.approx(10 / 1e5, rel=1e-9)
    ctrl = ambdesign.controller(fan_design)
    assert ctrl.sign == -1
    K = ctrl.to_control()
    assert K.dt == 0
    assert K.input_labels == ["z"]
    assert K.output_labels == ["i"]
    Kd = ctrl.to_control(discrete=True)
    assert Kd.dt == pytest.approx(1 / 10_000.0)  # fan.yaml: sample_rate 10 kHz
    # the continuous K matches the CLI's controller matrices exactly (same realisation)
    exported = _ltr_json()["results"]["controller"]["controller"]
    np.testing.assert_array_equal(K.A, np.array(exported["A"]))


def test_results_mapping_gives_calculator_objects(fan_design: Any) -> None:
    from ambdesign.rotor.campbell import Campbell

    res = ambdesign.results(fan_design)
    assert isinstance(res["campbell"], Campbell)
    assert ambdesign.results(fan_design) is res  # shared by check, plant and controller


def test_load_raises_located_spec_error(tmp_path: Path, fan_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(fan_path.read_text(encoding="utf-8").replace("mass: 0.2 kg", "mass: -3 kg"), "utf-8")
    with pytest.raises(SpecError) as info:
        ambdesign.load(bad)
    (p,) = [p for p in info.value.problems if p.field == "rotor.mass"]
    assert p.file.endswith("bad.yaml")
    assert p.line == 11


def test_import_ambdesign_stays_light() -> None:
    """`import ambdesign` and attribute access up to the call import neither python-control nor numpy."""
    probe = (
        "import sys, ambdesign\n"
        "f = ambdesign.load\n"
        "print(' '.join(sorted(m for m in ('control', 'numpy', 'matplotlib') if m in sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    probe = (
        "import sys, ambdesign\n"
        "d = ambdesign.load(ambdesign.bundled_spec())\n"
        "ambdesign.check(d); ambdesign.plant(d); ambdesign.controller(d)\n"
        "print('control' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"  # python-control only inside to_control()


def test_unknown_attribute_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        ambdesign.nope
