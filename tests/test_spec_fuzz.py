"""Property test: any generated or mutated spec gives a Design or a SpecError, never another exception.

An accepted spec must also be a physical design (positive masses, inertias, gaps, limits; finite
numbers everywhere), so that a spec wrongly accepted is seen, not only one wrongly crashing.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ambdesign.errors import SpecError
from ambdesign.model import Design
from ambdesign.spec import load_spec_text

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
FAN_TEXT = (CONFIGS / "fan.yaml").read_text(encoding="utf-8")
FAN = yaml.safe_load(FAN_TEXT)

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["4000 rpm", "85 um", "-3 mm", "1e400 m", "nan mm", "5 kg", "18.02 N*m/rad", "x", ""]),
    st.text(max_size=12),
)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3),
    max_leaves=6,
)


def _paths(obj: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += _paths(v, (*prefix, i))
    return out


PATHS = [p for p in _paths(FAN) if p]


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    data = copy.deepcopy(FAN)
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        path = draw(st.sampled_from(PATHS))
        parent: Any = data
        try:
            for part in path[:-1]:
                parent = parent[part]
            action = draw(st.sampled_from(["replace", "delete", "add"]))
            if action == "replace":
                parent[path[-1]] = draw(values)
            elif action == "delete":
                del parent[path[-1]]
            elif isinstance(parent, dict):
                parent[draw(st.text(min_size=1, max_size=10))] = draw(values)
        except (KeyError, IndexError, TypeError):
            continue  # the path vanished through an earlier mutation
    return data


#: fields the physics needs strictly positive (model.py docstrings; the paper's Tables 1-2 and sec. 2)
POSITIVE = {
    "rotor": ("mass", "inertia_transverse", "inertia_polar", "rated_speed", "bearing_gap", "vibration_limit"),
    "active_bearing": ("pole_area_inner", "pole_area_outer", "turns", "remanence", "magnet_thickness",
                       "magnet_mu_r", "leakage_factor", "nominal_gap", "coil_resistance", "current_limit"),
}


def _numbers(obj: Any, where: str = "design") -> list[tuple[str, float]]:
    """Every float in a design's dataclass tree, with where it sits."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = dataclasses.fields(obj)
        return [n for f in fields for n in _numbers(getattr(obj, f.name), f"{where}.{f.name}")]
    if isinstance(obj, (list, tuple)):
        return [n for i, v in enumerate(obj) for n in _numbers(v, f"{where}[{i}]")]
    if isinstance(obj, dict):
        return [n for k, v in obj.items() for n in _numbers(v, f"{where}[{k!r}]")]
    if isinstance(obj, float) and not isinstance(obj, bool):
        return [(where, obj)]
    return []


def _assert_physical(design: Design) -> None:
    """What an accepted spec must give: no NaN or infinity, and the positive fields positive."""
    for where, x in _numbers(design):
        assert math.isfinite(x), f"accepted a non-finite {where} = {x}"
    for part, names in POSITIVE.items():
        for name in names:
            value = getattr(getattr(design, part), name)
            assert value > 0, f"accepted {part}.{name} = {value!r}"
    assert design.rotor.eccentricity >= 0


def _check(text: str) -> None:
    problems: tuple[object, ...] = ()
    try:
        result = load_spec_text(text, file="fuzz.yaml", base=CONFIGS)
    except SpecError as exc:
        problems = exc.problems
        result = None
    if result is None:
        assert problems
        assert all(str(p).startswith("fuzz.yaml") for p in problems)
    else:
        assert isinstance(result, Design)
        _assert_physical(result)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_specs(data: dict[str, Any]) -> None:
    _check(yaml.safe_dump(data, allow_unicode=True))


@settings(max_examples=150, deadline=None)
@given(st.integers(min_value=0, max_value=len(FAN_TEXT) - 1), st.text(max_size=5), st.integers(0, 5))
def test_text_edits(pos: int, insert: str, delete: int) -> None:
    _check(FAN_TEXT[:pos] + insert + FAN_TEXT[pos + delete :])


@settings(max_examples=50, deadline=None)
@given(st.dictionaries(st.text(max_size=10), values, max_size=5))
def test_arbitrary_documents(data: dict[str, Any]) -> None:
    _check(yaml.safe_dump(data, allow_unicode=True))


bad_numbers = st.one_of(
    st.floats(max_value=0.0),
    st.sampled_from([math.nan, math.inf, -math.inf, "0 kg", "-1 mm", "nan mm", "inf A", "-3 mm", "0"]),
)


@settings(max_examples=150, deadline=None)
@given(st.sampled_from([(part, name) for part, names in POSITIVE.items() for name in names]), bad_numbers)
def test_a_non_positive_physical_value_is_never_accepted(field: tuple[str, str], value: object) -> None:
    """The property above can see a wrong acceptance: here every spec must be refused, and located."""
    part, name = field
    data = copy.deepcopy(FAN)
    data[part][name] = value
    text = yaml.safe_dump(data, allow_unicode=True)
    with pytest.raises(SpecError) as info:
        load_spec_text(text, file="fuzz.yaml", base=CONFIGS)
    assert any(name in str(p) for p in info.value.problems), info.value.problems
