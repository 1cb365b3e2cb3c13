"""What a design run hands back: the chosen spec written and checked, the result as data, the table.

The chosen candidate's spec is written in place (:mod:`ambdesign.design.specedit`)
and checked with ``check`` before it is reported (:func:`verify`): its gate
values in the table and the JSON are those of ``check`` on the written text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ambdesign.design.evaluate import Evaluated
from ambdesign.design.optimise import Archive, Choice, binding
from ambdesign.design.schema import Problem
from ambdesign.design.specedit import edited_spec
from ambdesign.errors import AmbDesignError


@dataclass(frozen=True)
class Verified:
    """``check`` on the chosen spec text: its gates and verdict."""

    gates: tuple[Any, ...]
    passed: bool
    constraints_pass: bool


def verify(problem: Problem, text: str) -> Verified:
    """Run ``check``'s evaluation on the written spec text (the spec's folder for its data files)."""
    from ambdesign.gates.verdict import run_check
    from ambdesign.spec import load_spec_text

    design = load_spec_text(
        text,
        file=f"{problem.spec_label} (designed)",
        base=problem.spec_path.resolve().parent,
        allow_data_outside=problem.study.allow_data_outside,
    )
    outcome = run_check(design, spec_label=problem.spec_label)
    by_id = {g.id: g for g in outcome.gates}
    # a gate check could not run does not block, in check's verdict as in the batched evaluation
    # (G = 0 there: it does not apply); one that ran must pass and clear its extra margin
    ok = all(
        g in by_id and (not by_id[g].ran or (by_id[g].passed and _clears(by_id[g], problem)))
        for g in problem.constraint_gates
    )
    return Verified(tuple(outcome.gates), outcome.passed, ok)


def _clears(gate: Any, problem: Problem) -> bool:
    """The gate clears its limit by the problem's extra margin (absolute and percentage)."""
    if gate.id not in problem.extra_margins and gate.id not in problem.relative_margins:
        return True
    if gate.value is None or gate.limit is None:  # a quantity that does not exist clears no margin
        return False
    extra = problem.extra_margin(gate.id, gate.limit)
    return bool(gate.value >= gate.limit + extra if gate.sense == "min" else gate.value <= gate.limit - extra)


