"""Design-study timings: the bundled fan's tolerance study, batched, beside a loop of checks.

Rows (seconds, one run each; the machine has 2 cores):

- the tolerance study of ``configs/fan-tolerance.yaml`` (every gate but the
  time-domain ones) with ``--full-samples`` samples, in-process: chunks of
  variants validated like specs, every analysis the gates ask for computed
  for the chunk at once through its batch entry point
  (``ambdesign.analyses.BATCHED``, linked by ``batch_group``), the gates of
  ``check`` per variant;
- where a chunk's time goes: each analysis's share, per variant (its own
  time, nested analyses subtracted), from one chunk of the study;
- the same variants as a Python loop of in-process ``check``s (spec text
  written, loaded, ``run_check``) over the first ``--loop`` samples, scaled
  to the study's sample count: the obvious way, timed in the same run;
- the same study on a ``dask.distributed.LocalCluster`` of 1 and of 2 worker
  processes (cluster start-up excluded, the same chunks), with the check
  that the tables are identical sample for sample;
- the stiffness-bound gates alone over ``--samples`` samples;
- a physics-plant study against an identified-plant one (issue 24): ``--physics-samples``
  variants of ``configs/fan-tolerance.yaml`` with ``plant.source: physics`` added to its
  overrides (the plant, hence the LQG/LTR design, the sampled loop and the robust test,
  changes with every variant's mass, gap and remanence) and the same study as bundled
  (the identified plant, one design for every variant), in-process, imports warmed,
  wall and CPU time per variant and their ratio (target: within 2x);
- the bundled study as a user runs it (issue 24): ``ambdesign study
  configs/fan-tolerance.yaml --json --table --plot`` in a child process, its wall
  time and peak resident memory (``ru_maxrss`` of the child; targets 20 s and 300 MB).

Run: ``python benchmarks/bench_study.py [--samples 10000] [--full-samples 10000] [--loop 20]
[--workers-samples 10000] [--physics-samples 512] [--rows study,loop,bounds,workers,physics,cli]``
(``--rows``: which rows to run, default all).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "configs" / "fan-tolerance.yaml"
BOUNDS = ("radial-resonance-free", "radial-unbalance", "tilt-stability", "tilt-crossing-free")


def _timed(fn):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _breakdown(base):  # type: ignore[no-untyped-def]
    """Rows: each analysis's own time per variant in one chunk of the study (nested ones subtracted)."""
    import ambdesign.analyses as an
    from ambdesign.gates import evaluate
    from ambdesign.study.evaluate import variant_design
    from ambdesign.study.sampling import chunk_values

    chunk = dataclasses.replace(base, samples=base.chunk_size)
    values = chunk_values(chunk, 0)
    t_build, designs = _timed(lambda: [variant_design(chunk, v, label="x") for v in values])
    own: dict[str, float] = {}
    stack: list[float] = []  # time of nested batch calls, per level
    original = an.compute_batch

    def timed_batch(batch, names=None):  # type: ignore[no-untyped-def]
        stack.append(0.0)
        t0 = time.perf_counter()
        try:
            original(batch, names)
        finally:
            dt = time.perf_counter() - t0
            nested = stack.pop()
            for name in names or ():
                own[name] = own.get(name, 0.0) + dt - nested
            if stack:
                stack[-1] += dt
    an.compute_batch = timed_batch
    try:
        group = an.batch_group(designs)
        only = set(base.gates)
        t_all, _ = _timed(
            lambda: [evaluate(d, r, only=only, explain=False) for d, r in zip(designs, group, strict=True)]
        )
    finally:
        an.compute_batch = original
    n = len(designs)
    out = [(f"  per variant, one chunk of {n}: validation and conversion", f"{t_build / n * 1e3:.3f} ms")]
    out.extend((f"  per variant, one chunk of {n}: {name} (batched)", f"{own[name] / n * 1e3:.3f} ms")
               for name in an.ANALYSES if name in own)
    rest = t_all - sum(own.values())
    out.append((f"  per variant, one chunk of {n}: gates and unbatched analyses", f"{rest / n * 1e3:.3f} ms"))
    return out


