"""Clearance planes (ambdesign.rotor.clearance) and the gates that bind at them (issue 23).

Expected numbers come from the ring dimensions of the specs (the radial gaps
by subtraction), closed forms of the undamped rigid rotor (Yeh 2015 eq. 1-4:
``m e W^2 / (k_r - m W^2)`` and ``m e L W^2 / (K - (I_t - I_a) W^2)``) and the
fixed-point model being the free one with ``L = 0`` and ``sum k_i z_i = 0``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from tests.conftest import FAN, ROOT, UNSTABLE

from ambdesign.analyses import Results
from ambdesign.gates import evaluate
from ambdesign.model import Clearance, Design, PassiveBearing, Ring, RunUp, StatedBearingProperties
from ambdesign.rotor.campbell import speed_grid
from ambdesign.rotor.clearance import bearing_clearances, clearances, ring_gap
from ambdesign.spec import load_spec

HEAVY = ROOT / "tests" / "data" / "heavy_rings.yaml"


def _rotor(design: Design, **kw: object) -> Design:
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, **kw))


# --- where the rotor can touch -------------------------------------------------------------------


def test_an_axially_facing_pair_adds_no_clearance() -> None:
    """Bearing I of the fan (Fig. 5): two rings of equal radii 2 mm apart axially."""
    fan = load_spec(FAN)
    bearing_i = fan.passive_bearings[0]
    (rotor,), (stator,) = bearing_i.rotor_rings, bearing_i.stator_rings
    assert ring_gap(rotor, stator) is None
    assert bearing_clearances(bearing_i) == ()
    # the fan without its stated planes: only bearing II's stacks give clearances
    names = [c.name for c in clearances(_rotor(fan, clearances=None))]
    assert names == ["II bottom", "II top"]


def test_concentric_stacks_give_their_radial_gap() -> None:
    """Bearing II: rotor stack outer radius 15 mm, housing inner radius 16.031 mm: 1.031 mm.

    Overlap: the housing stack (3 x 2 mm from 22.065 mm) lies inside the rotor stack
    (4 x 2 mm from 21.865 mm), so the planes are the housing's foot and top.
    """
    fan = load_spec(UNSTABLE)  # the first rings (configs/fan-unstable.yaml)
    bottom, top = bearing_clearances(fan.passive_bearings[1])
    assert bottom.radial == pytest.approx(16.031e-3 - 15e-3, rel=1e-12)
    assert top.radial == bottom.radial
    assert bottom.z == pytest.approx(22.065e-3, rel=1e-12)
    assert top.z == pytest.approx(22.065e-3 + 3 * 2e-3, rel=1e-12)
    # default steady limit: the fraction vibration_limit / bearing_gap (0.25 / 0.5) of the gap
    planes = clearances(_rotor(fan, clearances=None))
    assert planes[0].limit == pytest.approx(0.5 * 1.031e-3, rel=1e-12)
    # a stator ring inside the rotor ring: the gap is the rotor's inner radius less the stator's outer
    inner = Ring(0.010, 0.012, 0.004, 0.0, 1.2)
    outer = Ring(0.0125, 0.015, 0.002, 0.001, 1.2)
    gap = ring_gap(outer, inner)
    assert gap is not None
    assert gap.gap == pytest.approx(0.5e-3, rel=1e-12)
    assert (gap.bottom, gap.top) == pytest.approx((0.0, 0.002), abs=1e-15)


def test_stated_clearances_and_bearing_gap_defaults() -> None:
    fan = load_spec(FAN)
    # the bundled fan states the paper's 0.5 mm at bearing II's ends, half of it the steady limit
    planes = clearances(fan)
    assert [(c.name, c.radial, c.limit) for c in planes] == [
        ("II bottom", pytest.approx(0.5e-3), pytest.approx(0.25e-3)),
        ("II top", pytest.approx(0.5e-3), pytest.approx(0.25e-3)),
    ]
    # a bearing without rings: bearing_gap at its stated position
    stated = PassiveBearing("S", StatedBearingProperties(1e4, 1.0, 2e4, 0.0), position=0.03)
    d = dataclasses.replace(_rotor(fan, clearances=None), passive_bearings=(stated,))
    (c,) = clearances(d)
    assert (c.name, c.z, c.radial, c.limit) == ("S", 0.03, fan.rotor.bearing_gap, fan.rotor.vibration_limit)


# --- the binding plane ---------------------------------------------------------------------------


def _stiff_fixed_point(fan_fixed: Design, planes: tuple[Clearance, ...]) -> Design:
    """No resonance up to 1.25 x rated: k_r = 800 kN/m (+ 1 kN/m active), k_t = 200 + 200 (+ 0.01) N m/rad."""
    pbs = tuple(
        dataclasses.replace(
            b, stated=dataclasses.replace(b.stated, radial_stiffness=4e5, tilt_stiffness=200.0)
        )
        for b in fan_fixed.passive_bearings
    )
    d = dataclasses.replace(fan_fixed, passive_bearings=pbs, runup=RunUp(acceleration=20.0))
    return _rotor(d, damping_ratio=0.0, clearances=planes, model="fixed-point")


def _closed_form_orbits(d: Design, w: np.ndarray, z: np.ndarray) -> np.ndarray:
    """|U_r + z U_phi| of the undamped fixed-point rotor (eq. 1-4), shape (n, p)."""
    r = d.rotor
    k_r = 2 * 4e5 + d.active_bearing.radial_stiffness
    k = 2 * 200.0 + d.active_bearing.tilt_stiffness - r.mass * 9.80665 * r.cg_to_pivot
    u_r = r.mass * r.eccentricity * w**2 / (k_r - r.mass * w**2)
    u_phi = (
        r.mass * r.eccentricity * r.cg_to_pivot * w**2 / (k - (r.inertia_transverse - r.inertia_polar) * w**2)
    )
    return np.abs(u_r[:, None] + z[None, :] * u_phi[:, None])


def test_gates_bind_where_orbit_over_limit_is_largest_not_at_the_largest_orbit(fan_fixed: Design) -> None:
    """Plane A at O has the larger orbit, plane B 10 mm below O the smaller one but the tighter limit."""
    planes = (Clearance("A", 0.0, 20e-6, 10e-6), Clearance("B", -0.010, 6e-6, 3e-6))
    d = _stiff_fixed_point(fan_fixed, planes)
    z = np.array([0.0, -0.010])
    w = speed_grid(d)
    kept = w[w <= d.rotor.rated_speed]
    expect = np.maximum(
        _closed_form_orbits(d, kept, z).max(axis=0),
        _closed_form_orbits(d, np.array([d.rotor.rated_speed]), z)[0],
    )
    assert expect[0] > expect[1]  # A's orbit is the larger ...
    assert expect[1] / 3e-6 > expect[0] / 10e-6  # ... B's the larger fraction of its limit
    res = Results(d)
    u = res["unbalance"]
    np.testing.assert_allclose(u.plane_worst, expect, rtol=1e-9)
    assert u.worst_plane == "B"
    assert u.worst == pytest.approx(expect[1], rel=1e-9)
    assert u.limit == 3e-6
    (g,) = evaluate(d, res, only={"unbalance-amplitude"})
    assert (g.value, g.limit) == (u.worst, 3e-6)
    assert g.passed == (expect[1] <= 3e-6)
    assert "clearance B" in g.explanation
    assert "every plane: A " in g.explanation
    # the run-up: a slow ramp far below every resonance is quasi-static, its peaks the steady
    # orbits at rated speed plus the free vibration the start excites, which no damping takes away
    # (a few per cent here: 10 % allowed); the limits are the clearances
    r = res["runup"]
    rated = _closed_form_orbits(d, np.array([d.rotor.rated_speed]), z)[0]
    assert np.all(r.plane_peaks >= rated * (1 - 1e-6))
    np.testing.assert_allclose(r.plane_peaks, rated, rtol=0.1)
    assert r.plane_peaks[0] > r.plane_peaks[1]
    assert r.peak_plane == "B"
    assert r.limit == 6e-6
    (g,) = evaluate(d, res, only={"runup-amplitude"})
    assert (g.value, g.limit) == (r.peak_displacement, 6e-6)
    assert "clearance B" in g.explanation
    # a limit the spec sets for the gate applies at every plane: the larger orbit binds again
    from ambdesign.model import GateConfig

    same = dataclasses.replace(d, gates={**d.gates, "unbalance-amplitude": GateConfig(limit=1e-3)})
    assert Results(same)["unbalance"].worst_plane == "A"


def test_fixed_point_and_free_readings_agree_on_a_centred_rotor(fan_fixed: Design) -> None:
    """L = 0 and sum k_i z_i = 0 (8,000 z_I + 38,000 z_II = 0): the free rotor is the fixed-point one."""
    z_i, z_ii = 0.038, -8000.0 * 0.038 / 38000.0
    pbs = tuple(
        dataclasses.replace(b, position=z)
        for b, z in zip(fan_fixed.passive_bearings, (z_i, z_ii), strict=True)
    )
    planes = (Clearance("top", 0.045, 0.5e-3), Clearance("bottom", -0.02, 0.4e-3))
    base = dataclasses.replace(_rotor(fan_fixed, cg_to_pivot=0.0, clearances=planes), passive_bearings=pbs)
    free, fixed = (Results(_rotor(base, model=m)) for m in ("free", "fixed-point"))
    assert free["rotor_model"].assembly == "free"
    assert fixed["rotor_model"].assembly == "fixed-point"
    uf, ux = free["unbalance"], fixed["unbalance"]
    np.testing.assert_allclose(uf.displacement, ux.displacement, rtol=1e-9, atol=1e-15)
    assert (uf.worst_plane, uf.worst) == (ux.worst_plane, pytest.approx(ux.worst, rel=1e-9))
    rf, rx = free["runup"], fixed["runup"]
    np.testing.assert_allclose(rf.plane_peaks, rx.plane_peaks, rtol=1e-7)
    assert rf.peak_plane == rx.peak_plane


def test_the_json_lists_every_plane(fan_fixed: Design) -> None:
    res = Results(fan_fixed)
    u, r = res["unbalance"].to_dict(), res["runup"].to_dict()
    assert [p["name"] for p in u["planes"]] == ["II bottom", "II top"]
    assert all(p["limit"] == pytest.approx(0.25e-3) and p["worst"] > 0 for p in u["planes"])
    assert [p["name"] for p in r["planes"]] == ["II bottom", "II top"]
    assert all(p["limit"] == pytest.approx(0.5e-3) and p["peak"] > 0 for p in r["planes"])


def test_damping_acts_on_the_divergent_mode_too() -> None:
    """The physics notes (sec. 9): 2 % on both modes of the fan's free rotor (its first rings,
    configs/fan-unstable.yaml), growth 6.25 1/s at 5,000 rpm."""
    from ambdesign.rotor.modes import ModelStack, max_real_part

    fan = load_spec(UNSTABLE)
    model = Results(fan)["rotor_model"]
    re = max_real_part(ModelStack.of([model]), np.array([[5000 * math.pi / 30]]))
    assert re[0, 0] == pytest.approx(6.25, abs=0.01)
    # every non-spinning mode has the ratio: the eigenvalues of (Kc, Mc, Dc) at rest
    from scipy.linalg import eigh

    lam, phi = eigh(model.stiffness_matrix, model.mass_matrix)
    modal = phi.T @ model.damping_matrix @ phi
    np.testing.assert_allclose(np.diag(modal), 2 * 0.02 * np.sqrt(np.abs(lam)), rtol=1e-9)
    assert lam[0] < 0  # the divergent mode is among them


def test_heavy_rings_default_planes() -> None:
    """tests/data/heavy_rings.yaml: stacks II and III (4 + 3 and 4 + 4 rings, 1.031 mm gaps)."""
    d = load_spec(HEAVY)
    planes = clearances(d)
    assert [c.name for c in planes] == ["II bottom", "II top", "III bottom", "III top"]
    assert [c.z for c in planes[2:]] == pytest.approx([-0.040, -0.040 + 4 * 2e-3])


def test_the_binding_plane_below_rated_speed_is_found_by_orbit_over_limit(fan_fixed: Design) -> None:
    """A radial critical near 2,000 rpm (passed, its band excluded): the worst orbit is at the band's
    upper edge (just past the resonance), not at rated speed, and the tighter plane binds there.

    Closed form of the damped fixed-point rotor (modal damping 2 zeta sqrt(k m) on translation,
    2 zeta sqrt(K I_t) on tilt): ``U_r = m e W^2 / (k_r - m W^2 + j c W)``,
    ``U_phi = m e L W^2 / (K - (I_t - I_a) W^2 + j c_t W)``.
    """
    r = fan_fixed.rotor
    k_r = r.mass * (2000 * math.pi / 30) ** 2  # radial critical at 2,000 rpm
    pbs = tuple(
        dataclasses.replace(b, stated=dataclasses.replace(b.stated, radial_stiffness=k, tilt_stiffness=200.0))
        for b, k in zip(fan_fixed.passive_bearings, (k_r / 2 - 500.0, k_r / 2 - 500.0), strict=True)
    )
    planes = (Clearance("A", 0.0, 2e-3, 1e-3), Clearance("B", 0.010, 1.4e-3, 0.7e-3))
    d = _rotor(dataclasses.replace(fan_fixed, passive_bearings=pbs), clearances=planes, model="fixed-point")
    res = Results(d)
    u = res["unbalance"]
    (band,) = u.excluded
    w = speed_grid(d)
    kept = w[(w <= d.rotor.rated_speed) & ~((w >= band[0]) & (w <= band[1]))]
    zeta, m, e, L = r.damping_ratio, r.mass, r.eccentricity, r.cg_to_pivot
    k_t = 400.0 + d.active_bearing.tilt_stiffness - m * 9.80665 * L
    u_r = m * e * kept**2 / (k_r - m * kept**2 + 1j * 2 * zeta * math.sqrt(k_r * m) * kept)
    u_phi = m * e * L * kept**2 / (
        k_t - (r.inertia_transverse - r.inertia_polar) * kept**2
        + 1j * 2 * zeta * math.sqrt(k_t * r.inertia_transverse) * kept
    )
    orbit = np.abs(u_r[:, None] + np.array([0.0, 0.010])[None, :] * u_phi[:, None])
    ratio = orbit / np.array([1e-3, 0.7e-3])
    k, p = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    assert band[1] < kept[k] < 0.9 * d.rotor.rated_speed  # past the band, well below rated speed
    # above the radial resonance U_r turns against U_phi: the orbit 10 mm above O is the smaller
    assert orbit[:, 0].max() > orbit[:, 1].max()  # A has the larger orbit ...
    assert p == 1  # ... B binds
    assert u.worst_plane == "B"
    assert u.worst_speed == pytest.approx(kept[k], rel=1e-12)
    assert u.worst == pytest.approx(orbit[k, 1], rel=1e-6)
    np.testing.assert_allclose(u.plane_worst, orbit.max(axis=0), rtol=1e-6)
