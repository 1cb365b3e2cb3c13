"""Timoshenko beam finite elements of a spinning shaft, in complex coordinates.

Each node carries two complex degrees of freedom, ``u = x + j y`` (radial
displacement) and ``psi = du/dz`` (the tilt as the displacement per unit
height it causes, :mod:`ambdesign.rotor.rigid`'s convention), so an isotropic
rotor's equations are::

    M u'' + (D - j W P) u' + K u = f

with real symmetric M (translational plus rotary inertia), K (bending with
shear deformation) and P (the polar inertia whose product with the spin W
is the gyroscopic matrix), exactly the complex form of the real 4-DOF-a-node
equations (Friswell et al. 2010, ch. 5; Nelson 1980).

Element matrices (one plane, nodal values ``[u_1, psi_1, u_2, psi_2]``),
for length l, area A, second moment I, material rho, E, G and the shear
parameter ``Phi = 12 E I / (kappa G A l^2)`` (Friswell et al. 2010,
ch. 5; Nelson 1980; Przemieniecki 1968)::

    K_e  = E I / ((1 + Phi) l^3) [[12, 6l, -12, 6l], [6l, (4+Phi) l^2, -6l, (2-Phi) l^2],
                                   [-12, -6l, 12, -6l], [6l, (2-Phi) l^2, -6l, (4+Phi) l^2]]
    M_Te = rho A l / (1 + Phi)^2 [[m1, m2 l, m3, -m4 l], [m2 l, m5 l^2, m4 l, -m6 l^2],
                                   [m3, m4 l, m1, -m2 l], [-m4 l, -m6 l^2, -m2 l, m5 l^2]]
    M_Re = rho I / (l (1 + Phi)^2) [[m7, m8 l, -m7, m8 l], [m8 l, m9 l^2, -m8 l, -m10 l^2],
                                     [-m7, -m8 l, m7, -m8 l], [m8 l, -m10 l^2, -m8 l, m9 l^2]]
    P_e  = 2 M_Re   (polar moment 2 I of a circular section)

with m1 = 13/35 + 7/10 Phi + 1/3 Phi^2, m2 = 11/210 + 11/120 Phi + 1/24 Phi^2,
m3 = 9/70 + 3/10 Phi + 1/6 Phi^2, m4 = 13/420 + 3/40 Phi + 1/24 Phi^2,
m5 = 1/105 + 1/60 Phi + 1/120 Phi^2, m6 = 1/140 + 1/60 Phi + 1/120 Phi^2,
m7 = 6/5, m8 = 1/10 - 1/2 Phi, m9 = 2/15 + 1/6 Phi + 1/3 Phi^2,
m10 = 1/30 + 1/6 Phi - 1/6 Phi^2. The shear coefficient of a hollow circular
section is Cowper's (1966), ``kappa = 6 (1 + nu) (1 + a^2)^2 / ((7 + 6 nu)
(1 + a^2)^2 + (20 + 12 nu) a^2)``, a = d_i / d_o, nu = E / (2 G) - 1 (ROSS's
default too). A rigid disk adds its mass to the u entry of its node, its
diametral inertia to the psi entry of M and its polar inertia to that of P.

The shape functions contain the rigid-body motions u = a + b z exactly, so
the assembled M reproduces the rotor's mass, first moment and inertias
(:func:`mass_properties` computes them in closed form, independently).

References
----------
H. D. Nelson, J. M. McVaugh, "The dynamics of rotor-bearing systems using
finite elements", J. Eng. Ind. 98 (1976) 593-600. H. D. Nelson, "A finite
rotating shaft element using Timoshenko beam theory", J. Mech. Des. 102
(1980) 793-803. M. I. Friswell, J. E. T. Penny, S. D. Garvey, A. W. Lees,
*Dynamics of Rotating Machines*, Cambridge University Press, 2010, ch. 5.
G. R. Cowper, "The shear coefficient in Timoshenko's beam theory",
J. Appl. Mech. 33 (1966) 335-340.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Material, RotorGeometry, ShaftSection

FloatArray = NDArray[np.float64]

#: elements of a shaft unless asked otherwise (the first bending mode of a uniform free-free
#: beam is then within 1e-5 of the closed form: tests/test_bending.py)
DEFAULT_ELEMENTS = 20


def shear_coefficient(inner_diameter: float, outer_diameter: float, poisson: float) -> float:
    """Cowper's (1966) shear coefficient kappa of a hollow circular section (Table 1)."""
    a2 = (inner_diameter / outer_diameter) ** 2
    nu = poisson
    return 6 * (1 + nu) * (1 + a2) ** 2 / ((7 + 6 * nu) * (1 + a2) ** 2 + (20 + 12 * nu) * a2)