@dataclass(frozen=True)
class DesignResult:
    """The outcome of ``ambdesign design``.

    Attributes
    ----------
    problem : Problem
    archive : Archive
        Every candidate evaluated (and its generation).
    choice : Choice
        The best (or closest) candidate and the front, as archive indices.
    feasible : bool
        A candidate met every constraint and ``check`` on its written spec agrees.
    spec_text : str
        The chosen candidate's spec (``--out``).
    verified : Verified
        ``check`` on ``spec_text``.
    yields : dict
        archive index -> ``(passed, sampled)`` tolerance samples of each candidate whose yield
        was evaluated (``constraints.yield``; :mod:`ambdesign.design.yields`).
    yield_unmet : bool
        ``when: front``: candidates met every other constraint, none whose yield was evaluated
        reached the minimum (``best`` is then the one of highest yield).
    """

    problem: Problem
    archive: Archive
    choice: Choice
    feasible: bool
    spec_text: str
    verified: Verified
    yields: dict[int, tuple[int, int]] = field(default_factory=dict)
    yield_unmet: bool = False

    def yield_of(self, i: int) -> dict[str, Any] | None:
        """Candidate ``i``'s tolerance yield as JSON-ready data (None when it was not evaluated)."""
        yc = self.problem.yield_constraint
        if yc is None or i not in self.yields:
            return None
        from ambdesign.design.yields import meets
        from ambdesign.study.aggregate import proportion

        passed, count = self.yields[i]
        y = proportion(passed, count, confidence=yc.study.confidence)
        return {**y.to_dict(), "confidence": yc.study.confidence, "met": meets(self.problem, (passed, count))}

    @property
    def evaluated(self) -> Evaluated:
        """Every candidate."""
        return self.archive.all()

    def candidate(self, i: int) -> dict[str, Any]:
        """One candidate as JSON-ready data (SI)."""
        ev = self.evaluated
        p = self.problem
        return {
            "index": i,
            "generation": self.archive.generation[i],
            "values": {v.path: _num(ev.values[i, j]) for j, v in enumerate(p.variables)},
            "objectives": {o.label: _num(ev.objectives[i, k]) for k, o in enumerate(p.objectives)},
            "feasible": bool(ev.feasible[i]),
            "binding": binding(p, ev, i),
            "constraints": {name: _num(ev.constraints[i, k]) for k, name in enumerate(constraint_names(p))},
            "yield": self.yield_of(i),
        }

    def to_dict(self) -> dict[str, Any]:
        """The documented JSON document (docs/json.md)."""
        from ambdesign import __version__

        p = self.problem
        ev = self.evaluated
        best = self.candidate(self.choice.best)
        best["gates"] = [
            {
                "id": g.id,
                "status": g.status,
                "value": _num(g.value),
                "limit": _num(g.limit),
                "margin": _num(g.margin),
                "unit": g.unit,
                "severity": g.severity,
            }
            for g in self.verified.gates
        ]
        best["check_passed"] = self.verified.passed
        names = constraint_names(p)
        return {
            "ambdesign": __version__,
            "problem": p.file,
            "spec": p.spec_label,
            "algorithm": {"name": p.algorithm, "population": p.population, "generations": p.generations},
            "seed": p.seed,
            "feasible": self.feasible,
            "evaluations": len(ev.errors),
            "invalid": sum(1 for e in ev.errors if e),
            "variables": [v.to_dict() for v in p.variables],
            "objectives": [{"label": o.label, "sense": o.sense, "unit": o.unit} for o in p.objectives],
            "constraints": names,
            "best": best,
            "front": [self.candidate(i) for i in self.choice.front] if len(p.objectives) > 1 else [],
            "unpassed": [names[j] for j in self.choice.unpassed] + (["yield"] if self.yield_unmet else []),
            "yield": None
            if p.yield_constraint is None
            else {**p.yield_constraint.to_dict(), "evaluated": len(self.yields), "unmet": self.yield_unmet},
            "convergence": self.convergence(),
        }

    def convergence(self) -> list[dict[str, Any]]:
        """Per generation: evaluations so far, feasible count, best objectives, least violation."""
        ev = self.evaluated
        gen = np.asarray(self.archive.generation)
        sign = np.array([1.0 if o.sense == "min" else -1.0 for o in self.problem.objectives])
        out = []
        for g in range(1, int(gen.max()) + 1):
            upto = gen <= g
            ok = upto & ev.feasible
            best = None
            if ok.any():
                f = ev.objectives[ok] * sign
                f = np.where(np.isfinite(f), f, np.inf)
                best = [_num(x) for x in (f.min(axis=0) * sign)]
            out.append(
                {
                    "generation": g,
                    "evaluations": int(upto.sum()),
                    "feasible": int((ev.feasible & (gen == g)).sum()),
                    "best": best,
                    "least_violation": _num(float(ev.violation[upto].min())),
                }
            )
        return out


def constraint_names(problem: Problem) -> list[str]:
    """Constraint columns: the gates, then ``target:<quantity>``, then ``yield`` (``when: search``)."""
    from ambdesign.design.optimise import searched_yield

    return [
        *problem.constraint_gates,
        *(f"target:{t.quantity}" for t in problem.targets),
        *(["yield"] if searched_yield(problem) else []),
    ]


