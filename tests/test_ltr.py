"""LQG/LTR design (ambdesign.control.ltr): Riccati solver, gains, recovery, margins, discretisation.

Tiers: closed forms (scalar Riccati), cross-checks against scipy and python-control on the
same matrices, invariants (exact 1/s target, recovery error falls with q, sign of G(0)),
the paper's structure (eq. 12: zeros on the stable plant poles), and the fan analysis.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ambdesign.control import loop, lqg, ltr, riccati
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace, feedback_negative, tf2ss

F = np.geomspace(1.0, 1e4, 2000)


def eq10(sign: float = 1.0) -> StateSpace:
    """Eq. 10, 10 (s/5027 + 1) / ((0.21 s^2 - 1e5)(s/942 + 1)) [m/A], times ``sign``."""
    num = sign * np.array([10 / 5027, 10.0])
    den = np.polymul([0.21, 0.0, -1e5], [1 / 942, 1.0])
    return tf2ss(num, den)


@pytest.fixture(scope="module")
def design50() -> ltr.LtrDesign:
    return ltr.ltr_design(eq10(), bandwidth=50.0, sample_rate=10e3, frequency=F)


# ----------------------------------------------------------------- Riccati


def test_scalar_care_closed_form() -> None:
    # a'p + pa - p^2 b^2 / r + q = 0  ->  p = r (a + sqrt(a^2 + b^2 q / r)) / b^2
    a, b, q, r = 3.0, 2.0, 5.0, 0.7
    p = riccati.solve_care(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]))
    assert p[0, 0] == pytest.approx(r * (a + math.sqrt(a * a + b * b * q / r)) / b**2, rel=1e-12)


def test_care_matches_scipy_on_random_systems() -> None:
    import scipy.linalg as sl

    rng = np.random.default_rng(1)
    for _ in range(20):
        n = int(rng.integers(2, 7))
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, 2))
        C = rng.standard_normal((2, n))
        Q = C.T @ C + 1e-3 * np.eye(n)
        R = np.diag(rng.uniform(0.5, 2.0, 2))
        ref = sl.solve_continuous_are(A, B, Q, R)
        got = riccati.solve_care(A, B, Q, R)
        assert np.allclose(got, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_care_batched_equals_one_by_one() -> None:
    aug = lqg.augment(eq10())
    q = np.array([1e16, 1e20, 1e24])
    batch = lqg.regulator_gain(aug, q)
    for i, qi in enumerate(q):
        assert np.allclose(batch[i], lqg.regulator_gain(aug, float(qi)), rtol=1e-12)


@pytest.mark.parametrize("q", [1e10, 1e16, 1e20, 1e24, 1e28])
def test_lqr_gain_equals_python_control(q: float) -> None:
    import control

    aug = lqg.augment(eq10())
    Q = q * aug.C.T @ aug.C
    K, _, _ = control.lqr(aug.A, aug.B, 0.5 * (Q + Q.T), np.eye(1))
    assert np.allclose(lqg.regulator_gain(aug, q), K, rtol=1e-7)


@pytest.mark.parametrize("bandwidth", [5.0, 50.0, 100.0, 500.0])
def test_kalman_gain_equals_python_control(bandwidth: float) -> None:
    import control

    aug = lqg.augment(eq10())
    mu = 1 / (2 * math.pi * bandwidth) ** 2
    L, _, _ = control.lqe(aug.A, aug.L, aug.C, np.eye(1), mu * np.eye(1))
    assert np.allclose(lqg.kalman_gain(aug, mu), L, rtol=1e-7)


# ----------------------------------------------------------------- augmentation and target


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_target_is_exactly_one_over_s(sign: float) -> None:
    aug = lqg.augment(eq10(sign))
    s = 1j * np.geomspace(0.1, 1e5, 50)
    target = StateSpace(aug.A, aug.L, aug.C, np.zeros((1, 1))).evaluate(s)
    assert np.allclose(target * s, 1.0, rtol=1e-9)
    assert aug.dc_gain == pytest.approx(sign * -1e-4, rel=1e-12)
    assert aug.unstable_poles.real == pytest.approx([math.sqrt(1e5 / 0.21)], rel=1e-9)


def test_augment_rejects_pole_at_origin_and_feedthrough() -> None:
    with pytest.raises(DesignError, match="pole at s = 0"):
        lqg.augment(tf2ss([1.0], [1.0, 1.0, 0.0]))
    with pytest.raises(DesignError, match="strictly proper"):
        lqg.augment(tf2ss([1.0, 2.0], [1.0, 1.0]))


def test_kalman_loop_crossover_near_estimate(design50: ltr.LtrDesign) -> None:
    # physics notes sec. 5: target crossover near 1/sqrt(mu) + 2p (here 270 Hz), not f_b
    assert design50.crossover_estimate == pytest.approx(
        (2 * math.pi * 50 + 2 * math.sqrt(1e5 / 0.21)) / (2 * math.pi), rel=1e-9
    )
    assert design50.target_crossover == pytest.approx(design50.crossover_estimate, rel=0.15)
    assert design50.target_crossover > 4 * design50.bandwidth


# ----------------------------------------------------------------- recovery


def test_recovery_error_falls_as_q_grows() -> None:
    aug = lqg.augment(eq10())
    H = lqg.kalman_gain(aug, np.array([1 / (2 * math.pi * 50) ** 2]))
    fc = lqg.target_crossover(aug, H, F)
    q = 10.0 ** np.arange(16, 31)
    err = lqg.recovery_errors(aug, lqg.regulator_gain(aug, q), np.repeat(H, q.size, 0), fc.repeat(q.size))
    assert np.all(np.diff(err) < 0)
    assert err[-1] < 0.02


def test_automatic_recovery_is_smallest_meeting_target(design50: ltr.LtrDesign) -> None:
    assert design50.recovery_automatic
    assert design50.recovery_error <= 0.1
    smaller = ltr.ltr_design(
        eq10(), bandwidth=50.0, sample_rate=10e3, frequency=F, recovery=design50.recovery / 10**0.05
    )
    assert smaller.recovery_error > 0.1


def test_recovered_loop_approaches_target_at_crossover() -> None:
    d = ltr.ltr_design(eq10(), bandwidth=50.0, sample_rate=10e3, frequency=F, recovery=1e30)
    i = np.argmin(np.abs(F - d.target_crossover))
    assert abs(d.loop[i] / d.target_loop[i] - 1) < 0.02


def test_non_minimum_phase_plant_warns() -> None:
    plant = tf2ss(np.polymul([-1 / 500, 1.0], [1e4]), np.polymul([1.0, 0.0, -1e4], [1 / 900, 1]))
    d = ltr.ltr_design(plant, bandwidth=20.0, sample_rate=10e3, frequency=F, recovery=1e20)
    assert d.nonminimum_phase
    assert any("non-minimum phase" in w for w in d.warnings)


# ----------------------------------------------------------------- the controller


def test_controller_is_k_lqg_over_s(design50: ltr.LtrDesign) -> None:
    aug = lqg.augment(eq10())
    F_ = aug.A - aug.B @ design50.regulator_gain - design50.kalman_gain @ aug.C
    k_lqg = StateSpace(F_, design50.kalman_gain, design50.regulator_gain, np.zeros((1, 1)))
    s = 2j * np.pi * np.array([3.0, 50.0, 300.0, 3000.0])
    assert np.allclose(design50.controller.evaluate(s), k_lqg.evaluate(s) / s, rtol=1e-9)
    assert design50.controller.order == eq10().order + 2


def test_closed_loop_stable_and_equals_python_control(design50: ltr.LtrDesign) -> None:
    import control

    assert design50.closed_loop_stable
    G = eq10()
    K = design50.controller
    cl = control.feedback(control.ss(G.A, G.B, G.C, G.D), control.ss(K.A, K.B, K.C, K.D))
    ref = np.sort_complex(np.linalg.eigvals(cl.A))
    assert np.allclose(np.sort_complex(design50.closed_loop_poles), ref, rtol=1e-6)
    assert np.all(ref.real < 0)


def test_paper_structure_zeros_on_stable_plant_poles(design50: ltr.LtrDesign) -> None:
    # eq. 12's pattern: the compensator cancels the stable plant pole (942) and the mirror of
    # the unstable one (690); its pole cancels the plant zero (5027).
    z = design50.controller_zeros
    for target in (-942.0, -math.sqrt(1e5 / 0.21)):
        assert np.min(np.abs(z - target)) < 1e-3 * abs(target)
    assert np.min(np.abs(design50.controller_poles + 5027.0)) < 1.0
    assert np.min(np.abs(design50.controller_poles)) < 1e-6  # the integrator


def test_tf_coefficients_equal_python_control(design50: ltr.LtrDesign) -> None:
    import control

    K = design50.controller
    tf = control.ss2tf(control.ss(K.A, K.B, K.C, K.D))
    den = np.asarray(tf.den[0][0])
    assert np.allclose(design50.controller_den, den / den[0], rtol=1e-6, atol=1e-9)
    assert len(design50.controller_num) == len(den) - 2  # relative degree 2: K_LQG / s
    s = 2j * np.pi * 123.0
    tf_val = np.polyval(design50.controller_num, s) / np.polyval(design50.controller_den, s)
    assert tf_val == pytest.approx(K.evaluate(np.array([s]))[0], rel=1e-6)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_either_sign_of_dc_gain_gives_the_same_loop(sign: float, design50: ltr.LtrDesign) -> None:
    d = ltr.ltr_design(eq10(sign), bandwidth=50.0, sample_rate=10e3, frequency=F)
    assert np.allclose(d.loop, design50.loop, rtol=1e-6)
    assert d.phase_margin == pytest.approx(design50.phase_margin, rel=1e-6)
    assert np.allclose(d.controller_response, sign * design50.controller_response, rtol=1e-6)


# ----------------------------------------------------------------- margins


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # inside control
def test_margins_match_python_control(design50: ltr.LtrDesign) -> None:
    import control

    G, K = eq10(), design50.controller
    loop = control.ss(G.A, G.B, G.C, G.D) * control.ss(K.A, K.B, K.C, K.D)
    _, pm, _, _, wpc, _ = control.stability_margins(loop)
    assert math.degrees(design50.phase_margin) == pytest.approx(pm, abs=0.2)
    assert 2 * math.pi * design50.crossover == pytest.approx(wpc, rel=2e-3)


def test_gain_margins_bound_the_stable_gain_range(design50: ltr.LtrDesign) -> None:
    G, K = eq10(), design50.controller

    def stable(k: float) -> bool:
        Kk = StateSpace(K.A, K.B, k * K.C, k * K.D)
        return bool(np.all(feedback_negative(G, Kk).poles().real < 0))

    up, low = design50.gain_margin_upper, design50.gain_margin_lower
    assert 1 < up < math.inf
    assert 0 < low < 1
    assert stable(up * 0.99)
    assert not stable(up * 1.01)
    assert stable(low * 1.01)
    assert not stable(low * 0.99)


def test_peak_sensitivities_and_zone(design50: ltr.LtrDesign) -> None:
    # refined around the grid maximum: never below it, and a 2000-point grid is within 1e-4 of it
    S = 1 / (1 + design50.loop)
    for refined, grid in ((design50.peak_sensitivity, np.abs(S).max()),
                          (design50.peak_complementary_sensitivity, np.abs(1 - S).max())):
        assert grid <= refined <= grid * (1 + 1e-4)
    dense = np.geomspace(0.5, 2.0, 20001) * design50.peak_sensitivity_frequency
    G, K = design50.plant, design50.controller
    s_dense = np.abs(1 / (1 + G.freqresp(dense) * K.freqresp(dense)))
    assert design50.peak_sensitivity == pytest.approx(s_dense.max(), rel=1e-8)
    assert design50.sensitivity_zone == "A"
    assert [loop.iso_zone(x) for x in (2.9, 3.5, 4.5, 5.5)] == ["A", "B", "C", "D"]
    assert loop.iso_zone(2.9, (2.5, 3.0, 3.5)) == "B"


# ----------------------------------------------------------------- discretisation


@pytest.mark.parametrize("prewarp", [None, 2 * math.pi * 230.0])
def test_tustin_equals_python_control(design50: ltr.LtrDesign, prewarp: float | None) -> None:
    import control

    K = design50.controller
    dt = 1e-4
    ours = loop.tustin(K, dt, prewarp_frequency=prewarp)
    ref = control.c2d(control.ss(K.A, K.B, K.C, K.D), dt, "tustin", prewarp_frequency=prewarp)
    f = np.array([1.0, 50.0, 230.0, 1000.0, 4000.0])
    ref_resp = np.array([ref(np.exp(2j * np.pi * x * dt)) for x in f]).ravel()
    assert np.allclose(ours.freqresp(f), ref_resp, rtol=1e-8)
    if prewarp is not None:
        f0 = prewarp / (2 * math.pi)
        assert ours.freqresp(np.array([f0]))[0] == pytest.approx(K.freqresp(np.array([f0]))[0], rel=1e-9)


def test_prewarp_above_nyquist_rejected(design50: ltr.LtrDesign) -> None:
    with pytest.raises(DesignError, match="Nyquist"):
        loop.tustin(design50.controller, 1e-4, prewarp_frequency=2 * math.pi * 6000)


def test_discrete_controller_stabilises_zoh_plant(design50: ltr.LtrDesign) -> None:
    import scipy.linalg as sl

    G = eq10()
    dt = design50.discrete.dt
    assert dt == pytest.approx(1e-4)
    n = G.order
    M = sl.expm(np.block([[G.A, G.B], [np.zeros((1, n + 1))]]) * dt)
    Gd = StateSpace(M[:n, :n], M[:n, n:], G.C, G.D, dt=dt)
    cl = feedback_negative(Gd, design50.discrete)
    assert np.max(np.abs(np.linalg.eigvals(cl.A))) < 1.0


# ----------------------------------------------------------------- the analysis


def test_fan_analysis(fan_design) -> None:  # type: ignore[no-untyped-def]
    from ambdesign.analyses import Results

    r = Results(fan_design)
    c = r["controller"]
    assert c.bandwidth == 50.0
    assert c.closed_loop_stable
    assert c.discretisation == "tustin"
    assert c.discrete.dt == pytest.approx(1 / fan_design.controller.sample_rate)
    d = c.to_dict()
    assert d["controller"]["A"]
    assert d["discrete"]["method"] == "tustin"
    pre = dataclasses.replace(fan_design, controller=dataclasses.replace(fan_design.controller, prewarp=True))
    cp = Results(pre)["controller"]
    assert cp.discretisation == "tustin-prewarp"
    assert cp.prewarp_frequency == pytest.approx(cp.crossover)


def test_sensitivity_zones_settable_in_the_spec(tmp_path, fan_path) -> None:  # type: ignore[no-untyped-def]
    import shutil

    from ambdesign import gates
    from ambdesign.analyses import Results
    from ambdesign.errors import SpecError
    from ambdesign.spec import load_spec

    text = fan_path.read_text()
    for data in fan_path.parent.glob("*.csv"):  # files the spec names, relative to it
        shutil.copy(data, tmp_path / data.name)
    spec = tmp_path / "zones.yaml"
    spec.write_text(
        text.replace(
            "  recovery_error: 0.1\n", "  recovery_error: 0.1\n  sensitivity_zones: [1.05, 1.5, 2.0]\n"
        )
    )
    design = load_spec(spec)
    assert design.controller.sensitivity_zones == (1.05, 1.5, 2.0)
    r = Results(design)
    assert r["controller"].sensitivity_zone == "B"  # max|S| = 1.105
    (g,) = gates.evaluate(design, r, only={"peak-sensitivity"})
    assert g.limit == 1.05
    assert not g.passed
    spec.write_text(
        text.replace("  recovery_error: 0.1\n", "  recovery_error: 0.1\n  sensitivity_zones: [4, 3, 5]\n")
    )
    with pytest.raises(SpecError, match="increasing sensitivity_zones"):
        load_spec(spec)


def test_design_modules_stay_light() -> None:
    import subprocess
    import sys

    code = (
        "import sys\nimport ambdesign.control.ltr, ambdesign.control.robust\n"
        "import ambdesign.control.frf_data, ambdesign.gates.control\n"
        "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    )
    mods = set(
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout.split()
    )
    assert not mods & {"scipy", "control", "matplotlib", "pint", "pydantic"}


def test_modal_frequency_response_equals_solves(design50: ltr.LtrDesign) -> None:
    for system in (eq10(), design50.controller, eq10(-1.0)):
        # 1e-9 near the integrator at low frequency: both are rounding-limited there
        assert np.allclose(loop.freqresp(system, F), system.freqresp(F), rtol=1e-7)
