"""The run-up integrator over many rotors and accelerations at once (engine of :mod:`.runup`).

Equations and step rule are those of :mod:`ambdesign.rotor.runup`: state
``w = [u, p]``, ``w' = A(W) w + B Fc (W^2 - j alpha) e^{j phi}``, the speed
axis cut into equal speed steps, A frozen at each step's mid speed W_m and
the phase advancing by W_m h over the step (exact for a linear ramp at the
step ends). Each step is solved exactly in the eigenbasis of A (an
exponential integrator; Hochbruck and Ostermann, Acta Numerica 19, 2010,
sec. 2).

Rotating frame
--------------
Written for ``w~ = w e^{-j psi}``, psi the phase of the step rule (``phi_k +
W_m tau`` inside step k), the forcing is constant over a step and the
frozen matrix is ``A - j W_m I``, with the same eigenvectors and the
eigenvalues ``mu = lambda - j W_m``. In the eigen-coordinates x of step k
(``w = V_k x``) the step of duration h is then

    xi_k = e^{mu h} x_k + h phi_1(mu h) beta_k (W_m^2 - j alpha),
    phi_1(z) = (e^z - 1) / z,  beta_k = V_k^-1 B Fc,
    x_{k+1} = T_k xi_k,  T_k = V_{k+1}^-1 V_k,

the same solution as the fixed frame's ``z(h) = e^{Lambda h} z(0) + (e^{j W_m
h} - e^{Lambda h}) / (j W_m - Lambda) beta amp`` (Hochbruck and Ostermann,
eq. 2.9, with the phase factored out). The whirl radii ``|u|`` are unchanged
by the rotation, so peaks and envelopes come without a single ``e^{j phi}``;
T_k does not depend on the acceleration and is shared by all of them. The
only sequential work is the diagonal update and T_k per step.

At rated speed (the dwell) nothing varies, so the response has the closed
form ``x(t) = e^{mu t} x_0 + t phi_1(mu t) beta W^2`` (``z(t) = e^{Lambda t}
(z_0 - z_p) + z_p e^{j W t}`` of the fixed frame), evaluated at every
sample time at once.

Decoupled rotors (the fixed-point model): translation and tilt are two 2x2
blocks; the translation block does not depend on the speed (T is the
identity on it) and the tilt block's eigenvalues and eigenvectors have the
closed form of a 2x2 matrix (the characteristic quadratic, the larger root
first and the other from the determinant: Higham, Accuracy and Stability of
Numerical Algorithms, 2nd ed., 2002, sec. 1.8). The eigen-solves at rated
speed and of the translation block are LAPACK's, as
:func:`ambdesign.rotor.rigid.eig_blocks`.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.rotor.rigid import RotorModel

FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]
IntArray = NDArray[Any]
BoolArray = NDArray[Any]

#: ramp steps integrated per block (bounds the memory of the per-step operators)
STEP_BLOCK = 10
#: cases per block of the dwell's closed form
DWELL_BLOCK = 32
#: |z| below which phi_1 is summed as its series: above it (e^z - 1) / z loses at most
#: eps / 0.02 ~ 1e-14 relative; seven terms leave 0.02^7 / 8! ~ 3e-17
_SERIES = 0.02
_PHI1 = [1.0 / float(np.prod(np.arange(1, k + 2))) for k in range(7)]  # 1 / (k + 1)!


@dataclass(frozen=True, eq=False)
class Stack:
    """V rotor models stacked along a leading axis (one structure: all decoupled or none, same planes).

    Attributes
    ----------
    mass, damping, stiffness : ndarray, shape (V, 2, 2)
        Mc, Dc, Kc of :class:`~ambdesign.rotor.rigid.RotorModel`.
    inertia_polar : ndarray, shape (V,)
    unbalance : ndarray, shape (V, 2)
        Fc [kg m, kg m^2].
    z : ndarray, shape (V, p)
        Plane heights [m].
    decoupled : bool
    weight : ndarray, shape (V, p)
        Each plane's weight: the peaks are ``max_p weight_p |u_r + z_p u_phi|``
        (ones: the displacement [m]; one over each plane's limit: the peak as
        a fraction of its limit, so the binding plane is the one whose orbit
        is the largest fraction of its own clearance).
    """

    mass: FloatArray
    damping: FloatArray
    stiffness: FloatArray
    inertia_polar: FloatArray
    unbalance: FloatArray
    z: FloatArray
    decoupled: bool
    weight: FloatArray

    @classmethod
    def of(cls, models: Sequence[RotorModel], *, limits: FloatArray | None = None) -> Stack:
        """Stack models of one structure (see :func:`structure`).

        ``limits`` (V, p): each plane's limit [m]; the weights are their
        inverses (default ones: peaks in metres).
        """
        keys = {structure(m) for m in models}
        if len(keys) != 1:
            raise ValueError(
                f"ramp.Stack: expected models of one structure, instead received {sorted(keys)!r}"
            )
        return cls(
            np.array([m.mass_matrix for m in models], float),
            np.array([m.damping_matrix for m in models], float),
            np.array([m.stiffness_matrix for m in models], float),
            np.array([m.inertia_polar for m in models], float),
            np.array([m.unbalance for m in models], float),
            np.array([[p.z for p in m.planes] for m in models], float),
            models[0].decoupled,
            np.ones((len(models), len(models[0].planes)))
            if limits is None
            else 1.0 / np.asarray(limits, float),
        )

    @property
    def size(self) -> int:
        """V."""
        return int(self.mass.shape[0])

    def take(self, idx: IntArray) -> Stack:
        """The rotors ``idx``."""
        return Stack(
            self.mass[idx],
            self.damping[idx],
            self.stiffness[idx],
            self.inertia_polar[idx],
            self.unbalance[idx],
            self.z[idx],
            self.decoupled,
            self.weight[idx],
        )

    def gyroscopic(self) -> ComplexArray:
        """Gc = -j I_a diag(0, 1), shape (V, 2, 2)."""
        g = np.zeros((self.size, 2, 2), complex)
        g[:, 1, 1] = -1j * self.inertia_polar
        return g

    def momentum(self, speed: FloatArray) -> ComplexArray:
        """:meth:`RotorModel.momentum_state_matrices` of every rotor, speed (V, n) -> (V, n, 4, 4)."""
        w = np.asarray(speed, dtype=float)[..., None, None]
        minv = np.linalg.inv(self.mass)
        mg = minv @ self.gyroscopic()
        d = self.damping
        a = np.zeros((*w.shape[:2], 4, 4), complex)
        a[..., 0:2, 0:2] = -w * mg[:, None]
        a[..., 0:2, 2:4] = minv[:, None]
        a[..., 2:4, 0:2] = -self.stiffness[:, None] + w * (d @ mg)[:, None]
        a[..., 2:4, 2:4] = -(d @ minv)[:, None]
        return a


def structure(model: RotorModel) -> tuple[bool, int]:
    """What rotors must share to be stacked: (decoupled, number of planes)."""
    return model.decoupled, len(model.planes)


def eig_exact(a: ComplexArray, *, decoupled: bool) -> tuple[ComplexArray, ComplexArray]:
    """LAPACK eigen-decomposition of (V, n, 4, 4) matrices, block by block when decoupled.

    Per rotor the same solves as :func:`ambdesign.rotor.rigid.eig_blocks`
    (the translation block, speed-independent, from the first speed).
    """
    if not decoupled:
        lam, vec = np.linalg.eig(a)
        return lam, vec
    lam = np.empty(a.shape[:-1], complex)
    vec = np.zeros(a.shape, complex)
    for block, idx in enumerate(([0, 2], [1, 3])):
        sub = a[:, :1] if block == 0 else a
        lb, vb = np.linalg.eig(sub[..., idx, :][..., idx])
        cols = [2 * block, 2 * block + 1]
        lam[..., cols] = lb
        for r, i in enumerate(idx):
            vec[..., i, cols[0] : cols[1] + 1] = vb[..., r, :]
    return lam, vec


def eig2(a: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Closed-form eigen-decomposition of (..., 2, 2) matrices.

    ``lambda = m +- s``, ``m = (a11 + a22) / 2``, ``s = sqrt(((a11 - a22) / 2)^2
    + a12 a21)``: the root of larger modulus first, the other as det / it (no
    cancellation; Higham 2002, sec. 1.8). Eigenvector ``[a12, lambda - a11]``
    or ``[lambda - a22, a21]``, whichever is longer.

    Returns
    -------
    lam : ndarray, shape (..., 2)
    vec : ndarray, shape (..., 2, 2)
        Columns are the eigenvectors (not normalised).
    """
    a11, a12, a21, a22 = a[..., 0, 0], a[..., 0, 1], a[..., 1, 0], a[..., 1, 1]
    m = 0.5 * (a11 + a22)
    q = 0.5 * (a11 - a22)
    s = np.sqrt(q * q + a12 * a21)
    s = np.where(m.real * s.real + m.imag * s.imag < 0, -s, s)
    l1 = m + s
    det = a11 * a22 - a12 * a21
    with np.errstate(divide="ignore", invalid="ignore"):
        l2 = np.where(l1 == 0, m - s, det / np.where(l1 == 0, 1.0, l1))
    lam = np.stack([l1, l2], axis=-1)
    x = lam - a11[..., None]
    y = lam - a22[..., None]
    first = np.abs(a12)[..., None] + np.abs(x) >= np.abs(y) + np.abs(a21)[..., None]
    vec = np.empty(a.shape, complex)
    vec[..., 0, :] = np.where(first, a12[..., None], y)
    vec[..., 1, :] = np.where(first, x, a21[..., None])
    return lam, vec


