"""Timoshenko beam elements and the bending analysis against closed forms and identities.

Each expected number is a textbook closed form computed here (its source in
the test), an identity of the model, or an independent computation (the
closed-form mass properties against the assembled mass matrix).
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
import scipy.linalg

from ambdesign.model import Disk, Material, RotorGeometry, ShaftSection
from ambdesign.rotor.beam import assemble_shaft, mass_properties, section_properties, shear_coefficient
from ambdesign.rotor.bending import Support, support, synchronous_speeds, whirl, whirl_full

STEEL = Material("steel", 7850.0, 210e9, 81e9)
#: first root of cos(x) cosh(x) = 1 (free-free beam): (beta L)^2 = 22.3733 (Blevins 1979, ch. 8)
BETA_L_FREE = 4.730040744862704


def uniform(
    length: float, d: float, *, material: Material = STEEL, disks: tuple[Disk, ...] = ()
) -> RotorGeometry:
    return RotorGeometry((ShaftSection(length, d, 0.0, material),), 0.0, disks)


def pinned(length: float, stiffness: float) -> tuple[Support, ...]:
    """Radial springs at both ends, ``stiffness`` far above the beam's (a penalty for pinned ends)."""
    return (Support("a", 0.0, stiffness), Support("b", length, stiffness))


def natural(rotor) -> np.ndarray:  # type: ignore[no-untyped-def]
    lam = scipy.linalg.eigh(rotor.stiffness_matrix, rotor.mass_matrix, eigvals_only=True)
    return np.sqrt(np.abs(lam))


# --- tier 1: closed forms -------------------------------------------------------------------


def test_free_free_euler_bernoulli_beam_converges_to_22_373() -> None:
    """omega_1 = (beta L)^2 sqrt(E I / (rho A L^4)), (beta L)^2 = 22.373 (Blevins 1979, ch. 8)."""
    length, d = 1.0, 0.02
    area, inertia = section_properties(ShaftSection(length, d, 0.0, STEEL))
    exact = BETA_L_FREE**2 * math.sqrt(STEEL.youngs_modulus * inertia / (STEEL.density * area * length**4))
    assert exact == pytest.approx(
        22.373 * math.sqrt(STEEL.youngs_modulus * inertia / (STEEL.density * area)), rel=2e-5
    )
    errors = []
    for n in (2, 4, 8, 16, 32):
        shaft = support(uniform(length, d), (), gravity=False, elements=n, shear=False, rotary=False)
        w = natural(shaft)
        assert w[:2] == pytest.approx([0.0, 0.0], abs=1e-3 * exact)  # translation and tilt, free
        errors.append(abs(w[2] / exact - 1))
    assert all(b < a for a, b in itertools.pairwise(errors)), errors
    assert errors[0] > 1e-3  # two elements are visibly stiff
    assert errors[-1] < 1e-6
    # cubic elements converge as h^4 in the frequency: halving h cuts the error ~16x
    assert errors[2] / errors[3] > 10


def test_slender_timoshenko_beam_is_euler_bernoulli() -> None:
    """At L/d = 100 shear and rotary inertia move the first free-free mode by < 0.1 % (Phi ~ 1e-3)."""
    length, d = 2.0, 0.02
    eb = natural(support(uniform(length, d), (), gravity=False, elements=30, shear=False, rotary=False))[2]
    ti = natural(support(uniform(length, d), (), gravity=False, elements=30))[2]
    assert ti < eb
    assert ti == pytest.approx(eb, rel=1e-3)


def timoshenko_pinned(length: float, d: float, mode: int = 1) -> float:
    """Exact frequency of a simply supported Timoshenko beam, mode n [rad/s].

    With k = n pi / L the modes are sin(k z) and omega solves
    ``(rho^2 I / (kappa G)) w^4 - (rho A + rho I k^2 (1 + E / (kappa G))) w^2 + E I k^4 = 0``
    (the lower root; Timoshenko 1921, as in S. M. Han, H. Benaroya, T. Wei,
    J. Sound Vib. 225 (1999) 935-988).
    """
    area, inertia = section_properties(ShaftSection(length, d, 0.0, STEEL))
    rho, e, g = STEEL.density, STEEL.youngs_modulus, STEEL.shear_modulus
    kappa = shear_coefficient(0.0, d, e / (2 * g) - 1)
    k = mode * math.pi / length
    a = rho**2 * inertia / (kappa * g)
    b = rho * area + rho * inertia * k**2 * (1 + e / (kappa * g))
    c = e * inertia * k**4
    return math.sqrt((b - math.sqrt(b * b - 4 * a * c)) / (2 * a))


