"""The rotor analyses of a study chunk: milliseconds per variant, batched over a leading axis.

Builds the first chunk (256 variants) of ``configs/fan-tolerance.yaml`` and
times, for every variant at once (``ambdesign.analyses.compute_batch``), the
``rotor_model``, ``static_stability``, ``campbell`` and ``unbalance``
analyses, their dependencies (the bearing totals) computed first. Each row is
the best of ``--runs`` repetitions, as process (CPU) time, which a loaded
machine inflates less than wall time, and as wall time.

Run: ``python benchmarks/bench_rotor_batch.py [--runs 5]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("rotor_model", "static_stability", "campbell", "unbalance")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()

    from ambdesign.analyses import Results, compute_batch
    from ambdesign.study import sampling
    from ambdesign.study.evaluate import variant_design
    from ambdesign.study.schema import load_study

    study = load_study(str(ROOT / "configs" / "fan-tolerance.yaml"))
    values = sampling.chunk_values(study, 0)
    designs = [variant_design(study, v, label=f"sample {i}") for i, v in enumerate(values)]
    cpu = dict.fromkeys(NAMES, float("inf"))
    wall = dict.fromkeys(NAMES, float("inf"))
    for _ in range(args.runs):
        results = [Results(d) for d in designs]
        for r in results:
            r["bearings"]
        for name in NAMES:
            c0, w0 = time.process_time(), time.perf_counter()
            compute_batch(results, [name])
            cpu[name] = min(cpu[name], time.process_time() - c0)
            wall[name] = min(wall[name], time.perf_counter() - w0)
    n = len(designs)
    print(f"{n} variants of configs/fan-tolerance.yaml, best of {args.runs} [ms per variant]")
    print(f"{'analysis':<18}{'CPU':>8}{'wall':>8}")
    for name in NAMES:
        print(f"{name:<18}{cpu[name] / n * 1e3:8.3f}{wall[name] / n * 1e3:8.3f}")
    print(f"{'together':<18}{sum(cpu.values()) / n * 1e3:8.3f}{sum(wall.values()) / n * 1e3:8.3f}")


if __name__ == "__main__":
    main()
