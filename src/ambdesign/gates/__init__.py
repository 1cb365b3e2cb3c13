"""Design gates: pass/fail checks on analysis results.

A gate is a function decorated with :func:`gate` in one of the topic modules
listed in :data:`GATE_MODULES`; adding a gate is writing that one function.
It receives the design and the lazy :class:`~ambdesign.analyses.Results` and
returns a :class:`Measure` (value, default limit, one sentence of
explanation), or :class:`NotRun` with the reason when the design lacks what it
needs (a gate that cannot be evaluated is reported, never left out). The
framework applies the user's settings from the spec (enabled, severity,
limit, reason), decides pass/fail by the gate's sense (``min``: value >=
limit, ``max``: value <= limit) and computes the margin.

A quantity that does not exist (the resonance of a divergent rotor) is a
value of None, and the gate fails; when another gate's failure is why, the
gate returns :func:`because` (the root cause is explained once, in its own
gate). An infinite value (no phase crossover: an unbounded gain margin) is
compared as it is and reported as None with ``missing = "unbounded"``: no
evaluated gate carries a non-finite number to a printer.

Gate modules import only light modules at top level; heavy calculators are
reached through ``results``.
"""

from __future__ import annotations

import importlib
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from ambdesign.model import Design, GateConfig, Severity

Sense = Literal["min", "max"]

#: topic modules holding gate definitions, in report order.
GATE_MODULES: tuple[str, ...] = (
    "ambdesign.gates.stiffness",
    "ambdesign.gates.passive",
    "ambdesign.gates.rotor",
    "ambdesign.gates.bending",
    "ambdesign.gates.axial",
    "ambdesign.gates.control",
    "ambdesign.gates.liftoff",
)


@dataclass(frozen=True)
class Measure:
    """What a gate function returns.

    Attributes
    ----------
    value : float or None
        Measured value [gate unit, SI]; None when the quantity does not
        exist for this design (the gate then fails; say why in
        ``explanation``). ``inf`` is allowed (unbounded) and compared as is.
    limit : float
        Default limit [gate unit, SI] (the spec may override it), the same
        whether the gate passes or fails.
    explanation : str or callable
        One sentence saying what the numbers mean for the design, or a
        function of no arguments returning it, for a sentence that needs
        numbers no value or verdict needs (it is called when the sentence is
        first read: :attr:`Gate.explanation`).
    because : str or None
        The id of the gate whose failure makes this one fail (its root
        cause, explained there), see :func:`because`.
    """

    value: float | None
    limit: float
    explanation: str | Callable[[], str]
    because: str | None = None


def because(gate_id: str, limit: float, words: str) -> Measure:
    """The failing measure of a gate whose quantity does not exist because ``gate_id`` fails.

    Parameters
    ----------
    gate_id : str
        The root-cause gate (``"static-stability"``, ``"actuator-direction"``,
        ``"closed-loop-stable"``); it explains the cause, this gate does not repeat it.
    limit : float
        This gate's default limit (the one it has when it passes).
    words : str
        A few words on what does not exist (``"a divergent rotor has no steady amplitude"``).
    """
    return Measure(None, limit, f"because {gate_id} fails: {words}.", because=gate_id)


@dataclass(frozen=True)
class NotRun:
    """What a gate function returns when the gate cannot be evaluated for this design.

    Attributes
    ----------
    reason : str
        What is missing, in the spec's terms (``"no runup: section in the spec"``).
    """

    reason: str


GateFn = Callable[[Design, Any], "Measure | NotRun | None"]

#: the reason given for a gate whose function returns None (says nothing more specific).
NOT_APPLICABLE = "does not apply to this design"

