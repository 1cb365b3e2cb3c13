"""Evaluate a chunk of variants: validate, batch the analyses, run the gates of ``check``.

A variant is the study's spec with the sampled values put at the parameters'
paths, validated and converted exactly like a spec the user wrote (an
invalid variant, say a negative sampled gap, fails every gate with the
spec's message). The chunk's results are a batch group
(:func:`ambdesign.analyses.batch_group`): the first gate to ask for an
analysis with a batch entry point (:data:`ambdesign.analyses.BATCHED`) has it
computed for the whole chunk at once along a leading axis of variants; the
others are computed per variant when a gate asks. The gates are the
functions of ``check`` (:func:`ambdesign.gates.evaluate`) on each variant's
results, so a sample gives the same gate values as ``check`` on a spec
written with its values (tests/test_study.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.study.sampling import chunk_range, chunk_values
from ambdesign.study.schema import Study

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ChunkResult:
    """The gates of one chunk of variants.

    Attributes
    ----------
    start : int
        Index of the chunk's first sample.
    values : ndarray, shape (n, p)
        Parameter values [SI].
    value, limit, margin : ndarray, shape (n, g)
        Each gate's value, limit [gate unit, SI] and relative margin (NaN where
        not evaluated).
    passed : ndarray, shape (n, g)
        1 pass, 0 fail (also when the gate could not be evaluated: no evidence),
        NaN where the gate does not apply to the variant (``check`` leaves it out).
    errors : tuple of str
        Per sample: why its gates could not be evaluated ("" when they were).
    quantities : ndarray, shape (n, q), or None
        What the caller's ``quantities`` function read from each variant's design and
        results (:func:`evaluate_values`; NaN for an invalid variant), None when not asked.
    """

    start: int
    values: FloatArray
    value: FloatArray
    limit: FloatArray
    margin: FloatArray
    passed: FloatArray
    errors: tuple[str, ...]
    quantities: FloatArray | None = None


def _with_values(
    data: dict[str, Any], locs: list[tuple[str | int, ...]], values: FloatArray
) -> dict[str, Any]:
    """A copy of the spec data with ``values`` (SI numbers) at ``locs``; untouched branches are shared.

    A whole number goes where the spec has an integer (a ring count) as an int, so that a
    strict integer field takes it; every other value is a float.
    """
    out = dict(data)
    for loc, v in zip(locs, values, strict=True):
        node: Any = out
        for part in loc[:-1]:
            child = node[part]
            child = dict(child) if isinstance(child, dict) else list(child)
            node[part] = child
            node = child
        old = node[loc[-1]]
        whole = isinstance(old, int) and not isinstance(old, bool) and float(v).is_integer()
        node[loc[-1]] = int(v) if whole else float(v)
    return out


#: the variant builder of the studies evaluated lately (by identity: a study holds unhashable data)
_BUILDERS: list[tuple[Study, Any]] = []


def _builder(study: Study) -> Any:
    from ambdesign.spec.variants import VariantBuilder

    for known, builder in _BUILDERS:
        if known is study:
            return builder
    builder = VariantBuilder(
        study.spec_data, base=study.spec_path.resolve().parent, allow_data_outside=study.allow_data_outside
    )
    _BUILDERS[:] = [*_BUILDERS[-3:], (study, builder)]
    return builder


def variant_design(study: Study, values: FloatArray, *, label: str) -> Any:
    """The design of one variant (raises :class:`~ambdesign.errors.SpecError` when invalid).

    Validated like a spec the user wrote, the unchanged sections shared with the
    study's spec (:class:`~ambdesign.spec.variants.VariantBuilder`).
    """
    data = _with_values(study.spec_data.data, [p.loc for p in study.parameters], values)
    return _builder(study).design(data, label=label)


def variant_spec_text(study: Study, values: FloatArray) -> str:
    """YAML text of one variant's spec (to check it with ``ambdesign check``)."""
    import yaml

    data = _with_values(study.spec_data.data, [p.loc for p in study.parameters], values)
    return yaml.safe_dump(data, sort_keys=False)


