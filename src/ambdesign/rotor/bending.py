"""Bending modes of the shaft on its bearings, and whether the rigid-rotor analyses hold.

The shaft and disks of ``rotor.shaft`` / ``rotor.disks`` are assembled from
Timoshenko elements (:mod:`ambdesign.rotor.beam`) and supported where the
rigid rotor is supported (:mod:`ambdesign.rotor.rigid`'s stations): each
bearing's radial stiffness k_i (and radial damping) at its plane z_i, and
the rest of its tilting stiffness about O, ``k_t,i - k_i z_i^2``, as a
moment spring at that node, so the finite-element model's rigid-body limit
has the rigid model's stiffness matrix exactly; gravity's ``- m g L`` acts on
the tilt at the node nearest the CG. The active bearing enters with its
radial stiffness only (its controlled axial stiffness does not act on
bending). With the fixed-point rigid model (bearing planes unknown) every
stiffness is put at O, the fixed-point model's own reading.

Whirl against speed (Campbell)
------------------------------
Solved in a basis of the lowest ``modes`` non-spinning modes Phi of (K, M)
(``Phi^T M Phi = I``, ``Phi^T K Phi = Lambda``), for all speeds at once.
Undamped and with Lambda > 0 (a statically stable, undamped rotor) the
whirl frequencies w of ``(Lambda + W w P_r - w^2 I) v = 0`` are the
eigenvalues of the real symmetric matrix
``[[0, Lambda^1/2], [Lambda^1/2, W P_r]]`` (a symmetric linearisation of the
gyroscopic quadratic problem, Tisseur & Meerbergen 2001), solved as
one batched ``eigh``; otherwise the complex first-order matrices
``[[0, I], [-Lambda, -(D_r - j W P_r)]]`` are solved with ``eig``. Forward
whirl is w > 0 (Im lambda > 0), as in :mod:`ambdesign.rotor.rigid`.

A mode's rigid fraction is the share of its kinetic energy (M-norm) in the
rigid-body motions ``u = a + b z`` (M-orthogonal projection); at each speed
the four modes with the largest share are the rigid-body modes, the others
bending modes, numbered by frequency in each direction.

Critical speeds
---------------
The synchronous forward critical speeds of the undamped isotropic rotor
solve ``K v = W^2 (M - P) v`` (w = W in the equation above; Friswell et al.
2010, ch. 3 and 5), found directly, without a speed range. A critical
speed whose mode has less than half of its kinetic energy in rigid-body
motion is a bending critical speed; the first of them is checked against the
operating range with the separation margin API 617 asks for its
amplification factor, which is the same rule as API 684's and is computed
by the same code (:func:`ambdesign.rotor.campbell.required_margin`,
:func:`~ambdesign.rotor.campbell.separation_margin`; API 617, lateral
analysis: SM = min(26, 10 + 17 (1 - 1 / (AF - 1.5))) % above the maximum
continuous speed, none when AF < 2.5). The
amplification factor comes from the damped eigenvalue at the critical speed
(bearing damping only: no material damping is assumed, so an undamped
shaft needs the plain 26 %).

References
----------
H. D. Nelson (1980), J. Mech. Des. 102, 793-803. M. I. Friswell et al.,
*Dynamics of Rotating Machines*, 2010, ch. 3 and 5. F. Tisseur,
K. Meerbergen, "The quadratic eigenvalue problem", SIAM Review 43 (2001)
235-286. API Standard 617, 8th ed. (2014); API Standard 684, 2nd ed. (2005).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.constants import GRAVITY
from ambdesign.model import Design, RotorGeometry
from ambdesign.rotor.beam import DEFAULT_ELEMENTS, MassProperties, Shaft, assemble_shaft, mass_properties

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: non-spinning modes kept for the Campbell diagram (the lowest, the two rigid ones included):
#: the first bending branch within 1e-5 of the full model undamped and 0.5 % with non-proportional
#: bearing damping (tests/test_bending_reference.py); the critical speeds and the gate use the
#: full model
DEFAULT_MODES = 6
#: a critical speed whose mode has less than this share of kinetic energy in rigid-body motion bends
BENDING_SHARE = 0.5
#: bending modes drawn as mode shapes and in the Campbell diagram
SHOWN_MODES = 3


@dataclass(frozen=True)
class Support:
    """A bearing as the beam model sees it.

    Attributes
    ----------
    name : str
    z : float
        Plane [m].
    radial_stiffness : float
        [N/m] at the plane.
    moment_stiffness : float
        Rotational spring at the plane [N m/rad] (the bearing's tilting
        stiffness about O less ``k z^2``).
    radial_damping : float
        [N s/m].
    """

    name: str
    z: float
    radial_stiffness: float
    moment_stiffness: float = 0.0
    radial_damping: float = 0.0


@dataclass(frozen=True, eq=False)
class BeamRotor:
    """The supported finite-element rotor.

    Attributes
    ----------
    shaft : Shaft
        Free shaft and disks.
    stiffness_matrix, damping_matrix : ndarray, shape (2N, 2N)
        K with the supports (and ``- m g L``), D of the supports.
    supports : tuple of Support
    """

    shaft: Shaft
    stiffness_matrix: FloatArray
    damping_matrix: FloatArray
    supports: tuple[Support, ...]

    @property
    def mass_matrix(self) -> FloatArray:
        """M [kg ...]."""
        return self.shaft.mass_matrix

    @property
    def polar_matrix(self) -> FloatArray:
        """P [kg m^2 ...]."""
        return self.shaft.polar_matrix


def support(
    geometry: RotorGeometry,
    supports: tuple[Support, ...],
    *,
    gravity: bool = True,
    elements: int = DEFAULT_ELEMENTS,
    shear: bool = True,
    rotary: bool = True,
) -> BeamRotor:
    """Assemble the shaft with supports at their planes (and ``- m g L`` at the CG node when ``gravity``)."""
    props = mass_properties(geometry)
    planes = tuple(s.z for s in supports) + ((props.cg_to_pivot,) if gravity else ())
    shaft = assemble_shaft(geometry, planes, elements=elements, shear=shear, rotary=rotary)
    k = shaft.stiffness_matrix.copy()
    d = np.zeros_like(k)
    for s in supports:
        j = shaft.node(s.z)
        k[2 * j, 2 * j] += s.radial_stiffness
        k[2 * j + 1, 2 * j + 1] += s.moment_stiffness
        d[2 * j, 2 * j] += s.radial_damping
    if gravity:
        j = shaft.node(props.cg_to_pivot)
        k[2 * j + 1, 2 * j + 1] -= props.mass * GRAVITY * props.cg_to_pivot
    return BeamRotor(shaft, k, d, supports)


def supports_of(rigid: Any) -> tuple[Support, ...]:
    """The rigid rotor model's bearings as beam supports (module docstring).

    The fixed-point model's totals act at O, without bearing damping (the
    rigid model mixes it with its modal damping): its bending modes are then
    taken as undamped, which asks the larger API 617 margin.
    """
    if rigid.stations is None:  # fixed-point: all of it at O
        kc = rigid.stiffness_matrix
        mgl = rigid.mass * GRAVITY * rigid.cg_to_pivot
        return (Support("O (fixed-point)", 0.0, float(kc[0, 0]), float(kc[1, 1]) + mgl, 0.0),)
    out = []
    for s in rigid.stations:
        z = s.position
        out.append(
            Support(
                s.name, z, s.radial_stiffness, s.tilt_stiffness - s.radial_stiffness * z * z, s.radial_damping
            )
        )
    return tuple(out)


def rigid_fraction(rotor: BeamRotor, shapes: ComplexArray) -> FloatArray:
    """Share of each mode's kinetic energy in rigid-body motion (M-orthogonal projection).

    Parameters
    ----------
    shapes : ndarray, shape (..., 2N)
        Nodal mode vectors.
    """
    m, r = rotor.mass_matrix, rotor.shaft.rigid_basis
    c = r.T @ m  # (2, 2N)
    g = c @ r
    a = shapes @ c.T  # (..., 2)
    proj = np.einsum("...i,ij,...j->...", a.conj(), np.linalg.inv(g), a).real
    total = np.einsum("...i,ij,...j->...", shapes.conj(), m, shapes).real
    return np.asarray(proj / total, dtype=float)


@dataclass(frozen=True, eq=False)
class Whirl:
    """Whirl eigenvalues of the beam rotor over speed.

    Attributes
    ----------
    speed : ndarray, shape (n,)
        [rad/s].
    eigenvalues : ndarray, shape (n, 2r)
        lambda [1/s], forward when Im > 0.
    rigid_fraction : ndarray, shape (n, 2r)
        Kinetic-energy share in rigid-body motion.
    """

    speed: FloatArray
    eigenvalues: ComplexArray
    rigid_fraction: FloatArray

    def bending(self, direction: int) -> FloatArray:
        """Bending whirl frequencies [rad/s], shape (k, n), ascending, in one direction (+1 / -1).

        At each speed the four modes with the largest rigid fraction are left
        out; ``k`` is the smallest count found at any speed.
        """
        rigid = np.argsort(-self.rigid_fraction, axis=1)[:, :4]
        mask = np.ones(self.eigenvalues.shape, bool)
        np.put_along_axis(mask, rigid, False, axis=1)
        im = self.eigenvalues.imag
        sel = mask & (direction * im > 0)
        k = int(sel.sum(axis=1).min())
        f = np.where(sel, np.abs(im), np.inf)
        return np.sort(f, axis=1)[:, :k].T


def modes_at_rest(rotor: BeamRotor) -> tuple[FloatArray, FloatArray]:
    """Eigenvalues w^2 (ascending) and M-orthonormal modes (columns) of ``K v = w^2 M v``.

    By the Cholesky factor of M (positive definite) and numpy's symmetric
    ``eigh``: scipy stays off ``check``'s import path.
    """
    c = np.linalg.cholesky(rotor.mass_matrix)
    ci = np.linalg.inv(c)
    lam, y = np.linalg.eigh(ci @ rotor.stiffness_matrix @ ci.T)
    return lam, ci.T @ y


def whirl(rotor: BeamRotor, speed: FloatArray, *, modes: int = DEFAULT_MODES) -> Whirl:
    """Whirl eigenvalues at every speed in the basis of the lowest ``modes`` modes (module docstring).

    Undamped, the whirl frequencies w are the eigenvalues of the real matrices
    ``[[0, I], [Lambda, W P_r]]`` (``w [v, w v] = ...``, lambda = j w): with
    Lambda > 0 in their symmetric form (one batched ``eigh``), else by ``eig``.
    Damped, the complex first-order matrices are solved.
    """
    w = np.asarray(speed, dtype=float)
    lam, phi = modes_at_rest(rotor)
    r = min(modes, lam.size)
    lam, phi = lam[:r], phi[:, :r]
    pr = phi.T @ rotor.polar_matrix @ phi
    dr = phi.T @ rotor.damping_matrix @ phi
    v: NDArray[Any]
    if not dr.any() and lam.min() > 0:
        s = np.sqrt(lam)
        a = np.zeros((w.size, 2 * r, 2 * r))
        a[:, :r, r:] = np.diag(s)
        a[:, r:, :r] = np.diag(s)
        a[:, r:, r:] = w[:, None, None] * pr
        om, x = np.linalg.eigh(a)
        v = x[:, :r, :] / s[None, :, None]  # modal coordinates, (n, r, 2r)
        ev = 1j * om.astype(complex)
    elif not dr.any():
        a = np.zeros((w.size, 2 * r, 2 * r))
        a[:, :r, r:] = np.eye(r)
        a[:, r:, :r] = np.diag(lam)
        a[:, r:, r:] = w[:, None, None] * pr
        om_c, v = np.linalg.eig(a)
        v = v[:, :r, :]
        ev = 1j * om_c.astype(complex)
    else:
        a = np.zeros((w.size, 2 * r, 2 * r), complex)
        a[:, :r, r:] = np.eye(r)
        a[:, r:, :r] = -np.diag(lam)
        a[:, r:, r:] = -dr + 1j * w[:, None, None] * pr
        ev, x = np.linalg.eig(a)
        v = x[:, :r, :]
    # kinetic-energy share in rigid-body motion, in modal coordinates (Phi^T M Phi = I)
    c = rotor.shaft.rigid_basis.T @ rotor.mass_matrix @ phi  # (2, r)
    g = np.linalg.inv(rotor.shaft.rigid_basis.T @ rotor.mass_matrix @ rotor.shaft.rigid_basis)
    proj = np.einsum("ir,nrk->nik", c, v)
    share = (
        np.einsum("nik,ij,njk->nk", proj.conj(), g, proj).real / np.einsum("nrk,nrk->nk", v.conj(), v).real
    )
    return Whirl(w, np.asarray(ev, dtype=complex), np.asarray(share, dtype=float))


def whirl_full(rotor: BeamRotor, speed: float) -> ComplexArray:
    """All eigenvalues of the full first-order matrices at one speed (no reduction) [1/s]."""
    n = rotor.mass_matrix.shape[0]
    minv = np.linalg.inv(rotor.mass_matrix)
    a = np.zeros((2 * n, 2 * n), complex)
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ rotor.stiffness_matrix
    a[n:, n:] = -minv @ (rotor.damping_matrix - 1j * speed * rotor.polar_matrix)
    return np.asarray(np.linalg.eigvals(a), dtype=complex)


@dataclass(frozen=True)
class Critical:
    """A synchronous forward critical speed of the beam rotor.

    Attributes
    ----------
    name : str
        ``"bending 1"`` ... or ``"rigid"``.
    speed : float
        [rad/s].
    rigid_fraction : float
        Kinetic-energy share of its mode in rigid-body motion.
    damping_ratio : float
        Of the damped eigenvalue nearest j W at that speed (0: undamped).
    amplification_factor : float
        API 684 / 617 AF (inf when undamped).
    required_margin : float
        API 617 separation margin above the maximum operating speed (fraction).
    margin : float
        ``(W_c - W_max) / W_max`` (negative when inside or below the range).
    """

    name: str
    speed: float
    rigid_fraction: float
    damping_ratio: float
    amplification_factor: float
    required_margin: float
    margin: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI; an infinite AF is null)."""
        af = self.amplification_factor
        return {
            "name": self.name,
            "speed": self.speed,
            "rigid_fraction": self.rigid_fraction,
            "damping_ratio": self.damping_ratio,
            "amplification_factor": af if math.isfinite(af) else None,
            "required_margin": self.required_margin,
            "margin": self.margin,
        }


