"""One code path, batched: every sample of a chunk gets the gates its variant gets alone.

A chunk's variants are evaluated together (the batch entry points of
:data:`ambdesign.analyses.BATCHED` over a leading axis of variants, linked by
:func:`ambdesign.analyses.batch_group`); here each sample's gate values,
margins and verdicts are compared with the gates of ``check`` on that
variant's design evaluated on its own (a batch of one), for variants that
differ in every input the batched analyses read: rotor mass, inertia,
unbalance, rated speed, run-up acceleration, stiffnesses, the actuator's gap
and magnet, and (with the physics plant) the plant the controller is designed
for. The tolerance is rounding (rel 1e-12): batching may reorder floating-point
sums, nothing more.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from ambdesign.analyses import Results
from ambdesign.gates import evaluate
from ambdesign.spec import bundled_spec_path
from ambdesign.study.evaluate import evaluate_chunk, variant_design
from ambdesign.study.sampling import chunk_values
from ambdesign.study.schema import load_study

PARAMETERS = """
  - {path: rotor.mass, distribution: uniform, low: -8 %, high: 8 %}
  - {path: rotor.inertia_polar, distribution: uniform, low: -10 %, high: 10 %}
  - {path: rotor.unbalance.eccentricity, distribution: uniform, low: 40 um, high: 160 um}
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
  - {path: runup.acceleration, distribution: uniform, low: 20 rad/s^2, high: 3000 rad/s^2}
  - {path: "passive_bearings[I].stated.radial_stiffness", distribution: uniform, low: -10 %, high: 10 %}
  - {path: "passive_bearings[I].stated.tilt_stiffness", distribution: uniform, low: -40 %, high: 80 %}
  - {path: "passive_bearings[II].stated.axial_force", distribution: uniform, low: -5 %, high: 5 %}
  - {path: active_bearing.nominal_gap, distribution: uniform, low: -10 %, high: 10 %}
  - {path: active_bearing.remanence, distribution: uniform, low: -4 %, high: 4 %}
"""

CASES = {
    "fixed-point, identified plant": "overrides: {rotor.model: fixed-point}",
    "fixed-point, physics plant": "overrides: {rotor.model: fixed-point, plant.source: physics}",
    "free rigid rotor": "",
}


@pytest.mark.parametrize("case", list(CASES))
def test_every_sample_of_a_chunk_equals_its_variant_alone(tmp_path: Path, case: str) -> None:
    data = bundled_spec_path().parent
    for name in ("fan.yaml", "fan-frf.csv", "actuator-force.csv"):
        shutil.copy(data / name, tmp_path / name)
    study = tmp_path / "study.yaml"
    study.write_text(
        f"spec: fan.yaml\n{CASES[case]}\nsamples: 8\nchunk_size: 8\nseed: 11\nsampler: random\n"
        f"parameters:{PARAMETERS}",
        encoding="utf-8",
    )
    s = load_study(study)
    chunk = evaluate_chunk(s, 0)
    assert chunk.errors == ("",) * 8
    values = chunk_values(s, 0)
    only = set(s.gates)
    verdicts = set()
    for i in range(8):
        design = variant_design(s, values[i], label=f"sample {i}")
        gates = evaluate(design, Results(design), only=only)
        assert [g.id for g in gates] == list(s.gates)
        for j, g in enumerate(gates):
            value = np.nan if g.value is None else g.value
            for got, want in ((chunk.value[i, j], value), (chunk.margin[i, j], g.score)):
                if np.isnan(want):
                    assert np.isnan(got), (i, g.id)
                else:
                    assert got == pytest.approx(want, rel=1e-12, abs=1e-300), (i, g.id)
            if not g.ran:  # not evaluated (no rotor.shaft): does not apply, as it never blocks check
                assert np.isnan(chunk.passed[i, j]), (i, g.id)
                continue
            assert chunk.passed[i, j] == (1.0 if g.passed else 0.0), (i, g.id)
            verdicts.add((g.id, g.passed))
    # the variants are not all alike: some gates pass for some samples and fail for others
    mixed = {gid for gid, _ in verdicts if (gid, True) in verdicts and (gid, False) in verdicts}
    assert mixed, "the study's spreads should move at least one gate across its limit"
