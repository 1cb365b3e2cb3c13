"""Stiffness bounds: closed forms, limits and the paper's numbers (sec. 2)."""

from __future__ import annotations

import dataclasses
import math

import pytest

from ambdesign.analyses import Results
from ambdesign.model import Design
from ambdesign.rotor import bounds

RPM = 2 * math.pi / 60


# --- tier 3: published numbers ------------------------------------------------------------


def test_radial_resonance_free_bound_matches_paper(fan_fixed: Design) -> None:
    # Yeh (2015) sec. 2: "k_r has to be larger than 35,092 N/m" (printed to 1 N/m).
    assert bounds.radial_resonance_free_bound(fan_fixed.rotor) == pytest.approx(35_092, rel=1e-3)
    assert bounds.radial_resonance_free_bound(fan_fixed.rotor) == pytest.approx(
        35_091.93, abs=0.01
    )


def test_radial_unbalance_bound(fan_fixed: Design) -> None:
    # Paper: "raised to 47,000 N/m" (rounded); exact m W^2 (1 + e/X) = 47,023 N/m.
    b = bounds.radial_unbalance_bound(fan_fixed.rotor)
    assert b == pytest.approx(47_023, abs=1)
    assert b == pytest.approx(47_000, rel=1e-3)


def test_tilt_stability_bound(fan_fixed: Design) -> None:
    assert bounds.tilt_stability_bound(fan_fixed.rotor) == pytest.approx(0.0432, rel=2e-3)


def test_crossing_free_bounds_printed_inertia(fan_fixed: Design) -> None:
    fwd, bwd = bounds.tilt_crossing_free_bounds(fan_fixed.rotor)
    assert fwd == pytest.approx(28.1, rel=2e-3)
    assert bwd == pytest.approx(77.2, rel=1e-3)


def test_crossing_free_bound_paper_inertia(fan_fixed_ia_1p4e5: Design) -> None:
    # The paper's "55 N m/rad" follows from I_a = 1.4e-5 (physics notes sec. 2).
    _, bwd = bounds.tilt_crossing_free_bounds(fan_fixed_ia_1p4e5.rotor)
    assert bwd == pytest.approx(55.1, rel=1e-3)


def test_design_totals(fan_fixed: Design) -> None:
    t = Results(fan_fixed)["bearings"]
    assert t.radial_stiffness == pytest.approx(47_000)
    assert t.tilt_stiffness == pytest.approx(18.03)


@pytest.mark.parametrize(
    ("inertia", "fwd_rpm", "bwd_rpm"), [(1.4e-4, 3201.7, 1930.7), (1.4e-5, 2394.4, 2285.5)]
)
def test_crossing_speeds(
    fan_fixed: Design, inertia: float, fwd_rpm: float, bwd_rpm: float
) -> None:
    rotor = dataclasses.replace(fan_fixed.rotor, inertia_polar=inertia)
    fwd, bwd = bounds.tilt_crossings(rotor, 18.03)
    assert fwd is not None
    assert bwd is not None
    assert fwd / RPM == pytest.approx(fwd_rpm, abs=0.5)
    assert bwd / RPM == pytest.approx(bwd_rpm, abs=0.5)


# --- tier 1 and 2: closed forms and invariants ---------------------------------------------


def test_crossing_is_on_the_synchronous_line(fan_fixed: Design) -> None:
    rotor = fan_fixed.rotor
    fwd, bwd = bounds.tilt_crossings(rotor, 18.03)
    assert fwd is not None
    assert bwd is not None
    w_f, _ = bounds.tilt_whirl(rotor, 18.03, fwd)
    _, w_b = bounds.tilt_whirl(rotor, 18.03, bwd)
    assert w_f == pytest.approx(fwd, rel=1e-12)
    assert w_b == pytest.approx(bwd, rel=1e-12)


def test_crossing_free_bound_puts_crossing_at_rated(fan_fixed: Design) -> None:
    rotor = fan_fixed.rotor
    fwd_k, bwd_k = bounds.tilt_crossing_free_bounds(rotor)
    assert bounds.tilt_crossings(rotor, fwd_k)[0] == pytest.approx(rotor.rated_speed, rel=1e-12)
    assert bounds.tilt_crossings(rotor, bwd_k)[1] == pytest.approx(rotor.rated_speed, rel=1e-12)


def test_no_forward_crossing_for_disk_rotor(fan_fixed: Design) -> None:
    rotor = dataclasses.replace(fan_fixed.rotor, inertia_polar=4e-4)  # I_a > I_t
    assert bounds.tilt_crossing_free_bounds(rotor)[0] == 0.0
    assert bounds.tilt_crossings(rotor, 18.03)[0] is None


def test_zero_speed_whirl_is_the_non_spinning_frequency(fan_fixed: Design) -> None:
    rotor = fan_fixed.rotor
    w_f, w_b = bounds.tilt_whirl(rotor, 18.03, 0.0)
    expected = math.sqrt((18.03 - bounds.tilt_stability_bound(rotor)) / rotor.inertia_transverse)
    assert w_f == pytest.approx(expected, rel=1e-12)
    assert w_b == pytest.approx(expected, rel=1e-12)


def test_whirl_squares_satisfy_eq5(fan_fixed: Design) -> None:
    # eq. 5: the characteristic equation I_t^2 w^4 - (2 I_t K + I_a^2 W^2) w^2 + K^2 = 0.
    rotor = fan_fixed.rotor
    K = 18.03 - bounds.tilt_stability_bound(rotor)
    it, ia = rotor.inertia_transverse, rotor.inertia_polar
    for speed in (0.0, 100.0, 300.0, 600.0):
        for w in bounds.tilt_whirl(rotor, 18.03, speed):
            residual = it**2 * w**4 - (2 * it * K + (ia * speed) ** 2) * w**2 + K**2
            assert abs(residual) <= 1e-9 * K**2


def test_unbalance_bound_gives_the_limit_amplitude(fan_fixed: Design) -> None:
    rotor = fan_fixed.rotor
    k = bounds.radial_unbalance_bound(rotor)
    amp = bounds.unbalance_amplitude(rotor, k, rotor.rated_speed)
    assert amp == pytest.approx(rotor.vibration_limit, rel=1e-12)


def test_bounds_scale_with_speed_squared(fan_fixed: Design) -> None:
    r1 = fan_fixed.rotor
    r2 = dataclasses.replace(r1, rated_speed=2 * r1.rated_speed)
    assert bounds.radial_resonance_free_bound(r2) == pytest.approx(
        4 * bounds.radial_resonance_free_bound(r1)
    )
    mgl = bounds.tilt_stability_bound(r1)
    f1, b1 = bounds.tilt_crossing_free_bounds(r1)
    f2, b2 = bounds.tilt_crossing_free_bounds(r2)
    assert f2 - mgl == pytest.approx(4 * (f1 - mgl))
    assert b2 - mgl == pytest.approx(4 * (b1 - mgl))
