"""Evaluate a population of candidates: a chunk of study variants, then objectives and constraints.

A candidate is the problem's spec with its variables' values (and the tied
fields') put in place, evaluated by
:func:`ambdesign.study.evaluate.evaluate_values`: validated like a spec the
user wrote, its analyses batched over the chunk, the gates of ``check`` run
on each. There is no second evaluator. A population is split into chunks of
the problem's ``chunk_size`` in order, whatever the backend, so a chunk
holds the same candidates in-process and on any Dask cluster and the
results are identical.

Constraints follow pymoo's convention, ``G <= 0`` feasible, and are the
gates' relative margins (:func:`ambdesign.gates.margin`) so the optimiser
sees how far a candidate is from passing: for a gate with the extra margin
``e`` [gate unit], ``G = e / s - margin`` (``s = |limit|``, 1 for a zero
limit), so ``G <= 0`` means the value clears its limit by ``e``; an extra
margin of ``p %`` is ``e = p/100 |limit|``, so ``G = p/100 - margin``. A gate that
passed is never given ``G > 0``, nor a failing one ``G <= 0`` (the sign
follows the gate's verdict, the size its margin). A gate without a margin
(not run, no value, or the candidate is invalid) is given :data:`NO_EVIDENCE`:
no evidence that it passes. A target ``|q - v| <= t`` is
``G = |q - v| / t - 1``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.design.schema import Problem

FloatArray = NDArray[np.float64]

#: constraint value of a gate that gave no margin (not run, no value, invalid candidate)
NO_EVIDENCE = 1.0e6
#: objective value of a candidate whose objective could not be read (an invalid candidate)
NO_OBJECTIVE = 1.0e30
#: the smallest violation a failing gate is given (its margin may round to zero)
LEAST_VIOLATION = 1.0e-12


@dataclass(frozen=True)
class Evaluated:
    """Candidates evaluated.

    Attributes
    ----------
    values : ndarray, shape (n, v)
        Every variable's value, tied fields included [SI] (the problem's order).
    objectives : ndarray, shape (n, k)
        Each objective as read [its unit] (NaN where it could not be read).
    constraints : ndarray, shape (n, c)
        ``G`` of each constraint gate, then of each target (``<= 0`` satisfied).
    value, limit, margin, passed : ndarray, shape (n, g)
        The study's gate columns (:class:`~ambdesign.study.evaluate.ChunkResult`).
    quantities : ndarray, shape (n, q)
        The problem's derived quantities [SI].
    errors : tuple of str
        Why a candidate could not be evaluated ("" when it was).
    yield_counts : ndarray, shape (n, 2)
        Tolerance samples passing and sampled (``constraints.yield`` with ``when: search``,
        :mod:`ambdesign.design.yields`); NaN where the candidate was not sampled.
    """

    values: FloatArray
    objectives: FloatArray
    constraints: FloatArray
    value: FloatArray
    limit: FloatArray
    margin: FloatArray
    passed: FloatArray
    quantities: FloatArray
    errors: tuple[str, ...]
    yield_counts: FloatArray

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Every constraint satisfied, shape (n,)."""
        if self.constraints.shape[1] == 0:
            return np.array([not e for e in self.errors], dtype=bool)
        return np.all(self.constraints <= 0.0, axis=1) & np.array([not e for e in self.errors], dtype=bool)

    @property
    def violation(self) -> FloatArray:
        """Total constraint violation, sum of max(G, 0), shape (n,) (pymoo's CV)."""
        return np.sum(np.maximum(self.constraints, 0.0), axis=1)


def complete(problem: Problem, searched: FloatArray) -> FloatArray:
    """Every variable's value from the searched ones: fixed fields and ties filled in, shape (n, v)."""
    n = len(searched)
    out = np.empty((n, len(problem.variables)))
    out[:, : problem.searched] = searched
    for j in range(problem.searched, len(problem.variables)):
        v = problem.variables[j]
        if v.tie is None:
            out[:, j] = v.nominal
        else:
            ref, factor, offset = v.tie
            out[:, j] = factor * out[:, ref] + offset
    return out


class Backend:
    """Where chunks are evaluated: in-process, or on a Dask client (kept for every generation)."""

    def __init__(self, client: Any = None) -> None:
        self.client = client
        self._shared: list[tuple[Any, Any]] = []  # (study, its scattered future), by identity
        #: a candidate's tolerance yield, by its values' bytes: a candidate met again is not sampled again
        self.yields: dict[bytes, tuple[int, int]] = {}

    def run(self, problem: Problem, blocks: list[tuple[int, FloatArray]]) -> list[Any]:
        """:func:`~ambdesign.study.evaluate.evaluate_values` of each ``(start, values)`` block, in order."""
        from ambdesign.design.quantities import Reader

        reader = Reader(_read_names(problem), problem.magnet_density)
        return self.run_study(problem.study, blocks, quantities=reader)

    def run_study(
        self, study: Any, blocks: list[tuple[int, FloatArray]], *, quantities: Any = None
    ) -> list[Any]:
        """The chunks ``(start, values)`` of any study (the problem's, or its yield study), in order."""
        from ambdesign.study.evaluate import evaluate_values

        if self.client is None:
            return [evaluate_values(study, v, start=s, quantities=quantities) for s, v in blocks]
        shared = next((f for known, f in self._shared if known is study), None)
        if shared is None:
            shared = self.client.scatter(study, broadcast=True)
            self._shared.append((study, shared))
        futures = [
            self.client.submit(evaluate_values, shared, v, start=s, quantities=quantities, pure=False)
            for s, v in blocks
        ]
        return list(self.client.gather(futures))


