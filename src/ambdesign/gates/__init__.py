"""Design gates: pass/fail checks on analysis results.

A gate is a function decorated with :func:`gate` in one of the topic modules
listed in :data:`GATE_MODULES`; adding a gate is writing that one function.
It receives the design and the lazy :class:`~ambdesign.analyses.Results` and
returns a :class:`Measure` (value, default limit, one sentence of
explanation). The framework applies the user's settings from the spec
(enabled, severity, limit, reason), decides pass/fail by the gate's sense
(``min``: value >= limit, ``max``: value <= limit) and computes the margin.

Gate modules import only light modules at top level; heavy calculators are
reached through ``results``.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

from ambdesign.model import Design, GateConfig, Severity

Sense = Literal["min", "max"]

#: topic modules holding gate definitions, in report order.
GATE_MODULES: tuple[str, ...] = (
    "ambdesign.gates.stiffness",
    "ambdesign.gates.passive",
    "ambdesign.gates.rotor",
    "ambdesign.gates.axial",
    "ambdesign.gates.control",
    "ambdesign.gates.liftoff",
)


@dataclass(frozen=True)
class Measure:
    """What a gate function returns.

    Attributes
    ----------
    value : float
        Measured value [gate unit, SI].
    limit : float
        Default limit [gate unit, SI] (the spec may override it).
    explanation : str
        One sentence saying what the numbers mean for the design.
    """

    value: float
    limit: float
    explanation: str


@dataclass(frozen=True)
class GateDef:
    """Static description of a gate.

    Attributes
    ----------
    id : str
        Stable identifier used in the spec, JSON and JUnit (kebab-case).
    title : str
        Short human title.
    unit : str
        SI unit of value and limit (display unit conversion is the table's job).
    sense : {"min", "max"}
        ``min``: pass when value >= limit; ``max``: pass when value <= limit.
    severity : {"error", "warning"}
        Default severity.
    fn : callable
        ``fn(design, results) -> Measure`` (or None when not applicable).
    """

    id: str
    title: str
    unit: str
    sense: Sense
    severity: Severity
    fn: Callable[[Design, Any], Measure | None]


@dataclass(frozen=True)
class Gate:
    """An evaluated gate.

    Attributes
    ----------
    id, title, unit : str
        From the definition.
    value, limit : float
        Measured value and the limit applied [unit].
    passed : bool
        Whether the value is on the right side of the limit.
    margin : float
        Relative margin: (value - limit) / |limit| for ``min`` gates,
        (limit - value) / |limit| for ``max`` gates; positive when passing.
    severity : {"error", "warning"}
        Severity applied (after the spec's override).
    sense : {"min", "max"}
    explanation : str
        One sentence.
    reason : str or None
        The spec's reason when the gate was relaxed or its limit changed.
    """

    id: str
    title: str
    value: float
    limit: float
    unit: str
    passed: bool
    margin: float
    severity: Severity
    sense: Sense
    explanation: str
    reason: str | None = None

    @property
    def blocking(self) -> bool:
        """True when this gate fails the design (error severity, not passed)."""
        return self.severity == "error" and not self.passed

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "id": self.id,
            "title": self.title,
            "passed": self.passed,
            "severity": self.severity,
            "value": _json_float(self.value),
            "limit": _json_float(self.limit),
            "unit": self.unit,
            "sense": self.sense,
            "margin": _json_float(self.margin),
            "explanation": self.explanation,
            "reason": self.reason,
        }


def _json_float(x: float) -> float | str:
    return x if math.isfinite(x) else ("inf" if x > 0 else "-inf" if x < 0 else "nan")


_REGISTRY: dict[str, GateDef] = {}


def gate(
    id: str, *, title: str, unit: str, sense: Sense, severity: Severity = "error"
) -> Callable[[Callable[[Design, Any], Measure | None]], Callable[[Design, Any], Measure | None]]:
    """Register a gate function (decorator)."""

    def deco(fn: Callable[[Design, Any], Measure | None]) -> Callable[[Design, Any], Measure | None]:
        if id in _REGISTRY and _REGISTRY[id].fn is not fn:
            raise RuntimeError(f"gate id {id!r} registered twice")
        _REGISTRY[id] = GateDef(id, title, unit, sense, severity, fn)
        return fn

    return deco


def definitions() -> dict[str, GateDef]:
    """All gate definitions, in report order."""
    for module in GATE_MODULES:
        importlib.import_module(module)
    return dict(_REGISTRY)


def gate_ids() -> list[str]:
    """Known gate ids (for spec validation and did-you-mean)."""
    return list(definitions())


def margin(value: float, limit: float, sense: Sense) -> float:
    """Relative margin of ``value`` against ``limit`` (positive = passing)."""
    d = value - limit if sense == "min" else limit - value
    scale = abs(limit) if limit != 0 else 1.0
    return d / scale


def apply(defn: GateDef, measure: Measure, config: GateConfig | None) -> Gate:
    """Apply the spec's settings to a measured gate."""
    cfg = config or GateConfig()
    limit = measure.limit if cfg.limit is None else cfg.limit
    passed = measure.value >= limit if defn.sense == "min" else measure.value <= limit
    if math.isnan(measure.value):
        passed = False
    return Gate(
        id=defn.id,
        title=defn.title,
        value=measure.value,
        limit=limit,
        unit=defn.unit,
        passed=bool(passed),
        margin=margin(measure.value, limit, defn.sense),
        severity=cfg.severity or defn.severity,
        sense=defn.sense,
        explanation=measure.explanation,
        reason=cfg.reason,
    )


def evaluate(design: Design, results: Any, *, only: set[str] | None = None) -> list[Gate]:
    """Evaluate every enabled gate of ``design``.

    Parameters
    ----------
    design : Design
    results : Results
        Lazy results of ``design`` (analyses are computed as gates need them).
    only : set of str, optional
        Evaluate only these gate ids.

    Returns
    -------
    list of Gate
        In report order; gates that do not apply to the design (their
        function returns None) are left out.
    """
    out: list[Gate] = []
    for gid, defn in definitions().items():
        if only is not None and gid not in only:
            continue
        cfg = design.gates.get(gid)
        if cfg is not None and not cfg.enabled:
            continue
        measure = defn.fn(design, results)
        if measure is None:
            continue
        out.append(apply(defn, measure, cfg))
    return out
