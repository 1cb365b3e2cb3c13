"""Passive permanent-magnet ring bearings from their geometry (coaxial, axially magnetised rings).

The fast exact method for the nominal coaxial pose. Every ring is a rigid
magnet (mu_r = 1, the model magpylib uses too) with uniform axial polarization
J [T]; a ring's ``mu_r`` is not used (for NdFeB, mu_r ~ 1.05, the self- and
mutual demagnetisation it neglects changes forces by a few per cent).
It is represented twice, each time exactly:

- as a **source**, by its two azimuthal surface-current sheets (the outer
  cylinder carrying K = J / mu_0, the inner one -J / mu_0), whose field is a
  sum of coaxial-loop terms integrated analytically over the sheet height;
- as a **target**, by its two charged faces (sigma = +J on the top face, -J on
  the bottom one), on which the source field acts.

With M(a, b, u) the mutual inductance of two coaxial loops (radii a, b, axial
distance u) and N its antiderivative in u, every quantity of the bearing is a
short sum over face edges, source sheets and sheet ends:

- axial force: the flux of the source through the target's faces, closed form
  in K, E and Pi (the elliptic-integral force between coaxial cylinders of
  Robertson et al. [1]_ and Ravaud et al. [2]_, rings as differences of
  cylinders);
- radial stiffness: from the radial field on the face edges,
  ``k_r = -pi sum_f sigma_f [rho H_rho]_{r_i}^{r_o}`` (the azimuthal mean of
  dH_x/dx on a face integrates to its rim);
- axial stiffness: the current-sheet pair formula ``dF_z/dz = sum K K' M`` at
  the sheet-end distances (a separate assembly; Earnshaw's k_z = -2 k_r [3]_
  is then a check, not an input);
- tilting stiffness about the pivot and the force-tilt coupling: second
  derivatives of the energy of the target's face charges when the rotor turns
  about the pivot; the azimuthal integrals are done by hand, the radial one
  by Gauss-Legendre quadrature of the closed-form field over each face.

Derivation of the tilt terms (a face at height w above the pivot, charge
sigma, scalar potential psi of the source with H = -grad psi): a face point
r0 = (rho cos phi, rho sin phi, w) turned by theta about the y axis through
the pivot moves by (w, 0, -x0) theta - (x0, 0, w) theta^2 / 2, so

    U_tt = sigma int [w^2 psi_xx - 2 w x0 psi_xz + x0^2 psi_zz - x0 psi_x - w psi_z] dA
    U_tx = sigma int [w psi_xx - x0 psi_xz] dA

and with the azimuthal means, div H = 0 and curl H = 0 on the face, per face

    U_tt = 2 pi sigma { -w^2/2 [rho H_rho] + w dG/dz + w [Q] + 1/2 [rho^3 H_rho] - G/2 }
    U_tx = 2 pi sigma { -w/2 [rho H_rho] + 1/2 dG/dz }

where [.] is the difference between the face's outer and inner rim,
G = int rho^2 H_rho d rho and Q = int rho H_z d rho (the flux / (2 pi mu_0)).
Moving the pivot by d gives the parallel-axis rule checked in the tests:
k_t(p) = k_t(e) + (e - p) F_z + (e - p)^2 k_r, e = p + U_tx / k_r the point
where the coupling vanishes (F_z positive up).

References
----------
.. [1] W. Robertson, B. Cazzolato, A. Zander, "A simplified force equation for
   coaxial cylindrical magnets and thin coils", IEEE Trans. Magn. 47(8),
   2045-2049, 2011.
.. [2] R. Ravaud, G. Lemarquand, V. Lemarquand, C. Depollier, "Analytical
   calculation of the magnetic field created by permanent-magnet rings",
   IEEE Trans. Magn. 44(8), 2008; "Discussion about the analytical calculation
   of the magnetic field created by permanent magnets", Prog. Electromagn.
   Res. B 11, 2009; R. Ravaud, G. Lemarquand, "Comparison of the coulombian
   and amperian current models for calculating the magnetic field produced by
   radially magnetized arc-shaped permanent magnets", PIER 95, 2009.
.. [3] S. Earnshaw, Trans. Camb. Phil. Soc. 7, 97-112, 1842; for coaxial
   magnets sum_i dF_i/dx_i = 0 gives dF_z/dz = 2 k_r.
.. [4] J. C. Maxwell, A Treatise on Electricity and Magnetism, vol. 2, art. 701
   (mutual inductance of coaxial circles); F. W. Grover, Inductance
   Calculations, 1946, ch. 13. Elliptic integrals: :mod:`ambdesign.magnets.elliptic`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DesignError
from ambdesign.magnets.elliptic import ellipkm_e, elliprj
from ambdesign.magnets.result import Method, PassiveBearingResult, result_from_moments
from ambdesign.model import PassiveBearing, Ring

FloatArray = NDArray[np.float64]

#: vacuum permeability [H/m] (CODATA 2022, as scipy.constants.mu_0; not imported
#: from scipy here because ``import scipy.constants`` costs ~0.2 s on the
#: ``ambdesign check`` path: tests assert equality with scipy.constants.mu_0).
MU_0 = 1.25663706127e-6

#: Gauss-Legendre nodes per face sub-interval for the tilt integrals; the
#: quadrature converges geometrically (tests: 1e-9 relative at this count for
#: gaps down to 2 % of the ring width).
QUADRATURE_NODES = 32


# --------------------------------------------------------------------------
# Coaxial-loop kernels (per mu_0, lengths in m)
# --------------------------------------------------------------------------


def loop_mutual(a: FloatArray, b: FloatArray, u: FloatArray) -> FloatArray:
    """Mutual inductance of coaxial loops per mu_0, M / mu_0 [m].

    M = mu_0 s [(1 - m/2) K(m) - E(m)], s^2 = (a + b)^2 + u^2, m = 4 a b / s^2
    (Maxwell [4]_, art. 701).

    Parameters
    ----------
    a, b : ndarray
        Loop radii [m] (> 0), broadcastable.
    u : ndarray
        Axial distance [m].
    """
    s2 = (a + b) ** 2 + u * u
    m = 4.0 * a * b / s2
    k, e = ellipkm_e(m)
    return np.asarray(np.sqrt(s2) * ((1.0 - 0.5 * m) * k - e), dtype=float)


def loop_mutual_du(a: FloatArray, b: FloatArray, u: FloatArray) -> FloatArray:
    """dM/du per mu_0 [1]: (u / s) [K - (2 - m) E / (2 (1 - m))] (the loop-loop force law).

    Obtained from :func:`loop_mutual` with dK/dm = (E - (1 - m) K) / (2 m (1 - m)),
    dE/dm = (E - K) / (2 m) (DLMF 19.4.1); force on loop 2 along +u:
    F = I_1 I_2 dM/du.
    """
    s2 = (a + b) ** 2 + u * u
    m = 4.0 * a * b / s2
    k, e = ellipkm_e(m)
    return np.asarray(u / np.sqrt(s2) * (k - (2.0 - m) * e / (2.0 * (1.0 - m))), dtype=float)


def loop_mutual_and_du(a: FloatArray, b: FloatArray, u: FloatArray) -> FloatArray:
    """M / mu_0 and dM/du / mu_0 from one evaluation of K and E, stacked on a new first axis."""
    s2 = (a + b) ** 2 + u * u
    m = 4.0 * a * b / s2
    k, e = ellipkm_e(m)
    s = np.sqrt(s2)
    return np.stack([s * ((1.0 - 0.5 * m) * k - e), u / s * (k - (2.0 - m) * e / (2.0 * (1.0 - m)))])


def loop_mutual_integral(a: FloatArray, b: FloatArray, u: FloatArray) -> FloatArray:
    """N(u) = int_0^u M(a, b, s) ds per mu_0 [m^2] (odd in u).

    Integrating M = mu_0 a b int_0^pi cos(phi) / sqrt(rho^2 + u^2) dphi
    (rho^2 = a^2 + b^2 - 2 a b cos phi) over u, by parts in phi and with
    phi = pi - 2 t:

        N / mu_0 = u s (K - E) / 2 - 2 a b u (a - b)^2 R_J(0, 1 - m, 1, 1 - n) / (3 s (a + b)^2)

    with s^2 = (a + b)^2 + u^2, m = 4ab / s^2, n = 4ab / (a + b)^2 (the Pi term
    of Robertson et al. [1]_ written with Carlson's R_J; it vanishes for a = b).
    """
    a, b, u = np.broadcast_arrays(a, b, u)
    s2 = (a + b) ** 2 + u * u
    s = np.sqrt(s2)
    m = 4.0 * a * b / s2
    k, e = ellipkm_e(m)
    out = 0.5 * u * s * (k - e)
    d2 = (a - b) ** 2
    unequal = d2 > 0.0
    if np.any(unequal):
        au, bu, uu, su, mu = a[unequal], b[unequal], u[unequal], s[unequal], m[unequal]
        p = d2[unequal] / (au + bu) ** 2
        rj = elliprj(0.0, 1.0 - mu, 1.0, p)
        out[unequal] -= 2.0 * au * bu * uu * d2[unequal] * rj / (3.0 * su * (au + bu) ** 2)
    return np.asarray(out, dtype=float)


# --------------------------------------------------------------------------
# Ring decomposition
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Sheets:
    """Current sheets of source rings: radius, signed J [T] (K = J / mu_0), ends [m]."""

    radius: FloatArray
    j: FloatArray
    lo: FloatArray
    hi: FloatArray


@dataclass(frozen=True)
class _Faces:
    """Charged faces of target rings: height, radii [m], signed charge density [T]."""

    z: FloatArray
    r_in: FloatArray
    r_out: FloatArray
    sigma: FloatArray


def _sheets(rings: tuple[Ring, ...]) -> _Sheets:
    rad, j, lo, hi = [], [], [], []
    for r in rings:
        for radius, sign in ((r.outer_radius, 1.0), (r.inner_radius, -1.0)):
            if radius > 0.0:
                rad.append(radius)
                j.append(sign * r.polarization)
                lo.append(r.z - r.height / 2)
                hi.append(r.z + r.height / 2)
    return _Sheets(*(np.asarray(v, dtype=float) for v in (rad, j, lo, hi)))


def _faces(rings: tuple[Ring, ...]) -> _Faces:
    z, ri, ro, sg = [], [], [], []
    for r in rings:
        for dz, sign in ((r.height / 2, 1.0), (-r.height / 2, -1.0)):
            z.append(r.z + dz)
            ri.append(r.inner_radius)
            ro.append(r.outer_radius)
            sg.append(sign * r.polarization)
    return _Faces(*(np.asarray(v, dtype=float) for v in (z, ri, ro, sg)))


def _check_rings(bearing: PassiveBearing) -> None:
    """Reject geometry the model cannot take (expected ..., instead received ...)."""
    for side, rings in (("rotor", bearing.rotor_rings), ("stator", bearing.stator_rings)):
        for i, r in enumerate(rings):
            if not (0.0 <= r.inner_radius < r.outer_radius) or not r.height > 0.0:
                raise DesignError(
                    f"bearing {bearing.name!r} {side} ring {i}: expected 0 <= inner_radius < "
                    f"outer_radius and height > 0, instead received {r!r}"
                )
    for i, r in enumerate(bearing.rotor_rings):
        for k, s in enumerate(bearing.stator_rings):
            radial = r.inner_radius < s.outer_radius and s.inner_radius < r.outer_radius
            axial = abs(r.z - s.z) < (r.height + s.height) / 2
            if radial and axial:
                raise DesignError(
                    f"bearing {bearing.name!r}: expected rotor and stator rings apart, instead "
                    f"received rotor ring {i} overlapping stator ring {k}"
                )


# --------------------------------------------------------------------------
# Fields of the source sheets on the target faces
# --------------------------------------------------------------------------


def _rho_h_rho(src: _Sheets, rho: FloatArray, z: FloatArray, kernel: Any) -> FloatArray:
    """sum over sheets of -J [kernel(a, rho, z - lo) - kernel(a, rho, z - hi)], shape of rho.

    With ``kernel = loop_mutual`` this is 2 pi mu_0 rho H_rho (H of the source
    at (rho, z)); with ``loop_mutual_du`` its z-derivative; with
    ``loop_mutual_integral`` and the sign flipped, 2 pi mu_0 Q = the flux of the
    source through the disc of radius rho at height z. Kernels returning a
    stack (:func:`loop_mutual_and_du`) give a stack of results. Both sheet ends
    go through one kernel call (the per-call overhead dominates at these sizes).
    """
    r = rho[..., None]
    zz = z[..., None]
    u = np.stack(np.broadcast_arrays(zz - src.lo, zz - src.hi))
    val = kernel(src.radius, r, u)
    diff = np.take(val, 0, axis=-u.ndim) - np.take(val, 1, axis=-u.ndim)
    return np.asarray(-(diff * src.j).sum(axis=-1), dtype=float)


@functools.lru_cache(maxsize=8)
def _gauss_legendre(nodes: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (computed once per count)."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    return np.asarray(x, dtype=float), np.asarray(w, dtype=float)


def _quadrature(
    faces: _Faces, breaks: FloatArray, nodes: int
) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """Gauss-Legendre nodes over every face, split at source radii inside the face.

    Returns (face index, rho, weight), flat arrays.
    """
    x, w = _gauss_legendre(nodes)
    idx, rho, wt = [], [], []
    for f in range(faces.z.size):
        lo, hi = faces.r_in[f], faces.r_out[f]
        cuts = np.unique(np.concatenate(([lo, hi], breaks[(breaks > lo) & (breaks < hi)])))
        a, b = cuts[:-1, None], cuts[1:, None]
        half = (b - a) / 2
        rho.append(((a + b) / 2 + half * x).ravel())
        wt.append((half * w).ravel())
        idx.append(np.full(rho[-1].size, f, dtype=np.intp))
    return np.concatenate(idx), np.concatenate(rho), np.concatenate(wt)


@dataclass(frozen=True)
class _Moments:
    """Energy derivatives of the rotor rings in the stator field (rotor frame)."""

    force: float  # F_z [N]
    radial: float  # U_xx = k_r [N/m]
    axial: float  # dF_z/dz by the sheet-pair formula [N/m]
    coupling: float  # U_tx about the pivot [N/rad]
    tilt: float  # U_tt about the pivot [N m/rad]


def _moments(bearing: PassiveBearing, pivot: float, nodes: int) -> _Moments:
    src = _sheets(bearing.stator_rings)
    tgt = _faces(bearing.rotor_rings)
    two_pi_mu0 = 2.0 * math.pi * MU_0

    # rim values: [.]_{r_in}^{r_out} of each face; inner rims of discs (r = 0) carry nothing
    rims = np.stack([tgt.r_out, tgt.r_in], axis=-1)  # (faces, 2)
    sign = np.array([1.0, -1.0])
    zr = np.broadcast_to(tgt.z[:, None], rims.shape)
    live = rims > 0.0
    rr = np.where(live, rims, 1.0)
    p_rim = np.where(live, _rho_h_rho(src, rr, zr, loop_mutual), 0.0) / two_pi_mu0  # rho H_rho [A]
    q_rim = -np.where(live, _rho_h_rho(src, rr, zr, loop_mutual_integral), 0.0) / two_pi_mu0
    d_p = (p_rim * sign).sum(-1)  # [rho H_rho]
    d_q = (q_rim * sign).sum(-1)  # [Q] = int rho H_z d rho over the face [A m]
    d_p3 = (p_rim * rims**2 * sign).sum(-1)  # [rho^3 H_rho]

    # G = int rho^2 H_rho d rho and dG/dz by quadrature over each face
    fi, rho, wt = _quadrature(tgt, src.radius, nodes)
    zq = tgt.z[fi]
    p_q, dp_q = _rho_h_rho(src, rho, zq, loop_mutual_and_du) / two_pi_mu0
    g = np.bincount(fi, weights=wt * rho * p_q, minlength=tgt.z.size)
    dg = np.bincount(fi, weights=wt * rho * dp_q, minlength=tgt.z.size)

    w = tgt.z - pivot
    c = 2.0 * math.pi * tgt.sigma
    force = float((c * d_q).sum())
    radial = float((-0.5 * c * d_p).sum())
    coupling = float((c * (-0.5 * w * d_p + 0.5 * dg)).sum())
    tilt = float((c * (-0.5 * w * w * d_p + w * dg + w * d_q + 0.5 * d_p3 - 0.5 * g)).sum())

    # dF_z/dz from the rotor's own current sheets against the stator's (sheet-pair formula)
    tsh = _sheets(bearing.rotor_rings)
    ends = (
        (tsh.hi[:, None] - src.lo, 1.0),
        (tsh.lo[:, None] - src.hi, 1.0),
        (tsh.hi[:, None] - src.hi, -1.0),
        (tsh.lo[:, None] - src.lo, -1.0),
    )
    ra, rb = tsh.radius[:, None], src.radius[None, :]
    jj = tsh.j[:, None] * src.j[None, :]
    axial = sum(float((s * jj * loop_mutual(ra, rb, u)).sum()) for u, s in ends) / MU_0
    return _Moments(force=force, radial=radial, axial=axial, coupling=coupling, tilt=tilt)


def compute_bearing(
    bearing: PassiveBearing,
    *,
    method: Method = "fast",
    pivot: float = 0.0,
) -> PassiveBearingResult:
    """Axial force, radial, axial and tilting stiffness and coupling of a ring bearing.

    Parameters
    ----------
    bearing : PassiveBearing
        With ring geometry (``rotor_rings`` and ``stator_rings``; the stator is
        fixed, the rotor rings move with the rotor).
    method : {"fast", "reference"}
        ``fast``: the closed forms of this module (about a millisecond);
        ``reference``: magpylib meshing with refinement
        (:func:`ambdesign.magnets.reference.compute_reference`, seconds).
    pivot : float
        Axial position of the tilt pivot in the rotor frame [m] (O = 0).

    Returns
    -------
    PassiveBearingResult

    Raises
    ------
    DesignError
        Geometry missing, inconsistent or with overlapping rotor and stator rings.
    """
    if not bearing.has_geometry:
        raise DesignError(
            f"bearing {bearing.name!r}: expected rotor and stator ring geometry, "
            "instead received stated values only"
        )
    _check_rings(bearing)
    if method == "reference":
        from ambdesign.magnets.reference import compute_reference

        return compute_reference(bearing, pivot=pivot)
    if method != "fast":
        raise DesignError(f"expected method 'fast' or 'reference', instead received {method!r}")
    mo = _moments(bearing, pivot, QUADRATURE_NODES)
    return result_from_moments(
        bearing.name,
        "fast",
        pivot,
        force=mo.force,
        radial=mo.radial,
        axial_instability=mo.axial,
        coupling=mo.coupling,
        tilt=mo.tilt,
    )


# --------------------------------------------------------------------------
# Parameter studies
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyPoint:
    """One variant of a parameter study.

    Attributes
    ----------
    label : str
        Short label, e.g. ``"3+4"`` or ``"count=4"``.
    values : dict of str to str
        The parameter values of this variant, as the user gave them.
    bearings : tuple of PassiveBearingResult
        Every geometry-based passive bearing of the variant.
    """

    label: str
    values: dict[str, str]
    bearings: tuple[PassiveBearingResult, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "label": self.label,
            "values": dict(self.values),
            "bearings": [b.to_dict() for b in self.bearings],
        }


@dataclass(frozen=True)
class PassiveStudy:
    """A parameter study of passive bearings (trade-off radial stiffness vs axial instability).

    Attributes
    ----------
    parameters : tuple of str
        Parameter paths varied (e.g. ``"II.rotor_stack.count"``).
    studied : tuple of str
        Names of the bearings the parameters belong to.
    points : tuple of StudyPoint
        The variants, in the order given.
    """

    parameters: tuple[str, ...]
    studied: tuple[str, ...]
    points: tuple[StudyPoint, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "parameters": list(self.parameters),
            "studied": list(self.studied),
            "points": [p.to_dict() for p in self.points],
        }


def study(
    variants: list[tuple[str, dict[str, str], tuple[PassiveBearing, ...]]],
    *,
    parameters: tuple[str, ...],
    studied: tuple[str, ...],
    method: Method = "fast",
    pivot: float = 0.0,
) -> PassiveStudy:
    """Compute every geometry-based bearing of every variant.

    Parameters
    ----------
    variants : list of (label, values, bearings)
        Built by the caller (the CLI edits the spec and converts it).
    parameters, studied : tuple of str
        For the record: what was varied and which bearings it belongs to.
    method, pivot
        As :func:`compute_bearing`.
    """
    points = tuple(
        StudyPoint(
            label,
            values,
            tuple(
                compute_bearing(b, method=method, pivot=pivot) for b in bearings if b.has_geometry
            ),
        )
        for label, values, bearings in variants
    )
    return PassiveStudy(parameters=parameters, studied=studied, points=points)