def _physics_rows(samples: int) -> list[tuple[str, str]]:
    """Rows: the same study with the identified and with the physics plant, per variant, and the ratio."""
    from ambdesign.study.backends import run_chunks
    from ambdesign.study.schema import load_study

    text = STUDY.read_text()
    marker = "overrides: {rotor.model: fixed-point}"
    assert marker in text
    timed = {}
    for label, overrides in (("identified", marker),
                             ("physics", "overrides: {rotor.model: fixed-point, plant.source: physics}")):
        # beside fan.yaml (a study's spec stays inside the study file's folder)
        with tempfile.NamedTemporaryFile("w", dir=STUDY.parent, suffix=".yaml", delete=False) as f:
            f.write(text.replace(marker, overrides))
        try:
            study = dataclasses.replace(load_study(f.name), samples=samples)
        finally:
            Path(f.name).unlink()
        run_chunks(dataclasses.replace(study, samples=16, chunk_size=16))  # imports and caches
        t0, c0 = time.perf_counter(), time.process_time()
        run_chunks(study)
        timed[label] = ((time.perf_counter() - t0) / samples, (time.process_time() - c0) / samples)
    rows = []
    for label, (wall, cpu) in timed.items():
        rows.append((f"{label}-plant study, {samples:,} variants, per variant",
                     f"{wall * 1e3:.2f} ms wall, {cpu * 1e3:.2f} ms CPU"))
    (wi, ci), (wp, cp) = timed["identified"], timed["physics"]
    rows.append(("physics / identified, per variant",
                 f"{wp / wi:.2f}x wall, {cp / ci:.2f}x CPU (target <= 2x)"))
    return rows


