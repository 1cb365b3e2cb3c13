"""Benchmark: 1 s of the fan's lift-off with the 10 kHz discrete controller.

ambdesign.timedomain.liftoff (fixed-step RK4 in Python floats, one batched force call
per sample) beside the obvious alternatives:

- a naive per-step numpy loop: the state as a numpy vector, RK4 with the
  force law called at every stage;
- scipy.integrate.solve_ivp (RK45) restarted at every sample, the usual way
  to put a sample-and-hold controller around an ODE solver.

All three integrate the same nonlinear model with the same controller, so the
table also gives the largest gap difference from ambdesign's trajectory.
Timings are medians; the machine is shared, so they are noisy.

Run: ``python benchmarks/bench_simulate.py [--repeats N]``
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ambdesign.analyses import Results
from ambdesign.axial import actuator
from ambdesign.cli.common import load_design
from ambdesign.timedomain import integrator, sampled
from ambdesign.timedomain import liftoff as simulate

DURATION = 1.0
#: the identified pole at 942 rad/s read as the coil's R/L (docs/simulate.md)
COIL_INDUCTANCE = 2.0 / 942.0


def _setup() -> dict[str, Any]:
    design = load_design(None)
    design = dataclasses.replace(
        design, active_bearing=dataclasses.replace(design.active_bearing, coil_inductance=COIL_INDUCTANCE)
    )
    results = Results(design)
    results["controller"]
    return {
        "design": design,
        "results": results,
        "dyn": integrator.axial_dynamics(design, results),
        "K": sampled.controller_for(design, results),
        "amp": integrator.amplifier(design),
        "pull": functools.partial(actuator.force, design.active_bearing),
    }


def run_ambdesign(ctx: dict[str, Any]) -> np.ndarray:
    r = simulate.liftoff(ctx["design"], ctx["results"], duration=DURATION)
    return r.gap


def _coil_rate(amp: integrator.Amplifier, icmd: float, ic: float) -> float:
    return (amp.coil_resistance * icmd - amp.coil_resistance * ic) / amp.coil_inductance


def _rhs(ctx: dict[str, Any], x: np.ndarray, icmd: float, held: bool = False) -> np.ndarray:
    """State x = (gap, rate, coil current); the full force law at every call."""
    dyn, amp, pull = ctx["dyn"], ctx["amp"], ctx["pull"]
    g, v, ic = x
    if held:  # on the stop: only the coil moves
        return np.array([0.0, 0.0, _coil_rate(amp, icmd, ic)])
    f = dyn.passive_force + dyn.passive_instability * (g - dyn.nominal_gap) - dyn.weight - pull(ic, g)
    return np.array([v, f / dyn.mass, _coil_rate(amp, icmd, ic)])


def _controller_steps(ctx: dict[str, Any]) -> tuple[Any, ...]:
    design = ctx["design"]
    lo = design.liftoff
    K = ctx["K"]
    n = round(DURATION / K.dt)
    t = np.arange(n) * K.dt
    g0 = design.active_bearing.nominal_gap
    z_ref = (
        integrator.reference_gap(t, start=lo.touchdown_gap, target=g0, time_constant=lo.time_constant) - g0
    )
    return K, n, z_ref, g0, lo.touchdown_gap


def _stop(x: np.ndarray, upper: float) -> np.ndarray:
    if x[0] >= upper and x[1] > 0:
        x[0], x[1] = upper, 0.0
    return x


def run_numpy_loop(ctx: dict[str, Any]) -> np.ndarray:
    K, n, z_ref, g0, upper = _controller_steps(ctx)
    ilim = ctx["amp"].effective_current_limit
    h = K.dt
    xk = np.zeros(K.order)
    x = np.array([upper, 0.0, 0.0])
    out = np.empty(n)
    for k in range(n):
        out[k] = x[0]
        e = x[0] - g0 - z_ref[k]
        u = (K.C @ xk)[0] + K.D[0, 0] * e
        xk = K.A @ xk + K.B[:, 0] * e
        icmd = float(np.clip(-u, -ilim, ilim))
        held = bool(x[0] >= upper and _rhs(ctx, x, icmd)[1] >= 0)
        k1 = _rhs(ctx, x, icmd, held)
        k2 = _rhs(ctx, x + 0.5 * h * k1, icmd, held)
        k3 = _rhs(ctx, x + 0.5 * h * k2, icmd, held)
        k4 = _rhs(ctx, x + h * k3, icmd, held)
        x = _stop(x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), upper)
    return out


def run_solve_ivp(ctx: dict[str, Any]) -> np.ndarray:
    from scipy.integrate import solve_ivp

    K, n, z_ref, g0, upper = _controller_steps(ctx)
    ilim = ctx["amp"].effective_current_limit
    h = K.dt
    xk = np.zeros(K.order)
    x = np.array([upper, 0.0, 0.0])
    out = np.empty(n)
    for k in range(n):
        out[k] = x[0]
        e = x[0] - g0 - z_ref[k]
        u = (K.C @ xk)[0] + K.D[0, 0] * e
        xk = K.A @ xk + K.B[:, 0] * e
        icmd = float(np.clip(-u, -ilim, ilim))
        held = bool(x[0] >= upper and _rhs(ctx, x, icmd)[1] >= 0)
        sol = solve_ivp(lambda _t, y, c=icmd, hd=held: _rhs(ctx, y, c, hd), (0.0, h), x,
                        rtol=1e-8, atol=1e-12)
        x = _stop(sol.y[:, -1].copy(), upper)
    return out


def _time(fn: Callable[[dict[str, Any]], np.ndarray], ctx: dict[str, Any],
          repeats: int) -> tuple[float, np.ndarray]:
    times = []
    gap = np.empty(0)
    for _ in range(repeats):
        t0 = time.perf_counter()
        gap = fn(ctx)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), gap


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="Repeats of the fast methods.")
    args = parser.parse_args()
    ctx = _setup()
    ref_t, ref = _time(run_ambdesign, ctx, args.repeats)
    rows = [("ambdesign.timedomain.liftoff (RK4, Python floats)", ref_t, args.repeats, 0.0)]
    t, g = _time(run_numpy_loop, ctx, max(1, args.repeats // 2))
    rows.append(("naive numpy loop (RK4, force per stage)", t, max(1, args.repeats // 2),
                 float(np.max(np.abs(g - ref)))))
    t, g = _time(run_solve_ivp, ctx, 1)
    rows.append(("scipy solve_ivp (RK45) per sample", t, 1, float(np.max(np.abs(g - ref)))))
    travel = ctx["design"].liftoff.touchdown_gap - ctx["design"].active_bearing.nominal_gap
    print(f"1 s of lift-off, discrete controller at {1 / ctx['K'].dt / 1e3:g} kHz "
          f"({round(DURATION / ctx['K'].dt)} samples), coil L = {COIL_INDUCTANCE * 1e3:.3g} mH")
    print(f"{'method':<44}{'median [s]':>12}{'runs':>6}{'x ambdesign':>13}{'max |dgap| / travel':>22}")
    for name, t, runs, diff in rows:
        print(f"{name:<44}{t:>12.3f}{runs:>6d}{t / ref_t:>13.1f}{diff / travel:>22.2e}")
    # the check path: the spec's 0.5 s lift-off analysis
    t0 = time.perf_counter()
    simulate.liftoff(ctx["design"], ctx["results"])
    print(f"spec lift-off analysis (0.5 s, check path): {time.perf_counter() - t0:.3f} s")


if __name__ == "__main__":
    main()
