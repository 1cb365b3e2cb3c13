"""A given controller (``controller.type: pid | tf | ss``) through every control gate.

Reference: python-control builds the same PID (``tf``), discretises it (``c2d`` Tustin),
closes the ZOH-sampled loop with the delay and reads ``stability_margins``; 1 %.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import control as ct
import numpy as np
import pytest

from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.control import given
from ambdesign.errors import SpecError
from ambdesign.lti import StateSpace
from ambdesign.model import Design, GivenController
from loop_reference import sampled_verdict

#: A PD with integral action and a 2 kHz derivative filter that stabilises eq. 10 (found by
#: hand: its continuous phase margin is 30 deg, the sampled loop's much less).
PID = GivenController(form="pid", kp=-2.0e4, ki=-1.0e5, kd=-60.0, tf=1 / (2 * math.pi * 2000))


def _given(design: Design, g: GivenController) -> Design:
    return dataclasses.replace(
        design, controller=dataclasses.replace(design.controller, type=g.form, given=g))


def _pc_pid(g: GivenController) -> ct.TransferFunction:
    s = ct.tf("s")
    return g.kp + g.ki / s + g.kd * s / (g.tf * s + 1)


def test_pid_realisation_matches_its_transfer_function() -> None:
    K = given.pid_state_space(PID.kp, PID.ki, PID.kd, PID.tf)
    w = np.geomspace(1, 1e5, 50)
    assert np.allclose(K.evaluate(1j * w), _pc_pid(PID)(1j * w), rtol=1e-12)


def test_given_pid_sampled_loop_matches_python_control(fan_design: Design) -> None:
    design = _given(fan_design, PID)
    r = Results(design)
    s, c = r["sampled_loop"], r["controller"]
    T = 1.0 / design.controller.sample_rate
    P = s.plant
    Gd = ct.c2d(ct.ss(P.A, P.B, P.C, P.D), T, "zoh")
    Kd = ct.c2d(_pc_pid(PID), T, "tustin")
    L = ct.ss2tf(Gd) * Kd * ct.tf([1], [1, 0], T)
    cl = ct.feedback(ct.ss(L), 1)
    assert s.radius == pytest.approx(float(np.max(np.abs(ct.poles(cl)))), rel=1e-5)
    # stability_margins warns (polynomial method inaccurate) on this loop: its crossings are
    # refined by brentq on python-control's response instead (loop_reference.sampled_verdict),
    # which the exact response supports to ~1e-11: 1e-8, not the 1 % of a dense grid reading
    _, radius, low, up, pm = sampled_verdict(ct.ss(P.A, P.B, P.C, P.D), _pc_pid(PID), 1 / T,
                                             design.controller.delay)
    assert s.radius == pytest.approx(radius, rel=1e-9)
    assert s.gain_margin_upper == pytest.approx(up, rel=1e-8)
    assert s.gain_margin_lower == pytest.approx(low, rel=1e-8)
    assert s.phase_margin == pytest.approx(pm, rel=1e-8)
    # continuous figures beside: python-control on G K
    # python-control's stability_margins warns on this continuous loop (its polynomial method
    # is inaccurate here): read the phase margin off its dense frequency response instead
    Lc = ct.ss(c.plant.A, c.plant.B, c.plant.C, c.plant.D) * _pc_pid(PID)
    w = np.geomspace(1.0, 1e6, 200_000)
    resp = np.asarray(Lc(1j * w)).ravel()
    g = np.log(np.abs(resp))
    ic = np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))
    pmc = np.degrees(np.angle(-resp[ic])).min()
    assert c.phase_margin_deg == pytest.approx(pmc, rel=0.01)


def test_continuous_passes_where_the_sampled_loop_fails(fan_design: Design) -> None:
    design = _given(fan_design, PID)
    r = Results(design)
    g = {x.id: x for x in gates.evaluate(design, r)}
    # no recovery and no separation principle for a given controller: reported as not run
    assert g["recovery-error"].not_run is not None
    assert g["numerical-validity"].not_run is not None
    # the reason names the cause, not the generic "does not apply"
    assert "no loop-transfer recovery" in g["recovery-error"].not_run
    assert "no LQG regulator and filter" in g["numerical-validity"].not_run
    assert r["controller"].phase_margin_deg >= 30.0  # continuous: would pass
    assert not g["phase-margin"].passed  # the loop that runs does not
    assert "continuous loop 30" in g["phase-margin"].explanation
    assert g["robust-stability"].explanation.startswith("for the given controller")


def test_discrete_given_equals_its_continuous_origin(fan_design: Design) -> None:
    """A discrete tf given as the Tustin map of the PID: same sampled loop, same continuous figures."""
    T = 1.0 / fan_design.controller.sample_rate
    Kd = ct.c2d(_pc_pid(PID), T, "tustin")
    num = tuple(float(x) for x in np.ravel(Kd.num[0][0]))
    den = tuple(float(x) for x in np.ravel(Kd.den[0][0]))
    dtf = GivenController(form="tf", domain="discrete", num=num, den=den)
    a = Results(_given(fan_design, PID))
    b = Results(_given(fan_design, dtf))
    assert b["controller"].discretisation == "given"
    assert b["sampled_loop"].radius == pytest.approx(a["sampled_loop"].radius, rel=1e-9)
    assert b["sampled_loop"].phase_margin == pytest.approx(a["sampled_loop"].phase_margin, rel=1e-6)
    # the inverse Tustin map recovers the PID's continuous figures
    assert b["controller"].phase_margin == pytest.approx(a["controller"].phase_margin, rel=1e-6)
    assert b["controller"].crossover == pytest.approx(a["controller"].crossover, rel=1e-6)


def test_given_ss_is_the_ltr_controller(fan_design: Design) -> None:
    """The LTR design's own matrices given back as ss: every control gate value is the same."""
    r0 = Results(fan_design)
    K: StateSpace = r0["controller"].controller
    ss = GivenController(form="ss", A=tuple(map(tuple, K.A)), B=tuple(map(tuple, K.B)),
                         C=tuple(map(tuple, K.C)), D=tuple(map(tuple, K.D)))
    design = _given(fan_design, ss)
    r1 = Results(design)
    ids = ("closed-loop-stable", "gain-margin", "phase-margin", "delay-margin", "peak-sensitivity",
           "robust-stability")
    g0 = {x.id: x.value for x in gates.evaluate(fan_design, r0, only=set(ids))}
    g1 = {x.id: x.value for x in gates.evaluate(design, r1, only=set(ids))}
    for k in ids:
        assert g1[k] == pytest.approx(g0[k], rel=1e-6), k