def synchronous_speeds(rotor: BeamRotor) -> tuple[FloatArray, FloatArray]:
    """Forward synchronous critical speeds [rad/s] ascending, and their modes' rigid fractions.

    Solves ``K v = W^2 (M - P) v`` (module docstring) as ``K^-1 (M - P) v = W^-2 v``
    (K of a supported rotor is non-singular; M - P need not be definite); only
    real positive W^2 count.
    """
    try:
        kinv = np.linalg.inv(rotor.stiffness_matrix)
    except np.linalg.LinAlgError:  # a rigid-body motion without support: its W^-2 is 0 (dropped)
        kinv = np.linalg.pinv(rotor.stiffness_matrix)
    nu, vec = np.linalg.eig(kinv @ (rotor.mass_matrix - rotor.polar_matrix))
    scale = np.abs(nu).max()
    ok = (np.abs(nu.imag) <= 1e-9 * np.abs(nu)) & (nu.real > 1e-14 * scale)
    w2, v = 1.0 / nu.real[ok], vec[:, ok].T
    order = np.argsort(w2)
    return np.sqrt(w2[order]), rigid_fraction(rotor, v[order].astype(complex))


def criticals(rotor: BeamRotor, max_speed: float) -> tuple[Critical, ...]:
    """Every forward synchronous critical speed, named, with its API 617 margin above ``max_speed``."""
    from ambdesign.rotor.campbell import amplification_factor, required_margin, separation_margin

    speeds, share = synchronous_speeds(rotor)
    out = []
    nb = 0
    for w, f in zip(speeds, share, strict=True):
        bends = f < BENDING_SHARE
        nb += int(bends)
        zeta = 0.0
        if rotor.damping_matrix.any():
            lam = whirl_full(rotor, float(w))
            near = lam[np.argmin(np.abs(lam - 1j * w))]
            zeta = float(-near.real / abs(near))
        af = float(amplification_factor(zeta))
        margin, _ = separation_margin(float(w), (0.0, max_speed))
        out.append(
            Critical(
                f"bending {nb}" if bends else "rigid",
                float(w),
                float(f),
                zeta,
                af,
                required_margin(af, below=False),
                margin,
            )
        )
        if nb >= SHOWN_MODES:
            break
    return tuple(out)


