"""Static stability of the rigid rotor (ambdesign.rotor.stability) and what an unstable rotor reports.

Sources of the expected numbers: Sylvester's criterion (a symmetric matrix is
positive definite iff its eigenvalues are positive, here from
``numpy.linalg.eigvalsh`` of a stiffness matrix assembled in the test from
first principles), ``scipy.linalg.eigh`` for the generalised eigenvalues,
the matrix determinant lemma for the fixes (checked by re-assembling the
fixed design), and ``ambdesign.magnets.rings.compute_bearing`` for the fan's
ring force centres (the numbers ``ambdesign passive`` prints).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ambdesign.analyses import Results
from ambdesign.constants import GRAVITY
from ambdesign.gates import evaluate
from ambdesign.magnets.bearings import totals
from ambdesign.magnets.rings import compute_bearing
from ambdesign.model import Design, PassiveBearing, StatedBearingProperties
from ambdesign.rotor.campbell import campbell_of_design
from ambdesign.rotor.rigid import assemble, stations
from ambdesign.rotor.stability import smallest_eigenvalue, static_stability

UNSTABLE = "because static-stability fails: "


def with_bearings(base: Design, bearings: list[tuple[float, float, float]], *, L: float) -> Design:
    """``base`` with stated bearings (k [N/m], z [m], own tilting stiffness about its plane [N m/rad])."""
    pbs = tuple(
        PassiveBearing(
            name=f"B{i}",
            stated=StatedBearingProperties(k, kt + k * z * z, 2 * k, 0.0),
            position=z,
        )
        for i, (k, z, kt) in enumerate(bearings)
    )
    rotor = dataclasses.replace(base.rotor, cg_to_pivot=L, model="auto")
    ab = dataclasses.replace(base.active_bearing, radial_stiffness=0.0, tilt_stiffness=0.0, position=0.0)
    return dataclasses.replace(base, rotor=rotor, passive_bearings=pbs, active_bearing=ab)


def first_principles_k(design: Design) -> np.ndarray:
    """Kc about O: each bearing a spring k at z plus its own tilting stiffness, gravity - m g L."""
    k = np.zeros((2, 2))
    for b in design.passive_bearings:
        assert b.stated is not None
        assert b.position is not None
        kr, z = b.stated.radial_stiffness, b.position
        own = b.stated.tilt_stiffness - kr * z * z
        k += kr * np.array([[1.0, z], [z, z * z]]) + np.diag([0.0, own])
    r = design.rotor
    k[1, 1] -= r.mass * GRAVITY * r.cg_to_pivot
    return k


bearing = st.tuples(
    st.floats(-3e4, 6e4, allow_nan=False),  # k [N/m]
    st.floats(-0.06, 0.08, allow_nan=False),  # z [m]
    st.floats(-5.0, 5.0, allow_nan=False),  # own tilting stiffness [N m/rad]
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(bs=st.lists(bearing, min_size=1, max_size=3), L=st.floats(-0.03, 0.03, allow_nan=False))
def test_gate_fails_exactly_when_the_stiffness_matrix_is_indefinite(
    fan_design: Design, bs: list[tuple[float, float, float]], L: float
) -> None:
    d = with_bearings(fan_design, bs, L=L)
    k = first_principles_k(d)
    eig = np.linalg.eigvalsh(k)
    scale = np.abs(k).max()
    if abs(eig.min()) < 1e-9 * max(scale, 1.0):
        return  # on the boundary: semi-definite to rounding
    (g,) = evaluate(d, Results(d), only={"static-stability"})
    assert g.passed == bool(eig.min() > 0)
    np.testing.assert_allclose(assemble(d, totals(d)).stiffness_matrix, k, rtol=1e-12, atol=1e-9)


def test_smallest_eigenvalue_is_scipys_generalised_one() -> None:
    rng = np.random.default_rng(12)
    a = rng.normal(size=(50, 2, 2))
    m = a @ a.transpose(0, 2, 1) + 0.1 * np.eye(2)
    b = rng.normal(size=(50, 2, 2))
    k = b + b.transpose(0, 2, 1)
    ours = smallest_eigenvalue(m, k)
    ref = [scipy.linalg.eigh(k[i], m[i], eigvals_only=True)[0] for i in range(50)]
    np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-12)


def test_fixes_are_the_exact_thresholds(fan_design: Design) -> None:
    """Adding the reported radial stiffness, or moving the reported plane, brings det Kc to zero."""
    d = with_bearings(fan_design, [(30000.0, 0.04, -20.0), (10000.0, 0.0, 0.0)], L=0.02)
    model = assemble(d, totals(d))
    s = static_stability(model, np.linspace(0, 500, 20), stations=stations(d, totals(d)))
    assert not s.stable
    assert s.cause == "coupling"
    k = model.stiffness_matrix
    v = np.array([1.0, s.added_radial_plane])
    fixed = k + s.added_radial * np.outer(v, v)
    assert abs(np.linalg.det(fixed)) < 1e-9 * np.abs(k).max() ** 2
    assert np.linalg.eigvalsh(fixed + 1e-6 * s.added_radial * np.outer(v, v)).min() > 0
    name = s.move_bearing
    moved = [
        (
            b.stated.radial_stiffness,
            b.position + (s.move if b.name == name else 0.0),
            -20.0 if b.name == "B0" else 0.0,
        )
        for b in d.passive_bearings
    ]  # type: ignore[union-attr, operator]
    d2 = with_bearings(fan_design, moved, L=0.02)
    assert abs(np.linalg.det(first_principles_k(d2))) < 1e-8 * np.abs(k).max() ** 2


def test_the_fans_found_rings_make_it_statically_stable(fan_design: Design) -> None:
    """Table 1 stiffnesses at the force centres of the rings fan-rings.design.yaml found:
    sum k_i z_i = 8,000 x 43.79 mm + 38,000 x 9.447 mm = 709 N < sqrt(k_r K_t) = 920 N."""
    r = Results(fan_design)
    s = r["static_stability"]
    b = totals(fan_design)
    centres = [compute_bearing(p).tilt_centre for p in fan_design.passive_bearings]
    assert centres == pytest.approx([0.04379, 0.009447], abs=1e-5)
    c = sum(p.radial_stiffness * e for p, e in zip(b.passive, centres, strict=True))
    mgl = fan_design.rotor.mass * GRAVITY * fan_design.rotor.cg_to_pivot
    schur = b.tilt_stiffness - mgl - c * c / b.radial_stiffness
    assert schur > 0
    assert s.free_tilt_stiffness == pytest.approx(schur, rel=1e-9)
    assert s.stable
    gates = {g.id: g for g in evaluate(fan_design, r)}
    assert gates["static-stability"].passed
    assert gates["tilt-stability"].value == pytest.approx(schur + mgl, rel=1e-9)  # limit m g L


def test_the_fans_first_rings_make_it_statically_unstable(unstable_design: Design) -> None:
    """Table 1 stiffnesses at the force centres of the first rings: k_t - c^2/k_r < m g L."""
    fan_design = unstable_design
    r = Results(fan_design)
    s = r["static_stability"]
    b = totals(fan_design)
    centres = [compute_bearing(p).tilt_centre for p in fan_design.passive_bearings]
    c = sum(p.radial_stiffness * e for p, e in zip(b.passive, centres, strict=True))
    mgl = fan_design.rotor.mass * GRAVITY * fan_design.rotor.cg_to_pivot
    schur = b.tilt_stiffness - mgl - c * c / b.radial_stiffness
    assert schur < 0
    assert s.free_tilt_stiffness == pytest.approx(schur, rel=1e-9)
    assert not s.stable
    assert s.cause == "coupling"
    gates = {g.id: g for g in evaluate(fan_design, r)}
    g = gates["static-stability"]
    assert g.blocking
    assert "coupling" in g.explanation
    assert "Fix (checked: applied to a copy of the design, static-stability passes" in g.explanation
    assert "move bearing I's plane by +12.5 mm" in g.explanation
    assert "Spinning does not rescue it" in g.explanation
    for gid in ("unbalance-amplitude", "runup-amplitude", "critical-speed-separation", "tilt-crossing-free"):
        assert not gates[gid].passed
        assert gates[gid].explanation.startswith(UNSTABLE)
        assert gates[gid].because == "static-stability"
        assert gates[gid].value is None  # no such quantity: no number, not NaN
        assert len(gates[gid].explanation) < 100  # the cause is explained once, in static-stability
    assert not gates["tilt-stability"].passed
    assert math.isnan(r["unbalance"].at_rated)
    assert not r["unbalance"].stable
    assert math.isnan(r["runup"].peak_displacement)
    assert math.isnan(r["runup"].minimum.acceleration)


def test_divergent_modes_are_labelled_divergent(unstable_design: Design) -> None:
    c = campbell_of_design(unstable_design, totals(unstable_design), points=50)
    div = [b for b in c.branches if b.direction == "divergent"]
    assert len(div) == 2
    assert {b.name.split("(")[1] for b in div} == {"growing)", "decaying)"}
    assert not c.stable
    # at rest their eigenvalues are real: no whirl frequency
    np.testing.assert_allclose([b.frequency[0] for b in div], 0.0, atol=1e-6)
    assert all(cs.direction != "divergent" for cs in c.critical_speeds)


def test_fixed_point_model_is_named_as_an_assumption(fan_fixed: Design) -> None:
    r = Results(fan_fixed)
    gates = {g.id: g for g in evaluate(fan_fixed, r)}
    for gid in ("static-stability", "tilt-crossing-free", "critical-speed-separation", "unbalance-amplitude"):
        assert "Assumed: fixed-point model" in gates[gid].explanation, gid
    assert r["campbell"].to_dict()["model"] == "fixed-point"
    assert "Assumed" in r["campbell"].to_dict()["note"]


def test_tilt_crossing_gate_reads_the_campbell_diagram(fan_fixed: Design, fan_design: Design) -> None:
    """Fixed point: eq. 5's backward crossing; free (stable placement): the conical branch's crossing."""
    from ambdesign.rotor.bounds import tilt_crossings

    undamped = dataclasses.replace(fan_fixed, rotor=dataclasses.replace(fan_fixed.rotor, damping_ratio=0.0))
    r = Results(undamped)
    (g,) = evaluate(undamped, r, only={"tilt-crossing-free"})
    _, backward = tilt_crossings(undamped.rotor, r["bearings"].tilt_stiffness)
    assert g.value == pytest.approx(backward, rel=1e-6)
    assert not g.passed
    assert "below 4,000 rpm" in g.explanation
    placed = dataclasses.replace(
        fan_design,
        passive_bearings=tuple(
            dataclasses.replace(b, position=z)
            for b, z in zip(fan_design.passive_bearings, (0.035, 0.004), strict=True)
        ),
    )
    rp = Results(placed)
    assert rp["static_stability"].stable
    (g2,) = evaluate(placed, rp, only={"tilt-crossing-free"})
    conical = [cs for cs in rp["campbell"].critical(harmonic=1.0) if cs.mode_type.startswith("conical")]
    assert conical
    assert g2.value == conical[0].speed
    assert conical[0].branch in g2.explanation
    assert "free model" in g2.explanation


def test_fixed_point_tilt_below_mgl_names_the_cause_and_the_tilt_fix(fan_fixed: Design) -> None:
    """Fixed point, k_t < m g L: cause k_t < m g L; the fix is the missing tilting stiffness, m g L - k_t."""
    r = fan_fixed.rotor
    mgl = r.mass * GRAVITY * r.cg_to_pivot
    b = totals(fan_fixed)
    L = (b.tilt_stiffness + 1.0) / (r.mass * GRAVITY)  # CG high enough that m g L = k_t + 1 N m/rad
    d = dataclasses.replace(fan_fixed, rotor=dataclasses.replace(r, cg_to_pivot=L))
    s = Results(d)["static_stability"]
    assert mgl < b.tilt_stiffness
    assert not s.stable
    assert s.cause == "k_t < m g L"
    (g,) = evaluate(d, Results(d), only={"static-stability"})
    # K_t = -1 N m/rad: the least tilt stiffness to add is 1 N m/rad, printed 1 % above and rounded up
    assert "stated tilt stiffness about O by 1.01 N m/rad" in g.explanation
    assert "(the least is 1 N m/rad)" in g.explanation
    assert "Assumed: fixed-point model" in g.explanation


def test_negative_radial_stiffness_is_named(fan_design: Design) -> None:
    d = with_bearings(fan_design, [(-5000.0, 0.0, 10.0)], L=0.0)
    s = Results(d)["static_stability"]
    assert s.cause == "negative radial stiffness"
    assert s.added_radial == pytest.approx(5000.0, rel=1e-12)  # at least -k_r, at O
    (g,) = evaluate(d, Results(d), only={"static-stability"})
    assert "k_r = -5,000 N/m is not positive" in g.explanation
