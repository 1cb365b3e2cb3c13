"""Sample values of a study, chunk by chunk, reproducibly.

Chunk ``k`` holds samples ``[k c, (k + 1) c)`` (c the study's chunk size) and
its points depend only on the study's seed and ``k``, never on which worker
draws them, so every backend and worker count gives the same table:

- ``random``: ``numpy.random.default_rng([seed, k])`` uniform points;
- ``sobol``: one scrambled Sobol sequence (``scipy.stats.qmc.Sobol``, seeded
  by the study seed) of which chunk k takes its slice by ``fast_forward``;
- ``lhs``: a Latin hypercube per chunk (``scipy.stats.qmc.LatinHypercube``
  seeded by ``[seed, k]``), stratified within the chunk.

Uniform points map to values by each distribution's inverse CDF (``ppf`` of
``scipy.stats.norm``, ``uniform``, ``triang``, ``lognorm``); an exploration's
grid points are the cartesian product of the levels in C order (the last
parameter varies fastest).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from numpy.typing import NDArray

from ambdesign.study.schema import Parameter, Study

FloatArray = NDArray[np.float64]


def chunk_range(study: Study, k: int) -> tuple[int, int]:
    """Sample indices ``[start, stop)`` of chunk ``k``."""
    start = k * study.chunk_size
    return start, min(study.samples, start + study.chunk_size)


def unit_points(study: Study, k: int) -> FloatArray:
    """Points in the unit hypercube of chunk ``k``, shape (count, parameters)."""
    from scipy.stats import qmc

    start, stop = chunk_range(study, k)
    n, d = stop - start, len(study.parameters)
    if study.sampler == "random":
        return np.random.default_rng([study.seed, k]).random((n, d))
    if study.sampler == "lhs":
        return np.asarray(qmc.LatinHypercube(d, rng=np.random.default_rng([study.seed, k])).random(n))
    engine = qmc.Sobol(d, scramble=True, rng=np.random.default_rng(study.seed))
    if start:
        engine.fast_forward(start)
    with warnings.catch_warnings():
        # the balance properties want powers of two; any count is a valid prefix of the sequence
        warnings.filterwarnings("ignore", message=".*balance properties.*", category=UserWarning)
        return np.asarray(engine.random(n))


def to_values(parameter: Parameter, u: FloatArray) -> FloatArray:
    """Values [SI] of a parameter at uniform points ``u`` in (0, 1) (inverse CDF)."""
    from scipy import stats

    u = np.clip(u, np.finfo(float).eps, 1.0 - np.finfo(float).eps)  # a point on 0 or 1 maps to +-inf
    a = parameter.args
    if parameter.distribution == "normal":
        return np.asarray(stats.norm(loc=a[0], scale=a[1]).ppf(u))
    if parameter.distribution == "uniform":
        return np.asarray(stats.uniform(loc=a[0], scale=a[1] - a[0]).ppf(u))
    if parameter.distribution == "triangular":
        low, mode, high = a
        return np.asarray(stats.triang((mode - low) / (high - low), loc=low, scale=high - low).ppf(u))
    if parameter.distribution == "lognormal":
        # moments (mean m, std s) of the lognormal -> its log-space sigma and median
        mean, std = a
        sigma = math.sqrt(math.log1p((std / mean) ** 2))
        return np.asarray(stats.lognorm(sigma, scale=mean / math.sqrt(1.0 + (std / mean) ** 2)).ppf(u))
    raise ValueError(f"expected a distribution, instead received {parameter.distribution!r}")


def chunk_values(study: Study, k: int) -> FloatArray:
    """Parameter values [SI] of chunk ``k``, shape (count, parameters)."""
    start, stop = chunk_range(study, k)
    if study.mode == "grid":
        shape = tuple(len(p.levels) for p in study.parameters)
        idx = np.unravel_index(np.arange(start, stop), shape)
        return np.stack(
            [np.asarray(p.levels, float)[i] for p, i in zip(study.parameters, idx, strict=True)], axis=1
        )
    u = unit_points(study, k)
    return np.stack([to_values(p, u[:, j]) for j, p in enumerate(study.parameters)], axis=1)
