"""The sampled loop the gates judge, against an independent python-control computation.

Independent reference: python-control's ``c2d`` (ZOH for the plant, Tustin for the
continuous controller), the delay as the transfer function ``z^-d``, ``feedback`` for the
closed-loop poles and ``stability_margins`` on the discretised loop. Tolerance 1 %
(the issue's), far above the rounding of either computation.
"""

from __future__ import annotations

import dataclasses
import math

import control as ct
import numpy as np
import pytest
import scipy.linalg

from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.control import lqg, ltr, sampled_loop
from ambdesign.lti import StateSpace
from ambdesign.model import Design
from loop_reference import continuous_margins, sampled_verdict


@pytest.fixture(scope="module")
def fan(fan_design: Design) -> Design:
    """The bundled spec (conftest's session fixture)."""
    return fan_design


def _with(design: Design, **controller: object) -> Design:
    return dataclasses.replace(design, controller=dataclasses.replace(design.controller, **controller))


def _independent(plant: StateSpace, K: StateSpace, fs: float, delay: int,
                 prewarp: float | None = None) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """(radius, gain margins, phase margins [deg], phase crossovers [rad/s]) by python-control."""
    T = 1.0 / fs
    Gd = ct.c2d(ct.ss(plant.A, plant.B, plant.C, plant.D), T, "zoh")
    Kd = ct.c2d(ct.ss(K.A, K.B, K.C, K.D), T, "tustin", prewarp_frequency=prewarp)
    L = ct.ss2tf(Gd) * ct.ss2tf(Kd)
    Lss = Gd * Kd
    if delay:
        L = L * ct.tf([1], [1] + [0] * delay, T)
        Lss = Lss * ct.ss(np.eye(delay, k=-1), np.eye(delay, 1), np.eye(1, delay, delay - 1),
                          np.zeros((1, 1)), T)
    # closed-loop poles from the state-space feedback (eigenvalues, no polynomial roots)
    radius = float(np.max(np.abs(ct.poles(ct.feedback(Lss, 1)))))
    gm, pm, _, _, wp, _ = ct.stability_margins(L, returnall=True)
    return radius, np.atleast_1d(gm), np.atleast_1d(pm), np.atleast_1d(wp)


def _bracket(gm: np.ndarray) -> tuple[float, float]:
    """The stable interval around gain 1 from python-control's list of gain margins."""
    up = gm[gm > 1.0]
    low = gm[(gm < 1.0) & (gm > 1e-3)]  # a crossing at DC (the integrator) is not an edge
    return (float(low.max()) if low.size else 0.0), (float(up.min()) if up.size else math.inf)


@pytest.mark.parametrize("delay", [0, 1, 2])
def test_fan_sampled_loop_matches_python_control(fan: Design, delay: int) -> None:
    design = _with(fan, delay=delay)
    results = Results(design)
    s, c = results["sampled_loop"], results["controller"]
    radius, gm, pm, _ = _independent(s.plant, c.controller, c.sample_rate, delay)
    assert s.radius == pytest.approx(radius, rel=1e-6)
    assert s.stable
    assert radius < 1
    low, up = _bracket(gm)
    # stability_margins goes through polynomial coefficients: 1 % is what it supports
    assert s.gain_margin_lower == pytest.approx(low, rel=0.01)
    assert s.gain_margin_upper == pytest.approx(up, rel=0.01)
    assert math.degrees(s.phase_margin) == pytest.approx(float(np.min(pm)), rel=0.01)
    # crossings refined by brentq on python-control's state-space response agree to ~1e-11
    # (measured); 1e-8 is what the exact response supports, where 1 % would hide a crossing
    # taken from the wrong bracket or a grid one point short
    _, radius2, low2, up2, pm2 = sampled_verdict(ct.ss(*_m(s.plant)), ct.ss(*_m(c.controller)),
                                                 c.sample_rate, delay)
    assert s.radius == pytest.approx(radius2, rel=1e-9)
    assert s.gain_margin_lower == pytest.approx(low2, rel=1e-8)
    assert s.gain_margin_upper == pytest.approx(up2, rel=1e-8)
    assert s.phase_margin == pytest.approx(pm2, rel=1e-8)


def test_fan_sampled_figures_beside_continuous(fan: Design) -> None:
    """The issue's figures: upper GM about x7.0 sampled without delay, x4.1 with one sample."""
    r0 = Results(_with(fan, delay=0))["sampled_loop"]
    r1 = Results(fan)["sampled_loop"]
    assert fan.controller.delay == 1  # the default: a DSP writes the command at the next interrupt
    assert r0.gain_margin_upper == pytest.approx(7.0, rel=0.01)
    assert r1.gain_margin_upper == pytest.approx(4.1, rel=0.01)
    # the continuous figures stand beside them, unchanged (docs/validation.md)
    assert r1.continuous["gain_margin_upper"] == pytest.approx(14.85, rel=1e-3)
    assert math.degrees(r1.continuous["phase_margin"]) == pytest.approx(55.0, abs=0.05)
    # one more sample of delay costs phase: w_c T rad at the crossover (Franklin et al., sec. 5.5)
    extra = 2 * math.pi * r1.crossover / fan.controller.sample_rate
    assert r0.phase_margin - r1.phase_margin == pytest.approx(extra, rel=0.05)
    # delay margin = PM / w_c on the sampled loop
    assert r1.delay_margin == pytest.approx(r1.phase_margin / (2 * math.pi * r1.crossover), rel=1e-9)