def section_properties(section: ShaftSection) -> tuple[float, float]:
    """Area A [m^2] and second moment of area I [m^4] of a section."""
    ro, ri = section.outer_diameter / 2, section.inner_diameter / 2
    return math.pi * (ro**2 - ri**2), math.pi * (ro**4 - ri**4) / 4


def element_matrices(
    length: float,
    outer_diameter: float,
    inner_diameter: float,
    material: Material,
    *,
    shear: bool = True,
    rotary: bool = True,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Stiffness, mass and polar-inertia matrices of one Timoshenko element (module docstring).

    Parameters
    ----------
    length, outer_diameter, inner_diameter : float
        [m].
    material : Material
    shear, rotary : bool
        Keep shear deformation (Phi) and rotary inertia (M_R, P); both off is
        the Euler-Bernoulli element with consistent translational mass.

    Returns
    -------
    K, M, P : ndarray, shape (4, 4)
        [N/m ...], [kg ...], [kg m^2 ...] for ``[u_1, psi_1, u_2, psi_2]``.
    """
    l = length
    sec = ShaftSection(length, outer_diameter, inner_diameter, material)
    area, inertia = section_properties(sec)
    rho, e, g = material.density, material.youngs_modulus, material.shear_modulus
    nu = e / (2 * g) - 1
    kappa = shear_coefficient(inner_diameter, outer_diameter, nu)
    phi = 12 * e * inertia / (kappa * g * area * l**2) if shear else 0.0
    k = (
        e
        * inertia
        / ((1 + phi) * l**3)
        * np.array(
            [
                [12, 6 * l, -12, 6 * l],
                [6 * l, (4 + phi) * l**2, -6 * l, (2 - phi) * l**2],
                [-12, -6 * l, 12, -6 * l],
                [6 * l, (2 - phi) * l**2, -6 * l, (4 + phi) * l**2],
            ]
        )
    )
    m1 = 13 / 35 + 7 / 10 * phi + phi**2 / 3
    m2 = 11 / 210 + 11 / 120 * phi + phi**2 / 24
    m3 = 9 / 70 + 3 / 10 * phi + phi**2 / 6
    m4 = 13 / 420 + 3 / 40 * phi + phi**2 / 24
    m5 = 1 / 105 + phi / 60 + phi**2 / 120
    m6 = 1 / 140 + phi / 60 + phi**2 / 120
    mt = (
        rho
        * area
        * l
        / (1 + phi) ** 2
        * np.array(
            [
                [m1, m2 * l, m3, -m4 * l],
                [m2 * l, m5 * l**2, m4 * l, -m6 * l**2],
                [m3, m4 * l, m1, -m2 * l],
                [-m4 * l, -m6 * l**2, -m2 * l, m5 * l**2],
            ]
        )
    )
    m7, m8 = 6 / 5, 1 / 10 - phi / 2
    m9, m10 = 2 / 15 + phi / 6 + phi**2 / 3, 1 / 30 + phi / 6 - phi**2 / 6
    mr = (
        rho
        * inertia
        / (l * (1 + phi) ** 2)
        * np.array(
            [
                [m7, m8 * l, -m7, m8 * l],
                [m8 * l, m9 * l**2, -m8 * l, -m10 * l**2],
                [-m7, -m8 * l, m7, -m8 * l],
                [m8 * l, -m10 * l**2, -m8 * l, m9 * l**2],
            ]
        )
    )
    if not rotary:
        mr = np.zeros((4, 4))
    return k, mt + mr, 2 * mr


@dataclass(frozen=True, eq=False)
class Shaft:
    """The assembled free shaft with its disks (no supports).

    Attributes
    ----------
    z : ndarray, shape (N,)
        Node heights in the rotor frame [m], ascending.
    mass_matrix, stiffness_matrix, polar_matrix : ndarray, shape (2N, 2N)
        M, K, P for ``[u_1, psi_1, ..., u_N, psi_N]`` (module docstring).
    rigid_basis : ndarray, shape (2N, 2)
        The rigid-body motions as nodal vectors: translation of O (u = 1)
        and tilt about O (u = z, psi = 1).
    elements : int
        Number of elements.
    """

    z: FloatArray
    mass_matrix: FloatArray
    stiffness_matrix: FloatArray
    polar_matrix: FloatArray
    rigid_basis: FloatArray
    elements: int

    def node(self, z: float) -> int:
        """Index of the node nearest height z."""
        return int(np.argmin(np.abs(self.z - z)))


def mesh(
    geometry: RotorGeometry, planes: tuple[float, ...] = (), *, elements: int = DEFAULT_ELEMENTS
) -> FloatArray:
    """Node heights: section ends, disks and ``planes`` as nodes, no element above 1/elements of the shaft.

    Raises
    ------
    ValueError
        A plane outside the shaft.
    """
    lo, hi = geometry.bottom, geometry.top
    ends = np.cumsum([lo, *(s.length for s in geometry.sections)])
    for p in planes:
        if not lo - 1e-12 <= p <= hi + 1e-12:
            raise ValueError(f"plane z = {p * 1e3:g} mm lies off the shaft ({lo * 1e3:g} to {hi * 1e3:g} mm)")
    keys = np.unique(np.concatenate([ends, [d.z for d in geometry.disks], np.clip(planes, lo, hi)]))
    tol = 1e-9 * (hi - lo)
    keys = keys[np.concatenate([[True], np.diff(keys) > tol])]
    keys[-1] = hi
    h = (hi - lo) / elements
    out = [keys[:1]]
    for a, b in itertools.pairwise(keys):
        n = max(1, math.ceil((b - a) / h - 1e-9))
        out.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(out)


def assemble_shaft(
    geometry: RotorGeometry,
    planes: tuple[float, ...] = (),
    *,
    elements: int = DEFAULT_ELEMENTS,
    shear: bool = True,
    rotary: bool = True,
) -> Shaft:
    """Assemble M, K and P of the shaft and its disks (module docstring).

    Parameters
    ----------
    geometry : RotorGeometry
    planes : tuple of float
        Heights that must be nodes (bearing planes, the CG) [m].
    elements : int
        Target element count (each section boundary, disk and plane is a node too).
    shear, rotary : bool
        As :func:`element_matrices`.
    """
    z = mesh(geometry, planes, elements=elements)
    n = z.size
    ends = np.cumsum([geometry.bottom, *(s.length for s in geometry.sections)])
    mid = 0.5 * (z[:-1] + z[1:])
    which = np.clip(np.searchsorted(ends, mid) - 1, 0, len(geometry.sections) - 1)
    mm = np.zeros((2 * n, 2 * n))
    kk = np.zeros((2 * n, 2 * n))
    pp = np.zeros((2 * n, 2 * n))
    for i in range(n - 1):
        s = geometry.sections[which[i]]
        k, m, p = element_matrices(
            float(z[i + 1] - z[i]), s.outer_diameter, s.inner_diameter, s.material, shear=shear, rotary=rotary
        )
        sl = slice(2 * i, 2 * i + 4)
        kk[sl, sl] += k
        mm[sl, sl] += m
        pp[sl, sl] += p
    for d in geometry.disks:
        j = int(np.argmin(np.abs(z - d.z)))
        mm[2 * j, 2 * j] += d.mass
        mm[2 * j + 1, 2 * j + 1] += d.inertia_transverse
        pp[2 * j + 1, 2 * j + 1] += d.inertia_polar
    rigid = np.zeros((2 * n, 2))
    rigid[0::2, 0] = 1.0
    rigid[0::2, 1] = z
    rigid[1::2, 1] = 1.0
    return Shaft(z, mm, kk, pp, rigid, n - 1)


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body mass properties in the rotor frame.

    Attributes
    ----------
    mass : float
        [kg].
    cg_to_pivot : float
        Height of the centre of mass above O [m].
    inertia_transverse : float
        Diametral inertia about O [kg m^2].
    inertia_polar : float
        [kg m^2].
    """

    mass: float
    cg_to_pivot: float
    inertia_transverse: float
    inertia_polar: float


def mass_properties(geometry: RotorGeometry) -> MassProperties:
    """Closed-form mass properties of the shaft sections (hollow cylinders) and disks.

    A tube of mass m, radii r_o, r_i and length l, centred at z_c, has
    I_polar = m (r_o^2 + r_i^2) / 2 and the diametral inertia about O
    m (3 (r_o^2 + r_i^2) + l^2) / 12 + m z_c^2 (parallel axes); a disk adds
    its own inertias and m z^2.
    """
    m = first = it = ip = 0.0
    z0 = geometry.bottom
    for s in geometry.sections:
        area, _ = section_properties(s)
        ms = s.material.density * area * s.length
        zc = z0 + s.length / 2
        r2 = (s.outer_diameter**2 + s.inner_diameter**2) / 4
        m += ms
        first += ms * zc
        it += ms * (3 * r2 + s.length**2) / 12 + ms * zc**2
        ip += ms * r2 / 2
        z0 += s.length
    for d in geometry.disks:
        m += d.mass
        first += d.mass * d.z
        it += d.inertia_transverse + d.mass * d.z**2
        ip += d.inertia_polar
    return MassProperties(m, first / m, it, ip)
