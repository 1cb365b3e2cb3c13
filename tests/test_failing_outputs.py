"""A failing design reads as well as a passing one (issue 21): one valid failing spec per cause.

Each spec is configs/fan.yaml changed in one place (the unstable rotor is the
bundled fan itself; the others start from its paper reading, Table 1 alone,
which passes). For each: ``check`` exits 1 (a verdict, never 2); no NaN or
infinity in the table, the JSON (parsed strictly), the JUnit or the Markdown
report; every failing gate keeps the limit it has on the passing fan; the
gates that fail because of the root cause say so in a few words, the cause
is explained once; the verdict opens and ends the output, and the table fits
80 columns.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import pytest

from conftest import UNSTABLE, _write_spec, table_1_only

#: a word that is a non-finite number (not "info", not "infinite")
NON_FINITE = re.compile(r"(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])", re.IGNORECASE)


def _paper_reading() -> str:
    """The fan's paper reading, run up at 1,500 rad/s^2: it passes (exit 0). Since issue 23 it fails
    runup-amplitude at bearing II's clearance at the spec's 700 rad/s^2 (README: it needs 1,411),
    and every case below must fail for its own reason only."""
    return _replace(table_1_only(UNSTABLE.read_text(encoding="utf-8")), "acceleration: 700 rad/s^2",
                    "acceleration: 1500 rad/s^2")


def _replace(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


#: case -> (spec text, root-cause gate, gates that must fail because of it, limits that legitimately
#: follow the change: gate id -> expected limit)
CASES: dict[str, tuple[Any, str, tuple[str, ...], dict[str, float]]] = {
    # the first rings make the fan a free body with a divergent mode (configs/fan-unstable.yaml)
    "unstable-rotor": (
        lambda: UNSTABLE.read_text(encoding="utf-8"),
        "static-stability",
        ("radial-resonance-free", "unbalance-amplitude", "runup-amplitude", "critical-speed-separation"),
        {},
    ),
    # 100 rad/s^2 is far below the 607 rad/s^2 the tilt resonance needs (configs/fan.yaml, runup:)
    "slow-runup": (
        lambda: _replace(_paper_reading(), "acceleration: 1500 rad/s^2", "acceleration: 100 rad/s^2"),
        "runup-amplitude",
        (),
        {},
    ),
    # bearing I lifting 10 N instead of 49.44 N: the actuator would have to push 13 N
    "pushing-actuator": (
        lambda: _replace(_paper_reading(), "axial_force: 49.44 N", "axial_force: 10 N"),
        "actuator-direction",
        ("current-headroom", "liftoff-settling", "liftoff-peak-current", "steady-current", "coil-power",
         "liftoff-steady-current", "static-stiffness"),
        {},
    ),
    # a 3 kHz design sampled at 10 kHz with one sample of delay: the loop that runs is unstable
    "sampled-loop-unstable": (
        lambda: _replace(_paper_reading(), "bandwidth: 50 Hz ", "bandwidth: 3 kHz "),
        "closed-loop-stable",
        ("gain-margin", "phase-margin", "delay-margin", "peak-sensitivity", "robust-stability",
         "liftoff-settling", "liftoff-peak-current"),
        {},
    ),
    # a 1 A amplifier for a lift-off that needs 2.4 A (paper Fig. 12): held at the limit, it never settles
    "current-limit-too-small": (
        lambda: _replace(_paper_reading(), "current_limit: 3 A", "current_limit: 1 A"),
        "liftoff-settling",
        (),
        {},
    ),
}


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "COLUMNS": "80"}
    return subprocess.run([sys.executable, "-m", "ambdesign", *args], capture_output=True, text=True,
                          check=False, cwd=cwd, env=env)


def _run_here(*args: str, cwd: Path, monkeypatch: pytest.MonkeyPatch) -> subprocess.CompletedProcess[str]:
    """:func:`_run` in this process (the CLI's own ``main``, its error boundary and exit code; 80
    columns; tests/fuzz_cli.py's ``run_cli``): the cases read what the CLI writes, not how a process
    starts, and a Python start-up with its imports cost about 3 s a case. ``passing_limits`` keeps a
    real subprocess."""
    from fuzz_cli import run_cli

    monkeypatch.chdir(cwd)
    monkeypatch.setenv("COLUMNS", "80")
    out = run_cli(list(args), seconds=300.0)
    assert out.crash is None, out.crash
    return subprocess.CompletedProcess(["ambdesign", *args], out.code, out.out, out.err)


def _strict(text: str) -> Any:
    def refuse(name: str) -> None:
        raise AssertionError(f"non-finite constant {name} in the JSON")

    return json.loads(text, parse_constant=refuse)


def _numbers(obj: Any) -> list[Any]:
    """Every scalar of a JSON document (to check that no string stands in for a number)."""
    if isinstance(obj, dict):
        return [x for v in obj.values() for x in _numbers(v)]
    if isinstance(obj, list):
        return [x for v in obj for x in _numbers(v)]
    return [obj]


@pytest.fixture(scope="module")
def passing_limits(tmp_path_factory: pytest.TempPathFactory) -> dict[str, float]:
    """The limit of every gate on the passing fan (its paper reading, exit 0)."""
    folder = tmp_path_factory.mktemp("passing")
    spec = _write_spec(folder, _paper_reading(), "fan.yaml")
    proc = _run("check", str(spec), "--json", "-", cwd=folder)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr
    doc = _strict(proc.stdout)
    return {g["id"]: g["limit"] for g in doc["gates"] if g["limit"] is not None}


@pytest.mark.parametrize("case", list(CASES))
def test_failing_design_reads_as_well_as_a_passing_one(
    case: str, tmp_path: Path, passing_limits: dict[str, float], monkeypatch: pytest.MonkeyPatch
) -> None:
    make, root, dependents, own_limits = CASES[case]
    spec = _write_spec(tmp_path, make(), "spec.yaml")
    proc = _run_here("check", str(spec), "--json", "check.json", "--junit", "junit.xml", cwd=tmp_path,
                     monkeypatch=monkeypatch)
    assert proc.returncode == 1, proc.stdout[-3000:] + proc.stderr  # a verdict, never 2
    assert "Traceback" not in proc.stderr

    # the table: no non-finite number; the verdict first and last; 80 columns
    table = proc.stdout
    assert not NON_FINITE.search(table), NON_FINITE.search(table)
    lines = [line for line in table.splitlines() if line.strip()]
    assert lines[0].startswith("verdict: FAIL")
    # at 80 columns a long verdict wraps onto a second line: the block before the table's
    # title opens the output, and the same block closes it
    title = next(i for i, line in enumerate(lines) if line.startswith("Yeh (2015)"))  # the design name
    opening = lines[:title]
    assert lines[-len(opening):] == opening
    verdict = " ".join(line.strip() for line in opening)
    assert root in verdict  # the root cause is named in the verdict
    rows = [line for line in lines if re.match(r"^(pass|FAIL|warn|n/a) ", line)]
    assert len(rows) >= 20  # the compact table: one line per gate, not stacked blocks
    assert max(len(line) for line in rows) <= 80

    # the JSON, parsed strictly: no NaN, no infinity, no string in a number's place
    doc = _strict((tmp_path / "check.json").read_text(encoding="utf-8"))
    assert doc["passed"] is False
    assert root in doc["root_causes"]
    assert doc["verdict"] == verdict.removeprefix("verdict: ")
    for x in _numbers(doc):
        assert not (isinstance(x, str) and NON_FINITE.fullmatch(x.strip())), x
    for g in doc["gates"]:  # the sentences too: no "nan um", no "inf ms"
        assert not NON_FINITE.search(g["explanation"]), g["explanation"]
    gates = {g["id"]: g for g in doc["gates"]}
    assert gates[root]["status"] == "fail"
    assert gates[root]["because"] is None
    for g in gates.values():
        if g["status"] in ("fail", "warn"):
            # a failing gate keeps its limit: the one it has on the passing fan
            want = own_limits.get(g["id"], passing_limits.get(g["id"]))
            assert g["limit"] == pytest.approx(want, rel=1e-12), g["id"]
        if g["value"] is None and g["status"] != "not-run":
            assert g["margin"] is None
            assert g["difference"] is None
            assert g["missing"] in ("does not exist", "unbounded"), g["id"]
    for gid in dependents:
        g = gates[gid]
        assert g["status"] in ("fail", "warn"), gid
        assert g["because"] == root, gid
        assert g["explanation"].startswith(f"because {root} fails"), gid
        assert len(g["explanation"]) < 100, g["explanation"]  # a few words: the cause is said once
    if dependents:  # one line lists the gates failing because of the cause; the cause is not repeated
        assert table.count(f"because {root} fails") == 1

    # JUnit: every message and text finite
    xml = (tmp_path / "junit.xml").read_text(encoding="utf-8")
    ET.fromstring(xml)
    assert not NON_FINITE.search(xml), NON_FINITE.search(xml)
    assert xml.count('type="GateFailed"') == sum(
        1 for g in gates.values() if g["status"] == "fail"
    )


@pytest.mark.parametrize("case", ["pushing-actuator", "unstable-rotor"])
def test_markdown_report_of_a_failing_design_has_no_non_finite_number(
    case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The report's tables print a dash and the reason once, never ``nan um``, ``inf ms``."""
    make, root, _, _ = CASES[case]
    spec = _write_spec(tmp_path, make(), "spec.yaml")
    proc = _run_here("-q", "report", str(spec), "-o", "out", cwd=tmp_path, monkeypatch=monkeypatch)
    assert proc.returncode == 1, proc.stderr[-3000:]
    md = (tmp_path / "out" / "report.md").read_text(encoding="utf-8")
    html = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    found = NON_FINITE.search(md)
    assert found is None, md[max(0, found.start() - 200):found.end() + 50]
    assert _strict((tmp_path / "out" / "check.json").read_text(encoding="utf-8"))["passed"] is False
    assert f"because {root} fails" in md
    text = re.sub(r"data:[^\"']+", "", html)  # the figures' base64 is no number
    assert NON_FINITE.search(text) is None


def test_force_figure_of_a_pushing_actuator_names_no_holding_current(tmp_path: Path) -> None:
    """No current holds the nominal gap when the actuator would have to push: the legend says so
    instead of quoting a current that does not exist ("holds at z0 with nan A")."""
    from ambdesign.analyses import Results
    from ambdesign.axial.budget import budget_force_curves
    from ambdesign.plots.actuator import plot_force_curves
    from ambdesign.spec import load_spec

    make, _, _, _ = CASES["pushing-actuator"]
    design = load_spec(_write_spec(tmp_path, make(), "spec.yaml"))
    budget = Results(design)["budget"]
    fig = plot_force_curves(budget_force_curves(design, budget), budget=budget)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "no current holds z0 (the actuator would have to push)" in labels
    assert not any(NON_FINITE.search(label) for label in labels)
    import matplotlib.pyplot as plt

    plt.close(fig)