def _cli_row() -> list[tuple[str, str]]:
    """Row: the bundled study through the CLI with every output, wall time and the child's peak memory."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        cmd = [sys.executable, "-m", "ambdesign", "study", str(STUDY), "--json", str(out / "s.json"),
               "--table", str(out / "s.csv"), "--plot", str(out / "s.png")]
        env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
        t0 = time.perf_counter()
        done = subprocess.run(cmd, env=env, capture_output=True, check=False)
        wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024  # kB on Linux
    if done.returncode not in (0, 1):  # 1: the study ran and some sample fails a gate
        raise SystemExit(done.stderr.decode())
    return [("ambdesign study configs/fan-tolerance.yaml --json --table --plot",
             f"{wall:.1f} s wall, peak resident memory {peak:.0f} MB (targets 20 s, 300 MB)")]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10_000, help="samples of the batched-bounds row")
    ap.add_argument("--full-samples", type=int, default=10_000,
                    help="samples of the every-gate study (reported scaled to 10,000 too)")
    ap.add_argument("--loop", type=int, default=20, help="checks in the Python-loop baseline")
    ap.add_argument("--workers-samples", type=int, default=10_000, help="samples of the 1-vs-2-worker rows")
    ap.add_argument("--physics-samples", type=int, default=512, help="samples of the physics-plant rows")
    ap.add_argument("--rows", default="study,loop,bounds,workers,physics,cli", help="rows to run")
    args = ap.parse_args()
    which = set(args.rows.split(","))
    sys.path.insert(0, str(ROOT / "src"))
    from ambdesign.study.aggregate import combine
    from ambdesign.study.backends import run_chunks
    from ambdesign.study.schema import load_study

    base = load_study(STUDY)
    study = dataclasses.replace(base, samples=args.full_samples)
    n_gates = len(study.gates)
    rows: list[tuple[str, str]] = []

    if "cli" in which:  # first: the child's peak is the largest of all children so far
        rows.extend(_cli_row())
    result = None
    per_study = math.nan
    if which & {"study", "loop"}:
        t_study, chunks = _timed(lambda: run_chunks(study))
        result = combine(study, chunks)
        per_study = t_study / args.full_samples
        rows.append((f"study, {args.full_samples:,} samples x {n_gates} gates, in-process",
                     f"{t_study:.2f} s ({per_study * 1e3:.2f} ms/variant, "
                     f"{per_study * 10_000:.0f} s scaled to 10,000)"))
        rows.extend(_breakdown(base))
    if "loop" in which:
        rows.extend(_loop_rows(args, base, study, per_study))
    if "bounds" in which:
        bounds = dataclasses.replace(base, samples=args.samples, gates=BOUNDS, severity=tuple(
            base.severity[base.gates.index(g)] for g in BOUNDS))
        t_b, _ = _timed(lambda: run_chunks(bounds))
        rows.append((f"stiffness-bound gates only (batched), {args.samples:,} samples", f"{t_b:.2f} s"))
    if "workers" in which:
        rows.extend(_worker_rows(base, args.workers_samples))
    if "physics" in which:
        rows.extend(_physics_rows(args.physics_samples))
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value}")
    if result is not None:
        y = result.overall()
        print(f"overall yield {y.value:.4f} [{y.low:.4f}, {y.high:.4f}]")
    return 0


def _loop_rows(args, base, study, per_study):  # type: ignore[no-untyped-def]
    """Rows: the same variants as a Python loop of in-process checks, and the speed-up."""
    from ambdesign.gates.verdict import run_check
    from ambdesign.spec import load_spec
    from ambdesign.study.evaluate import variant_spec_text
    from ambdesign.study.sampling import chunk_values

    rows = []

    # the obvious way: one check per variant (spec written, loaded, checked), on the same samples
    loop_study = dataclasses.replace(base, samples=args.loop, chunk_size=args.loop)
    values = chunk_values(loop_study, 0)
    only = set(study.gates)
    with tempfile.TemporaryDirectory() as tmp:
        import shutil

        for name in ("fan-frf.csv", "actuator-force.csv"):
            shutil.copy(ROOT / "configs" / name, Path(tmp) / name)

        def loop() -> None:
            for i in range(args.loop):
                p = Path(tmp) / f"v{i}.yaml"
                p.write_text(variant_spec_text(loop_study, values[i]), encoding="utf-8")
                run_check(load_spec(p), spec_label=p.name, only=only)

        t_loop, _ = _timed(loop)
    per_loop = t_loop / args.loop
    rows.append((
        f"Python loop of check, {args.loop} variants",
        f"{t_loop:.2f} s ({per_loop * 1e3:.1f} ms/variant, {per_loop * 10_000:.0f} s scaled to 10,000)",
    ))
    rows.append(("speed-up per variant", f"{per_loop / per_study:.1f}x"))
    return rows


def _worker_rows(base, samples):  # type: ignore[no-untyped-def]
    """Rows: the study in-process and on LocalClusters of 1 and 2 workers, tables compared."""
    from dask.distributed import Client

    from ambdesign.study import backends
    from ambdesign.study.aggregate import combine, table_bytes
    from ambdesign.study.backends import run_chunks

    rows = []
    small = dataclasses.replace(base, samples=samples)
    t_in, ref = _timed(lambda: run_chunks(small))
    rows.append((f"{samples:,} samples in-process", f"{t_in:.2f} s"))
    ref_table = table_bytes(combine(small, ref), ".csv")
    for n in (1, 2):
        with backends.local_cluster(n) as cl, Client(cl) as client:
            t_w, out = _timed(lambda c=client: backends.run_on_client(c, small))
        same = table_bytes(combine(small, out), ".csv") == ref_table
        rows.append((f"{samples:,} samples, LocalCluster {n} worker(s)",
                     f"{t_w:.2f} s (table identical: {same})"))
    return rows


if __name__ == "__main__":
    raise SystemExit(main())
