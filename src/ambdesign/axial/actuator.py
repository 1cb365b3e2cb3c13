"""The active axial bearing: force law, its linearisation, and the force fit.

The bearing is an annular electromagnet (inner circular pole A1, outer
annular pole A2, N turns) under a thrust disk that carries a permanent
magnet (remanence Br, thickness l, relative permeability mu_r). Ignoring
iron reluctance, leakage and fringing, the downward pull on the rotor is the
paper's eq. 6; the leakage factor eta replaces l by eta l (the magnet's
equivalent thickness, paper sec. 4), and the optional coil factor kappa
replaces N i by kappa N i::

    F(i, z) = A2 (mu0 kappa N i + Br a)^2 / (2 mu0 (z + a)^2 (1 + A2/A1)),
    a = eta l / mu_r

with z the air gap [m] and i the coil current [A]. ``F >= 0`` always: the
bearing pulls the rotor **down** only, whatever the sign of the current.

Sign conventions: the gap grows when the rotor moves up (the electromagnet
sits below the thrust disk, model frame z up); a positive current adds to
the magnet's flux and increases the pull. The axial force on the rotor is
``-F``, so its stiffness is ``dF_z/dz = -dF/dz = +k_s`` (destabilising,
the same sign convention as the passive bearings' axial instability).

Linearised at i = 0, z = z0 (paper eq. 7)::

    F ~ F_b + k_i di - k_s dz
    F_b = A2 (Br a)^2 / (2 mu0 (z0 + a)^2 (1 + A2/A1))
    k_i = A2 kappa N Br a / ((z0 + a)^2 (1 + A2/A1))       = 2 mu0 kappa N F_b / (Br a)
    k_s = A2 (Br a)^2 / (mu0 (1 + A2/A1) (z0 + a)^3)        = 2 F_b / (z0 + a)

(the extracted eq. 7 prints ``k_i di + k_s dz F_b`` with its signs lost).

References
----------
Yeh, T.-J. et al. (2015), "Design, analysis and control of a semi-active
magnetic bearing system for rotating machine applications", ICINCO 2015,
eq. 6-7 and Table 2.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ambdesign.constants import MU_0
from ambdesign.errors import DataError
from ambdesign.model import ActiveBearing, Design

FloatArray = NDArray[np.float64]

#: significance level of the F-test that decides whether the force data ask
#: for the coil factor kappa on top of the leakage factor eta.
CORRECTION_SIGNIFICANCE = 0.01

#: largest relative error the leakage factor alone may leave before the fit tries
#: the coil factor: the paper's "maximum error less than 3 %" (sec. 4).
FIT_TOLERANCE = 0.03

Correction = Literal["auto", "none", "current_factor"]


@dataclass(frozen=True)
class ActuatorLinearisation:
    """The actuator linearised at i = 0 and a gap z0 (paper eq. 7).

    Attributes
    ----------
    current_gain : float
        k_i = dF/di [N/A] (downward pull per ampere).
    negative_stiffness : float
        k_s = -dF/dz [N/m], positive: the pull grows as the gap closes.
    bias_force : float
        F_b, the magnet's pull at zero current [N] (downward).
    gap : float
        Gap z0 of the linearisation [m].
    leakage_factor : float
        eta used.
    current_factor : float
        kappa used.
    """

    current_gain: float
    negative_stiffness: float
    bias_force: float
    gap: float
    leakage_factor: float
    current_factor: float = 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return asdict(self)


@dataclass(frozen=True)
class ForceCurves:
    """The force law on a grid, for a Figure 7 style plot.

    Attributes
    ----------
    current : ndarray, shape (n_i,)
        Coil currents [A].
    gap : ndarray, shape (n_z,)
        Air gaps [m].
    force : ndarray, shape (n_i, n_z)
        Downward pull [N].
    leakage_factor, current_factor : float
        eta and kappa used.
    """

    current: FloatArray
    gap: FloatArray
    force: FloatArray
    leakage_factor: float
    current_factor: float = 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "current": self.current.tolist(),
            "gap": self.gap.tolist(),
            "force": self.force.tolist(),
            "leakage_factor": self.leakage_factor,
            "current_factor": self.current_factor,
        }


@dataclass(frozen=True)
class ForceData:
    """Measured (or finite-element) pull against gap for several currents.

    Attributes
    ----------
    current : ndarray, shape (n,)
        Coil current of each point [A].
    gap : ndarray, shape (n,)
        Air gap [m].
    force : ndarray, shape (n,)
        Downward pull [N].
    source : str
        Where the data came from (file name), for reports.
    """

    current: FloatArray
    gap: FloatArray
    force: FloatArray
    source: str = ""

    def __post_init__(self) -> None:
        arrays = [np.asarray(getattr(self, k), dtype=float).ravel() for k in ("current", "gap", "force")]
        n = arrays[0].size
        if any(a.size != n for a in arrays):
            raise DataError(
                "expected current, gap and force arrays of one length, instead received "
                f"{[a.size for a in arrays]}"
            )
        for name, a in zip(("current", "gap", "force"), arrays, strict=True):
            if not np.all(np.isfinite(a)):
                raise DataError(f"expected finite {name} values, instead received {a[~np.isfinite(a)][:3]!r}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def size(self) -> int:
        """Number of points."""
        return int(self.force.size)


@dataclass(frozen=True)
class ForceFit:
    """Result of fitting the force law to force-against-gap data.

    Attributes
    ----------
    leakage_factor : float
        Fitted eta.
    leakage_factor_std : float
        Its standard error (from the Jacobian at the optimum).
    current_factor : float
        Fitted kappa (1.0 when the correction was not kept).
    current_factor_std : float or None
        Its standard error (None when not fitted).
    correction : {"none", "current_factor"}
        The correction kept on top of eta.
    max_error : float
        Largest relative error |F_fit - F| / F over the points.
    max_error_current, max_error_gap : float
        Where the largest error is [A], [m].
    rms_error : float
        RMS relative error.
    max_error_leakage_only : float
        Largest relative error of the eta-only fit (equals ``max_error`` when
        no correction is kept).
    max_error_design : float
        Largest relative error of the design's own eta and kappa (before the fit).
    f_statistic, p_value : float or None
        F-test of the coil factor against eta alone (None when not tested).
    points : int
        Number of data points.
    source : str
        Data source.
    """

    leakage_factor: float
    leakage_factor_std: float
    current_factor: float
    current_factor_std: float | None
    correction: Literal["none", "current_factor"]
    max_error: float
    max_error_current: float
    max_error_gap: float
    rms_error: float
    max_error_leakage_only: float
    max_error_design: float
    f_statistic: float | None
    p_value: float | None
    points: int
    source: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI; errors relative)."""
        return asdict(self)


