"""LQG/LTR designs of many plants as one stack equal each plant's design alone (issue 24).

A study of the fan with ``plant.source: physics`` has one design plant per variant
(eq. 8 behind the coil, changing with the mass, k_i, the gap and the coil), and
:func:`ambdesign.control.ltr.ltr_designs` designs them as one stack. Here a set of
such plants, chosen so that the designs differ strongly (automatic q from 3e23 to
4e31, unstable poles from 247 to 5,523 rad/s, plant order 2 without coil inductance
and 3 with it) and one of them (a fiftieth of the mass) fails the sampled
closed-loop gate at 10 kHz, is designed as one stack and plant by plant.

The tolerance. Each step of the stack acts on each plant as on a batch of one
(LAPACK runs per matrix, the sign iteration scales and stops each member as alone,
the rest is elementwise), so the designs come out equal bit for bit on this machine;
the test does not insist on that (a BLAS may pick another kernel for a stack), but
on the rounding error the conditioning of the Riccati solutions allows. The normwise
condition number of the cheap-control regulator equation (Byers 1985; Kenney and
Hewer 1990, ``||Omega^-1|| (||Q|| + 2 ||A|| ||P|| + ||S|| ||P||^2) / ||P||`` on the
balanced problem the solver solves) is 2e16 to 4e22 for these q: as a bound it
allows everything, so the test measures the conditioning instead. Each plant's
matrices are perturbed by one unit in the last place (relative 2^-52, random signs)
four times and designed again: how far each field moves is how far a
backward-stable evaluation of the same design may move it. The tolerance of a field
is ten times the largest such move, at least the field's own stopping tolerance
(the crossings are refined to 1e-13 in log frequency, so frequencies to rel 1e-12).
The tolerances come out so: the gains and margins 5e-7, the peak sensitivity 2e-8,
q 1e-6, the loop's and the controller's responses 3e-6 (the well-conditioned
fields, asserted below 1e-5 so that the test can fail; two different plants'
designs are 1e3 times further apart, asserted too); the closed-loop poles 3e-3
(the filter's double pole splits by about sqrt(eps cond)); the separation error and
the eigenvector condition, set by that split, move by several times their value:
for them only bit-for-bit equality of the stack, which the study test below checks
through the gates, means anything, and it holds.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ambdesign.analyses import Results, compute_batch
from ambdesign.control import lqg, ltr, robust
from ambdesign.lti import StateSpace
from ambdesign.model import Design
from ambdesign.spec import bundled_spec_path

#: scalar fields the gates read (directly or through the sampled loop's continuous figures)
SCALARS = ("recovery", "recovery_error", "target_crossover", "crossover", "phase_margin", "delay_margin",
           "gain_margin_upper", "gain_margin_lower", "gain_margin_upper_frequency",
           "gain_margin_lower_frequency", "peak_sensitivity", "peak_sensitivity_frequency",
           "peak_complementary_sensitivity", "separation_error", "eigenvector_condition")
#: arrays compared normwise (relative to their largest entry)
ARRAYS = ("kalman_gain", "regulator_gain", "loop", "target_loop", "controller_response")
#: the fields whose conditioning is good: their tolerance must come out small
WELL_CONDITIONED = ("kalman_gain", "regulator_gain", "loop", "target_loop", "controller_response",
                    "crossover", "phase_margin", "delay_margin", "gain_margin_upper", "gain_margin_lower",
                    "peak_sensitivity", "peak_complementary_sensitivity", "discrete_response")
#: stopping tolerance of the crossing refinement (1e-13 in log frequency) and golden sections
FLOOR = 1e-12
PERTURBATIONS = 4


def _with(design: Design, **parts: Any) -> Design:
    return dataclasses.replace(design, **{
        name: dataclasses.replace(getattr(design, name), **fields) for name, fields in parts.items()})


def _variants(fan: Design) -> dict[str, Design]:
    phys = _with(fan, plant={"source": "physics"})
    a, m = phys.active_bearing, phys.rotor.mass
    return {
        "nominal": phys,
        "mass / 50 (fails closed-loop-stable)": _with(phys, rotor={"mass": m * 0.02}),
        "mass / 10": _with(phys, rotor={"mass": m * 0.1}),
        "mass x 10": _with(phys, rotor={"mass": m * 10}),
        "gap x 0.5": _with(phys, active_bearing={"nominal_gap": a.nominal_gap * 0.5}),
        "gap x 2": _with(phys, active_bearing={"nominal_gap": a.nominal_gap * 2}),
        "k_i x 0.3 (turns)": _with(phys, active_bearing={"turns": int(a.turns * 0.3)}),
        "k_i x 3 (turns)": _with(phys, active_bearing={"turns": a.turns * 3}),
        "coil L x 100": _with(phys, active_bearing={"coil_inductance": a.coil_inductance * 100}),
        "no coil inductance": _with(phys, active_bearing={"coil_inductance": 0.0}),
        "no coil, mass x 3": _with(phys, active_bearing={"coil_inductance": 0.0}, rotor={"mass": m * 3}),
    }


@pytest.fixture(scope="module")
def variants(fan_design: Design) -> dict[str, Design]:
    return _variants(fan_design)


@pytest.fixture(scope="module")
def plants(variants: dict[str, Design]) -> dict[str, StateSpace]:
    return {name: Results(v)["plant"].nominal for name, v in variants.items()}


def _settings(design: Design, recovery: float | None) -> dict[str, Any]:
    c = design.controller
    return {"bandwidth": c.bandwidth, "sample_rate": c.sample_rate,
            "frequency": lqg.design_frequencies(design), "recovery": recovery,
            "recovery_error": c.recovery_error, "prewarp": c.prewarp, "zone_limits": c.sensitivity_zones}


def _ulp(plant: StateSpace, rng: np.random.Generator) -> StateSpace:
    """``plant`` with every entry moved by one unit in the last place (random sign)."""
    def move(M: Any) -> Any:
        return M * (1.0 + np.finfo(float).eps * rng.choice([-1.0, 1.0], size=M.shape))
    return StateSpace(move(plant.A), move(plant.B), move(plant.C), plant.D)


def _discrete_response(d: ltr.LtrDesign) -> Any:
    f = np.geomspace(1.0, 0.45 * d.sample_rate, 200)
    return d.discrete.freqresp(f)


def _pole_distance(a: Any, b: Any) -> float:
    """Largest distance from a pole of ``a`` to the nearest of ``b``, relative to its magnitude (and back)."""
    def one(x: Any, y: Any) -> float:
        return float(np.max(np.min(np.abs(x[:, None] - y[None, :]), axis=1) / np.maximum(np.abs(x), 1.0)))
    return max(one(a, b), one(b, a))


def _deviation(x: ltr.LtrDesign, y: ltr.LtrDesign) -> dict[str, float]:
    """Relative deviation of each compared field of ``y`` from ``x`` (0: equal, inf: one is missing)."""
    out: dict[str, float] = {}
    for name in SCALARS:
        a, b = float(getattr(x, name)), float(getattr(y, name))
        if math.isnan(a) or math.isnan(b) or math.isinf(a) or math.isinf(b):
            out[name] = 0.0 if (a == b or (math.isnan(a) and math.isnan(b))) else math.inf
        else:
            out[name] = abs(a - b) / max(abs(a), 1e-300)
    for name in ARRAYS:
        a, b = np.asarray(getattr(x, name)), np.asarray(getattr(y, name))
        out[name] = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    a, b = _discrete_response(x), _discrete_response(y)
    out["discrete_response"] = float(np.max(np.abs(a - b) / np.abs(a)))
    out["closed_loop_poles"] = _pole_distance(x.closed_loop_poles, y.closed_loop_poles)
    out["separation_poles"] = _pole_distance(x.separation_poles, y.separation_poles)
    return out


def _tolerances(plants: list[StateSpace], settings: dict[str, Any]) -> list[dict[str, float]]:
    """Per plant and field: ten times the largest move under one-ulp perturbations (module docstring)."""
    alone = ltr.ltr_designs(plants, **settings)
    rng = np.random.default_rng(24)
    spread = [dict.fromkeys(_deviation(a, a), 0.0) for a in alone]
    for _ in range(PERTURBATIONS):
        moved = ltr.ltr_designs([_ulp(p, rng) for p in plants], **settings)
        for s, a, b in zip(spread, alone, moved, strict=True):
            for name, v in _deviation(a, b).items():
                s[name] = max(s[name], v)
    return [{name: max(10.0 * v, FLOOR) for name, v in s.items()} for s in spread]


def test_the_plants_differ_strongly(variants: dict[str, Design], plants: dict[str, StateSpace]) -> None:
    """The set spans what a physics study can vary, and one plant fails the sampled closed loop."""
    settings = _settings(variants["nominal"], None)
    designs = {n: ltr.ltr_design(p, **settings) for n, p in plants.items()}
    q = np.array([d.recovery for d in designs.values()])
    assert q.max() / q.min() > 1e7  # 3e23 (no coil) to 4e31 (a slow coil)
    fastest = np.array([float(np.max(d.unstable_poles.real)) for d in designs.values()])
    assert fastest.max() / fastest.min() > 20  # 247 rad/s (mass x 10) to 5,523 rad/s (mass / 50)
    assert {p.order for p in plants.values()} == {2, 3}
    assert len({p.A.tobytes() for p in plants.values()}) == len(plants)
    failing = Results(variants["mass / 50 (fails closed-loop-stable)"])["sampled_loop"]
    assert not failing.stable
    assert failing.radius > 1.0
    assert Results(variants["nominal"])["sampled_loop"].stable


@pytest.mark.parametrize("recovery", [None, 1e30], ids=["automatic q", "fixed q"])
def test_each_stacked_design_equals_its_design_alone(variants: dict[str, Design],
                                                      plants: dict[str, StateSpace],
                                                      recovery: float | None) -> None:
    settings = _settings(variants["nominal"], recovery)
    for order in (2, 3):
        names = [n for n, p in plants.items() if p.order == order]
        group = [plants[n] for n in names]
        stacked = ltr.ltr_designs(group, **settings)
        tolerances = _tolerances(group, settings)
        for name, plant, one, tol in zip(names, group, stacked, tolerances, strict=True):
            alone = ltr.ltr_design(plant, **settings)
            assert one.closed_loop_stable == alone.closed_loop_stable, name
            assert one.sensitivity_zone == alone.sensitivity_zone, name
            assert one.warnings == alone.warnings, name
            assert one.recovery_automatic == (recovery is None)
            for field, dev in _deviation(alone, one).items():
                assert dev <= tol[field], (name, field, dev, tol[field])
            for field in WELL_CONDITIONED:
                assert tol[field] < 1e-5, (name, field, tol[field])  # the comparison means something


def test_a_stack_is_not_its_first_plant(plants: dict[str, StateSpace], variants: dict[str, Design]) -> None:
    """The tolerances separate different plants: the designs of two plants are far apart."""
    settings = _settings(variants["nominal"], None)
    a, b = ltr.ltr_designs([plants["nominal"], plants["mass x 10"]], **settings)
    tol = _tolerances([plants["nominal"]], settings)[0]
    dev = _deviation(a, b)
    assert dev["regulator_gain"] > 1e3 * tol["regulator_gain"]
    assert dev["phase_margin"] > 1e3 * tol["phase_margin"]


def test_analyse_batch_designs_each_order_as_one_stack(variants: dict[str, Design],
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    """``controller`` of a batch of physics variants: one ``ltr_designs`` call per plant order."""
    calls: list[int] = []
    original = ltr.ltr_designs

    def counted(plants: Any, **kw: Any) -> Any:
        calls.append(len(plants))
        return original(plants, **kw)

    alone = {n: Results(v)["controller"] for n, v in variants.items()}
    batch = [Results(v) for v in variants.values()]
    for r in batch:
        r["plant"]
    monkeypatch.setattr(ltr, "ltr_designs", counted)
    compute_batch(batch, ["controller"])
    orders = [Results(v)["plant"].nominal.order for v in variants.values()]
    assert sorted(calls) == sorted([orders.count(2), orders.count(3)])  # one stack per plant order
    for (name, x), r in zip(alone.items(), batch, strict=True):
        y = r["controller"]
        assert x.to_dict() == y.to_dict(), name  # equal here; the tolerance test says how far it may go


def test_robust_stack_equals_each_test_alone(variants: dict[str, Design],
                                             plants: dict[str, StateSpace]) -> None:
    """``robust.evaluate_designs`` on a stack equals each plant's test, and the sweep's path at one bandwidth.

    The order-3 plants the fan's measured response still follows at its lowest decade (k_i x 3 and
    a 100 times slower coil do not: their test is a DataError, alone as in a batch).
    """
    names = ["nominal", "mass / 50 (fails closed-loop-stable)", "mass / 10", "mass x 10", "gap x 0.5",
             "gap x 2"]
    results = {n: Results(variants[n]) for n in names}
    chosen = [results[n]["controller"] for n in names]
    group = [plants[n] for n in names]
    errors = robust.modelling_errors(variants["nominal"], group, results[names[0]]["frf"])
    assert errors is not None
    bw = variants["nominal"].controller.bandwidth
    q = np.array([c.recovery for c in chosen])
    stacked = robust.evaluate_designs(group, errors, bw, q)
    grid = lqg.design_frequencies(variants["nominal"])
    for i, name in enumerate(names):
        (one,) = robust.evaluate_designs([group[i]], [errors[i]], bw, q[i : i + 1])
        sweep = robust.evaluate_bandwidths(group[i], errors[i], np.array([bw]), grid=grid,
                                           recovery=float(q[i]))
        for other, rel in ((one, 0.0), (sweep, 1e-9)):  # the sweep's own path: rounding apart
            assert stacked[i].stable[0] == other.stable[0], name
            assert stacked[i].ratio[0] == pytest.approx(other.ratio[0], rel=rel), name
            assert stacked[i].worst_frequency[0] == other.worst_frequency[0], name
            np.testing.assert_allclose(stacked[i].inverse_ks, other.inverse_ks, rtol=max(rel, 1e-300))
        assert results[name]["robust"].ratio == stacked[i].ratio[0], name


PHYSICS_STUDY = """
spec: fan.yaml
overrides: {{rotor.model: fixed-point, plant.source: physics}}
samples: 12
chunk_size: {chunk}
seed: 3
sampler: sobol
gates: all
parameters:
  - {{path: rotor.mass, distribution: uniform, low: -97 %, high: 20 %}}
  - {{path: active_bearing.nominal_gap, distribution: uniform, low: -5 %, high: 5 %}}
  - {{path: active_bearing.remanence, distribution: uniform, low: -5 %, high: 5 %}}
  - {{path: active_bearing.coil_inductance, distribution: uniform, low: 0.5 mH, high: 20 mH}}
"""


def test_physics_study_is_identical_batched_and_one_by_one(tmp_path: Path) -> None:
    """The sample table of a physics-plant study: byte-identical in one chunk and in chunks of one."""
    from ambdesign.study.aggregate import combine, table_bytes
    from ambdesign.study.backends import run_chunks
    from ambdesign.study.schema import load_study

    data = bundled_spec_path().parent
    for name in ("fan.yaml", "fan-frf.csv", "actuator-force.csv"):
        shutil.copy(data / name, tmp_path / name)
    tables = []
    for chunk in (12, 1):
        path = tmp_path / f"study-{chunk}.yaml"
        path.write_text(PHYSICS_STUDY.format(chunk=chunk), encoding="utf-8")
        s = load_study(path)
        result = combine(s, run_chunks(s))
        tables.append(table_bytes(result, ".csv"))
    assert tables[0] == tables[1]
    stable = result.passed[:, result.study.gates.index("closed-loop-stable")]
    evaluated = np.array([not e for e in result.errors])
    # some variants fail the sampled loop (the lightest rotors), some pass; the measured response
    # does not follow some plants (a DataError of the robust test, the sample not evaluated)
    assert (stable[evaluated] == 0.0).any()
    assert (stable[evaluated] == 1.0).any()
