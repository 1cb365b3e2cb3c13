"""Rotor-dynamics timings: Campbell eigen-solves, run-up integration, minimum-acceleration search.

Rows (medians over ``--runs`` repetitions, milliseconds):

- Campbell diagram for 2,000 speeds: the batched solve of ``ambdesign.rotor.campbell``
  (fixed-point model: speed-independent translation block once, tilt as a
  (n, 2, 2) batch; free rotor: one (n, 4, 4) complex batch) beside one batched
  ``numpy.linalg.eig`` of the real (n, 8, 8) first-order matrices and a
  per-speed ``numpy.linalg.eig`` loop over them;
- a 0 to 4,000 rpm run-up over 2 s of physical time: the exponential
  integrator of ``ambdesign.rotor.runup`` beside a fixed-step RK4 in numpy
  (0.1 ms steps) and ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-8), with
  the peak each finds;
- the minimum-acceleration search: batched k-section beside plain bisection
  (one run-up per step, same integrator, same tolerance);
- what ``ambdesign check`` pays: the ``campbell``, ``unbalance`` and ``runup``
  analyses of the fan (the paper's reading: Table 1 alone, fixed-point model; the free
  rotor rows place its bearings at 35 and 4 mm, a stable free body), and the import of
  their modules.

Run: ``python benchmarks/bench_rotor.py [--runs 7]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _median_ms(fn: Callable[[], object], runs: int) -> float:
    fn()
    samples = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples) * 1e3


def _import_ms(runs: int) -> float:
    code = (
        "import time, numpy; import ambdesign.magnets.bearings; t = time.perf_counter(); "
        "import ambdesign.rotor.rigid, ambdesign.rotor.campbell; "
        "import ambdesign.rotor.unbalance, ambdesign.rotor.runup; "
        "import ambdesign.gates.rotor; "
        "print(time.perf_counter() - t)"
    )
    out = [
        float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
        for _ in range(max(3, runs))
    ]
    return statistics.median(out) * 1e3


def _real_first_order(model, speed: np.ndarray) -> np.ndarray:
    M, G, D, K = model.real_matrices()
    minv = np.linalg.inv(M)
    a = np.zeros((speed.size, 8, 8))
    a[:, :4, 4:] = np.eye(4)
    a[:, 4:, :4] = -minv @ K
    a[:, 4:, 4:] = -(minv @ D) - speed[:, None, None] * (minv @ G)
    return a


def _rk4_peak(model, alpha: float, rated: float, dt: float) -> float:
    """Fixed-step RK4 on the real equations, vectorised over the state only."""
    M, G, D, K = model.real_matrices()
    minv = np.linalg.inv(M)
    me, L = model.unbalance[0], model.cg_to_pivot
    z = np.array([p.z for p in model.planes])

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        q, v = s[:4], s[4:]
        w, phi = alpha * t, alpha * t * t / 2
        c, sn = math.cos(phi), math.sin(phi)
        fx = me * (w * w * c + alpha * sn)
        fy = me * (w * w * sn - alpha * c)
        f = np.array([fx, fy, -L * fy, L * fx])
        return np.concatenate([v, minv @ (f - (D + w * G) @ v - alpha * (G @ q) - K @ q)])

    n = round(rated / alpha / dt)
    s = np.zeros(8)
    peak = 0.0
    t = 0.0
    for _ in range(n):
        k1 = rhs(t, s)
        k2 = rhs(t + dt / 2, s + dt / 2 * k1)
        k3 = rhs(t + dt / 2, s + dt / 2 * k2)
        k4 = rhs(t + dt, s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += dt
        x, y, tx, ty = s[:4]
        peak = max(peak, float(np.abs(x + 1j * y + z * (ty - 1j * tx)).max()))
    return peak


def _ivp_peak(model, alpha: float, rated: float) -> float:
    from scipy.integrate import solve_ivp

    M, G, D, K = model.real_matrices()
    minv = np.linalg.inv(M)
    me, L = model.unbalance[0], model.cg_to_pivot
    z = np.array([p.z for p in model.planes])

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        q, v = s[:4], s[4:]
        w, phi = alpha * t, alpha * t * t / 2
        fx = me * (w * w * math.cos(phi) + alpha * math.sin(phi))
        fy = me * (w * w * math.sin(phi) - alpha * math.cos(phi))
        f = np.array([fx, fy, -L * fy, L * fx])
        return np.concatenate([v, minv @ (f - (D + w * G) @ v - alpha * (G @ q) - K @ q)])

    t_end = rated / alpha
    sol = solve_ivp(rhs, (0, t_end), np.zeros(8), t_eval=np.linspace(0, t_end, 20_000), rtol=1e-8, atol=1e-12)
    x, y, tx, ty = sol.y[:4]
    u = (x + 1j * y)[:, None] + z[None, :] * (ty - 1j * tx)[:, None]
    return float(np.abs(u).max())


def _bisection(pl, limit: float, rtol: float) -> tuple[float, int]:
    """Plain bisection in log(alpha), one run-up per step (the obvious alternative)."""
    from ambdesign.rotor.runup import SEARCH_RANGE, peak_displacement

    lo, hi = SEARCH_RANGE
    n = 0
    while hi / lo - 1 > rtol:
        mid = math.sqrt(lo * hi)
        n += 1
        if peak_displacement(pl, np.array([mid]))[0] > limit:
            lo = mid
        else:
            hi = mid
    return hi, n


def _cpu_ms(fn: Callable[[], object], runs: int) -> float:
    """Median process (CPU) time [ms]: on a machine shared with other work, wall time overstates."""
    fn()
    samples = []
    for _ in range(runs):
        t0 = time.process_time()
        fn()
        samples.append(time.process_time() - t0)
    return statistics.median(samples) * 1e3


def _bending_rows(runs: int) -> list[tuple[str, float, str]]:
    """Campbell with bending modes: a 20-element steel shaft, two disks, two bearings, 2,000 speeds."""
    from ambdesign.model import Disk, Material, RotorGeometry, ShaftSection
    from ambdesign.rotor.bending import DEFAULT_MODES, Support, support, whirl, whirl_full

    steel = Material("steel", 7850.0, 210e9, 81e9)
    disks = (Disk(0.18, 4.0, 0.02, 0.011), Disk(0.45, 2.0, 0.01, 0.006))  # at nodes: 20 elements
    geometry = RotorGeometry((ShaftSection(0.6, 0.025, 0.0, steel),), 0.0, disks)
    rotor = support(geometry, (Support("a", 0.0, 2e6), Support("b", 0.6, 2e6)), gravity=False, elements=20)
    assert rotor.shaft.elements == 20
    speed = np.linspace(0.0, 2000.0, 2000)
    damped = dataclasses.replace(rotor, damping_matrix=np.diag(np.where(np.arange(42) % 2 == 0, 50.0, 0.0)))
    rows = [
        (
            f"Campbell with bending, 2,000 speeds, 20 elements, {modes} modes, batched eigh",
            _median_ms(lambda m=modes: whirl(rotor, speed, modes=m), runs),  # type: ignore[misc]
            f"CPU {_cpu_ms(lambda m=modes: whirl(rotor, speed, modes=m), runs):.1f} ms",  # type: ignore[misc]
        )
        for modes in (DEFAULT_MODES, 8)
    ]
    rows.append(
        (
            f"  same, damped bearings ({DEFAULT_MODES} modes, complex eig)",
            _median_ms(lambda: whirl(damped, speed), max(1, runs // 2)),
            "",
        )
    )
    t0 = time.perf_counter()
    for w in speed[:40]:
        whirl_full(rotor, float(w))
    rows.append(
        (
            "  full model per speed (84x84 eig), scaled from 40 speeds",
            (time.perf_counter() - t0) * 1e3 * speed.size / 40,
            "",
        )
    )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    runs = args.runs

    from ambdesign.analyses import Results
    from ambdesign.magnets.bearings import totals
    from ambdesign.rotor import runup
    from ambdesign.rotor.campbell import eigensolve
    from ambdesign.rotor.rigid import assemble
    from ambdesign.spec import load_spec

    bundled = load_spec(ROOT / "configs" / "fan.yaml")
    # the paper's reading (Table 1 alone: bearing planes unknown, fixed-point model); with its
    # rings the bundled fan is a statically unstable free body, which has no run-up to time
    fan = dataclasses.replace(
        bundled,
        passive_bearings=tuple(
            dataclasses.replace(b, rotor_rings=(), stator_rings=()) for b in bundled.passive_bearings
        ),
    )
    placed = dataclasses.replace(
        fan,
        passive_bearings=tuple(
            dataclasses.replace(b, position=z)
            for b, z in zip(fan.passive_bearings, (0.035, 0.004), strict=True)
        ),
    )
    fixed, free = assemble(fan, totals(fan)), assemble(placed, totals(placed))
    speed = np.linspace(0, 5000 * math.pi / 30, 2000)
    rows: list[tuple[str, float, str]] = []

    rows.append(
        (
            "campbell 2,000 speeds, fixed-point, batched blocks",
            _median_ms(lambda: eigensolve(fixed, speed), runs),
            "",
        )
    )
    rows.append(
        (
            "campbell 2,000 speeds, free rotor, batched (n,4,4)",
            _median_ms(lambda: eigensolve(free, speed), runs),
            "",
        )
    )
    a8 = _real_first_order(free, speed)
    rows.append(("  real (n,8,8) batched numpy.linalg.eig", _median_ms(lambda: np.linalg.eig(a8), runs), ""))
    rows.append(
        (
            "  real 8x8 per-speed numpy.linalg.eig loop",
            _median_ms(lambda: [np.linalg.eig(m) for m in a8], runs),
            "",
        )
    )
    res = Results(fan)
    res["bearings"]
    rows.append(
        (
            "campbell analysis of the fan (400 speeds, crossings refined)",
            _median_ms(lambda: Results(fan, overrides={"bearings": res["bearings"]})["campbell"], runs),
            "",
        )
    )

    rated = fan.rotor.rated_speed
    alpha = rated / 2.0  # 0 to 4,000 rpm in 2 s
    ours = runup.peak_displacement(runup.plan(fixed, rated), np.array([alpha]))[0]
    t_ours = _median_ms(lambda: runup.simulate(fixed, np.array([alpha]), rated), runs)
    rows.append(
        (
            "run-up 0-4,000 rpm in 2 s, exponential integrator (incl. dwell)",
            t_ours,
            f"peak {ours * 1e6:.2f} um",
        )
    )
    t0 = time.perf_counter()
    rk4 = _rk4_peak(fixed, alpha, rated, 1e-4)
    rows.append(
        (
            "  fixed-step RK4, 0.1 ms steps (ramp only)",
            (time.perf_counter() - t0) * 1e3,
            f"peak {rk4 * 1e6:.2f} um",
        )
    )
    t0 = time.perf_counter()
    ivp = _ivp_peak(fixed, alpha, rated)
    rows.append(
        (
            "  scipy solve_ivp RK45 rtol 1e-8 (ramp only)",
            (time.perf_counter() - t0) * 1e3,
            f"peak {ivp * 1e6:.2f} um",
        )
    )

    pl = runup.plan(fixed, rated)
    limit = fan.rotor.bearing_gap
    m = runup.minimum_acceleration(pl, limit)
    t_search = _median_ms(lambda: runup.minimum_acceleration(runup.plan(fixed, rated), limit), runs)
    rows.append(
        (
            "minimum acceleration, batched k-section (rtol 5e-3)",
            t_search,
            f"{m.acceleration:.1f} rad/s^2, {m.evaluations} run-ups",
        )
    )
    t0 = time.perf_counter()
    b_acc, b_n = _bisection(pl, limit, 5e-3)
    rows.append(
        (
            "  plain bisection, one run-up per step",
            (time.perf_counter() - t0) * 1e3,
            f"{b_acc:.1f} rad/s^2, {b_n} run-ups",
        )
    )

    def check_path() -> None:
        r = Results(fan)
        for name in ("campbell", "unbalance", "runup"):
            r[name]

    rows.append(
        ("check path: campbell + unbalance + runup analyses of the fan", _median_ms(check_path, runs), "")
    )
    rows.append(("import of the rotor modules (subprocess)", _import_ms(runs), ""))
    rows += _bending_rows(runs)

    width = max(len(r[0]) for r in rows)
    print(f"{'case'.ljust(width)}  {'median ms':>10}  note")
    for name, ms, note in rows:
        print(f"{name.ljust(width)}  {ms:10.2f}  {note}")


if __name__ == "__main__":
    main()