def law_constants(
    active: ActiveBearing, leakage_factor: float | None = None, current_factor: float | None = None
) -> tuple[float, float, float, float]:
    """The force law's constants: F = c (kN i + mmf0)^2 / (z + a)^2.

    Returns
    -------
    c : float
        A2 / (2 mu0 (1 + A2/A1)) [m^2 / (H/m)].
    a : float
        Equivalent magnet gap eta l / mu_r [m].
    mmf0 : float
        Magnet term Br a [T m].
    kN : float
        Coil term mu0 kappa N [T m / A].
    """
    eta = active.leakage_factor if leakage_factor is None else leakage_factor
    kappa = active.current_factor if current_factor is None else current_factor
    a = eta * active.magnet_thickness / active.magnet_mu_r
    c = active.pole_area_outer / (2.0 * MU_0 * (1.0 + active.pole_area_outer / active.pole_area_inner))
    return c, a, active.remanence * a, MU_0 * kappa * active.turns


def force(
    active: ActiveBearing,
    current: ArrayLike,
    gap: ArrayLike,
    *,
    leakage_factor: float | None = None,
    current_factor: float | None = None,
) -> FloatArray:
    """Downward pull of the active bearing (paper eq. 6 with l -> eta l).

    Parameters
    ----------
    active : ActiveBearing
    current : array_like
        Coil current i [A]; broadcast against ``gap``.
    gap : array_like
        Air gap z [m]; valid for z > -eta l / mu_r (negative gaps are only
        mathematical).
    leakage_factor, current_factor : float, optional
        Override eta and kappa of ``active`` (used by the fit).

    Returns
    -------
    ndarray, shape broadcast(current, gap)
        Pull on the rotor, downward, >= 0 [N] (0-d for scalar inputs).

    References
    ----------
    Yeh et al. (2015), eq. 6 and sec. 4 (leakage factor).
    """
    c, a, mmf0, kN = law_constants(active, leakage_factor, current_factor)
    i = np.asarray(current, dtype=float)
    z = np.asarray(gap, dtype=float)
    return np.asarray(c * (kN * i + mmf0) ** 2 / (z + a) ** 2)


