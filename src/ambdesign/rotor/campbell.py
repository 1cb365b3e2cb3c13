"""Campbell diagram: whirl frequencies against spin speed, and critical speeds.

All speeds are solved in one batched eigen-solve of the first-order matrices
of :meth:`ambdesign.rotor.rigid.RotorModel.state_matrices` (shape (n, 4, 4), the
complex form of the isotropic rotor; decoupled translation and tilt blocks
are solved as (n, 2, 2) batches). An eigenvalue lambda gives the whirl
frequency |Im lambda| and the direction sign(Im lambda): forward (with the
spin) when positive. Each mode is further classified by where its kinetic
energy sits: translation or tilt (fixed-point model: ``radial``/``tilt``;
free rotor, energy about the CG: ``cylindrical``/``conical``).

Branches are the four whirl modes, tracked over speed: within each
direction by type when translation and tilt are decoupled (so that branches
may cross), by frequency otherwise (coupled branches veer and do not cross).

A critical speed is a crossing of a branch with an excitation line
``w = h W`` (h the harmonic order; 1 = synchronous), located by linear
interpolation between the grid speeds and refined by two regula-falsi steps
on eigenvalues solved at the estimates.

Separation margins follow API 684 (physics notes sec. 7), with the
amplification factor from the modal damping ratio at the critical speed,
``AF = sqrt(1 - zeta^2) / (2 zeta)`` (= pi / log decrement, API 684 sec. 2.3):
below the operating range SM = min(16, 17 (1 - 1/(AF - 1.5))) %, above it
SM = min(26, 10 + 17 (1 - 1/(AF - 1.5))) %; none needed when AF < 2.5.
Undamped modes (AF infinite) need the plain 16 % below and 26 % above.
The actual margin is ``(N_min - N_c) / N_min`` below the range,
``(N_c - N_max) / N_max`` above it and minus the relative distance to the
nearer end inside it.

References
----------
Yeh (2015), eq. 5 and Figure 4. API Standard 684, 2nd ed. (2005), sec. 2.3.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor.rigid import RotorModel

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
Direction = Literal["forward", "backward", "divergent"]

#: Separation margins of undamped modes (API 684's limits as AF -> infinity).
PLAIN_MARGIN_BELOW = 0.16
PLAIN_MARGIN_ABOVE = 0.26


@dataclass(frozen=True)
class Branch:
    """One whirl mode tracked over speed.

    Attributes
    ----------
    name : str
        e.g. ``"tilt forward"``.
    direction : {"forward", "backward", "divergent"}
        ``divergent``: a mode of a statically unstable rotor whose eigenvalue
        is real at the lowest speed (it grows or decays without whirling,
        :mod:`ambdesign.rotor.stability`); it has no critical speed.
    mode_type : str
        ``radial``/``tilt`` (fixed-point model) or ``cylindrical``/``conical``
        (free rotor), by the dominant energy at the lowest speed.
    frequency : ndarray, shape (n,)
        Whirl frequency [rad/s] at each speed (>= 0).
    damping_ratio : ndarray, shape (n,)
        -Re(lambda) / |lambda| (negative: unstable).
    tilt_fraction : ndarray, shape (n,)
        Share of the mode's kinetic energy in tilt.
    """

    name: str
    direction: Direction
    mode_type: str
    frequency: FloatArray
    damping_ratio: FloatArray
    tilt_fraction: FloatArray

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "name": self.name,
            "direction": self.direction,
            "mode_type": self.mode_type,
            "frequency": self.frequency.tolist(),
            "damping_ratio": self.damping_ratio.tolist(),
            "tilt_fraction": self.tilt_fraction.tolist(),
        }


@dataclass(frozen=True)
class CriticalSpeed:
    """A crossing of a whirl branch with an excitation line.

    Attributes
    ----------
    speed : float
        Critical speed [rad/s].
    harmonic : float
        Excitation order h (the line w = h W).
    branch : str
        Branch name.
    direction : {"forward", "backward"}
    mode_type : str
    frequency : float
        Whirl frequency at the crossing [Hz].
    damping_ratio : float
        Modal damping ratio at the crossing.
    amplification_factor : float
        API 684 AF (inf when undamped).
    required_margin : float
        API 684 separation margin required (fraction).
    margin : float
        Actual separation margin from the operating range (fraction; negative inside it).
    unbalance_excited : bool
        True for forward crossings of the 1x line: those the unbalance drives
        (backward whirl of an isotropic rotor is not excited by unbalance).
    """

    speed: float
    harmonic: float
    branch: str
    direction: Direction
    mode_type: str
    frequency: float
    damping_ratio: float
    amplification_factor: float
    required_margin: float
    margin: float
    unbalance_excited: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class Campbell:
    """Result of :func:`campbell`.

    Attributes
    ----------
    assembly : str
        ``fixed-point`` or ``free``.
    speed : ndarray, shape (n,)
        Spin speeds [rad/s].
    branches : tuple of Branch
    critical_speeds : tuple of CriticalSpeed
        Sorted by speed; empty for a statically unstable rotor (divergent
        modes; :func:`whirl_crossings` gives its whirling branches' crossings).
    harmonics : tuple of float
    operating_range : tuple of float
        (N_min, N_max) [rad/s].
    stable : bool
        True when every eigenvalue has a negative or zero real part at every speed.
    tilt_stiffness : float
        Total tilting stiffness used [N m/rad].
    overlays : tuple of Campbell
        Diagrams for other tilting stiffnesses (the paper's Figure 4), if asked.
    note : str
        The rotor model's note (which model, and the fixed-point assumption when used).
    """

    assembly: str
    speed: FloatArray
    branches: tuple[Branch, ...]
    critical_speeds: tuple[CriticalSpeed, ...]
    harmonics: tuple[float, ...]
    operating_range: tuple[float, float]
    stable: bool
    tilt_stiffness: float
    overlays: tuple[Campbell, ...] = field(default=())
    note: str = ""

    def critical(self, *, harmonic: float = 1.0, direction: Direction | None = None) -> list[CriticalSpeed]:
        """Critical speeds of one harmonic (and direction)."""
        return [
            c
            for c in self.critical_speeds
            if c.harmonic == harmonic and (direction is None or c.direction == direction)
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "assembly": self.assembly,
            "speed": self.speed.tolist(),
            "branches": [b.to_dict() for b in self.branches],
            "critical_speeds": [c.to_dict() for c in self.critical_speeds],
            "harmonics": list(self.harmonics),
            "operating_range": list(self.operating_range),
            "stable": self.stable,
            "tilt_stiffness": self.tilt_stiffness,
            "overlays": [o.to_dict() for o in self.overlays],
            "model": self.assembly,
            "note": self.note,
        }


def eigensolve(model: RotorModel, speed: FloatArray) -> tuple[ComplexArray, ComplexArray]:
    """Eigenvalues and eigenvectors of the rotor at each speed, one batched solve.

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        [rad/s].

    Returns
    -------
    lam : ndarray, shape (n, 4)
        Eigenvalues [1/s].
    disp : ndarray, shape (n, 2, 4)
        Displacement part (u) of each eigenvector (column j for lam[:, j]),
        not normalised.

    Notes
    -----
    Coupled models solve only the eigenvalues (``numpy.linalg.eigvals``, a
    third cheaper than ``eig``) and take each mode shape from the 2x2
    quadratic pencil ``Q = lam^2 Mc + lam (Dc + W Gc) + Kc``, singular at an
    eigenvalue: ``u`` is orthogonal to the larger of its rows,
    ``u = [-Q_i1, Q_i0]``.
    """
    from ambdesign.rotor.rigid import eig_blocks

    w = np.asarray(speed, dtype=float)
    a = model.state_matrices(w)
    if model.decoupled:
        lam_b, vec = eig_blocks(a, decoupled=True)
        return lam_b, vec[:, 0:2, :]
    lam = np.asarray(np.linalg.eigvals(a), dtype=complex)
    m, d, k = model.mass_matrix, model.damping_matrix, model.stiffness_matrix
    g11 = model.gyroscopic_matrix()[1, 1]
    l2 = lam * lam
    # the four entries of Q, each (n, 4); only Q11 carries the gyroscopic term
    q00 = l2 * m[0, 0] + lam * d[0, 0] + k[0, 0]
    q01 = l2 * m[0, 1] + lam * d[0, 1] + k[0, 1]
    q10 = l2 * m[1, 0] + lam * d[1, 0] + k[1, 0]
    q11 = l2 * m[1, 1] + lam * (d[1, 1] + w[:, None] * g11) + k[1, 1]
    use0 = np.abs(q00) + np.abs(q01) >= np.abs(q10) + np.abs(q11)
    u = np.stack([np.where(use0, -q01, -q11), np.where(use0, q00, q10)], axis=1)  # (n, 2, 4)
    return lam, u


def _tilt_fraction(model: RotorModel, disp: ComplexArray) -> FloatArray:
    """Share of kinetic energy in tilt of each mode shape, (n, 2, k) -> (n, k)."""
    r, phi = disp[:, 0, :], disp[:, 1, :]
    if model.assembly == "free":
        L = model.cg_to_pivot
        trans = model.mass * np.abs(r + L * phi) ** 2
        rot = (model.inertia_transverse - model.mass * L**2) * np.abs(phi) ** 2
    else:
        trans = model.mass * np.abs(r) ** 2
        rot = model.inertia_transverse * np.abs(phi) ** 2
    out: FloatArray = rot / np.maximum(trans + rot, np.finfo(float).tiny)
    return out


def _order(model: RotorModel, lam: ComplexArray, frac: FloatArray) -> NDArray[np.intp]:
    """Column order putting the modes into branches.

    Returns indices (n, 4) into the eigenvalue columns for the branches
    [backward A, backward B, forward A, forward B]: A/B by tilt fraction
    (translation first) when decoupled, by frequency (lower first) otherwise.
    """
    im = lam.imag
    by_im = np.argsort(im, axis=1, kind="stable")  # two most negative = backward
    bwd, fwd = by_im[:, :2], by_im[:, 2:]
    key = frac if model.decoupled else np.abs(im)
    bwd = np.take_along_axis(bwd, np.argsort(np.take_along_axis(key, bwd, 1), axis=1), 1)
    fwd = np.take_along_axis(fwd, np.argsort(np.take_along_axis(key, fwd, 1), axis=1), 1)
    return np.concatenate([bwd, fwd], axis=1)


def _names(
    model: RotorModel, frac0: FloatArray, lam0: ComplexArray | None = None
) -> list[tuple[str, Direction, str]]:
    """Branch names from the tilt fractions at the first speed, order as :func:`_order`.

    When the stiffness matrix is indefinite (:mod:`ambdesign.rotor.stability`),
    the ``2 n`` eigenvalues nearest the real axis at the first speed (n negative
    eigenvalues of Kc, each giving ``+-sigma``) are the divergent modes: named
    ``<type> divergent (growing|decaying)`` by the sign of their real part.
    """
    types = ("radial", "tilt") if model.assembly == "fixed-point" else ("cylindrical", "conical")
    out: list[tuple[str, Direction, str]] = []
    for half, direction in ((0, "backward"), (1, "forward")):
        pair = frac0[2 * half : 2 * half + 2]
        labels = [types[int(f > 0.5)] for f in pair]
        if labels[0] == labels[1]:
            labels = [f"{labels[0]} {i + 1}" for i in range(2)]
        out.extend((f"{lab} {direction}", direction, lab) for lab in labels)  # type: ignore[misc]
    if lam0 is None:
        return out
    # Sylvester's law of inertia: Kc and the pencil (Kc, Mc) have the same number of negative eigenvalues
    n_neg = int((np.linalg.eigvalsh(model.stiffness_matrix) <= 0).sum())
    if n_neg == 0:
        return out
    realness = np.abs(lam0.imag) / np.maximum(np.abs(lam0), np.finfo(float).tiny)
    div = np.argsort(realness, kind="stable")[: 2 * n_neg]
    for j in div:
        mtype = types[int(frac0[j] > 0.5)]
        grow = "growing" if lam0[j].real > 0 else "decaying"
        out[j] = (f"{mtype} divergent ({grow})", "divergent", mtype)
    names = [o[0] for o in out]
    for j in div:
        if names.count(out[j][0]) > 1:
            out[j] = (f"{out[j][0]} {j + 1}", "divergent", out[j][2])
    return out


def _branches(model: RotorModel, speed: FloatArray) -> tuple[ComplexArray, FloatArray]:
    """Eigenvalues and tilt fractions in branch order (see :func:`_order`), each (n, 4)."""
    lam, disp = eigensolve(model, speed)
    frac = _tilt_fraction(model, disp)
    idx = _order(model, lam, frac)
    return np.take_along_axis(lam, idx, 1), np.take_along_axis(frac, idx, 1)


def branch_frequencies(model: RotorModel, speed: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Whirl frequency, damping ratio and tilt fraction of the four branches.

    Parameters
    ----------
    speed : ndarray, shape (n,)
        [rad/s].

    Returns
    -------
    frequency, damping_ratio, tilt_fraction : ndarray, shape (n, 4)
        Branch order [backward A, backward B, forward A, forward B] (see :func:`_order`).
    """
    lam, frac = _branches(model, speed)
    mag = np.abs(lam)
    zeta = np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 1.0)
    return np.abs(lam.imag), zeta, frac


def amplification_factor(damping_ratio: FloatArray | float) -> FloatArray:
    """API 684 amplification factor from a modal damping ratio, sqrt(1 - zeta^2) / (2 zeta).

    AF = pi / delta with the logarithmic decrement delta = 2 pi zeta / sqrt(1 - zeta^2)
    (API 684 sec. 2.3); infinite for zeta <= 0.
    """
    z = np.asarray(damping_ratio, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(z > 0, np.sqrt(np.clip(1 - z**2, 0, None)) / (2 * np.where(z > 0, z, 1.0)), np.inf)
    return np.asarray(out, dtype=float)


def required_margin(amplification: float, *, below: bool) -> float:
    """API 684 required separation margin (fraction) of a critical speed.

    Parameters
    ----------
    amplification : float
        AF (inf for an undamped mode: the plain 16 % below, 26 % above).
    below : bool
        True for a critical speed below the operating range (or nearer its lower end).
    """
    if amplification < 2.5:
        return 0.0
    core = 17.0 * (1.0 - 1.0 / (amplification - 1.5)) if np.isfinite(amplification) else 17.0
    pct = min(16.0, core) if below else min(26.0, 10.0 + core)
    return pct / 100.0


def separation_margin(speed: float, operating_range: tuple[float, float]) -> tuple[float, bool]:
    """Actual separation margin of a critical speed from the operating range.

    Returns
    -------
    margin : float
        ``(N_min - N_c) / N_min`` below, ``(N_c - N_max) / N_max`` above, and
        minus the relative distance to the nearer end inside (fraction).
    below : bool
        Whether the lower end's rule applies (below the range or nearer its lower end).
    """
    lo, hi = operating_range
    if speed < lo:
        return (lo - speed) / lo, True
    if speed > hi:
        return (speed - hi) / hi, False
    d_lo = (speed - lo) / speed
    d_hi = (hi - speed) / hi
    if lo > 0 and d_lo < d_hi:
        return -d_lo, True
    return -d_hi, False


def _crossings(
    model: RotorModel,
    speed: FloatArray,
    freq: FloatArray,
    names: list[tuple[str, Direction, str]],
    *,
    harmonics: tuple[float, ...],
    operating_range: tuple[float, float],
) -> list[CriticalSpeed]:
    """Crossings of the branches with the harmonic lines, refined on the eigenvalues."""
    found: list[tuple[int, float, float, float]] = []  # branch, h, w_lo, w_hi
    live = np.array([n[1] != "divergent" for n in names])
    for h in harmonics:
        g = np.where(live[None, :], freq - h * speed[:, None], 1.0)
        s = np.sign(g)
        k, b = np.nonzero(s[:-1] * s[1:] < 0)
        for ki, bi in zip(k, b, strict=True):
            found.append((int(bi), float(h), float(speed[ki]), float(speed[ki + 1])))
        # exact zeros on the grid (not at W = 0, where every line starts)
        k0, b0 = np.nonzero(g[1:] == 0)
        for ki, bi in zip(k0, b0, strict=True):
            found.append((int(bi), float(h), float(speed[ki + 1]), float(speed[ki + 1])))
    if not found:
        return []
    br = np.array([f[0] for f in found])
    hh = np.array([f[1] for f in found])
    lo = np.array([f[2] for f in found])
    hi = np.array([f[3] for f in found])

    def resid(w: FloatArray) -> tuple[FloatArray, FloatArray]:
        f, z, _ = branch_frequencies(model, w)
        rows = np.arange(w.size)
        return f[rows, br] - hh * w, z[rows, br]

    g_lo, _ = resid(lo)
    g_hi, _ = resid(hi)
    est = hi.copy()
    for _ in range(3):  # regula falsi, batched over all crossings
        same = g_hi == g_lo
        est = np.where(same, hi, lo - g_lo * (hi - lo) / np.where(same, 1.0, g_hi - g_lo))
        g_est, _ = resid(est)
        left = np.sign(g_est) == np.sign(g_lo)
        lo, g_lo = np.where(left, est, lo), np.where(left, g_est, g_lo)
        hi, g_hi = np.where(left, hi, est), np.where(left, g_hi, g_est)
    f_est, z_est = resid(est)
    out = []
    afs = amplification_factor(z_est)
    for i, (w, h) in enumerate(zip(est, hh, strict=True)):
        name, direction, mtype = names[br[i]]
        margin, below = separation_margin(float(w), operating_range)
        out.append(
            CriticalSpeed(
                speed=float(w),
                harmonic=float(h),
                branch=name,
                direction=direction,
                mode_type=mtype,
                frequency=float((f_est[i] + h * w) / (2 * np.pi)),
                damping_ratio=float(z_est[i]),
                amplification_factor=float(afs[i]),
                required_margin=required_margin(float(afs[i]), below=below),
                margin=margin,
                unbalance_excited=bool(direction == "forward" and h == 1.0),
            )
        )
    out.sort(key=lambda c: c.speed)
    return out


def campbell(
    model: RotorModel,
    speed: FloatArray,
    *,
    harmonics: tuple[float, ...] = (1.0,),
    operating_range: tuple[float, float],
    tilt_stiffness: float = float("nan"),
) -> Campbell:
    """Campbell diagram of a rotor model.

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        Increasing spin speeds [rad/s].
    harmonics : tuple of float
        Excitation orders.
    operating_range : (float, float)
        (N_min, N_max) [rad/s] for the separation margins.
    tilt_stiffness : float
        For the record only [N m/rad].

    Returns
    -------
    Campbell
    """
    w = np.asarray(speed, dtype=float)
    freq, zeta, frac = branch_frequencies(model, w)
    lam0, _ = _branches(model, w[:1])
    names = _names(model, frac[0], lam0[0])
    branches = tuple(Branch(n, d, t, freq[:, i], zeta[:, i], frac[:, i]) for i, (n, d, t) in enumerate(names))
    divergent = any(d == "divergent" for _, d, _ in names)
    crit = (
        []  # a divergent rotor has no critical speed: it leaves the clearance at any speed
        if divergent
        else _crossings(model, w, freq, names, harmonics=harmonics, operating_range=operating_range)
    )
    stable = bool(np.all(zeta >= -1e-12))
    return Campbell(
        assembly=model.assembly,
        speed=w,
        branches=branches,
        critical_speeds=tuple(crit),
        harmonics=tuple(harmonics),
        operating_range=operating_range,
        stable=stable,
        tilt_stiffness=tilt_stiffness,
        note=model.note,
    )


def whirl_crossings(
    model: RotorModel,
    speed: FloatArray,
    *,
    harmonics: tuple[float, ...] = (1.0,),
    operating_range: tuple[float, float],
) -> list[CriticalSpeed]:
    """Crossings of the whirling (non-divergent) branches with the harmonic lines, for any rotor.

    :func:`campbell` reports them as critical speeds only for a statically
    stable rotor; for a statically unstable one they are where the oscillating
    modes meet the excitation lines, while the divergent mode grows anyway.
    """
    w = np.asarray(speed, dtype=float)
    freq, _, frac = branch_frequencies(model, w)
    lam0, _ = _branches(model, w[:1])
    names = _names(model, frac[0], lam0[0])
    return _crossings(model, w, freq, names, harmonics=harmonics, operating_range=operating_range)


def speed_grid(design: Design, *, speed_max: float | None = None, points: int | None = None) -> FloatArray:
    """The analysis speed grid [rad/s] (spec's speed range and points)."""
    a = design.analysis
    return np.linspace(a.speed_min, a.speed_max if speed_max is None else speed_max, points or a.speed_points)


def with_tilt_stiffness(
    design: Design, bearings: Any, tilt_stiffness: float, *, base: RotorModel | None = None
) -> RotorModel:
    """The design's rotor model with the total tilting stiffness replaced (Figure 4 overlays).

    The difference from the design's total is put on the tilt diagonal, so in
    the free rotor it acts like a pure moment stiffness about O. ``base`` is
    the design's model when already assembled.
    """
    import dataclasses

    from ambdesign.rotor.rigid import assemble, modal_damping

    if base is None:
        base = assemble(design, bearings)
    k = base.stiffness_matrix.copy()
    k[1, 1] += tilt_stiffness - bearings.tilt_stiffness
    d = base.damping_matrix - modal_damping(
        base.mass_matrix, base.stiffness_matrix, design.rotor.damping_ratio
    )
    d = d + modal_damping(base.mass_matrix, k, design.rotor.damping_ratio)
    return dataclasses.replace(base, stiffness_matrix=k, damping_matrix=d)


def campbell_of_design(
    design: Design,
    bearings: Any,
    *,
    speed_max: float | None = None,
    points: int | None = None,
    tilt_stiffnesses: tuple[float, ...] = (),
    model: RotorModel | None = None,
) -> Campbell:
    """Campbell diagram of a design, with optional overlays for other tilting stiffnesses.

    ``model`` is the design's rotor model when already assembled
    (``results["rotor_model"]``); by default it is assembled here.
    """
    from ambdesign.rotor.rigid import assemble

    if model is None:
        model = assemble(design, bearings)
    w = speed_grid(design, speed_max=speed_max, points=points)
    op = (design.analysis.operating_min, design.analysis.operating_max)
    kw = {"harmonics": tuple(design.analysis.harmonics), "operating_range": op}
    main = campbell(model, w, tilt_stiffness=bearings.tilt_stiffness, **kw)  # type: ignore[arg-type]
    overlays = tuple(
        campbell(with_tilt_stiffness(design, bearings, kt, base=model), w, tilt_stiffness=kt, **kw)  # type: ignore[arg-type]
        for kt in tilt_stiffnesses
    )
    if overlays:
        import dataclasses

        main = dataclasses.replace(main, overlays=overlays)
    return main


def analyse(design: Design, results: Any) -> Campbell:
    """Analysis entry point ``campbell`` (see :mod:`ambdesign.analyses`)."""
    from ambdesign.rotor.rigid import analyse_model

    return campbell_of_design(design, results["bearings"], model=analyse_model(design, results))