def inv2(v: ComplexArray) -> ComplexArray:
    """Inverse of (..., 2, 2) matrices (the adjugate over the determinant)."""
    det = v[..., 0, 0] * v[..., 1, 1] - v[..., 0, 1] * v[..., 1, 0]
    out = np.empty(v.shape, complex)
    out[..., 0, 0] = v[..., 1, 1] / det
    out[..., 0, 1] = -v[..., 0, 1] / det
    out[..., 1, 0] = -v[..., 1, 0] / det
    out[..., 1, 1] = v[..., 0, 0] / det
    return out


def phi1(z: ComplexArray, ez: ComplexArray) -> ComplexArray:
    """phi_1(z) = (e^z - 1) / z given e^z; its Taylor series where |z| < 0.1 (no cancellation)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (ez - 1.0) / z
    small = np.abs(z) < _SERIES
    if small.any():
        zs = z[small]
        acc = np.full(zs.shape, _PHI1[-1], complex)
        for c in _PHI1[-2::-1]:
            acc *= zs
            acc += c
        out[small] = acc
    return out


@dataclass(frozen=True, eq=False)
class Basis:
    """Eigen-data of V rotors along their ramps and at rated speed (shared by every acceleration).

    Per-step arrays have the variant last, so that gathering the cases of a
    block of steps is one fancy index.

    Attributes
    ----------
    stack : Stack
    rated : ndarray, shape (V,)
        Rated speeds [rad/s].
    steps : int
        Ramp steps n.
    mu : ndarray, shape (n, 4, V)
        ``lambda - j W_m`` of each step.
    beta : ndarray, shape (n, 4, V)
        ``V_k^-1 B Fc``.
    rows : ndarray, shape (n, 2, 4, V)
        ``V_k[:2]``: the displacement ``[u_r, u_phi]`` of eigen-coordinates.
    transfer : ndarray, shape (n, m, m, V)
        ``T_k`` (the last into the rated-speed basis); m = 2 when decoupled
        (the tilt block; the identity on the translation), else 4.
    hold_mu, hold_beta : ndarray, shape (V, 4)
    hold_rows : ndarray, shape (V, 2, 4)
    dwell : ndarray, shape (V,)
        Dwell durations [s].
    dwell_steps : ndarray of int, shape (V,)
    """

    stack: Stack
    rated: FloatArray
    steps: int
    mu: ComplexArray
    beta: ComplexArray
    rows: ComplexArray
    transfer: ComplexArray
    hold_mu: ComplexArray
    hold_beta: ComplexArray
    hold_rows: ComplexArray
    dwell: FloatArray
    dwell_steps: IntArray

    @property
    def mid_speed(self) -> FloatArray:
        """Step mid speeds W_m, shape (V, n) [rad/s]."""
        dw = self.rated / self.steps
        out: FloatArray = (np.arange(self.steps) + 0.5) * dw[:, None]
        return out

    @functools.cached_property
    def dwell_tables(self) -> tuple[ComplexArray, ComplexArray, ComplexArray, ComplexArray, IntArray]:
        """Every rotor's dwell tables (:func:`dwell_tables`) and the plane rows.

        Returns
        -------
        e : ndarray, shape (V, 4, N)
        q : ndarray, shape (V, 2, N)
        q_planes : ndarray, shape (V, p, N)
            ``(q_r + z_p q_phi) weight_p``.
        rows_planes : ndarray, shape (V, p, 4)
            ``(V_h[0] + z_p V_h[1]) weight_p``: the weighted displacement at plane p of eigen-coordinates.
        n_dwell : ndarray of int, shape (V,)
        """
        e, q, _ = _dwell_tables(self, np.arange(self.stack.size))  # sample times last: BLAS products
        z, wt = self.stack.z, self.stack.weight  # (V, p)
        q_planes = (q[:, :1, :] + z[:, :, None] * q[:, 1:2, :]) * wt[:, :, None]
        rows_planes = (self.hold_rows[:, None, 0, :] + z[..., None] * self.hold_rows[:, None, 1, :]) * wt[
            ..., None
        ]
        return e, q, q_planes, rows_planes, self.dwell_steps

    @functools.cached_property
    def mid_speed2(self) -> FloatArray:
        """W_m^2, shape (n, V)."""
        return np.ascontiguousarray((self.mid_speed**2).T)


def rated_eigenvalues(stack: Stack, rated: FloatArray) -> tuple[ComplexArray, ComplexArray]:
    """LAPACK eigenvalues and vectors of A at each rotor's rated speed, (V, 4) and (V, 4, 4)."""
    lam, vec = eig_exact(stack.momentum(np.asarray(rated, float)[:, None]), decoupled=stack.decoupled)
    return lam[:, 0], vec[:, 0]