def current_for_force(active: ActiveBearing, pull: ArrayLike, gap: ArrayLike) -> FloatArray:
    """Coil current that gives a downward pull at a gap (eq. 6 inverted).

    Of the two roots of the quadratic, the one on the branch through i = 0
    (coil flux adding to the magnet's, ``kappa N i mu0 + Br a >= 0``) is
    returned: the one a controller reaches from zero current.

    Parameters
    ----------
    active : ActiveBearing
    pull : array_like
        Required downward pull [N]; negative pulls (a push) are impossible
        and give NaN.
    gap : array_like
        Air gap [m], broadcast against ``pull``.

    Returns
    -------
    ndarray
        Current [A].
    """
    return current_for_force_law(law_constants(active, None, None), pull, gap)


def current_for_force_law(constants: Any, pull: ArrayLike, gap: ArrayLike) -> FloatArray:
    """:func:`current_for_force` from the law's constants (:func:`law_constants`).

    Parameters
    ----------
    constants : (c, a, mmf0, kN)
        Floats, or arrays broadcast against ``pull`` and ``gap`` (one per variant).
    pull, gap : array_like
        As for :func:`current_for_force`.
    """
    c, a, mmf0, kN = constants
    f = np.asarray(pull, dtype=float)
    z = np.asarray(gap, dtype=float)
    with np.errstate(invalid="ignore"):
        root = np.sqrt(np.where(f >= 0, f, np.nan) / c)
    return np.asarray((root * (z + a) - mmf0) / kN)


def linearise(active: ActiveBearing, *, gap: float | None = None) -> ActuatorLinearisation:
    """Linearise the force law at i = 0 and a gap (paper eq. 7).

    Parameters
    ----------
    active : ActiveBearing
    gap : float, optional
        Gap z0 [m]; the bearing's nominal gap when omitted.

    Returns
    -------
    ActuatorLinearisation
        k_i [N/A], k_s [N/m] (positive, destabilising), F_b [N].

    References
    ----------
    Yeh et al. (2015), eq. 7 (k_i, k_s, F_b below it).
    """
    return linearise_batch([active], gaps=None if gap is None else [float(gap)])[0]


