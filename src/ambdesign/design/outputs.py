"""What a design run hands back: the chosen spec written in place, the result as data, the table.

``--out`` writes the original spec text with only the changed values
replaced, where they stand (block or flow style), each changed line's comment
saying the old value and how the new one was found; a problem override the
spec did not have is added as a line of its own. Numbers are written in the
unit the spec used when that reads back to the very same float, else in SI
with every digit (``repr``), so ``check`` on the written spec evaluates
exactly the design the optimiser evaluated. The chosen design is checked
that way before it is reported (:func:`verify`): its gate values in the
table and the JSON are those of ``check`` on the written text.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ambdesign.design.evaluate import Evaluated
from ambdesign.design.optimise import Archive, Choice, binding
from ambdesign.design.schema import Problem, Variable
from ambdesign.errors import AmbDesignError
from ambdesign.spec.yamlload import Loc


def format_value(v: Variable, value: float, original: Any) -> str:
    """``value`` [SI] as spec text, in the original's unit when that reads back exactly."""
    from ambdesign.units import to_si

    if v.kind == "integer":
        return str(int(value))
    kind = "dimensionless" if v.kind == "integer" else v.kind
    unit = ""
    if isinstance(original, str):
        parts = original.strip().split(None, 1)
        unit = parts[1] if len(parts) == 2 else ""
    if unit:
        try:
            factor = to_si(f"1 {unit}", kind)
        except ValueError:
            factor = 0.0
        if factor > 0:
            for digits in range(6, 18):
                text = f"{value / factor:.{digits}g} {unit}"
                if to_si(text, kind) == value:
                    return text
    si = "" if v.unit == "" else f" {v.unit}"
    for digits in range(6, 18):
        text = f"{value:.{digits}g}{si}"
        if to_si(text, kind) == value:
            return text
    return f"{value!r}{si}"


def _scalar_nodes(text: str) -> Any:
    import yaml

    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:  # the spec was read already: cannot happen for a valid one
        raise AmbDesignError(
            f"--out: expected the spec's YAML to parse again, instead received {exc}"
        ) from None


def _node_at(root: Any, loc: Loc) -> Any:
    import yaml

    node = root
    for part in loc:
        if isinstance(node, yaml.MappingNode) and isinstance(part, str):
            node = next((v for k, v in node.value if k.value == part), None)
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int):
            node = node.value[part] if part < len(node.value) else None
        else:
            return None
        if node is None:
            return None
    return node


def edited_spec(problem: Problem, values: np.ndarray, how: str) -> str:
    """The spec's text with the candidate's ``values`` (shape (v,), SI) and the overrides in place.

    Each changed line ends with ``# ambdesign design: <field> was <old>; <how>`` (its
    old comment, which described the old value, is replaced). A value equal to the
    spec's is left as it is.

    Raises
    ------
    AmbDesignError
        An override names a field the spec does not have inside a flow mapping, where no
        line can be added.
    """
    import yaml

    from ambdesign.spec.yamlload import load_yaml_text

    text = problem.spec_text
    root = _scalar_nodes(text)
    original = load_yaml_text(text, problem.spec_label).data
    edits: list[tuple[int, int, str, str]] = []  # (start, end, new text, note)
    inserts: list[tuple[int, str]] = []  # (line index, line text)

    def value_at(loc: Loc) -> Any:
        node: Any = original
        for part in loc:
            node = node[part]
        return node

    overridden = dict(problem.overrides)
    for path, written in overridden.items():
        from ambdesign.study.schema import resolve_path

        try:
            loc = resolve_path(path, problem.study.spec_data.data)
        except ValueError:
            loc = ()
        if loc and any(v.loc == loc for v in problem.variables):
            continue  # a variable: written below
        node = _node_at(root, loc) if loc else None
        if isinstance(node, yaml.ScalarNode):
            old = node.value
            if old != written:
                edits.append(
                    (
                        node.start_mark.index,
                        node.end_mark.index,
                        written,
                        f"{loc[-1]} was {old}; override in {problem.file}",
                    )
                )
            continue
        inserts.append(_insertion(root, text, path, written, problem))
    for j, v in enumerate(problem.variables):
        node = _node_at(root, v.loc)
        old = value_at(v.loc)
        if v.kind == "integer":
            same = float(old) == values[j]
        else:
            from ambdesign.units import to_si

            same = to_si(old, v.kind) == values[j]
        if same:
            continue
        if not isinstance(node, yaml.ScalarNode):
            raise AmbDesignError(
                f"--out: expected a value at {v.path} in {problem.spec_label}, instead received none"
            )
        new = format_value(v, float(values[j]), old)
        edits.append(
            (node.start_mark.index, node.end_mark.index, new, f"{v.loc[-1]} was {node.value}; {how}")
        )
    return _apply(text, edits, inserts)


def _insertion(root: Any, text: str, path: str, written: str, problem: Problem) -> tuple[int, str]:
    """Where to add an override the spec lacks: a line before its section's first key."""
    import yaml

    parts = path.split(".")
    parent = _node_at(root, tuple(parts[:-1])) if len(parts) > 1 else root
    if not isinstance(parent, yaml.MappingNode) or parent.flow_style or not parent.value:
        raise AmbDesignError(
            f"--out: expected the section of override {path!r} as a block mapping in {problem.spec_label}, "
            "instead received none (write the override in the spec itself)"
        )
    first = parent.value[0][0]
    indent = " " * first.start_mark.column
    return (
        first.start_mark.line,
        f"{indent}{parts[-1]}: {written}  # ambdesign design: added; override in {problem.file}",
    )


def _apply(text: str, edits: list[tuple[int, int, str, str]], inserts: list[tuple[int, str]]) -> str:
    lines = text.splitlines(keepends=True)
    starts = np.cumsum([0, *[len(x) for x in lines]])
    by_line: dict[int, list[tuple[int, int, str, str]]] = {}
    for e in edits:
        line = int(np.searchsorted(starts, e[0], side="right") - 1)
        by_line.setdefault(line, []).append(e)
    for line, es in by_line.items():
        body = lines[line]
        end = "\n" if body.endswith("\n") else ""
        body = body[: len(body) - len(end)]
        base = int(starts[line])
        last = max(e[1] for e in es) - base
        head = body
        for s, t, new, _ in sorted(es, reverse=True):
            head = head[: s - base] + new + head[t - base :]
            last += len(new) - (t - s) if s - base < last else 0
        # the old comment (after the last edited value) described the old value: replaced
        rest_at = _comment_at(head, last)
        code = head if rest_at is None else head[:rest_at].rstrip()
        notes = "; ".join(n for *_, n in sorted(es))
        lines[line] = f"{code}  # ambdesign design: {notes}{end}"
    for line, new in sorted(inserts, reverse=True):
        lines.insert(line, new + "\n")
    return "".join(lines)


def _comment_at(line: str, after: int) -> int | None:
    """Index of a ``#`` comment on ``line`` after column ``after`` (outside quotes), else None."""
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
            continue
        if i >= after and ch in "'\"":
            quote = ch
        elif ch == "#" and i >= after and (i == 0 or line[i - 1] in " \t"):
            return i
    return None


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
    ok = all(
        g in by_id
        and by_id[g].ran
        and by_id[g].passed
        and _clears(by_id[g], problem)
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
