"""Design-synthesis timings: candidates per second, batched, against a loop of checks; optimiser vs random.

Rows (seconds, one run each; the machine has 2 cores shared with others, so each
time is given as wall clock and as this process's CPU time, ``time.process_time``:
under load the wall clock counts other sessions' work, the CPU time much less of it,
and the ratios of both are printed):

- the candidates of ``configs/fan-pass.design.yaml`` (five stated values of the
  bundled fan, every error gate but the time-domain ones) evaluated as
  populations of ``--population`` through ``ambdesign.design.evaluate``
  (study chunks, analyses batched): candidates per second;
- the same candidates as a Python loop of in-process checks (the spec text
  written with the values, loaded, ``run_check`` restricted to the same
  gates), over the first ``--loop``: the obvious way, timed in the same run,
  and the ratio (target >= 50x);
- the same loop with every gate (``check`` as a user runs it, lift-off
  simulation included) for scale;
- the optimiser's best (GA, the problem's seed) against the best of random
  search over the same number of evaluations (uniform in the same genes):
  the optimiser must be better.

Run: ``python benchmarks/bench_design.py [--population 64] [--loop 10] [--fixed-point]
[--no-optimise]`` (``--fixed-point``: the rotor read at its fixed point, the study's reading,
with the bundled spec from this folder's ``fan.yaml``).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import re
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "configs" / "fan-pass.design.yaml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--population", type=int, default=64)
    ap.add_argument("--loop", type=int, default=10)
    ap.add_argument("--fixed-point", action="store_true", help="Read the rotor at its fixed point.")
    ap.add_argument("--no-optimise", action="store_true", help="Only the evaluation rows.")
    ap.add_argument("--problem", type=Path, default=PROBLEM, help="Problem file (default fan-pass).")
    ap.add_argument("--no-loop", action="store_true", help="Only the optimiser against random search.")
    args = ap.parse_args()

    from ambdesign.design.optimise import genes_bounds
    from ambdesign.design.schema import load_problem

    path = args.problem.resolve()
    if args.fixed_point:  # the same problem with the rotor read at its fixed point, beside it
        text = args.problem.read_text()
        fixed = "\noverrides: {rotor.model: fixed-point}"
        text = re.sub(r"(?m)^spec: .*$", lambda m: m.group(0) + fixed, text, count=1)
        path = args.problem.resolve().parent / f".bench-fixed-point-{os.getpid()}.design.yaml"
        path.write_text(text)
        try:
            problem = load_problem(path)
        finally:
            path.unlink()
    else:
        problem = load_problem(path)
    lo, hi, _ = genes_bounds(problem)
    if not args.no_loop:
        _rows(args, problem, lo, hi)
    if not args.no_optimise:
        _versus_random(problem, lo, hi)


def _rows(args: argparse.Namespace, problem: Any, lo: Any, hi: Any) -> None:
    """Candidates per second batched, against loops of checks."""
    from ambdesign.design.evaluate import backend, complete, evaluate
    from ambdesign.design.optimise import decode
    from ambdesign.design.outputs import edited_spec
    from ambdesign.gates.verdict import run_check
    from ambdesign.spec import load_spec_text

    rng = np.random.default_rng(0)
    genes = lo + (hi - lo) * rng.random((args.population, len(lo)))
    values = complete(problem, decode(problem, genes))
    with backend() as b:
        evaluate(problem, values[:2], b)  # imports and first-use caches out of the timing
        t0, c0 = time.perf_counter(), time.process_time()
        ev = evaluate(problem, values, b)
        batched, batched_cpu = time.perf_counter() - t0, time.process_time() - c0
    per, per_cpu = batched / len(values), batched_cpu / len(values)
    print(f"batched: {len(values)} candidates in {batched:.2f} s = {1 / per:.1f} candidates/s "
          f"({per * 1e3:.2f} ms each, cpu {per_cpu * 1e3:.2f} ms; {int(ev.feasible.sum())} feasible)")

    only = set(problem.constraint_gates)
    base = problem.spec_path.resolve().parent
    for label, gates in (("the same gates", only), ("every gate (check as run)", None)):
        t0, c0 = time.perf_counter(), time.process_time()
        for i in range(args.loop):
            text = edited_spec(problem, values[i], "bench")
            design = load_spec_text(text, file="bench.yaml", base=base)
            run_check(design, spec_label="bench.yaml", only=gates)
        loop = (time.perf_counter() - t0) / args.loop
        loop_cpu = (time.process_time() - c0) / args.loop
        print(f"loop of checks, {label}: {loop * 1e3:.1f} ms each, cpu {loop_cpu * 1e3:.1f} ms "
              f"({args.loop} candidates); batched is {loop / per:.0f}x faster "
              f"(cpu {loop_cpu / per_cpu:.0f}x)")



def _versus_random(problem: Any, lo: Any, hi: Any) -> None:
    """The optimiser's best against the best of as many uniform random candidates."""
    from ambdesign.design.evaluate import backend, complete, evaluate
    from ambdesign.design.optimise import choose, decode
    from ambdesign.design.outputs import run_design

    with backend() as b:
        t0 = time.perf_counter()
        r = run_design(problem, b)
        took = time.perf_counter() - t0
    ev = r.evaluated
    n = len(ev.errors)
    best = float(ev.objectives[r.choice.best, 0]) if r.feasible else float("nan")
    print(f"optimiser ({problem.algorithm}, seed {problem.seed}): {n} evaluations in {took:.1f} s, "
          f"best {best:.6g} (feasible {r.feasible}, {int(ev.feasible.sum())} feasible candidates)")
    rnd = dataclasses.replace(problem)
    genes = lo + (hi - lo) * np.random.default_rng(problem.seed).random((n, len(lo)))
    with backend() as b:
        rev = evaluate(rnd, complete(rnd, decode(rnd, genes)), b)
    c = choose(rnd, rev)
    if not c.feasible:
        print(f"random search, {n} evaluations: no feasible candidate (least total violation "
              f"{float(rev.violation.min()):.3g}); the optimiser "
              f"{'found one' if r.feasible else 'found none either'}")
        return
    rbest = float(rev.objectives[c.best, 0])
    sign = 1.0 if problem.objectives[0].sense == "min" else -1.0
    better = r.feasible and sign * best < sign * rbest
    print(f"random search, {n} evaluations: best {rbest:.6g} ({int(rev.feasible.sum())} feasible "
          f"candidates); optimiser {'better' if better else 'NOT better'} by "
          f"{sign * (rbest - best) / abs(rbest):+.2%}")


if __name__ == "__main__":
    main()