@dataclass(frozen=True, eq=False)
class Bending:
    """Bending modes of a design's shaft, and the rigid rotor checked against them.

    Attributes
    ----------
    reason : str or None
        Why nothing was computed (no ``rotor.shaft``, a bearing off the shaft); None when computed.
    elements : int
        Beam elements.
    z : ndarray, shape (N,)
        Node heights [m].
    supports : tuple of Support
    disk_z : ndarray, shape (d,)
        Heights of the disks [m].
    geometry : MassProperties or None
        Mass properties of the shaft and disks (closed form).
    stated : MassProperties or None
        The spec's ``rotor`` mass properties (those of the rigid analyses).
    mass_differences : tuple of (str, float)
        Relative differences geometry vs stated: mass, inertia_transverse,
        inertia_polar, and the CG height difference over the shaft length.
    free_free : ndarray, shape (k,)
        First free-free bending frequencies at rest [rad/s].
    shape_frequencies : ndarray, shape (k,)
        First supported bending frequencies at rest [rad/s].
    shapes : ndarray, shape (k, N)
        Their displacement shapes u(z) at the nodes, largest |u| = 1.
    speed : ndarray, shape (n,)
        Campbell speeds [rad/s]: the analysis grid's points from its lowest speed to the
        larger of its highest and 1.25 x the first bending critical speed.
    forward, backward : ndarray, shape (k, n)
        Bending whirl frequencies [rad/s].
    rigid_forward, rigid_backward : ndarray, shape (2, n)
        The beam model's rigid-body whirl frequencies [rad/s].
    criticals : tuple of Critical
        Forward synchronous critical speeds up to the third bending one.
    rigid_speeds : ndarray, shape (2,)
        Speeds where the rigid model's modes are compared (0 and the maximum operating speed).
    rigid_eigenvalues, beam_eigenvalues : ndarray, shape (2, 4)
        Undamped rigid-model eigenvalues and the nearest rigid-body eigenvalues of the beam model [1/s].
    rigid_difference : float
        Largest ``|lambda_rigid - lambda_beam| / |lambda_beam|``.
    max_speed : float
        Maximum operating speed [rad/s].
    note : str
        The rigid model's note (how the bearings were placed).
    """

    reason: str | None
    elements: int = 0
    z: FloatArray = field(default_factory=lambda: np.zeros(0))
    supports: tuple[Support, ...] = ()
    disk_z: FloatArray = field(default_factory=lambda: np.zeros(0))
    geometry: MassProperties | None = None
    stated: MassProperties | None = None
    mass_differences: tuple[tuple[str, float], ...] = ()
    free_free: FloatArray = field(default_factory=lambda: np.zeros(0))
    shape_frequencies: FloatArray = field(default_factory=lambda: np.zeros(0))
    shapes: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    speed: FloatArray = field(default_factory=lambda: np.zeros(0))
    forward: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    backward: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    rigid_forward: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    rigid_backward: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    criticals: tuple[Critical, ...] = ()
    rigid_speeds: FloatArray = field(default_factory=lambda: np.zeros(0))
    rigid_eigenvalues: ComplexArray = field(default_factory=lambda: np.zeros((0, 0), complex))
    beam_eigenvalues: ComplexArray = field(default_factory=lambda: np.zeros((0, 0), complex))
    rigid_difference: float = 0.0
    max_speed: float = 0.0
    note: str = ""

    @property
    def first(self) -> Critical | None:
        """The first bending critical speed (None when none was found)."""
        return next((c for c in self.criticals if c.name != "rigid"), None)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        if self.reason is not None:
            return {"computed": False, "reason": self.reason}

        def cx(a: ComplexArray) -> list[list[list[float]]]:
            return [[[float(v.real), float(v.imag)] for v in row] for row in a]

        assert self.geometry is not None
        assert self.stated is not None
        return {
            "computed": True,
            "elements": self.elements,
            "z": self.z.tolist(),
            "supports": [s.__dict__ for s in self.supports],
            "disk_z": self.disk_z.tolist(),
            "geometry": self.geometry.__dict__,
            "stated": self.stated.__dict__,
            "mass_differences": dict(self.mass_differences),
            "free_free": self.free_free.tolist(),
            "shape_frequencies": self.shape_frequencies.tolist(),
            "shapes": self.shapes.tolist(),
            "speed": self.speed.tolist(),
            "forward": self.forward.tolist(),
            "backward": self.backward.tolist(),
            "criticals": [c.to_dict() for c in self.criticals],
            "rigid_speeds": self.rigid_speeds.tolist(),
            "rigid_eigenvalues": cx(self.rigid_eigenvalues),
            "beam_eigenvalues": cx(self.beam_eigenvalues),
            "rigid_difference": self.rigid_difference,
            "max_speed": self.max_speed,
            "note": self.note,
        }


