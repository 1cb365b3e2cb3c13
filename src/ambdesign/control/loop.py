"""Frequency-domain figures of a feedback loop: responses, margins, peak sensitivity, discretisation.

Shared by the LTR design, the robustness test and the sweep: the loop gain
``L = G K`` evaluated on a grid, its gain and phase margins, the peak of
``|S| = |1 / (1 + L)|`` and its ISO 14839-3 zone, the Tustin (bilinear)
discretisation and the zero-pole-gain and transfer-function forms used for
display and export.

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
from dataclasses import dataclass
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
    the start-up path of ``ambdesign check``.
    """
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    if system.order == 0:
        return np.full(s.shape, system.D[0, 0], dtype=complex)
    out: ComplexArray = (
        modal_response(system.A[None], system.B[None, :, :1], system.C[:1], s)[0] + system.D[0, 0]
    )
    return out


def _log_interp(f: FloatArray, y: FloatArray, i: NDArray[np.intp]) -> FloatArray:
    """Frequencies where ``y`` crosses zero between samples ``i`` and ``i+1`` (linear in log f)."""
    lf = np.log(f)
    t = y[i] / (y[i] - y[i + 1])
    out: FloatArray = np.exp(lf[i] + t * (lf[i + 1] - lf[i]))
    return out


def iso_zone(peak: float, limits: tuple[float, float, float] = ISO_14839_ZONES) -> str:
    """ISO 14839-3 zone (A-D) of a peak sensitivity (ratio, not dB)."""
    for zone, lim in zip("ABC", limits, strict=True):
        if peak < lim:
            return zone
    return "D"


@dataclass(frozen=True)
class LoopMetrics:
    """Margins of the loop ``L = G K`` from its frequency response.

    Attributes
    ----------
    crossover : float
        Highest gain-crossover frequency (``|L| = 1``) [Hz].
    phase_margin : float
        Smallest phase margin over the gain crossovers [rad].
    gain_margin_upper : float
        Factor by which the loop gain may grow before instability (``inf`` if none).
    gain_margin_lower : float
        Factor (< 1) to which it may fall before instability (0 if none).
    peak_sensitivity, peak_sensitivity_frequency : float
        ``max |S|``, ``S = 1 / (1 + L)``, and where [Hz].
    peak_complementary_sensitivity : float
        ``max |T|``, ``T = L / (1 + L)``.
    """

    crossover: float
    phase_margin: float
    gain_margin_upper: float
    gain_margin_lower: float
    peak_sensitivity: float
    peak_sensitivity_frequency: float
    peak_complementary_sensitivity: float


def loop_metrics(frequency: FloatArray, loop: ComplexArray) -> LoopMetrics:
    """Crossover, margins and peak sensitivities of a stable closed loop.

    The gain margins for an open-loop unstable plant: each crossing of the
    negative real axis at ``-1/k`` puts a closed-loop pole on the imaginary
    axis at gain ``k``, so the stable interval around ``k = 1`` is bounded
    by the nearest such ``k`` on either side (Nyquist criterion;
    Skogestad and Postlethwaite 2005, sec. 2.4).

    Parameters
    ----------
    frequency : ndarray, shape (f,)
        Increasing frequencies [Hz].
    loop : ndarray, shape (f,)
        ``L(j 2 pi f)``.

    Returns
    -------
    LoopMetrics
    """
    mag = np.abs(loop)
    g = np.log(mag)
    ic = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)
    if ic.size:
        fc = _log_interp(frequency, g, ic)
        phase = np.angle(loop[ic]) + (np.angle(loop[ic + 1] / loop[ic])) * (
            np.log(fc / frequency[ic]) / np.log(frequency[ic + 1] / frequency[ic])
        )
        pm = np.angle(-np.exp(1j * phase))  # pi + angle, wrapped to (-pi, pi]
        crossover = float(fc[-1])
        phase_margin = float(np.min(pm))
    else:
        crossover, phase_margin = math.nan, math.nan
    im = loop.imag
    ir = np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)
    re_at = loop.real[ir] - im[ir] * (loop.real[ir + 1] - loop.real[ir]) / (im[ir + 1] - im[ir])
    neg = re_at < 0
    k = 1.0 / -re_at[neg]
    upper = float(np.min(k[k > 1.0])) if np.any(k > 1.0) else math.inf
    lower = float(np.max(k[k < 1.0])) if np.any(k < 1.0) else 0.0
    S = 1.0 / (1.0 + loop)
    iS = int(np.argmax(np.abs(S)))
    T = loop * S
    return LoopMetrics(
        crossover=crossover,
        phase_margin=phase_margin,
        gain_margin_upper=upper,
        gain_margin_lower=lower,
        peak_sensitivity=float(np.abs(S[iS])),
        peak_sensitivity_frequency=float(frequency[iS]),
        peak_complementary_sensitivity=float(np.max(np.abs(T))),
    )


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
    num, den = tf_coefficients(system)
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
