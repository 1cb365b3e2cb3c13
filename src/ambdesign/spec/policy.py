"""The CI gate policy file (``ambdesign check --policy POLICY.yaml``): YAML -> :class:`Policy`.

The file belongs to the CI job, not to the pull request: it pins gate limits and lists the
relaxations a spec may make (docs/gates.md, "Gate policy for CI"). It is read like a spec:
the same bounded YAML loader, every problem located::

    allow: []                 # relaxations allowed on a gate the policy does not name
    gates:
      critical-speed-separation: {allow: [warning]}
      runup-amplitude: {limit: 0.2 mm}     # judged against 0.2 mm whatever the spec says
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ambdesign.errors import Problem, SpecError
from ambdesign.gates.policy import GateRule, Policy, Relaxation
from ambdesign.limits import MAX_GATE_ENTRIES


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class GateRuleSpec(_Section):
    """The policy for one gate."""

    limit: float | str | None = Field(
        None, description="The limit the gate is judged against, in its unit (the spec may only tighten it)."
    )
    allow: list[Relaxation] = Field(
        default_factory=list, max_length=3,
        description="Relaxations a spec may make: limit, warning, disabled.",
    )

    @field_validator("limit", mode="before")
    @classmethod
    def _no_bool(cls, v: object) -> object:
        if isinstance(v, bool):
            raise ValueError(f"expected a number or a string with units, instead received {v!r}")
        return v


class PolicySpec(_Section):
    """A gate policy file."""

    allow: list[Relaxation] = Field(
        default_factory=list, max_length=3,
        description="Relaxations allowed on a gate the policy does not name (default none).",
    )
    gates: dict[str, GateRuleSpec] = Field(default_factory=dict, max_length=MAX_GATE_ENTRIES)


def load_policy(path: str | Path) -> Policy:
    """Read and validate a policy file (a :class:`~ambdesign.errors.SpecError`, exit 2, on any problem)."""
    from ambdesign.gates import definitions
    from ambdesign.spec import _problems
    from ambdesign.spec.yamlload import load_yaml_file
    from ambdesign.units import KINDS, UnitError, to_si

    located = load_yaml_file(Path(path), display=str(path), allow_outside=True, what="policy file")
    try:
        model = PolicySpec.model_validate(located.data)
    except ValidationError as exc:
        raise SpecError(_problems(exc, located, model=PolicySpec)) from None
    defs = definitions()
    problems: list[Problem] = []
    rules: dict[str, GateRule] = {}
    for gid, rule in model.gates.items():
        if gid not in defs:
            problems.append(Problem(located.file, *located.where(("gates", gid), key=True), f"gates.{gid}",
                                    "expected a known gate id (docs/gates.md), instead received this one"))
            continue
        limit = None
        if rule.limit is not None:
            unit = defs[gid].unit
            kind = next((k.name for k in KINDS.values() if k.si == unit), None)
            try:
                limit = to_si(rule.limit, kind) if kind else float(rule.limit)
            except (UnitError, ValueError) as exc:
                problems.append(Problem(located.file, *located.where(("gates", gid, "limit")),
                                        f"gates.{gid}.limit", str(exc)))
                continue
        rules[gid] = GateRule(limit=limit, allow=frozenset(rule.allow))
    if problems:
        raise SpecError(problems)
    return Policy(file=located.file, rules=rules, allow=frozenset(model.allow))