GateStatus = Literal["pass", "fail", "warn", "not-run"]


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
        ``fn(design, results) -> Measure``, or :class:`NotRun` (None: not applicable).
    """

    id: str
    title: str
    unit: str
    sense: Sense
    severity: Severity
    fn: GateFn


@dataclass(frozen=True)
class Gate:
    """An evaluated gate.

    Attributes
    ----------
    id, title, unit : str
        From the definition.
    value : float or None
        Measured value [unit], always finite; None when the gate did not run,
        when the quantity does not exist (``missing`` says why) or is
        unbounded (``missing == "unbounded"``).
    limit : float or None
        The limit applied [unit], the same object whether the gate passes or
        fails; None only for a gate that did not run and whose limit the
        spec does not set.
    passed : bool
        Whether the value is on the right side of the limit (False when not run).
    margin : float or None
        Relative margin: (value - limit) / |limit| for ``min`` gates,
        (limit - value) / |limit| for ``max`` gates; positive when passing.
        None when there is no value, and when a relative margin means
        nothing: a limit of 0, or a value of the other sign than the limit
        (``difference`` is then the margin to read).
    difference : float or None
        The same distance in the gate's unit: value - limit (``min``) or
        limit - value (``max``), positive when passing; None without a value.
    severity : {"error", "warning"}
        Severity applied (after the spec's override).
    sense : {"min", "max"}
    explanation : str
        One sentence (a property: a deferred sentence, see :class:`Measure`,
        is written when first read; ``evaluate`` reads it unless asked not to).
    reason : str or None
        The spec's reason when the gate was relaxed or its limit changed.
    not_run : str or None
        Why the gate was not evaluated (None when it ran).
    missing : str or None
        Why ``value`` is None although the gate ran: ``"unbounded"``, or the
        quantity does not exist (the explanation says why).
    because : str or None
        The gate whose failure is the root cause of this one's (it explains
        the cause; this gate's explanation says ``because <id>``).
    relaxation : str or None
        What the spec relaxed, in words (``"limit 1000 m instead of 0.0005 m"``, ``"warning
        instead of error"``, ``"disabled"``), listed for reviewers in the table, JSON and JUnit.
    violation : str or None
        Why the CI job's policy refuses the spec's relaxation (``check --policy``): the gate
        was evaluated without it and fails the design.
    """

    id: str
    title: str
    value: float | None
    limit: float | None
    unit: str
    passed: bool
    margin: float | None
    severity: Severity
    sense: Sense
    text: str | Callable[[], str] = field(repr=False, compare=False)
    reason: str | None = None
    not_run: str | None = None
    difference: float | None = None
    missing: str | None = None
    because: str | None = None
    relaxation: str | None = None
    violation: str | None = None

    @property
    def explanation(self) -> str:
        """One sentence saying what the numbers mean for the design."""
        text = self.text
        if callable(text):
            text = text()
            object.__setattr__(self, "text", text)
        return text

    @property
    def ran(self) -> bool:
        """Whether the gate was evaluated."""
        return self.not_run is None

    @property
    def status(self) -> GateStatus:
        """``pass``, ``fail`` (an error gate fails), ``warn`` (a warning gate fails) or ``not-run``.

        The word the CLI's table prints (``FAIL``, ``warn``), the JUnit kind
        (failure, skipped) and the API agree.
        """
        if self.not_run is not None:
            return "not-run"
        if self.passed:
            return "pass"
        return "fail" if self.severity == "error" else "warn"

    @property
    def blocking(self) -> bool:
        """True when this gate fails the design (error severity, evaluated, not passed; or a
        relaxation the policy refuses)."""
        return self.violation is not None or (self.severity == "error" and self.ran and not self.passed)

    @property
    def root_cause(self) -> bool:
        """True when this gate fails the design and no other gate's failure is why."""
        return self.blocking and self.because is None

    @property
    def score(self) -> float:
        """The margin as one float for ranking variants (a study), never for display.

        The relative margin, or the difference where a relative one means
        nothing; NaN without a value (a study maps it to -inf or +inf by the verdict).
        """
        if self.value is None or self.limit is None:
            return math.nan
        return margin(self.value, self.limit, self.sense)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (docs/json.md): no non-finite number, null where a quantity does not exist."""
        return {
            "id": self.id,
            "title": self.title,
            "status": self.status,
            "passed": self.passed,
            "severity": self.severity,
            "value": self.value,
            "limit": self.limit,
            "unit": self.unit,
            "sense": self.sense,
            "margin": self.margin,
            "difference": self.difference,
            "missing": self.missing,
            "because": self.because,
            "explanation": self.explanation,
            "reason": self.reason,
            "not_run_reason": self.not_run,
            "relaxation": self.relaxation,
            "policy_violation": self.violation,
        }


_REGISTRY: dict[str, GateDef] = {}
#: whether :data:`_REGISTRY` has been put in report order (once every module is imported)
_ORDERED = False

#: the settings of a gate the spec does not mention (frozen: one object serves every gate)
_DEFAULT_CONFIG = GateConfig()


def gate(
    id: str, *, title: str, unit: str, sense: Sense, severity: Severity = "error"
) -> Callable[[GateFn], GateFn]:
    """Register a gate function (decorator)."""

    def deco(fn: GateFn) -> GateFn:
        global _ORDERED
        if id in _REGISTRY and _REGISTRY[id].fn is not fn:
            raise RuntimeError(f"gate id {id!r} registered twice")
        _REGISTRY[id] = GateDef(id, title, unit, sense, severity, fn)
        _ORDERED = False
        return fn

    return deco


def definitions() -> dict[str, GateDef]:
    """All gate definitions, in report order."""
    return dict(_registry())


def _registry() -> dict[str, GateDef]:
    """The registry itself, every gate module imported, in report order (not to be changed by the caller).

    Report order is :data:`GATE_MODULES`' order, then definition order within a
    module, whatever order the modules were first imported in (a test or a
    caller may import one topic module before the registry is asked for).
    """
    global _ORDERED
    for module in GATE_MODULES:
        if module not in sys.modules:  # an import statement's own first test, without its machinery
            importlib.import_module(module)
    if not _ORDERED:
        rank = {m: i for i, m in enumerate(GATE_MODULES)}
        items = sorted(_REGISTRY.items(), key=lambda kv: rank.get(kv[1].fn.__module__, len(rank)))
        _REGISTRY.clear()
        _REGISTRY.update(items)  # sorted() is stable: definition order within a module is kept
        _ORDERED = True
    return _REGISTRY


def gate_ids() -> list[str]:
    """Known gate ids (for spec validation and did-you-mean)."""
    return list(definitions())


def margin(value: float, limit: float, sense: Sense) -> float:
    """Relative margin of ``value`` against ``limit`` (positive = passing); the difference against 0."""
    d = value - limit if sense == "min" else limit - value
    scale = abs(limit) if limit != 0 else 1.0
    return d / scale


def relative_margin(value: float, limit: float, sense: Sense) -> float | None:
    """Relative margin, or None where it means nothing (a limit of 0, a value of the other sign)."""
    if limit == 0 or value * limit < 0:
        return None
    return margin(value, limit, sense)


def apply(defn: GateDef, measure: Measure, config: GateConfig | None) -> Gate:
    """Apply the spec's settings to a measured gate."""
    cfg = config or _DEFAULT_CONFIG
    limit = measure.limit if cfg.limit is None else cfg.limit
    if not math.isfinite(limit):
        raise ValueError(f"gate {defn.id}: expected a finite limit, instead received {limit!r}")
    v = measure.value
    value: float | None = None
    missing: str | None = None
    if v is None or math.isnan(v):
        passed = False
        missing = "does not exist"
    else:
        passed = v >= limit if defn.sense == "min" else v <= limit
        if math.isfinite(v):
            value = float(v)
        else:
            missing = "unbounded"
    return Gate(
        id=defn.id,
        title=defn.title,
        value=value,
        limit=float(limit),
        unit=defn.unit,
        passed=bool(passed),
        margin=None if value is None else relative_margin(value, limit, defn.sense),
        severity=cfg.severity or defn.severity,
        sense=defn.sense,
        text=measure.explanation,
        reason=cfg.reason,
        difference=None if value is None else (value - limit if defn.sense == "min" else limit - value),
        missing=missing,
        because=measure.because,
        relaxation=relaxation(cfg, defn),
    )


def relaxation(config: GateConfig | None, defn: GateDef) -> str | None:
    """What the spec's settings relax, in words (None: nothing), as listed for reviewers."""
    if config is None:
        return None
    words = []
    if not config.enabled:
        words.append("disabled")
    if config.severity == "warning" and defn.severity == "error":
        words.append("warning instead of error")
    if config.limit is not None:
        words.append(f"limit {config.limit:.6g} {defn.unit} set by the spec")
    return "; ".join(words) or None


def not_run(defn: GateDef, reason: str, config: GateConfig | None) -> Gate:
    """The row of a gate that was not evaluated (it neither passes nor blocks)."""
    cfg = config or _DEFAULT_CONFIG
    return Gate(
        id=defn.id,
        title=defn.title,
        value=None,
        limit=cfg.limit,
        unit=defn.unit,
        passed=False,
        margin=None,
        severity=cfg.severity or defn.severity,
        sense=defn.sense,
        text=f"not run: {reason}.",
        reason=cfg.reason,
        not_run=reason,
        relaxation=relaxation(config, defn),
    )


def relaxed(config: GateConfig | None, defn: GateDef) -> bool:
    """Whether the spec relaxes a gate (a reason, a limit, or a lower severity)."""
    if config is None:
        return False
    return (
        config.reason is not None
        or config.limit is not None
        or (config.severity is not None and config.severity != defn.severity)
    )


def violation_text(policy: Any, refused: tuple[str, ...]) -> str | None:
    """The sentence of a gate whose relaxations the policy refuses (None when none are)."""
    if not refused or policy is None:
        return None
    return (
        f"the spec's relaxation ({'; '.join(refused)}) is not allowed by the policy {policy.file}: "
        "the gate was evaluated without it, and the design fails on it"
    )


def evaluate(
    design: Design,
    results: Any,
    *,
    only: set[str] | None = None,
    explain: bool = True,
    policy: Any = None,
    refused: dict[str, tuple[str, ...]] | None = None,
) -> list[Gate]:
    """Evaluate every enabled gate of ``design``.

    Parameters
    ----------
    design : Design
    results : Results
        Lazy results of ``design`` (analyses are computed as gates need them).
    only : set of str, optional
        Evaluate only these gate ids.
    explain : bool
        Write every gate's explanation now (``check``: what a sentence needs is
        computed, and any error raised, here). False leaves a deferred
        sentence (:class:`Measure`) to its first reading: a design study keeps
        values and verdicts only, which do not depend on it.
    policy : ambdesign.gates.policy.Policy, optional
        A CI job's policy, ``design`` already enforced by :func:`ambdesign.gates.policy.enforce`:
    refused : dict, optional
        the relaxations it undid, by gate id; each such gate fails the design (``violation``).

    Returns
    -------
    list of Gate
        Every known gate (of ``only``), in report order; a gate disabled in the
        spec, or one that cannot be evaluated (its function returns
        :class:`NotRun` or None), is a ``not-run`` row with the reason.
    """
    import dataclasses

    refused = refused or {}

    out: list[Gate] = []
    configs = design.gates
    for gid, defn in _registry().items():
        if only is not None and gid not in only:
            continue
        cfg = configs.get(gid)
        if cfg is not None and not cfg.enabled:
            gate = not_run(defn, f"disabled in the spec (gates.{gid}.enabled: false)", cfg)
        else:
            measure = defn.fn(design, results)
            if measure is None or isinstance(measure, NotRun):
                gate = not_run(defn, NOT_APPLICABLE if measure is None else measure.reason, cfg)
            else:
                gate = apply(defn, measure, cfg)
        if refused.get(gid):
            gate = dataclasses.replace(
                gate,
                relaxation="; ".join(refused[gid]),
                violation=violation_text(policy, refused[gid]),
            )
        if not gate.ran:
            out.append(gate)
            continue
        if explain:
            gate.explanation  # noqa: B018 (written now: see ``explain``)
        out.append(gate)
    return out
