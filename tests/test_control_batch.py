"""The control analyses on a batch of different variants equal each variant alone.

Issue 15: a study evaluates its variants through the batch entry points of
:data:`ambdesign.analyses.BATCHED`; the scalar path (``check``) is a batch of
one. Reference: each variant computed alone (``Results(design)[name]``,
nothing shared), compared at rel 1e-12 (tests/test_study.py's tolerance for
gate values) on every number of ``to_dict`` and on the fields the gates read.
Variants whose inputs are bit-identical share one result object; a variant
whose inputs differ anywhere gets its own.
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ambdesign.analyses import Results, compute_batch
from ambdesign.control import frf_data, sharing
from ambdesign.errors import DataError
from ambdesign.model import Design, GivenController

NAMES = ["frf", "controller", "sampled_loop", "robust"]
#: the PD with integral action of tests/test_given.py (stabilises eq. 10)
PID = GivenController(form="pid", kp=-2.0e4, ki=-1.0e5, kd=-60.0, tf=1 / (2 * math.pi * 2000))
REL = 1e-12


def _close(a: Any, b: Any, where: str = "") -> None:
    """``a`` equals ``b`` (dicts, lists, strings exactly; floats to rel 1e-12, NaN with NaN)."""
    if isinstance(a, dict):
        assert isinstance(b, dict), where
        assert a.keys() == b.keys(), where
        for k in a:
            _close(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)), where
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and not isinstance(a, bool):
        assert isinstance(b, float), where
        if math.isnan(a) or math.isinf(a):
            assert (math.isnan(a) and math.isnan(b)) or a == b, (where, a, b)
        else:
            assert math.isclose(a, b, rel_tol=REL, abs_tol=0.0) or abs(a - b) <= 1e-300, (where, a, b)
    else:
        assert a == b, (where, a, b)


def _with(design: Design, **parts: Any) -> Design:
    """``design`` with sections replaced field by field: ``_with(d, plant={"source": ...})``."""
    return dataclasses.replace(design, **{
        name: dataclasses.replace(getattr(design, name), **fields) for name, fields in parts.items()})


@pytest.fixture(scope="module")
def variants(fan_design: Design) -> list[Design]:
    """Identified and physics plants, gaps, remanence, mass, failing loops, a given PID, repeats."""
    return _variants(fan_design)


def _variants(d: Design) -> list[Design]:
    a = d.active_bearing
    # designed on eq. 8 with the coil the physics loop passes at 10 kHz; at 4 kHz it fails (a remedy)
    phys = _with(d, plant={"source": "physics"}, controller={"sample_rate": 4000.0})
    return [
        d,                                                                       # 0 identified
        _with(d, rotor={"mass": d.rotor.mass * 1.02}),                           # 1 = 0 for control
        phys,                                                                    # 2 physics 4 kHz (fails)
        _with(phys, active_bearing={"nominal_gap": a.nominal_gap * 1.05}),       # 3 gap
        _with(phys, active_bearing={"remanence": a.remanence * 0.97}),           # 4 remanence
        _with(phys, rotor={"mass": d.rotor.mass * 1.03}),                        # 5 mass
        _with(d, controller={"sample_rate": 2500.0}),                            # 6 slow: fails
        _with(d, controller={"type": "pid", "given": PID}),                      # 7 given PID
        _with(phys, active_bearing={"nominal_gap": a.nominal_gap * 1.05}),       # 8 = 3
        _with(d, controller={"bandwidth": 45.0}),                                # 9 bandwidth
        _with(d, controller={"bandwidth": 2000.0}),                              # 10 too wide: fails
        _with(d, controller={"bandwidth": 1500.0}),                              # 11 fails too
    ]


@pytest.fixture(scope="module")
def alone(variants: list[Design]) -> list[Results]:
    """Each variant on its own (the scalar path: a batch of one per analysis)."""
    out = [Results(v) for v in variants]
    for r in out:
        for name in NAMES:
            r[name]
    return out


@pytest.fixture(scope="module")
def batch(variants: list[Design]) -> list[Results]:
    """All variants as one batch (dependencies first, as compute_batch orders them)."""
    out = [Results(v) for v in variants]
    for r in out:
        r["plant"]
    compute_batch(out, NAMES)
    return out


def test_the_variants_cover_what_the_batch_must_separate(alone: list[Results]) -> None:
    """The variants differ where the brief asks: plants, a failing sampled loop, a given controller."""
    plants = [r["sampled_loop"].plant for r in alone]
    assert not np.array_equal(plants[2].A, plants[3].A)     # the gap changes the physics plant
    assert not np.array_equal(plants[2].A, plants[4].A)     # so does the remanence
    assert not np.array_equal(plants[2].A, plants[5].A)     # and the mass
    assert not alone[2]["sampled_loop"].meets_defaults       # physics at 4 kHz fails
    assert alone[2]["sampled_loop"].passing_sample_rate is not None
    assert not alone[6]["sampled_loop"].meets_defaults       # 2.5 kHz fails
    assert alone[6]["sampled_loop"].passing_sample_rate is not None
    for i in (10, 11):  # remedies found: a faster rate, a narrower bandwidth
        assert not alone[i]["sampled_loop"].meets_defaults
        assert alone[i]["sampled_loop"].passing_sample_rate is not None
        assert alone[i]["sampled_loop"].passing_bandwidth is not None
    assert alone[0]["sampled_loop"].meets_defaults
    assert alone[7]["controller"].__class__.__name__ == "GivenDesign"


@pytest.mark.parametrize("name", NAMES)
def test_batch_equals_each_alone(name: str, alone: list[Results], batch: list[Results]) -> None:
    for i, (a, b) in enumerate(zip(alone, batch, strict=True)):
        _close(a[name].to_dict(), b[name].to_dict(), f"variant {i} {name}")


def test_gate_fields_of_the_sampled_loop_equal_alone(alone: list[Results], batch: list[Results]) -> None:
    fields = ("radius", "crossover", "phase_margin", "delay_margin", "gain_margin_upper",
              "gain_margin_lower", "peak_sensitivity", "peak_sensitivity_frequency",
              "peak_complementary_sensitivity", "decay_rate")
    for i, (a, b) in enumerate(zip(alone, batch, strict=True)):
        sa, sb = a["sampled_loop"], b["sampled_loop"]
        for f in fields:
            _close(float(getattr(sa, f)), float(getattr(sb, f)), f"variant {i} {f}")
        assert np.allclose(sa.response, sb.response, rtol=REL, atol=0)
        assert sa.meets_defaults == sb.meets_defaults
        assert sa.sensitivity_zone == sb.sensitivity_zone
        ra, rb = a["robust"], b["robust"]
        _close(ra.ratio, rb.ratio, f"variant {i} robust ratio")
        assert ra.passed == rb.passed


def test_shared_only_when_inputs_are_equal(batch: list[Results]) -> None:
    """0 and 1 differ only in the rotor mass, which no control analysis of an identified plant
    reads; 3 and 8 are the same physics variant; every other pair differs in an input."""
    same = {(0, 1), (3, 8)}
    for name in ("controller", "sampled_loop", "robust"):
        for i in range(len(batch)):
            for j in range(i + 1, len(batch)):
                shared = batch[i][name] is batch[j][name]
                assert shared == ((i, j) in same), (name, i, j)
    frf = [r["frf"] for r in batch]
    assert all(f is frf[0] for f in frf)  # one file, read once


def test_frf_read_once_per_file(tmp_path: Path, fan_design: Design, monkeypatch: pytest.MonkeyPatch) -> None:
    """One read per distinct file and status; a changed file is read again; errors as alone."""
    src = Path(fan_design.measured.frf)
    one, two = tmp_path / "a.csv", tmp_path / "b.csv"
    shutil.copy(src, one)
    shutil.copy(src, two)
    reads: list[str] = []
    real = frf_data.read_frf

    def counting(path: Any, *, quote: bool = True, options: Any = None) -> Any:
        reads.append(str(path))
        return real(path, quote=quote, options=options)

    monkeypatch.setattr(frf_data, "read_frf", counting)

    def on(path: Path) -> Design:
        return _with(fan_design, measured={"frf": str(path)})

    designs = [on(one), on(two), on(one), on(two), on(one)]
    out = frf_data.analyse_batch(designs, [None] * len(designs))
    assert reads == [str(one), str(two)]
    assert out[0] is out[2] is out[4]
    assert out[1] is out[3]
    assert out[0] is not out[1]
    for d, r in zip(designs, out, strict=True):
        ref = real(d.measured.frf)
        assert np.array_equal(r.frequency, ref.frequency)
        assert np.array_equal(r.response, ref.response)
        assert r.path == ref.path
    # a change of the file between variants (its status differs): read again
    reads.clear()
    before = os.stat(one)
    os.utime(one, ns=(before.st_atime_ns, before.st_mtime_ns + 1_000_000))
    out2 = frf_data.analyse_batch([on(one)], [None])
    assert reads == [str(one)]
    assert out2[0] is not out[0]
    # a bad file raises the scalar path's own error
    bad = tmp_path / "bad.csv"
    bad.write_text("frequency_hz,magnitude,phase_deg\n1,2\n")
    with pytest.raises(DataError) as alone_error:
        frf_data.read_frf(bad)
    with pytest.raises(DataError) as batch_error:
        frf_data.analyse_batch([on(one), on(bad)], [None, None])
    assert str(batch_error.value) == str(alone_error.value)
    missing = tmp_path / "missing.csv"
    with pytest.raises(DataError) as alone_missing:
        frf_data.read_frf(missing)
    with pytest.raises(DataError) as batch_missing:
        frf_data.analyse_batch([on(missing)], [None])
    assert str(batch_missing.value) == str(alone_missing.value)


def test_input_keys_are_exact() -> None:
    """Bit-identical inputs share a key; -0.0, a last-bit change or a dtype change do not."""
    k = sharing.input_key
    x = np.linspace(0.0, 1.0, 5)
    assert k((x, 1.0, "a")) == k((x.copy(), 1.0, "a"))
    y = x.copy()
    y[3] = np.nextafter(y[3], 2.0)
    assert k(x) != k(y)
    assert k(0.0) != k(-0.0)
    assert k(math.nan) == k(math.nan)
    assert k(x) != k(x.astype(np.float32))
    assert k(x) != k(x.reshape(5, 1))
    with pytest.raises(TypeError):
        k(object())
    rep, distinct = sharing.representatives([k(1.0), k(2.0), k(1.0), k(2.0 + 1e-16 * 4)])
    assert rep == [0, 1, 0, 3]
    assert distinct == [0, 1, 3]


def _resonant_loops(dt: float) -> tuple[Any, list[Any]]:
    """Loops ``g / (s (s/a + 1)) * w^2 / (s^2 + 2 zeta w s + w^2)`` with lightly damped modes at
    different frequencies (each design's search grid adds its own mode's points), stacked and alone."""
    from ambdesign.control.margins import Factor, Loop
    from ambdesign.control.sampled_loop import zoh_stack

    modes = [(2 * math.pi * 310.0, 0.002), (2 * math.pi * 470.0, 0.001), (2 * math.pi * 150.0, 0.003)]
    A, B, C = [], [], []
    for w, z in modes:
        a = 2 * math.pi * 400.0
        # states: integrator, first-order lag, mode position, mode velocity
        Am = np.array([[0.0, 0, 0, 0], [a, -a, 0, 0], [0, 0, 0, 1.0], [0, w**2, -w**2, -2 * z * w]])
        A.append(Am)
        B.append(np.array([[1.0], [0], [0], [0]]))
        C.append(np.array([[0, 0, 2 * math.pi * 60.0, 0]]))
    As, Bs, Cs = np.stack(A), np.stack(B), np.stack(C)
    if dt > 0:
        As, Bs = zoh_stack(As, Bs, dt)

    def loop(idx: list[int]) -> Any:
        return Loop((Factor.from_matrices(As[idx], Bs[idx], Cs[idx], np.zeros(len(idx))),),
                    dt=dt, delay=1 if dt > 0 else 0)

    return loop([0, 1, 2]), [loop([i]) for i in range(3)]


@pytest.mark.parametrize("dt", [0.0, 1e-4])
def test_margins_of_distinct_loops_equal_each_alone(dt: float) -> None:
    """``margins(separate=True)``: each design its own grid (padded rows) and refinement."""
    from ambdesign.control.margins import design_grids, margins

    grid = np.geomspace(1.0, 1e4, 400)
    stack, alone = _resonant_loops(dt)
    g = design_grids(stack, grid)
    assert g.ndim == 2  # the designs' grids differ: the padded path is the one tested
    together = margins(stack, grid, separate=True)
    for i, one in enumerate(alone):
        _close(together.one(i), margins(one, grid).one(), f"design {i}")
    if dt == 0:  # the shared grid over every design's poles does change them (the reason for rows)
        union = margins(stack, grid)
        worst = max(abs(union.one(i)[f] - v) / abs(v)
                    for i, one in enumerate(alone) for f, v in margins(one, grid).one().items()
                    if math.isfinite(v) and v != 0)
        assert worst > REL


def test_physics_study_samples_give_the_control_gates_of_check(tmp_path: Path) -> None:
    """A study of a physics plant (its plant changes with gap, remanence and mass; its loop
    fails at 4 kHz): each sample's control gates equal ``check`` on a spec with its values,
    the first variant of the chunk computed alone and the others as one batch."""
    from ambdesign.gates.verdict import run_check
    from ambdesign.spec import bundled_spec_path, load_spec
    from ambdesign.study.aggregate import combine
    from ambdesign.study.backends import run_chunks
    from ambdesign.study.evaluate import variant_spec_text
    from ambdesign.study.schema import load_study

    data = bundled_spec_path().parent
    for name in ("fan-frf.csv", "actuator-force.csv"):
        shutil.copy(data / name, tmp_path / name)
    shutil.copy(bundled_spec_path(), tmp_path / "fan.yaml")
    gates = ["closed-loop-stable", "gain-margin", "phase-margin", "delay-margin", "peak-sensitivity",
             "numerical-validity", "recovery-error", "robust-stability"]
    path = tmp_path / "study.yaml"
    path.write_text(f"""
