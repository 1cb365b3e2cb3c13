"""The README's sentences about verdicts are what the tool says (issue 21: docs true to the code).

Each number is read out of the README's prose and recomputed here from the bundled spec,
the spec ``ambdesign init`` writes, and the fixed-point reading, so an edit to the fan or
to a gate that changes a verdict fails this test until the prose is updated.
"""

from __future__ import annotations

import re
from pathlib import Path

from ambdesign.cli.check import starter_spec
from ambdesign.gates.verdict import run_check
from ambdesign.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
FAN = ROOT / "configs" / "fan.yaml"


def _errors(path: Path) -> list[str]:
    outcome = run_check(load_spec(path), spec_label=path.name)
    return [g.id for g in outcome.gates if g.blocking]


def _beside_the_fan(tmp_path: Path, text: str) -> Path:
    for data in FAN.parent.glob("fan-frf.*"):
        (tmp_path / data.name).write_bytes(data.read_bytes())
    (tmp_path / "actuator-force.csv").write_bytes((FAN.parent / "actuator-force.csv").read_bytes())
    path = tmp_path / "fan.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_init_verdict_stated_in_the_readme(tmp_path: Path) -> None:
    prose = README.replace("\n", " ")
    m = re.search(r"reports (\d+) error gates where the bundled spec reports (\d+)", prose)
    assert m, "README states init's verdict"
    started = _errors(_beside_the_fan(tmp_path, starter_spec(FAN.read_text(encoding="utf-8"))))
    bundled = _errors(FAN)
    assert (len(started), len(bundled)) == (int(m.group(1)), int(m.group(2)))
    relaxed = re.search(r"with its (\w+) gate relaxations commented", README.replace("\n", " "))
    assert relaxed is not None
    words = {"two": 2, "three": 3, "four": 4, "five": 5}
    assert len(set(started) - set(bundled)) == words[relaxed.group(1)]


def test_fixed_point_verdict_stated_in_the_readme(tmp_path: Path) -> None:
    text = FAN.read_text(encoding="utf-8").replace("\nrotor:\n", "\nrotor:\n  model: fixed-point\n", 1)
    assert "model: fixed-point" in text
    assert "as an assumption) passes too" in README.replace("\n", " ")
    assert _errors(_beside_the_fan(tmp_path, text)) == []
    assert _errors(FAN) == []
    assert "The bundled fan **passes**" in README


def test_failing_example_verdict_stated_in_the_readme() -> None:
    prose = README.replace("\n", " ")
    m = re.search(r"`ambdesign check configs/fan-unstable.yaml` fails (\d+) error gates", prose)
    assert m, "README states the failing example's verdict"
    errors = _errors(ROOT / "configs" / "fan-unstable.yaml")
    assert len(errors) == int(m.group(1))
    assert "static-stability" in errors
