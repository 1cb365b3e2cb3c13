"""The tolerance yield of candidates: each candidate's samples are chunks of study variants.

A candidate's yield is the fraction of a tolerance study's samples on which
every gate the study counts passes (the study's overall yield,
:attr:`ambdesign.study.aggregate.StudyResult.sample_passed`: its error-severity
gates, or its warnings when it names no error gate; a sample that could not
be evaluated fails). The samples perturb the candidate, not the original
spec: a variant is the problem's spec with the candidate's values (tied
fields included) and then the study's sampled values put in place, and a
distribution written relative to the nominal (``std: 3 %``, a default mean)
is read again against the candidate's value of a field the problem varies,
exactly as ``ambdesign study STUDY --spec BEST.yaml`` reads it on the written
spec (tests/test_design_constraints.py checks the two agree).

Every candidate is sampled at the same points of the study's sequence (the
study's seed and sampler, chunk by chunk as the study draws them,
:func:`ambdesign.study.sampling.unit_points`): common random numbers, so two
candidates' yields differ by the designs, not by the draw, and the same seed
gives the same yields on every backend. The chunks go through
:func:`ambdesign.study.evaluate.evaluate_values` (the study's batched path),
in-process or on the problem's Dask client.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.design.evaluate import Backend, Evaluated
from ambdesign.design.schema import Problem

FloatArray = NDArray[np.float64]


def _tolerances(problem: Problem, row: FloatArray) -> list[FloatArray]:
    """The sampled values of the study's toleranced fields around candidate ``row``, per chunk."""
    from ambdesign.spec.yamlload import Located
    from ambdesign.study.sampling import to_values, unit_points
    from ambdesign.study.schema import resolve_parameter

    yc = problem.yield_constraint
    assert yc is not None
    s = yc.study
    params = list(s.parameters)
    if yc.moving:
        data = s.spec_data.data
        for _, v in yc.moving:  # the candidate's values where the study reads its nominals
            data = _put(data, problem.variables[v].loc, float(row[v]))
        here = Located(data, s.spec_data.positions, s.spec_data.key_positions, s.spec_data.file)
        for j, _ in yc.moving:
            params[j] = resolve_parameter(yc.entries[j], here)
    out = []
    for k in range(s.chunks):
        u = unit_points(s, k)
        out.append(np.stack([to_values(p, u[:, j]) for j, p in enumerate(params)], axis=1))
    return out


def _put(data: Any, loc: tuple[str | int, ...], value: float) -> Any:
    """A copy of ``data`` with ``value`` at ``loc``; the branches off the path are shared."""
    if not loc:
        return value
    head, rest = loc[0], loc[1:]
    copy: Any = dict(data) if isinstance(data, dict) else list(data)
    copy[head] = _put(data[head], rest, value)
    return copy


def sample_counts(problem: Problem, values: FloatArray, backend: Backend) -> list[tuple[int, int]]:
    """``(passed, sampled)`` of each candidate (rows of ``values``, shape (m, v), SI), in order.

    The chunks of every candidate go to the backend together; a candidate the backend met
    before is not sampled again.
    """
    from ambdesign.study.aggregate import StudyResult

    yc = problem.yield_constraint
    assert yc is not None
    s = yc.study
    todo = [i for i, row in enumerate(values) if row.tobytes() not in backend.yields]
    blocks: list[tuple[int, FloatArray]] = []
    for i in todo:
        row = values[i]
        for k, tol in enumerate(_tolerances(problem, row)):
            fixed = np.broadcast_to(row, (len(tol), len(row)))
            blocks.append((k * s.chunk_size, np.hstack([fixed, tol])))
    chunks = backend.run_study(yc.evaluated, blocks) if blocks else []
    per = s.chunks
    for n, i in enumerate(todo):
        mine = chunks[n * per : (n + 1) * per]
        result = StudyResult(
            study=s,
            index=np.arange(s.samples),
            values=np.concatenate([c.values for c in mine]),
            value=np.concatenate([c.value for c in mine]),
            limit=np.concatenate([c.limit for c in mine]),
            margin=np.concatenate([c.margin for c in mine]),
            passed=np.concatenate([c.passed for c in mine]),
            errors=tuple(e for c in mine for e in c.errors),
        )
        backend.yields[values[i].tobytes()] = (int(result.sample_passed.sum()), s.samples)
    return [backend.yields[row.tobytes()] for row in values]


def with_yield(problem: Problem, ev: Evaluated, backend: Backend) -> Evaluated:
    """``when: search``: the candidates feasible on every other constraint sampled, the yield a constraint.

    ``G = min - yield`` (``<= 0`` met), after the gates and targets. A candidate failing another
    constraint is not sampled (its yield counts as 0, ``G = min``): it is infeasible anyway, and
    constraint domination ranks it by its total violation.
    """
    yc = problem.yield_constraint
    assert yc is not None
    counts = np.full((len(ev.errors), 2), np.nan)
    ok = np.flatnonzero(ev.feasible)
    if len(ok):
        counts[ok] = np.array(sample_counts(problem, ev.values[ok], backend), dtype=float)
    fraction = np.where(np.isnan(counts[:, 0]), 0.0, counts[:, 0] / counts[:, 1])
    g = yc.minimum - fraction
    return dataclasses.replace(ev, constraints=np.hstack([ev.constraints, g[:, None]]), yield_counts=counts)


def meets(problem: Problem, counts: tuple[int, int]) -> bool:
    """The sampled fraction reaches the problem's minimum yield."""
    yc = problem.yield_constraint
    assert yc is not None
    return counts[0] / counts[1] >= yc.minimum  # the same comparison as G = min - yield <= 0
