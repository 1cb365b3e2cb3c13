"""Batched building blocks of the integrator-augmented LQG/LTR design.

Augmentation, Kalman filter and regulator gains, the compensator matrices
and the automatic recovery weight, each over a leading axis of designs (the
sweep solves 200 at once). The procedure and its references are stated in
:mod:`ambdesign.control.ltr`, which assembles one design from these.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.loop import modal_response
from ambdesign.control.riccati import solve_care
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace, tf2ss
from ambdesign.model import Design

# numpy dtype generics are not tracked precisely by mypy here; shapes and units are in the docs.
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]


#: Decades of recovery weight searched by the automatic choice of q, upwards from
#: ``q_0 = G(0)^-2`` (which puts the regulator's integrator pole near 1 rad/s).
LOG_Q_SPAN = 30.0


# --------------------------------------------------------------------------- Riccati


# --------------------------------------------------------------------------- augmentation


@dataclass(frozen=True, eq=False)
class Augmented:
    """The integrator-augmented plant and its fictitious noise matrix.

    Attributes
    ----------
    A : ndarray, shape (n + 1, n + 1), or (k, n + 1, n + 1) for a stack of plants
        ``[[0, 0], [B, A]]`` (state: integrator output = coil current [A], then plant);
        every matrix below then has the same leading axis (:func:`stack_augmented`).
    B : ndarray, shape (n + 1, 1)
        ``[1; 0]``.
    C : ndarray, shape (1, n + 1)
        ``[0, C]``.
    L : ndarray, shape (n + 1, 1)
        ``[G(0)^-1; -A^-1 B G(0)^-1]``.
    dc_gain : float or ndarray
        ``G(0)`` [m/A] (either sign); one per plant of a stack.
    unstable_poles : ndarray, shape (k,)
        Plant poles with positive real part [rad/s].
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    L: FloatArray
    dc_gain: float | FloatArray
    unstable_poles: ComplexArray

    @property
    def stacked(self) -> bool:
        """Whether this holds a stack of plants (a leading axis, :func:`stack_augmented`)."""
        return self.A.ndim == 3

    def take(self, idx: NDArray[np.intp]) -> Augmented:
        """The plants ``idx`` of a stack (itself when it holds one plant, shared by every design)."""
        if not self.stacked:
            return self
        dc = np.asarray(self.dc_gain, float)
        return Augmented(self.A[idx], self.B[idx], self.C[idx], self.L[idx], dc[idx], self.unstable_poles)


def stack_augmented(augs: list[Augmented]) -> Augmented:
    """One :class:`Augmented` with a leading axis of designs from plants of equal order.

    Every building block below takes it in place of one plant: design ``i`` of a
    batch then uses plant ``i``, and its Riccati solutions are found as if alone
    (``solve_care(separate=True)``); ``unstable_poles`` is left empty (per plant only).
    """
    return Augmented(np.stack([a.A for a in augs]), np.stack([a.B for a in augs]),
                     np.stack([a.C for a in augs]), np.stack([a.L for a in augs]),
                     np.array([a.dc_gain for a in augs], float), np.zeros(0, complex))


def _t(M: FloatArray) -> FloatArray:
    """Transpose of the last two axes (of one matrix or a stack)."""
    out: FloatArray = np.swapaxes(M, -1, -2)
    return out


def augment(plant: StateSpace) -> Augmented:
    """Integrator-augmented plant and the noise matrix giving a ``1/s`` target.

    The batch of one of :func:`augment_stack`, without the leading axis.

    Parameters
    ----------
    plant : StateSpace
        SISO, strictly proper, no pole at 0; input coil current [A], output
        position [m].

    Returns
    -------
    Augmented

    Raises
    ------
    DesignError
        If the plant has a feed-through, a pole at the origin, or the noise
        shaping does not give ``C_a (sI - A_a)^-1 L = 1/s``.

    References
    ----------
    Athans (1986); physics notes sec. 5.
    """
    aug, unstable = augment_stack([plant])
    return Augmented(aug.A[0], aug.B[0], aug.C[0], aug.L[0], float(np.asarray(aug.dc_gain)[0]), unstable[0])


