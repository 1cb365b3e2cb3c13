"""Benchmark: the Figure 9 bandwidth sweep, vectorised against the python-control loop.

Sweep: 200 designated bandwidths (10-100 Hz) x 2,000 frequencies of the small-gain test
(eq. 11) on the fan plant (eq. 10) with the synthetic structural modes of
configs/make_fan_frf.py.

- ambdesign, automatic q: batched Riccati solutions (sign function), the vectorised
  search for the smallest recovery weight of every design, modal frequency responses,
  batched closed-loop eigenvalues.
- ambdesign, fixed q: the same with the q of the automatic run given.
- python-control loop (same q): per design lqe, lqr, build K = K_LQG / s, feedback,
  frequency response, the small-gain ratio; the straightforward script.

Sampled-loop gates (issue 13): the same sweep with every design also Tustin-discretised at
10 kHz, one sample of computation delay, the ZOH plant, closed-loop spectral radius and the
gain/phase/delay margins and peak sensitivity from refined crossings up to Nyquist; against
the python-control loop doing the same work per design (lqe, lqr, K, feedback for the
small-gain ratio, then c2d Tustin, the delay, feedback poles and stability_margins on the
discretised loop).

Also: the controller design + robust test on the path of ``ambdesign check`` (a fresh
interpreter, imports included), and the whole ``ambdesign check`` command.

Run:  python benchmarks/bench_control.py [--repeats N]
Timings are medians; the machine is shared, so expect noise.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
N_BANDWIDTHS = 200
N_FREQUENCIES = 2000


def problem() -> tuple[object, object, np.ndarray, np.ndarray]:
    from ambdesign.control import robust
    from ambdesign.lti import tf2ss
    from ambdesign.model import StructuralMode

    sys.path.insert(0, str(ROOT / "configs"))
    import make_fan_frf as gen

    plant = tf2ss(-np.array([10 / 5027, 10.0]), np.polymul([0.21, 0.0, -1e5], [1 / 942, 1.0]))
    modes = tuple(StructuralMode(f, z, g) for f, z, g in gen.MODES)
    f = np.geomspace(10.0, 1e4, N_FREQUENCIES)
    g = plant.freqresp(f)
    dg = robust.mode_response(modes, f)
    error = robust.ModellingError("structural_modes", f, g, g + dg, dg)
    bands = np.linspace(10.0, 100.0, N_BANDWIDTHS)
    return plant, error, bands, np.geomspace(1.0, 1e4, 2000)


SAMPLE_RATE = 10_000.0
DELAY = 1


def ours(plant, error, bands, grid, recovery=None, *, sampled=False):  # type: ignore[no-untyped-def]
    from ambdesign.control import robust

    settings = robust.SampledSettings(plant, SAMPLE_RATE, DELAY) if sampled else None
    return robust.evaluate_bandwidths(plant, error, bands, grid=grid, recovery=recovery,
                                      sampled=settings)


def python_control_sampled_loop(plant, error, bands, q):  # type: ignore[no-untyped-def]
    """The straightforward per-design python-control script for the sweep with sampled gates."""
    import control

    from ambdesign.control import lqg
    from ambdesign.control.loop import balance_realisation
    from ambdesign.lti import StateSpace

    aug = lqg.augment(plant)
    G = control.ss(plant.A, plant.B, plant.C, plant.D)
    T = 1.0 / SAMPLE_RATE
    Gd = control.c2d(G, T, "zoh")
    delay = control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], T)
    integrator = control.tf([1.0], [1.0, 0.0])
    w = 2 * np.pi * error.frequency
    dg = np.abs(error.error)
    ratios, radius, pms = np.empty(bands.size), np.empty(bands.size), np.empty(bands.size)
    for i, (fb, qi) in enumerate(zip(bands, q, strict=True)):
        mu = 1.0 / (2 * np.pi * fb) ** 2
        H, _, _ = control.lqe(aug.A, aug.L, aug.C, np.eye(1), mu * np.eye(1))
        Qm = qi * aug.C.T @ aug.C
        Gc, _, _ = control.lqr(aug.A, aug.B, 0.5 * (Qm + Qm.T), np.eye(1))
        k_lqg = control.ss(aug.A - aug.B @ Gc - H @ aug.C, H, Gc, 0)
        K = k_lqg * integrator
        ks = control.feedback(K, G)  # K / (1 + K G)
        mag = np.abs(ks.frequency_response(w).complex).ravel()
        ratios[i] = np.min(1.0 / (mag * dg))
        Kss = control.ss(K)
        Kb = balance_realisation(StateSpace(Kss.A, Kss.B, Kss.C, Kss.D))  # as exported
        Kd = control.c2d(control.ss(Kb.A, Kb.B, Kb.C, Kb.D), T, "tustin")
        L = Gd * Kd * delay
        radius[i] = np.max(np.abs(control.poles(control.feedback(L, 1))))
        _, pm, _, _, _, _ = control.stability_margins(L)
        pms[i] = pm
    return ratios, radius, pms


def python_control_loop(plant, error, bands, q):  # type: ignore[no-untyped-def]
    import control

    from ambdesign.control import lqg

    aug = lqg.augment(plant)
    G = control.ss(plant.A, plant.B, plant.C, plant.D)
    integrator = control.tf([1.0], [1.0, 0.0])
    w = 2 * np.pi * error.frequency
    dg = np.abs(error.error)
    ratios = np.empty(bands.size)
    for i, (fb, qi) in enumerate(zip(bands, q, strict=True)):
        mu = 1.0 / (2 * np.pi * fb) ** 2
        H, _, _ = control.lqe(aug.A, aug.L, aug.C, np.eye(1), mu * np.eye(1))
        Qm = qi * aug.C.T @ aug.C
        Gc, _, _ = control.lqr(aug.A, aug.B, 0.5 * (Qm + Qm.T), np.eye(1))
        k_lqg = control.ss(aug.A - aug.B @ Gc - H @ aug.C, H, Gc, 0)
        K = k_lqg * integrator
        ks = control.feedback(K, G)  # K / (1 + K G)
        mag = np.abs(ks.frequency_response(w).complex).ravel()
        ratios[i] = np.min(1.0 / (mag * dg))
    return ratios


def timed(fn, repeats):  # type: ignore[no-untyped-def]
    out = None
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


CHECK_PATH = r"""
import time
t0 = time.perf_counter()
from pathlib import Path
import dataclasses
from ambdesign.spec import load_spec
from ambdesign.analyses import Results
d = load_spec(Path({spec!r}))
d = dataclasses.replace(d, measured=dataclasses.replace(d.measured, frf={frf!r}))
r = Results(d)
r["plant"]
t1 = time.perf_counter()
import ambdesign.control.ltr, ambdesign.control.robust, ambdesign.control.frf_data, ambdesign.gates.control
r["controller"]; r["robust"]
t2 = time.perf_counter()
print(t2 - t1)
"""


def check_path(repeats: int) -> float:
    code = CHECK_PATH.format(
        spec=str(ROOT / "configs" / "fan.yaml"), frf=str(ROOT / "configs" / "fan-frf.csv")
    )
    times = []
    for _ in range(repeats):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        times.append(float(out.stdout.strip()))
    return statistics.median(times)


def whole_check(repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "ambdesign", "check", "--json", "-"], capture_output=True, check=False
        )
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    plant, error, bands, grid = problem()
    ours(plant, error, bands[:4], grid)  # warm-up (first LAPACK calls)
    t_auto, sw = timed(lambda: ours(plant, error, bands, grid), args.repeats)
    q = sw.recovery
    t_fixed, _ = timed(lambda: ours(plant, error, bands, grid, recovery=float(np.median(q))), args.repeats)
    import control  # noqa: F401  (import cost kept out of the loop's timing)

    t_loop, ratios = timed(lambda: python_control_loop(plant, error, bands, q), max(1, args.repeats // 2))
    agree = float(np.max(np.abs(ratios / sw.ratio - 1)))
    ours(plant, error, bands[:4], grid, sampled=True)  # warm-up
    t_samp, sws = timed(lambda: ours(plant, error, bands, grid, sampled=True), args.repeats)
    t_sloop, (_, rad_pc, pm_pc) = timed(
        lambda: python_control_sampled_loop(plant, error, bands, sws.recovery), 1)
    rad_agree = float(np.max(np.abs(rad_pc / sws.sampled.radius - 1)))
    pm_agree = float(np.max(np.abs(pm_pc / np.degrees(sws.sampled.phase_margin) - 1)))
    t_path = check_path(args.repeats)
    t_check = whole_check(args.repeats)
    rows = [
        (f"sweep {N_BANDWIDTHS} x {N_FREQUENCIES}, ambdesign (automatic q per design)", t_auto, ""),
        (f"sweep {N_BANDWIDTHS} x {N_FREQUENCIES}, ambdesign (one fixed q)", t_fixed, ""),
        (
            f"sweep {N_BANDWIDTHS} x {N_FREQUENCIES}, python-control loop (same q as automatic)",
            t_loop,
            f"x{t_loop / t_auto:.0f} slower than automatic",
        ),
        (
            f"sweep {N_BANDWIDTHS} x {N_FREQUENCIES} with the sampled-loop gates, ambdesign",
            t_samp,
            "target <= 0.5 s",
        ),
        (
            f"sweep {N_BANDWIDTHS} x {N_FREQUENCIES} with the sampled-loop gates, python-control loop",
            t_sloop,
            f"x{t_sloop / t_samp:.0f} slower (target >= x10)",
        ),
        (
            "controller + robust test on the check path (fresh process, imports incl.)",
            t_path,
            "budget 0.15 s",
        ),
        ("ambdesign check --json - (whole process)", t_check, "budget 1.0 s"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"{'case':<{width}}  {'median [s]':>10}  note")
    for name, t, note in rows:
        print(f"{name:<{width}}  {t:>10.4f}  {note}")
    print(
        f"largest passing bandwidth (automatic q): {sw.largest_passing} Hz; "
        f"python-control ratios agree to {agree:.1e} (relative)"
    )
    print(
        f"sampled loop: python-control radius agrees to {rad_agree:.1e}, phase margin to "
        f"{pm_agree:.1e} (relative); {int(np.sum(sws.sampled.radius < 1))} of {N_BANDWIDTHS} stable"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
