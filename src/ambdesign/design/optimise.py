"""The optimiser: pymoo on a vectorised problem whose population is one chunk of study variants.

Each searched variable is a gene: a range is searched linearly or in log10
(``scale: log``), a whole-number range and a list of choices (by index) are
rounded by a repair after sampling, crossover and mutation, so every
candidate evaluated is one the problem admits (pymoo's documented way to
handle integer variables: ``RoundingRepair``, here on those genes only).
pymoo minimises ``F`` subject to ``G <= 0`` with constraint domination
(Deb 2000: a feasible candidate beats an infeasible one, two infeasible ones
are ranked by their total violation), ``G`` the gates' margins
(:mod:`ambdesign.design.evaluate`). Algorithms and their defaults:

- ``ga`` (one objective, the default): pymoo's ``GA``, SBX crossover
  (eta 15, probability 0.9), polynomial mutation (eta 20), tournament selection;
- ``de`` (one objective): pymoo's ``DE``, variant ``DE/rand/1/bin``, CR 0.9, F 0.8;
- ``nsga2`` (several objectives, the default there): pymoo's ``NSGA2``
  (Deb et al. 2002), the same operators as ``ga``.

Every candidate evaluated is kept (the table); the result is chosen from
them: the best feasible one for one objective; for several, the feasible
non-dominated ones (the front) and on it the candidate nearest the ideal
point with each objective scaled to [0, 1] over the front. The same seed
gives the same candidates, hence identical results, on every backend.

References
----------
K. Deb, "An efficient constraint handling method for genetic algorithms",
Comput. Methods Appl. Mech. Engrg. 186 (2000) 311-338.
K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective
genetic algorithm: NSGA-II", IEEE Trans. Evol. Comput. 6 (2002) 182-197.
J. Blank, K. Deb, "pymoo: Multi-Objective Optimization in Python", IEEE Access 8 (2020).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.design.evaluate import NO_OBJECTIVE, Backend, Evaluated, complete, evaluate
from ambdesign.design.schema import Problem

FloatArray = NDArray[np.float64]

#: a gate whose margin (with its extra margin) is below this is named binding
BINDING_MARGIN = 0.01

Progress = Callable[[int, int, Evaluated], None]


def searched_yield(problem: Problem) -> int:
    """1 when the tolerance yield is a constraint of the search (its column follows the targets), else 0."""
    yc = problem.yield_constraint
    return int(yc is not None and yc.when == "search")


def genes_bounds(problem: Problem) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
    """Lower and upper gene bounds, and the indices of the rounded (integer) genes."""
    lo, hi, rounded = [], [], []
    for j, v in enumerate(problem.variables[: problem.searched]):
        if v.choices:
            lo.append(0.0)
            hi.append(float(len(v.choices) - 1))
            rounded.append(j)
        elif v.scale == "log":
            lo.append(float(np.log10(v.low)))
            hi.append(float(np.log10(v.high)))
        else:
            lo.append(v.low)
            hi.append(v.high)
            if v.integer:
                rounded.append(j)
    return np.array(lo), np.array(hi), np.array(rounded, dtype=np.intp)


def decode(problem: Problem, genes: FloatArray) -> FloatArray:
    """Searched variables' values [SI] from genes, shape (n, searched)."""
    out = np.empty_like(genes, dtype=float)
    for j, v in enumerate(problem.variables[: problem.searched]):
        g = genes[:, j]
        if v.choices:
            idx = np.clip(np.rint(g), 0, len(v.choices) - 1).astype(int)
            out[:, j] = np.asarray(v.choices)[idx]
        elif v.scale == "log":
            out[:, j] = np.clip(10.0**g, v.low, v.high)
        elif v.integer:
            out[:, j] = np.clip(np.rint(g), v.low, v.high)
        else:
            out[:, j] = np.clip(g, v.low, v.high)
    return out


@dataclass
class Archive:
    """Every candidate evaluated, in evaluation order, and the generation of each."""

    chunks: list[Evaluated] = field(default_factory=list)
    generation: list[int] = field(default_factory=list)

    def add(self, ev: Evaluated, generation: int) -> None:
        """Keep a generation's candidates."""
        self.chunks.append(ev)
        self.generation.extend([generation] * len(ev.errors))

    def all(self) -> Evaluated:
        """One :class:`Evaluated` of every candidate."""
        c = self.chunks

        def cat(name: str) -> FloatArray:
            return np.concatenate([getattr(x, name) for x in c])

        return Evaluated(
            values=cat("values"),
            objectives=cat("objectives"),
            constraints=cat("constraints"),
            value=cat("value"),
            limit=cat("limit"),
            margin=cat("margin"),
            passed=cat("passed"),
            quantities=cat("quantities"),
            errors=tuple(e for x in c for e in x.errors),
            yield_counts=cat("yield_counts"),
        )