def augment_stack(plants: Sequence[StateSpace]) -> tuple[Augmented, list[ComplexArray]]:
    """:func:`augment` of plants of equal order as one stack, and each plant's unstable poles.

    Every step is a stacked numpy call acting on each plant as if alone (LAPACK runs
    per matrix), so plant ``i`` of the stack gets the numbers it gets alone.

    Parameters
    ----------
    plants : sequence of StateSpace
        SISO, strictly proper, no pole at 0, all of the same order n.

    Returns
    -------
    aug : Augmented
        Stacked (leading axis k, :func:`stack_augmented`); ``unstable_poles`` empty.
    unstable : list of ndarray
        Each plant's poles with positive real part [rad/s].

    Raises
    ------
    DesignError
        For the first plant that :func:`augment` would refuse, with its message.
    """
    for plant in plants:
        if plant.D.shape != (1, 1) or plant.B.shape[1] != 1 or plant.C.shape[0] != 1:
            raise DesignError(f"expected a SISO plant, instead received D of shape {plant.D.shape}")
        if abs(plant.D[0, 0]) > 0:
            raise DesignError(
                f"expected a strictly proper plant (D = 0), instead received D = {plant.D[0, 0]!r}"
            )
    n = plants[0].order
    if any(p.order != n for p in plants):
        raise DesignError(
            "expected plants of one order in a stack, instead received orders "
            f"{sorted({p.order for p in plants})}"
        )
    if n == 0:
        raise DesignError("expected a plant without a pole at s = 0, instead received one")
    k = len(plants)
    A = np.stack([p.A for p in plants])
    B = np.stack([p.B for p in plants])
    C = np.stack([p.C for p in plants])
    poles = np.linalg.eigvals(A)  # (k, n)
    at_zero = np.min(np.abs(poles), axis=1) < 1e-9 * np.maximum(1.0, np.abs(A).max(axis=(1, 2)))
    if np.any(at_zero):
        raise DesignError("expected a plant without a pole at s = 0, instead received one")
    AinvB = np.linalg.solve(A, B)
    dc = -(C @ AinvB)[:, 0, 0]
    if np.any(dc == 0.0):
        raise DesignError("expected a plant with non-zero static gain G(0), instead received 0")
    L_L = 1.0 / dc
    Aa = np.zeros((k, n + 1, n + 1))
    Aa[:, 1:, 0] = B[:, :, 0]
    Aa[:, 1:, 1:] = A
    Ba = np.zeros((k, n + 1, 1))
    Ba[:, 0, 0] = 1.0
    Ca = np.concatenate([np.zeros((k, 1, 1)), C], axis=2)
    L = np.concatenate([L_L[:, None, None], -AinvB * L_L[:, None, None]], axis=1)
    # The target must be 1/s exactly: check at a few points spread over each plant's poles.
    scale = np.maximum(1.0, np.max(np.abs(poles), axis=1))
    s = 1j * scale[:, None] * np.array([1e-2, 1.0, 1e2])  # (k, 3)
    M = s[:, :, None, None] * np.eye(n + 1) - Aa[:, None]
    phi = np.linalg.solve(M, np.broadcast_to(L[:, None].astype(complex), (k, 3, n + 1, 1)))
    target = (Ca[:, None] @ phi)[..., 0, 0] * s
    bad = ~np.all(np.isclose(target, 1.0, rtol=1e-6, atol=0), axis=1)
    if np.any(bad):
        raise DesignError(
            "expected C_a (sI - A_a)^-1 L = 1/s for the augmented plant, instead received "
            f"s C_a (sI - A_a)^-1 L = {target[int(np.argmax(bad))].tolist()!r}"
        )
    unstable = [row[row.real > 0] for row in poles]
    return Augmented(Aa, Ba, Ca, L, dc, np.zeros(0, complex)), unstable