def test_pinned_pinned_short_beam_has_the_timoshenko_correction() -> None:
    """L/d = 4: Euler-Bernoulli (pi^2 sqrt(EI/(rho A L^4))) is > 5 % high; the elements give Timoshenko's."""
    length, d = 0.08, 0.02
    area, inertia = section_properties(ShaftSection(length, d, 0.0, STEEL))
    eb = math.pi**2 * math.sqrt(STEEL.youngs_modulus * inertia / (STEEL.density * area * length**4))
    exact = timoshenko_pinned(length, d)
    assert eb / exact - 1 > 0.05  # the correction is large for a short beam
    k_pen = 1e8 * STEEL.youngs_modulus * inertia / length**3
    rotor = support(uniform(length, d), pinned(length, k_pen), gravity=False, elements=40)
    assert natural(rotor)[0] == pytest.approx(exact, rel=1e-4)
    rotor_eb = support(
        uniform(length, d), pinned(length, k_pen), gravity=False, elements=40, shear=False, rotary=False
    )
    assert natural(rotor_eb)[0] == pytest.approx(eb, rel=1e-4)


def jeffcott(length: float, d: float, mass: float) -> tuple[RotorGeometry, float, float]:
    """A disk at midspan of a (nearly) massless pinned shaft and its stiffness against a midspan force.

    k = 1 / (L^3 / (48 E I) + L / (4 kappa G A)) (bending plus shear deflection of a simply supported
    beam under a central load; Timoshenko & Gere, Mechanics of Materials).
    """
    light = dataclasses.replace(STEEL, density=STEEL.density * 1e-9)
    area, inertia = section_properties(ShaftSection(length, d, 0.0, light))
    kappa = shear_coefficient(0.0, d, STEEL.youngs_modulus / (2 * STEEL.shear_modulus) - 1)
    k = 1 / (
        length**3 / (48 * STEEL.youngs_modulus * inertia) + length / (4 * kappa * STEEL.shear_modulus * area)
    )
    disk = Disk(length / 2, mass, 2e-3, 1e-3)
    return uniform(length, d, material=light, disks=(disk,)), k, 12 * STEEL.youngs_modulus * inertia / length


def test_jeffcott_rotor_whirls_at_sqrt_k_over_m_at_every_speed() -> None:
    """A central disk does not tilt in its translational mode: w = sqrt(k/m) forward and backward."""
    length, d, m = 0.4, 0.012, 2.0
    geometry, k, _ = jeffcott(length, d, m)
    rotor = support(geometry, pinned(length, 1e6 * k), gravity=False, elements=8)
    for speed in (0.0, 500.0, 2000.0):
        lam = whirl_full(rotor, speed)
        w = np.abs(lam.imag)
        assert np.min(np.abs(w - math.sqrt(k / m))) <= 1e-5 * math.sqrt(k / m)
        assert np.sum(np.abs(w / math.sqrt(k / m) - 1) < 1e-5) == 2  # one forward, one backward


def test_jeffcott_disk_tilt_whirl_splits_with_its_gyroscopic_closed_form() -> None:
    """The central disk's tilt mode: I_d w^2 -+ I_p W w - k_theta = 0, k_theta = 12 E I / L (Euler-Bernoulli).

    Friswell et al. 2010, ch. 3 (the rigid rotor's conical whirl); the sign of
    the polar matrix makes the forward whirl (Im lambda > 0) the stiffer one.
    """
    length, d, m = 0.4, 0.012, 2.0
    geometry, k, k_theta = jeffcott(length, d, m)
    rotor = support(geometry, pinned(length, 1e6 * k), gravity=False, elements=8, shear=False)
    disk = geometry.disks[0]
    for speed in (0.0, 300.0, 1500.0):
        lam = whirl_full(rotor, speed)
        ip, id_ = disk.inertia_polar, disk.inertia_transverse
        root = math.sqrt((ip * speed) ** 2 + 4 * id_ * k_theta)
        fwd, bwd = (ip * speed + root) / (2 * id_), (root - ip * speed) / (2 * id_)
        assert np.min(np.abs(lam - 1j * fwd)) <= 1e-5 * fwd
        assert np.min(np.abs(lam + 1j * bwd)) <= 1e-5 * bwd
    crit, _ = synchronous_speeds(rotor)
    k_eb = 48 * STEEL.youngs_modulus * section_properties(ShaftSection(length, d, 0.0, STEEL))[1] / length**3
    assert crit[0] == pytest.approx(math.sqrt(k_eb / m), rel=1e-5)  # I_p > I_d: no tilt critical speed
    assert not np.any(np.abs(crit / math.sqrt(k_theta / 1e-3) - 1) < 0.5)