def dwell_settings(lam: ComplexArray, rated: FloatArray) -> tuple[FloatArray, IntArray]:
    """Dwell durations [s] and step counts from the eigenvalues at rated speed, (V, 4) -> (V,), (V,).

    Three periods of the slowest beat between the forcing and a whirl mode
    (capped at 5 s), 12 samples per period of the fastest beat, 50 to 4000
    samples; 1 s in 200 samples when there is no beat.
    """
    duration = np.ones(rated.shape)
    steps = np.full(rated.shape, 200, int)
    for v in range(rated.size):
        beat = np.abs(lam[v].imag - rated[v])
        beat = beat[beat > 1e-9]
        if beat.size == 0:
            continue
        duration[v] = min(5.0, 3.0 * 2 * np.pi / float(beat.min()))
        dt = 2 * np.pi / float(beat.max()) / 12.0
        steps[v] = int(min(4000, max(50, np.ceil(duration[v] / dt))))
    return duration, steps


def prepare(
    stack: Stack,
    rated: FloatArray,
    *,
    steps: int,
    dwell: tuple[FloatArray, IntArray] | None = None,
) -> Basis:
    """Eigen-data of the ramps (``steps`` equal speed steps to ``rated``) and of the dwell.

    Parameters
    ----------
    stack : Stack
    rated : ndarray, shape (V,)
        [rad/s].
    steps : int
    dwell : (ndarray, ndarray), optional
        Dwell durations [s] and sample counts per rotor (default :func:`dwell_settings`).
    """
    rated = np.asarray(rated, float)
    n_var = stack.size
    lam_h, vec_h = rated_eigenvalues(stack, rated)
    duration, n_dwell = dwell if dwell is not None else dwell_settings(lam_h, rated)
    mid = (np.arange(steps) + 0.5) * (rated / steps)[:, None]
    bf = np.zeros((n_var, 4), complex)
    bf[:, 2:] = stack.unbalance
    parts = _decoupled(stack, mid, lam_h, vec_h, bf) if stack.decoupled else _coupled(stack, mid, rated, bf)
    mu, beta, rows, transfer, lam_h, vec_h = parts
    return Basis(
        stack,
        rated,
        steps,
        mu,
        beta,
        rows,
        transfer,
        lam_h - 1j * rated[:, None],
        np.linalg.solve(vec_h, bf[..., None])[..., 0],
        vec_h[:, :2],
        np.asarray(duration, float),
        np.asarray(n_dwell, int),
    )