def _num(x: float | None) -> float | None:
    """A finite float, or None (JSON null) for a value that does not exist."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def table_bytes(result: DesignResult, suffix: str) -> bytes:
    """Every candidate as CSV (``.csv``) or Parquet (``.parquet``, pyarrow)."""
    ev = result.evaluated
    p = result.problem
    cols: dict[str, list[Any]] = {
        "candidate": list(range(len(ev.errors))),
        "generation": list(result.archive.generation),
    }
    for j, v in enumerate(p.variables):
        cols[v.path] = [float(x) for x in ev.values[:, j]]
    for k, o in enumerate(p.objectives):
        cols[f"objective:{o.label}"] = [_num(x) for x in ev.objectives[:, k]]
    for k, name in enumerate(constraint_names(p)):
        cols[f"G:{name}"] = [_num(x) for x in ev.constraints[:, k]]
    if p.yield_constraint is not None:
        cols["yield"] = [
            result.yields[i][0] / result.yields[i][1] if i in result.yields else None
            for i in range(len(ev.errors))
        ]
    cols["feasible"] = [bool(x) for x in ev.feasible]
    cols["error"] = list(ev.errors)
    if suffix == ".csv":
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(list(cols))
        for row in zip(*cols.values(), strict=True):
            w.writerow(["" if x is None else repr(x) if isinstance(x, float) else x for x in row])
        return buf.getvalue().encode("utf-8")
    if suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise AmbDesignError(
                "--table: expected pyarrow for .parquet (pip install 'ambdesign[study]'), "
                "instead received an ImportError (or write .csv)"
            ) from None
        import io

        sink = io.BytesIO()
        pq.write_table(pa.table(cols), sink)
        return sink.getvalue()
    raise AmbDesignError(
        f"--table: expected a .csv or .parquet file, instead received {suffix or 'no suffix'!r}"
    )


def run_design(problem: Problem, backend: Any, *, progress: Any = None) -> DesignResult:
    """Optimise, choose, write the chosen spec and verify it with ``check``.

    When ``check`` on the written spec disagrees with the batched evaluation about a
    constraint, the next candidates (by the same ranking) are tried, up to five; a
    design is reported feasible only when ``check`` agrees (a false PASS is the worst bug).
    With ``constraints.yield`` on the front (``when: front``, the default), the chosen design
    is the best whose tolerance yield reaches the minimum: several objectives sample every
    front member and choose among those that reach it (nearest the ideal point); one
    objective samples the feasible candidates best first, at most ``candidates`` of them,
    until one reaches it.
    """
    from ambdesign.design.optimise import choose, optimise

    archive = optimise(problem, backend, progress=progress)
    ev = archive.all()
    choice = choose(problem, ev)
    yc = problem.yield_constraint
    yields = {i: (int(a), int(b)) for i, (a, b) in enumerate(ev.yield_counts) if not np.isnan(a)}
    how = f"found by `ambdesign design {problem.file}` ({problem.algorithm}, seed {problem.seed}"
    order = [choice.best]
    sign = np.array([1.0 if o.sense == "min" else -1.0 for o in problem.objectives])
    f = np.where(np.isfinite(ev.objectives), ev.objectives * sign, np.inf)
    if choice.feasible:
        rest = [int(i) for i in np.flatnonzero(ev.feasible)[np.argsort(f[ev.feasible, 0], kind="stable")]]
        order += [i for i in rest if i != choice.best]
    on_front = yc is not None and yc.when == "front" and choice.feasible
    walk = on_front and len(problem.objectives) == 1
    if on_front and not walk:
        from ambdesign.design.yields import meets, sample_counts

        for i in choice.front:  # one member at a time: its chunks run together
            yields[i] = sample_counts(problem, ev.values[i : i + 1], backend)[0]
        order = [i for i in _by_ideal(f, list(choice.front)) if meets(problem, yields[i])]
    mismatches, sampled, seen = 0, 0, set()
    for i in order:
        if walk:
            key = ev.values[i].tobytes()
            if key in seen:
                continue
            if yc is not None and sampled >= yc.candidates:
                break
            seen.add(key)
        note = f"{how}, generation {archive.generation[i]} of {problem.generations})"
        text = edited_spec(problem, ev.values[i], note)
        verified = verify(problem, text)
        if choice.feasible and not verified.constraints_pass:
            mismatches += 1
            if mismatches >= 5:
                break
            continue
        if walk:
            from ambdesign.design.yields import meets, sample_counts

            yields[i] = sample_counts(problem, ev.values[i : i + 1], backend)[0]
            sampled += 1
            if not meets(problem, yields[i]):
                continue
        front = choice.front if i == choice.best else tuple(sorted({*choice.front, i}))
        chosen = Choice(choice.feasible, i, front, choice.unpassed)
        return DesignResult(problem, archive, chosen, choice.feasible, text, verified, yields)
    if on_front and yields:
        # none reached the minimum: the one of highest yield (best ranked among equals) is reported
        ranked = [i for i in [*choice.front, *order] if i in yields] or list(yields)
        first = max(ranked, key=lambda i: yields[i][0] / yields[i][1])
        front = choice.front if len(problem.objectives) > 1 else ()
        unmet = True
    else:
        first, front, unmet = order[0], (), False
    text = edited_spec(problem, ev.values[first], f"{how}, generation {archive.generation[first]})")
    return DesignResult(
        problem,
        archive,
        Choice(False, first, front, choice.unpassed),
        False,
        text,
        verify(problem, text),
        yields,
        unmet,
    )


def _by_ideal(f: np.ndarray, members: list[int]) -> list[int]:
    """Front members nearest the ideal point first, each objective scaled to [0, 1] over them."""
    ff = f[members]
    span = ff.max(axis=0) - ff.min(axis=0)
    scaled = (ff - ff.min(axis=0)) / np.where(span > 0, span, 1.0)
    dist = np.sqrt(np.sum(scaled**2, axis=1))
    return [members[k] for k in np.argsort(dist, kind="stable")]
