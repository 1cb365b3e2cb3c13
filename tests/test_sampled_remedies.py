"""Failing sampled loops: their gates, and every remedy applied and judged again independently.

Independent reference (:func:`loop_reference.sampled_verdict`): python-control's
``c2d`` (ZOH plant; Tustin controller, prewarped with ``prewarp_frequency`` [rad/s]
when the design prewarps), the delay as the transfer function ``z^-d``, the
closed-loop poles of ``feedback``, and every crossing refined by scipy's ``brentq``
on python-control's response. None of ambdesign's discretisation, delay line,
search grid or crossing refinement is used on that side.

Tolerances: the two computations agree to about 1e-11 on the margins and 1e-12 on
the spectral radius of these loops (measured), so the gate values are compared at
1e-8, where a 1 % tolerance would let a margin taken at the wrong edge, a decay rate
divided instead of multiplied, or a prewarp frequency in the wrong unit through.
A remedy is applied as the user would read it: the printed sample rate (three
digits) must pass and a rate 0.1 % below the found one must fail (the search
bisects to 0.07 %); the printed bandwidth, designed afresh, must pass and the next
bandwidth of the search grid above the found one must fail.
"""

from __future__ import annotations

import dataclasses
import math
import re

import control as ct
import numpy as np
import pytest

from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.control import loop as loop_mod
from ambdesign.lti import StateSpace
from ambdesign.model import Design, GateConfig, GivenController
from loop_reference import sampled_verdict

#: Failing loops of the fan: below the rate the LTR design needs (plain and prewarped Tustin)
#: and a 2 kHz bandwidth at 10 kHz (unstable).
FAILING = [
    {"sample_rate": 2500.0},
    {"sample_rate": 3000.0, "prewarp": True},
    {"bandwidth": 2000.0},
    {"bandwidth": 2000.0, "prewarp": True},
]


def _with(design: Design, **controller: object) -> Design:
    return dataclasses.replace(design, controller=dataclasses.replace(design.controller, **controller))


def _ss(K: StateSpace) -> ct.StateSpace:
    return ct.ss(K.A, K.B, K.C, K.D)


def _prewarp(c: object) -> float | None:
    """The design's prewarp frequency in rad/s (the result states it in Hz)."""
    f = getattr(c, "prewarp_frequency", None)
    return None if f is None else 2 * math.pi * f


def _failing_text(design: Design, results: Results) -> str:
    """The remedy as the tool words it (:meth:`SampledLoop.remedy`, which the failing gates and
    the report quote; how they quote it is theirs)."""
    g = {x.id: x for x in gates.evaluate(design, results)}
    failing = [x for i, x in g.items() if i in ("closed-loop-stable", "gain-margin", "phase-margin")
               and not x.passed]
    assert failing, "the case should fail a sampled-loop gate"
    return str(results["sampled_loop"].remedy())


@pytest.mark.parametrize("case", FAILING, ids=lambda c: "-".join(f"{k}={v}" for k, v in c.items()))
def test_printed_sample_rate_passes_and_just_below_fails(fan_design: Design, case: dict[str, object]) -> None:
    design = _with(fan_design, **case)
    r = Results(design)
    s, c = r["sampled_loop"], r["controller"]
    assert not sampled_verdict(_ss(s.plant), _ss(c.controller), s.sample_rate, s.delay,
                               prewarp=_prewarp(c))[0]  # the reference agrees it fails
    found = s.passing_sample_rate
    assert found is not None
    text = _failing_text(design, r)
    m = re.search(r"a sample rate of ([0-9.]+) kHz would pass", text) or re.search(
        r"a sample rate of ([0-9.]+) kHz or", text)
    assert m, text
    printed = float(m.group(1)) * 1e3
    assert found <= printed <= found * 1.01  # three digits, rounded up
    ok, *_ = sampled_verdict(_ss(s.plant), _ss(c.controller), printed, s.delay, prewarp=_prewarp(c))
    assert ok, f"the printed remedy {printed:g} Hz does not pass"
    assert sampled_verdict(_ss(s.plant), _ss(c.controller), found, s.delay, prewarp=_prewarp(c))[0]
    below, *_ = sampled_verdict(_ss(s.plant), _ss(c.controller), 0.999 * found, s.delay, prewarp=_prewarp(c))
    assert not below, "a rate 0.1 % below the reported lowest passes: the search kept the wrong edge"