def _coupled(stack: Stack, mid: FloatArray, rated: FloatArray, bf: ComplexArray) -> tuple[ComplexArray, ...]:
    """Ramp eigen-data of coupled rotors: LAPACK on the 4x4 matrices (see :func:`_decoupled`)."""
    steps = mid.shape[1]
    lam, vec = eig_exact(stack.momentum(np.concatenate([mid, rated[:, None]], axis=1)), decoupled=False)
    inv = np.linalg.inv(vec)
    ramp = (
        lam[:, :steps] - 1j * mid[..., None],
        (inv[:, :steps] @ bf[:, None, :, None])[..., 0],
        vec[:, :steps, :2, :],
        inv[:, 1:] @ vec[:, :steps],
    )
    last = tuple(np.ascontiguousarray(np.moveaxis(q, 0, -1)) for q in ramp)
    return (*last, lam[:, steps], vec[:, steps])


def _decoupled(
    stack: Stack, mid: FloatArray, lam_h: ComplexArray, vec_h: ComplexArray, bf: ComplexArray
) -> tuple[ComplexArray, ...]:
    """Ramp eigen-data of decoupled rotors, element by element on (n, V) arrays.

    The tilt block ``[[a11, a12], [a21, a22]]`` (states 1, 3) of
    :meth:`Stack.momentum` entry by entry, its closed-form eigen-decomposition
    (:func:`eig2`); the translation block (states 0, 2) is the same at every
    speed (LAPACK once per rotor, as :func:`eig_exact`).

    Returns
    -------
    mu, beta, rows, transfer, lam_h, vec_h
        As :class:`Basis` (per-step arrays with the rotor last); the
        rated-speed eigenvalues and vectors with the ramp's translation block.
    """
    n_var, steps = mid.shape
    minv = np.linalg.inv(stack.mass)
    mg = minv @ stack.gyroscopic()
    dmg = stack.damping @ mg
    dminv = stack.damping @ minv
    w = np.ascontiguousarray(mid.T)  # (n, V)
    a11 = -w * mg[:, 1, 1]
    a12 = np.broadcast_to(minv[:, 1, 1] + 0j, w.shape)
    a21 = -stack.stiffness[:, 1, 1] + w * dmg[:, 1, 1]
    a22 = np.broadcast_to(-dminv[:, 1, 1] + 0j, w.shape)
    lam_r, vec_r = eig2(
        np.stack([np.stack([a11, a12], -1), np.stack([a21, a22], -1)], -2)
    )  # (n, V, 2), (n, V, 2, 2)
    inv_r = inv2(vec_r)
    tr = [0, 2]
    a0 = stack.momentum(mid[:, :1])[:, 0]
    lam_t, vec_t = np.linalg.eig(a0[:, tr][:, :, tr])  # (V, 2), (V, 2, 2): speed-independent
    inv_t = np.linalg.inv(vec_t)
    mu = np.empty((steps, 4, n_var), complex)
    mu[:, :2] = lam_t.T[None] - 1j * w[:, None, :]
    mu[:, 2:] = np.moveaxis(lam_r, -1, 1) - 1j * w[:, None, :]
    beta = np.empty((steps, 4, n_var), complex)
    beta[:, :2] = (inv_t @ bf[:, tr, None])[:, :, 0].T[None]
    beta[:, 2:] = np.moveaxis(inv_r[..., :, 1] * bf[:, 3, None], -1, 1)
    rows = np.zeros((steps, 2, 4, n_var), complex)
    rows[:, 0, :2] = vec_t[:, 0, :].T[None]
    rows[:, 1, 2:] = np.moveaxis(vec_r[..., 0, :], -1, 1)
    vec_rh = vec_h[:, [1, 3]][:, :, [2, 3]]
    nxt = np.concatenate([inv_r[1:], inv2(vec_rh)[None]], axis=0)  # (n, V, 2, 2)
    transfer = np.empty((steps, 2, 2, n_var), complex)  # nxt @ vec_r entry by entry
    for i in range(2):
        for j in range(2):
            transfer[:, i, j] = nxt[..., i, 0] * vec_r[..., 0, j] + nxt[..., i, 1] * vec_r[..., 1, j]
    # the rated-speed basis with the ramp's translation block (the same LAPACK solve)
    vec_h = vec_h.copy()
    vec_h[:, [[0], [2]], [0, 1]] = vec_t
    lam_h = lam_h.copy()
    lam_h[:, :2] = lam_t
    return mu, beta, rows, transfer, lam_h, vec_h