def _at_rest(rotor: BeamRotor, count: int, rigid: int) -> tuple[FloatArray, FloatArray]:
    """First ``count`` bending frequencies [rad/s] and shapes (k, 2N) at rest, ``rigid`` rigid modes out."""
    n = min(rotor.mass_matrix.shape[0], count + rigid)
    lam, vec = modes_at_rest(rotor)
    lam, vec = lam[:n], vec[:, :n]
    share = rigid_fraction(rotor, vec.T.astype(complex))
    keep = np.sort(np.argsort(-share)[rigid:])
    return np.sqrt(np.abs(lam[keep])), vec[:, keep].T


def _compare(rigid: Any, rotor: BeamRotor, speeds: FloatArray) -> tuple[ComplexArray, ComplexArray, float]:
    """Undamped rigid-model eigenvalues, the nearest beam rigid-body ones, the largest relative difference."""
    import dataclasses

    undamped = dataclasses.replace(rigid, damping_matrix=np.zeros((2, 2)))
    ours = np.linalg.eigvals(undamped.state_matrices(speeds))
    bare = dataclasses.replace(rotor, damping_matrix=np.zeros_like(rotor.damping_matrix))
    w = whirl(bare, speeds)
    top = np.argsort(-w.rigid_fraction, axis=1)[:, :4]
    beam = np.take_along_axis(w.eigenvalues, top, axis=1)
    matched = np.empty_like(ours)
    worst = 0.0
    for i in range(speeds.size):
        for j, v in enumerate(ours[i]):
            k = int(np.argmin(np.abs(beam[i] - v)))
            matched[i, j] = beam[i, k]
            worst = max(worst, float(abs(v - beam[i, k]) / max(abs(beam[i, k]), 1e-300)))
    return ours, matched, worst