@contextmanager
def backend(*, workers: int | None = None, scheduler: str | None = None) -> Iterator[Backend]:
    """In-process by default; ``workers`` or ``scheduler`` as for ``ambdesign study``."""
    if workers is None and scheduler is None:
        yield Backend()
        return
    from ambdesign.study.backends import dask_client

    with dask_client(workers=workers, scheduler=scheduler) as client:
        yield Backend(client)


def _read_names(problem: Problem) -> tuple[str, ...]:
    """The derived quantities read from each candidate's design (gate-valued ones come from the gates)."""
    from ambdesign.design.quantities import GATE_VALUES

    return tuple(q for q in problem.quantities if q not in GATE_VALUES)


def evaluate(problem: Problem, values: FloatArray, backend: Backend, *, start: int = 0) -> Evaluated:
    """Evaluate candidates with every variable's value ``values`` (shape (n, v), SI).

    Parameters
    ----------
    problem : Problem
    values : ndarray, shape (n, v)
        From :func:`complete`.
    backend : Backend
    start : int
        Index of the first candidate (in messages).
    """
    size = problem.study.chunk_size
    blocks = [(start + i, values[i : i + size]) for i in range(0, len(values), size)]
    chunks = backend.run(problem, blocks)
    value = np.concatenate([c.value for c in chunks])
    limit = np.concatenate([c.limit for c in chunks])
    margin = np.concatenate([c.margin for c in chunks])
    passed = np.concatenate([c.passed for c in chunks])
    errors = tuple(e for c in chunks for e in c.errors)
    names = _read_names(problem)
    read = np.concatenate(
        [
            c.quantities
            if c.quantities.shape[1] == len(names)
            else np.full((len(c.errors), len(names)), np.nan)
            for c in chunks
        ]
    )
    col = {g: j for j, g in enumerate(problem.study.gates)}
    from ambdesign.design.quantities import GATE_VALUES

    quantities = np.empty((len(values), len(problem.quantities)))
    for j, q in enumerate(problem.quantities):
        quantities[:, j] = value[:, col[GATE_VALUES[q]]] if q in GATE_VALUES else read[:, names.index(q)]
    bad = np.array([bool(e) for e in errors])
    objectives = np.empty((len(values), len(problem.objectives)))
    for k, o in enumerate(problem.objectives):
        if o.source == "field":
            objectives[:, k] = values[:, [v.path for v in problem.variables].index(o.ref)]
        elif o.source == "quantity":
            objectives[:, k] = quantities[:, problem.quantities.index(o.ref)]
        elif o.source == "gate-margin":
            objectives[:, k] = margin[:, col[o.ref]]
        else:
            objectives[:, k] = value[:, col[o.ref]]
    objectives[bad, :] = np.nan
    constraints = np.empty((len(values), len(problem.constraint_gates) + len(problem.targets)))
    for k, g in enumerate(problem.constraint_gates):
        j = col[g]
        with np.errstate(invalid="ignore"):
            extra = problem.extra_margin(g, limit[:, j])  # NaN where no limit: no evidence anyway
        constraints[:, k] = gate_constraint(margin[:, j], limit[:, j], passed[:, j], extra)
    for k, t in enumerate(problem.targets, start=len(problem.constraint_gates)):
        read_t = quantities[:, problem.quantities.index(t.quantity)]
        with np.errstate(invalid="ignore"):
            g_t = np.abs(read_t - t.value) / t.tolerance - 1.0
        constraints[:, k] = np.where(np.isfinite(g_t), g_t, NO_EVIDENCE)
    constraints[bad, :] = NO_EVIDENCE
    counts = np.full((len(values), 2), np.nan)
    return Evaluated(
        values, objectives, constraints, value, limit, margin, passed, quantities, errors, counts
    )


def gate_constraint(
    margin: FloatArray, limit: FloatArray, passed: FloatArray, extra: float | FloatArray
) -> FloatArray:
    """``G`` of a gate (module docstring): ``extra / s - margin``, signed by the verdict.

    Parameters
    ----------
    margin, limit, passed : ndarray, shape (n,)
        The gate's relative margin, limit and verdict (1 pass, 0 fail, NaN not applicable).
    extra : float or ndarray, shape (n,)
        Extra margin beyond the limit [gate unit] (:meth:`~ambdesign.design.schema.Problem.extra_margin`:
        a percentage of the limit is that fraction of each candidate's ``|limit|``).
    """
    scale = np.where(limit != 0, np.abs(limit), 1.0)
    with np.errstate(invalid="ignore"):
        g = extra / scale - margin
    ok = np.isfinite(g)
    out = np.where(ok, g, NO_EVIDENCE)
    # the verdict decides the side: a gate that failed is violated, even by a margin that rounds to 0
    failed = ok & (passed == 0.0)
    out = np.where(failed, np.maximum(out, LEAST_VIOLATION), out)
    out = np.where(np.isnan(passed), 0.0, out)  # does not apply to this candidate: check leaves it out
    return np.asarray(out, dtype=float)


ProgressFn = Callable[[int, int, "Evaluated"], None]