def linearise_batch(
    actives: Sequence[ActiveBearing], *, gaps: Sequence[float] | None = None
) -> list[ActuatorLinearisation]:
    """:func:`linearise` of many actuators at once (eq. 7 over a leading axis of variants).

    Parameters
    ----------
    actives : sequence of ActiveBearing, length n
    gaps : sequence of float, length n, optional
        Gaps z0 [m]; each bearing's nominal gap when omitted.

    Returns
    -------
    list of ActuatorLinearisation, length n
    """
    c, a, mmf0, kN = law_constants_batch(actives)
    z0 = np.array([ab.nominal_gap for ab in actives] if gaps is None else gaps, dtype=float)
    u = z0 + a
    bias = c * mmf0**2 / u**2
    gain = 2.0 * c * kN * mmf0 / u**2
    stiffness = 2.0 * bias / u
    return [
        ActuatorLinearisation(
            current_gain=float(gain[k]),
            negative_stiffness=float(stiffness[k]),
            bias_force=float(bias[k]),
            gap=float(z0[k]),
            leakage_factor=ab.leakage_factor,
            current_factor=ab.current_factor,
        )
        for k, ab in enumerate(actives)
    ]


def law_constants_batch(
    actives: Sequence[ActiveBearing],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """:func:`law_constants` of many actuators as arrays, shape (n,) each (c, a, mmf0, kN)."""
    rows = np.array([law_constants(ab) for ab in actives], dtype=float).reshape(-1, 4)
    return rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3]


def force_curves(
    active: ActiveBearing,
    currents: ArrayLike,
    gaps: ArrayLike,
    *,
    leakage_factor: float | None = None,
    current_factor: float | None = None,
) -> ForceCurves:
    """The force law on a (current, gap) grid (the paper's Figure 7).

    Parameters
    ----------
    active : ActiveBearing
    currents : array_like, shape (n_i,)
        Currents [A].
    gaps : array_like, shape (n_z,)
        Gaps [m].
    leakage_factor, current_factor : float, optional
        Override eta and kappa.

    Returns
    -------
    ForceCurves
    """
    i = np.atleast_1d(np.asarray(currents, dtype=float))
    z = np.atleast_1d(np.asarray(gaps, dtype=float))
    f = force(active, i[:, None], z[None, :], leakage_factor=leakage_factor, current_factor=current_factor)
    return ForceCurves(
        current=i,
        gap=z,
        force=f,
        leakage_factor=active.leakage_factor if leakage_factor is None else leakage_factor,
        current_factor=active.current_factor if current_factor is None else current_factor,
    )


