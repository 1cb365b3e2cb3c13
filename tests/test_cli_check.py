"""``ambdesign check``, ``init`` and ``schema`` through the CLI (exit codes, messages, outputs)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import pytest
from typer.testing import CliRunner

from ambdesign.cli.app import app, main

runner = CliRunner()


def run(*args: str) -> tuple[int, str, str]:
    """Run through main() (the real error boundary), capturing output."""
    proc = subprocess.run(
        [sys.executable, "-m", "ambdesign", *args], capture_output=True, text=True, check=False
    )
    return proc.returncode, proc.stdout, proc.stderr


def test_check_bundled_fan_passes() -> None:
    """The bundled fan's bearing II rings were found by ``ambdesign design
    configs/fan-rings.design.yaml``: statically stable as a free body, every error gate passes."""
    result = runner.invoke(app, ["check"])
    assert result.exit_code == 0, result.output
    assert "verdict: PASS" in result.output
    rows = [line for line in result.output.splitlines() if "static-stability" in line and "│" in line]
    assert rows
    assert "pass" in rows[0]
    assert "Free rigid rotor" in result.output
    # the quasi-static run-up stays inside every clearance: no minimum acceleration to name
    runup = runner.invoke(app, ["runup"])
    assert runup.exit_code == 0, runup.output
    assert "needs no minimum acceleration" in runup.output.replace("\n", " ")


def test_check_failing_example_fails_static_stability(unstable_path: Path, fan_fixed_path: Path) -> None:
    """The first rings make the fan statically unstable as a free body (docs/rotor.md); the
    paper's reading (Table 1 alone, fixed-point model) fails only the run-up at bearing II's
    0.5 mm radial air gap (docs/rotor.md: 700 rad/s^2 against ~1,400 needed), its model named as
    an assumption."""
    result = runner.invoke(app, ["check", str(unstable_path)])
    assert result.exit_code == 1, result.output
    assert "verdict: FAIL" in result.output
    assert "static-stability: Statically unstable" in result.output
    # the gates that fail for want of a value (rotor unstable) show no number, not "nan"
    rows = [line for line in result.output.splitlines() if "runup-amplitude" in line and "FAIL" in line]
    assert rows
    assert " nan " not in rows[0]
    assert "│              - │" in rows[0], rows
    result = runner.invoke(app, ["check", str(fan_fixed_path)])
    assert result.exit_code == 1, result.output
    # two not run: the bending gates, without rotor.shaft
    assert "verdict: FAIL: 1 error gate, 7 warnings, 2 not run; cause runup-amplitude" in result.output
    assert "binding peak is 617 um at clearance II top" in result.output
    assert "radial-resonance-free" in result.output
    assert "Assumed: fixed-point model" in result.output


def test_check_json_schema_and_determinism(tmp_path: Path, fan_fixed_path: Path) -> None:
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert runner.invoke(app, ["check", str(fan_fixed_path), "--json", str(a)]).exit_code == 1
    assert runner.invoke(app, ["check", str(fan_fixed_path), "--json", str(b)]).exit_code == 1
    assert a.read_bytes() == b.read_bytes()
    doc = json.loads(a.read_text())
    assert {"ambdesign", "spec", "passed", "model", "gates", "results"} <= set(doc)
    assert doc["passed"] is False
    assert [g["id"] for g in doc["gates"] if g["status"] == "fail" and g["severity"] == "error"] == [
        "runup-amplitude"
    ]
    assert [p["name"] for p in doc["results"]["runup"]["planes"]] == ["II bottom", "II top"]
    assert doc["model"]["rotor"] == "fixed-point"
    assert doc["model"]["note"].startswith("Assumed: fixed-point model")
    for g in doc["gates"]:
        assert {"id", "title", "passed", "severity", "value", "limit", "unit"} <= set(g)
    # m W_r^2 = 0.2 kg (4000 rpm)^2 = 35,091.93 N/m (Yeh 2015 sec. 2 prints 35,092)
    assert doc["results"]["bounds"]["radial_resonance_free"] == pytest.approx(
        0.2 * (4000 * 2 * math.pi / 60) ** 2, rel=1e-12
    )


def test_check_json_to_stdout() -> None:
    result = runner.invoke(app, ["check", "--json", "-"])
    assert result.exit_code == 0
    doc = json.loads(result.stdout)
    assert doc["passed"] is True
    assert doc["model"]["rotor"] == "free"


def test_outputs_not_overwritten_without_force(tmp_path: Path) -> None:
    out = tmp_path / "v.json"
    out.write_text("mine")
    code, _, err = run("check", "--json", str(out))
    assert code == 2
    assert "--force" in err
    assert out.read_text() == "mine"
    code, _, _ = run("check", "--json", str(out), "--force")
    assert code == 0  # the bundled fan passes
    assert json.loads(out.read_text())["passed"] is True


def test_failing_gate_exits_1_with_junit(tmp_path: Path, fan_fixed_path: Path, write_spec: Any) -> None:
    weak = fan_fixed_path.read_text().replace("rated_speed: 4000 rpm", "rated_speed: 6000 rpm")
    spec = write_spec(tmp_path, weak, "weak.yaml")
    junit = tmp_path / "gates.xml"
    result = runner.invoke(app, ["check", str(spec), "--junit", str(junit)])
    assert result.exit_code == 1, result.output
    assert "FAIL" in result.output
    root = ET.parse(junit).getroot()
    cases = {c.get("name"): c for c in root.iter("testcase")}
    failure = cases["radial-resonance-free"].find("failure")
    assert failure is not None
    assert "m W_r^2" in (failure.text or "")
    assert cases["tilt-crossing-free"].find("skipped") is not None  # relaxed to a warning
    assert int(root.get("failures", "0")) >= 1


def test_several_specs_worst_exit_code(tmp_path: Path, fan_path: Path, write_spec: Any) -> None:
    bad = write_spec(tmp_path, fan_path.read_text().replace("mass: 0.2 kg", "mass: 0.2 rpm"), "bad.yaml")
    out = tmp_path / "all.json"
    code, _, err = run("check", str(fan_path), str(bad), "--json", str(out))
    assert code == 2
    assert f"{bad}:" in err
    assert "rotor.mass" in err
    docs = json.loads(out.read_text())
    assert isinstance(docs, list)
    # one entry per spec named (issue 14): the invalid one is an error entry, not left out
    assert [d["spec"] for d in docs] == [str(fan_path), str(bad)]
    assert "error" not in docs[0]  # checked: a verdict, whichever it is
    assert docs[1]["passed"] is False
    assert docs[1]["error"]["exit_code"] == 2
    assert any("rotor.mass" in m for m in docs[1]["error"]["messages"])


def test_invalid_spec_no_traceback(tmp_path: Path, fan_path: Path, write_spec: Any) -> None:
    bad = write_spec(tmp_path, fan_path.read_text().replace("turns: 300", "turns: three hundred"), "bad.yaml")
    code, _, err = run("check", str(bad))
    assert code == 2
    assert "Traceback" not in err
    line = next(x for x in err.splitlines() if "active_bearing.turns" in x)
    assert line.startswith("error: ")
    assert f"{bad}:" in line
    code, _, err = run("--debug", "check", str(bad))
    assert code == 2
    assert "Traceback" in err


def test_missing_spec_file() -> None:
    code, _, err = run("check", "nowhere.yaml")
    assert code == 2
    assert "nowhere.yaml" in err
    assert "does not exist" in err


def test_init_writes_and_refuses(tmp_path: Path, fan_path: Path) -> None:
    target = tmp_path / "fan.yaml"
    code, _, _ = run("init", str(target))
    assert code == 0
    written = target.read_text()
    bundled = fan_path.read_text()
    head = bundled.split("\ngates:\n")[0]
    assert written.startswith(head)  # the fan, ranges derived (commented) ...
    assert "\n  speed_range:" not in written
    assert "\n# gates:\n" in written  # ... and its paper-specific relaxations commented out
    assert "\ngates:" not in written
    target.write_text("edited")
    code, _, err = run("init", str(target))
    assert code == 2
    assert "--force" in err
    assert target.read_text() == "edited"
    assert run("init", str(target), "--force")[0] == 0
    assert runner.invoke(app, ["check", str(target)]).exit_code == 1  # the 3 relaxed gates are errors again
    moved = tmp_path / "moved.yaml"
    moved.write_text(written.replace("rated_speed: 4000 rpm", "rated_speed: 3000 rpm"))
    from ambdesign.spec import load_spec

    d = load_spec(moved)
    assert d.analysis.speed_max == pytest.approx(1.25 * d.rotor.rated_speed)
    assert d.analysis.operating_max == pytest.approx(d.rotor.rated_speed)


def test_schema_prints_json() -> None:
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    assert schema["title"] == "ambdesign design spec"


def test_help_and_version() -> None:
    assert "check" in runner.invoke(app, ["--help"]).output
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


def test_json_does_not_depend_on_install_location() -> None:
    text = runner.invoke(app, ["check", "--json", "-"]).stdout
    root = str(Path(__file__).resolve().parents[1])
    assert root not in text
    assert "site-packages" not in text


@pytest.mark.parametrize(
    "args", [("check", "--nope"), ("nope",), ("ltr", "--recovery", "abc"), ("check", "--quiet=3")]
)
def test_usage_errors_exit_2_without_traceback(args: tuple[str, ...]) -> None:
    code, _, err = run(*args)
    assert code == 2
    assert "Traceback" not in err
    assert "Error:" in err
