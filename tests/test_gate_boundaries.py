"""Gate decisions at their edges: on the limit, one ulp either side, NaN, infinities (issue 17, item 2).

``apply`` and ``margin`` (ambdesign.gates) are called directly, for every
registered gate (each with its own sense and default severity). The rule
under test is the module's own definition: a ``min`` gate passes when
value >= limit, a ``max`` gate when value <= limit; the difference is
value - limit (``min``) or limit - value (``max``), the margin that over
|limit|, None against a zero limit or a value of the other sign (a relative
margin means nothing there); a value that is NaN or None never passes, and no
gate carries a non-finite number to its JSON.
"""

from __future__ import annotations

import math

import pytest

from ambdesign.gates import GateDef, Measure, apply, definitions, margin
from ambdesign.model import GateConfig

DEFINITIONS = definitions()
#: limits of both signs, zero, tiny and large magnitudes
LIMITS = (0.0, 1.0, -2.5, 3.0e-7, 4.7e4)


def _gate(defn: GateDef, value: float, limit: float, config: GateConfig | None = None):  # type: ignore[no-untyped-def]
    return apply(defn, Measure(value, limit, "boundary test"), config)


def test_every_gate_kind_is_covered() -> None:
    """Both senses and both default severities occur among the gates tested here."""
    assert {d.sense for d in DEFINITIONS.values()} == {"min", "max"}
    assert {d.severity for d in DEFINITIONS.values()} == {"error", "warning"}
    assert len(DEFINITIONS) >= 20


@pytest.mark.parametrize("gid", list(DEFINITIONS))
@pytest.mark.parametrize("limit", LIMITS)
def test_value_on_the_limit_passes_with_zero_margin(gid: str, limit: float) -> None:
    defn = DEFINITIONS[gid]
    g = _gate(defn, limit, limit)
    assert g.passed is True
    assert g.margin == (None if limit == 0 else 0.0)
    assert g.difference == 0.0
    assert not g.blocking
    assert (g.id, g.sense, g.limit, g.value) == (gid, defn.sense, limit, limit)


@pytest.mark.parametrize("gid", list(DEFINITIONS))
@pytest.mark.parametrize("limit", LIMITS)
@pytest.mark.parametrize("direction", [math.inf, -math.inf])
def test_one_ulp_from_the_limit(gid: str, limit: float, direction: float) -> None:
    defn = DEFINITIONS[gid]
    value = math.nextafter(limit, direction)
    g = _gate(defn, value, limit)
    right_side = (direction > 0) == (defn.sense == "min")
    assert g.passed is right_side
    assert g.difference is not None
    assert (g.difference > 0) is right_side
    assert g.blocking is (not right_side and defn.severity == "error")
    d = value - limit if defn.sense == "min" else limit - value
    assert g.difference == d
    if limit == 0:
        assert g.margin is None  # relative to 0 means nothing: the difference is the margin
    else:
        assert g.margin == d / abs(limit)
        assert g.margin != 0.0


@pytest.mark.parametrize("gid", list(DEFINITIONS))
@pytest.mark.parametrize("limit", LIMITS)
def test_nan_never_passes(gid: str, limit: float) -> None:
    defn = DEFINITIONS[gid]
    for missing in (math.nan, None):
        g = _gate(defn, missing, limit)  # type: ignore[arg-type]
        assert g.passed is False
        assert (g.value, g.margin, g.difference, g.missing) == (None, None, None, "does not exist")
        assert g.limit == limit  # a failing gate keeps its limit
        assert g.blocking is (defn.severity == "error")
        d = g.to_dict()
        assert (d["value"], d["margin"], d["difference"], d["limit"]) == (None, None, None, limit)
        assert d["status"] == ("fail" if defn.severity == "error" else "warn")


@pytest.mark.parametrize("gid", list(DEFINITIONS))
@pytest.mark.parametrize("limit", LIMITS)
@pytest.mark.parametrize("value", [math.inf, -math.inf])
def test_infinite_values(gid: str, limit: float, value: float) -> None:
    defn = DEFINITIONS[gid]
    g = _gate(defn, value, limit)
    right_side = (value > 0) == (defn.sense == "min")
    assert g.passed is right_side  # compared as infinite
    assert (g.value, g.margin, g.difference, g.missing) == (None, None, None, "unbounded")
    assert math.isnan(g.score)  # a study ranks it by its verdict (-inf or +inf)
    d = g.to_dict()
    assert (d["value"], d["margin"], d["missing"]) == (None, None, "unbounded")


@pytest.mark.parametrize("gid", list(DEFINITIONS))
@pytest.mark.parametrize("limit", [math.inf, -math.inf, math.nan])
def test_a_limit_is_finite(gid: str, limit: float) -> None:
    """A limit is a number the table, the JSON and JUnit can print: a non-finite one is refused."""
    with pytest.raises(ValueError, match="expected a finite limit"):
        _gate(DEFINITIONS[gid], 1.0, limit)


@pytest.mark.parametrize("gid", list(DEFINITIONS))
def test_the_specs_limit_replaces_the_default_on_its_boundary(gid: str) -> None:
    defn = DEFINITIONS[gid]
    # the default limit would fail the value in either sense; the spec's limit equals the value
    default = 10.0 if defn.sense == "min" else -10.0
    cfg = GateConfig(limit=0.5, severity="warning", reason="boundary test")
    g = _gate(defn, 0.5, default, cfg)
    assert (g.passed, g.limit, g.margin, g.severity, g.reason) == (True, 0.5, 0.0, "warning", "boundary test")
    below = _gate(defn, 0.5, default)
    assert below.passed is False
    assert below.limit == default
    assert below.blocking is (defn.severity == "error")
    lowered = _gate(defn, 0.5, default, GateConfig(severity="warning", reason="r"))
    assert lowered.passed is False
    assert not lowered.blocking


@pytest.mark.parametrize("sense", ["min", "max"])
@pytest.mark.parametrize(
    ("value", "limit", "expected_min"),
    [
        (3.0, 2.0, 0.5),  # (3 - 2) / 2
        (1.0, 2.0, -0.5),
        (-3.0, -2.0, -0.5),  # (-3 + 2) / |-2|
        (-1.0, -2.0, 0.5),
        (0.25, 0.0, 0.25),  # zero limit: absolute margin
        (-0.25, 0.0, -0.25),
        (2.0, 2.0, 0.0),
    ],
)
def test_margin_closed_form(sense: str, value: float, limit: float, expected_min: float) -> None:
    got = margin(value, limit, sense)  # type: ignore[arg-type]
    assert got == (expected_min if sense == "min" else -expected_min)


@pytest.mark.parametrize("sense", ["min", "max"])
def test_margin_at_the_edges(sense: str) -> None:
    sign = 1.0 if sense == "min" else -1.0
    assert math.isnan(margin(math.nan, 1.0, sense))  # type: ignore[arg-type]
    assert margin(math.inf, 1.0, sense) == sign * math.inf  # type: ignore[arg-type]
    assert margin(-math.inf, 0.0, sense) == -sign * math.inf  # type: ignore[arg-type]
    tiny = math.nextafter(0.0, 1.0)  # the smallest subnormal: its sign still decides
    assert margin(tiny, 0.0, sense) == sign * tiny  # type: ignore[arg-type]
