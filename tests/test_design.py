"""Design synthesis: optima and fronts against closed forms, choices and ties, the written spec, exits.

Expected numbers come from closed forms of the stiffness bounds (paper eq. 1:
no radial resonance below rated speed while k_r >= m W_r^2, with the fan's
m = 0.2 kg and W_r = 4,000 rpm, and Table 1's 8,000 N/m for bearing I plus the
active bearing's 1,000 N/m in the total), and the ring volumes from the
spec's radii, never from a previous run.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ambdesign.cli.app import main
from ambdesign.design.evaluate import backend, gate_constraint
from ambdesign.design.outputs import run_design
from ambdesign.design.schema import load_problem
from ambdesign.errors import SpecError

RPM = 2 * math.pi / 60
#: the fixed-point radial bound m W_r^2 [N/m] (paper eq. 1) for the fan
BOUND = 0.2 * (4000 * RPM) ** 2
#: the rest of the total radial stiffness: bearing I (Table 1) and the active bearing (sec. 4.1) [N/m]
OTHERS = 8000.0 + 1000.0


CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def _beside_unstable(tmp_path: Path) -> Path:
    """configs/fan-unstable.yaml (the first rings: 2 mm x 2 mm, 13-15 mm) and its data files in tmp_path."""
    for name in ("fan-unstable.yaml", "fan-frf.csv", "actuator-force.csv"):
        (tmp_path / name).write_bytes((CONFIGS / name).read_bytes())
    return tmp_path / "fan-unstable.yaml"


def _problem(tmp_path: Path, text: str, name: str = "problem.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


KR = """
overrides: {rotor.model: fixed-point}
variables:
  - {path: "passive_bearings[II].stated.radial_stiffness", low: 10000 N/m, high: 60000 N/m}
objectives:
  - {minimize: "passive_bearings[II].stated.radial_stiffness"}
constraints:
  gates: [radial-resonance-free]
algorithm: {population: 16, generations: 15}
seed: 1
"""


def test_one_variable_optimum_is_the_closed_form_bound(tmp_path: Path) -> None:
    # the smallest k_II meeting radial-resonance-free: k_II + 9,000 N/m = m W_r^2 (35,092 N/m)
    problem = load_problem(_problem(tmp_path, KR))
    with backend() as b:
        r = run_design(problem, b)
    assert r.feasible
    k = r.evaluated.values[r.choice.best, 0]
    expected = BOUND - OTHERS
    assert k >= expected  # on the passing side
    assert k == pytest.approx(expected, rel=5e-3)
    # the bound is the binding gate, and check on the written spec agrees
    assert r.to_dict()["best"]["binding"] == ["radial-resonance-free"]
    gate = next(g for g in r.verified.gates if g.id == "radial-resonance-free")
    assert gate.passed
    assert gate.limit == pytest.approx(BOUND, rel=1e-12)


def test_differential_evolution_runs_and_finds_the_same_bound(tmp_path: Path) -> None:
    # pymoo's DE sets eliminate_duplicates itself: passing it too raised a TypeError (a traceback)
    problem = load_problem(_problem(tmp_path, KR.replace("{population: 16,", "{name: de, population: 16,")))
    assert problem.algorithm == "de"
    with backend() as b:
        r = run_design(problem, b)
    assert r.feasible
    k = r.evaluated.values[r.choice.best, 0]
    assert BOUND - OTHERS <= k <= (BOUND - OTHERS) * 1.005


FRONT = """
overrides: {rotor.model: fixed-point}
variables:
  - {path: "passive_bearings[II].stated.radial_stiffness", low: 20000 N/m, high: 60000 N/m}
objectives:
  - {minimize: "passive_bearings[II].stated.radial_stiffness"}
  - {maximize: margin, gate: radial-resonance-free}
constraints:
  gates: [radial-resonance-free]
