"""Design constraints beyond the gates: the tolerance yield and extra margins in percent.

Expected numbers: the fan read at its fixed point needs k_r >= m W_r^2 (paper
eq. 1; m = 0.2 kg, W_r = 4,000 rpm: 35,092 N/m) for radial-resonance-free,
bearing I and the active bearing give 9,000 N/m (Table 1, sec. 4.1). The
yield of a candidate is checked against ``ambdesign study`` run on the spec
``--out`` wrote for it (an independent path: the study reads the written
text, its distributions relative to the values in it).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ambdesign.cli.app import main
from ambdesign.design.evaluate import backend
from ambdesign.design.outputs import run_design
from ambdesign.design.schema import load_problem
from ambdesign.errors import SpecError

RPM = 2 * math.pi / 60
BOUND = 0.2 * (4000 * RPM) ** 2  # m W_r^2 [N/m], paper eq. 1
OTHERS = 8000.0 + 1000.0  # bearing I (Table 1) and the active bearing (sec. 4.1) [N/m]

#: the toleranced bearing II stiffness is the design variable: its 5 % moves with the candidate
TOLERANCES = """
overrides: {rotor.model: fixed-point}
samples: 16
seed: 3
chunk_size: 8
parameters:
  - {path: rotor.mass, distribution: normal, std: 2 %}
  - {path: "passive_bearings[II].stated.radial_stiffness", distribution: normal, std: 5 %}
gates: [radial-resonance-free]
"""

PROBLEM = """
overrides: {rotor.model: fixed-point}
variables:
  - {path: "passive_bearings[II].stated.radial_stiffness", low: 10000 N/m, high: HIGH}
objectives:
  - {minimize: "passive_bearings[II].stated.radial_stiffness"}
constraints:
  gates: [radial-resonance-free]
  yield: YIELD