spec: fan.yaml
overrides: {{rotor.model: fixed-point, plant.source: physics, controller.sample_rate: 4 kHz}}
samples: 4
seed: 11
chunk_size: 4
parameters:
  - {{path: rotor.mass, distribution: normal, std: 3 %}}
  - {{path: active_bearing.nominal_gap, distribution: normal, std: 10 um}}
  - {{path: active_bearing.remanence, distribution: uniform, low: 0.53 T, high: 0.57 T}}
gates: [{", ".join(gates)}]
""", encoding="utf-8")
    s = load_study(path)
    r = combine(s, run_chunks(s))
    assert len({tuple(v) for v in r.values}) == 4
    for i in range(4):
        spec = tmp_path / f"variant{i}.yaml"
        spec.write_text(variant_spec_text(s, r.values[i]), encoding="utf-8")
        outcome = run_check(load_spec(spec), spec_label="variant", only=set(s.gates))
        assert sorted(g.id for g in outcome.gates) == sorted(gates)
        for g in outcome.gates:
            j = s.gates.index(g.id)
            if g.value is None or (isinstance(g.value, float) and math.isnan(g.value)):
                assert math.isnan(r.value[i, j]), (i, g.id)
            else:
                assert r.value[i, j] == pytest.approx(g.value, rel=1e-12, abs=1e-300), (i, g.id)
            assert r.passed[i, j] == (1.0 if g.passed else 0.0), (i, g.id)
    j = s.gates.index("closed-loop-stable")
    assert not r.passed[:, j].any()  # the loops fail: their remedies were searched in the batch