algorithm: {population: 16, generations: 6}
seed: 3
"""


def test_two_objective_front_is_the_closed_form_line(tmp_path: Path) -> None:
    # less stiffness against more margin: every feasible k is Pareto-optimal, and the front is the
    # line margin = (k + 9,000 N/m - m W_r^2) / (m W_r^2), from the bound up to the range's end
    problem = load_problem(_problem(tmp_path, FRONT))
    with backend() as b:
        r = run_design(problem, b)
    ev = r.evaluated
    front = np.array(r.choice.front)
    k, m = ev.values[front, 0], ev.objectives[front, 1]
    np.testing.assert_allclose(m, (k + OTHERS - BOUND) / BOUND, rtol=1e-12, atol=1e-12)
    assert np.all(np.diff(k) > 0)  # ordered: each trades one for the other
    assert np.all(np.diff(m) > 0)
    assert k.min() >= BOUND - OTHERS
    assert k.min() < (BOUND - OTHERS) * 1.05
    assert k.max() > 50_000.0
    # the infeasible candidates are exactly those below the bound
    below = ev.values[:, 0] + OTHERS < BOUND
    assert np.array_equal(~ev.feasible, below)
    assert r.choice.best in r.choice.front


CHOICES = """
spec: fan-unstable.yaml
variables:
  - {path: "passive_bearings[II].rotor_stack.count", choices: [3, 5]}
  - {path: "passive_bearings[II].rotor_stack.outer_radius", low: 14.5 mm, high: 15.5 mm}
  - path: "passive_bearings[II].stator_stack.inner_radius"
    tie: "passive_bearings[II].rotor_stack.outer_radius + 0.5 mm"
objectives:
  - {minimize: magnet_volume}
constraints:
  gates: [actuator-direction]
algorithm: {population: 8, generations: 2}
seed: 5
"""


def _ring_volumes(count: int, r_out: float, r_stator: float) -> float:
    """The fan's magnets [m^3]: bearing I's two rings, bearing II's rotor and stator stacks (2 mm high)."""
    ring_i = math.pi * (12.941e-3**2 - 5.468e-3**2) * 5e-3
    rotor = count * math.pi * (r_out**2 - 13e-3**2) * 2e-3
    stator = 3 * math.pi * (18.031e-3**2 - r_stator**2) * 2e-3
    return 2 * ring_i + rotor + stator


def test_choices_and_ties_are_respected(tmp_path: Path) -> None:
    _beside_unstable(tmp_path)
    problem = load_problem(_problem(tmp_path, CHOICES))
    with backend() as b:
        r = run_design(problem, b)
    ev = r.evaluated
    count, r_out, r_in = ev.values[:, 0], ev.values[:, 1], ev.values[:, 2]
    assert set(count) <= {3.0, 5.0}
    assert len(set(count)) == 2  # both searched
    assert np.all((r_out >= 14.5e-3) & (r_out <= 15.5e-3))
    np.testing.assert_array_equal(r_in, r_out + 0.5e-3)
    # the least magnet: three rotor rings at the smallest radius, the stator following the tie
    i = r.choice.best
    assert count[i] == 3.0
    expected = _ring_volumes(3, r_out[i], r_out[i] + 0.5e-3)
    assert ev.objectives[i, 0] == pytest.approx(expected, rel=1e-12)
    # the written spec holds the choice as a whole number and the tied radius
    from ambdesign.spec import load_spec_text

    design = load_spec_text(r.spec_text, file="best.yaml", base=problem.spec_path.parent)
    rings = design.passive_bearings[1]
    assert len(rings.rotor_rings) == 3
    assert rings.stator_rings[0].inner_radius == rings.rotor_rings[0].outer_radius + 0.5e-3