# --- tier 2: identities ---------------------------------------------------------------------


def stepped() -> RotorGeometry:
    return RotorGeometry(
        (
            ShaftSection(0.05, 0.03, 0.012, STEEL),
            ShaftSection(0.12, 0.02, 0.0, Material("al", 2700.0, 70e9, 27e9)),
            ShaftSection(0.03, 0.015, 0.005, STEEL),
        ),
        -0.04,
        (Disk(0.0, 0.3, 4e-4, 2.5e-4), Disk(0.16, 0.1, 1e-4, 6e-5)),
    )


def test_assembled_mass_matrix_has_the_closed_form_mass_properties() -> None:
    """r^T M r for the rigid motions equals the tubes' and disks' m, m L, I_t about O; r^T P r is I_a."""
    g = stepped()
    p = mass_properties(g)
    shaft = assemble_shaft(g, elements=17)
    r = shaft.rigid_basis
    mr = r.T @ shaft.mass_matrix @ r
    assert mr[0, 0] == pytest.approx(p.mass, rel=1e-12)
    assert mr[0, 1] == pytest.approx(p.mass * p.cg_to_pivot, rel=1e-12)
    assert mr[1, 1] == pytest.approx(p.inertia_transverse, rel=1e-12)
    assert (r.T @ shaft.polar_matrix @ r)[1, 1] == pytest.approx(p.inertia_polar, rel=1e-12)
    # the rigid motions store no strain energy
    assert np.abs(r.T @ shaft.stiffness_matrix @ r).max() < 1e-9 * np.abs(shaft.stiffness_matrix).max()
    # hand numbers for the first tube: rho pi (r_o^2 - r_i^2) l
    assert p.mass > 0.3 + 0.1 + STEEL.density * math.pi * (0.015**2 - 0.006**2) * 0.05


def test_mesh_puts_nodes_at_sections_disks_and_planes() -> None:
    g = stepped()
    shaft = assemble_shaft(g, (0.0123,), elements=20)
    for z in (-0.04, 0.01, 0.13, 0.16, 0.0, 0.0123):
        assert np.min(np.abs(shaft.z - z)) < 1e-12
    assert np.max(np.diff(shaft.z)) <= 0.2 / 20 * (1 + 1e-9)
    with pytest.raises(ValueError, match="off the shaft"):
        assemble_shaft(g, (0.5,))


def supported_stepped():  # type: ignore[no-untyped-def]
    return support(stepped(), (Support("a", -0.03, 2e5, 1.0), Support("b", 0.12, 3e5)), gravity=False)


def test_campbell_at_rest_is_the_non_spinning_modes() -> None:
    rotor = supported_stepped()
    w = whirl(rotor, np.array([0.0]), modes=6)
    nat = natural(rotor)[:6]
    np.testing.assert_allclose(np.sort(w.eigenvalues[0].imag[w.eigenvalues[0].imag > 0]), nat, rtol=1e-9)
    np.testing.assert_allclose(np.sort(-w.eigenvalues[0].imag[w.eigenvalues[0].imag < 0]), nat, rtol=1e-9)


def test_symmetric_and_general_whirl_paths_agree() -> None:
    """The batched eigh of the symmetric linearisation gives the complex first-order form's eigenvalues."""
    rotor = supported_stepped()
    speeds = np.linspace(0.0, 3000.0, 7)
    sym = whirl(rotor, speeds)
    damped = dataclasses.replace(rotor, damping_matrix=1e-12 * np.eye(rotor.mass_matrix.shape[0]))
    gen = whirl(damped, speeds)
    for i in range(speeds.size):
        a, b = np.sort_complex(sym.eigenvalues[i].imag + 0j), np.sort_complex(gen.eigenvalues[i].imag + 0j)
        np.testing.assert_allclose(a.real, b.real, rtol=1e-7, atol=1e-6)
        np.testing.assert_allclose(np.sort(sym.rigid_fraction[i]), np.sort(gen.rigid_fraction[i]), atol=1e-6)


def test_rigid_fraction_separates_rigid_and_bending_modes() -> None:
    """A stiff shaft on soft springs: the two lowest modes are rigid (share ~1), the next bend (<< 1)."""
    rotor = supported_stepped()
    w = whirl(rotor, np.array([0.0]), modes=6)
    order = np.argsort(np.abs(w.eigenvalues[0]))
    share = w.rigid_fraction[0][order]
    assert share[:4].min() > 0.99
    assert share[4:].max() < 0.5
    bend = w.bending(+1)
    assert bend.shape == (4, 1)
    assert bend[0, 0] == pytest.approx(natural(rotor)[2], rel=1e-10)