def analyse(design: Design, results: Any, *, elements: int = DEFAULT_ELEMENTS) -> Bending:
    """Analysis entry point ``bending``: the beam model on the rigid model's bearings (module docstring).

    A model whose numbers are not finite (sections or disks many decades apart
    in size) or whose eigen-solve fails gives a result with the reason instead.
    """
    try:
        out = _analyse(design, results, elements=elements)
    except np.linalg.LinAlgError as exc:
        return Bending(f"the beam model's eigen-solve failed ({exc}): check the shaft's dimensions")
    if out.reason is None and not _finite(out):
        return Bending(
            "the beam model's results are not finite numbers: check that the shaft's sections, disks "
            "and bearings are of comparable scale"
        )
    return out


def _finite(b: Bending) -> bool:
    """Whether every number a gate, table or figure reads is finite."""
    arrays = (
        b.z,
        b.free_free,
        b.shape_frequencies,
        b.shapes,
        b.forward,
        b.backward,
        b.rigid_forward,
        b.rigid_backward,
        b.rigid_eigenvalues,
        b.beam_eigenvalues,
    )
    scalars = [b.rigid_difference, *(v for _, v in b.mass_differences)]
    scalars += [x for c in b.criticals for x in (c.speed, c.margin, c.required_margin, c.rigid_fraction)]
    return all(np.all(np.isfinite(a)) for a in arrays) and all(math.isfinite(x) for x in scalars)