def test_peak_sensitivity_is_refined_on_the_unit_circle(fan: Design) -> None:
    s = Results(fan)["sampled_loop"]
    w = np.linspace(1.0, math.pi * s.sample_rate, 400_001)
    T = 1.0 / s.sample_rate
    z = np.exp(1j * w * T)
    K = Results(fan)["controller"].discrete
    Gd = sampled_loop.zoh(s.plant, T)
    L = Gd.evaluate(z) * K.evaluate(z) * z ** (-s.delay)
    dense = np.abs(1 / (1 + L)).max()
    assert s.peak_sensitivity == pytest.approx(dense, rel=1e-6)
    assert s.peak_sensitivity >= 1.0  # an open-loop unstable plant: Bode's integral


def test_loop_plant_counts_the_coil_lag_once(fan: Design) -> None:
    """Identified eq. 10 already holds the 942 rad/s pole (R/L = 2 ohm / 2.12 mH = 943 rad/s)."""
    results = Results(fan)
    plant, note = sampled_loop.loop_plant(fan, results)
    assert plant is results["plant"].nominal
    assert plant.order == 3
    r = fan.active_bearing.coil_resistance / fan.active_bearing.coil_inductance
    assert np.min(np.abs(plant.poles() + r)) < 0.01 * r
    assert "not added again" in note
    physics = dataclasses.replace(fan, plant=dataclasses.replace(fan.plant, source="physics"))
    pres = Results(physics)
    pp, pnote = sampled_loop.loop_plant(physics, pres)
    assert pp.order == pres["plant"].physics.order + 1
    assert np.min(np.abs(pp.poles() + r)) < 1e-9 * r
    assert "coil" in pnote


def test_physics_plant_with_voltage_drive_passes_like_the_simulation(fan: Design) -> None:
    """Designed on eq. 8 behind the coil's L/R, run behind it: the gates pass, the sim's loop agrees."""
    physics = dataclasses.replace(fan, plant=dataclasses.replace(fan.plant, source="physics"))
    assert physics.active_bearing.current_loop_bandwidth == 0
    results = Results(physics)
    s = results["sampled_loop"]
    from ambdesign.timedomain import sampled

    amp = __import__("ambdesign.timedomain.integrator", fromlist=["amplifier"]).amplifier(physics)
    K = sampled.controller_for(physics, results)
    rho_sim = sampled.sampled_loop_radius(sampled.simulated_plant(physics, results, amp), K)
    assert s.radius == pytest.approx(rho_sim, rel=1e-9)
    assert s.radius < 1
    # the design plant is the simulated one: the controller was designed on the loop that runs
    assert results["controller"].plant is s.plant
    verdicts = {g.id: g.passed for g in gates.evaluate(physics, results)}
    for gid in ("closed-loop-stable", "gain-margin", "phase-margin", "delay-margin", "peak-sensitivity"):
        assert verdicts[gid], gid


def test_wide_bandwidth_fails_with_a_remedy(fan: Design) -> None:
    """2 kHz at 10 kHz: the exported Tustin controller destabilises the ZOH plant."""
    design = _with(fan, bandwidth=2000.0)
    results = Results(design)
    s, c = results["sampled_loop"], results["controller"]
    radius, *_ = _independent(s.plant, c.controller, c.sample_rate, 1)
    assert s.radius == pytest.approx(radius, rel=1e-6)
    assert radius > 1
    g = {x.id: x for x in gates.evaluate(design, results)}
    assert not g["closed-loop-stable"].passed
    text = g["closed-loop-stable"].explanation
    assert "2000 Hz" in text
    assert "10 kHz" in text
    assert "would pass" in text
    # the remedy is true: the same controller at the suggested rate is stable with the margins
    assert s.passing_sample_rate is not None
    fs = s.passing_sample_rate
    r2, *_ = _independent(s.plant, c.controller, fs, 1)
    assert r2 < 1
    # the default margins hold there, with every crossing refined (no 0.1 % slack of a grid reading)
    assert sampled_verdict(ct.ss(*_m(s.plant)), ct.ss(*_m(c.controller)), fs, 1)[0]
    assert s.passing_bandwidth is not None
    assert s.passing_bandwidth < 2000


