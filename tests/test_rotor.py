"""Rotor model assembly (ambdesign.rotor.rigid): structure, invariants, free-rotor consistency."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
from scipy.constants import g as scipy_g

from ambdesign.analyses import Results
from ambdesign.constants import GRAVITY
from ambdesign.errors import DesignError
from ambdesign.magnets.bearings import totals
from ambdesign.model import Design
from ambdesign.rotor.rigid import assemble, modal_damping, uses_free_rotor

RPM = 60 / (2 * np.pi)


def undamped(design: Design) -> Design:
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, damping_ratio=0.0))


def placed(
    design: Design, z_passive: tuple[float, ...], *, z_active: float = 0.0, L: float | None = None
) -> Design:
    """The design with bearing positions (free-rotor model)."""
    pbs = tuple(
        dataclasses.replace(b, position=z) for b, z in zip(design.passive_bearings, z_passive, strict=True)
    )
    rotor = design.rotor if L is None else dataclasses.replace(design.rotor, cg_to_pivot=L)
    return dataclasses.replace(
        design,
        rotor=rotor,
        passive_bearings=pbs,
        active_bearing=dataclasses.replace(design.active_bearing, position=z_active),
    )


def test_gravity_matches_scipy() -> None:
    assert scipy_g == GRAVITY


def test_fixed_point_real_matrices_are_the_papers_eq_1_to_4(fan_fixed: Design) -> None:
    d = undamped(fan_fixed)
    b = totals(d)
    M, G, D, K = assemble(d, b).real_matrices()
    r = d.rotor
    mgl = r.mass * scipy_g * r.cg_to_pivot
    np.testing.assert_allclose(
        M, np.diag([r.mass, r.mass, r.inertia_transverse, r.inertia_transverse]), atol=1e-15
    )
    np.testing.assert_allclose(
        K,
        np.diag([b.radial_stiffness, b.radial_stiffness, b.tilt_stiffness - mgl, b.tilt_stiffness - mgl]),
        atol=1e-9,
    )
    expected_g = np.zeros((4, 4))
    expected_g[2, 3], expected_g[3, 2] = r.inertia_polar, -r.inertia_polar
    np.testing.assert_allclose(G, expected_g, atol=1e-15)
    assert not D.any()


def test_free_rotor_whenever_the_bearing_planes_are_known(fan_design: Design, fan_fixed: Design) -> None:
    """Table 1 alone: planes unknown, fixed-point; ring geometry or positions: free; rotor.model overrides."""
    assert not uses_free_rotor(fan_fixed)
    assert assemble(fan_fixed, totals(fan_fixed)).assembly == "fixed-point"
    with pytest.raises(DesignError, match="expected a position or ring geometry"):
        assemble(fan_fixed, totals(fan_fixed), assembly="free")
    d = placed(fan_fixed, (0.04, 0.0))
    assert uses_free_rotor(d)
    assert assemble(d, totals(d)).assembly == "free"
    # the bundled fan's rings give the planes (their force centres), its stated values the stiffnesses
    assert uses_free_rotor(fan_design)
    free = assemble(fan_design, totals(fan_design))
    assert free.assembly == "free"
    assert "stated stiffnesses at the force centre of its rings" in free.note
    asked = dataclasses.replace(fan_design, rotor=dataclasses.replace(fan_design.rotor, model="fixed-point"))
    fixed = assemble(asked, totals(asked))
    assert fixed.assembly == "fixed-point"
    assert fixed.note.startswith("Assumed: fixed-point model")
    assert "asked for by rotor.model" in fixed.note
    assert "no position or ring geometry" in assemble(fan_fixed, totals(fan_fixed)).note


def test_real_first_order_form_has_the_complex_forms_eigenvalues(fan_design: Design) -> None:
    """The real 8x8 form's eigenvalues are the complex form's and their conjugates; the
    real eigenvector's whirl direction is the sign of the complex eigenvalue's frequency."""
    d = placed(fan_design, (0.035, 0.004))
    model = assemble(d, totals(d))
    M, G, D, K = model.real_matrices()
    minv = np.linalg.inv(M)
    for w in (50.0, 300.0, 500.0):
        a = np.block([[np.zeros((4, 4)), np.eye(4)], [-minv @ K, -minv @ (D + w * G)]])
        lam_r, vec_r = np.linalg.eig(a)
        lam_c = np.linalg.eigvals(model.state_matrices(np.array([w]))[0])
        expected = np.concatenate([lam_c, lam_c.conj()])
        for lam in lam_r:
            assert np.min(np.abs(expected - lam)) < 1e-8 * abs(lam)
        # whirl direction of each real eigenvector with Im > 0
        for lam, v in zip(lam_r, vec_r.T, strict=True):
            if lam.imag <= 0:
                continue
            x, y, tx, ty = v[:4]
            fwd = abs(x + 1j * y) ** 2 + abs(ty - 1j * tx) ** 2 * 1e-2
            bwd = abs(x - 1j * y) ** 2 + abs(ty + 1j * tx) ** 2 * 1e-2
            complex_fwd = np.min(np.abs(lam_c - lam)) < np.min(np.abs(lam_c.conj() - lam))
            assert (fwd > bwd) == complex_fwd


def test_free_rotor_placed_to_decouple_equals_fixed_point(fan_design: Design) -> None:
    """With L = 0 and sum k_i z_i = 0 the free rigid rotor is the fixed-point model."""
    base = undamped(fan_design)
    b0 = totals(base)
    k1, k2 = (p.radial_stiffness for p in b0.passive)
    z1 = 0.02
    z2 = -k1 * z1 / k2  # active bearing at O adds no moment arm
    d = placed(base, (z1, z2), L=0.0)
    free = assemble(d, totals(d))
    fixed = assemble(d, totals(d), assembly="fixed-point")
    assert free.assembly == "free"
    assert free.decoupled
    for attr in ("mass_matrix", "stiffness_matrix", "damping_matrix"):
        np.testing.assert_allclose(getattr(free, attr), getattr(fixed, attr), rtol=1e-12, atol=1e-12)


def test_free_rotor_equals_cg_coordinate_form(fan_design: Design) -> None:
    """O-coordinate assembly against an independent CG-coordinate one (I_cg = I_t - m L^2)."""
    d = undamped(placed(fan_design, (0.035, 0.004), z_active=0.0))
    b = totals(d)
    model = assemble(d, b)
    r = d.rotor
    m, L = r.mass, r.cg_to_pivot
    icg = r.inertia_transverse - m * L**2
    # CG coordinates: u_cg = u_r + L u_phi, same tilt. Bearing at z sits at a = z - L from the CG.
    kc = np.zeros((2, 2))
    for p, bb in zip(b.passive, d.passive_bearings, strict=True):
        a = bb.position - L
        intrinsic = p.tilt_stiffness - p.radial_stiffness * bb.position**2
        kc += p.radial_stiffness * np.array([[1, a], [a, a * a]]) + np.diag([0, intrinsic])
    ab = d.active_bearing
    a = ab.position - L
    kc += ab.radial_stiffness * np.array([[1, a], [a, a * a]]) + np.diag(
        [0, ab.tilt_stiffness - ab.radial_stiffness * ab.position**2]
    )
    kc[1, 1] -= m * scipy_g * L
    mc = np.diag([m, icg])
    t = np.array([[1.0, L], [0.0, 1.0]])  # u_cg = T u
    np.testing.assert_allclose(t.T @ mc @ t, model.mass_matrix, rtol=1e-12)
    np.testing.assert_allclose(t.T @ kc @ t, model.stiffness_matrix, rtol=1e-10, atol=1e-9)


def test_free_rotor_zero_speed_is_symmetric_and_non_spinning(fan_design: Design) -> None:
    from ambdesign.rotor.campbell import branch_frequencies

    d = undamped(placed(fan_design, (0.035, 0.004)))
    model = assemble(d, totals(d))
    f, zeta, _ = branch_frequencies(model, np.array([0.0]))
    back, fwd = np.sort(f[0, :2]), np.sort(f[0, 2:])
    np.testing.assert_allclose(back, fwd, rtol=1e-10)
    lam = np.linalg.eigvals(np.linalg.solve(model.mass_matrix, model.stiffness_matrix))
    np.testing.assert_allclose(fwd, np.sort(np.sqrt(lam.real)), rtol=1e-10)
    np.testing.assert_allclose(zeta, 0.0, atol=1e-12)


def test_modal_damping_gives_each_mode_its_ratio(fan_design: Design) -> None:
    d = placed(fan_design, (0.035, 0.004))
    d = dataclasses.replace(d, rotor=dataclasses.replace(d.rotor, damping_ratio=0.03))
    model = assemble(d, totals(d))
    lam = np.linalg.eigvals(model.state_matrices(np.array([0.0]))[0])
    np.testing.assert_allclose(-lam.real / np.abs(lam), 0.03, rtol=1e-10)
    assert not modal_damping(model.mass_matrix, model.stiffness_matrix, 0.0).any()


def test_radial_damping_acts_at_the_bearing_plane(fan_design: Design) -> None:
    base = undamped(placed(fan_design, (0.035, 0.004)))
    pbs = (dataclasses.replace(base.passive_bearings[0], radial_damping=5.0), base.passive_bearings[1])
    d = dataclasses.replace(base, passive_bearings=pbs)
    np.testing.assert_allclose(
        assemble(d, totals(d)).damping_matrix, 5.0 * np.array([[1, 0.035], [0.035, 0.035**2]]), rtol=1e-12
    )


def test_results_give_the_model(fan_design: Design, fan_fixed: Design) -> None:
    assert Results(fan_fixed)["campbell"].assembly == "fixed-point"
    assert Results(fan_design)["campbell"].assembly == "free"


def test_calculators_import_no_consumer_libraries() -> None:
    code = (
        "import sys\n"
        "import ambdesign.rotor.rigid, ambdesign.rotor.campbell\n"
        "import ambdesign.rotor.unbalance, ambdesign.rotor.runup\n"
        "heavy = ('typer', 'rich', 'yaml', 'pydantic', 'matplotlib', 'scipy.integrate')\n"
        "bad = [m for m in heavy if m in sys.modules]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
