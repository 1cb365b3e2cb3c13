"""``check --suggest``: one-value changes that make every error gate pass, each verified by ``check``.

For a failing spec, the spec values the failing error gates depend on
(:data:`DEPENDS`, those the spec has) are searched one at a time, each over
a log-spaced grid from a quarter to four times its value, evaluated as one
chunk of study variants (:func:`ambdesign.design.evaluate.evaluate`, the
design synthesis's path), then refined by two rounds of bisection towards
the spec's value. Of each value's passing settings the one nearest the
spec's value is taken (rounded to three significant digits away from the
spec's value when that still passes); every such change is then written into the spec text
and checked with ``check`` itself, and only a change on which ``check``
passes is offered. At most three are returned, the smallest relative change
first. The search is bounded: :data:`GRID` + 2 x :data:`REFINE` candidates per
value, one chunk each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: failing gate -> spec values it depends on (``B`` stands for each passive bearing's name)
DEPENDS: dict[str, tuple[str, ...]] = {
    "static-stability": (
        "passive_bearings[B].stated.radial_stiffness",
        "passive_bearings[B].stated.tilt_stiffness",
        "rotor.cg_to_pivot",
    ),
    "radial-resonance-free": (
        "passive_bearings[B].stated.radial_stiffness",
        "active_bearing.radial_stiffness",
        "rotor.mass",
        "rotor.rated_speed",
    ),
    "radial-unbalance": (
        "passive_bearings[B].stated.radial_stiffness",
        "rotor.unbalance.eccentricity",
        "rotor.vibration_limit",
    ),
    "tilt-stability": ("passive_bearings[B].stated.tilt_stiffness", "rotor.cg_to_pivot", "rotor.mass"),
    "tilt-crossing-free": ("passive_bearings[B].stated.tilt_stiffness", "rotor.inertia_polar"),
    "unbalance-amplitude": (
        "passive_bearings[B].stated.radial_stiffness",
        "rotor.damping_ratio",
        "rotor.unbalance.eccentricity",
    ),
    "runup-amplitude": ("runup.acceleration", "rotor.damping_ratio", "rotor.unbalance.eccentricity"),
    "actuator-direction": ("active_bearing.nominal_gap", "active_bearing.remanence"),
    "current-headroom": ("active_bearing.current_limit", "active_bearing.turns"),
    "closed-loop-stable": ("controller.bandwidth",),
    "gain-margin": ("controller.bandwidth",),
    "phase-margin": ("controller.bandwidth",),
    "delay-margin": ("controller.bandwidth", "controller.sample_rate"),
    "peak-sensitivity": ("controller.bandwidth",),
    "recovery-error": ("controller.recovery_error",),
    "robust-stability": ("controller.bandwidth",),
}

#: grid points per searched value, and points per bisection round
GRID, REFINE = 24, 8
#: the searched range, as factors of the spec's value
LOW, HIGH = 0.25, 4.0
#: most suggestions returned
MOST = 3


@dataclass(frozen=True)
class Suggestion:
    """A verified one-value change.

    Attributes
    ----------
    path : str
        The spec value changed.
    old, new : float
        Its value before and after [SI].
    relative : float
        ``new / old - 1``.
    line : int
        The changed line of the spec (1-based).
    text : str
        That line as it reads with the change (to paste).
    """

    path: str
    old: float
    new: float
    relative: float
    line: int
    text: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "path": self.path,
            "old": self.old,
            "new": self.new,
            "relative": self.relative,
            "line": self.line,
            "text": self.text,
        }


def candidates(failing: list[str], data: Any) -> list[str]:
    """The spec values the failing gates depend on that the spec has (numeric), in order, once each."""
    from ambdesign.study.schema import field_kind, resolve_path

    names = [b.get("name") for b in data.get("passive_bearings") or [] if isinstance(b, dict)]
    out: list[str] = []
    for g in failing:
        for path in DEPENDS.get(g, ()):
            for p in [path.replace("[B]", f"[{n}]") for n in names] if "[B]" in path else [path]:
                try:
                    loc = resolve_path(p, data)
                except ValueError:
                    continue
                if p not in out and field_kind(loc) is not None:
                    out.append(p)
    return out


def suggest(
    spec_path: Any, *, label: str, spec_text: str, failing: list[str], allow_data_outside: bool = False
) -> list[Suggestion]:
    """Up to :data:`MOST` verified one-value changes making every error gate pass (module docstring)."""
    from ambdesign.design.evaluate import Backend, evaluate
    from ambdesign.design.outputs import verify
    from ambdesign.design.specedit import edited_spec

    backend = Backend()
    found: list[tuple[float, Suggestion]] = []
    base = _problem(spec_path, label, spec_text, "rotor.mass", allow_data_outside)
    data = base.study.spec_data.data
    for path in candidates(failing, data):
        problem = _problem(spec_path, label, spec_text, path, allow_data_outside)
        v = problem.variables[0]
        if not v.nominal > 0:
            continue
        grid = v.nominal * np.geomspace(LOW, HIGH, GRID)
        ok = evaluate(problem, grid[:, None], backend).feasible
        if not ok.any():
            continue
        dist = np.abs(np.log(grid / v.nominal))
        best = int(np.argmin(np.where(ok, dist, np.inf)))
        new = float(grid[best])
        # bisect between the nearest passing point and its (failing) neighbour towards the spec's value
        j = best - 1 if new > v.nominal else best + 1
        if 0 <= j < GRID:
            inner = float(grid[j])
            for _ in range(2):
                pts = np.geomspace(inner, new, REFINE + 2)[1:-1]
                ok_pts = evaluate(problem, pts[:, None], backend).feasible
                if ok_pts.any():
                    k = int(np.argmax(ok_pts))  # the first passing one from the spec's side
                    new, inner = float(pts[k]), (float(pts[k - 1]) if k > 0 else inner)
                else:
                    inner = float(pts[-1])
        how = "suggested by `ambdesign check --suggest`"
        # three significant digits, rounded away from the spec's value, when check still passes
        unit = _unit_factor(problem, v)
        in_unit = new / unit
        step = 10.0 ** (np.floor(np.log10(in_unit)) - 2)
        rounded = float((np.ceil if new > v.nominal else np.floor)(in_unit / step) * step) * unit
        text = edited_spec(problem, np.array([rounded]), how)
        if rounded > 0 and verify(problem, text).passed:
            new = rounded
        else:
            text = edited_spec(problem, np.array([new]), how)
            if not verify(problem, text).passed:
                continue
        line, shown = _changed_line(spec_text, text)
        found.append(
            (
                abs(np.log(new / v.nominal)),
                Suggestion(path, v.nominal, new, new / v.nominal - 1.0, line, shown),
            )
        )
    found.sort(key=lambda x: x[0])
    return [s for _, s in found[:MOST]]


def _unit_factor(problem: Any, v: Any) -> float:
    """SI value of one of the unit the spec writes the value in (1 for a bare number)."""
    from ambdesign.units import to_si

    node: Any = problem.study.spec_data.data
    for part in v.loc:
        node = node[part]
    parts = node.strip().split(None, 1) if isinstance(node, str) else []
    if len(parts) != 2:
        return 1.0
    try:
        return to_si(f"1 {parts[1]}", v.kind)
    except ValueError:
        return 1.0


def _changed_line(old: str, new: str) -> tuple[int, str]:
    for i, (a, b) in enumerate(zip(old.splitlines(), new.splitlines(), strict=False)):
        if a != b:
            return i + 1, b
    return 0, ""


def _problem(spec_path: Any, label: str, spec_text: str, path: str, allow_data_outside: bool) -> Any:
    """A one-variable problem on the spec: its error gates (time-domain ones excluded) as constraints."""
    from pathlib import Path

    from ambdesign.design.schema import Problem, Variable
    from ambdesign.gates import definitions
    from ambdesign.spec.yamlload import load_yaml_text
    from ambdesign.study.schema import TIME_DOMAIN_GATE_MODULES, Parameter, Study, field_kind, resolve_path
    from ambdesign.units import to_si

    located = load_yaml_text(spec_text, label)
    loc = resolve_path(path, located.data)
    kind = field_kind(loc) or "dimensionless"
    node: Any = located.data
    for part in loc:
        node = node[part]
    nominal = to_si(node, kind)
    from ambdesign.spec import load_spec_text

    design = load_spec_text(
        spec_text, file=label, base=Path(spec_path).resolve().parent, allow_data_outside=allow_data_outside
    )
    defs = definitions()
    gates = tuple(
        g
        for g in defs
        if not (g in design.gates and not design.gates[g].enabled)
        and ((design.gates[g].severity if g in design.gates else None) or defs[g].severity) == "error"
        and defs[g].fn.__module__ not in TIME_DOMAIN_GATE_MODULES
    )
    variable = Variable(path, loc, kind, nominal, nominal * LOW, nominal * HIGH, "log")
    study = Study(
        file=label,
        spec_path=Path(spec_path),
        spec_label=label,
        spec_data=located,
        mode="montecarlo",
        samples=GRID,
        seed=0,
        sampler="random",
        parameters=(Parameter(path, loc, kind, nominal, "uniform", (variable.low, variable.high)),),
        gates=gates,
        severity=tuple("error" for _ in gates),
        confidence=0.95,
        chunk_size=GRID,
        allow_data_outside=allow_data_outside,
    )
    return Problem(
        file="check --suggest",
        spec_text=spec_text,
        variables=(variable,),
        searched=1,
        objectives=(),
        constraint_gates=gates,
        extra_margins={},
        targets=(),
        quantities=(),
        algorithm="ga",
        population=GRID,
        generations=1,
        seed=0,
        study=study,
    )