@pytest.mark.parametrize("prewarp", [False, True])
def test_printed_bandwidth_passes_and_the_next_one_above_fails(fan_design: Design, prewarp: bool) -> None:
    design = _with(fan_design, bandwidth=2000.0, prewarp=prewarp)
    r = Results(design)
    s = r["sampled_loop"]
    found = s.passing_bandwidth
    assert found is not None
    m = re.search(r"a designated bandwidth of ([0-9.]+) Hz would pass", _failing_text(design, r))
    assert m
    printed = float(m.group(1))
    assert found * 0.99 <= printed <= found  # three digits, rounded down

    def verdict(bandwidth: float) -> bool:
        d = _with(design, bandwidth=bandwidth)
        rr = Results(d)
        c = rr["controller"]
        return sampled_verdict(_ss(rr["sampled_loop"].plant), _ss(c.controller), d.controller.sample_rate,
                               d.controller.delay, prewarp=_prewarp(c))[0]

    assert verdict(printed), f"the printed remedy {printed:g} Hz does not pass"
    # the search's grid (digital.passing_bandwidths): 39 geometric steps from min(sweep_from, top / 2)
    low = min(design.controller.sweep_from, 1000.0)
    step = (2000.0 / low) ** (1 / 39)
    assert not verdict(found * step), "the next bandwidth above the reported largest passes"


@pytest.mark.parametrize("rate", [2500.0, 3000.0, 7000.0, 8000.0, 10_000.0])
def test_gate_values_against_python_control(fan_design: Design, rate: float) -> None:
    """gain-margin takes the nearer edge, closed-loop-stable is ln|z| fs, phase-margin the smallest."""
    design = _with(fan_design, sample_rate=rate)
    r = Results(design)
    s, c = r["sampled_loop"], r["controller"]
    ok, radius, low, up, pm = sampled_verdict(_ss(s.plant), _ss(c.controller), rate, s.delay)
    only = {"closed-loop-stable", "gain-margin", "phase-margin", "delay-margin"}
    g = {x.id: x for x in gates.evaluate(design, r, only=only)}
    assert g["closed-loop-stable"].value == pytest.approx(math.log(radius) * rate, rel=1e-8)
    nearer = min(up, 1 / low)
    assert g["gain-margin"].value == pytest.approx(nearer, rel=1e-8)
    assert g["gain-margin"].passed == (nearer >= 2.0)
    assert g["phase-margin"].value == pytest.approx(pm, rel=1e-8)
    assert s.meets_defaults == ok
    assert g["delay-margin"].limit == pytest.approx(1.0 / rate, rel=1e-15)  # one more sample of delay
    if rate == 2500.0:  # the case (x1.10 and x2.06 today): the edges lie either side of 2,
        # so a gate taking the farther edge would pass this failing loop
        assert nearer < 2.0 <= max(up, 1 / low)
        assert not g["gain-margin"].passed


@pytest.mark.parametrize("delay", [2, 3])
def test_fan_with_two_and_three_samples_of_delay(fan_design: Design, delay: int) -> None:
    """Every closed-loop pole, and the margins, against python-control with z^-d as a transfer function."""
    design = _with(fan_design, delay=delay, sample_rate=20_000.0)
    r = Results(design)
    s, c = r["sampled_loop"], r["controller"]
    T = 1 / s.sample_rate
    L = (ct.c2d(_ss(s.plant), T, "zoh") * ct.c2d(_ss(c.controller), T, "tustin")
         * ct.ss(ct.tf([1.0], [1.0] + [0.0] * delay, T)))
    ref = np.asarray(ct.poles(ct.feedback(L, 1)))
    ours = np.asarray(s.closed_loop_poles)
    assert ours.size == ref.size
    # each reference pole has one of ours within 1e-7 (eigenvalues of two different realisations)
    dist = np.abs(ref[:, None] - ours[None, :])
    assert np.max(dist.min(axis=1)) < 1e-7
    assert np.max(dist.min(axis=0)) < 1e-7
    _, radius, low, up, pm = sampled_verdict(_ss(s.plant), _ss(c.controller), s.sample_rate, delay)
    assert s.radius == pytest.approx(radius, rel=1e-9)
    assert s.gain_margin_upper == pytest.approx(up, rel=1e-8)
    assert s.gain_margin_lower == pytest.approx(low, rel=1e-8)
    assert s.phase_margin == pytest.approx(pm, rel=1e-8)