@dataclass(frozen=True)
class Runs:
    """Results of :func:`run` for C cases (a rotor and an acceleration each).

    Attributes
    ----------
    peak : ndarray, shape (C,)
        Peak weighted displacement over the planes, ramp and dwell
        (:attr:`Stack.weight`; [m] with unit weights); with a
        ``limit``, a case dropped once above it keeps the value that crossed it.
    history : dict of int to ndarray, shape (n + n_dwell, 2)
        For the kept cases: ``[u_r, u_phi]`` in the rotating frame at the
        ramp's step ends then the dwell samples (multiply by ``e^{j phi}``
        for the fixed frame; the moduli are the envelopes).
    """

    peak: FloatArray
    history: dict[int, ComplexArray]


def _displacement(u_r: ComplexArray, u_phi: ComplexArray, z: FloatArray) -> FloatArray:
    """Peak of |u_r + z u_phi| over the planes, (..., C), (p, ..., C) -> (..., C)."""
    out: FloatArray = np.abs(u_r + z[0] * u_phi)
    for zp in z[1:]:
        np.maximum(out, np.abs(u_r + zp * u_phi), out=out)
    return out


class _Cases:
    """The cases still integrated (columns), their per-case constants and work buffers."""

    def __init__(self, basis: Basis, vi: IntArray, acc: FloatArray, ids: IntArray) -> None:
        self.ids = ids  # original case numbers
        self.vi = vi
        self.acc = acc
        self.h = (basis.rated[vi] / basis.steps) / acc  # step durations [s]
        self.z = np.ascontiguousarray(basis.stack.z[vi].T)  # (p, C)
        self.wt = np.ascontiguousarray(basis.stack.weight[vi].T)  # (p, C)
        self.x = np.zeros((4, vi.size), complex)
        self.buffers(basis, min(STEP_BLOCK, basis.steps))

    def buffers(self, basis: Basis, nb: int) -> None:
        c, m = self.vi.size, basis.transfer.shape[1]
        self.zh, self.e, self.d, self.xi, self.tmp = (np.empty((nb, 4, c), complex) for _ in range(5))
        self.mag = np.empty((nb, 4, c))
        self.tf = np.empty((nb, m, m, c), complex)
        self.u_r, self.u_phi, self.work, self.drive = (np.empty((nb, c), complex) for _ in range(4))
        self.disp, self.scratch, self.speed2 = (np.empty((nb, c)) for _ in range(3))
        self.drive.imag[:] = -self.acc * self.h  # (W_m^2 - j alpha) h
        self.rows_phi = np.empty((nb, 2, c), complex)
        # decoupled: the translation row of V is the same at every speed
        self.rows_r = np.ascontiguousarray(basis.rows[0, 0, :2][:, self.vi])
        self.theta = basis.rated[self.vi] / basis.steps * self.h  # dw h
        self.step_turn = np.exp(-1j * self.theta)
        self.turn = np.empty((nb, c), complex)
        self.e_trans = np.exp(
            (basis.mu[0, :2][:, self.vi] + 1j * (0.5 * basis.rated[self.vi] / basis.steps)) * self.h
        )

    def keep_only(self, basis: Basis, cols: IntArray) -> None:
        self.ids, self.vi, self.acc, self.h = self.ids[cols], self.vi[cols], self.acc[cols], self.h[cols]
        self.z = np.ascontiguousarray(self.z[:, cols])
        self.wt = np.ascontiguousarray(self.wt[:, cols])
        self.x = np.ascontiguousarray(self.x[:, cols])
        self.buffers(basis, self.zh.shape[0])

    def step_block(self, basis: Basis, k0: int, k1: int) -> None:
        """Exponentials ``e`` and forced increments ``d`` of steps k0..k1 (written into the buffers)."""
        nb = k1 - k0
        zh, e, d, tmp = self.zh[:nb], self.e[:nb], self.d[:nb], self.tmp[:nb]
        np.take(basis.mu[k0:k1], self.vi, axis=2, out=zh, mode="clip")
        zh *= self.h
        if basis.stack.decoupled:
            # translation: e^{lambda h} e^{-j W_m h}, W_m h = (k + 1/2) dw h, by repeated products in a block
            np.exp(zh[:, 2:], out=e[:, 2:])
            turn = self.turn[:nb]
            turn[0] = np.exp(-1j * (k0 + 0.5) * self.theta)
            turn[1:] = self.step_turn
            np.cumprod(turn, axis=0, out=turn)
            np.multiply(self.e_trans[None], turn[:, None, :], out=e[:, :2])
        else:
            np.exp(zh, out=e)
        _phi1_into(zh, e, d, self.mag[:nb])
        np.take(basis.beta[k0:k1], self.vi, axis=2, out=tmp, mode="clip")
        d *= tmp
        drive = self.drive[:nb]
        np.take(basis.mid_speed2[k0:k1], self.vi, axis=1, out=self.speed2[:nb], mode="clip")
        np.multiply(self.speed2[:nb], self.h, out=drive.real)
        d *= drive[:, None, :]
        np.take(basis.transfer[k0:k1], self.vi, axis=3, out=self.tf[:nb], mode="clip")

    def outputs(self, basis: Basis, k0: int, k1: int) -> tuple[ComplexArray, ComplexArray, FloatArray]:
        """``u_r``, ``u_phi`` at the ends of steps k0..k1 and the largest weighted plane orbit, (nb, C)."""
        nb = k1 - k0
        xi, u_r, u_phi, work = self.xi[:nb], self.u_r[:nb], self.u_phi[:nb], self.work[:nb]
        if basis.stack.decoupled:
            np.multiply(self.rows_r[0], xi[:, 0], out=u_r)
            np.multiply(self.rows_r[1], xi[:, 1], out=work)
            u_r += work
            rows = self.rows_phi[:nb]
            np.take(basis.rows[k0:k1, 1, 2:], self.vi, axis=2, out=rows, mode="clip")
            np.multiply(rows[:, 0], xi[:, 2], out=u_phi)
            np.multiply(rows[:, 1], xi[:, 3], out=work)
            u_phi += work
        else:
            rows_all = basis.rows[k0:k1][..., self.vi]
            u_r[...] = np.einsum("kjc,kjc->kc", rows_all[:, 0], xi)
            u_phi[...] = np.einsum("kjc,kjc->kc", rows_all[:, 1], xi)
        disp, scratch = self.disp[:nb], self.scratch[:nb]
        for i, zp in enumerate(self.z):
            np.multiply(u_phi, zp, out=work)
            work += u_r
            target = disp if i == 0 else scratch
            np.abs(work, out=target)
            target *= self.wt[i]
            if i:
                np.maximum(disp, scratch, out=disp)
        return u_r, u_phi, disp