def optimise(problem: Problem, backend: Backend, *, progress: Progress | None = None) -> Archive:
    """Run the problem's algorithm; returns every candidate evaluated.

    Parameters
    ----------
    problem : Problem
    backend : Backend
        Where the populations are evaluated (:func:`ambdesign.design.evaluate.backend`).
    progress : callable, optional
        ``progress(generation, generations, evaluated)`` after each generation.
    """
    from pymoo.core.problem import Problem as PymooProblem
    from pymoo.core.repair import Repair
    from pymoo.optimize import minimize

    lo, hi, rounded = genes_bounds(problem)
    archive = Archive()
    sign = np.array([1.0 if o.sense == "min" else -1.0 for o in problem.objectives])
    n_constr = len(problem.constraint_gates) + len(problem.targets) + searched_yield(problem)

    class _Round(Repair):
        def _do(self, _problem: Any, X: Any, **kwargs: Any) -> Any:
            X = np.asarray(X, dtype=float).copy()
            if len(rounded):
                X[:, rounded] = np.clip(np.rint(X[:, rounded]), lo[rounded], hi[rounded])
            return X

    class _Synthesis(PymooProblem):
        def __init__(self) -> None:
            super().__init__(n_var=len(lo), n_obj=len(sign), n_ieq_constr=n_constr, xl=lo, xu=hi)
            self.generation = 0

        def _evaluate(self, x: Any, out: dict[str, Any], *args: Any, **kwargs: Any) -> None:
            self.generation += 1
            start = sum(len(c.errors) for c in archive.chunks)
            values = complete(problem, decode(problem, np.asarray(x, dtype=float)))
            ev = evaluate(problem, values, backend, start=start)
            if problem.yield_constraint is not None and problem.yield_constraint.when == "search":
                from ambdesign.design.yields import with_yield

                ev = with_yield(problem, ev, backend)
            archive.add(ev, self.generation)
            f = ev.objectives * sign
            out["F"] = np.where(np.isfinite(f), f, NO_OBJECTIVE)
            if n_constr:
                out["G"] = ev.constraints
            if progress is not None:
                progress(self.generation, problem.generations, ev)

    minimize(
        _Synthesis(),
        _algorithm(problem, _Round()),
        ("n_gen", problem.generations),
        seed=problem.seed,
        verbose=False,
        save_history=False,
    )
    return archive


def _algorithm(problem: Problem, repair: Any) -> Any:
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    kw: dict[str, Any] = {"pop_size": problem.population, "repair": repair, "eliminate_duplicates": True}
    if problem.algorithm == "de":
        from pymoo.algorithms.soo.nonconvex.de import DE

        # pymoo's DE sets eliminate_duplicates itself (False: a trial vector replaces its parent only)
        kw.pop("eliminate_duplicates")
        return DE(variant="DE/rand/1/bin", CR=0.9, F=0.8, sampling=FloatRandomSampling(), **kw)
    ops = {"sampling": FloatRandomSampling(), "crossover": SBX(eta=15, prob=0.9), "mutation": PM(eta=20)}
    if problem.algorithm == "nsga2":
        from pymoo.algorithms.moo.nsga2 import NSGA2

        return NSGA2(**ops, **kw)
    from pymoo.algorithms.soo.nonconvex.ga import GA

    return GA(**ops, **kw)


def nondominated(f: FloatArray) -> NDArray[np.intp]:
    """Indices of the non-dominated rows of ``f`` (minimised), in row order; duplicates kept once."""
    keep: list[int] = []
    for i in range(len(f)):
        dominated = np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)
        same = np.all(f == f[i], axis=1)
        if not dominated.any() and not any(same[k] for k in keep):
            keep.append(i)
    return np.array(keep, dtype=np.intp)


@dataclass(frozen=True)
class Choice:
    """What the run found, as indices into the archive (:meth:`Archive.all`).

    Attributes
    ----------
    feasible : bool
        Some candidate met every constraint.
    best : int
        The chosen candidate (the closest one to feasibility when none is feasible).
    front : tuple of int
        The feasible non-dominated candidates (several objectives), ordered by the first
        objective; the best alone for one objective; empty when none is feasible.
    unpassed : tuple of int
        Constraint columns that no candidate satisfied.
    """

    feasible: bool
    best: int
    front: tuple[int, ...]
    unpassed: tuple[int, ...]


def choose(problem: Problem, ev: Evaluated) -> Choice:
    """The best candidate and the front (module docstring), or the closest when none is feasible."""
    sign = np.array([1.0 if o.sense == "min" else -1.0 for o in problem.objectives])
    ok = ev.feasible
    f = np.where(np.isfinite(ev.objectives), ev.objectives * sign, np.inf)
    unpassed = tuple(int(j) for j in np.flatnonzero(~np.any(ev.constraints <= 0.0, axis=0)))
    if not ok.any():
        v = ev.violation
        best = int(np.lexsort((f[:, 0], v))[0])  # least violation; ties by the first objective
        return Choice(False, best, (), unpassed)
    idx = np.flatnonzero(ok & np.all(np.isfinite(f), axis=1))
    if len(idx) == 0:
        idx = np.flatnonzero(ok)
    if len(problem.objectives) == 1:
        best = int(idx[np.argmin(f[idx, 0])])
        return Choice(True, best, (best,), unpassed)
    front = idx[nondominated(f[idx])]
    front = front[np.argsort(f[front, 0], kind="stable")]
    ff = f[front]
    span = ff.max(axis=0) - ff.min(axis=0)
    scaled = (ff - ff.min(axis=0)) / np.where(span > 0, span, 1.0)
    best = int(front[np.argmin(np.sqrt(np.sum(scaled**2, axis=1)))])
    return Choice(True, best, tuple(int(i) for i in front), unpassed)


def binding(problem: Problem, ev: Evaluated, i: int) -> list[str]:
    """The constraint gates of candidate ``i`` within :data:`BINDING_MARGIN` of their limit (or failing);
    a gate that does not apply to it (not run: no verdict) binds nothing."""
    col = {g: j for j, g in enumerate(problem.study.gates)}
    out = []
    for k, g in enumerate(problem.constraint_gates):
        if -ev.constraints[i, k] < BINDING_MARGIN and not np.isnan(ev.passed[i, col[g]]):
            out.append(g)
    return out