def fit_force(
    active: ActiveBearing,
    data: ForceData,
    *,
    correction: Correction = "auto",
    tolerance: float = FIT_TOLERANCE,
) -> ForceFit:
    """Fit the leakage factor (and, when the data ask for it, the coil factor) to force data.

    The relative residuals ``F_model / F - 1`` are minimised (the paper
    judges its eta by the largest relative error, "less than 3 %").

    ``correction``:

    - ``"none"``: eta only;
    - ``"current_factor"``: eta and the coil factor kappa (N i -> kappa N i);
    - ``"auto"``: both fits; kappa is kept only when the data ask for it:
      eta alone misses ``tolerance`` (the paper's 3 %) somewhere **and** an
      F-test of the nested models rejects "kappa = 1" at the 1 % level
      (:data:`CORRECTION_SIGNIFICANCE`). Significance alone is not enough:
      with 1 % noise a real but tiny kappa (0.99) passes it by chance in a
      few percent of data sets while changing no error that matters. Eta sets the magnet's MMF and
      reluctance, so it is fixed mainly by the zero-current curve; kappa
      scales only how the pull changes with current, the next thing eq. 6's
      neglect of coil flux leakage gets wrong. It is tried only when the data
      hold at least two currents.

    Parameters
    ----------
    active : ActiveBearing
        Geometry and magnet (its eta and kappa are the starting point).
    data : ForceData
        At least 3 points (4 with the coil factor), positive pulls and gaps.
    correction : {"auto", "none", "current_factor"}
    tolerance : float
        Largest relative error accepted from eta alone before the coil factor is tried.

    Returns
    -------
    ForceFit

    Raises
    ------
    DataError
        Too few points, non-positive forces or gaps.

    References
    ----------
    Yeh et al. (2015), sec. 4 and Figure 7 (eta = 0.946 against FEM).
    Seber and Wild, *Nonlinear Regression* (1989), sec. 5.3 (F-test of nested models).
    """
    from scipy import stats
    from scipy.optimize import least_squares

    if data.size < 3:
        raise DataError(f"expected at least 3 force points to fit, instead received {data.size}")
    if np.any(data.force <= 0):
        raise DataError(
            "expected positive (downward) pulls, the actuator cannot push; instead received "
            f"{data.force[data.force <= 0][:3].tolist()!r} N"
        )
    if np.any(data.gap <= 0):
        bad = data.gap[data.gap <= 0][:3].tolist()
        raise DataError(f"expected positive gaps, instead received {bad!r} m")
    n = data.size

    def rel(eta: float, kappa: float) -> FloatArray:
        model = force(active, data.current, data.gap, leakage_factor=eta, current_factor=kappa)
        return np.asarray(model / data.force - 1.0)

    def solve(with_kappa: bool) -> tuple[FloatArray, FloatArray, FloatArray]:
        if with_kappa:
            x0 = np.array([active.leakage_factor, active.current_factor])
            sol = least_squares(lambda x: rel(x[0], x[1]), x0, bounds=([1e-3, 1e-3], [10.0, 10.0]))
        else:
            x0 = np.array([active.leakage_factor])
            sol = least_squares(lambda x: rel(x[0], active.current_factor), x0, bounds=([1e-3], [10.0]))
        J = sol.jac
        dof = max(n - J.shape[1], 1)
        s2 = float(sol.fun @ sol.fun) / dof
        cov = np.linalg.pinv(J.T @ J) * s2
        return sol.x, np.sqrt(np.diag(cov)), sol.fun

    x1, sd1, r1 = solve(False)
    tried = correction == "current_factor" or (
        correction == "auto" and np.unique(data.current).size >= 2 and n >= 4
    )
    f_stat: float | None = None
    p_value: float | None = None
    keep = False
    if tried:
        if n < 4:
            raise DataError(f"expected at least 4 points to fit eta and kappa, instead received {n}")
        x2, sd2, r2 = solve(True)
        rss1, rss2 = float(r1 @ r1), float(r2 @ r2)
        if rss2 > 0:
            f_stat = (rss1 - rss2) / (rss2 / (n - 2))
            p_value = float(stats.f.sf(f_stat, 1, n - 2))
        else:
            f_stat, p_value = math.inf, 0.0
        misses = float(np.max(np.abs(r1))) > tolerance
        keep = correction == "current_factor" or (misses and p_value < CORRECTION_SIGNIFICANCE)
    if keep:
        eta, kappa = float(x2[0]), float(x2[1])
        eta_sd, kappa_sd = float(sd2[0]), float(sd2[1])
        r = r2
    else:
        eta, kappa = float(x1[0]), active.current_factor
        eta_sd, kappa_sd = float(sd1[0]), None
        r = r1
    err = np.abs(r)
    worst = int(np.argmax(err))
    return ForceFit(
        leakage_factor=eta,
        leakage_factor_std=eta_sd,
        current_factor=kappa,
        current_factor_std=kappa_sd,
        correction="current_factor" if keep else "none",
        max_error=float(err[worst]),
        max_error_current=float(data.current[worst]),
        max_error_gap=float(data.gap[worst]),
        rms_error=float(np.sqrt(np.mean(r**2))),
        max_error_leakage_only=float(np.max(np.abs(r1))),
        max_error_design=float(np.max(np.abs(rel(active.leakage_factor, active.current_factor)))),
        f_statistic=f_stat,
        p_value=p_value,
        points=n,
        source=data.source,
    )


def analyse(design: Design, results: Any) -> ActuatorLinearisation:
    """Analysis entry point "actuator": the linearisation at the nominal gap."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[ActuatorLinearisation]:
    """Batch entry point of "actuator" (:data:`ambdesign.analyses.BATCHED`)."""
    return linearise_batch([d.active_bearing for d in designs])
