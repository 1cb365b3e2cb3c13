"""The axial force and stiffness budget of the rotor at the nominal gap.

Every axial force on the rotor (positive **up**, model frame) and every
axial stiffness (``dF_z/dz``, positive **destabilising**, the sign of the
paper's "axial instability") is listed with its direction. The active
bearing closes the budget: its pull ``F(i, z)`` (paper eq. 6, downward) must
equal the pull the rest requires,

    F_req(z) = sum_j F_j + k_p (z - z0) - m g,

the passive forces moving with the rotor by their stiffnesses
(``k_p = sum_j k_p,j``) and z the actuator gap (gap up = rotor up). All
equilibria are solved on the nonlinear force law, not on its linearisation:

- steady current at z0: ``F(i, z0) = F_req(z0)``, closed form
  (:func:`ambdesign.axial.actuator.current_for_force`);
- zero-current gap: ``F(0, z) = F_req(z)``;
- the gaps at which the steady current is +-i_target (the paper measures
  "less than 0.1 A" and says a slightly different nominal gap reduces it).

The actuator pulls one way only (``F >= 0``): the budget holds only when
``F_req(z0) > 0``.

References
----------
Yeh et al. (2015), sec. 3 (Table 1: axial forces 49.44 N up, 21.2 N down;
axial instabilities 26,300 and 74,400 N/m), sec. 4.1 (F_b, eq. 7-8), sec. 5
(steady current < 0.1 A).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ambdesign.axial.actuator import (
    ActuatorLinearisation,
    current_for_force,
    current_for_force_law,
    force,
    law_constants,
    law_constants_batch,
    linearise,
)
from ambdesign.constants import GRAVITY
from ambdesign.magnets.bearings import BearingTotals
from ambdesign.model import ActiveBearing, Design

FloatArray = NDArray[np.float64]
Direction = Literal["up", "down", "none"]

#: the steady coil current the paper measured after lift-off, "less than 0.1 A" (sec. 5) [A].
PAPER_STEADY_CURRENT = 0.1

_NEWTON_STEPS = 60
_HALVINGS = 200


@dataclass(frozen=True)
class AxialForce:
    """One axial force on the rotor at the nominal gap.

    Attributes
    ----------
    name : str
    force : float
        [N], positive up.
    direction : {"up", "down", "none"}
    source : str
        Where it comes from (``stated``, ``geometry``, ``m g``, ``eq. 6`` ...).
    """

    name: str
    force: float
    direction: Direction
    source: str


@dataclass(frozen=True)
class AxialStiffness:
    """One axial stiffness at the nominal gap.

    Attributes
    ----------
    name : str
    stiffness : float
        dF_z/dz [N/m], positive destabilising.
    source : str
    """

    name: str
    stiffness: float
    source: str


@dataclass(frozen=True)
class AxialBudget:
    """The axial budget and the equilibria it implies.

    Attributes
    ----------
    gap : float
        Nominal gap z0 [m].
    forces : tuple of AxialForce
        Each passive bearing, the weight and the magnet's bias pull (i = 0).
    stiffnesses : tuple of AxialStiffness
        Each passive bearing's instability and the actuator's negative stiffness.
    required_pull : float
        F_req(z0): the downward pull the actuator must exert [N] (passive
        forces minus weight); positive when a one-way (pulling) actuator can hold the rotor.
    pulls_one_way : bool
        ``required_pull > 0``.
    net_force_zero_current : float
        Sum of every force at i = 0 [N, up +]: the coil must add its
        opposite (a downward pull when positive).
    passive_stiffness : float
        k_p [N/m].
    total_stiffness : float
        k_s + k_p [N/m], the open-loop instability of eq. 8.
    linearisation : ActuatorLinearisation
        The actuator at z0.
    steady_current : float
        Coil current holding the rotor at z0, nonlinear law [A] (NaN when
        the actuator would have to push).
    steady_current_linear : float
        The same from eq. 7, net_force_zero_current / k_i [A] (for comparison).
    coil_resistance : float
        R [ohm].
    coil_power : float
        I^2 R at the steady current [W].
    current_limit : float
        Amplifier limit [A].
    current_headroom : float
        current_limit - |steady_current| [A], left for control.
    headroom_fraction : float
        current_headroom / current_limit.
    zero_current_gap : float
        Gap where the static forces balance with no current [m] (NaN: none
        with a positive gap + eta l / mu_r).
    zero_current_shift : float
        zero_current_gap - z0 [m] (negative: the rotor sits lower).
    target_current : float
        The steady current aimed at [A] (the paper's measured 0.1 A).
    target_gap_range : tuple of float
        Nominal gaps at which |steady current| <= target_current when the
        rotor's set-point moves and the passive forces follow it [m].
    target_gap_shift : float
        Smallest change of the nominal gap that reaches the target [m]
        (0 when already met).
    target_gap_range_fixed_passive : tuple of float
        The same when the actuator stator is shimmed instead, the rotor (and
        so the passive forces) staying put [m].
    """

    gap: float
    forces: tuple[AxialForce, ...]
    stiffnesses: tuple[AxialStiffness, ...]
    required_pull: float
    pulls_one_way: bool
    net_force_zero_current: float
    passive_stiffness: float
    total_stiffness: float
    linearisation: ActuatorLinearisation
    steady_current: float
    steady_current_linear: float
    coil_resistance: float
    coil_power: float
    current_limit: float
    current_headroom: float
    headroom_fraction: float
    zero_current_gap: float
    zero_current_shift: float
    target_current: float
    target_gap_range: tuple[float, float]
    target_gap_shift: float
    target_gap_range_fixed_passive: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return asdict(self)


def _direction(f: float) -> Direction:
    return "up" if f > 0 else "down" if f < 0 else "none"


def equilibrium_gap(
    active: ActiveBearing,
    current: ArrayLike,
    *,
    required_pull: float,
    passive_stiffness: float,
    nominal_gap: float | None = None,
) -> FloatArray:
    """Gap at which a constant coil current holds the rotor (nonlinear).

    Solves ``F(i, z) = F_req(z0) + k_p (z - z0)`` for z. With u = z + a
    (a = eta l / mu_r) the residual ``h(u) = F_req + k_p (u - u0) - C / u^2``
    is increasing and concave for u > 0 (k_p >= 0), so its root is unique
    and Newton's method started left of it (h < 0, found by halving u)
    converges monotonically; batched over currents (:func:`equilibrium_u`).
    (With k_p < 0, h stays concave and the root at the smaller gap is found.)

    Parameters
    ----------
    active : ActiveBearing
    current : array_like, shape (n,)
        Constant coil currents [A].
    required_pull : float
        F_req at the nominal gap [N] (passive forces minus weight).
    passive_stiffness : float
        k_p [N/m], >= 0 (destabilising).
    nominal_gap : float, optional
        z0 [m]; the bearing's when omitted.

    Returns
    -------
    ndarray, shape (n,)
        Gaps [m]; NaN where no root with z > -a exists.
    """
    z0 = active.nominal_gap if nominal_gap is None else nominal_gap
    c, a, mmf0, kN = law_constants(active, None, None)
    i = np.atleast_1d(np.asarray(current, dtype=float))
    C = c * (kN * i + mmf0) ** 2
    u = equilibrium_u(
        C, np.asarray(required_pull, dtype=float), np.asarray(float(passive_stiffness)), np.asarray(z0 + a)
    )
    return np.where(np.isfinite(u), u - a, np.nan)


def equilibrium_u(
    C: FloatArray, required_pull: FloatArray, passive_stiffness: FloatArray, u0: FloatArray
) -> FloatArray:
    """Root u = z + a of ``h(u) = F_req + k_p (u - u0) - C / u^2``, element by element.

    The method of :func:`equilibrium_gap`: halve u from u0 until h(u) <= 0,
    then Newton. Each element stops on its own (its step below 1e-14 u), so
    an element's root does not depend on what else is solved with it: one
    design or a chunk of variants give the same numbers.

    Parameters
    ----------
    C : ndarray
        c (kN i + mmf0)^2 [N m^2], broadcast against the others.
    required_pull, passive_stiffness, u0 : ndarray
        F_req [N], k_p [N/m], z0 + a [m]; broadcast against ``C`` (one per variant).

    Returns
    -------
    ndarray, shape broadcast(C, ...)
        u [m]; NaN where no root with u > 0 was found.
    """
    shape = np.broadcast_shapes(C.shape, required_pull.shape, passive_stiffness.shape, u0.shape)
    C, F, kp, u0 = (np.broadcast_to(x, shape) for x in (C, required_pull, passive_stiffness, u0))

    def h(u: FloatArray) -> FloatArray:
        return np.asarray(F + kp * (u - u0) - C / u**2)

    u = np.array(u0, dtype=float)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for _ in range(_HALVINGS):
            pos = h(u) > 0
            if not pos.any():
                break
            u = np.where(pos, 0.5 * u, u)
        done = np.zeros(shape, dtype=bool)
        for _ in range(_NEWTON_STEPS):
            step = h(u) / (kp + 2.0 * C / u**3)
            u = np.where(done, u, u - step)
            done |= ~np.isfinite(step) | (np.abs(step) <= 1e-14 * np.abs(u))
            if done.all():
                break
        # without a root (k_p <= 0 and nothing to pull against) Newton runs away: NaN
        ok = np.isfinite(u) & (np.abs(h(u)) <= 1e-9 * (np.abs(F) + np.abs(kp) * u0 + C / u**2))
    return np.where(ok & (u > 0), u, np.nan)


def axial_budget(
    design: Design,
    *,
    bearings: BearingTotals,
    linearisation: ActuatorLinearisation | None = None,
    target_current: float = PAPER_STEADY_CURRENT,
) -> AxialBudget:
    """The axial budget of a design at its nominal gap.

    Parameters
    ----------
    design : Design
    bearings : BearingTotals
        The passive bearings' forces and instabilities (analysis "bearings").
    linearisation : ActuatorLinearisation, optional
        The actuator at z0 (analysis "actuator"); computed when omitted.
    target_current : float
        Steady current to reach by moving the gap [A].

    Returns
    -------
    AxialBudget
    """
    return axial_budget_batch(
        [design], bearings=[bearings], linearisations=[linearisation], target_current=target_current
    )[0]


def axial_budget_batch(
    designs: Sequence[Design],
    *,
    bearings: Sequence[BearingTotals],
    linearisations: Sequence[ActuatorLinearisation | None],
    target_current: float = PAPER_STEADY_CURRENT,
) -> list[AxialBudget]:
    """:func:`axial_budget` of many designs, the equilibria solved over a leading axis of variants.

    Parameters
    ----------
    designs, bearings, linearisations : sequences of length n
        As for :func:`axial_budget`, one per variant.
    target_current : float
        Steady current to reach by moving the gap [A].

    Returns
    -------
    list of AxialBudget, length n
    """
    actives = [d.active_bearing for d in designs]
    lins = [linearise(ab) if lin is None else lin for ab, lin in zip(actives, linearisations, strict=True)]
    weights = [-d.rotor.mass * GRAVITY for d in designs]
    kp = np.array([b.axial_instability for b in bearings], dtype=float)
    required = np.array([b.axial_force + w for b, w in zip(bearings, weights, strict=True)], dtype=float)
    z0 = np.array([ab.nominal_gap for ab in actives], dtype=float)
    law = law_constants_batch(actives)
    c, a, mmf0, kN = law
    one_way = required > 0
    steady = np.where(one_way, current_for_force_law(law, required, z0), np.nan)
    # the zero-current gap and the gaps of -+target current, one (n, 3) solve
    i = np.array([0.0, -target_current, target_current])
    C = c[:, None] * (kN[:, None] * i + mmf0[:, None]) ** 2
    u = equilibrium_u(C, required[:, None], kp[:, None], (z0 + a)[:, None])
    gaps = np.where(np.isfinite(u), u - a[:, None], np.nan)
    fixed = _fixed_passive_gaps(law, required, target_current)
    out = []
    for k, (ab, b, lin, weight) in enumerate(zip(actives, bearings, lins, weights, strict=True)):
        out.append(
            _budget(
                ab,
                b,
                lin,
                weight=weight,
                required=float(required[k]),
                steady=float(steady[k]),
                zc=float(gaps[k, 0]),
                target_gaps=(float(gaps[k, 1]), float(gaps[k, 2])),
                fixed_gaps=(float(fixed[k, 0]), float(fixed[k, 1])),
                target_current=target_current,
            )
        )
    return out


def _budget(
    ab: ActiveBearing,
    bearings: BearingTotals,
    lin: ActuatorLinearisation,
    *,
    weight: float,
    required: float,
    steady: float,
    zc: float,
    target_gaps: tuple[float, float],
    fixed_gaps: tuple[float, float],
    target_current: float,
) -> AxialBudget:
    """One variant's budget from its solved equilibria."""
    z0 = ab.nominal_gap
    forces = [
        AxialForce(f"passive {p.name}", p.axial_force, _direction(p.axial_force), p.source)
        for p in bearings.passive
    ]
    forces.append(AxialForce("weight", weight, _direction(weight), "m g"))
    forces.append(AxialForce("actuator magnet bias (i = 0)", -lin.bias_force, "down", "eq. 6, F_b"))
    stiffnesses = [
        AxialStiffness(f"passive {p.name}", p.axial_instability, p.source) for p in bearings.passive
    ]
    stiffnesses.append(AxialStiffness("actuator negative stiffness", lin.negative_stiffness, "eq. 7, k_s"))
    kp = bearings.axial_instability
    net0 = required - lin.bias_force
    headroom = ab.current_limit - abs(steady)
    lo, hi = target_gaps
    if steady > target_current:
        shift = hi - z0
    elif steady < -target_current:
        shift = lo - z0
    else:
        shift = 0.0 if np.isfinite(steady) else float("nan")
    return AxialBudget(
        gap=z0,
        forces=tuple(forces),
        stiffnesses=tuple(stiffnesses),
        required_pull=required,
        pulls_one_way=required > 0,
        net_force_zero_current=net0,
        passive_stiffness=kp,
        total_stiffness=kp + lin.negative_stiffness,
        linearisation=lin,
        steady_current=steady,
        steady_current_linear=net0 / lin.current_gain,
        coil_resistance=ab.coil_resistance,
        coil_power=steady**2 * ab.coil_resistance,
        current_limit=ab.current_limit,
        current_headroom=headroom,
        headroom_fraction=headroom / ab.current_limit,
        zero_current_gap=zc,
        zero_current_shift=zc - z0,
        target_current=target_current,
        target_gap_range=(lo, hi),
        target_gap_shift=shift,
        target_gap_range_fixed_passive=fixed_gaps,
    )


def fixed_passive_gap_range(
    active: ActiveBearing, required_pull: float, target_current: float
) -> tuple[float, float]:
    """Gaps giving steady currents -+target when only the actuator stator moves.

    The rotor stays at its nominal pose, so the required pull is constant
    and ``F(i, z) = F_req`` inverts in closed form: z = sqrt(C_i / F_req) - a.

    Returns
    -------
    (float, float)
        Gaps [m] for -target and +target (NaN when F_req <= 0).
    """
    gaps = _fixed_passive_gaps(law_constants(active, None, None), np.array([required_pull]), target_current)
    return (float(gaps[0, 0]), float(gaps[0, 1]))


def _fixed_passive_gaps(law: Any, required_pull: FloatArray, target_current: float) -> FloatArray:
    """:func:`fixed_passive_gap_range` over variants: law constants and pulls shape (n,) -> (n, 2)."""
    c, a, mmf0, kN = (np.asarray(x, dtype=float).reshape(-1, 1) for x in law)
    i = np.array([-target_current, target_current])
    F = required_pull.reshape(-1, 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        gaps = np.abs(kN * i + mmf0) * np.sqrt(c / F) - a
    return np.where(F > 0, gaps, np.nan)


def steady_current_at(budget: AxialBudget, active: ActiveBearing, gap: ArrayLike) -> FloatArray:
    """Steady current when the nominal gap (set-point) is moved to ``gap`` [A].

    The passive forces follow the rotor: F_req(z) = F_req(z0) + k_p (z - z0).
    """
    z = np.asarray(gap, dtype=float)
    pull = budget.required_pull + budget.passive_stiffness * (z - budget.gap)
    return current_for_force(active, pull, z)


def residual_force(
    budget: AxialBudget, active: ActiveBearing, current: ArrayLike, gap: ArrayLike
) -> FloatArray:
    """Net upward force on the rotor at a current and gap [N] (zero at equilibria)."""
    z = np.asarray(gap, dtype=float)
    pull = budget.required_pull + budget.passive_stiffness * (z - budget.gap)
    return np.asarray(pull - force(active, current, z))


def analyse(design: Design, results: Any) -> AxialBudget:
    """Analysis entry point "budget" (the batch of one)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[AxialBudget]:
    """Batch entry point of "budget" (:data:`ambdesign.analyses.BATCHED`)."""
    return axial_budget_batch(
        designs,
        bearings=[r["bearings"] for r in results],
        linearisations=[r["actuator"] for r in results],
    )


def budget_force_curves(design: Design, budget: AxialBudget) -> Any:
    """The force law on the grid that shows the budget (the paper's Figure 7 with the fan's numbers).

    Currents -0.5, 0, the steady current (when one exists: none holds a rotor
    the actuator would have to push), 0.5 and 1 A; gaps from a quarter of the
    nominal gap to the touchdown gap (at least 1.5 z0), 200 points.

    Returns
    -------
    ambdesign.axial.actuator.ForceCurves
    """
    import numpy as np

    from ambdesign.axial.actuator import force_curves

    z0 = design.active_bearing.nominal_gap
    top = design.liftoff.touchdown_gap if design.liftoff is not None else 2.5 * z0
    steady = [budget.steady_current] if np.isfinite(budget.steady_current) else []
    currents = np.unique(np.round([-0.5, 0.0, *steady, 0.5, 1.0], 3))
    gaps = np.linspace(0.25 * z0, max(top, 1.5 * z0), 200)
    return force_curves(design.active_bearing, currents, gaps)