def kalman_gain(aug: Augmented, mu: FloatArray | float) -> FloatArray:
    """Kalman filter gains ``H = S C_a' / mu`` for one or many intensities.

    Parameters
    ----------
    aug : Augmented
    mu : float or ndarray, shape (k,)
        Measurement-noise intensities [m^2 s] (``1 / (2 pi f_b)^2`` scaled by the
        ``1/s`` target).

    Returns
    -------
    ndarray, shape (n + 1, 1) or (k, n + 1, 1)
    """
    mu_a = np.asarray(mu, dtype=float)
    k = mu_a.reshape(-1)
    At = np.broadcast_to(_t(aug.A), (k.size, *aug.A.shape[-2:]))
    Ct = np.broadcast_to(_t(aug.C), (k.size, *_t(aug.C).shape[-2:]))
    LL = np.broadcast_to(aug.L @ _t(aug.L), (k.size, *aug.A.shape[-2:]))
    S = solve_care(At, Ct, LL, k.reshape(-1, 1, 1), separate=aug.stacked)
    H = S @ _t(aug.C) / k.reshape(-1, 1, 1)
    return H[0] if mu_a.ndim == 0 else H


def regulator_gain(aug: Augmented, q: FloatArray | float, *,
                   groups: NDArray[np.intp] | None = None) -> FloatArray:
    """LQR gains ``G_c = B_a' P`` for ``Q = q C_a' C_a``, ``R = 1``.

    Parameters
    ----------
    aug : Augmented
    q : float or ndarray, shape (k,)
        Recovery weights.
    groups : ndarray of int, shape (k,), optional
        For a stack of plants: which solutions iterate together (``solve_care(groups=)``);
        by default each alone.

    Returns
    -------
    ndarray, shape (1, n + 1) or (k, 1, n + 1)
    """
    q_a = np.asarray(q, dtype=float)
    k = q_a.reshape(-1)
    A = np.broadcast_to(aug.A, (k.size, *aug.A.shape[-2:]))
    B = np.broadcast_to(aug.B, (k.size, *aug.B.shape[-2:]))
    Q = k.reshape(-1, 1, 1) * (_t(aug.C) @ aug.C)
    P = solve_care(A, B, Q, np.ones((1, 1)), separate=aug.stacked,
                   groups=groups if aug.stacked else None)
    Gc = _t(aug.B) @ P
    return Gc[0] if q_a.ndim == 0 else Gc


