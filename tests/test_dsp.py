"""The DSP export: the C header compiled with the system compiler, run in closed loop against
the simulation's plant while saturating, and compared with the Python reference and the
simulation (:mod:`ambdesign.control.dsp`)."""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ambdesign.analyses import Results
from ambdesign.control import dsp, export, sampled_loop
from ambdesign.lti import StateSpace
from ambdesign.model import Design, GivenController
from ambdesign.timedomain import integrator, sampled

N_STEPS = 3000  # 0.3 s at 10 kHz
OFFSET = 80e-6  # initial offset from the nominal gap [m]: saturates, and is caught


@pytest.fixture(scope="module")
def fan(fan_design: Design) -> Design:
    return fan_design


@pytest.fixture(scope="module")
def results(fan: Design) -> Results:
    return Results(fan)


def _cc() -> str:
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc is not None, "a C compiler is part of the test environment (Debian: build-essential)"
    return cc


def test_dsp_form_is_the_exported_controller(results: Results) -> None:
    K = results["controller"].discrete
    form = dsp.dsp_form(K, current_limit=3.0, delay=1)
    assert form.has_integrator
    f = np.geomspace(1.0, 4999.0, 300)
    assert np.allclose(form.linear().freqresp(f), K.freqresp(f), rtol=1e-9)


def test_pid_without_integral_has_no_integrator_mode() -> None:
    from ambdesign.control.given import pid_state_space
    from ambdesign.control.loop import tustin

    K = tustin(pid_state_space(-2e4, 0.0, -60.0, 8e-5), 1e-4)
    form = dsp.dsp_form(K, current_limit=3.0, delay=1)
    assert not form.has_integrator
    f = np.geomspace(1.0, 4999.0, 100)
    assert np.allclose(form.linear().freqresp(f), K.freqresp(f), rtol=1e-9)


