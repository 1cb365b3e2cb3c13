"""A study's statistics: yield denominators, chunk streams, strata and distributions, by hand.

Every expected value here is counted or integrated in the test: the yield of a gate is
its passes over the samples it applies to (counted from a table made up for the
test); no two (seed, chunk) pairs share a random stream (compared element by
element); every chunk of a Latin hypercube is one (each stratum once per column)
and its strata differ from every other chunk's; a lognormal parameter has the mean
and standard deviation the study states (the inverse CDF integrated over (0, 1)).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from ambdesign.study.aggregate import StudyResult, combine
from ambdesign.study.evaluate import evaluate_chunk
from ambdesign.study.sampling import chunk_range, to_values, unit_points
from ambdesign.study.schema import Study, load_study


def _study(tmp_path: Path, text: str) -> Study:
    p = tmp_path / "study.yaml"
    p.write_text(text, encoding="utf-8")
    return load_study(p)


@pytest.fixture
def three_gates(tmp_path: Path) -> Study:
    return _study(tmp_path, """
samples: 10
parameters:
  - {path: rotor.mass, distribution: normal, std: 1 %}
gates: [radial-resonance-free, tilt-stability, actuator-direction]
""")


def test_gate_yield_counts_only_the_samples_the_gate_applies_to(three_gates: Study) -> None:
    """10 samples; gate 1 applies to 4 of them (NaN elsewhere: not applicable) and passes 3."""
    n = 10
    passed = np.ones((n, 3))
    passed[:, 1] = np.nan
    passed[[0, 3, 5, 8], 1] = [1.0, 0.0, 1.0, 1.0]
    passed[[2, 7], 2] = 0.0
    r = StudyResult(
        study=three_gates, index=np.arange(n), values=np.zeros((n, 1)), value=np.zeros((n, 3)),
        limit=np.zeros((n, 3)), margin=np.where(np.isnan(passed), np.nan, passed - 0.5), passed=passed,
        errors=("",) * n,
    )
    y1 = r.gate_yield(1)
    assert (y1.passed, y1.count) == (3, 4)
    assert y1.value == 3 / 4
    y2 = r.gate_yield(2)
    assert (y2.passed, y2.count) == (8, 10)
    # overall: a gate that does not apply neither passes nor fails a sample; samples 2, 3 and 7 fail
    severity = three_gates.severity
    failing = {i for j in range(3) if severity[j] == "error" for i in np.flatnonzero(passed[:, j] == 0.0)}
    overall = r.overall()
    assert overall.count == n
    assert overall.passed == n - len(failing)


def test_invalid_variants_count_as_failing_every_gate(tmp_path: Path) -> None:
    # a normal gap of 0.2 mm +- 0.2 mm goes negative in about 16 % of samples: no design, no evidence
    s = _study(tmp_path, """
samples: 48
sampler: random
parameters:
  - {path: active_bearing.nominal_gap, distribution: normal, std: 100 %}
gates: [actuator-direction]
""")
    r = combine(s, [evaluate_chunk(s, k) for k in range(s.chunks)])
    bad = np.array([bool(e) for e in r.errors])
    assert bad.any()
    assert (r.values[bad, 0] <= 0).all()
    y = r.gate_yield(0)
    assert y.count == 48  # the invalid variants are in the denominator: failing, not "not applicable"
    good_passes = int((r.passed[~bad, 0] == 1.0).sum())
    assert y.passed == good_passes
    assert y.passed <= 48 - int(bad.sum())
    assert r.overall().passed == good_passes


def _with(study: Study, **kw: object) -> Study:
    return dataclasses.replace(study, **kw)


def test_no_two_seed_chunk_pairs_share_a_random_stream(tmp_path: Path) -> None:
    base = _study(tmp_path, """
