"""Frequency responses of a loop, ISO 14839-3 zones, discretisation and display forms.

Shared by the LTR design, the robustness test and the sweep: the batched
frequency response of a state-space system, the ISO 14839-3 zone of a peak
sensitivity, the Tustin (bilinear) discretisation and the zero-pole-gain and
transfer-function forms used for display and export. The margins and peak
sensitivities from exact crossings are in :mod:`ambdesign.control.margins`.

References
----------
.. [1] ISO 14839-3:2006, Mechanical vibration - Vibration of rotating
   machinery equipped with active magnetic bearings - Part 3: Evaluation
   of stability (sensitivity zones A-D).
.. [2] Franklin, G. F., Powell, J. D. and Workman, M. L. (1998), Digital
   Control of Dynamic Systems, 3rd ed., sec. 6.3 (Tustin with prewarping).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.riccati import balance_matrices
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace

# numpy dtype generics are not tracked precisely by mypy here; shapes and units are in the docs.
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]

#: ISO 14839-3 peak-sensitivity zone limits A/B, B/C, C/D (ratios, not dB).
ISO_14839_ZONES: tuple[float, float, float] = (3.0, 4.0, 5.0)


def balance_realisation(system: StateSpace) -> StateSpace:
    """Diagonally rescaled states of a SISO system, same transfer function.

    The LTR controller in the plant's companion coordinates spans 20 orders
    of magnitude (``cond(I - A dt/2)`` about 1e25 at 10 kHz); balancing
    ``[[A, B], [C, 0]]`` by powers of two brings it to about 30, which the
    Tustin map and a DSP's arithmetic need.

    References
    ----------
    Parlett and Reinsch (1969), as LAPACK ``gebal``.
    """
    n = system.order
    if n == 0:
        return system
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = system.A
    M[:n, n:] = system.B[:, :1]
    M[n:, :n] = system.C[:1, :]
    d = balance_matrices(M)
    d = d[:n] / d[n]
    return StateSpace(
        system.A / d[:, None] * d[None, :],
        system.B / d[:, None],
        system.C * d[None, :],
        system.D,
        dt=system.dt,
    )


def balance_stack(A: FloatArray, B: FloatArray, C: FloatArray) -> tuple[FloatArray, ...]:
    """Batched :func:`balance_realisation` of strictly proper SISO stacks (same formulas).

    Parameters
    ----------
    A, B : ndarray, shapes (k, n, n), (k, n, 1)
    C : ndarray, shape (k, 1, n) or (1, n)

    Returns
    -------
    A, B, C : ndarray, shapes (k, n, n), (k, n, 1), (k, 1, n)
    """
    k, n = A.shape[0], A.shape[-1]
    Cb = np.broadcast_to(C, (k, 1, n))
    M = np.zeros((k, n + 1, n + 1))
    M[:, :n, :n] = A
    M[:, :n, n:] = B
    M[:, n:, :n] = Cb
    d = balance_matrices(M)
    d = d[:, :n] / d[:, n:]
    return A / d[:, :, None] * d[:, None, :], B / d[:, :, None], Cb * d[:, None, :]


def modal_response(
    A: FloatArray, B: FloatArray, C: FloatArray, s: ComplexArray
) -> ComplexArray:
    """``C (sI - A)^-1 B`` for stacks of SISO systems at many points.

    Diagonalises each ``A`` once (``A = V diag(lam) V^-1``) so that the
    response is a sum of first-order terms, ``O(k n f)`` instead of one
    solve per point; falls back to batched solves where ``V`` is
    ill-conditioned.

    Parameters
    ----------
    A : ndarray, shape (k, n, n)
    B : ndarray, shape (k, n, 1)
    C : ndarray, shape (k, 1, n) or (1, n)
    s : ndarray, shape (f,)

    Returns
    -------
    ndarray, shape (k, f)
    """
    # Balance first: companion-form matrices have Vandermonde-like eigenvectors whose
    # condition number reflects scaling, not closeness to a defective matrix.
    d = balance_matrices(A)
    A = A / d[..., :, None] * d[..., None, :]
    B = B / d[..., :, None]
    C = np.broadcast_to(C, (A.shape[0], *np.shape(C)[-2:])) * d[..., None, :]
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    out = np.empty((A.shape[0], s.size), dtype=complex)
    good = cond < 1e8
    if np.any(good):
        Vg = V[good]
        left = (C[good] @ Vg)[:, 0, :]
        right = np.linalg.solve(Vg, B[good].astype(complex))[:, :, 0]
        res = left * right  # (kg, n)
        lam_g = lam[good]
        acc = np.zeros((lam_g.shape[0], s.size), dtype=complex)
        for j in range(lam_g.shape[1]):  # n terms of shape (k, f): cheaper than one (k, f, n) array
            acc += res[:, j : j + 1] / (s[None, :] - lam_g[:, j : j + 1])
        out[good] = acc
    for i in np.flatnonzero(~good):
        out[i] = StateSpace(A[i], B[i], C[i], np.zeros((1, 1))).evaluate(s)
    return out


def freqresp(system: StateSpace, frequency: FloatArray) -> ComplexArray:
    """SISO continuous frequency response by :func:`modal_response` (``O(n f)``).

    Equals ``system.freqresp`` (batched solves, ``O(n^3 f)``) to rounding; used on
    the start-up path of ``ambdesign check``. The batch of one of :func:`freqresp_stack`.
    """
    out: ComplexArray = freqresp_stack([system], frequency)[0]
    return out


def freqresp_stack(systems: Sequence[StateSpace], frequency: FloatArray) -> ComplexArray:
    """:func:`freqresp` of many SISO continuous systems, those of one order as one stack.

    Returns
    -------
    ndarray, shape (k, f)
        Row ``i``: the response of ``systems[i]`` at ``frequency`` [Hz], as alone.
    """
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    out = np.empty((len(systems), s.size), dtype=complex)
    orders: dict[int, list[int]] = {}
    for i, system in enumerate(systems):
        orders.setdefault(system.order, []).append(i)
    for n, idx in orders.items():
        D = np.array([systems[i].D[0, 0] for i in idx], dtype=float)[:, None]
        if n == 0:
            out[idx] = np.broadcast_to(D, (len(idx), s.size))
            continue
        out[idx] = modal_response(np.stack([systems[i].A for i in idx]),
                                  np.stack([systems[i].B[:, :1] for i in idx]),
                                  np.stack([systems[i].C[:1] for i in idx]), s) + D
    return out


def iso_zone(peak: float, limits: tuple[float, float, float] = ISO_14839_ZONES) -> str:
    """ISO 14839-3 zone (A-D) of a peak sensitivity (ratio, not dB)."""
    for zone, lim in zip("ABC", limits, strict=True):
        if peak < lim:
            return zone
    return "D"


def tustin(system: StateSpace, dt: float, *, prewarp_frequency: float | None = None) -> StateSpace:
    """Bilinear (Tustin) discretisation, optionally prewarped.

    ``s = k (z - 1) / (z + 1)`` with ``k = 2 / dt``, or ``k = w0 / tan(w0
    dt / 2)`` to match the response exactly at ``w0``. Realisation:
    ``A_d = (I - A/k)^-1 (I + A/k)``, ``B_d = (2/k) (I - A/k)^-1 B``,
    ``C_d = C (I - A/k)^-1``, ``D_d = D + C (I - A/k)^-1 B / k``
    (Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed., sec. 6.3).

    Parameters
    ----------
    system : StateSpace
        Continuous.
    dt : float
        Sample time [s].
    prewarp_frequency : float, optional
        Frequency matched exactly [rad/s] (below the Nyquist frequency).

    Returns
    -------
    StateSpace
        Discrete with ``dt``.
    """
    if prewarp_frequency is None:
        k = 2.0 / dt
    else:
        if not 0 < prewarp_frequency * dt < math.pi:
            raise DesignError(
                f"expected a prewarp frequency below the Nyquist frequency {math.pi / dt:.6g} rad/s, "
                f"instead received {prewarp_frequency!r} rad/s"
            )
        k = prewarp_frequency / math.tan(prewarp_frequency * dt / 2.0)
    n = system.order
    M = np.eye(n) - system.A / k
    Minv_B = np.linalg.solve(M, system.B)
    Ad = np.linalg.solve(M, np.eye(n) + system.A / k)
    Bd = 2.0 / k * Minv_B
    Cd = np.linalg.solve(M.T, system.C.T).T
    Dd = system.D + system.C @ Minv_B / k
    return StateSpace(Ad, Bd, Cd, Dd, dt=dt)


def zpk(system: StateSpace) -> tuple[ComplexArray, ComplexArray, float]:
    """Zeros, poles and high-frequency gain of a SISO system (display only).

    Roots of the coefficients of :func:`tf_coefficients`: adequate for the
    order-5 controllers shown in tables (the export uses the Rosenbrock
    pencil instead, :func:`ambdesign.control.export.zeros_poles_gain`).

    Returns
    -------
    zeros : ndarray
    poles : ndarray
    gain : float
        ``k`` in ``k prod(s - z) / prod(s - p)``.
    """
    return zpk_of(*tf_coefficients(system))


def zpk_of(num: FloatArray, den: FloatArray) -> tuple[ComplexArray, ComplexArray, float]:
    """:func:`zpk` from the coefficients of :func:`tf_coefficients` (display only)."""
    zeros = np.roots(num) if num.size > 1 else np.zeros(0, complex)
    poles = np.roots(den) if den.size > 1 else np.zeros(0, complex)
    return zeros.astype(complex), poles.astype(complex), float(num[0] / den[0]) if num.size else 0.0


def tf_coefficients(system: StateSpace) -> tuple[FloatArray, FloatArray]:
    """Transfer-function coefficients (display and export only; ss2tf is ill-conditioned).

    ``den = det(sI - A)`` (``numpy.poly``) and ``num = det(sI - A + B C) -
    det(sI - A) + D det(sI - A)`` (the SISO determinant identity), leading
    zeros of ``num`` trimmed.

    Returns
    -------
    num, den : ndarray
        Highest power first, ``den`` monic.
    """
    den = np.real(np.poly(system.A)) if system.order else np.ones(1)
    d = system.D[0, 0]
    num = (
        np.real(np.poly(system.A - system.B @ system.C)) - den + d * den
        if system.order
        else np.array([d])
    )
    scale = max(np.abs(num).max(), 1e-300)
    nz = np.flatnonzero(np.abs(num) > 1e-12 * scale)
    num = num[nz[0] :] if nz.size else np.zeros(1)
    return num, den