def _closed_loop_c(header: str, plant: StateSpace, y0: np.ndarray, *, delay: int, n: int,
                   tmp: Path, name: str) -> np.ndarray:
    """Compile the header with a harness that runs the loop ``x+ = A x + B i_applied``."""
    (tmp / f"{name}.h").write_text(header, encoding="utf-8")
    A, B, C = plant.A, plant.B[:, 0], plant.C[0]
    k = plant.order

    def arr(v: np.ndarray) -> str:
        return ", ".join(f"{x:.17g}" for x in np.ravel(v))

    main = f"""
#include <stdio.h>
#include "{name}.h"
static const double PA[{k}][{k}] = {{{", ".join("{" + arr(r) + "}" for r in A)}}};
static const double PB[{k}] = {{{arr(B)}}};
static const double PC[{k}] = {{{arr(C)}}};
int main(void)
{{
    double x[{k}] = {{{arr(y0)}}};
    double line[{max(delay, 1)}] = {{0}};
    {name}_state s;
    int n, i, j;
    {name}_init(&s);
    for (n = 0; n < {n}; ++n) {{
        double y = 0.0, applied, next[{k}];
        for (i = 0; i < {k}; ++i) y += PC[i] * x[i];
        {{
            const double cmd = (double){name}_step(&s, ({name}_real)y);
            if ({delay} > 0) {{
                applied = line[0];
                for (i = 0; i + 1 < {max(delay, 1)}; ++i) line[i] = line[i + 1];
                line[{max(delay, 1) - 1}] = cmd;
            }} else {{
                applied = cmd;
            }}
        }}
        printf("%.17g %.17g\\n", y, applied);
        for (i = 0; i < {k}; ++i) {{
            next[i] = PB[i] * applied;
            for (j = 0; j < {k}; ++j) next[i] += PA[i][j] * x[j];
        }}
        for (i = 0; i < {k}; ++i) x[i] = next[i];
    }}
    return 0;
}}
"""
    (tmp / "main.c").write_text(main, encoding="utf-8")
    exe = tmp / f"{name}_loop"
    subprocess.run([_cc(), "-std=c99", "-Wall", "-Wextra", "-Werror", "-O1", "-o", str(exe),
                    str(tmp / "main.c")], check=True, capture_output=True, text=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return np.array([[float(v) for v in line.split()] for line in out.splitlines()])


def _closed_loop_python(form: dsp.DspForm, plant: StateSpace, y0: np.ndarray, n: int,
                        reference: np.ndarray | None = None) -> np.ndarray:
    ctrl = dsp.DspController(form)
    x = np.array(y0, float)
    out = np.empty((n, 2))
    r = np.zeros(n) if reference is None else reference
    for k in range(n):
        y = float(plant.C[0] @ x)
        applied = ctrl.step(y - r[k])
        out[k] = y, applied
        x = plant.A @ x + plant.B[:, 0] * applied
    return out


@pytest.mark.parametrize("precision", ["double", "float"])
def test_header_in_closed_loop_against_the_simulated_plant(fan: Design, results: Results,
                                                           tmp_path: Path, precision: str) -> None:
    """The compiled header, the Python reference and the ZOH plant of the simulation, saturating.

    The loop starts 80 um above the nominal gap, at rest: the command saturates at the 3 A
    limit for about 20 samples, the integrator is held, and the loop settles. (From the
    0.3 mm stop a step cannot be caught at 3 A: the lift-off uses a reference trajectory.)
    """
    amp = integrator.amplifier(fan)
    plant_c = sampled.simulated_plant(fan, results, amp)
    dt = 1.0 / fan.controller.sample_rate
    plant = sampled_loop.zoh(plant_c, dt)
    # start at rest 0.3 mm up: states (coil current, z, z') of the series coil -> eq. 8
    y0 = np.zeros(plant.order)
    y0[plant.order - 2] = OFFSET
    assert np.isclose(float(plant.C[0] @ y0), OFFSET)
    limit = fan.active_bearing.current_limit
    delay = fan.controller.delay
    header = export.c_header(results["controller"], name="fan_axial", current_limit=limit,
                             delay=delay, precision=precision)  # type: ignore[arg-type]
    assert "malloc" not in header
    c_run = _closed_loop_c(header, plant, y0, delay=delay, n=N_STEPS, tmp=tmp_path, name="fan_axial")
    form = dsp.dsp_form(results["controller"].discrete, current_limit=limit, delay=delay)
    py_run = _closed_loop_python(form, plant, y0, N_STEPS)
    saturated = np.abs(py_run[:, 1]) >= limit * (1 - 1e-12)
    assert saturated.sum() >= 15  # it does saturate
    assert abs(py_run[-1, 0]) < 1e-6 * OFFSET  # and settles
    tol = 1e-9 if precision == "double" else 2e-3
    assert np.allclose(c_run[:, 0], py_run[:, 0], rtol=0, atol=tol * OFFSET)
    assert np.allclose(c_run[:, 1], py_run[:, 1], rtol=0, atol=tol * limit * 10)


def test_simulation_runs_the_exported_controller(fan: Design) -> None:
    """simulate_axial with the DSP form (linear force law) equals the ZOH loop of the harness.

    Bearing I's force is trimmed so that zero current holds the nominal gap (the linearised
    plant has no static force offset; the bundled fan needs 0.3 A there).
    """
    net = Results(fan)["budget"].net_force_zero_current
    b = fan.passive_bearings[0]
    assert b.stated is not None
    stated = dataclasses.replace(b.stated, axial_force=b.stated.axial_force - net)
    trimmed = dataclasses.replace(b, stated=stated)
    fan = dataclasses.replace(fan, passive_bearings=(trimmed, *fan.passive_bearings[1:]))
    results = Results(fan)
    amp = integrator.amplifier(fan)
    plant_c = sampled.simulated_plant(fan, results, amp)
    dt = 1.0 / fan.controller.sample_rate
    plant = sampled_loop.zoh(plant_c, dt)
    form = sampled.dsp_for(fan, results)
    g0 = fan.active_bearing.nominal_gap
    gt = g0 + OFFSET
    resp = integrator.simulate_axial(
        integrator.axial_dynamics(fan, results), integrator.pull_law(fan.active_bearing, "linear"),
        form.linear(), amp, start_gap=gt, target_gap=g0, time_constant=0.0,
        duration=N_STEPS * dt, dsp=form)
    y0 = np.zeros(plant.order)
    y0[plant.order - 2] = gt - g0
    # simulate_axial's reference starts at the start gap (a step from t > 0)
    reference = np.zeros(N_STEPS)
    reference[0] = OFFSET
    ref = _closed_loop_python(form, plant, y0, N_STEPS, reference)
    # the linear force law's z = g - z0 moves like the linearised plant; RK4 sub-steps of the
    # rotor and coil against the exact ZOH map differ by about 4e-6 of the offset (measured):
    # 1e-5 of it, and 1e-4 of the 3 A limit on the command, would catch any algorithmic difference
    assert np.allclose(resp.gap - g0, ref[:, 0], rtol=0, atol=1e-5 * OFFSET)
    # current_command is the demand before the DSP's clip; what it wrote is the clipped one
    written = np.clip(resp.current_command, -3.0, 3.0)
    assert np.allclose(written, ref[:, 1], rtol=0, atol=1e-4 * 3.0)
    assert np.sum(np.abs(resp.current_command) > 3.0) >= 15  # saturating


def test_anti_windup_holds_the_integrator(results: Results) -> None:
    form = dsp.dsp_form(results["controller"].discrete, current_limit=3.0, delay=0)
    aw = dsp.DspController(form)
    plain = dsp.DspController(dataclasses.replace(form, current_limit=1e30))
    for _ in range(2000):  # a constant 0.3 mm error held by a stop
        aw.step(3e-4)
        plain.step(3e-4)
    assert abs(aw.xi) < 1e-2 * abs(plain.xi)


def test_given_controller_exports(fan: Design, tmp_path: Path) -> None:
    g = GivenController(form="pid", kp=-2e4, ki=-1e5, kd=-60.0, tf=8e-5)
    d = dataclasses.replace(fan, controller=dataclasses.replace(fan.controller, type="pid", given=g))
    c = Results(d)["controller"]
    header = export.c_header(c, name="pid_axial", current_limit=3.0, delay=1)
    (tmp_path / "pid_axial.h").write_text(header, encoding="utf-8")
    main = ('#include "pid_axial.h"\nint main(void)\n{\n    pid_axial_state s;\n'
            "    pid_axial_init(&s);\n    return pid_axial_step(&s, 1e-6) > 0 ? 0 : 1;\n}\n")
    (tmp_path / "m.c").write_text(main, encoding="utf-8")
    subprocess.run([_cc(), "-std=c99", "-Wall", "-Wextra", "-Werror", "-o", str(tmp_path / "m"),
                    str(tmp_path / "m.c")], check=True, capture_output=True)
    doc = export.controller_export(c, current_limit=3.0, delay=1)
    assert doc["sign_convention"].startswith("u = -K y")
    assert doc["dsp"]["has_integrator"]