@pytest.mark.parametrize("bandwidth", [600.0, 1000.0])
def test_wide_bandwidth_margins_come_from_crossings(fan: Design, bandwidth: float) -> None:
    """Above 500 Hz the upper margin was `inf` (crossing beyond the grid): now it is found."""
    c = Results(_with(fan, bandwidth=bandwidth))["controller"]
    L = ct.ss(*_m(c.plant)) * ct.ss(*_m(c.controller))
    # every crossing bracketed on a dense grid and refined by brentq on python-control's
    # response (a grid reading supported only the 1 % used before): the two realisations of
    # these wide-band LTR loops agree to 3e-8 on the lower margin (measured), so 1e-6
    low, up, pm = continuous_margins(L, np.geomspace(0.1, 1e7, 40_000))
    assert math.isfinite(c.gain_margin_upper)
    assert c.gain_margin_upper == pytest.approx(up, rel=1e-6)
    assert c.gain_margin_lower == pytest.approx(low, rel=1e-6)
    assert c.phase_margin == pytest.approx(pm, rel=1e-6)
    assert c.peak_sensitivity >= 1.0


def _m(K: StateSpace) -> tuple[np.ndarray, ...]:
    return K.A, K.B, K.C, K.D


def test_extreme_recovery_is_numerically_unreliable(fan: Design) -> None:
    design = _with(fan, recovery=1e45)
    results = Results(design)
    g = {x.id: x for x in gates.evaluate(design, results)}
    assert not g["numerical-validity"].passed
    assert "NUMERICALLY UNRELIABLE" in g["numerical-validity"].explanation
    assert "condition" in g["numerical-validity"].explanation
    nominal = {x.id: x for x in gates.evaluate(fan, Results(fan))}
    assert nominal["numerical-validity"].passed


def test_expm_matches_scipy() -> None:
    rng = np.random.default_rng(3)
    for scale in (1e-3, 1.0, 50.0, 300.0):
        M = rng.standard_normal((4, 5, 5)) * scale / 5
        ours = sampled_loop.expm(M)
        ref = np.stack([scipy.linalg.expm(m) for m in M])
        assert np.allclose(ours, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


def test_out_of_range_options_are_design_errors(fan: Design) -> None:
    from ambdesign.errors import DesignError

    G = Results(fan)["controller"].plant
    f = lqg.design_frequencies(fan)
    for bad in (math.inf, math.nan, 6000.0):
        with pytest.raises(DesignError, match="bandwidth"):
            ltr.ltr_design(G, bandwidth=bad, sample_rate=1e4, frequency=f)
    with pytest.raises(DesignError, match="recovery"):
        ltr.ltr_design(G, bandwidth=50, sample_rate=1e4, frequency=f, recovery=math.inf)


def test_sweep_never_calls_stable_what_python_control_finds_unstable(fan: Design) -> None:
    """Bandwidths from 10 Hz to 3 kHz straddle the sampled loop's stability edge at 10 kHz."""
    from ambdesign.control import robust
    from ambdesign.control.loop import balance_stack

    results = Results(fan)
    plant = results["controller"].plant
    error = robust.modelling_error(fan, plant, results["frf"])
    assert error is not None
    bands = np.geomspace(10.0, 3000.0, 14)
    grid = lqg.design_frequencies(fan)
    settings = robust.sampled_settings(fan, results)
    sweep = robust.evaluate_bandwidths(plant, error, bands, grid=grid, sampled=settings)
    assert sweep.sampled is not None
    A, B, C, _ = lqg.batch_designs(lqg.augment(plant), bands, grid=grid, recovery=None,
                                   recovery_error=fan.controller.recovery_error)
    A, B, C = balance_stack(A, B, C)
    independent = np.array([
        _independent(settings.plant, StateSpace(A[i], B[i], C[i], np.zeros((1, 1))),
                     fan.controller.sample_rate, fan.controller.delay)[0]
        for i in range(bands.size)])
    assert np.any(independent > 1)
    assert np.any(independent < 1)
    assert not np.any(sweep.stable & (independent >= 1))
    assert np.array_equal(sweep.sampled.radius < 1, independent < 1)
    assert sweep.sampled.radius == pytest.approx(independent, rel=1e-6)
    # the chosen 50 Hz design's sweep figures are the analysis's
    one = robust.evaluate_bandwidths(plant, error, np.array([50.0]), grid=grid, sampled=settings)
    s = results["sampled_loop"]
    assert one.sampled is not None
    assert one.sampled.radius[0] == pytest.approx(s.radius, rel=1e-9)
    assert one.sampled.phase_margin[0] == pytest.approx(s.phase_margin, rel=1e-6)


def test_largest_of_run() -> None:
    b = np.arange(1.0, 8.0)
    assert robust_largest(b, [False, True, True, False, True, False, False]) == 3.0
    assert robust_largest(b, [True] * 7) == 7.0
    assert robust_largest(b, [False] * 7) is None


def robust_largest(b: np.ndarray, passed: list[bool]) -> float | None:
    from ambdesign.control.robust import largest_of_run

    return largest_of_run(b, np.array(passed))
