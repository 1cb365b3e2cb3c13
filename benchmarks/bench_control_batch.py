"""Control analyses of a study chunk: batched against each variant alone (ms per variant).

For one chunk (256 variants) of ``configs/fan-tolerance.yaml`` and of the same
study with ``plant.source: physics`` (the plant then changes with the gap, the
remanence and the mass, and the sampled loop at 10 kHz fails, so its remedies are
searched): the analyses ``frf``, ``controller``, ``sampled_loop`` and ``robust``

- batched: ``compute_batch`` of the chunk (the path of ``ambdesign study``), each
  analysis timed with its dependencies done (best of ``--repeats``);
- alone: each variant's scalar entry point on its own, nothing shared (a batch of
  one per variant, what a loop of ``check``s pays), over the first ``--alone``
  variants.

Run: ``python benchmarks/bench_control_batch.py [--repeats 3] [--alone 16]``.
The machine has 2 cores and is shared: expect noise.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "configs" / "fan-tolerance.yaml"
NAMES = ("frf", "controller", "sampled_loop", "robust")
BEFORE = ("bearings", "actuator", "budget", "plant")


def _designs(physics: bool) -> list[object]:
    from ambdesign.study.evaluate import variant_design
    from ambdesign.study.sampling import chunk_values
    from ambdesign.study.schema import load_study

    text = STUDY.read_text()
    if physics:
        text = text.replace("overrides: {rotor.model: fixed-point}",
                            "overrides: {rotor.model: fixed-point, plant.source: physics}")
        assert "plant.source: physics" in text
    # beside fan.yaml (a study's spec stays inside the study file's folder)
    with tempfile.NamedTemporaryFile("w", dir=ROOT / "configs", suffix=".yaml", delete=False) as f:
        f.write(text)
    try:
        study = load_study(f.name)
        return [variant_design(study, v, label=f"sample {i}") for i, v in enumerate(chunk_values(study, 0))]
    finally:
        Path(f.name).unlink()


def _batched(designs: list[object], repeats: int) -> dict[str, float]:
    from ambdesign.analyses import Results, compute_batch

    base = [Results(d) for d in designs]  # type: ignore[arg-type]
    for r in base:
        for name in BEFORE:
            r[name]
    out = {}
    for name in NAMES:
        best = float("inf")
        for _ in range(repeats):
            rs = [Results(r.design, overrides={k: v for k, v in r._done.items() if k != name}) for r in base]
            t0 = time.perf_counter()
            compute_batch(rs, [name])
            best = min(best, time.perf_counter() - t0)
        for b, r in zip(base, rs, strict=True):
            b._done[name] = r._done[name]
        out[name] = 1e3 * best / len(base)
    return out


def _alone(designs: list[object]) -> dict[str, float]:
    from ambdesign.analyses import Results

    base = [Results(d) for d in designs]  # type: ignore[arg-type]
    for r in base:
        for name in BEFORE:
            r[name]
    out = dict.fromkeys(NAMES, 0.0)
    for r in base:
        for name in NAMES:
            t0 = time.perf_counter()
            r[name]
            out[name] += time.perf_counter() - t0
    return {k: 1e3 * v / len(base) for k, v in out.items()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--alone", type=int, default=16)
    args = parser.parse_args()
    print(f"{'study':10s} {'analysis':14s} {'batched (256)':>15s} {'alone':>12s}   [ms/variant]")
    for physics in (False, True):
        designs = _designs(physics)
        batched = _batched(designs, args.repeats)
        alone = _alone(designs[: args.alone])
        label = "physics" if physics else "identified"
        for name in NAMES:
            print(f"{label:10s} {name:14s} {batched[name]:15.3f} {alone[name]:12.3f}")
        print(f"{label:10s} {'all four':14s} {sum(batched.values()):15.3f} {sum(alone.values()):12.3f}")


if __name__ == "__main__":
    main()