samples: 64
chunk_size: 8
sampler: random
parameters:
  - {path: rotor.mass, distribution: normal, std: 1 %}
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
""")
    streams = {(seed, k): unit_points(_with(base, seed=seed), k) for seed in range(6) for k in range(6)}
    for (a, ua), (b, ub) in itertools.combinations(streams.items(), 2):
        assert not np.any(ua == ub), f"{a} and {b} share values"  # e.g. seed 7's chunk 1 and seed 8's chunk 0
    # and their values are uncorrelated across pairs (36 x 8 x 2 points: |rho| << 0.5 for independent draws)
    u = np.stack([streams[p].ravel() for p in sorted(streams)])
    rho = np.corrcoef(u)
    assert np.max(np.abs(rho[np.triu_indices_from(rho, 1)])) < 0.9
    # a chunk's points depend on the seed and the chunk only, not on the study's size
    longer = _with(base, samples=640)
    np.testing.assert_array_equal(unit_points(longer, 3), streams[(0, 3)])


def test_each_lhs_chunk_is_a_latin_hypercube_with_its_own_strata(tmp_path: Path) -> None:
    s = _study(tmp_path, """
samples: 80
chunk_size: 16
sampler: lhs
seed: 5
parameters:
  - {path: rotor.mass, distribution: normal, std: 1 %}
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
  - {path: rotor.cg_to_pivot, distribution: uniform, low: 1 mm, high: 5 mm}
""")
    strata = []
    for k in range(s.chunks):
        u = unit_points(s, k)
        start, stop = chunk_range(s, k)
        n = stop - start
        idx = np.floor(u * n).astype(int)
        for j in range(u.shape[1]):
            assert sorted(idx[:, j]) == list(range(n)), f"chunk {k} column {j} is not stratified"
        strata.append(idx)
    for a, b in itertools.combinations(range(len(strata)), 2):
        assert not np.array_equal(strata[a], strata[b]), f"chunks {a} and {b} have the same strata"
        assert not np.array_equal(unit_points(s, a), unit_points(s, b))


@pytest.mark.parametrize(("mean", "std"), [(0.2, 0.02), (0.2, 0.06), (3.0e4, 1.5e4)])
def test_lognormal_has_the_stated_mean_and_std(three_gates: Study, mean: float, std: float) -> None:
    """E[X] = integral of the inverse CDF over (0, 1): midpoint rule on 2,000,000 points.

    The midpoint rule's error here is below 2e-7 relative on the mean and 7e-6 on the std
    (measured: it halves with the point count), so the mean is held to 1e-6 and the std to
    1e-4; a lognormal whose scale were the mean would be off by sqrt(1 + cv^2) - 1 = 0.5 % to 12 %.
    """
    p = dataclasses.replace(three_gates.parameters[0], distribution="lognormal", args=(mean, std))
    n = 2_000_000
    u = (np.arange(n) + 0.5) / n
    x = to_values(p, u)
    assert x.min() > 0
    assert x.mean() == pytest.approx(mean, rel=1e-6)
    assert x.std() == pytest.approx(std, rel=1e-4)  # the tails weigh more in the second moment
    # the median is exp(mu) = mean / sqrt(1 + cv^2) (closed form of the lognormal's moments)
    median = mean / math.sqrt(1 + (std / mean) ** 2)
    assert to_values(p, np.array([0.5]))[0] == pytest.approx(median, rel=1e-12)


def test_sobol_chunks_are_slices_of_one_sequence(tmp_path: Path) -> None:
    """Chunked Sobol points, concatenated, are scipy's one scrambled sequence of the study's seed."""
    from scipy.stats import qmc

    s = _study(tmp_path, """
samples: 100
chunk_size: 32
sampler: sobol
seed: 9
parameters:
  - {path: rotor.mass, distribution: normal, std: 1 %}
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
""")
    ours = np.concatenate([unit_points(s, k) for k in range(s.chunks)])
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*balance properties.*", category=UserWarning)
        ref = qmc.Sobol(2, scramble=True, rng=np.random.default_rng(9)).random(100)
    np.testing.assert_array_equal(ours, ref)
