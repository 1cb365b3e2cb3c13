"""Benchmark: all properties of both fan bearings, fast closed forms vs magpylib at equal accuracy.

Properties: axial force, radial, axial and tilting stiffness, force-tilt
coupling (the ring geometry in configs/fan.yaml). magpylib is timed at the coarsest mesh
of the halving sequence whose every property is within 1e-3 of the fast
result (the fast method agrees with the converged reference to ~1e-5, see
tests/test_passive_reference.py). Also measured: what ``ambdesign check``
pays for the passive bearings of a spec whose analyses use the rings (import
of ambdesign.magnets.rings + both bearings in a fresh interpreter, numpy and the
model already imported); the bundled fan says ``use: stated`` and pays
nothing for them in ``check``.

Run: python benchmarks/bench_passive.py   (about a minute)
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

from ambdesign.magnets.reference import initial_cell, reference_values
from ambdesign.magnets.rings import compute_bearing
from ambdesign.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
PROPS = ("axial_force", "radial_stiffness", "axial_instability", "tilt_stiffness", "coupling")


def _median_time(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _check_path_cost() -> float:
    base = "import numpy, ambdesign.model, ambdesign.spec"
    extra = (
        "; from ambdesign.spec import load_spec; d = load_spec('configs/fan.yaml')"
    )
    probe = (
        "import time; t = time.perf_counter(); import ambdesign.magnets.rings as p; "
        "[p.compute_bearing(b) for b in d.passive_bearings]; print(time.perf_counter() - t)"
    )
    runs = [
        float(subprocess.run([sys.executable, "-c", base + extra + "; " + probe], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout)
        for _ in range(5)
    ]
    return statistics.median(runs)


def main() -> None:
    design = load_spec(ROOT / "configs" / "fan.yaml")
    bearings = design.passive_bearings
    t_fast = _median_time(lambda: [compute_bearing(b) for b in bearings], 30)
    print(f"{'bearing':8s} {'method':22s} {'time':>10s} {'cells':>8s} {'max rel. diff':>14s}")
    total_ref = 0.0
    for b in bearings:
        fast = compute_bearing(b)
        tb = _median_time(lambda b=b: compute_bearing(b), 30)
        print(f"{b.name:8s} {'fast (closed forms)':22s} {tb * 1e3:8.2f} ms {'-':>8s} {'-':>14s}")
        cell = initial_cell(b)
        while True:
            t = time.perf_counter()
            ref, cells = reference_values(b, pivot=0.0, cell=cell)
            dt = time.perf_counter() - t
            diff = max(abs(ref[k] / getattr(fast, k) - 1) for k in PROPS)
            print(f"{'':8s} {'magpylib cell ' + format(cell * 1e3, '.3f') + ' mm':22s} "
                  f"{dt:8.2f} s  {cells:8d} {diff:14.2e}")
            if diff <= 1e-3:
                total_ref += dt
                break
            cell /= 2
    print(f"both bearings: fast {t_fast * 1e3:.2f} ms (median of 30), magpylib at 1e-3 "
          f"{total_ref:.2f} s: {total_ref / t_fast:,.0f} x")
    print(f"check path (import ambdesign.magnets.rings + both bearings, fresh process, median of 5): "
          f"{_check_path_cost() * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
