"""Whole-process start-up times of the CLI beside ``python -c "import numpy"``.

Targets (issue 2, 2-core machine): ``ambdesign check`` <= 1.0 s, ``ambdesign --help`` <= 0.3 s.
Run: ``python benchmarks/bench_startup.py [--runs 7]``. Prints a table of medians.
The first ``check`` warms the unit cache (see ambdesign.units); it is not counted.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time


def _time(cmd: list[str], runs: int) -> tuple[float, float]:
    samples = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples), min(samples)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    exe = shutil.which("ambdesign")
    cli = [exe] if exe else [sys.executable, "-m", "ambdesign"]
    subprocess.run([*cli, "check"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    rows = [
        ('python -c "pass"', [sys.executable, "-c", "pass"], None),
        ('python -c "import numpy"', [sys.executable, "-c", "import numpy"], None),
        ("ambdesign --help", [*cli, "--help"], 0.3),
        ("ambdesign check", [*cli, "check"], 1.0),
    ]
    print(f"{'command':<28} {'median [s]':>11} {'min [s]':>9} {'target [s]':>11}")
    for name, cmd, target in rows:
        med, best = _time(cmd, args.runs)
        tgt = f"{target:.2f}" if target else "-"
        flag = "" if target is None else ("  ok" if med <= target else "  OVER")
        print(f"{name:<28} {med:>11.3f} {best:>9.3f} {tgt:>11}{flag}")


if __name__ == "__main__":
    main()
