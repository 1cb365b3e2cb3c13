"""The gate policy of a CI job: which relaxations a spec may make, and limits it cannot move.

In CI the gate limits are the reviewers' contract, yet a spec carries its own gate settings
(``gates:``) and arrives in the pull request under review. A policy file owned by the CI job
(``ambdesign check --policy POLICY.yaml``, loaded by :mod:`ambdesign.spec.policy`) pins
limits and lists the relaxations allowed, per gate and by default; a spec's relaxation the
policy does not allow is undone for the evaluation and fails the design, naming the gate
(:func:`enforce`, then :func:`ambdesign.gates.evaluate` with what it undid).

The three relaxations a spec can make: ``limit`` (a limit of its own; with a pinned limit,
one looser than it), ``warning`` (an error gate lowered to a warning) and ``disabled``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

from ambdesign.gates import definitions
from ambdesign.model import Design, GateConfig

Relaxation = Literal["limit", "warning", "disabled"]
RELAXATIONS: tuple[Relaxation, ...] = ("limit", "warning", "disabled")


@dataclass(frozen=True)
class GateRule:
    """The policy for one gate.

    Attributes
    ----------
    limit : float or None
        The limit the gate is judged against [gate unit, SI] instead of its default; a spec
        may tighten it, and loosen it only when ``limit`` is allowed.
    allow : frozenset of str
        The relaxations a spec may make to this gate.
    """

    limit: float | None = None
    allow: frozenset[Relaxation] = frozenset()


@dataclass(frozen=True)
class Policy:
    """A CI job's gate policy.

    Attributes
    ----------
    file : str
        The policy file as named on the command line (in messages).
    rules : mapping of str to GateRule
        Rules by gate id.
    allow : frozenset of str
        The relaxations allowed on a gate without a rule (default none).
    """

    file: str
    rules: Mapping[str, GateRule] = field(default_factory=dict)
    allow: frozenset[Relaxation] = frozenset()

    def rule(self, gate_id: str) -> GateRule:
        """The rule of a gate (the default rule when the policy names none)."""
        return self.rules.get(gate_id) or GateRule(allow=self.allow)


def enforce(design: Design, policy: Policy) -> tuple[Design, dict[str, tuple[str, ...]]]:
    """The design with its gate settings as the policy allows them, and what was undone, by gate.

    Decided before any analysis runs (a run-up's limit shapes its search), from the spec's
    settings alone:

    - ``disabled`` not allowed: the gate runs;
    - ``warning`` not allowed: an error gate stays an error;
    - a pinned ``limit``: replaces the gate's default; a spec limit looser than it is undone
      unless ``limit`` is allowed (a tighter one stands);
    - no pinned limit: a spec limit is undone unless ``limit`` is allowed (without a pinned
      value a tighter limit cannot be told from a looser one: pin it in the policy).
    """
    gates = dict(design.gates)
    refused: dict[str, tuple[str, ...]] = {}
    for gid, defn in definitions().items():
        rule = policy.rule(gid)
        cfg = gates.get(gid) or GateConfig()
        undone: list[str] = []
        if not cfg.enabled and "disabled" not in rule.allow:
            undone.append("disabled")
            cfg = dataclasses.replace(cfg, enabled=True)
        if cfg.severity == "warning" and defn.severity == "error" and "warning" not in rule.allow:
            undone.append("warning instead of error")
            cfg = dataclasses.replace(cfg, severity=None)
        if rule.limit is not None:
            looser = cfg.limit is not None and (
                cfg.limit < rule.limit if defn.sense == "min" else cfg.limit > rule.limit
            )
            if looser and "limit" not in rule.allow:
                undone.append(f"limit {cfg.limit:.6g} {defn.unit}, looser than the pinned {rule.limit:.6g}")
            if cfg.limit is None or (looser and "limit" not in rule.allow):
                cfg = dataclasses.replace(cfg, limit=rule.limit)
        elif cfg.limit is not None and "limit" not in rule.allow:
            undone.append(f"limit {cfg.limit:.6g} {defn.unit} set by the spec")
            cfg = dataclasses.replace(cfg, limit=None)
        if cfg != (gates.get(gid) or GateConfig()):
            gates[gid] = cfg
        if undone:
            refused[gid] = tuple(undone)
    return dataclasses.replace(design, gates=gates), refused
