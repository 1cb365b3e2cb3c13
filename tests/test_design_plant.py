"""The controller is designed on the loop that runs (issue 21): the coil in the physics design plant.

Independent references: the coil and eq. 8 built here as python-control
transfer functions from the spec's R, L, m, k_i and k_s + k_p
(``r / (s + r)`` times ``-k_i / (m s^2 - (k_s + k_p))``); the sampled loop
discretised by python-control (``c2d`` ZOH), closed with the exported
discrete controller and one sample of delay, its poles from ``feedback`` and
its decay from a time-domain simulation (``initial_response``). Tolerances:
1e-9 relative on frequency responses and pole magnitudes (one model, two
realisations), 1e-6 on the spectral radius (two ZOH computations).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import control as ct
import numpy as np
import pytest
from typer.testing import CliRunner

import ambdesign
from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.cli.app import app
from ambdesign.control import lqg, ltr, sampled_loop
from ambdesign.model import Design

runner = CliRunner()


@pytest.fixture(scope="module")
def physics(fan_design: Design) -> Design:
    """The bundled fan designed on eq. 8 (its coil: R = 2 ohm, L = 2.12 mH, voltage drive)."""
    return dataclasses.replace(fan_design, plant=dataclasses.replace(fan_design.plant, source="physics"))


def _reference_plant(design: Design, results: Results) -> ct.TransferFunction:
    """Coil lag times eq. 8, from the spec's numbers (python-control, not the project's code)."""
    a = design.active_bearing
    r = a.coil_resistance / a.coil_inductance + 2 * math.pi * a.current_loop_bandwidth
    p = results["plant"]
    k_i, k, m = p.current_gain, p.total_stiffness, design.rotor.mass
    return ct.tf([r], [1, r]) * ct.tf([-k_i], [m, 0, -k])


def test_physics_design_plant_holds_the_coil(physics: Design) -> None:
    results = Results(physics)
    p = results["plant"]
    ref = _reference_plant(physics, results)
    f = np.geomspace(1, 1e4, 60)
    np.testing.assert_allclose(p.nominal.freqresp(f), np.asarray(ref(2j * np.pi * f)).ravel(), rtol=1e-9)
    assert p.nominal.order == 3
    assert p.coil_rate == pytest.approx(2.0 / 2.12e-3, rel=1e-12)  # R / L, voltage-mode drive
    assert "coil" in p.nominal_note
    # the physics model itself stays eq. 8 (states z, z')
    assert p.physics.order == 2


def test_current_loop_bandwidth_moves_the_coil_pole(physics: Design) -> None:
    """A current loop w_a adds to R / L: r = w_a + R / L (L di/dt = R(i_c - i) + L w_a (i_c - i))."""
    a = dataclasses.replace(physics.active_bearing, current_loop_bandwidth=1000.0)
    design = dataclasses.replace(physics, active_bearing=a)
    p = Results(design)["plant"]
    r = 2 * math.pi * 1000.0 + 2.0 / 2.12e-3
    assert np.min(np.abs(p.nominal.poles() + r)) < 1e-9 * r


def test_to_control_is_the_plant_the_gates_use(fan_design: Design, physics: Design) -> None:
    """``ambdesign.plant(d).to_control()`` is the sampled loop's plant, for both sources."""
    f = np.geomspace(1, 5e3, 40)
    for design in (fan_design, physics):
        P = ambdesign.plant(design).to_control()
        s = ambdesign.results(design)["sampled_loop"]
        mine = np.asarray(P(2j * np.pi * f)).ravel()
        np.testing.assert_allclose(mine, s.plant.freqresp(f), rtol=1e-9)
        assert ambdesign.results(design)["controller"].plant is s.plant
    # the physics plant has the coil's pole at -R/L
    poles = ct.poles(ambdesign.plant(physics).to_control())
    assert np.min(np.abs(poles + 2.0 / 2.12e-3)) < 1e-6 * 943


def _sampled_reference(plant: ct.LTI, K: ambdesign.lti.StateSpace, delay: int) -> ct.StateSpace:
    """The closed loop u = -z^-d K_d y on the ZOH plant, by python-control."""
    T = K.dt
    Gd = ct.c2d(ct.ss(plant), T, "zoh")
    Kd = ct.ss(K.A, K.B, K.C, K.D, T)
    if delay:
        Kd = Kd * ct.ss(np.eye(delay, k=-1), np.eye(delay, 1), np.eye(1, delay, delay - 1),
                        np.zeros((1, 1)), T)
    return ct.feedback(Gd * Kd, 1)


