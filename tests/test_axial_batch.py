"""The axial analyses over a leading axis of variants: a batch equals each variant computed alone.

``actuator``, ``budget`` and ``plant`` have batch entry points
(:data:`ambdesign.analyses.BATCHED`); their scalar entry point is the batch
of one. A chunk of DIFFERENT variants (every input the three analyses read
varied: gap, magnet, coil, mass, passive forces and stiffnesses, the
identified model, the plant source, the frequency grid, a variant that
would have to push, one without a zero-current equilibrium) must give each
variant's numbers alone to rel 1e-12 (issue 15; the tolerance of
tests/test_study.py), compared on ``to_dict``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest

from ambdesign.analyses import BATCHED, Results, compute_batch
from ambdesign.model import Design, TransferFunction

REL = 1e-12


def _replace(design: Design, **sections: dict[str, Any]) -> Design:
    """The design with fields of its sections replaced, e.g. ``active_bearing={"turns": 90}``."""
    return dataclasses.replace(
        design, **{k: dataclasses.replace(getattr(design, k), **v) for k, v in sections.items()}
    )


def _stated(design: Design, index: int, **values: float) -> Design:
    bearings = list(design.passive_bearings)
    b = bearings[index]
    assert b.stated is not None
    bearings[index] = dataclasses.replace(b, stated=dataclasses.replace(b.stated, **values))
    return dataclasses.replace(design, passive_bearings=tuple(bearings))


def _variants(fan: Design) -> list[Design]:
    ab = fan.active_bearing
    swapped = TransferFunction(tuple(-x for x in fan.plant.identified.num), fan.plant.identified.den)  # type: ignore[union-attr]
    return [
        fan,
        _replace(fan, active_bearing={"nominal_gap": 0.8 * ab.nominal_gap}),
        _replace(fan, active_bearing={"remanence": 1.07 * ab.remanence, "turns": ab.turns + 20}),
        _replace(fan, active_bearing={"leakage_factor": 0.9, "current_factor": 0.97}),
        _replace(fan, rotor={"mass": 1.3 * fan.rotor.mass}),
        _stated(fan, 0, axial_force=0.8 * fan.passive_bearings[0].stated.axial_force),  # type: ignore[union-attr]
        _stated(fan, 1, axial_instability=0.5 * fan.passive_bearings[1].stated.axial_instability),  # type: ignore[union-attr]
        # the passive forces no longer hold the rotor up: the actuator would have to push
        _stated(fan, 0, axial_force=0.0),
        _replace(fan, plant={"source": "physics"}),
        _replace(fan, plant={"identified": swapped}),
        _replace(fan, plant={"identified": None, "source": "physics"}),
        _replace(fan, analysis={"frequency_min": 2.0, "frequency_points": 150}),
        _replace(
            fan, active_bearing={"nominal_gap": 1.5 * ab.nominal_gap}, rotor={"mass": 0.9 * fan.rotor.mass}
        ),
    ]


def _close(a: Any, b: Any, where: str = "") -> None:
    """Equal structure; numbers within rel 1e-12 (NaN equals NaN), everything else equal."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _close(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{where}[{k}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert isinstance(b, float | int), where
        if math.isnan(a):
            assert math.isnan(b), where
        else:
            assert a == pytest.approx(b, rel=REL, abs=0.0), where
    else:
        assert a == b, where


@pytest.mark.parametrize("name", ["actuator", "budget", "plant"])
def test_axial_batch_equals_each_variant_alone(fan_design: Design, name: str) -> None:
    assert name in BATCHED
    designs = _variants(fan_design)
    alone = [Results(d)[name].to_dict() for d in designs]
    batch = [Results(d) for d in designs]
    compute_batch(batch, [name])
    together = [r[name].to_dict() for r in batch]
    for k, (x, y) in enumerate(zip(together, alone, strict=True)):
        _close(x, y, f"variant {k}")
    # the variants differ in what the analysis reports (so equality is not that of one variant)
    assert len({repr(d) for d in alone}) >= 5