def test_out_round_trips_through_check_with_the_reported_values(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    problem = _problem(tmp_path, KR.replace("generations: 15", "generations: 3"))
    out, js = tmp_path / "best.yaml", tmp_path / "design.json"
    with pytest.raises(SystemExit) as exc:
        main(["-q", "design", str(problem), "--out", str(out), "--json", str(js)])
    assert exc.value.code == 0
    doc = json.loads(js.read_text())
    assert doc["feasible"] is True
    assert doc["evaluations"] == 48
    # the data files the bundled spec names are copied beside it; the old value is in a comment
    assert (tmp_path / "fan-frf.csv").is_file()
    text = out.read_text()
    assert "radial_stiffness was 38000 N/m" in text
    assert "model: fixed-point" in text
    capsys.readouterr()
    check_json = tmp_path / "check.json"
    with pytest.raises(SystemExit):
        main(["check", str(out), "--json", str(check_json)])
    checked = {g["id"]: g for g in json.loads(check_json.read_text())["gates"]}
    for g in doc["best"]["gates"]:
        assert checked[g["id"]]["value"] == g["value"], g["id"]
        assert checked[g["id"]]["margin"] == g["margin"], g["id"]
    # and the batched evaluation the optimiser ranked by gave the same margin as check
    reported = -doc["best"]["constraints"]["radial-resonance-free"]
    assert reported == pytest.approx(checked["radial-resonance-free"]["margin"], rel=1e-12)
    # nothing is overwritten without --force
    with pytest.raises(SystemExit) as exc:
        main(["-q", "design", str(problem), "--out", str(out)])
    assert exc.value.code == 2
    assert "exists" in capsys.readouterr().err


def test_infeasible_problem_exits_1_naming_the_gate_and_the_closest_margin(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # at most 20,000 + 9,000 N/m against the bound of 35,092 N/m: no candidate can pass; the closest
    # is the stiffest, margin (29,000 - 35,092) / 35,092 = -17.4 %
    text = KR.replace("low: 10000 N/m, high: 60000 N/m", "low: 10000 N/m, high: 20000 N/m")
    problem = _problem(tmp_path, text.replace("generations: 15", "generations: 4"))
    out = tmp_path / "best.yaml"
    with pytest.raises(SystemExit) as exc:
        main(["design", str(problem), "--out", str(out), "--json", str(tmp_path / "d.json")])
    assert exc.value.code == 1
    printed = " ".join(capsys.readouterr().out.split())
    assert "no candidate passed radial-resonance-free" in printed
    closest = (20_000 + OTHERS - BOUND) / BOUND
    doc = json.loads((tmp_path / "d.json").read_text())
    assert doc["feasible"] is False
    assert doc["unpassed"] == ["radial-resonance-free"]
    assert -doc["best"]["constraints"]["radial-resonance-free"] == pytest.approx(closest, abs=0.01)
    assert f"{closest:+.1%}".replace("%", "") in printed
    assert not out.exists()


def test_problem_errors_are_located_and_exit_2(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    bad = _problem(
        tmp_path,
        """
variables:
  - {path: rotor.mas, low: 0.1 kg, high: 0.3 kg}
  - {path: rotor.cg_to_pivot, low: 30 mm, high: 20 mm}
  - {path: "passive_bearings[II].rotor_stack.count", choices: [2, 2.5]}
objectives:
  - {minimize: margin}
constraints:
  gates: [radial-resonance-fre]
""",
    )
    with pytest.raises(SystemExit) as exc:
        main(["design", str(bad)])
    assert exc.value.code == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "problem.yaml:7:5 objectives[0]: expected gate: with margin or value" in err
    with pytest.raises(SpecError) as info:
        load_problem(_problem(tmp_path, """
variables:
  - {path: rotor.mas, low: 0.1 kg, high: 0.3 kg}
  - {path: rotor.cg_to_pivot, low: 30 mm, high: 20 mm}
  - {path: "passive_bearings[II].rotor_stack.count", choices: [2, 2.5]}
objectives:
  - {minimize: rotor.mass}
constraints:
  gates: [radial-resonance-fre]
""", "second.yaml"))
    text = "\n".join(str(p) for p in info.value.problems)
    assert "second.yaml:3:12 variables[0].path: expected a field present in the spec" in text
    assert "second.yaml:4:49 variables[1].high: expected a value above low (0.03 m)" in text
    assert "variables[2].choices: expected a whole number, instead received 2.5" in text
    assert "constraints.gates[0]: expected a gate id, instead received 'radial-resonance-fre'" in text
    assert "objectives[0].minimize: expected a variable's path" in text


def test_schema_is_json_schema(capsys) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SystemExit) as exc:
        main(["design", "--schema"])
    assert exc.value.code == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "ambdesign design problem"
    assert {"variables", "objectives", "constraints", "algorithm", "seed"} <= set(schema["properties"])


def test_gate_constraint_follows_the_verdict_and_the_extra_margin() -> None:
    # a margin of +10 % against a limit of 2: G = -0.1; an extra 0.4 (20 % of the limit) makes it +0.1
    margin, limit, passed = np.array([0.1, -0.2, 0.0, np.nan]), np.full(4, 2.0), np.array([1, 0, 0, 0.0])
    np.testing.assert_allclose(gate_constraint(margin, limit, passed, 0.0)[:2], [-0.1, 0.2])
    np.testing.assert_allclose(gate_constraint(margin, limit, passed, 0.4)[:2], [0.1, 0.4])
    g = gate_constraint(margin, limit, passed, 0.0)
    assert g[2] > 0  # failed with a margin that rounds to zero: still violated
    assert g[3] == 1e6  # no margin: no evidence


@pytest.mark.slow
def test_same_seed_gives_byte_identical_json_in_process_and_on_a_local_cluster(tmp_path: Path) -> None:
    # chunks of 5 over a population of 12: chunks that are not the population, on two workers; the
    # tolerance yield of every feasible candidate (6 samples in chunks of 4) runs on the workers too
    text = KR.replace("{population: 16, generations: 15}", "{population: 12, generations: 3}\nchunk_size: 5")
    text = text.replace(
        "gates: [radial-resonance-free]",
        "gates: [radial-resonance-free]\n  yield: {study: tol.yaml, min: 0.5, when: search, samples: 6}",
    )
    (tmp_path / "tol.yaml").write_text(
        "samples: 64\nseed: 5\nchunk_size: 4\ngates: [radial-resonance-free]\nparameters:\n"
        "  - {path: rotor.mass, distribution: normal, std: 3 %}\n"
        '  - {path: "passive_bearings[II].stated.radial_stiffness", distribution: normal, std: 5 %}\n'
    )
    problem = _problem(tmp_path, text.replace("seed: 1", "seed: 7"))
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    for path, extra in ((a, []), (b, ["--workers", "2"])):
        with pytest.raises(SystemExit) as exc:
            main(["-q", "design", str(problem), "--json", str(path), *extra])
        assert exc.value.code == 0
    assert a.read_bytes() == b.read_bytes()
    doc = json.loads(a.read_text())
    assert doc["best"]["yield"]["count"] == 6
    assert doc["yield"]["evaluated"] > 0


def test_check_suggest_offers_only_changes_that_check_passes(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    # the failing example read at its fixed point fails only runup-amplitude; every line offered,
    # pasted into the spec, must make check pass (checked here again, independently of the search)
    from ambdesign.gates.verdict import run_check
    from ambdesign.spec import load_spec_text

    src = CONFIGS / "fan-unstable.yaml"
    at = "  damping_ratio: 0.02 "
    text = src.read_text().replace(at, "  model: fixed-point\n" + at, 1)
    spec = tmp_path / "fan.yaml"
    spec.write_text(text)
    for name in ("fan-frf.csv", "actuator-force.csv"):
        (tmp_path / name).write_bytes((src.parent / name).read_bytes())
    with pytest.raises(SystemExit) as exc:
        main(["check", str(spec), "--suggest"])
    assert exc.value.code == 1  # the spec itself still fails
    out = capsys.readouterr().out
    lines = [ln.strip() for ln in out.splitlines() if "suggested by `ambdesign check --suggest`" in ln]
    assert 1 <= len(lines) <= 3
    rel = [float(x.split()[-1].rstrip("%:")) for x in out.splitlines() if x.strip().startswith("line ")]
    assert rel == sorted(rel, key=abs)
    for line in lines:
        key = line.split(":", 1)[0]
        edited = "\n".join(
            (ln[: len(ln) - len(ln.lstrip())] + line) if ln.strip().startswith(f"{key}:") else ln
            for ln in text.splitlines()
        )
        design = load_spec_text(edited, file="pasted.yaml", base=tmp_path)
        assert run_check(design, spec_label="pasted.yaml").passed, line


RING = """
variables:
  - {path: "passive_bearings[I].rotor_rings[0].outer_radius", low: 10 mm, high: 16 mm}
  - path: "passive_bearings[I].stator_rings[0].outer_radius"
    tie: "passive_bearings[I].rotor_rings[0].outer_radius"
objectives:
  - {minimize: magnet_volume}
constraints:
  gates: []
  targets:
    - {quantity: "passive_bearings[I].geometry.radial_stiffness", value: 8000 N/m, tolerance: 1 %}
algorithm: {population: 12, generations: 12}
seed: 2
"""


def test_a_target_is_met_by_the_rings_and_check_reads_the_same_rings(tmp_path: Path) -> None:
    # bearing I's rings were solved for 8,000 N/m at r_o = 12.941 mm (the bundled spec's comment);
    # the least magnet meeting 8,000 N/m +- 1 % is the smallest radius whose stiffness is 7,920 N/m
    from ambdesign.magnets.rings import compute_bearing
    from ambdesign.spec import load_spec_text

    problem = load_problem(_problem(tmp_path, RING))
    with backend() as b:
        r = run_design(problem, b)
    assert r.feasible
    ev = r.evaluated
    i = r.choice.best
    k = ev.quantities[i, problem.quantities.index("passive_bearings[I].geometry.radial_stiffness")]
    assert 7920.0 <= k <= 8080.0
    assert k < 7920.0 * 1.005  # at the band's lower edge: less magnet is less stiffness
    assert 12.0e-3 < ev.values[i, 0] < 12.941e-3
    # the rings of the written spec give the same stiffness, computed again from the spec
    design = load_spec_text(r.spec_text, file="best.yaml", base=problem.spec_path.parent)
    assert compute_bearing(design.passive_bearings[0]).radial_stiffness == k


def test_a_spec_outside_the_problem_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "inner").mkdir()
    p = _problem(tmp_path / "inner", KR.replace("overrides:", "spec: ../fan.yaml\noverrides:"))
    with pytest.raises(SpecError) as info:
        load_problem(p)
    assert "expected a spec inside the problem file's folder" in str(info.value.problems[0])


def test_a_constraint_gate_check_cannot_run_neither_blocks_nor_binds(tmp_path: Path) -> None:
    # the bundled fan has no rotor.shaft: rigid-body-validity is not run (docs/gates.md), in check's
    # verdict as in the batched evaluation; listing it must not make every candidate infeasible
    text = KR.replace("gates: [radial-resonance-free]", "gates: [radial-resonance-free, rigid-body-validity]")
    problem = load_problem(_problem(tmp_path, text.replace("generations: 15", "generations: 3")))
    with backend() as b:
        r = run_design(problem, b)
    assert r.feasible
    assert r.verified.constraints_pass
    gate = next(g for g in r.verified.gates if g.id == "rigid-body-validity")
    assert not gate.ran
    # on every candidate its G is 0 (does not apply), which is within 1 % of a limit, yet binds nothing
    col = problem.constraint_gates.index("rigid-body-validity")
    assert (r.evaluated.constraints[:, col] == 0.0).all()
    assert "rigid-body-validity" not in r.to_dict()["best"]["binding"]


def test_the_showcase_problem_admits_the_bundled_rings_and_refuses_the_first_ones() -> None:
    # configs/fan-rings.design.yaml found the bundled fan's bearing II rings (docs/design.md): the
    # rings as written in fan.yaml (rounded to 1 um) meet every constraint of the problem, the first
    # rings (configs/fan-unstable.yaml: 13-15 mm, 2 mm high, foot 21.865 mm, housing to 18.031 mm)
    # do not: their free rotor is statically unstable and their force misses Table 1
    from ambdesign.design.evaluate import complete, evaluate
    from ambdesign.design.outputs import constraint_names

    problem = load_problem(CONFIGS / "fan-rings.design.yaml")
    assert [v.path.split(".")[-1] for v in problem.variables[: problem.searched]] == [
        "outer_radius", "height", "bottom", "outer_radius"
    ]
    found = [6.762e-3, 3.7e-3, 5.334e-3, 9.248e-3]
    first = [15e-3, 2e-3, 21.865e-3, 18.031e-3]
    with backend() as b:
        ev = evaluate(problem, complete(problem, np.array([found, first])), b)
    names = constraint_names(problem)
    assert ev.feasible.tolist() == [True, False]
    failing = {names[k] for k in np.flatnonzero(ev.constraints[1] > 0)}
    assert {"static-stability", "target:passive_bearings[II].geometry.axial_force"} <= failing
    # the tie gives the paper's 0.5 mm gap and the 1 mm ring width
    row = ev.values[0]
    path = [v.path for v in problem.variables]
    inner = row[path.index("passive_bearings[II].stator_stack.inner_radius")]
    assert inner - row[path.index("passive_bearings[II].rotor_stack.outer_radius")] == pytest.approx(0.5e-3)
    assert row[path.index("passive_bearings[II].rotor_stack.inner_radius")] == pytest.approx(5.762e-3)


def test_convergence_of_an_infeasible_run_has_readable_ticks(tmp_path: Path) -> None:
    # no candidate passes (bearing II far too soft): the violation falls by parts per million, where a
    # log axis once labelled every tick "1.22942 x 10^0"; generations are whole numbers
    import matplotlib

    matplotlib.use("Agg")
    from ambdesign.plots.design import plot_design

    _beside_unstable(tmp_path)
    text = """
spec: fan-unstable.yaml
variables:
  - {path: "passive_bearings[II].stated.radial_stiffness", low: 10000 N/m, high: 20000 N/m}
objectives:
  - {minimize: magnet_volume}
algorithm: {population: 8, generations: 3}
seed: 1
"""
    with backend() as b:
        r = run_design(load_problem(_problem(tmp_path, text)), b)
    assert not r.feasible
    fig = plot_design(r)
    fig.canvas.draw()
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert len(labels) >= 3
    assert len(set(labels)) == len(labels)
    ticks = [t.get_text().replace("−", "-") for t in ax.get_xticklabels() if t.get_text()]
    assert all(float(t).is_integer() for t in ticks)