def test_physics_design_is_stable_on_the_loop_that_runs(physics: Design) -> None:
    """The 50 Hz design on eq. 8 with the coil: python-control's sampled loop is stable and decays."""
    results = Results(physics)
    s, c = results["sampled_loop"], results["controller"]
    ref = _reference_plant(physics, results)
    # continuous loop on the plant that runs (python-control's feedback)
    K = ct.ss(c.controller.A, c.controller.B, c.controller.C, c.controller.D)
    assert np.all(ct.poles(ct.feedback(ct.ss(ref) * K, 1)).real < 0)
    closed = _sampled_reference(ref, c.discrete, physics.controller.delay)
    radius = float(np.max(np.abs(ct.poles(closed))))
    assert radius == pytest.approx(s.radius, rel=1e-6)
    assert radius < 1
    # time domain: from a disturbed state the sampled closed loop decays
    x0 = np.ones(closed.nstates)
    resp = ct.initial_response(closed, T=np.arange(0, 0.2, c.discrete.dt), X0=x0)
    y = np.abs(np.asarray(resp.outputs).ravel())
    assert np.max(y[-200:]) < 1e-3 * np.max(y)


def test_design_without_the_coil_would_fail_on_the_loop_that_runs(physics: Design) -> None:
    """The old design plant (eq. 8 alone) gives a controller the coil's lag destabilises (|z| > 1)."""
    results = Results(physics)
    p = results["plant"]
    c = physics.controller
    old = ltr.ltr_design(p.physics, bandwidth=c.bandwidth, sample_rate=c.sample_rate,
                         frequency=lqg.design_frequencies(physics), recovery_error=c.recovery_error)
    assert old.closed_loop_stable  # the continuous loop on the design plant looked fine
    closed = _sampled_reference(_reference_plant(physics, results), old.discrete, c.delay)
    assert float(np.max(np.abs(ct.poles(closed)))) > 1


def test_identified_design_unchanged(fan_design: Design) -> None:
    """Eq. 10 holds the coil already: the identified design plant is eq. 10 alone, not the coil again."""
    results = Results(fan_design)
    p = results["plant"]
    assert p.nominal is p.identified
    assert p.nominal.order == 3
    plant, note = sampled_loop.loop_plant(fan_design, results)
    assert plant is p.nominal
    assert "not added again" in note


def test_ltr_headline_is_the_gates_verdict(physics: Design, tmp_path: Path) -> None:
    """`ltr` opens and closes with the controller gates' verdict, PASS or FAIL, and its exit code."""
    from ambdesign.cli.control import CONTROL_GATES

    spec = tmp_path / "fan.yaml"
    assert runner.invoke(app, ["init", str(spec)]).exit_code == 0
    text = spec.read_text(encoding="utf-8")
    assert text.count("source: identified") == 1
    spec.write_text(text.replace("source: identified", "source: physics"), encoding="utf-8")
    ok = runner.invoke(app, ["ltr", str(spec)], terminal_width=400)
    assert ok.exit_code == 0, ok.output
    lines = [line for line in ok.output.splitlines() if line.strip()]
    assert lines[0].startswith("verdict: PASS")
    assert "eq. 8 behind the coil lag" in lines[0]
    assert lines[-1] == lines[0]
    bad = runner.invoke(app, ["ltr", str(spec), "--bandwidth", "3000"], terminal_width=400)
    assert bad.exit_code == 1, bad.output
    first = bad.output.splitlines()[0]
    assert first.startswith("verdict: FAIL")
    assert "UNSTABLE" in first
    # every error gate that fails is named in it, as the gates find them on the same design
    wide = dataclasses.replace(physics, controller=dataclasses.replace(physics.controller, bandwidth=3000.0))
    failing = [g.id for g in gates.evaluate(wide, Results(wide), only=set(CONTROL_GATES)) if g.blocking]
    assert "closed-loop-stable" in failing
    assert f"({', '.join(failing)})" in first