def test_budget_batch_keeps_the_branches_of_each_variant(fan_design: Design) -> None:
    designs = _variants(fan_design)
    batch = [Results(d) for d in designs]
    compute_batch(batch, ["budget"])
    pushing = batch[7]["budget"]
    # eq. 6 pulls only: without the passive lift the steady current and fixed-passive gaps are NaN
    assert not pushing.pulls_one_way
    assert math.isnan(pushing.steady_current)
    assert all(math.isnan(x) for x in pushing.target_gap_range_fixed_passive)
    held = batch[0]["budget"]
    assert held.pulls_one_way
    assert np.isfinite(held.steady_current)
    # the zero-current gap balances the force law with the passive forces following the rotor
    from ambdesign.axial.actuator import force

    zc = held.zero_current_gap
    pull = held.required_pull + held.passive_stiffness * (zc - held.gap)
    assert float(force(designs[0].active_bearing, 0.0, zc)) == pytest.approx(pull, rel=1e-9)


def test_plant_batch_shares_the_identified_model_only_between_equal_inputs(fan_design: Design) -> None:
    designs = _variants(fan_design)
    batch = [Results(d) for d in designs]
    compute_batch(batch, ["plant"])
    plants = [r["plant"] for r in batch]
    # the same identified model and grid: one realisation object; the negated model: its own
    assert plants[0].identified is plants[1].identified
    assert plants[9].identified is not plants[0].identified
    assert plants[9].identified_sign_flipped != plants[0].identified_sign_flipped
    np.testing.assert_array_equal(plants[9].identified.A, plants[0].identified.A)  # type: ignore[union-attr]
    assert plants[10].identified is None
    # a coarser grid finds its largest difference on its own grid
    f = np.geomspace(2.0, designs[11].analysis.frequency_max, 150)
    assert plants[11].response_difference_frequency in f


def test_budget_target_gaps_are_the_equilibria_of_the_target_current_alone(fan_design: Design) -> None:
    # the steady-current gate reads the budget's target gaps when its limit is the budget's target:
    # each element of the budget's (n, 3) solve stops on its own step, so they are exactly the
    # roots a solve of -+target alone finds (compared with ==, not a tolerance)
    from ambdesign.axial.budget import equilibrium_gap

    designs = _variants(fan_design)
    batch = [Results(d) for d in designs]
    compute_batch(batch, ["budget"])
    for d, r in zip(designs, batch, strict=True):
        b = r["budget"]
        t = b.target_current
        alone = equilibrium_gap(
            d.active_bearing, [-t, t], required_pull=b.required_pull, passive_stiffness=b.passive_stiffness
        )
        np.testing.assert_array_equal(np.array(b.target_gap_range), alone)


def test_steady_current_gate_with_its_own_limit_solves_its_gaps(fan_design: Design) -> None:
    from ambdesign.axial.budget import equilibrium_gap
    from ambdesign.gates import evaluate
    from ambdesign.model import GateConfig

    limit = 0.4  # not the budget's 0.1 A target: the gate solves -+0.4 A itself
    design = dataclasses.replace(
        fan_design, gates={**fan_design.gates, "steady-current": GateConfig(limit=limit, reason="test")}
    )
    r = Results(design)
    (g,) = evaluate(design, r, only={"steady-current"})
    b = r["budget"]
    lo, hi = equilibrium_gap(
        design.active_bearing, [-limit, limit], required_pull=b.required_pull,
        passive_stiffness=b.passive_stiffness,
    )
    assert g.limit == limit
    assert abs(b.steady_current) <= limit  # the fan's 0.30 A is within 0.4 A ...
    assert f"set-points {lo * 1e3:.4g}-{hi * 1e3:.4g} mm" in g.explanation  # ... for -+0.4 A's range
    lo_t, hi_t = b.target_gap_range
    assert f"{lo_t * 1e3:.4g}-{hi_t * 1e3:.4g}" not in g.explanation
