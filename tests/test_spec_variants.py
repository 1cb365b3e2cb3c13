"""The study's variant builder validates a variant exactly like the full build of its spec.

The reference is the full path of ``check``: ``Spec.model_validate`` of the
whole variant data, then the conversion (``ambdesign.spec._build``). The
builder (:class:`ambdesign.spec.variants.VariantBuilder`) hands unchanged
sections to pydantic already validated; these tests draw random variants of
the bundled fan and of configs/fan.yaml (random numeric fields, random
values, some of them invalid) and require the same Design (compared by
``repr``, exact to the last digit) or the same error message.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ambdesign.errors import SpecError
from ambdesign.spec import _build, bundled_spec_path
from ambdesign.spec.variants import VariantBuilder
from ambdesign.spec.yamlload import Loc, Located, load_yaml_file
from ambdesign.study.evaluate import _with_values
from ambdesign.study.schema import field_kind
from ambdesign.units import to_si

ROOT = Path(__file__).resolve().parents[1]


def _leaves(node: Any, loc: Loc = ()) -> list[tuple[Loc, Any]]:
    """Every scalar number or text leaf of the spec data with its location."""
    if isinstance(node, dict):
        return [x for k, v in node.items() for x in _leaves(v, (*loc, k))]
    if isinstance(node, list):
        return [x for i, v in enumerate(node) for x in _leaves(v, (*loc, i))]
    if isinstance(node, bool) or node is None:
        return []
    return [(loc, node)] if isinstance(node, int | float | str) else []


def _numeric(data: Any) -> list[tuple[Loc, float]]:
    """Locations of the numeric fields (numbers, or quantities with units) and their SI values."""
    out = []
    for loc, value in _leaves(data):
        if isinstance(value, int | float):
            out.append((loc, float(value)))
            continue
        kind = field_kind(loc)
        if kind is not None:
            try:
                out.append((loc, to_si(value, kind)))
            except ValueError:
                continue
    return out


def _outcome(build: Any) -> tuple[str, str]:
    try:
        return "design", repr(build())
    except SpecError as exc:
        return "error", str(exc)


@pytest.mark.parametrize("spec", [bundled_spec_path(), ROOT / "configs" / "fan.yaml"])
def test_variant_builder_equals_the_full_build(spec: Path) -> None:
    located = load_yaml_file(spec, display="spec.yaml")
    base = spec.resolve().parent
    builder = VariantBuilder(located, base=base)
    fields = _numeric(located.data)
    assert len(fields) > 60  # rotor, rings, stacks, actuator, controller, analysis, liftoff ...
    rng = np.random.default_rng(2026)
    kinds = {"design": 0, "error": 0}
    for k in range(150):
        picks = rng.choice(len(fields), size=int(rng.integers(1, 5)), replace=False)
        locs = [fields[i][0] for i in picks]
        # mostly a few percent off the nominal; one variant in five also takes a sign flip or zero
        factors = rng.normal(1.0, 0.05, len(picks))
        if k % 5 == 4:
            factors[0] = rng.choice([-1.0, 0.0, 40.0])
        values = np.array([fields[i][1] for i in picks]) * factors
        data = _with_values(located.data, locs, values)
        label = f"spec.yaml [sample {k}]"
        variant = Located(data, located.positions, located.key_positions, label)
        full = _outcome(lambda v=variant: _build(v, base=base))
        fast = _outcome(lambda d=data, s=label: builder.design(d, label=s))
        assert fast == full, (locs, values)
        kinds[full[0]] += 1
    assert kinds["design"] > 50  # both paths were exercised
    assert kinds["error"] > 10


def test_variant_builder_reports_the_spec_message() -> None:
    located = load_yaml_file(bundled_spec_path(), display="fan.yaml")
    builder = VariantBuilder(located, base=bundled_spec_path().parent)
    locs: list[Loc] = [("rotor", "mass"), ("active_bearing", "nominal_gap")]
    data = _with_values(located.data, locs, np.array([-0.2, 2e-4]))
    with pytest.raises(SpecError) as exc:
        builder.design(data, label="fan.yaml [sample 3]")
    line, col = located.where(("rotor", "mass"))
    assert str(exc.value) == (
        f"fan.yaml [sample 3]:{line}:{col} rotor.mass: expected a mass > 0 kg, instead received -0.2"
    )


def test_variant_builder_validates_a_changed_stack_again() -> None:
    # bearing II's stacks are placed by `bottom`: the stack validator derives z, and must do so
    # again (and only then) when the stack is validated from changed data
    located = load_yaml_file(bundled_spec_path(), display="fan.yaml")
    base = bundled_spec_path().parent
    builder = VariantBuilder(located, base=base)
    stack = located.data["passive_bearings"][1]["rotor_stack"]
    assert "bottom" in stack
    assert "z" not in stack
    for count in (2, 3, 5):
        data = _with_values(located.data, [("passive_bearings", 1, "rotor_stack", "count")], np.zeros(1))
        data["passive_bearings"][1]["rotor_stack"]["count"] = count
        full = _build(Located(data, located.positions, located.key_positions, "v"), base=base)
        fast = builder.design(data, label="v")
        assert repr(fast) == repr(full)
        rings = fast.passive_bearings[1].rotor_rings
        assert len(rings) == count
        # the lowest ring's lower face stays at `bottom` (StackSpec docstring)
        assert rings[0].z - rings[0].height / 2 == pytest.approx(to_si(stack["bottom"], "length"), abs=1e-15)
