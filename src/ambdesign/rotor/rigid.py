"""Equations of motion of the rigid rotor on its magnetic bearings.

The rotor has four degrees of freedom ``q = [x, y, theta_x, theta_y]``: the
radial displacement of the pivot O (the centre of the thrust disk, the
origin of the model frame) and the tilts about the x and y axes. With the
spin speed W(t) and the angular acceleration alpha = W'::

    M q'' + (D + W G) q' + alpha G q + K q = f(t)

(Friswell et al. 2010, sec. 5.2 and eq. 5.32 for the alpha term). The
unbalance (eccentricity e of the CG, at height L above O) gives, with the
unbalance angle phi(t) = integral of W dt, the force at the CG
``m e (W^2 cos phi + alpha sin phi, W^2 sin phi - alpha cos phi)`` and its
moment about O.

Two assemblies
--------------
``fixed-point`` (default; the paper's eq. 1-4): translation and tilt are
decoupled, ``M = diag(m, m, I_t, I_t)``, ``K = diag(k_r, k_r, k_t - m g L,
k_t - m g L)`` with the bearing totals k_r and k_t about O, and the
gyroscopic coupling I_a W between the two tilts.

``free`` (every passive bearing has a ``position``): the general free rigid
rotor in O coordinates. The CG lies at height L, so the mass matrix couples
translation and tilt through m L; bearing i (radial stiffness k_i at height
z_i, tilting stiffness k_t,i about O) contributes
``[[k_i, k_i z_i], [k_i z_i, k_t,i]]`` to the (translation, tilt) pair of
each plane. The transverse inertia about the CG is ``I_t - m L^2``. The
modes couple into cylindrical and conical whirl. With L = 0 and
sum k_i z_i = 0 this is the fixed-point model again.

Complex coordinates
-------------------
Every bearing here is isotropic (same stiffness in x and y), so the four
real equations reduce exactly to two complex ones in
``u = [x + j y, theta_y - j theta_x]`` (the displacement of O, and the tilt
written as the displacement per unit height it causes)::

    Mc u'' + (Dc - j W I_a E) u' - j alpha I_a E u + Kc u = Fc (W^2 - j alpha) e^{j phi}

with ``E = diag(0, 1)`` and real symmetric 2x2 ``Mc``, ``Dc``, ``Kc``,
``Fc = m e [1, L]``. A solution ``u(t) ~ e^{lambda t}`` whirls forward (with
the spin, counter-clockwise seen from +z) when Im(lambda) > 0 and backward
when Im(lambda) < 0, which is the whirl direction of the eigenvector in real
coordinates, exactly, even at zero speed where the real form's forward and
backward pairs are degenerate. The displacement at height z is
``u[0] + z u[1]``.

Sign note: the paper's eq. 3-4 as extracted pair the gyroscopic term with an
unbalance moment rotating against it, which would make the unbalance drive
the backward whirl. The consistent form (the moment is r x F of the
unbalance force at the CG) drives the forward whirl: the synchronous
forward crossing W_f^2 = K / (I_t - I_a) is the tilt critical speed under
unbalance (Genta 2005, sec. 4.6: rotors with I_a > I_t have none).

Damping
-------
One damping model acts on every mode the same way: ``Rotor.damping_ratio``
zeta is modal damping of the non-spinning undamped modes,
``Dc += Mc Phi diag(2 zeta w_i) Phi^T Mc`` with mass-normalised modes Phi
(``Phi^T Mc Phi = I``, ``Phi^T Kc Phi = diag(lambda_i)``) and
``w_i = sqrt(|lambda_i|)`` (Friswell et al. 2010, sec. 2.3.2), which is
``2 zeta Mc^(1/2) |Mc^(-1/2) Kc Mc^(-1/2)|^(1/2) Mc^(1/2)``, the square-root
member of Caughey's series (Caughey and O'Kelly 1965). A divergent mode
(``lambda_i < 0``) gets the same ratio of its rate as a stable one gets of
its frequency, so the spinning rotor's stability figures do not depend on
which modes are stable. The fixed-point model's Kc and Mc are diagonal, so
its damping is the paper's decoupled equations with the same ratio,
``2 zeta sqrt(k_r m)`` on translation and ``2 zeta sqrt(|k_t - m g L| I_t)`` on
tilt. The same Dc is used by the Campbell diagram, the spinning-rotor
stability, the unbalance response and the run-up. A passive bearing's
``radial_damping`` c acts at its plane like its stiffness:
``[[c, c z], [c z, c z^2]]``; in the fixed-point model only the diagonal
terms are kept, and the tilt term only for bearings with a position.

References
----------
Yeh (2015), eq. 1-5. M. I. Friswell, J. E. T. Penny, S. D. Garvey,
A. W. Lees, *Dynamics of Rotating Machines*, Cambridge University Press,
2010. G. Genta, *Dynamics of Rotating Systems*, Springer, 2005. T. K. Caughey
and M. E. J. O'Kelly, "Classical normal modes in damped linear dynamic
systems", J. Appl. Mech. 32 (1965) 583-588.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.constants import GRAVITY
from ambdesign.model import Design

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
Assembly = Literal["fixed-point", "free"]


@dataclass(frozen=True)
class Plane:
    """An axial plane where the radial displacement is checked: a clearance plane.

    Attributes
    ----------
    name : str
        Plane name (``"II bottom"``, a ``rotor.clearances`` name, ``"CG"``).
    z : float
        Height above the pivot O [m].
    radial : float
        Radial clearance at the plane [m] (the run-up's limit; inf: none stated).
    limit : float
        Steady vibration limit at the plane [m] (inf: none stated).
    """

    name: str
    z: float
    radial: float = float("inf")
    limit: float = float("inf")


@dataclass(frozen=True)
class Station:
    """One bearing as the free rigid rotor sees it, about the pivot O.

    Attributes
    ----------
    name : str
        Bearing name (``"active"`` for the active bearing).
    radial_stiffness : float
        k_i [N/m].
    tilt_stiffness : float
        k_t,i about O [N m/rad].
    coupling : float
        k_xt,i = -dF_x/dtheta about O [N/rad] (``k_i z_i`` for a force at plane z_i).
    position : float
        Plane of its radial force z_i = k_xt,i / k_i, where its coupling vanishes [m].
    axial_force : float
        Its axial force on the rotor [N] (for the parallel-axis rule when the plane moves).
    radial_damping : float
        [N s/m].
    basis : str
        Where the numbers come from (for the model's note).
    """

    name: str
    radial_stiffness: float
    tilt_stiffness: float
    coupling: float
    position: float
    axial_force: float = 0.0
    radial_damping: float = 0.0
    basis: str = ""


@dataclass(frozen=True, eq=False)
class RotorModel:
    """The assembled rotor, in the complex coordinates ``u = [x + j y, theta_y - j theta_x]``.

    Attributes
    ----------
    assembly : {"fixed-point", "free"}
        Which model was assembled (see the module docstring).
    mass_matrix : ndarray, shape (2, 2)
        Mc [kg, kg m, kg m^2].
    damping_matrix : ndarray, shape (2, 2)
        Dc, bearing plus modal damping [N s/m, N s, N m s].
    stiffness_matrix : ndarray, shape (2, 2)
        Kc including ``- m g L`` on the tilt [N/m, N, N m].
    inertia_polar : float
        I_a [kg m^2]; the gyroscopic matrix is ``-j I_a diag(0, 1)``.
    unbalance : ndarray, shape (2,)
        Fc = m e [1, L] [kg m, kg m^2]: the forcing is Fc (W^2 - j alpha) e^{j phi}.
    mass, inertia_transverse, cg_to_pivot : float
        m [kg], I_t about O [kg m^2], L [m] (for the mode classification).
    planes : tuple of Plane
        Planes where displacements are reported.
    note : str
        One sentence naming the model (and, for the fixed-point one, the
        assumption and why it is used); every output that depends on the
        model carries it.
    stations : tuple of Station or None
        The free rotor's bearings (None for the fixed-point model), for the
        static-stability fixes.
    """

    assembly: Assembly
    mass_matrix: FloatArray
    damping_matrix: FloatArray
    stiffness_matrix: FloatArray
    inertia_polar: float
    unbalance: FloatArray
    mass: float
    inertia_transverse: float
    cg_to_pivot: float
    planes: tuple[Plane, ...]
    note: str = ""
    stations: tuple[Station, ...] | None = None

    @property
    def decoupled(self) -> bool:
        """True when translation and tilt are uncoupled (no off-diagonal terms)."""
        off = (self.mass_matrix[0, 1], self.damping_matrix[0, 1], self.stiffness_matrix[0, 1])
        return all(v == 0.0 for v in off)

    def gyroscopic_matrix(self) -> ComplexArray:
        """Gc = -j I_a diag(0, 1) [kg m^2], multiplying W u' (and alpha u)."""
        g = np.zeros((2, 2), complex)
        g[1, 1] = -1j * self.inertia_polar
        return g

    def state_matrices(self, speed: FloatArray) -> ComplexArray:
        """First-order matrices of ``w = [u, u']`` at each speed (Campbell form).

        Parameters
        ----------
        speed : ndarray, shape (n,)
            Spin speeds W [rad/s].

        Returns
        -------
        ndarray, shape (n, 4, 4)
            ``[[0, I], [-Mc^-1 Kc, -Mc^-1 (Dc + W Gc)]]``.
        """
        w = np.asarray(speed, dtype=float)
        minv = np.linalg.inv(self.mass_matrix)
        a = np.zeros((w.size, 4, 4), complex)
        a[:, 0:2, 2:4] = np.eye(2)
        a[:, 2:4, 0:2] = -minv @ self.stiffness_matrix
        a[:, 2:4, 2:4] = -(minv @ self.damping_matrix) - w[:, None, None] * (minv @ self.gyroscopic_matrix())
        return a

    def momentum_state_matrices(self, speed: FloatArray) -> ComplexArray:
        """First-order matrices of ``w = [u, p]``, ``p = Mc u' + W Gc u`` (run-up form).

        With this state the acceleration term ``alpha Gc u`` is absorbed, so the
        matrix depends on the speed only: ``u' = Mc^-1 (p - W Gc u)``,
        ``p' = -Dc u' - Kc u + f``.

        Returns
        -------
        ndarray, shape (n, 4, 4)
        """
        w = np.asarray(speed, dtype=float)[:, None, None]
        minv = np.linalg.inv(self.mass_matrix)
        mg = minv @ self.gyroscopic_matrix()
        d = self.damping_matrix
        a = np.zeros((w.shape[0], 4, 4), complex)
        a[:, 0:2, 0:2] = -w * mg
        a[:, 0:2, 2:4] = minv
        a[:, 2:4, 0:2] = -self.stiffness_matrix + w * (d @ mg)
        a[:, 2:4, 2:4] = -(d @ minv)
        return a

    def real_matrices(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The real 4-DOF matrices M, G, D, K for ``q = [x, y, theta_x, theta_y]``.

        ``M q'' + (D + W G) q' + K q = f``; G is skew (``G[2, 3] = I_a``,
        ``G[3, 2] = -I_a``: the paper's eq. 3-4).

        Returns
        -------
        M, G, D, K : ndarray, shape (4, 4)
        """
        return (
            _real_form(self.mass_matrix),
            _real_form(self.gyroscopic_matrix()),
            _real_form(self.damping_matrix),
            _real_form(self.stiffness_matrix),
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "assembly": self.assembly,
            "mass_matrix": self.mass_matrix.tolist(),
            "damping_matrix": self.damping_matrix.tolist(),
            "stiffness_matrix": self.stiffness_matrix.tolist(),
            "inertia_polar": self.inertia_polar,
            "planes": [{"name": p.name, "z": p.z, "radial": p.radial, "limit": p.limit} for p in self.planes],
            "note": self.note,
        }


# u = T q with q = [x, y, theta_x, theta_y]; the complex equations are T times the real ones.
_T = np.array([[1, 1j, 0, 0], [0, 0, -1j, 1]])
_T_STACKED = np.vstack([_T.real, _T.imag])


def _real_form(c: NDArray[Any]) -> FloatArray:
    """Real 4x4 matrix R of a complex 2x2 one C (isotropic rotor): T R = C T, R real."""
    rhs = c @ _T
    out: FloatArray = np.linalg.solve(_T_STACKED, np.vstack([rhs.real, rhs.imag]))
    return out


def eig_blocks(a: ComplexArray, *, decoupled: bool) -> tuple[ComplexArray, ComplexArray]:
    """Eigen-decomposition of a batch of first-order matrices, one batched solve.

    Parameters
    ----------
    a : ndarray, shape (n, 4, 4)
        First-order matrices with states ``[u_r, u_phi, v_r, v_phi]``
        (:meth:`RotorModel.state_matrices` or :meth:`RotorModel.momentum_state_matrices`).
    decoupled : bool
        When translation and tilt are uncoupled, the translation block (states
        0, 2; independent of the speed) is solved once and the tilt block
        (states 1, 3) as an (n, 2, 2) batch.

    Returns
    -------
    lam : ndarray, shape (n, 4)
        Eigenvalues [1/s].
    vec : ndarray, shape (n, 4, 4)
        Right eigenvectors (column j for ``lam[:, j]``).
    """
    if not decoupled:
        lam, vec = np.linalg.eig(a)
        return lam, vec
    n = a.shape[0]
    lam = np.empty((n, 4), complex)
    vec = np.zeros((n, 4, 4), complex)
    for block, idx in enumerate(([0, 2], [1, 3])):
        sub = a[:1] if block == 0 else a
        lb, vb = np.linalg.eig(sub[:, idx][:, :, idx])
        cols = [2 * block, 2 * block + 1]
        lam[:, cols] = lb
        for r, i in enumerate(idx):
            vec[:, i, cols[0] : cols[1] + 1] = vb[:, r, :]
    return lam, vec


def modal_damping(mass: FloatArray, stiffness: FloatArray, ratio: float) -> FloatArray:
    """Damping matrix giving every non-spinning undamped mode the damping ratio ``ratio``.

    ``D = M Phi diag(2 zeta w_i) Phi^T M`` with ``Phi^T M Phi = I`` (Friswell et
    al. 2010, sec. 2.3.2), with ``w_i = sqrt(|lambda_i|)``: a mode of negative
    stiffness (a divergent one) is damped by the same ratio of its rate as the
    others. :func:`modal_damping_batch` on a stack of one.

    Parameters
    ----------
    mass, stiffness : ndarray, shape (n, n)
        Symmetric M (positive definite) and K.
    ratio : float
        zeta.

    Returns
    -------
    ndarray, shape (n, n)
    """
    out: FloatArray = modal_damping_batch(mass[None], stiffness[None], np.array([ratio]))[0]
    return out


def modal_damping_batch(mass: FloatArray, stiffness: FloatArray, ratio: FloatArray) -> FloatArray:
    """:func:`modal_damping` of a stack of (M, K, zeta), one batched solve.

    Parameters
    ----------
    mass, stiffness : ndarray, shape (v, n, n)
    ratio : ndarray, shape (v,)

    Returns
    -------
    ndarray, shape (v, n, n)
        Zero where zeta = 0.
    """
    out = np.zeros_like(mass, dtype=float)
    live = np.flatnonzero(ratio != 0.0)
    if live.size == 0:
        return out
    m, k = mass[live], stiffness[live]
    chol = np.linalg.cholesky(m)
    linv = np.linalg.inv(chol)
    linv_t = np.swapaxes(linv, -1, -2)
    lam, vec = np.linalg.eigh(linv @ k @ linv_t)
    phi = linv_t @ vec  # mass-normalised
    omega = np.sqrt(np.abs(lam))  # a divergent mode (lambda < 0) is damped by the same ratio
    mphi = m @ phi
    diag = np.zeros_like(m)
    idx = np.arange(m.shape[-1])
    diag[:, idx, idx] = 2.0 * ratio[live, None] * omega
    out[live] = mphi @ diag @ np.swapaxes(mphi, -1, -2)
    return out


#: ring geometry results by their exact inputs (see :func:`_rings`); oldest dropped first
_RING_MEMO: dict[str, Any] = {}
_RING_MEMO_SIZE = 64


def _ring_key(bearing: Any) -> str:
    """The inputs of the fast ring model, exactly (``repr`` of the floats, which tells -0.0 from 0.0)."""
    return repr((bearing.name, bearing.rotor_rings, bearing.stator_rings))


def _rings(bearing: Any) -> Any:
    """``compute_bearing`` about O, shared by every bearing with exactly the same ring inputs.

    The fast ring model reads only the bearing's name and its rotor and stator
    rings (``ambdesign.magnets.rings.compute_bearing``), so variants of a
    study that differ elsewhere (stated stiffnesses, masses, gaps) share one
    computation. The key is the ``repr`` of those inputs: exact for floats
    (it tells -0.0 from 0.0), unlike equality.
    """
    key = _ring_key(bearing)
    hit = _RING_MEMO.get(key)
    if hit is None:
        from ambdesign.magnets.rings import compute_bearing

        hit = compute_bearing(bearing)
        if len(_RING_MEMO) >= _RING_MEMO_SIZE:
            _RING_MEMO.pop(next(iter(_RING_MEMO)))
        _RING_MEMO[key] = hit
    return hit


def bearing_plane(bearing: Any) -> tuple[float | None, str]:
    """Plane of a passive bearing's radial force [m], and where it comes from.

    A stated ``position`` wins; else the ring geometry's force centre
    (``ambdesign.magnets.rings``: the point where its force-tilt coupling
    vanishes, ``e = k_xt / k_r`` about O); else unknown (None).
    """
    if bearing.position is not None:
        return float(bearing.position), "stated position"
    if bearing.has_geometry:
        return float(_rings(bearing).tilt_centre), "force centre of its rings"
    return None, "no position or ring geometry"


def stations(design: Design, bearings: Any) -> tuple[Station, ...] | None:
    """Every bearing's station for the free rigid rotor, or None when a plane is unknown.

    With ``use: geometry`` (or geometry alone) the rings give k_i, k_t,i and
    the coupling directly (``ambdesign.magnets.rings.compute_bearing`` about
    O). With stated stiffnesses (``use: stated``, or no rings) they act at the
    bearing's plane (:func:`bearing_plane`): coupling ``k_i z_i`` with the
    stated k_t,i about O. The active bearing acts at its ``position``.
    """
    out = []
    for p, b in zip(bearings.passive, design.passive_bearings, strict=True):
        if p.source == "geometry" and b.position is None:
            r = _rings(b)
            out.append(
                Station(
                    b.name,
                    r.radial_stiffness,
                    r.tilt_stiffness,
                    r.coupling,
                    float(r.tilt_centre),
                    r.axial_force,
                    b.radial_damping,
                    "ring geometry (stiffnesses and coupling)",
                )
            )
            continue
        z, where = bearing_plane(b)
        if z is None:
            return None
        basis = f"{p.source} stiffnesses at the {where}, z = {z * 1e3:.4g} mm"
        out.append(
            Station(
                b.name,
                p.radial_stiffness,
                p.tilt_stiffness,
                p.radial_stiffness * z,
                z,
                p.axial_force,
                b.radial_damping,
                basis,
            )
        )
    ab = design.active_bearing
    if ab.position is None:
        return None
    z = float(ab.position)
    out.append(Station("active", ab.radial_stiffness, ab.tilt_stiffness, ab.radial_stiffness * z, z))
    return tuple(out)


def uses_free_rotor(design: Design, bearings: Any = None) -> bool:
    """True when the free rigid rotor is the model (every bearing plane known, not overridden).

    Planes are known from stated ``position``s or ring geometry
    (:func:`bearing_plane`); ``rotor.model: fixed-point`` overrides.
    """
    if design.rotor.model == "fixed-point":
        return False
    if design.rotor.model == "free":
        return True
    if not design.passive_bearings:
        return False
    if design.active_bearing.position is None:
        return False
    return all(b.position is not None or b.has_geometry for b in design.passive_bearings)


FIXED_POINT_ASSUMPTION = (
    "fixed-point model (the paper's eq. 1-4): pivot O held radially, translation and tilt "
    "decoupled, the coupling m L and sum k_i z_i assumed zero"
)


def model_note(design: Design, kind: Assembly, station_list: tuple[Station, ...] | None) -> str:
    """One sentence naming the rotor model and, for the fixed-point one, why it is used."""
    if kind == "fixed-point":
        if design.rotor.model == "fixed-point":
            why = "asked for by rotor.model"
        else:
            missing = [b.name for b in design.passive_bearings if b.position is None and not b.has_geometry]
            why = (
                f"bearing plane unknown for {', '.join(missing)} (no position or ring geometry)"
                if missing
                else "no bearing plane known"
            )
        return f"Assumed: {FIXED_POINT_ASSUMPTION}; {why}."
    parts = [f"{s.name}: {s.basis}" for s in (station_list or ()) if s.basis]
    return "Free rigid rotor (translation and tilt coupled through m L and sum k_i z_i); " + (
        "; ".join(parts) + "." if parts else "bearings at their stated positions."
    )


def planes(design: Design) -> tuple[Plane, ...]:
    """The clearance planes where the radial displacement is checked (:mod:`ambdesign.rotor.clearance`)."""
    from ambdesign.rotor.clearance import clearances

    return tuple(Plane(c.name, c.z, c.radial, c.limit) for c in clearances(design))


def assemble(design: Design, bearings: Any, *, assembly: Assembly | None = None) -> RotorModel:
    """Assemble the rotor model of a design (:func:`assemble_batch` of one).

    Parameters
    ----------
    design : Design
    bearings : BearingTotals
        ``results["bearings"]`` (per-bearing and total stiffnesses).
    assembly : {"fixed-point", "free"}, optional
        Force an assembly; default: ``free`` when :func:`uses_free_rotor`,
        else ``fixed-point``.

    Returns
    -------
    RotorModel

    Raises
    ------
    DesignError
        ``free`` asked for while a bearing plane is unknown.
    """
    return assemble_batch([design], [bearings], assembly=assembly)[0]


def _matrices(
    design: Design, bearings: Any, kind: Assembly, st: tuple[Station, ...] | None
) -> tuple[list[float], list[float], list[float]]:
    """Entries [00, 01, 11] of Mc, Kc and the bearing part of Dc (module docstring)."""
    rotor = design.rotor
    m, it, L = rotor.mass, rotor.inertia_transverse, rotor.cg_to_pivot
    mgl = m * GRAVITY * L
    if kind == "fixed-point":
        c_r = sum(b.radial_damping for b in design.passive_bearings)
        c_t = sum(b.radial_damping * b.position**2 for b in design.passive_bearings if b.position is not None)
        return [m, 0.0, it], [bearings.radial_stiffness, 0.0, bearings.tilt_stiffness - mgl], [c_r, 0.0, c_t]
    if st is None:
        from ambdesign.errors import DesignError

        missing = [b.name for b in design.passive_bearings if b.position is None and not b.has_geometry]
        raise DesignError(
            "free-rotor model: expected a position or ring geometry for every bearing, instead "
            f"received none for {missing or ['active']!r}"
        )
    k = [0.0, 0.0, 0.0]
    c = [0.0, 0.0, 0.0]
    for s in st:
        k = [k[0] + s.radial_stiffness, k[1] + s.coupling, k[2] + s.tilt_stiffness]
        z = s.position
        c = [c[0] + s.radial_damping * 1.0, c[1] + s.radial_damping * z, c[2] + s.radial_damping * (z * z)]
    k[2] -= mgl
    return [m, m * L, it], k, c


def _stack(entries: list[list[float]]) -> FloatArray:
    """(v, 2, 2) symmetric matrices from their entries [00, 01, 11]."""
    e = np.array(entries, dtype=float).reshape(-1, 3)
    out = np.empty((e.shape[0], 2, 2))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1] = e[:, 0], e[:, 1], e[:, 1], e[:, 2]
    return out


def assemble_batch(
    designs: Sequence[Design], bearings: Sequence[Any], *, assembly: Assembly | None = None
) -> list[RotorModel]:
    """Rotor models of many designs, the modal damping solved as one stack.

    Each variant's matrices are those of the module docstring; the ring
    geometry that places a bearing is computed once for every set of equal
    ring inputs (:func:`_rings`).

    Parameters
    ----------
    designs : sequence of Design
    bearings : sequence of BearingTotals
        ``results["bearings"]`` of each.
    assembly : {"fixed-point", "free"}, optional
        As :func:`assemble`, for every variant.

    Returns
    -------
    list of RotorModel

    Raises
    ------
    DesignError
        ``free`` asked for while a bearing plane of a variant is unknown.
    """
    kinds: list[Assembly] = [assembly or ("free" if uses_free_rotor(d) else "fixed-point") for d in designs]
    sts = [stations(d, b) if k == "free" else None for d, b, k in zip(designs, bearings, kinds, strict=True)]
    parts = [_matrices(d, b, k, st) for d, b, k, st in zip(designs, bearings, kinds, sts, strict=True)]
    mc = _stack([p[0] for p in parts])
    kc = _stack([p[1] for p in parts])
    dc = _stack([p[2] for p in parts])
    ratio = np.array([d.rotor.damping_ratio for d in designs], dtype=float)
    dc = dc + modal_damping_batch(mc, kc, ratio)
    out = []
    for i, (d, kind, st) in enumerate(zip(designs, kinds, sts, strict=True)):
        rotor = d.rotor
        m, L = rotor.mass, rotor.cg_to_pivot
        out.append(
            RotorModel(
                assembly=kind,
                mass_matrix=mc[i],
                damping_matrix=dc[i],
                stiffness_matrix=kc[i],
                inertia_polar=rotor.inertia_polar,
                unbalance=m * rotor.eccentricity * np.array([1.0, L]),
                mass=m,
                inertia_transverse=rotor.inertia_transverse,
                cg_to_pivot=L,
                planes=planes(d),
                note=model_note(d, kind, st),
                stations=st,
            )
        )
    return out


def analyse(design: Design, results: Any) -> RotorModel:
    """Analysis entry point ``rotor_model`` (:func:`analyse_batch` of one)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[RotorModel]:
    """Batch entry point of ``rotor_model`` (:data:`ambdesign.analyses.BATCHED`)."""
    return assemble_batch(designs, [r["bearings"] for r in results])


def analyse_model(design: Design, results: Any) -> RotorModel:
    """The design's rotor model, ``results["rotor_model"]`` (computed once per design)."""
    model: RotorModel = results["rotor_model"]
    return model
