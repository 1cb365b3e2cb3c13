"""The controller as it runs on the DSP: state-space step, output saturation, anti-windup, delay.

One description shared by the C header (:func:`ambdesign.control.export.c_header`)
and the simulation (:func:`ambdesign.timedomain.integrator.simulate_axial`), so that
the simulated loop is the exported one.

Form. The discrete controller ``K`` (``u = -K y``, as exported) is split by a
similarity transform into its integrator mode and the rest: when ``A_d`` has an
eigenvalue at ``z = 1`` (the LQG/LTR controller's integrator; a PID's), with left
and right eigenvectors ``w``, ``v`` (``w' v = 1``), the states become
``x = V_r x_r + v xi`` with ``V_r`` an orthonormal basis of ``null(w')``, so

    x_r[k+1] = A_r x_r[k] + B_r y[k]
    xi[k+1]  = xi[k] + b_i y[k]
    K y[k]   = C_r x_r[k] + c_i xi[k] + D y[k]

(the same transfer function; ``A_r`` is then diagonally balanced for single
precision). The coil-current command is ``i[k] = -K y[k]`` clipped to
``+-current_limit``.

Anti-windup: conditional integration (Astrom and Hagglund 2006, sec. 3.5). While
the command is clipped, the integrator is not updated when its update would drive
the unclipped command further beyond the limit (``-c_i b_i y[k]`` of the same sign
as ``i[k]``); otherwise it integrates. Unsaturated, the controller is exactly the
linear ``K``. A controller without an integrator mode is only clipped.

Delay: the command computed from sample ``k`` is written ``delay`` samples later
(``controller.delay``; one on a DSP that writes at the next interrupt).

References
----------
K. J. Astrom and T. Hagglund (2006), Advanced PID Control, ISA, sec. 3.5
(integrator windup, conditional integration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.loop import balance_realisation
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace

FloatArray = NDArray[Any]

#: Distance of an eigenvalue from z = 1 below which it is the integrator mode.
INTEGRATOR_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class DspForm:
    """The split discrete controller (module docstring).

    Attributes
    ----------
    A, B, C : ndarray, shapes (m, m), (m, 1), (1, m)
        Regular part (balanced).
    D : float
    b_i, c_i : float
        Integrator input and output gains (0 and 0 without an integrator mode).
    has_integrator : bool
    dt : float
        Sample time [s].
    current_limit : float
        Output saturation [A].
    delay : int
        [samples].
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: float
    b_i: float
    c_i: float
    has_integrator: bool
    dt: float
    current_limit: float
    delay: int

    @property
    def order(self) -> int:
        """States of the regular part."""
        return int(self.A.shape[0])

    def linear(self) -> StateSpace:
        """The unsaturated controller ``K`` as a state space (regular part, then the integrator)."""
        m = self.order
        k = m + (1 if self.has_integrator else 0)
        A = np.zeros((k, k))
        A[:m, :m] = self.A
        B = np.zeros((k, 1))
        B[:m] = self.B
        C = np.zeros((1, k))
        C[:, :m] = self.C
        if self.has_integrator:
            A[m, m] = 1.0
            B[m, 0] = self.b_i
            C[0, m] = self.c_i
        return StateSpace(A, B, C, np.array([[self.D]]), dt=self.dt)


def dsp_form(K: StateSpace, *, current_limit: float, delay: int) -> DspForm:
    """Split a discrete controller into its integrator mode and the rest (module docstring)."""
    if K.dt <= 0:
        raise DesignError(f"expected a discrete controller, instead received dt = {K.dt!r}")
    if not (math.isfinite(current_limit) and current_limit > 0):
        raise DesignError(f"expected a positive current limit, instead received {current_limit!r} A")
    A, B, C, D = K.A, K.B[:, :1], K.C[:1], float(K.D[0, 0])
    n = K.order
    lam_l, W = np.linalg.eig(A.T)
    j = int(np.argmin(np.abs(lam_l - 1.0))) if n else -1
    if n == 0 or abs(lam_l[j] - 1.0) > INTEGRATOR_TOLERANCE * max(1.0, float(np.abs(A).max())):
        r = balance_realisation(StateSpace(A, B, C, np.zeros((1, 1))))
        return DspForm(r.A, r.B, r.C, D, 0.0, 0.0, False, K.dt, current_limit, delay)
    w = np.real(W[:, j])
    lam_r, V = np.linalg.eig(A)
    v = np.real(V[:, int(np.argmin(np.abs(lam_r - 1.0)))])
    v = v / float(w @ v)
    # orthonormal basis of null(w'): the last n-1 right singular vectors of w'
    _, _, vt = np.linalg.svd(w.reshape(1, -1))
    Vr = vt[1:].T
    T = np.hstack([Vr, v.reshape(-1, 1)])
    Ti = np.linalg.inv(T)
    At, Bt, Ct = Ti @ A @ T, Ti @ B, C @ T
    r = balance_realisation(StateSpace(At[:-1, :-1], Bt[:-1], Ct[:, :-1], np.zeros((1, 1))))
    return DspForm(r.A, r.B, r.C, D, float(Bt[-1, 0]), float(Ct[0, -1]), True, K.dt,
                   current_limit, delay)


class DspController:
    """Steps a :class:`DspForm` sample by sample (the C header's algorithm, in Python floats).

    ``step(y)`` takes the sample's error ``y`` [m] and returns the coil-current command
    written to the amplifier at this sample [A] (computed ``delay`` samples earlier);
    ``demand`` is then that command before the clip (diagnostics: how far beyond the limit).
    """

    def __init__(self, form: DspForm) -> None:
        self.form = form
        self._A = form.A.tolist()
        self._B = form.B[:, 0].tolist()
        self._C = form.C[0].tolist()
        self.reset()

    def reset(self) -> None:
        """Zero state, empty delay line (the header's ``_reset``)."""
        self.x = [0.0] * self.form.order
        self.xi = 0.0
        self.line: list[tuple[float, float]] = [(0.0, 0.0)] * self.form.delay
        self.demand = 0.0
        self._demand = 0.0

    def compute(self, y: float) -> float:
        """One controller update without the delay: the clipped command [A]."""
        f = self.form
        x = self.x
        u = f.D * y  # the C header's order of operations
        for c, xv in zip(self._C, x, strict=True):
            u += c * xv
        u += f.c_i * self.xi
        cmd = -u
        self._demand = cmd
        lim = f.current_limit
        out = min(max(cmd, -lim), lim)
        nxt = []
        for row, b in zip(self._A, self._B, strict=True):
            acc = b * y
            for a, xv in zip(row, x, strict=True):
                acc += a * xv
            nxt.append(acc)
        self.x = nxt
        if f.has_integrator:
            step = f.b_i * y
            if out == cmd or (-f.c_i * step) * cmd < 0:  # unsaturated, or leaving saturation
                self.xi += step
        return out

    def step(self, y: float) -> float:
        """Compute and pass through the delay line: the command written now [A]."""
        out = self.compute(y)
        if not self.line:
            self.demand = self._demand
            return out
        self.line.append((out, self._demand))
        written, self.demand = self.line.pop(0)
        return written