def test_ltr_prewarped_controller_is_python_controls(fan_design: Design) -> None:
    c = Results(_with(fan_design, prewarp=True))["controller"]
    T = 1 / c.sample_rate
    ref = ct.c2d(_ss(c.controller), T, "tustin", prewarp_frequency=2 * math.pi * c.prewarp_frequency)
    z = np.exp(2j * np.pi * np.geomspace(1.0, 0.49 / T, 200) * T)
    np.testing.assert_allclose(c.discrete.evaluate(z), np.asarray(ref(z)).ravel(), rtol=1e-9)
    # and it differs from the plain map (the prewarp moves the response near the crossover)
    plain = loop_mod.tustin(c.controller, T)
    assert np.max(np.abs(plain.evaluate(z) / c.discrete.evaluate(z) - 1)) > 1e-3


def test_given_prewarped_controller_is_python_controls(fan_design: Design) -> None:
    pid = GivenController(form="pid", kp=-2.0e4, ki=-1.0e5, kd=-60.0, tf=1 / (2 * math.pi * 2000))
    design = dataclasses.replace(fan_design, controller=dataclasses.replace(
        fan_design.controller, type="pid", given=pid, prewarp=True))
    r = Results(design)
    c = r["controller"]
    assert c.discretisation == "tustin-prewarp"
    assert c.prewarp_frequency == pytest.approx(c.crossover, rel=1e-12)
    T = 1 / c.sample_rate
    s = ct.tf("s")
    K = pid.kp + pid.ki / s + pid.kd * s / (pid.tf * s + 1)
    ref = ct.c2d(K, T, "tustin", prewarp_frequency=2 * math.pi * c.crossover)
    z = np.exp(2j * np.pi * np.geomspace(1.0, 0.49 / T, 200) * T)
    np.testing.assert_allclose(c.discrete.evaluate(z), np.asarray(ref(z)).ravel(), rtol=1e-9)
    # the sampled loop the gates judge runs that controller
    _, radius, _, _, pm = sampled_verdict(_ss(r["sampled_loop"].plant), K, c.sample_rate,
                                             design.controller.delay, prewarp=2 * math.pi * c.crossover)
    assert r["sampled_loop"].radius == pytest.approx(radius, rel=1e-9)
    assert r["sampled_loop"].phase_margin == pytest.approx(pm, rel=1e-8)


def test_stable_loop_short_of_gain_margin_prints_a_checked_remedy(fan_design: Design) -> None:
    """The fan at a 500 Hz designated bandwidth: stable, gain margin x1.89 < x2 (measured: the sampled
    loop's upper edge). The gain-margin gate's sentence names the rate and bandwidth the loop's
    search found, and each as printed passes python-control's independent verdict; under a limit
    the search does not judge (x3, set by the spec) no remedy is printed."""
    design = _with(fan_design, bandwidth=500.0)
    r = Results(design)
    s, c = r["sampled_loop"], r["controller"]
    g = {x.id: x for x in gates.evaluate(design, r, only={"closed-loop-stable", "gain-margin"})}
    assert g["closed-loop-stable"].passed
    assert not g["gain-margin"].passed
    text = g["gain-margin"].explanation
    m = re.search(r"a sample rate of ([0-9.]+) kHz or a designated bandwidth of ([0-9.]+) Hz would pass",
                  text)
    assert m, text
    rate, band = float(m.group(1)) * 1e3, float(m.group(2))
    assert sampled_verdict(_ss(s.plant), _ss(c.controller), rate, s.delay)[0], f"{rate:g} Hz does not pass"
    d = _with(design, bandwidth=band)
    rr = Results(d)
    assert sampled_verdict(_ss(rr["sampled_loop"].plant), _ss(rr["controller"].controller),
                           d.controller.sample_rate, d.controller.delay)[0], f"{band:g} Hz does not pass"
    strict = dataclasses.replace(design, gates={"gain-margin": GateConfig(limit=3.0)})
    gm = gates.evaluate(strict, Results(strict), only={"gain-margin"})[0]
    assert not gm.passed
    assert "would pass" not in gm.explanation
    assert "no remedy the tool could check" in gm.explanation
