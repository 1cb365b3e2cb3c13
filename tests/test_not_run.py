"""Gates that do not run are reported (issue 16): table, JSON (status not-run, reason), JUnit (skipped).

Expected facts come from the spec text: a spec without ``liftoff:`` cannot
simulate a lift-off, one without ``measured.frf`` and structural modes has no
modelling error for the small-gain test, one whose bearings state no Table 1
values has nothing for the Earnshaw consistency check.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from ambdesign.gates import gate_ids

LIFTOFF_GATES = ("liftoff-settling", "liftoff-peak-current", "liftoff-steady-current")


def _without(text: str, section: str) -> str:
    """The spec text without a top-level section (and its indented lines)."""
    return re.sub(rf"(?m)^{section}:.*\n(?:(?:[ #].*)?\n)*?(?=^\S)", "", text)


def _spec_without_liftoff_and_frf(fan_path: Path) -> str:
    text = _without(fan_path.read_text(encoding="utf-8"), "liftoff")
    text = text.replace("  frf: fan-frf.csv", "  # no frf")
    assert "liftoff:" not in text
    assert "frf: fan-frf.csv" not in text
    return text + (
        "  liftoff-settling:\n    severity: warning\n    reason: relaxed for a test\n"
    )


def _run(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ambdesign", *map(str, args)], capture_output=True, text=True, check=False
    )


def test_every_known_gate_is_listed_with_its_reason(tmp_path: Path, fan_path: Path, write_spec: Any) -> None:
    spec = write_spec(tmp_path, _spec_without_liftoff_and_frf(fan_path))
    proc = _run("check", spec, "--json", tmp_path / "v.json", "--junit", tmp_path / "v.xml")
    assert proc.returncode in (0, 1), proc.stderr
    doc = json.loads((tmp_path / "v.json").read_text(encoding="utf-8"))
    assert [g["id"] for g in doc["gates"]] == gate_ids()  # every gate the tool knows, in order
    status = {g["id"]: g for g in doc["gates"]}
    for gid in (*LIFTOFF_GATES, "robust-stability"):
        assert status[gid]["status"] == "not-run", gid
        assert status[gid]["value"] is None
        assert status[gid]["passed"] is False
    assert "liftoff:" in status["liftoff-settling"]["not_run_reason"]
    assert "measured.frf" in status["robust-stability"]["not_run_reason"]
    assert status["closed-loop-stable"]["status"] == "pass"
    # JUnit: skipped with the reason
    root = ET.parse(tmp_path / "v.xml").getroot()
    cases = {c.get("name"): c for c in root.iter("testcase")}
    assert set(cases) == set(gate_ids())
    skipped = cases["robust-stability"].find("skipped")
    assert skipped is not None
    assert "measured.frf" in (skipped.get("message") or "")
    # the table shows the rows; the relaxation of a gate that did not run is a warning
    assert "not run" in proc.stdout
    for gid in (*LIFTOFF_GATES, "robust-stability"):
        assert gid in proc.stdout
    assert re.search(r"warning:.*gates\.liftoff-settling relaxes a gate that did not run", proc.stderr)
    assert doc["warnings"]
    assert "liftoff-settling" in doc["warnings"][0]
    assert "6 not run" in proc.stdout  # the four above and the two shaft gates (no rotor.shaft)


def test_a_disabled_gate_is_not_run_and_does_not_fail(
    tmp_path: Path, fan_path: Path, write_spec: Any
) -> None:
    text = fan_path.read_text(encoding="utf-8") + (
        "  phase-margin:\n    enabled: false\n    reason: checked on the bench instead\n"
    )
    spec = write_spec(tmp_path, text)
    proc = _run("check", spec, "--json", "-")
    doc = json.loads(proc.stdout)
    (pm,) = [g for g in doc["gates"] if g["id"] == "phase-margin"]
    assert pm["status"] == "not-run"
    assert "enabled: false" in pm["not_run_reason"]
    assert doc["warnings"] == []  # disabling is not a relaxation that went unused


def test_not_run_gate_never_blocks(fan_design: Any) -> None:
    import dataclasses

    from ambdesign import check

    design = dataclasses.replace(fan_design, liftoff=None)
    outcome = check(design)
    rows = {g.id: g for g in outcome.gates}
    assert all(rows[g].status == "not-run" and not rows[g].blocking for g in LIFTOFF_GATES)
