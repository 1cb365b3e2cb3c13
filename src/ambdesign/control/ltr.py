"""Integrator-augmented LQG/LTR design of the axial controller.

The design of the paper's sec. 4.2 (Athans 1986; Stein and Athans 1987):

1. Augment the plant ``G`` (coil current [A] -> position [m]) with an
   integrator at its input: ``x_a = [w; x]``, ``w' = v``, ``i = w``, so
   ``A_a = [[0, 0], [B, A]]``, ``B_a = [1; 0]``, ``C_a = [0, C]`` and
   ``G_a = G / s``.
2. Fictitious process noise ``L = [L_L; L_H]`` with ``L_L = G(0)^-1`` and
   ``L_H = -A^-1 B L_L``, chosen so that ``C_a (sI - A_a)^-1 L = 1/s``
   exactly (checked numerically in :func:`augment`).
3. Kalman filter with measurement intensity ``mu = 1 / (2 pi f_b)^2``:
   ``A_a S + S A_a' + L L' - S C_a' C_a S / mu = 0``, ``H = S C_a' / mu``.
   The target loop ``G_KF = C_a (sI - A_a)^-1 H`` behaves like
   ``1 / (sqrt(mu) s)`` for a stable plant; with an unstable plant pole
   ``p`` its crossover moves to about ``1/sqrt(mu) + 2 p`` [rad/s].
4. Cheap-control LQR with ``Q = q C_a' C_a``, ``R = 1``:
   ``G_c = B_a' P``. As ``q`` grows the loop ``G_a K_LQG`` recovers
   ``G_KF`` (for a minimum-phase plant).
5. ``K_LQG(s) = G_c (sI - A_a + B_a G_c + H C_a)^-1 H`` and the controller
   on the plant is ``K = K_LQG / s``, used as ``u = -K y``.

The Riccati equations are solved numpy-only by the matrix sign function of
the Hamiltonian (Roberts 1980; Byers 1987) after diagonal balancing,
batched over designs: importing ``scipy.linalg`` costs about 0.3 s, which
``ambdesign check`` cannot afford. The eigenvector method of Laub (1979) is
not used because the LTR filter problem has a double eigenvalue by
construction (the mirrored unstable pole lands on the stable pole of the
same magnitude), where eigenvectors are nearly parallel.

References
----------
.. [1] Yeh, T.-J. et al. (2015), Design, analysis and control of a
   semi-active magnetic bearing system for rotating machine applications,
   sec. 4.2 and eqs. 10-12.
.. [2] Athans, M. (1986), A tutorial on the LQG/LTR method, Proc. ACC.
.. [3] Stein, G. and Athans, M. (1987), The LQG/LTR procedure for
   multivariable feedback control design, IEEE TAC 32(2), 105-114.
.. [4] Laub, A. J. (1979), A Schur method for solving algebraic Riccati
   equations, IEEE TAC 24(6), 913-921 (Hamiltonian formulation).
.. [5] Roberts, J. D. (1980), Linear model reduction and solution of the
   algebraic Riccati equation by use of the sign function, Int. J. Control
   32(4), 677-687.
.. [6] Byers, R. (1987), Solving the algebraic Riccati equation with the
   matrix sign function, Linear Algebra Appl. 85, 267-279.
.. [7] ISO 14839-3:2006, Mechanical vibration - Vibration of rotating
   machinery equipped with active magnetic bearings - Part 3: Evaluation
   of stability (sensitivity zones A-D).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.loop import (
    ISO_14839_ZONES,
    balance_stack,
    iso_zone,
    modal_response,
    tf_coefficients,
    tustin,
    zpk_of,
)
from ambdesign.control.lqg import (
    augment_stack,
    compensator_matrices,
    kalman_gain,
    nominal_plant,
    recovery_errors,
    regulator_gain,
    smallest_recovery,
    target_crossover,
)
from ambdesign.control.margins import Factor, Loop, margins
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace
from ambdesign.model import Design

# numpy dtype generics are not tracked precisely by mypy here; shapes and units are in the docs.
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]



#: Largest relative distance between a separation-principle pole (regulator or filter) and
#: the nearest closed-loop pole for the design to count as numerically reliable. The filter
#: has a double pole by construction (the mirrored unstable pole), which rounding splits by
#: about sqrt(eps * cond): 2e-5 for the fan's 50 Hz design; 1e-3 leaves a factor 50.
SEPARATION_TOLERANCE = 1e-3


# --------------------------------------------------------------------------- discretisation


# --------------------------------------------------------------------------- display forms


# --------------------------------------------------------------------------- the design


@dataclass(frozen=True, eq=False)
class LtrDesign:
    """One LQG/LTR design and its loop properties.

    Attributes
    ----------
    plant : StateSpace
        Design plant (coil current [A] -> position [m]).
    controller : StateSpace
        ``K = K_LQG / s`` for negative feedback ``u = -K y``: input position
        [m], output coil current [A]; order n + 2, states diagonally
        balanced (:func:`balance_realisation`).
    discrete : StateSpace
        Tustin discretisation of ``controller`` at ``sample_rate``.
    discretisation : str
        ``"tustin"`` or ``"tustin-prewarp"``.
    prewarp_frequency : float or None
        [Hz] when prewarped (the achieved crossover).
    sample_rate : float
        [Hz].
    bandwidth : float
        Designated bandwidth f_b [Hz] (``mu = 1 / (2 pi f_b)^2``).
    mu : float
        Fictitious measurement-noise intensity.
    recovery : float
        LTR weight q used.
    recovery_automatic : bool
        Whether q was chosen automatically to meet ``recovery_error_limit``.
    recovery_error_limit : float
        Target of the automatic choice.
    recovery_error : float
        ``|G_KF - G_a K_LQG| / |G_KF|`` at the target crossover.
    kalman_gain : ndarray, shape (n + 1, 1)
        H.
    regulator_gain : ndarray, shape (1, n + 1)
        G_c.
    unstable_poles : ndarray
        Plant poles in the right half plane [rad/s].
    target_crossover : float
        Crossover of the Kalman-filter loop ``G_KF`` [Hz].
    crossover_estimate : float
        ``(2 pi f_b + 2 sum(p)) / 2 pi`` with the unstable poles ``p`` [Hz].
    crossover : float
        Achieved crossover of ``L = G K`` [Hz].
    gain_margin_upper, gain_margin_lower : float
        Gain factors at the edges of the stable range (ratios).
    phase_margin : float
        [rad] (``phase_margin_deg`` for display).
    peak_sensitivity : float
        ``max |S|`` (ratio).
    peak_sensitivity_frequency : float
        [Hz].
    sensitivity_zone : str
        ISO 14839-3 zone A-D.
    sensitivity_zone_limits : tuple of float
        The zone limits used.
    peak_complementary_sensitivity : float
        ``max |T|``.
    closed_loop_poles : ndarray
        [rad/s].
    closed_loop_stable : bool
    delay_margin : float
        Smallest added loop delay that destabilises the continuous loop [s].
    gain_margin_upper_frequency, gain_margin_lower_frequency : float
        Phase crossovers bounding the stable gain range [Hz] (NaN: none).
    separation_poles : ndarray
        Regulator poles ``eig(A_a - B_a G_c)`` and filter poles ``eig(A_a - H C_a)`` [rad/s].
    separation_error : float
        Largest relative distance from a separation pole to the nearest closed-loop pole
        (the separation principle makes it zero in exact arithmetic).
    eigenvector_condition : float
        Condition number of the closed loop's eigenvector matrix.
    controller_zeros, controller_poles : ndarray
        [rad/s] (display).
    controller_gain : float
        High-frequency gain of ``K`` in zpk form (display).
    controller_num, controller_den : ndarray
        Transfer-function coefficients of ``K`` (display, like the paper's eq. 12).
    nonminimum_phase : bool
        Plant has right-half-plane zeros (recovery cannot succeed there).
    warnings : tuple of str
    frequency : ndarray, shape (f,)
        Frequency grid [Hz] of the responses below.
    loop : ndarray, shape (f,)
        ``L(j w) = G K``.
    target_loop : ndarray, shape (f,)
        ``G_KF(j w)``.
    controller_response : ndarray, shape (f,)
        ``K(j w)``.
    """

    plant: StateSpace
    controller: StateSpace
    discrete: StateSpace
    discretisation: str
    prewarp_frequency: float | None
    sample_rate: float
    bandwidth: float
    mu: float
    recovery: float
    recovery_automatic: bool
    recovery_error_limit: float
    recovery_error: float
    kalman_gain: FloatArray
    regulator_gain: FloatArray
    unstable_poles: ComplexArray
    target_crossover: float
    crossover_estimate: float
    crossover: float
    gain_margin_upper: float
    gain_margin_lower: float
    phase_margin: float
    peak_sensitivity: float
    peak_sensitivity_frequency: float
    sensitivity_zone: str
    sensitivity_zone_limits: tuple[float, float, float]
    peak_complementary_sensitivity: float
    closed_loop_poles: ComplexArray
    closed_loop_stable: bool
    delay_margin: float
    gain_margin_upper_frequency: float
    gain_margin_lower_frequency: float
    separation_poles: ComplexArray
    separation_error: float
    eigenvector_condition: float
    controller_zeros: ComplexArray
    controller_poles: ComplexArray
    controller_gain: float
    controller_num: FloatArray
    controller_den: FloatArray
    nonminimum_phase: bool
    frequency: FloatArray = field(repr=False)
    loop: ComplexArray = field(repr=False)
    target_loop: ComplexArray = field(repr=False)
    controller_response: ComplexArray = field(repr=False)
    warnings: tuple[str, ...] = ()

    @property
    def numerically_reliable(self) -> bool:
        """Closed-loop poles contain the separation poles within :data:`SEPARATION_TOLERANCE`."""
        return bool(self.separation_error <= SEPARATION_TOLERANCE)

    @property
    def phase_margin_deg(self) -> float:
        """Phase margin [deg] (display)."""
        return math.degrees(self.phase_margin)

    @property
    def gain_margin_upper_db(self) -> float:
        """Upper gain margin [dB]."""
        return 20 * math.log10(self.gain_margin_upper) if self.gain_margin_upper > 0 else math.nan

    @property
    def gain_margin_lower_db(self) -> float:
        """Lower gain margin [dB] (negative)."""
        return 20 * math.log10(self.gain_margin_lower) if self.gain_margin_lower > 0 else -math.inf

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI; complex numbers as [real, imag] pairs)."""

        def cx(z: ComplexArray) -> list[list[float]]:
            return [[float(v.real), float(v.imag)] for v in np.asarray(z).ravel()]

        return {
            "bandwidth": self.bandwidth,
            "mu": self.mu,
            "recovery": self.recovery,
            "recovery_automatic": self.recovery_automatic,
            "recovery_error": self.recovery_error,
            "recovery_error_limit": self.recovery_error_limit,
            "target_crossover": self.target_crossover,
            "crossover_estimate": self.crossover_estimate,
            "crossover": self.crossover,
            "gain_margin_upper": self.gain_margin_upper,
            "gain_margin_lower": self.gain_margin_lower,
            "phase_margin": self.phase_margin,
            "peak_sensitivity": self.peak_sensitivity,
            "peak_sensitivity_frequency": self.peak_sensitivity_frequency,
            "sensitivity_zone": self.sensitivity_zone,
            "sensitivity_zone_limits": list(self.sensitivity_zone_limits),
            "peak_complementary_sensitivity": self.peak_complementary_sensitivity,
            "closed_loop_stable": self.closed_loop_stable,
            "delay_margin": self.delay_margin,
            "gain_margin_upper_frequency": self.gain_margin_upper_frequency,
            "gain_margin_lower_frequency": self.gain_margin_lower_frequency,
            "separation_error": self.separation_error,
            "separation_tolerance": SEPARATION_TOLERANCE,
            "numerically_reliable": self.numerically_reliable,
            "eigenvector_condition": self.eigenvector_condition,
            "closed_loop_poles": cx(self.closed_loop_poles),
            "unstable_poles": cx(self.unstable_poles),
            "kalman_gain": self.kalman_gain.tolist(),
            "regulator_gain": self.regulator_gain.tolist(),
            "controller": self.controller.to_dict(),
            "discrete": {**self.discrete.to_dict(), "method": self.discretisation},
            "prewarp_frequency": self.prewarp_frequency,
            "sample_rate": self.sample_rate,
            "controller_zeros": cx(self.controller_zeros),
            "controller_poles": cx(self.controller_poles),
            "controller_gain": self.controller_gain,
            "controller_num": self.controller_num.tolist(),
            "controller_den": self.controller_den.tolist(),
            "nonminimum_phase": self.nonminimum_phase,
            "warnings": list(self.warnings),
        }


def ltr_design(
    plant: StateSpace,
    *,
    bandwidth: float,
    sample_rate: float,
    frequency: FloatArray,
    recovery: float | None = None,
    recovery_error: float = 0.1,
    prewarp: bool = False,
    zone_limits: tuple[float, float, float] = ISO_14839_ZONES,
) -> LtrDesign:
    """Design the integrator-augmented LQG/LTR controller for one bandwidth.

    The batch of one of :func:`ltr_designs` (one code path for ``check`` and a study).

    Parameters
    ----------
    plant : StateSpace
        Coil current [A] -> position [m], strictly proper.
    bandwidth : float
        Designated bandwidth f_b [Hz].
    sample_rate : float
        Controller sample rate [Hz] for the Tustin discretisation.
    frequency : ndarray, shape (f,)
        Increasing frequency grid [Hz] for margins and crossovers.
    recovery : float, optional
        LTR weight q; None chooses the smallest q with
        ``recovery_error`` at the target crossover.
    recovery_error : float
        Allowed recovery error for the automatic q.
    prewarp : bool
        Prewarp the Tustin map at the achieved crossover.
    zone_limits : tuple of float
        ISO 14839-3 peak-sensitivity zone limits A/B, B/C, C/D.

    Returns
    -------
    LtrDesign

    References
    ----------
    Yeh (2015) sec. 4.2; Athans (1986); physics notes sec. 5.
    """
    return ltr_designs([plant], bandwidth=bandwidth, sample_rate=sample_rate, frequency=frequency,
                       recovery=recovery, recovery_error=recovery_error, prewarp=prewarp,
                       zone_limits=zone_limits)[0]


def ltr_designs(
    plants: Sequence[StateSpace],
    *,
    bandwidth: float,
    sample_rate: float,
    frequency: FloatArray,
    recovery: float | None = None,
    recovery_error: float = 0.1,
    prewarp: bool = False,
    zone_limits: tuple[float, float, float] = ISO_14839_ZONES,
) -> list[LtrDesign]:
    """:func:`ltr_design` of many plants of one order with the same settings, as one stack.

    Every step runs along a leading axis of plants: the augmentation
    (:func:`~ambdesign.control.lqg.augment_stack`), both Riccati equations by the
    batched sign function, each member scaling and stopping its iteration as it
    would alone (``solve_care(separate=True)``), the automatic recovery weight (one
    regula-falsi iteration for every plant at once), the balanced controllers, the
    closed loops' eigenvalues, the frequency responses (:func:`modal_response`) and
    the margins (``margins(separate=True)``: each design its own grid and stopping).
    Each step acts on each plant as on a batch of one (LAPACK runs per matrix, the
    rest is elementwise), so design ``i`` is the design of ``plants[i]`` alone; only
    the display forms (transfer-function coefficients, zeros and poles) and the
    Tustin map are made per design. tests/test_ltr_batch.py checks it.

    Parameters
    ----------
    plants : sequence of StateSpace
        Coil current [A] -> position [m], strictly proper, all of the same order.
    bandwidth, sample_rate, frequency, recovery, recovery_error, prewarp, zone_limits
        As :func:`ltr_design`, shared by every plant.

    Returns
    -------
    list of LtrDesign
        One per plant, in order.

    Raises
    ------
    DesignError
        Invalid settings, or a plant that cannot be designed for (the first such
        plant's reason: one failing plant fails the stack; the caller designs alone).
    """
    if not (math.isfinite(bandwidth) and bandwidth > 0):
        raise DesignError(f"expected a positive, finite bandwidth [Hz], instead received {bandwidth!r}")
    if not (math.isfinite(sample_rate) and sample_rate > 0):
        raise DesignError(f"expected a positive, finite sample rate [Hz], instead received {sample_rate!r}")
    if not bandwidth < 0.5 * sample_rate:
        raise DesignError(
            f"expected a bandwidth below the Nyquist frequency {0.5 * sample_rate:g} Hz of the "
            f"{sample_rate:g} Hz sample rate, instead received {bandwidth!r} Hz"
        )
    if recovery is not None and not (math.isfinite(recovery) and recovery > 0):
        raise DesignError(
            f"expected a positive, finite recovery weight q, instead received {recovery!r}"
        )
    if not plants:
        return []
    k = len(plants)
    aug, unstable = augment_stack(plants)
    mu = 1.0 / (2 * math.pi * bandwidth) ** 2
    H = kalman_gain(aug, np.full(k, mu))
    f_target = target_crossover(aug, H, frequency)
    if recovery is None:
        q, reached = smallest_recovery(aug, H, f_target, recovery_error=recovery_error)
    else:
        q, reached = np.full(k, float(recovery)), np.full(k, math.nan)
    Gc = regulator_gain(aug, q)
    err = recovery_errors(aug, Gc, H, f_target)
    A_K, B_K, C_K = compensator_matrices(aug, Gc, H)
    Ak, Bk, Ck = balance_stack(A_K, B_K, C_K)
    Ag = np.stack([p.A for p in plants])
    Bg = np.stack([p.B for p in plants])
    Cg = np.stack([p.C for p in plants])
    n, m = Ag.shape[-1], Ak.shape[-1]
    # the closed loop of u = -K y (lti.feedback_negative with D = 0): [[A, -B C_K], [B_K C, A_K]]
    Acl = np.zeros((k, n + m, n + m))
    Acl[:, :n, :n] = Ag
    Acl[:, :n, n:] = -(Bg @ Ck)
    Acl[:, n:, :n] = Bk @ Cg
    Acl[:, n:, n:] = Ak
    cl_poles, cl_vectors = np.linalg.eig(Acl)
    stable = np.all(cl_poles.real < 0, axis=1)
    sep = np.concatenate([np.linalg.eigvals(aug.A - aug.B @ Gc),
                          np.linalg.eigvals(aug.A - H @ aug.C)], axis=1)
    sep_error = np.max(np.min(np.abs(cl_poles[:, None, :] - sep[:, :, None]), axis=2)
                       / np.maximum(np.abs(sep), 1.0), axis=1)
    condition = np.linalg.cond(cl_vectors)
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    g_resp = modal_response(Ag, Bg, Cg, s)
    k_resp = modal_response(Ak, Bk, Ck, s)
    target = modal_response(aug.A, H, aug.C, s)
    zero = np.zeros(k)
    mg = margins(Loop((Factor.from_matrices(Ag, Bg, Cg, zero), Factor.from_matrices(Ak, Bk, Ck, zero))),
                 frequency, separate=True)
    dt = 1.0 / sample_rate
    out: list[LtrDesign] = []
    for i, plant in enumerate(plants):
        warnings: list[str] = []
        zeros_p = np.roots(tf_coefficients(plant)[0])
        nonminimum = bool(np.any(zeros_p.real > 0))
        if nonminimum:
            warnings.append(
                "the plant is non-minimum phase (zeros "
                + ", ".join(f"{z:.4g}" for z in zeros_p[zeros_p.real > 0])
                + " rad/s): loop transfer recovery cannot succeed"
            )
        if recovery is None and reached[i] > recovery_error:
            warnings.append(
                f"recovery error {reached[i]:.3g} at crossover stays above {recovery_error:.3g} "
                f"up to q = {q[i]:.3g}"
            )
        if not stable[i]:
            warnings.append("the nominal closed loop is unstable")
        K = StateSpace(Ak[i], Bk[i], Ck[i], np.zeros((1, 1)))
        one = mg.one(i)
        prewarp_hz = one["crossover"] if prewarp else None
        discrete = tustin(
            K, dt, prewarp_frequency=None if prewarp_hz is None else 2 * math.pi * prewarp_hz
        )
        num, den = tf_coefficients(K)
        zeros_k, poles_k, gain_k = zpk_of(num, den)
        peak = one["peak_sensitivity"]
        p_sum = float(np.sum(unstable[i].real))
        out.append(LtrDesign(
            plant=plant,
            controller=K,
            discrete=discrete,
            discretisation="tustin-prewarp" if prewarp else "tustin",
            prewarp_frequency=prewarp_hz,
            sample_rate=sample_rate,
            bandwidth=bandwidth,
            mu=mu,
            recovery=float(q[i]),
            recovery_automatic=recovery is None,
            recovery_error_limit=recovery_error,
            recovery_error=float(err[i]),
            kalman_gain=H[i],
            regulator_gain=Gc[i],
            unstable_poles=unstable[i],
            target_crossover=float(f_target[i]),
            crossover_estimate=(2 * math.pi * bandwidth + 2 * p_sum) / (2 * math.pi),
            crossover=one["crossover"],
            gain_margin_upper=one["gain_margin_upper"],
            gain_margin_lower=one["gain_margin_lower"],
            phase_margin=one["phase_margin"],
            peak_sensitivity=peak,
            peak_sensitivity_frequency=one["peak_sensitivity_frequency"],
            sensitivity_zone=iso_zone(peak, zone_limits),
            sensitivity_zone_limits=zone_limits,
            peak_complementary_sensitivity=one["peak_complementary_sensitivity"],
            closed_loop_poles=cl_poles[i],
            closed_loop_stable=bool(stable[i]),
            delay_margin=one["delay_margin"],
            gain_margin_upper_frequency=one["upper_frequency"],
            gain_margin_lower_frequency=one["lower_frequency"],
            separation_poles=sep[i],
            separation_error=float(sep_error[i]),
            eigenvector_condition=float(condition[i]),
            controller_zeros=zeros_k,
            controller_poles=poles_k,
            controller_gain=gain_k,
            controller_num=num,
            controller_den=den,
            nonminimum_phase=nonminimum,
            frequency=frequency,
            loop=g_resp[i] * k_resp[i],
            target_loop=target[i],
            controller_response=k_resp[i],
            warnings=tuple(warnings),
        ))
    return out


def analyse(design: Design, results: Any) -> Any:
    """Analysis ``controller``: the LQG/LTR design at the spec's bandwidth (the batch entry point on one).

    With ``controller.type`` pid, tf or ss: the given controller instead
    (:class:`ambdesign.control.given.GivenDesign`, the same fields the gates read).
    """
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[Any]:
    """Batch entry point ``controller``: the LQG/LTR designs of a batch, distinct plants as stacks.

    The design is a function of the nominal plant, the controller settings and the
    frequency grid alone (the arguments of :func:`ltr_design`), so the variants of
    a study that share them bit for bit share one design: an identified plant (the
    fan's eq. 10) does not change with the rotor's mass or the magnets' tolerances.
    The distinct plants (a physics plant changes with the mass, k_i and the gap) are
    designed together by :func:`ltr_designs`, one stack per setting, grid and plant
    order; each design equals its design alone.
    """
    from ambdesign.control.sharing import BatchKeys

    keys = BatchKeys()
    out: list[Any] = [None] * len(designs)
    members: dict[Any, list[int]] = {}  # exact inputs -> the variants reading them
    inputs: dict[Any, tuple[StateSpace, Any, FloatArray]] = {}
    for i, (design, res) in enumerate(zip(designs, results, strict=True)):
        c = design.controller
        if c.type != "ltr":  # a given controller: nothing to design
            from ambdesign.control import given

            out[i] = given.analyse(design, res)
            continue
        x = (nominal_plant(design, res), c, keys.frequencies(design))
        key = keys.key(x)  # bit-identical plant (matrices, sample time), settings, grid
        if key not in members:
            members[key], inputs[key] = [], x
        members[key].append(i)
    stacks: dict[Any, list[Any]] = {}
    for key, (plant, c, grid) in inputs.items():
        stacks.setdefault((keys.key(c), keys.key(grid), plant.order), []).append(key)
    for group in stacks.values():
        _, c, grid = inputs[group[0]]
        made = ltr_designs(
            [inputs[key][0] for key in group],
            bandwidth=c.bandwidth,
            sample_rate=c.sample_rate,
            frequency=grid,
            recovery=c.recovery,
            recovery_error=c.recovery_error,
            prewarp=c.prewarp,
            zone_limits=c.sensitivity_zones,
        )
        for key, one in zip(group, made, strict=True):
            for i in members[key]:
                out[i] = one
    return out
