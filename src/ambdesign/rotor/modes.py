"""Whirl modes of a stack of rotor models: every speed of every variant in one call.

The rotor analyses of a study evaluate many variants at once
(:data:`ambdesign.analyses.BATCHED`); ``check`` is a stack of one. A
:class:`ModelStack` holds the variants' 2x2 complex-coordinate matrices of
:mod:`ambdesign.rotor.rigid` along a leading axis, and :func:`eigen` gives the
eigenvalues and mode shapes at a (v, n) grid of speeds (each variant its own
speeds):

- decoupled models (translation and tilt uncoupled: the fixed-point model, or
  a free rotor placed to decouple) by the closed form of each 2x2 block of the
  first-order matrix ``[[0, 1], [-k / m, -c / m]]``: the roots of
  ``lambda^2 + b lambda + c = 0``, the larger-magnitude root
  ``-b/2 - s`` with ``s = +-sqrt(b^2/4 - c)`` signed so that no cancellation
  occurs, the other from the product ``c`` (Vieta; Press et al. 2007,
  sec. 5.6). The translation block is the same at every speed; the tilt
  block carries the gyroscopic term ``-W (Mc^-1 Gc)_11``. Mode shapes are the
  unit displacement of the block (``[1, 0]`` translation, ``[0, 1]`` tilt);
- coupled models by one stacked ``numpy.linalg.eigvals`` of the 4x4
  first-order matrices, the mode shape from the 2x2 quadratic pencil
  ``Q = lam^2 Mc + lam (Dc + W Gc) + Kc``, singular at an eigenvalue: ``u`` is
  orthogonal to the larger of its rows, ``u = [-Q_i1, Q_i0]``.

The static stability (:func:`max_real_part`) and the Campbell diagram
(:func:`branches`) of a design solve the same stack on the same speed grid;
:func:`coupled_eigenvalues` keeps its last solves (keyed by the exact bytes of
the matrices and speeds, within :data:`KEEP_BYTES`), so the second asks
LAPACK nothing and gets the first's eigenvalues bit for bit.

:func:`order` puts the modes into the four branches of
:mod:`ambdesign.rotor.campbell` ([backward A, backward B, forward A, forward B]).

References
----------
W. H. Press, S. A. Teukolsky, W. T. Vetterling, B. P. Flannery, *Numerical
Recipes*, 3rd ed., Cambridge University Press, 2007, sec. 5.6 (quadratic
roots without cancellation). M. I. Friswell et al., *Dynamics of Rotating
Machines*, 2010, sec. 3.5 (the first-order form).
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.rotor.rigid import RotorModel

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
BoolArray = NDArray[np.bool_]

#: bytes of eigenvalues :func:`coupled_eigenvalues` keeps (the latest solve always)
KEEP_BYTES = 32 * 2**20


@dataclass(frozen=True, eq=False)
class ModelStack:
    """Rotor models along a leading axis of variants (:class:`~ambdesign.rotor.rigid.RotorModel`).

    Attributes
    ----------
    mass_matrix, damping_matrix, stiffness_matrix : ndarray, shape (v, 2, 2)
        Mc, Dc, Kc of each variant.
    gyroscopic_matrix : ndarray, shape (v, 2, 2), complex
        Gc = -j I_a diag(0, 1).
    unbalance : ndarray, shape (v, 2)
        Fc [kg m, kg m^2].
    mass, inertia_transverse, cg_to_pivot : ndarray, shape (v,)
        m [kg], I_t [kg m^2], L [m].
    decoupled, free : ndarray of bool, shape (v,)
        Translation and tilt uncoupled; the free-rotor assembly.
    """

    mass_matrix: FloatArray
    damping_matrix: FloatArray
    stiffness_matrix: FloatArray
    gyroscopic_matrix: ComplexArray
    unbalance: FloatArray
    mass: FloatArray
    inertia_transverse: FloatArray
    cg_to_pivot: FloatArray
    decoupled: BoolArray
    free: BoolArray

    @classmethod
    def of(cls, models: Sequence[RotorModel]) -> ModelStack:
        """Stack rotor models."""
        ia = np.array([m.inertia_polar for m in models], dtype=float)
        gyro = np.zeros((ia.size, 2, 2), complex)
        gyro[:, 1, 1] = -1j * ia  # RotorModel.gyroscopic_matrix of each
        mats = np.array([(m.mass_matrix, m.damping_matrix, m.stiffness_matrix) for m in models], dtype=float)
        return cls(
            mass_matrix=mats[:, 0],
            damping_matrix=mats[:, 1],
            stiffness_matrix=mats[:, 2],
            gyroscopic_matrix=gyro,
            unbalance=np.array([m.unbalance for m in models], dtype=float),
            mass=np.array([m.mass for m in models], dtype=float),
            inertia_transverse=np.array([m.inertia_transverse for m in models], dtype=float),
            cg_to_pivot=np.array([m.cg_to_pivot for m in models], dtype=float),
            decoupled=np.array([m.decoupled for m in models], dtype=bool),
            free=np.array([m.assembly == "free" for m in models], dtype=bool),
        )

    def __len__(self) -> int:
        return int(self.mass.shape[0])

    def take(self, index: NDArray[np.intp]) -> ModelStack:
        """The variants at ``index`` (repeats allowed: one per evaluation point)."""
        return ModelStack(**{f: getattr(self, f)[index] for f in self.__dataclass_fields__})

    def state_matrices(self, speed: FloatArray) -> ComplexArray:
        """First-order matrices of ``w = [u, u']`` at each speed of each variant.

        Parameters
        ----------
        speed : ndarray, shape (v, n)
            [rad/s].

        Returns
        -------
        ndarray, shape (v, n, 4, 4)
            ``[[0, I], [-Mc^-1 Kc, -Mc^-1 (Dc + W Gc)]]``
            (:meth:`ambdesign.rotor.rigid.RotorModel.state_matrices` of each).
        """
        w = np.asarray(speed, dtype=float)
        minv = np.linalg.inv(self.mass_matrix)
        a = np.zeros((*w.shape, 4, 4), complex)
        a[..., 0:2, 2:4] = np.eye(2)
        a[..., 2:4, 0:2] = (-minv @ self.stiffness_matrix)[:, None]
        a[..., 2:4, 2:4] = (
            -(minv @ self.damping_matrix)[:, None]
            - w[..., None, None] * (minv @ self.gyroscopic_matrix)[:, None]
        )
        return a


_kept: OrderedDict[bytes, tuple[tuple[NDArray[Any], ...], ComplexArray]] = OrderedDict()
_kept_lock = threading.Lock()


def coupled_eigenvalues(stack: ModelStack, speed: FloatArray) -> ComplexArray:
    """``numpy.linalg.eigvals`` of :meth:`ModelStack.state_matrices`, (v, n) -> (v, n, 4) [1/s].

    The same inputs (equal bytes of Mc, Dc, Kc, Gc and the speeds) give the
    stored result of the earlier solve, a copy; the module docstring says why.
    """
    w = np.ascontiguousarray(speed, dtype=float)
    parts = tuple(
        np.ascontiguousarray(a)
        for a in (stack.mass_matrix, stack.damping_matrix, stack.stiffness_matrix, stack.gyroscopic_matrix, w)
    )
    h = hashlib.blake2b(digest_size=16)
    for a in parts:
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.data)
    key = h.digest()
    with _kept_lock:
        hit = _kept.get(key)
        if hit is not None and all(np.array_equal(a, b) for a, b in zip(hit[0], parts, strict=True)):
            _kept.move_to_end(key)
            return hit[1].copy()
    lam = np.asarray(np.linalg.eigvals(stack.state_matrices(w)), dtype=complex)
    with _kept_lock:
        _kept[key] = (tuple(a.copy() for a in parts), lam.copy())
        while len(_kept) > 1 and sum(v[1].nbytes for v in _kept.values()) > KEEP_BYTES:
            _kept.popitem(last=False)
    return lam


def quadratic_roots(
    b: NDArray[Any], c: NDArray[Any], *, real: bool = False
) -> tuple[ComplexArray, ComplexArray]:
    """Both roots of ``x^2 + b x + c = 0`` without cancellation (module docstring).

    Parameters
    ----------
    b, c : ndarray
        Coefficients (broadcast together).
    real : bool
        b and c are real: complex roots are then returned as an exact
        conjugate pair (forward and backward whirl alike).

    Returns
    -------
    big, small : ndarray
        The root of larger magnitude and ``c / big`` (both 0 when b = c = 0).
    """
    h = 0.5 * np.asarray(b, dtype=complex)
    disc = h * h - c
    s = np.sqrt(disc)
    flip = h.real * s.real + h.imag * s.imag < 0
    np.negative(s, out=s, where=flip)
    big = -h - s
    small = np.divide(c, big, out=np.zeros(np.broadcast(big, c).shape, complex), where=big != 0)
    if real:
        small = np.where(disc.real < 0, np.conj(big), small)
    return big, small


def max_real_part(stack: ModelStack, speed: FloatArray) -> FloatArray:
    """Largest real part of the eigenvalues of every variant at each of its speeds (v, n) [1/s].

    Decoupled models from the closed form: the roots ``-b/2 +- s`` of each
    block have the largest real part ``-Re(b)/2 + |Re s|``; coupled ones from
    :func:`eigenvalues`.
    """
    w = np.asarray(speed, dtype=float)
    dec, cpl = _split(stack)
    out = np.empty(w.shape)
    if dec.size:
        sub, wd = (stack, w) if cpl.size == 0 else (stack.take(dec), w[dec])
        m, d, k = sub.mass_matrix, sub.damping_matrix, sub.stiffness_matrix
        t_b, t_c = d[:, 0, 0] / m[:, 0, 0], k[:, 0, 0] / m[:, 0, 0]
        trans = -0.5 * t_b + np.abs(np.sqrt((0.25 * t_b * t_b - t_c).astype(complex)).real)
        h = 0.5 * (
            (d[:, 1, 1] / m[:, 1, 1])[:, None] + wd * (sub.gyroscopic_matrix[:, 1, 1] / m[:, 1, 1])[:, None]
        )
        tilt = -h.real + np.abs(np.sqrt(h * h - (k[:, 1, 1] / m[:, 1, 1])[:, None]).real)
        out[dec] = np.maximum(trans[:, None], tilt)
    if cpl.size:
        sub, wc = (stack, w) if dec.size == 0 else (stack.take(cpl), w[cpl])
        out[cpl] = coupled_eigenvalues(sub, wc).real.max(axis=-1)
    return out


def _decoupled_roots(stack: ModelStack, speed: FloatArray) -> ComplexArray:
    """Eigenvalues of decoupled models (v, n, 4): translation pair, then tilt pair (closed form)."""
    m, d, k = stack.mass_matrix, stack.damping_matrix, stack.stiffness_matrix
    w = speed
    lam = np.empty((*w.shape, 4), complex)
    t_big, t_small = quadratic_roots(d[:, 0, 0] / m[:, 0, 0], k[:, 0, 0] / m[:, 0, 0], real=True)
    lam[..., 0] = t_big[:, None]
    lam[..., 1] = t_small[:, None]
    gyro = stack.gyroscopic_matrix[:, 1, 1] / m[:, 1, 1]
    b = (d[:, 1, 1] / m[:, 1, 1])[:, None] + w * gyro[:, None]
    lam[..., 2], lam[..., 3] = quadratic_roots(b, (k[:, 1, 1] / m[:, 1, 1])[:, None])
    return lam


def _coupled(stack: ModelStack, speed: FloatArray) -> tuple[ComplexArray, ComplexArray]:
    """Eigenvalues (v, n, 4) and pencil mode shapes (v, n, 2, 4) of coupled models."""
    wc = speed
    lc = coupled_eigenvalues(stack, wc)
    m = stack.mass_matrix[:, None, None]  # (c, 1, 1, 2, 2) against lam (c, n, 4)
    d = stack.damping_matrix[:, None, None]
    k = stack.stiffness_matrix[:, None, None]
    g11 = stack.gyroscopic_matrix[:, None, None, 1, 1]
    l2 = lc * lc
    # the four entries of Q, each (c, n, 4); only Q11 carries the gyroscopic term
    q00 = l2 * m[..., 0, 0] + lc * d[..., 0, 0] + k[..., 0, 0]
    q01 = l2 * m[..., 0, 1] + lc * d[..., 0, 1] + k[..., 0, 1]
    q10 = l2 * m[..., 1, 0] + lc * d[..., 1, 0] + k[..., 1, 0]
    q11 = l2 * m[..., 1, 1] + lc * (d[..., 1, 1] + wc[..., None] * g11) + k[..., 1, 1]
    use0 = np.abs(q00) + np.abs(q01) >= np.abs(q10) + np.abs(q11)
    disp = np.stack([np.where(use0, -q01, -q11), np.where(use0, q00, q10)], axis=-2)
    return lc, disp


def _split(stack: ModelStack) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    return np.flatnonzero(stack.decoupled), np.flatnonzero(~stack.decoupled)


def eigen(stack: ModelStack, speed: FloatArray) -> tuple[ComplexArray, ComplexArray]:
    """Eigenvalues and mode shapes of every variant at each of its speeds.

    Parameters
    ----------
    stack : ModelStack
    speed : ndarray, shape (v, n)
        [rad/s].

    Returns
    -------
    lam : ndarray, shape (v, n, 4)
        Eigenvalues [1/s]; decoupled models: columns 0, 1 translation, 2, 3 tilt.
    disp : ndarray, shape (v, n, 2, 4)
        Displacement part u of each mode (column j for ``lam[..., j]``), not normalised.
    """
    w = np.asarray(speed, dtype=float)
    dec, cpl = _split(stack)
    if cpl.size == 0:
        disp = np.zeros((*w.shape, 2, 4), complex)
        disp[..., 0, 0:2] = 1.0
        disp[..., 1, 2:4] = 1.0
        return _decoupled_roots(stack, w), disp
    if dec.size == 0:
        return _coupled(stack, w)
    lam = np.empty((*w.shape, 4), complex)
    disp = np.empty((*w.shape, 2, 4), complex)
    lam[dec], disp[dec] = eigen(stack.take(dec), w[dec])
    lam[cpl], disp[cpl] = _coupled(stack.take(cpl), w[cpl])
    return lam, disp


def eigenvalues(stack: ModelStack, speed: FloatArray) -> ComplexArray:
    """The eigenvalues of :func:`eigen` alone (v, n, 4) [1/s]."""
    w = np.asarray(speed, dtype=float)
    dec, cpl = _split(stack)
    if cpl.size == 0:
        return _decoupled_roots(stack, w)
    if dec.size == 0:
        return coupled_eigenvalues(stack, w)
    lam = np.empty((*w.shape, 4), complex)
    lam[dec] = _decoupled_roots(stack.take(dec), w[dec])
    lam[cpl] = coupled_eigenvalues(stack.take(cpl), w[cpl])
    return lam


def _modes(stack: ModelStack, speed: FloatArray) -> tuple[ComplexArray, FloatArray]:
    """Eigenvalues and tilt fractions (v, n, 4), as :func:`eigen` and :func:`tilt_fraction`.

    A decoupled model's modes are pure translation (fraction 0) and pure tilt (1).
    """
    w = np.asarray(speed, dtype=float)
    dec, cpl = _split(stack)
    if cpl.size == 0:
        frac = np.empty((*w.shape, 4))
        frac[..., :2], frac[..., 2:] = 0.0, 1.0
        return _decoupled_roots(stack, w), frac
    if dec.size == 0:
        lam, disp = _coupled(stack, w)
        return lam, tilt_fraction(stack, disp)
    lam = np.empty((*w.shape, 4), complex)
    frac = np.empty((*w.shape, 4))
    lam[dec], frac[dec] = _modes(stack.take(dec), w[dec])
    lam[cpl], frac[cpl] = _modes(stack.take(cpl), w[cpl])
    return lam, frac


def tilt_fraction(stack: ModelStack, disp: ComplexArray) -> FloatArray:
    """Share of each mode's kinetic energy in tilt, (v, n, 2, k) -> (v, n, k).

    Fixed-point model: translation ``m |u_r|^2``, tilt ``I_t |u_phi|^2``; free
    rotor, about the CG: ``m |u_r + L u_phi|^2`` and ``(I_t - m L^2) |u_phi|^2``.
    """
    r, phi = disp[..., 0, :], disp[..., 1, :]
    m = stack.mass[:, None, None]
    it = stack.inertia_transverse[:, None, None]
    L = np.where(stack.free, stack.cg_to_pivot, 0.0)[:, None, None]
    trans = m * np.abs(r + L * phi) ** 2
    rot = np.where(stack.free[:, None, None], it - m * L**2, it) * np.abs(phi) ** 2
    out: FloatArray = rot / np.maximum(trans + rot, np.finfo(float).tiny)
    return out


def order(stack: ModelStack, lam: ComplexArray, frac: FloatArray) -> NDArray[np.intp]:
    """Column order putting the modes into branches, (v, n, 4).

    [backward A, backward B, forward A, forward B]: the two most negative
    imaginary parts are backward (ties by column); A/B by tilt fraction
    (translation first) when decoupled, by frequency (lower first) otherwise
    (ties keep the first order). A stable sort of the four columns by pairwise
    comparison (six pairs), without a per-row sort.
    """
    im = lam.imag
    shape = im.shape[:-1]
    # contiguous columns and int8 ranks: the pairwise passes stream through small arrays
    cols = [np.ascontiguousarray(im[..., i]) for i in range(4)]
    key_all = np.where(stack.decoupled[:, None, None], frac, np.abs(im))
    keys = [np.ascontiguousarray(key_all[..., i]) for i in range(4)]
    pairs = [(i, k) for i in range(4) for k in range(i + 1, 4)]
    rank = [np.zeros(shape, dtype=np.int8) for _ in range(4)]
    for i, k in pairs:
        first = cols[i] <= cols[k]  # column i before column k (ties by column)
        rank[k] += first
        rank[i] += ~first
    fwd = [r >= 2 for r in rank]
    # within its pair a column is second when its partner has a smaller key, or an equal key and a lower rank
    second = [np.zeros(shape, dtype=bool) for _ in range(4)]
    for i, k in pairs:
        partners = fwd[i] == fwd[k]
        k_first = (keys[k] < keys[i]) | ((keys[k] == keys[i]) & (rank[k] < rank[i]))
        second[i] |= partners & k_first
        second[k] |= partners & ~k_first
    out = np.broadcast_to(np.arange(4), im.shape).copy()  # stays a valid index should NaN collide slots
    for c in range(4):
        slot = (2 * fwd[c] + second[c]).astype(np.intp)
        np.put_along_axis(out, slot[..., None], c, axis=-1)
    return out


def branches(stack: ModelStack, speed: FloatArray) -> tuple[ComplexArray, FloatArray]:
    """Eigenvalues and tilt fractions in branch order (:func:`order`), each (v, n, 4)."""
    lam, frac = _modes(stack, speed)
    idx = order(stack, lam, frac)
    if stack.decoupled.all():  # columns 0, 1 translation (fraction 0), 2, 3 tilt (1)
        return np.take_along_axis(lam, idx, -1), (idx >= 2).astype(float)
    return np.take_along_axis(lam, idx, -1), np.take_along_axis(frac, idx, -1)


def branch_frequencies(stack: ModelStack, speed: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Whirl frequency |Im lambda|, damping ratio -Re(lambda)/|lambda| and tilt fraction, each (v, n, 4)."""
    lam, frac = branches(stack, speed)
    mag = np.abs(lam)
    zeta = np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 1.0)
    return np.abs(lam.imag), zeta, frac