def _phi1_into(z: ComplexArray, ez: ComplexArray, out: ComplexArray, mag: FloatArray) -> None:
    """:func:`phi1` written into ``out`` (``mag`` a scratch array of z's shape)."""
    np.subtract(ez, 1.0, out=out)
    with np.errstate(divide="ignore", invalid="ignore"):
        np.divide(out, z, out=out)
    np.abs(z, out=mag)
    small = mag < _SERIES
    if small.any():
        zs = z[small]
        acc = np.full(zs.shape, _PHI1[-1], complex)
        for c in _PHI1[-2::-1]:
            acc *= zs
            acc += c
        out[small] = acc


def run(
    basis: Basis,
    variant: IntArray,
    acceleration: FloatArray,
    *,
    keep: Sequence[int] = (),
    limit: FloatArray | None = None,
) -> Runs:
    """Integrate the run-ups of cases (rotor ``variant[c]`` at ``acceleration[c]``), all at once.

    Parameters
    ----------
    basis : Basis
    variant : ndarray of int, shape (C,)
        Rotor of each case (index into the stack).
    acceleration : ndarray, shape (C,)
        [rad/s^2] (> 0).
    keep : sequence of int
        Cases whose histories to return.
    limit : ndarray, shape (C,), optional
        A case not kept stops being integrated once its peak exceeds its
        limit (all a pass/fail search needs to know).

    Returns
    -------
    Runs
    """
    vi = np.asarray(variant, int)
    acc = np.asarray(acceleration, float)
    n_case, n = vi.size, basis.steps
    if n_case == 0:
        return Runs(np.zeros(0), {})
    lim = np.full(n_case, np.inf) if limit is None else np.asarray(limit, float)
    keep = list(keep)
    kept = np.zeros(n_case, bool)
    kept[keep] = True
    peak = np.zeros(n_case)
    n_dwell = int(basis.dwell_steps[vi[keep]].max()) if keep else 0
    hist = np.zeros((len(keep), n + n_dwell, 2), complex)
    slot = np.full(n_case, -1)
    slot[keep] = np.arange(len(keep))
    cs = _Cases(basis, vi, acc, np.arange(n_case))
    decoupled = basis.stack.decoupled
    for k0 in range(0, n, STEP_BLOCK):
        k1 = min(n, k0 + STEP_BLOCK)
        cs.step_block(basis, k0, k1)
        e, d, xi, tf, x = cs.e, cs.d, cs.xi, cs.tf, cs.x
        for j in range(k1 - k0):
            s = xi[j]
            np.multiply(e[j], x, out=s)
            s += d[j]
            if decoupled:
                x[:2] = s[:2]
                t = tf[j]
                np.multiply(t[0, 0], s[2], out=x[2])
                x[2] += t[0, 1] * s[3]
                np.multiply(t[1, 0], s[2], out=x[3])
                x[3] += t[1, 1] * s[3]
            else:
                cs.x = x = np.einsum("ijc,jc->ic", tf[j], s)
        u_r, u_phi, disp = cs.outputs(basis, k0, k1)
        peak[cs.ids] = np.maximum(peak[cs.ids], disp.max(axis=0))
        cols = np.nonzero(kept[cs.ids])[0]
        if cols.size:
            hist[slot[cs.ids[cols]], k0:k1, 0] = u_r[:, cols].T
            hist[slot[cs.ids[cols]], k0:k1, 1] = u_phi[:, cols].T
        over = (peak[cs.ids] > lim[cs.ids]) & ~kept[cs.ids]
        if over.sum() > max(8, cs.vi.size // 8):
            cs.keep_only(basis, np.nonzero(~over)[0])
    going = ~(peak[cs.ids] > lim[cs.ids]) | kept[cs.ids]
    if not going.all():
        cs.keep_only(basis, np.nonzero(going)[0])
    if cs.vi.size:
        _dwell(basis, cs, peak, hist, slot)
    history = {c: hist[slot[c], : n + int(basis.dwell_steps[vi[c]])] for c in keep}
    return Runs(peak, history)


def _dwell(basis: Basis, cs: _Cases, peak: FloatArray, hist: ComplexArray, slot: IntArray) -> None:
    """The dwell's closed form for the cases ``cs``; updates ``peak`` and the kept histories.

    From each rotor's tables (:attr:`Basis.dwell_tables`): the displacement at
    plane p is ``c_p (x_0 e^{mu t_i}) + q_p(t_i)`` at every sample time at once.
    The cases go in blocks of similar sample counts, each block only as far as
    its longest dwell (the tables are zero past a rotor's own count).
    """
    n = basis.steps
    e_tab, q_tab, qp_tab, rows_p, n_dwell = basis.dwell_tables
    by_length = np.argsort(n_dwell[cs.vi], kind="stable")
    for c0 in range(0, cs.vi.size, DWELL_BLOCK):
        sl = by_length[c0 : c0 + DWELL_BLOCK]
        v = cs.vi[sl]
        upto = int(n_dwell[v].max())
        a = rows_p[v] * cs.x[:, sl].T[:, None, :]  # (b, p, 4)
        u = _combine(a, e_tab[v, :, :upto][:, None], qp_tab[v, :, :upto])  # (b, p, N)
        ids = cs.ids[sl]
        peak[ids] = np.maximum(peak[ids], np.abs(u).max(axis=(1, 2)))
    mine = np.nonzero(slot[cs.ids] >= 0)[0]
    mine = mine[np.argsort(n_dwell[cs.vi[mine]], kind="stable")]
    for c0 in range(0, mine.size, DWELL_BLOCK):
        sl = mine[c0 : c0 + DWELL_BLOCK]
        v = cs.vi[sl]
        upto = int(n_dwell[v].max())
        a2 = basis.hold_rows[v] * cs.x[:, sl].T[:, None, :]  # (K, 2, 4)
        u2 = _combine(a2, e_tab[v, :, :upto][:, None], q_tab[v, :, :upto])  # (K, 2, N)
        for c, k, uk in zip(cs.ids[sl], n_dwell[v], u2, strict=True):
            hist[slot[c], n : n + k] = uk[:, :k].T


def _combine(a: ComplexArray, e: ComplexArray, q: ComplexArray) -> ComplexArray:
    """``sum_m a[..., m] e[..., m, :] + q`` term by term (a product over 4 modes; no BLAS threads)."""
    out: ComplexArray = a[..., 0, None] * e[..., 0, :] + q
    for m in range(1, a.shape[-1]):
        out += a[..., m, None] * e[..., m, :]
    return out


def dwell_tables(basis: Basis, variants: IntArray) -> tuple[ComplexArray, ComplexArray, BoolArray]:
    """``e^{mu t_i}`` (V', N, 4) and the forced response ``V[:2] t phi_1(mu t) beta W^2`` (V', N, 2).

    At the dwell samples ``t_i = i dwell / n_dwell``, i = 1..n_dwell, zero past
    each rotor's own count (N the largest); also the valid-sample mask (V', N).
    ``e^{mu t_i}`` is ``e^{mu t_a} (e^{mu dt})^b`` with t_a every
    :data:`STEP_BLOCK` samples exact and the powers by repeated products
    (relative rounding below STEP_BLOCK ulp).
    """
    e, q, valid = _dwell_tables(basis, variants)
    return e.transpose(0, 2, 1), q.transpose(0, 2, 1), valid


def _dwell_tables(basis: Basis, variants: IntArray) -> tuple[ComplexArray, ComplexArray, BoolArray]:
    """:func:`dwell_tables` with the sample times last: e (V', 4, N), q (V', 2, N), valid (V', N)."""
    vs = np.asarray(variants, int)
    n_max = int(basis.dwell_steps[vs].max()) if vs.size else 0
    i = np.arange(1, n_max + 1)
    valid = i[None, :] <= basis.dwell_steps[vs, None]
    dt = basis.dwell[vs] / basis.dwell_steps[vs]  # (V',)
    t = np.where(valid, dt[:, None] * i[None, :], 0.0)  # (V', N)
    mu = basis.hold_mu[vs]  # (V', 4)
    n_blocks = -(-n_max // STEP_BLOCK)
    start = np.exp(mu[:, None, :] * (dt[:, None] * (np.arange(n_blocks) * STEP_BLOCK + 1.0))[..., None])
    step = np.exp(mu * dt[:, None])
    powers = np.ones((vs.size, STEP_BLOCK, 4), complex)
    powers[:, 1:] = np.cumprod(np.broadcast_to(step[:, None, :], (vs.size, STEP_BLOCK - 1, 4)), axis=1)
    # the valid samples only (a rotor's padding past its own count is zero): sample i = b STEP_BLOCK + o + 1
    rows, cols = np.nonzero(valid)
    blk, off = np.divmod(cols, STEP_BLOCK)
    ev = start[rows, blk] * powers[rows, off]  # (M, 4)
    e = np.zeros((vs.size, 4, n_max), complex)
    e[rows, :, cols] = ev
    tv = t[rows, cols]
    zt = mu[rows] * tv[:, None]
    coef = basis.hold_beta[vs] * basis.rated[vs, None] ** 2
    forced = tv[:, None] * phi1(zt, ev) * coef[rows]
    hold = basis.hold_rows[vs]
    q = np.zeros((vs.size, 2, n_max), complex)
    for r in range(2):  # q_r = sum_m V_h[r, m] forced_m, term by term in mode order
        acc = hold[rows, r, 0] * forced[:, 0]
        for m in range(1, 4):
            acc += hold[rows, r, m] * forced[:, m]
        q[rows, r, cols] = acc
    return e, q, valid
