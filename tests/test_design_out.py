"""``ambdesign design --out`` into block and flow mappings: ``check`` on the written spec gives the
gate values the optimiser reported, and a spec the chosen design cannot be written into is refused
before any evaluation.

The reference is ``ambdesign check`` run on the written file (an independent reading of the text),
compared with the batched evaluation of the same candidate that the optimiser ranked by.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import yaml

from ambdesign.cli.app import main
from ambdesign.design.evaluate import backend
from ambdesign.design.outputs import run_design
from ambdesign.design.schema import load_problem
from ambdesign.errors import SpecError
from ambdesign.spec import bundled_spec_path

#: the fan's rotor section written as one flow mapping over four lines, comments between them
FLOW_ROTOR = """rotor: {mass: 0.2 kg, inertia_transverse: 3e-4 kg*m^2, inertia_polar: 1.4e-4 kg*m^2,  # sec. 2
        cg_to_pivot: 22 mm, unbalance: {eccentricity: 85 um}, rated_speed: 4000 rpm,
        bearing_gap: 0.5 mm, vibration_limit: 0.25 mm, damping_ratio: 0.02,   # assumed
        clearances: [{name: II bottom, z: 22.065 mm, radial: 0.5 mm},
                     {name: II top, z: 28.065 mm, radial: 0.5 mm}]}

"""

#: one variable in a block mapping, two in the flow mapping (one nested), an override the flow lacks
PROBLEM = """spec: fan.yaml
overrides: {rotor.model: fixed-point}
variables:
  - {path: "passive_bearings[II].stated.radial_stiffness", low: 10000 N/m, high: 60000 N/m}
  - {path: rotor.damping_ratio, low: 0.02, high: 0.2}
  - {path: rotor.unbalance.eccentricity, low: 10 um, high: 85 um}
objectives:
  - {minimize: "passive_bearings[II].stated.radial_stiffness"}
constraints:
  gates: [radial-resonance-free, unbalance-amplitude, runup-amplitude]
algorithm: {population: 8, generations: 2}
seed: 1
"""


def _flow_spec(folder: Path) -> Path:
    src = bundled_spec_path()
    text = src.read_text()
    text = text[: text.index("rotor:\n")] + FLOW_ROTOR + text[text.index("runup:\n") :]
    for name in ("fan-frf.csv", "actuator-force.csv"):
        shutil.copy(src.parent / name, folder / name)
    spec = folder / "fan.yaml"
    spec.write_text(text, encoding="utf-8")
    return spec


def test_out_into_a_flow_mapping_round_trips_through_check(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    _flow_spec(tmp_path)
    (tmp_path / "problem.yaml").write_text(PROBLEM, encoding="utf-8")
    problem = load_problem(tmp_path / "problem.yaml")
    with backend() as b:
        r = run_design(problem, b)
    assert r.feasible
    i = r.choice.best
    best = tmp_path / "best.yaml"
    best.write_text(r.spec_text, encoding="utf-8")
    # the values stand where they were, inside the flow mapping, each line commented as in a block
    lines = r.spec_text.splitlines()
    rotor = [ln for ln in lines if "damping_ratio:" in ln and "vibration_limit" in ln]
    assert len(rotor) == 1
    assert "# ambdesign design: damping_ratio was 0.02; found by" in rotor[0]
    assert "# assumed" not in rotor[0]  # the old comment described the old value
    assert any("unbalance: {eccentricity: " in ln and "eccentricity was 85 um" in ln for ln in lines)
    assert any(ln.rstrip().endswith("added model; override in " + problem.file) for ln in lines)
    data = yaml.safe_load(r.spec_text)["rotor"]
    assert data["model"] == "fixed-point"
    assert data["clearances"][1]["name"] == "II top"  # the rest of the flow mapping untouched
    # check on the written file: the gate values the batched evaluation reported for the candidate
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["check", str(best), "--json", str(tmp_path / "check.json")])
    checked = {g["id"]: g for g in json.loads((tmp_path / "check.json").read_text())["gates"]}
    for j, gid in enumerate(problem.study.gates):
        assert checked[gid]["status"] == "pass", gid
        # one candidate alone against a batch of eight: equal to rounding (1e-12 relative)
        assert checked[gid]["value"] == pytest.approx(r.evaluated.value[i, j], rel=1e-12, abs=0.0), gid
    reported = {g.id: g for g in r.verified.gates}
    for gid, g in checked.items():
        assert g["value"] == reported[gid].value, gid  # the table's and the JSON's values exactly


def test_a_spec_the_design_cannot_be_written_into_is_refused_before_any_evaluation(
    tmp_path: Path, capsys  # type: ignore[no-untyped-def]
) -> None:
    # the override replaces the liftoff section by a value: no edit of the text can write that
    text = PROBLEM.replace("spec: fan.yaml\n", "").replace(
        "overrides: {rotor.model: fixed-point}", "overrides: {rotor.model: fixed-point, liftoff: null}"
    )
    p = tmp_path / "problem.yaml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError) as info:
        load_problem(p)
    msg = str(info.value.problems[0])
    assert msg.startswith(f"{p}:1:")
    assert "overrides.liftoff: expected a value to replace at liftoff in fan.yaml (bundled), instead " in msg
    with pytest.raises(SystemExit) as exc:
        main(["design", str(p)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "generation" not in err  # refused before the first population


def test_check_disagreeing_with_the_batched_evaluation_is_said_not_hidden(
    tmp_path: Path,
    capsys,  # type: ignore[no-untyped-def]
    monkeypatch,  # type: ignore[no-untyped-def]
) -> None:
    # a candidate is reported feasible only when check on its written spec agrees; when it never
    # does, exit 1 says so instead of naming no failing gate
    from ambdesign.design import outputs

    real = outputs.verify

    def disagreeing(problem, text):  # type: ignore[no-untyped-def]
        v = real(problem, text)
        return outputs.Verified(v.gates, v.passed, False)

    monkeypatch.setattr(outputs, "verify", disagreeing)
    text = PROBLEM.replace("spec: fan.yaml\n", "").replace("generations: 2", "generations: 1")
    (tmp_path / "problem.yaml").write_text(text, encoding="utf-8")
    with pytest.raises(SystemExit) as exc:
        main(["design", str(tmp_path / "problem.yaml")])
    assert exc.value.code == 1
    printed = " ".join(capsys.readouterr().out.split())
    assert "did not in check on their written specs" in printed
