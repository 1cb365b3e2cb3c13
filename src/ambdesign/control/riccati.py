"""Batched algebraic Riccati solvers (numpy only), for the LQG/LTR design.

The continuous algebraic Riccati equation is solved by the matrix sign
function of the Hamiltonian (Roberts 1980; Byers 1987) after diagonal
balancing, batched over a leading axis of problems: importing
``scipy.linalg`` costs about 0.3 s, which ``ambdesign check`` cannot afford.
The eigenvector method of Laub (1979) is not used because the LTR filter
problem has a double eigenvalue by construction.

References
----------
.. [1] Laub, A. J. (1979), A Schur method for solving algebraic Riccati
   equations, IEEE TAC 24(6), 913-921 (Hamiltonian formulation).
.. [2] Roberts, J. D. (1980), Linear model reduction and solution of the
   algebraic Riccati equation by use of the sign function, Int. J. Control
   32(4), 677-687.
.. [3] Byers, R. (1987), Solving the algebraic Riccati equation with the
   matrix sign function, Linear Algebra Appl. 85, 267-279.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DesignError

# numpy dtype generics are not tracked precisely by mypy here; shapes and units are in the docs.
FloatArray = NDArray[Any]


def balance_matrices(M: FloatArray, *, sweeps: int = 12) -> FloatArray:
    """Diagonal balancing of (stacks of) square matrices by powers of two.

    Returns ``d`` such that ``diag(d)^-1 M diag(d)`` has nearly equal row
    and column norms: the scaling step of LAPACK ``gebal`` (Parlett and
    Reinsch 1969), here with all rows updated together in each sweep so
    that a stack of matrices costs a dozen array operations. Exact in
    floating point because the factors are powers of two; it is only a
    preconditioner, so a few sweeps suffice.

    Parameters
    ----------
    M : ndarray, shape (..., n, n)

    Returns
    -------
    ndarray, shape (..., n)
    """
    work = np.abs(np.asarray(M, dtype=float))
    n = work.shape[-1]
    off = work * (1.0 - np.eye(n))
    logd = np.zeros(work.shape[:-1])
    for _ in range(sweeps):
        d = np.exp2(logd)
        scaled = off / d[..., :, None] * d[..., None, :]
        c = scaled.sum(axis=-2)
        r = scaled.sum(axis=-1)
        ok = (c > 0) & (r > 0)
        step = np.where(ok, np.round(0.5 * np.log2(np.where(ok, r, 1.0) / np.where(ok, c, 1.0))), 0.0)
        if not np.any(step):
            break
        logd = logd + step
    out: FloatArray = np.exp2(logd)
    return out


def _sign_step(Z: FloatArray, two_n: int, scaled: bool) -> FloatArray:
    """One step of the (determinant-scaled) Newton iteration for the matrix sign function."""
    if scaled:
        sign, logdet = np.linalg.slogdet(Z)
        if np.any(sign == 0) or not np.all(np.isfinite(logdet)):
            raise DesignError(
                "expected a Hamiltonian without imaginary-axis eigenvalues (a stabilisable "
                "and detectable design), instead received a singular sign iteration"
            )
        c = np.exp(logdet / two_n)[..., None, None]
        out: FloatArray = 0.5 * (Z / c + c * np.linalg.inv(Z))
        return out
    return 0.5 * (Z + np.linalg.inv(Z))


def _sign(Z: FloatArray, two_n: int, tol: float) -> FloatArray:
    """The sign iteration of a stack, stopping when every member has converged."""
    scaled = True
    for _ in range(100):
        Z_next = _sign_step(Z, two_n, scaled)
        step = np.linalg.norm(Z_next - Z, axis=(-2, -1)) / np.linalg.norm(Z_next, axis=(-2, -1))
        Z = Z_next
        if np.all(step < tol):
            break
        # near convergence the scaling factor is 1 to rounding: plain Newton steps (Byers 1987)
        scaled = bool(np.max(step) > 1e-2)
    return Z


def _sign_grouped(Z: FloatArray, two_n: int, tol: float, groups: NDArray[np.intp]) -> FloatArray:
    """:func:`_sign` of each group of a stack (k, 2n, 2n) as if that group were alone.

    ``groups[i]`` names member i's group: a group scales (or not) and stops together, as
    :func:`_sign` does with its whole stack, so its solutions do not depend on the other
    groups; one group per member is each member alone.
    """
    Z = Z.copy()
    k = Z.shape[0]
    count = int(groups.max()) + 1 if k else 0
    live = np.arange(k)
    scaled = np.ones(k, bool)
    step = np.zeros(k)
    for _ in range(100):
        for flag in (True, False):
            idx = live[scaled[live] == flag]
            if idx.size == 0:
                continue
            Z_next = _sign_step(Z[idx], two_n, flag)
            step[idx] = (np.linalg.norm(Z_next - Z[idx], axis=(-2, -1))
                         / np.linalg.norm(Z_next, axis=(-2, -1)))
            Z[idx] = Z_next
        worst = np.zeros(count)
        np.maximum.at(worst, groups[live], step[live])
        g = worst[groups[live]]
        # near convergence the scaling factor is 1 to rounding: plain Newton steps (Byers 1987)
        scaled[live] = g > 1e-2
        live = live[~(g < tol)]
        if live.size == 0:
            break
    return Z


def solve_care(
    A: FloatArray, B: FloatArray, Q: FloatArray, R: FloatArray, *, tol: float = 1e-13,
    separate: bool = False, groups: NDArray[np.intp] | None = None,
) -> FloatArray:
    """Stabilising solution of the continuous algebraic Riccati equation.

    ``A' P + P A - P B R^-1 B' P + Q = 0``, batched over leading axes.

    Parameters
    ----------
    A : ndarray, shape (..., n, n)
    B : ndarray, shape (..., n, m)
    Q : ndarray, shape (..., n, n)
        Symmetric positive semi-definite.
    R : ndarray, shape (m, m) or (..., m, m)
        Symmetric positive definite.
    tol : float
        Relative step of the sign iteration at which it stops.
    separate : bool
        For a stack (k, n, n): each member scales and stops its iteration as it
        would alone, so that its solution does not depend on the others (a batch
        of different plants). By default the stack stops together (a sweep).
    groups : ndarray of int, shape (k,), optional
        For a stack (k, n, n): the members of each group scale and stop together, as that
        group alone with the default (``separate`` is one group per member).

    Returns
    -------
    ndarray, shape (..., n, n)
        Symmetric ``P`` with ``A - B R^-1 B' P`` stable.

    Raises
    ------
    DesignError
        When the Hamiltonian has eigenvalues on the imaginary axis (no
        stabilising solution: the pair is not stabilisable/detectable).

    References
    ----------
    Laub (1979) for the Hamiltonian ``[[A, -B R^-1 B'], [-Q, -A']]`` whose
    stable invariant subspace is ``range [I; P]``; Roberts (1980) and
    Byers (1987) for its computation by the sign function with determinant
    scaling: ``Z <- (Z / c + c Z^-1) / 2``, ``c = |det Z|^(1/2n)``, then
    ``(sign(H) + I) [I; P] = 0`` solved in least squares.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[-1]
    Bt = np.swapaxes(B, -1, -2)
    S = B @ np.linalg.solve(R, Bt)
    At = np.swapaxes(A, -1, -2)
    ham = np.concatenate(
        [np.concatenate([A, -S], axis=-1), np.concatenate([-np.asarray(Q, float), -At], axis=-1)],
        axis=-2,
    )
    d = balance_matrices(ham)
    Z = ham / d[..., :, None] * d[..., None, :]
    two_n = 2 * n
    if Z.ndim == 3 and (separate or groups is not None):
        g = np.arange(Z.shape[0]) if groups is None else np.asarray(groups, dtype=np.intp)
        Z = _sign_grouped(Z, two_n, tol, g)
    else:
        Z = _sign(Z, two_n, tol)
    eye = np.eye(n)
    M = np.concatenate([Z[..., :n, n:], Z[..., n:, n:] + eye], axis=-2)
    rhs = -np.concatenate([Z[..., :n, :n] + eye, Z[..., n:, :n]], axis=-2)
    # (2n x n) least squares by QR (batched); M is well scaled after balancing.
    Qm, Rm = np.linalg.qr(M)
    Y = np.linalg.solve(Rm, np.swapaxes(Qm, -1, -2) @ rhs)
    d1, d2 = d[..., :n], d[..., n:]
    P = d2[..., :, None] * Y / d1[..., None, :]
    return 0.5 * (P + np.swapaxes(P, -1, -2))