def test_spec_given_controller_and_its_errors(tmp_path: Path) -> None:
    from ambdesign.spec import bundled_spec_path, load_spec_text

    text = bundled_spec_path().read_text(encoding="utf-8")
    base = bundled_spec_path().parent
    pid = text.replace("  bandwidth: 50 Hz", "  type: pid\n  kp: -20000\n  ki: -1e5\n  kd: -60\n  tf: 80 us")
    d = load_spec_text(pid, base=base)
    assert d.controller.type == "pid"
    assert d.controller.given is not None
    assert d.controller.given.tf == pytest.approx(80e-6)
    bad = text.replace("  bandwidth: 50 Hz", "  type: pid\n  kp: -20000\n  kd: -60")
    with pytest.raises(SpecError, match="derivative filter"):
        load_spec_text(bad, base=base)
    bad_ss = text.replace(
        "  bandwidth: 50 Hz", "  type: ss\n  A: [[0, 1]]\n  B: [[1]]\n  C: [[1]]\n  D: [[0]]")
    with pytest.raises(SpecError, match="SISO state space"):
        load_spec_text(bad_ss, base=base)
    no_bw = text.replace("  bandwidth: 50 Hz", "")
    with pytest.raises(SpecError, match="bandwidth"):
        load_spec_text(no_bw, base=base)


def test_given_controller_simulates(fan_design: Design) -> None:
    from ambdesign.timedomain import liftoff

    design = _given(fan_design, PID)
    r = Results(design)
    res = liftoff.liftoff(design, r, duration=0.05)
    assert res.mode == "discrete"
    assert res.time.size == 500
