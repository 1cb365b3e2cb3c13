"""Axial budget timings: the batched Newton equilibrium beside scipy's brentq, and the analyses.

Rows (medians over ``--runs`` repetitions, microseconds):

- the equilibrium gap for n constant currents (``ambdesign.axial.budget.equilibrium_gap``,
  batched Newton in numpy) beside a per-current ``scipy.optimize.brentq`` loop
  and ``numpy.roots`` of the cubic per current;
- the analyses ``budget`` and ``plant`` of the bundled fan (what ``ambdesign
  check`` pays for the axial gates), and the import of the modules they need;
- the force fit of configs/actuator-force.csv (CLI only, not on the check path);
- the import of scipy.optimize, which the check path avoids by the numpy Newton.

Run: ``python benchmarks/bench_axial.py [--runs 21]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _median_us(fn: Callable[[], object], runs: int) -> float:
    fn()
    samples = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples) * 1e6


def _import_ms(runs: int, modules: str) -> float:
    code = (
        f"import time, numpy, scipy.constants; t = time.perf_counter(); import {modules}; "
        "print(time.perf_counter() - t)"
    )
    out = [
        float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
        for _ in range(max(3, runs // 3))
    ]
    return statistics.median(out) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=21)
    args = parser.parse_args()

    from scipy.optimize import brentq

    from ambdesign.analyses import Results
    from ambdesign.axial import actuator, budget
    from ambdesign.axial.actuator_data import read_force_data
    from ambdesign.cli.common import default_spec_path
    from ambdesign.spec import load_spec

    design = load_spec(default_spec_path())
    ab = design.active_bearing
    b = Results(design)["budget"]
    c, a, mmf0, kN = actuator.law_constants(ab)
    u0 = ab.nominal_gap + a

    def brent(currents: np.ndarray) -> np.ndarray:
        out = []
        for i in currents:
            C = c * (kN * i + mmf0) ** 2

            def h(z: float, C: float = C) -> float:
                return b.required_pull + b.passive_stiffness * (z - b.gap) - C / (z + a) ** 2

            out.append(brentq(h, -0.99 * a, 0.01, xtol=1e-16))
        return np.array(out)

    def cubic(currents: np.ndarray) -> np.ndarray:
        out = []
        for i in currents:
            C = c * (kN * i + mmf0) ** 2
            r = np.roots([b.passive_stiffness, b.required_pull - b.passive_stiffness * u0, 0.0, -C])
            out.append(r[(abs(r.imag) < 1e-12) & (r.real > 0)].real.max() - a)
        return np.array(out)

    print(f"{'task':<52} {'median [us]':>12}")
    for n in (1, 2, 100):
        currents = np.linspace(-0.5, 0.5, n)
        ref = budget.equilibrium_gap(
            ab, currents, required_pull=b.required_pull, passive_stiffness=b.passive_stiffness
        )
        assert np.allclose(brent(currents), ref, rtol=0, atol=1e-12)
        assert np.allclose(cubic(currents), ref, rtol=0, atol=1e-12)
        rows = {
            f"equilibrium gap, n = {n}: batched Newton (numpy)": lambda cs=currents: budget.equilibrium_gap(
                ab, cs, required_pull=b.required_pull, passive_stiffness=b.passive_stiffness
            ),
            f"equilibrium gap, n = {n}: brentq loop (scipy)": lambda cs=currents: brent(cs),
            f"equilibrium gap, n = {n}: numpy.roots loop": lambda cs=currents: cubic(cs),
        }
        for name, fn in rows.items():
            print(f"{name:<52} {_median_us(fn, args.runs):>12.1f}")
    print(
        f"{'analysis budget (fresh Results, bearings incl.)':<52} "
        f"{_median_us(lambda: Results(design)['budget'], args.runs):>12.1f}"
    )
    print(
        f"{'analysis plant (fresh Results)':<52} "
        f"{_median_us(lambda: Results(design)['plant'], args.runs):>12.1f}"
    )
    data, _ = read_force_data(ROOT / "configs" / "actuator-force.csv")
    fit_us = _median_us(lambda: actuator.fit_force(ab, data), max(5, args.runs // 4))
    print(f"{'force fit, 40 points, eta + F-tested kappa (scipy)':<52} {fit_us:>12.1f}")
    mine = _import_ms(args.runs, "ambdesign.gates.axial, ambdesign.axial.budget, ambdesign.axial.plant")
    print(f"{'import gates.axial + budget + plant [ms]':<52} {mine:>12.1f}")
    optimize = _import_ms(args.runs, "scipy.optimize")
    print(f"{'import scipy.optimize (avoided on that path) [ms]':<52} {optimize:>12.1f}")


if __name__ == "__main__":
    main()