def compensator_matrices(
    aug: Augmented, Gc: FloatArray, H: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """State matrices of ``K = K_LQG / s`` (batched over leading axes).

    States: the observer ``x_hat`` (n + 1) then the output integrator.
    ``x_hat' = (A_a - B_a G_c - H C_a) x_hat + H y``, ``w' = G_c x_hat``,
    ``K y = w`` (the coil current is ``u = -w``).

    Returns
    -------
    A_K : ndarray, shape (..., n + 2, n + 2)
    B_K : ndarray, shape (..., n + 2, 1)
    C_K : ndarray, shape (1, n + 2)
    """
    m = aug.A.shape[-1]
    F = aug.A - aug.B @ Gc - H @ aug.C
    lead = F.shape[:-2]
    A_K = np.zeros((*lead, m + 1, m + 1))
    A_K[..., :m, :m] = F
    A_K[..., m, :m] = Gc[..., 0, :]
    B_K = np.zeros((*lead, m + 1, 1))
    B_K[..., :m, :] = H
    C_K = np.zeros((1, m + 1))
    C_K[0, m] = 1.0
    return A_K, B_K, C_K


# --------------------------------------------------------------------------- frequency responses


# --------------------------------------------------------------------------- loop properties


# --------------------------------------------------------------------------- recovery


def target_crossover(aug: Augmented, H: FloatArray, frequency: FloatArray) -> FloatArray:
    """Gain-crossover frequency of the Kalman-filter loop ``G_KF`` [Hz].

    The highest crossing of ``|G_KF| = 1`` on (every fourth point of) the grid,
    refined by bisection in log frequency on the exact response.

    Parameters
    ----------
    aug : Augmented
    H : ndarray, shape (k, n + 1, 1)
    frequency : ndarray, shape (f,)
        Search grid [Hz].

    Returns
    -------
    ndarray, shape (k,)
    """
    coarse = frequency[::4] if frequency.size > 64 else frequency
    s = 2j * np.pi * coarse
    A = np.broadcast_to(aug.A, (H.shape[0], *aug.A.shape[-2:]))
    g = np.log(np.abs(modal_response(A, H, aug.C, s)))
    crosses = np.sign(g[:, :-1]) * np.sign(g[:, 1:]) < 0
    last = np.where(
        crosses.any(axis=1), crosses.shape[1] - 1 - np.argmax(crosses[:, ::-1], axis=1), -1
    )
    if np.any(last < 0):
        raise DesignError(
            "expected the Kalman-filter loop to cross 0 dB inside the analysis frequency range, "
            "instead received no crossing: widen analysis.frequency_range"
        )
    lo = np.log(coarse[last])
    hi = np.log(coarse[last + 1])
    eye = np.eye(aug.A.shape[-1])
    Hc = H.astype(complex)
    for _ in range(30):  # bracket / 2^30: far below any use
        mid = 0.5 * (lo + hi)
        sm = (2j * np.pi * np.exp(mid)).reshape(-1, 1, 1)
        gm = np.abs((aug.C @ np.linalg.solve(sm * eye - aug.A, Hc))[:, 0, 0])
        above = gm > 1.0  # |G_KF| falls through 1 at the highest crossing
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    out: FloatArray = np.exp(0.5 * (lo + hi))
    return out


def recovery_errors(
    aug: Augmented, Gc: FloatArray, H: FloatArray, frequency: FloatArray
) -> FloatArray:
    """Relative recovery error ``|G_KF - G_a K_LQG| / |G_KF|`` at one frequency per design.

    Parameters
    ----------
    aug : Augmented
    Gc : ndarray, shape (k, 1, n + 1)
    H : ndarray, shape (k, n + 1, 1)
    frequency : ndarray, shape (k,)
        [Hz], typically the target crossover of each design.

    Returns
    -------
    ndarray, shape (k,)

    References
    ----------
    Stein and Athans (1987), eq. 23 (recovery of the filter loop).
    """
    s = (2j * np.pi * frequency).reshape(-1, 1, 1)
    m = aug.A.shape[-1]
    eye = np.eye(m)
    phi_H = np.linalg.solve(s * eye - aug.A, H.astype(complex))  # (k, m, 1)
    g_kf = (aug.C @ phi_H)[:, 0, 0]
    phi_B = np.linalg.solve(s * eye - aug.A, np.broadcast_to(aug.B, H.shape).astype(complex))
    g_a = (aug.C @ phi_B)[:, 0, 0]
    F = aug.A - aug.B @ Gc - H @ aug.C
    k_lqg = (Gc @ np.linalg.solve(s * eye - F, H.astype(complex)))[:, 0, 0]
    out: FloatArray = np.abs(g_kf - g_a * k_lqg) / np.abs(g_kf)
    return out


def smallest_recovery(
    aug: Augmented,
    H: FloatArray,
    crossover: FloatArray,
    *,
    recovery_error: float,
    resolution: float = 0.01,
) -> tuple[FloatArray, FloatArray]:
    """Smallest recovery weights ``q`` meeting a recovery error at the target crossover.

    Root of ``h(x) = log(err(10^x) / target)`` in ``x = log10 q`` over
    ``[log10 q_0, log10 q_0 + LOG_Q_SPAN]`` with ``q_0 = G(0)^-2``, all
    designs at once, by the Illinois variant of regula falsi (Dowell and
    Jarratt 1971): the bracket ``h(lo) > 0 >= h(hi)`` is kept, so the
    answer always meets the target. Once recovery starts ``h`` falls
    almost linearly in ``x`` (the error decays like a power of q), which
    the secant step exploits; for small q the error first grows a little,
    which only moves ``lo``. Stops when the error is within 0.5 % below the
    target or the bracket is narrower than ``resolution``.

    Parameters
    ----------
    aug : Augmented
    H : ndarray, shape (k, n + 1, 1)
    crossover : ndarray, shape (k,)
        Target crossover of each design [Hz].
    recovery_error : float
        Allowed relative recovery error.
    resolution : float
        Bracket width at which the search stops [decades].

    Returns
    -------
    q : ndarray, shape (k,)
        The weights (the top of the range where the target is out of reach).
    error : ndarray, shape (k,)
        The recovery error reached.
    """
    k = H.shape[0]
    target = math.log(recovery_error)

    def h(x: FloatArray, idx: NDArray[np.intp]) -> FloatArray:
        sub = aug.take(idx)
        # a design's points iterate together, as its plant's stack alone does
        err = recovery_errors(sub, regulator_gain(sub, 10.0**x, groups=idx), H[idx], crossover[idx])
        out: FloatArray = np.log(err) - target
        return out

    every = np.arange(k)
    dc = np.broadcast_to(np.asarray(aug.dc_gain, float), (k,))
    lo = np.array([-2.0 * math.log10(abs(float(g))) for g in dc])
    hi = lo + LOG_Q_SPAN
    both = h(np.concatenate([lo, hi]), np.concatenate([every, every]))
    h_lo, h_hi = both[:k], both[k:]
    true_hi = h_hi.copy()  # h at hi without the Illinois halving
    active = np.flatnonzero((h_hi <= 0) & (h_lo > 0))
    side = np.zeros(k, dtype=int)  # Illinois: which end was kept last time (+1 lo, -1 hi)
    for _ in range(60):
        if active.size == 0:
            break
        a, b, fa, fb = lo[active], hi[active], h_lo[active], h_hi[active]
        x = b - fb * (b - a) / (fb - fa)
        # keep the step inside the bracket and away from its ends
        x = np.clip(x, a + 0.01 * (b - a), b - 0.01 * (b - a))
        fx = h(x, active)
        meets = fx <= 0
        hi[active] = np.where(meets, x, b)
        h_hi[active] = np.where(meets, fx, fb)
        true_hi[active] = np.where(meets, fx, true_hi[active])
        lo[active] = np.where(meets, a, x)
        h_lo[active] = np.where(meets, fa, fx)
        # Illinois: halve the value at an end kept twice in a row
        keep = np.where(meets, 1, -1)
        twice = keep == side[active]
        h_lo[active] = np.where(twice & meets, 0.5 * h_lo[active], h_lo[active])
        h_hi[active] = np.where(twice & ~meets, 0.5 * h_hi[active], h_hi[active])
        side[active] = keep
        done = (hi[active] - lo[active] < resolution) | (meets & (fx > math.log(0.995)))
        active = active[~done]
    q0 = h_lo <= 0  # already recovered at q_0 (h_lo is then the true value)
    hi = np.where(q0, lo, hi)
    q: FloatArray = 10.0**hi
    error: FloatArray = np.exp(np.where(q0, h_lo, true_hi) + target)
    return q, error


def batch_designs(
    aug: Augmented,
    bandwidths: FloatArray,
    *,
    grid: FloatArray,
    recovery: float | None,
    recovery_error: float,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Controllers ``K`` of many bandwidths at once (steps 3-5 of the module docstring).

    Returns
    -------
    A_K : ndarray, shape (k, n + 2, n + 2)
    B_K : ndarray, shape (k, n + 2, 1)
    C_K : ndarray, shape (1, n + 2)
    q : ndarray, shape (k,)
    """
    mu = 1.0 / (2 * np.pi * bandwidths) ** 2
    H = kalman_gain(aug, mu)
    if recovery is None:
        f_target = target_crossover(aug, H, grid)
        q, _ = smallest_recovery(aug, H, f_target, recovery_error=recovery_error)
    else:
        q = np.full(bandwidths.shape, float(recovery))
    Gc = regulator_gain(aug, q)
    A_K, B_K, C_K = compensator_matrices(aug, Gc, H)
    return A_K, B_K, C_K, q


def design_frequencies(design: Design) -> FloatArray:
    """The analysis frequency grid [Hz] (log-spaced)."""
    a = design.analysis
    return np.geomspace(a.frequency_min, a.frequency_max, a.frequency_points)


def nominal_plant(design: Design, results: Any) -> StateSpace:
    """The design plant: ``results["plant"].nominal`` when that analysis exists.

    Falls back to the spec's identified transfer function (``plant.identified``)
    while no plant analysis is registered.
    """
    from ambdesign.analyses import ANALYSES

    if "plant" in ANALYSES:
        nominal: StateSpace = results["plant"].nominal
        return nominal
    tf = design.plant.identified
    if tf is None:
        raise DesignError(
            "expected plant.identified in the spec (no plant analysis is available), "
            "instead received none"
        )
    return tf2ss(tf.num, tf.den)
