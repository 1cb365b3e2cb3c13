"""The sampled axial loop that will run: discrete controller, computation delay, ZOH plant.

One loop model for the gates, the simulation and the export:

- the controller exactly as exported: its discrete form (Tustin, optionally
  prewarped, at the spec's sample time, :func:`ambdesign.control.loop.tustin`)
  or the designer's own discrete controller;
- ``controller.delay`` whole samples of computation delay ``z^-d`` (default
  one: a DSP reads the sensor at one interrupt and writes the command at the
  next);
- the plant seen through the DAC's zero-order hold, discretised exactly,
  ``A_d = exp(A T)``, ``B_d = int_0^T exp(A t) dt B`` (Franklin, Powell and
  Workman 1998, sec. 4.3.3) from the matrix exponential of
  ``[[A, B], [0, 0]] T`` (:func:`expm`).

Which plant (:func:`loop_plant`): the design plant the controller was
designed on, ``results["plant"].nominal`` (:mod:`ambdesign.axial.plant`):
with ``plant.source: physics`` eq. 8 driven through the coil and current
loop the spec states, ``r / (s + r)`` with ``r = w_a + R/L`` (what the
simulation integrates, :mod:`ambdesign.timedomain.liftoff`); with
``plant.source: identified`` the identified model alone: it was measured
from the current command, so it already contains the coil's lag (the fan's
eq. 10 pole at 942 rad/s is the coil's ``R/L = 943`` rad/s) and adding the
coil again would count that lag twice. A note says whether the identified
model has a pole near the coil rate.

The closed loop ``u = -z^-d K y`` is stable when every eigenvalue of its
state matrix (:func:`closed_loop_matrix`) lies inside the unit circle; its
margins come from :mod:`ambdesign.control.margins` on the unit circle up
to the Nyquist frequency.

References
----------
.. [1] Franklin, G. F., Powell, J. D. and Workman, M. L. (1998), Digital
   Control of Dynamic Systems, 3rd ed., sec. 4.3.3 (ZOH equivalent) and
   sec. 6.3 (Tustin).
.. [2] Higham, N. J. (2005), The scaling and squaring method for the matrix
   exponential revisited, SIAM J. Matrix Anal. Appl. 26(4), 1179-1193.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.margins import Factor, Loop, Margins, margins
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace

FloatArray = NDArray[Any]

#: Pade [13/13] coefficients of exp (Higham 2005, Table 2.3 / eq. 2.3).
_PADE13 = (64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
           129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
           40840800.0, 960960.0, 16380.0, 182.0, 1.0)
#: theta_13 of Higham (2005), Table 2.3: the 1-norm below which [13/13] is accurate to unit roundoff.
_THETA13 = 5.371920351148152


def expm(M: FloatArray) -> FloatArray:
    """Matrix exponential of (stacks of) square matrices, numpy only.

    Scaling and squaring with the [13/13] Pade approximant (Higham 2005,
    Algorithm 2.3, the branch for ``||M||_1 > theta_9``): ``M / 2^s`` with
    ``||M / 2^s||_1 <= theta_13``, the approximant, then ``s`` squarings.

    Parameters
    ----------
    M : ndarray, shape (..., n, n)

    Returns
    -------
    ndarray, shape (..., n, n)
    """
    M = np.asarray(M, float)
    n = M.shape[-1]
    norm = np.max(np.sum(np.abs(M), axis=-2), axis=-1)
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / _THETA13))).astype(int)
    X = M / np.exp2(s)[..., None, None]
    b = _PADE13
    eye = np.broadcast_to(np.eye(n), X.shape)
    X2 = X @ X
    X4 = X2 @ X2
    X6 = X4 @ X2
    U = X @ (X6 @ (b[13] * X6 + b[11] * X4 + b[9] * X2) + b[7] * X6 + b[5] * X4 + b[3] * X2 + b[1] * eye)
    V = X6 @ (b[12] * X6 + b[10] * X4 + b[8] * X2) + b[6] * X6 + b[4] * X4 + b[2] * X2 + b[0] * eye
    R = np.linalg.solve(V - U, V + U)
    smax = int(np.max(s)) if s.size else 0
    for j in range(smax):
        sq = (s > j)[..., None, None]
        R = np.where(sq, R @ R, R)
    out: FloatArray = R
    return out


def zoh(plant: StateSpace, dt: float) -> StateSpace:
    """Zero-order-hold equivalent of a continuous plant (module docstring): :func:`zoh_stack` of one."""
    Ad, Bd = zoh_stack(plant.A[None], plant.B[None], dt)
    return StateSpace(Ad[0], Bd[0], plant.C, plant.D, dt=dt)


def tustin_stack(A: FloatArray, B: FloatArray, C: FloatArray, D: FloatArray, dt: float, *,
                 prewarp: FloatArray | None = None) -> tuple[FloatArray, ...]:
    """Batched Tustin map of :func:`ambdesign.control.loop.tustin` (same formulas).

    Parameters
    ----------
    A, B, C, D : ndarray, shapes (k, n, n), (k, n, 1), (k or 1, 1, n), (k or 1, 1, 1)
    dt : float
        [s].
    prewarp : ndarray, shape (k,), optional
        Prewarp frequency of each design [rad/s].

    Returns
    -------
    A_d, B_d, C_d, D_d
    """
    k_des = A.shape[0]
    if prewarp is None:
        kk = np.full(k_des, 2.0 / dt)
    else:
        w = np.asarray(prewarp, float)
        kk = w / np.tan(w * dt / 2.0)
    kk3 = kk[:, None, None]
    n = A.shape[-1]
    eye = np.eye(n)
    Mx = eye - A / kk3
    Minv_B = np.linalg.solve(Mx, B)
    Ad = np.linalg.solve(Mx, eye + A / kk3)
    Bd = 2.0 / kk3 * Minv_B
    Cd = np.swapaxes(np.linalg.solve(np.swapaxes(Mx, -1, -2),
                                     np.swapaxes(np.broadcast_to(C, (k_des, 1, n)), -1, -2)), -1, -2)
    Dd = D + np.broadcast_to(C, (k_des, 1, n)) @ Minv_B / kk3
    return Ad, Bd, Cd, Dd


def with_delay(controller: StateSpace, delay: int) -> StateSpace:
    """``z^-delay K``: :func:`delay_line` of one discrete controller (the simulation's form)."""
    if delay <= 0:
        return controller
    A, B, C, D = delay_line(controller.A[None], controller.B[None, :, :1], controller.C[None, :1],
                            controller.D[None, :1, :1], delay)
    return StateSpace(A[0], B[0], C[0], D[0], dt=controller.dt)


def closed_loop_matrix(plant_d: StateSpace, Ak: FloatArray, Bk: FloatArray, Ck: FloatArray,
                       Dk: FloatArray) -> FloatArray:
    """State matrix of ``x_p+ = A_d x_p + B_d u``, ``u = -K y`` for a stack of controllers.

    The plant must be strictly proper (``y = C x_p``); ``K`` may have a
    feed-through ``D_k`` (Tustin controllers do).

    Parameters
    ----------
    plant_d : StateSpace
        Discrete plant.
    Ak, Bk, Ck, Dk : ndarray, shapes (k, m, m), (k, m, 1), (k, 1, m), (k, 1, 1)

    Returns
    -------
    ndarray, shape (k, n + m, n + m)
    """
    return _closed_loop((plant_d.A, plant_d.B[:, :1], plant_d.C[:1]), (Ak, Bk, Ck, Dk))


def _closed_loop(plant: tuple[FloatArray, ...], controller: tuple[FloatArray, ...]) -> FloatArray:
    """:func:`closed_loop_matrix` from the discrete plant's (A, B, C), one plant or a stack of k."""
    Ap, Bp, Cp = plant
    Ak, Bk, Ck, Dk = controller
    n, m, k = Ap.shape[-1], Ak.shape[-1], Ak.shape[0]
    out = np.zeros((k, n + m, n + m))
    out[:, :n, :n] = Ap - Bp @ (Dk @ Cp)
    out[:, :n, n:] = -Bp @ Ck
    out[:, n:, :n] = Bk @ Cp
    out[:, n:, n:] = Ak
    return out


def spectral_radius(M: FloatArray) -> FloatArray:
    """Largest eigenvalue magnitude of each matrix of a stack, shape (k,)."""
    out: FloatArray = np.max(np.abs(np.linalg.eigvals(M)), axis=-1)
    return out


def loop_plant(design: Any, results: Any) -> tuple[StateSpace, str]:
    """The continuous plant of the sampled loop and a sentence saying which (module docstring).

    It is the design plant, ``results["plant"].nominal``: the controller is
    designed on the loop that runs (:mod:`ambdesign.axial.plant`).

    Returns
    -------
    plant : StateSpace
        Current command [A] -> position [m].
    note : str
    """
    p = results["plant"]
    return p.nominal, p.nominal_note


# --------------------------------------------------------------------------- batched evaluation

#: Default smallest gain margin, as a factor in either direction (6 dB).
GAIN_MARGIN = 2.0
#: Default smallest phase margin [rad] (30 deg).
PHASE_MARGIN = math.radians(30.0)
#: Default smallest delay margin [sample periods]: the loop must survive one more sample of
#: delay than assumed (an interrupt that overruns once).
DELAY_MARGIN_SAMPLES = 1.0


def evaluate_discrete(plant: StateSpace, Ak: FloatArray, Bk: FloatArray, Ck: FloatArray,
                      Dk: FloatArray, *, dt: float, delay: int,
                      frequency: FloatArray) -> tuple[FloatArray, FloatArray, Margins]:
    """Stability and margins of ``k`` sampled loops sharing one continuous plant.

    Parameters
    ----------
    plant : StateSpace
        Continuous, strictly proper (current command [A] -> position [m]).
    Ak, Bk, Ck, Dk : ndarray, shapes (k, m, m), (k, m, 1), (k or 1, 1, m), (k or 1, 1, 1)
        Discrete controllers ``K`` (``u = -K y``) at sample time ``dt``.
    dt : float
        [s].
    delay : int
        Samples of computation delay.
    frequency : ndarray
        Analysis grid [Hz] (clipped to the Nyquist frequency and extended, :func:`margins`).

    Returns
    -------
    radius : ndarray, shape (k,)
        Spectral radius of the closed loop (< 1 stable).
    poles : ndarray, shape (k, n + m + delay)
        Closed-loop eigenvalues (z-plane).
    margins : Margins
    """
    if np.any(plant.D != 0):
        raise DesignError("expected a strictly proper plant, instead received a direct feed-through")
    k, m = Ak.shape[0], Ak.shape[-1]
    Ck = np.broadcast_to(Ck, (k, 1, m))
    Dk = np.broadcast_to(Dk, (k, 1, 1))
    pd = zoh(plant, dt)
    A2, B2, C2, D2 = delay_line(Ak, Bk, Ck, Dk, delay)
    poles = np.linalg.eigvals(closed_loop_matrix(pd, A2, B2, C2, D2))
    radius = np.max(np.abs(poles), axis=-1)
    loop = Loop((Factor.from_matrices(pd.A, pd.B[:, :1], pd.C[:1], pd.D[0, 0]),
                 Factor.from_matrices(Ak, Bk, Ck, Dk[:, 0, 0])), dt=dt, delay=delay)
    return radius, poles, margins(loop, frequency)


def delay_line(Ak: FloatArray, Bk: FloatArray, Ck: FloatArray, Dk: FloatArray,
               delay: int) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``z^-d K`` for a stack of controllers: the output goes through ``d`` shift registers.

    The one delay line of the package (the gates' loop, the sweep and the simulation's
    controller, :func:`with_delay`). A delay of ``d`` whole samples is ``d`` extra
    states, each the previous one a sample ago (Astrom and Wittenmark 1997, sec. 2.3,
    systems with time delay): register 1 takes ``y_K = C_k x_k + D_k e``, register
    ``j`` takes register ``j - 1``, the output is register ``d``, so the delayed
    controller is strictly proper.

    Parameters
    ----------
    Ak, Bk, Ck, Dk : ndarray, shapes (k, m, m), (k, m, 1), (k, 1, m), (k, 1, 1)
        Discrete controllers.
    delay : int
        Samples ``d`` (none added when ``d <= 0``).

    Returns
    -------
    A, B, C, D : ndarray, shapes (k, m + d, m + d), (k, m + d, 1), (k, 1, m + d), (k, 1, 1)

    References
    ----------
    .. [1] Astrom, K. J. and Wittenmark, B. (1997), Computer-Controlled Systems,
       3rd ed., Prentice Hall, sec. 2.3.
    """
    if delay <= 0:
        return Ak, Bk, Ck, Dk
    k, m = Ak.shape[0], Ak.shape[-1]
    N = m + delay
    A2 = np.zeros((k, N, N))
    A2[:, :m, :m] = Ak
    A2[:, m, :m] = Ck[:, 0, :]
    B2 = np.zeros((k, N, 1))
    B2[:, :m] = Bk
    B2[:, m, 0] = Dk[:, 0, 0]
    for j in range(1, delay):
        A2[:, m + j, m + j - 1] = 1.0
    C2 = np.zeros((k, 1, N))
    C2[:, 0, N - 1] = 1.0
    D2 = np.zeros((k, 1, 1))
    return A2, B2, C2, D2


def zoh_stack(A: FloatArray, B: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """:func:`zoh` of a stack of plants, shapes (k, n, n), (k, n, 1) -> ``A_d``, ``B_d``."""
    if not (math.isfinite(dt) and dt > 0):
        raise DesignError(f"expected a positive, finite sample time, instead received {dt!r} s")
    k, n, m = A.shape[0], A.shape[-1], B.shape[-1]
    M = np.zeros((k, n + m, n + m))
    M[:, :n, :n] = A
    M[:, :n, n:] = B
    E = expm(M * dt)
    return E[:, :n, :n], E[:, :n, n:]


def evaluate_stack(plant: tuple[FloatArray, FloatArray, FloatArray],
                   controller: tuple[FloatArray, FloatArray, FloatArray, FloatArray], *, dt: float,
                   delay: int, frequency: FloatArray) -> tuple[FloatArray, FloatArray, Margins, Loop]:
    """Stability and margins of ``k`` sampled loops, each with its own plant and controller.

    The batch of a study's variants: each loop gets the numbers it has alone
    (its own search grid and refinement, :func:`margins` with ``separate``).

    Parameters
    ----------
    plant : (A, B, C), ndarrays of shapes (k, n, n), (k, n, 1), (k, 1, n)
        Continuous, strictly proper plants (current command [A] -> position [m]).
    controller : (A, B, C, D), ndarrays of shapes (k, m, m), (k, m, 1), (k, 1, m), (k, 1, 1)
        Discrete controllers ``K`` (``u = -K y``) at sample time ``dt``.
    dt : float
        [s].
    delay : int
        Samples of computation delay.
    frequency : ndarray
        Analysis grid [Hz] (clipped to the Nyquist frequency and extended, :func:`margins`).

    Returns
    -------
    radius : ndarray, shape (k,)
    poles : ndarray, shape (k, n + m + delay)
        Closed-loop eigenvalues (z-plane).
    margins : Margins
    loop : Loop
        ``L = G_zoh z^-d K`` of every design (its response for plots).
    """
    Ap, Bp, Cp = plant
    Ak, Bk, Ck, Dk = controller
    Ad, Bd = zoh_stack(Ap, Bp, dt)
    A2, B2, C2, D2 = delay_line(Ak, Bk, Ck, Dk, delay)
    k = Ad.shape[0]
    Acl = _closed_loop((Ad, Bd, Cp), (A2, B2, C2, D2))
    poles = np.linalg.eigvals(Acl)
    radius = np.max(np.abs(poles), axis=-1)
    loop = Loop((Factor.from_matrices(Ad, Bd, Cp, np.zeros(k)),
                 Factor.from_matrices(Ak, Bk, Ck, Dk[:, 0, 0])), dt=dt, delay=delay)
    return radius, poles, margins(loop, frequency, separate=True), loop


def meets_defaults(radius: FloatArray, m: Margins) -> NDArray[np.bool_]:
    """Stable, with the default gain, phase and delay margins (:data:`GAIN_MARGIN` ...)."""
    gm = np.minimum(m.gain_margin_upper, np.where(m.gain_margin_lower > 0,
                                                  1.0 / np.maximum(m.gain_margin_lower, 1e-300),
                                                  math.inf))
    ok: NDArray[np.bool_] = (radius < 1.0) & (gm >= GAIN_MARGIN) & (m.phase_margin >= PHASE_MARGIN)
    return ok


#: Loops per :func:`margins` call of :func:`passes_defaults` (bounds a batch's memory).
MARGIN_BLOCK = 256


def passes_defaults(plant: tuple[FloatArray, FloatArray, FloatArray],
                    controller: tuple[FloatArray, FloatArray, FloatArray, FloatArray], *, dt: float,
                    delay: int, frequency: FloatArray) -> NDArray[np.bool_]:
    """:func:`meets_defaults` of ``k`` sampled loops (arguments of :func:`evaluate_stack`).

    An unstable loop fails whatever its margins, so only the stable ones (spectral
    radius < 1) have their margins found, each with its own grid (:func:`margins`
    with ``separate``, so the verdicts do not depend on the other loops), in blocks of
    :data:`MARGIN_BLOCK` loops.

    Returns
    -------
    ndarray of bool, shape (k,)
    """
    Ap, Bp, Cp = plant
    Ak, Bk, Ck, Dk = controller
    Ad, Bd = zoh_stack(Ap, Bp, dt)
    A2, B2, C2, D2 = delay_line(Ak, Bk, Ck, Dk, delay)
    k = Ad.shape[0]
    Acl = _closed_loop((Ad, Bd, Cp), (A2, B2, C2, D2))
    radius = spectral_radius(Acl)
    ok = np.zeros(k, bool)
    stable = np.flatnonzero(radius < 1.0)
    for start in range(0, stable.size, MARGIN_BLOCK):
        idx = stable[start : start + MARGIN_BLOCK]
        loop = Loop((Factor.from_matrices(Ad[idx], Bd[idx], Cp[idx], np.zeros(idx.size)),
                     Factor.from_matrices(Ak[idx], Bk[idx], Ck[idx], Dk[idx, 0, 0])),
                    dt=dt, delay=delay)
        ok[idx] = meets_defaults(radius[idx], margins(loop, frequency, separate=True))
    return ok