def evaluate_chunk(study: Study, k: int) -> ChunkResult:
    """Evaluate chunk ``k`` of a study (the unit of work of every backend).

    Parameters
    ----------
    study : Study
    k : int
        Chunk index, 0 <= k < ``study.chunks``.

    Returns
    -------
    ChunkResult
    """
    start, _ = chunk_range(study, k)
    return evaluate_values(study, chunk_values(study, k), start=start)


def evaluate_values(
    study: Study,
    values: FloatArray,
    *,
    start: int = 0,
    quantities: Callable[[Any, Any], Sequence[float]] | None = None,
) -> ChunkResult:
    """Evaluate the variants with parameter values ``values`` as one chunk.

    :func:`evaluate_chunk` is this function on a chunk of the study's samples; a
    design synthesis (``ambdesign.design``) hands it a population of candidates.

    Parameters
    ----------
    study : Study
    values : ndarray, shape (n, p)
        Parameter values [SI], one row per variant.
    start : int
        Index of the first variant (names it in messages).
    quantities : callable, optional
        ``quantities(design, results) -> q floats`` read from each valid variant after its
        gates (a picklable callable for a Dask worker); its rows are ``ChunkResult.quantities``.

    Returns
    -------
    ChunkResult
    """
    from ambdesign.analyses import batch_group
    from ambdesign.errors import CALCULATION, AmbDesignError
    from ambdesign.gates import evaluate

    n, g = len(values), len(study.gates)
    col = {gid: j for j, gid in enumerate(study.gates)}
    value = np.full((n, g), np.nan)
    limit = np.full((n, g), np.nan)
    margin = np.full((n, g), np.nan)
    passed = np.full((n, g), np.nan)
    errors = [""] * n
    extra: list[Sequence[float] | None] = [None] * n
    designs: list[Any] = [None] * n
    for i in range(n):
        try:
            designs[i] = variant_design(study, values[i], label=f"{study.spec_label} [sample {start + i}]")
        except AmbDesignError as exc:
            errors[i] = str(exc).splitlines()[0]
    ok = [i for i in range(n) if designs[i] is not None]
    # linked results: the first gate to ask for a batched analysis computes it for the whole chunk
    results = dict(zip(ok, batch_group([designs[i] for i in ok]), strict=True))
    only = set(study.gates)
    for i in ok:
        try:
            # values and verdicts: a sentence needing more (the run-up's acceleration search) is not written
            gates = evaluate(designs[i], results[i], only=only, explain=False)
        except CALCULATION as exc:
            errors[i] = f"{type(exc).__name__}: {exc}".splitlines()[0]
            continue
        for gate in gates:
            j = col[gate.id]
            # NaN marks "no number" in the arrays (never printed: the study's tables check it)
            value[i, j] = np.nan if gate.value is None else gate.value
            limit[i, j] = np.nan if gate.limit is None else gate.limit
            margin[i, j] = gate.score
            # a gate that could not be evaluated does not apply (NaN, as in check: it never blocks)
            passed[i, j] = math.nan if not gate.ran else (1.0 if gate.passed else 0.0)
        if quantities is not None:
            try:
                extra[i] = quantities(designs[i], results[i])
            except CALCULATION as exc:
                errors[i] = f"{type(exc).__name__}: {exc}".splitlines()[0]
    for i in range(n):
        if errors[i]:
            passed[i, :] = 0.0  # not evaluated: no evidence that it passes
    table = None
    if quantities is not None:
        q = max((len(row) for row in extra if row is not None), default=0)
        table = np.full((n, q), np.nan)
        for i, row in enumerate(extra):
            if row is not None and not errors[i]:
                table[i, :] = row
    return ChunkResult(start, values, value, limit, margin, passed, tuple(errors), table)