def _analyse(design: Design, results: Any, *, elements: int) -> Bending:
    """:func:`analyse` without its guard."""
    from ambdesign.rotor.rigid import analyse_model

    geometry = design.rotor.geometry
    if geometry is None:
        return Bending("no rotor.shaft in the spec (shaft sections and disks give the bending modes)")
    rigid = analyse_model(design, results)
    sup = supports_of(rigid)
    lo, hi = geometry.bottom, geometry.top
    off = [s for s in sup if not lo - 1e-9 <= s.z <= hi + 1e-9]
    if off:
        s = off[0]
        return Bending(
            f"the plane of bearing {s.name} (z = {s.z * 1e3:.4g} mm) lies off the shaft "
            f"({lo * 1e3:.4g} to {hi * 1e3:.4g} mm): extend rotor.shaft or move rotor.shaft_bottom"
        )
    rotor = support(geometry, sup, elements=elements)
    r = design.rotor
    props = mass_properties(geometry)
    stated = MassProperties(r.mass, r.cg_to_pivot, r.inertia_transverse, r.inertia_polar)
    diffs = (
        ("mass", props.mass / stated.mass - 1),
        ("inertia_transverse", props.inertia_transverse / stated.inertia_transverse - 1),
        ("inertia_polar", props.inertia_polar / stated.inertia_polar - 1),
        ("cg_to_pivot", (props.cg_to_pivot - stated.cg_to_pivot) / (hi - lo)),
    )
    free = support(geometry, (), gravity=False, elements=elements)
    free_f, _ = _at_rest(free, SHOWN_MODES, 2)
    shape_f, vec = _at_rest(rotor, SHOWN_MODES, 2)
    u = vec[:, 0::2]
    scale = u[np.arange(u.shape[0]), np.argmax(np.abs(u), axis=1)]
    max_speed = design.analysis.operating_max
    crit = criticals(rotor, max_speed)
    first = next((c for c in crit if c.name != "rigid"), None)
    a = design.analysis
    top = max(a.speed_max, 1.25 * first.speed) if first is not None else a.speed_max
    speed = np.linspace(a.speed_min, top, a.speed_points)
    w = whirl(rotor, speed)
    compare = np.array([0.0, max_speed])
    ours, beam, worst = _compare(rigid, rotor, compare)
    fwd, bwd = w.bending(+1), w.bending(-1)
    rf = _rigid_branches(w, +1)
    rb = _rigid_branches(w, -1)
    return Bending(
        None,
        elements=rotor.shaft.elements,
        z=rotor.shaft.z,
        supports=sup,
        disk_z=np.array([d.z for d in geometry.disks], dtype=float),
        geometry=props,
        stated=stated,
        mass_differences=diffs,
        free_free=free_f,
        shape_frequencies=shape_f,
        shapes=u / scale[:, None],
        speed=speed,
        forward=fwd[:SHOWN_MODES],
        backward=bwd[:SHOWN_MODES],
        rigid_forward=rf,
        rigid_backward=rb,
        criticals=crit,
        rigid_speeds=compare,
        rigid_eigenvalues=ours,
        beam_eigenvalues=beam,
        rigid_difference=worst,
        max_speed=max_speed,
        note=rigid.note,
    )


def _rigid_branches(w: Whirl, direction: int) -> FloatArray:
    """The rigid-body whirl frequencies [rad/s], shape (k <= 2, n), in one direction."""
    top = np.argsort(-w.rigid_fraction, axis=1)[:, :4]
    ev = np.take_along_axis(w.eigenvalues, top, axis=1)
    sel = direction * ev.imag > 0
    k = int(sel.sum(axis=1).min())
    f = np.where(sel, np.abs(ev.imag), np.inf)
    return np.sort(f, axis=1)[:, :k].T