algorithm: {population: 8, generations: 3}
seed: 1
"""


def _write(folder: Path, problem: str, *, high: str = "60000 N/m", yield_: str) -> Path:
    (folder / "tol.yaml").write_text(TOLERANCES, encoding="utf-8")
    p = folder / "problem.yaml"
    p.write_text(problem.replace("HIGH", high).replace("YIELD", yield_), encoding="utf-8")
    return p


def test_yield_of_the_written_spec_is_the_study_of_it(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # k_II up to 28,000 N/m, within 1.5 spreads of the bound: a yield between 0 and 1 tells whether
    # the samples perturb the candidate (around the spec's 38,000 N/m every sample would pass)
    problem = _write(
        tmp_path, PROBLEM, high="28000 N/m", yield_="{study: tol.yaml, min: 0.5, when: search, samples: 16}"
    )
    out, js = tmp_path / "best.yaml", tmp_path / "design.json"
    with pytest.raises(SystemExit) as exc:
        main(["-q", "design", str(problem), "--out", str(out), "--json", str(js)])
    assert exc.value.code == 0
    doc = json.loads(js.read_text())
    best = doc["best"]["yield"]
    assert best["count"] == 16
    assert best["met"]
    assert best["value"] >= 0.5
    assert doc["yield"]["when"] == "search"
    assert "yield" in doc["constraints"]
    # the same study on the written spec, read independently by `ambdesign study`
    capsys.readouterr()
    study_json = tmp_path / "study.json"
    with pytest.raises(SystemExit) as exc:
        main(["-q", "study", str(tmp_path / "tol.yaml"), "--spec", str(out), "--json", str(study_json)])
    assert exc.value.code == 0
    overall = json.loads(study_json.read_text())["yield"]["overall"]
    assert (overall["passed"], overall["count"]) == (best["passed"], best["count"])
    assert overall["low"] == best["low"]
    assert best["value"] < 1.0
    k = doc["best"]["values"]["passive_bearings[II].stated.radial_stiffness"]
    assert BOUND - OTHERS < k <= 28_000.0


def test_a_yield_no_front_candidate_reaches_exits_1_naming_it(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # at most 27,000 N/m: every feasible candidate is within 1,000 N/m of the bound 26,092 N/m,
    # under a 5 % (about 1,350 N/m) spread: a quarter of the samples or more fail, below min 0.95
    problem = _write(
        tmp_path, PROBLEM, high="27000 N/m", yield_="{study: tol.yaml, min: 0.95, candidates: 2}"
    )
    js, out = tmp_path / "d.json", tmp_path / "best.yaml"
    with pytest.raises(SystemExit) as exc:
        main(["design", str(problem), "--json", str(js), "--out", str(out)])
    assert exc.value.code == 1
    printed = " ".join(capsys.readouterr().out.split())
    assert "none reached the yield of tol.yaml (min 95.0%, 16 samples each)" in printed
    doc = json.loads(js.read_text())
    assert doc["feasible"] is False
    assert doc["unpassed"] == ["yield"]
    assert doc["yield"]["evaluated"] == 2
    assert doc["yield"]["unmet"] is True
    assert doc["best"]["yield"]["value"] < 0.95
    assert not out.exists()


def test_yield_errors_are_located_in_the_problem_file(tmp_path: Path) -> None:
    (tmp_path / "inner").mkdir()
    cases = {
        "{study: ../tol.yaml, min: 0.9}": "constraints.yield.study: expected a study file inside the "
        "problem file's folder",
        "{study: none.yaml, min: 0.9}": "constraints.yield.study: expected a study file, instead received "
        "'none.yaml' (no such file)",
        "{study: tol.yaml, min: 0.9, when: search}": "constraints.yield.samples: expected samples: with "
        "when: search",
        "{study: tol.yaml, min: 0}": "constraints.yield.min: ",
        "{study: tol.yaml, min: 1.5}": "constraints.yield.min: ",
        "{study: tol.yaml, min: 0.9, samples: 0}": "constraints.yield.samples: ",
    }
    for written, expected in cases.items():
        p = _write(tmp_path / "inner", PROBLEM, yield_=written)
        (tmp_path / "tol.yaml").write_text(TOLERANCES, encoding="utf-8")
        with pytest.raises(SpecError) as info:
            load_problem(p)
        text = "\n".join(str(x) for x in info.value.problems)
        assert "problem.yaml:9:" in text, written
        assert expected in text, (written, text)
    # a study whose overrides would undo a design variable
    p = _write(tmp_path, PROBLEM, yield_="{study: tol.yaml, min: 0.9}")
    (tmp_path / "tol.yaml").write_text(
        TOLERANCES.replace(
            "overrides: {", "overrides: {'passive_bearings[1].stated.radial_stiffness': 1 N/m, "
        )
    )
    with pytest.raises(SpecError) as info:
        load_problem(p)
    assert "expected a study whose overrides leave the problem's variables alone" in str(info.value)


#: the one-variable problem with an extra margin (MARGIN) on the bound instead of a yield
MARGIN = (
    PROBLEM.replace("HIGH", "60000 N/m")
    .replace("  yield: YIELD", "  margins: {radial-resonance-free: MARGIN}")
    .replace("{population: 8, generations: 3}", "{population: 16, generations: 15}")
)


def test_an_extra_margin_in_percent_of_the_limit_moves_the_optimum_by_it(tmp_path: Path) -> None:
    # 10 % beyond the limit: k_II + 9,000 N/m >= 1.1 m W_r^2, the smallest k_II 29,601 N/m
    p = tmp_path / "problem.yaml"
    p.write_text(MARGIN.replace("MARGIN", "10 %"))
    problem = load_problem(p)
    assert problem.relative_margins == {"radial-resonance-free": pytest.approx(0.1, rel=1e-15)}
    with backend() as b:
        r = run_design(problem, b)
    assert r.feasible
    assert r.verified.constraints_pass
    k = r.evaluated.values[r.choice.best, 0]
    expected = 1.1 * BOUND - OTHERS
    assert k >= expected * (1 - 1e-12)
    assert k == pytest.approx(expected, rel=5e-3)
    # the same margin in the gate's unit: 3,509.2 N/m is 10 % of the limit
    p.write_text(MARGIN.replace("MARGIN", f"{0.1 * BOUND!r} N/m"))
    assert load_problem(p).extra_margins["radial-resonance-free"] == pytest.approx(0.1 * BOUND, rel=1e-15)


def test_an_extra_margin_of_the_wrong_dimension_names_the_gates_unit(tmp_path: Path) -> None:
    p = tmp_path / "problem.yaml"
    for written, unit in (("5 deg", "a quantity in N/m"), ("-3 %", "a percentage >= 0")):
        p.write_text(MARGIN.replace("MARGIN", written))
        with pytest.raises(SpecError) as info:
            load_problem(p)
        text = str(info.value.problems[0])
        assert text.startswith(f"{p}:9:36 ")
        assert "constraints.margins.radial-resonance-free: expected" in text
        assert unit in text, text
    p.write_text(
        MARGIN.replace("radial-resonance-free: MARGIN", "phase-margin: 5 m").replace(
            "gates: [radial-resonance-free]", "gates: [radial-resonance-free, phase-margin]"
        )
    )
    with pytest.raises(SpecError) as info:
        load_problem(p)
    assert "expected a quantity in rad (the gate's unit) or a percentage of its limit" in str(info.value)


#: less stiffness against more margin (every feasible k is on the front), the yield on the front
FRONT = (
    PROBLEM.replace("low: 10000 N/m, high: HIGH", "low: 20000 N/m, high: 40000 N/m")
    .replace("\nconstraints:", "\n  - {maximize: margin, gate: radial-resonance-free}\nconstraints:")
    .replace("YIELD", "{study: tol.yaml, min: 0.9}")
    .replace("seed: 1", "seed: 3")
)


def test_on_a_front_every_member_is_sampled_and_the_chosen_one_reaches_the_yield(tmp_path: Path) -> None:
    from ambdesign.plots.design import plot_front

    (tmp_path / "tol.yaml").write_text(TOLERANCES, encoding="utf-8")
    p = tmp_path / "problem.yaml"
    p.write_text(FRONT, encoding="utf-8")
    problem = load_problem(p)
    with backend() as b:
        r = run_design(problem, b)
    front = list(r.choice.front)
    assert set(front) <= set(r.yields)  # every member sampled
    ev = r.evaluated
    k = ev.values[front, 0]
    y = np.array([r.yields[i][0] / r.yields[i][1] for i in front])
    # every sample passes iff k (1 + 0.05 z) + 9,000 N/m >= m (1 + 0.02 z') W_r^2: with the same draws
    # for every member (common random numbers) the passing set only grows with k, so does the yield
    assert np.all(np.diff(k) > 0)
    assert np.all(np.diff(y) >= 0)
    assert y[0] < 0.9 <= y[-1]  # the front spans the minimum, so the choice is not the plain one
    assert r.feasible
    best = r.choice.best
    assert r.yields[best][0] / r.yields[best][1] >= 0.9
    # nearest the ideal point among the members reaching 0.9, both objectives scaled to [0, 1] over
    # the front: the margin is linear in k here, so a member at s = (k - k_min) / (k_max - k_min) is
    # at distance sqrt(s^2 + (1 - s)^2) from the ideal point, least where s is nearest 1/2
    reaching = [i for i, v in zip(front, y, strict=True) if v >= 0.9]
    s = (ev.values[reaching, 0] - k.min()) / (k.max() - k.min())
    assert best == reaching[int(np.argmin(np.abs(s - 0.5)))]
    assert r.verified.constraints_pass
    # the figure rings each sampled member by whether it reaches the minimum
    fig = plot_front(r)
    rings = {c.get_label(): c.get_offsets() for c in fig.axes[0].collections if "yield" in c.get_label()}
    below = len(front) - len(reaching)
    assert len(rings[f"yield reaches 90% ({len(reaching)})"]) == len(reaching)
    assert len(rings[f"yield below 90% ({below})"]) == below
