"""A minimal state-space type shared by the plant, controller and simulation code.

python-control is the reference (and is used in tests and benchmarks), but
importing it costs about two seconds, so the start-up path of ``ambdesign
check`` uses this numpy-only form. Controllers are kept in state-space form;
transfer-function coefficients are for display and export only (ss2tf is
ill-conditioned).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.floating[Any]]
ComplexArray = NDArray[np.complexfloating[Any, Any]]


@dataclass(frozen=True, eq=False)
class StateSpace:
    """Continuous (dt = 0) or discrete (dt > 0) LTI system x' = A x + B u, y = C x + D u.

    Attributes
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    C : ndarray, shape (p, n)
    D : ndarray, shape (p, m)
    dt : float
        Sample time [s]; 0 for continuous time.
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    dt: float = 0.0

    def __post_init__(self) -> None:
        for name in ("A", "B", "C", "D"):
            arr = np.atleast_2d(np.asarray(getattr(self, name), dtype=float))
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        n = self.A.shape[0]
        if self.A.shape != (n, n) or self.B.shape[0] != n or self.C.shape[1] != n:
            raise ValueError(
                f"inconsistent state-space shapes A{self.A.shape} B{self.B.shape} "
                f"C{self.C.shape} D{self.D.shape}"
            )

    @property
    def order(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    def poles(self) -> ComplexArray:
        """Eigenvalues of A."""
        if not self.order:
            return np.zeros(0, dtype=complex)
        return np.asarray(np.linalg.eigvals(self.A), dtype=complex)

    def freqresp(self, frequency: FloatArray) -> ComplexArray:
        """SISO frequency response at the given frequencies.

        Parameters
        ----------
        frequency : ndarray, shape (k,)
            Frequencies [Hz].

        Returns
        -------
        ndarray, shape (k,)
            ``C (zI - A)^-1 B + D`` with ``z = j 2 pi f`` (continuous) or
            ``exp(j 2 pi f dt)`` (discrete), evaluated by one batched solve.
        """
        f = np.asarray(frequency, dtype=float)
        s = 2j * np.pi * f
        if self.dt > 0:
            s = np.exp(s * self.dt)
        return self.evaluate(s)

    def evaluate(self, s: ComplexArray) -> ComplexArray:
        """SISO transfer function at complex points ``s`` (batched solve)."""
        s = np.asarray(s, dtype=complex)
        n = self.order
        if n == 0:
            return np.full(s.shape, self.D[0, 0], dtype=complex)
        eye = np.eye(n)
        M = s.reshape(-1, 1, 1) * eye - self.A  # (k, n, n)
        rhs = np.broadcast_to(self.B[:, :1].astype(complex), (M.shape[0], n, 1))
        x = np.linalg.solve(M, rhs)[..., 0]  # (k, n)
        out = x @ self.C[0].astype(complex) + self.D[0, 0]
        return out.reshape(s.shape)

    def dcgain(self) -> float:
        """Static gain (continuous: s = 0)."""
        return float(np.real(self.evaluate(np.array([0.0 if self.dt == 0 else 1.0]))[0]))

    def to_dict(self) -> dict[str, object]:
        """JSON-ready matrices."""
        return {
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "dt": self.dt,
        }


def tf2ss(num: tuple[float, ...] | FloatArray, den: tuple[float, ...] | FloatArray) -> StateSpace:
    """Controllable canonical realisation of a proper SISO transfer function.

    Parameters
    ----------
    num, den : sequence of float
        Coefficients, highest power first; ``len(num) <= len(den)``.

    Returns
    -------
    StateSpace
        Continuous-time realisation with ``den`` normalised to be monic.

    References
    ----------
    Kailath, *Linear Systems* (1980), sec. 2.1 (controller canonical form).
    """
    num_a = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
    den_a = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    if den_a.size == 0 or num_a.size > den_a.size:
        raise ValueError("transfer function must be proper with a non-zero denominator")
    lead = den_a[0]
    den_a = den_a / lead
    num_a = num_a / lead
    n = den_a.size - 1
    num_p = np.concatenate([np.zeros(n + 1 - num_a.size), num_a])
    d = num_p[0]
    if n == 0:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[d]]))
    A = np.zeros((n, n))
    A[0, :] = -den_a[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = (num_p[1:] - d * den_a[1:]).reshape(1, n)
    return StateSpace(A, B, C, np.array([[d]]))


def feedback_negative(G: StateSpace, K: StateSpace) -> StateSpace:
    """Closed loop of plant G and controller K with u = -K y, from an input
    disturbance added to u to the plant output y (both strictly proper or D_K D_G = 0 assumed
    via the general formula).

    Returns the closed-loop system with input: disturbance at the plant input,
    output: plant output; its A matrix carries the closed-loop poles.
    """
    nG, nK = G.order, K.order
    Dg, Dk = G.D, K.D
    E = np.eye(Dg.shape[0]) + Dg @ Dk
    Ei = np.linalg.inv(E)
    # y = (I + Dg Dk)^-1 (Cg xg - Dg Ck xk + Dg d)
    Cy = Ei @ np.hstack([G.C, -Dg @ K.C])
    Dy = Ei @ Dg
    # u = -Ck xk - Dk y + d
    Cu = np.hstack([np.zeros((K.C.shape[0], nG)), -K.C]) - Dk @ Cy
    Du = np.eye(Dk.shape[0]) - Dk @ Dy
    A = np.block([[G.A, np.zeros((nG, nK))], [np.zeros((nK, nG)), K.A]])
    A = A + np.vstack([G.B @ Cu, K.B @ Cy])
    B = np.vstack([G.B @ Du, K.B @ Dy])
    return StateSpace(A, B, Cy, Dy)
