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

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor.rigid import RotorModel

if TYPE_CHECKING:
    from ambdesign.rotor.modes import ModelStack

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
BoolArray = NDArray[np.bool_]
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

    :func:`ambdesign.rotor.modes.eigen` of a stack of one.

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
    """
    from ambdesign.rotor.modes import ModelStack, eigen

    lam, disp = eigen(ModelStack.of([model]), np.asarray(speed, dtype=float)[None])
    return lam[0], disp[0]


def _names(
    assembly: str, frac0: FloatArray, lam0: ComplexArray | None = None, n_neg: int = 0
) -> list[tuple[str, Direction, str]]:
    """Branch names from the tilt fractions at the first speed, order as :func:`ambdesign.rotor.modes.order`.

    When the stiffness matrix is indefinite (:mod:`ambdesign.rotor.stability`:
    ``n_neg`` eigenvalues of Kc <= 0), the ``2 n_neg`` eigenvalues nearest the
    real axis at the first speed (each negative eigenvalue giving ``+-sigma``)
    are the divergent modes: named ``<type> divergent (growing|decaying)`` by
    the sign of their real part.
    """
    types = ("radial", "tilt") if assembly == "fixed-point" else ("cylindrical", "conical")
    out: list[tuple[str, Direction, str]] = []
    for half, direction in ((0, "backward"), (1, "forward")):
        pair = frac0[2 * half : 2 * half + 2]
        labels = [types[int(f > 0.5)] for f in pair]
        if labels[0] == labels[1]:
            labels = [f"{labels[0]} {i + 1}" for i in range(2)]
        out.extend((f"{lab} {direction}", direction, lab) for lab in labels)  # type: ignore[misc]
    if lam0 is None or n_neg == 0:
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


def branch_frequencies(model: RotorModel, speed: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Whirl frequency, damping ratio and tilt fraction of the four branches.

    Parameters
    ----------
    speed : ndarray, shape (n,)
        [rad/s].

    Returns
    -------
    frequency, damping_ratio, tilt_fraction : ndarray, shape (n, 4)
        Branch order [backward A, backward B, forward A, forward B]
        (:func:`ambdesign.rotor.modes.order`).
    """
    from ambdesign.rotor import modes

    f, z, t = modes.branch_frequencies(modes.ModelStack.of([model]), np.asarray(speed, dtype=float)[None])
    return f[0], z[0], t[0]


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
    core = 17.0 * (1.0 - 1.0 / (amplification - 1.5)) if math.isfinite(amplification) else 17.0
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


def _crossings_batch(
    stack: ModelStack,
    speed: FloatArray,
    freq: FloatArray,
    names: Sequence[list[tuple[str, Direction, str]]],
    include: BoolArray,
    *,
    harmonics: Sequence[tuple[float, ...]],
    operating_ranges: Sequence[tuple[float, float]],
) -> list[list[CriticalSpeed]]:
    """Crossings of every variant's branches with its harmonic lines, refined on the eigenvalues.

    A crossing is a sign change of ``f - h W`` between grid speeds (or an
    exact zero, not at W = 0, where every line starts), on the variants of
    ``include``; all crossings of all variants are refined together by three
    batched regula-falsi steps.

    Parameters
    ----------
    stack : ModelStack
    speed, freq : ndarray, shape (v, n), (v, n, 4)
        Grid speeds [rad/s] and branch frequencies [rad/s].
    names : sequence of list
        Each variant's branch names (:func:`_names`); divergent branches have no crossing.
    include : ndarray of bool, shape (v,)
    harmonics : sequence of tuple of float
    operating_ranges : sequence of (float, float)

    Returns
    -------
    list of list of CriticalSpeed
        Per variant, sorted by speed.
    """
    from ambdesign.rotor import modes

    v = len(stack)
    width = max((len(h) for h in harmonics), default=0)
    out: list[list[CriticalSpeed]] = [[] for _ in range(v)]
    if width == 0 or speed.shape[1] < 2:
        return out
    harm = np.full((v, width), np.nan)
    for i, orders in enumerate(harmonics):
        harm[i, : len(orders)] = orders
    live = np.array([[n[1] != "divergent" for n in nm] for nm in names], dtype=bool)
    g = np.where(
        live[:, None, None, :], freq[:, None, :, :] - harm[:, :, None, None] * speed[:, None, :, None], 1.0
    )  # (v, h, n, 4)
    s = np.sign(g)
    # per variant and harmonic: sign changes first, then exact zeros, each in (speed, branch) order
    found = np.stack([s[:, :, :-1] * s[:, :, 1:] < 0, g[:, :, 1:] == 0], axis=2)
    found &= include[:, None, None, None, None]
    vi, hj, kind, k, br = np.nonzero(found)
    if vi.size == 0:
        return out
    hh = harm[vi, hj]
    hi = speed[vi, k + 1]
    lo = np.where(kind == 0, speed[vi, k], hi)
    sub = stack.take(vi)

    def resid(w: FloatArray) -> tuple[FloatArray, FloatArray]:
        f, z, _ = modes.branch_frequencies(sub, w[:, None])
        rows = np.arange(w.size)
        return f[rows, 0, br] - hh * w, z[rows, 0, br]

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
    afs = amplification_factor(z_est)
    freqs = ((f_est + hh * est) / (2 * np.pi)).tolist()
    for var, b, w, h, f, z, af in zip(
        vi.tolist(), br.tolist(), est.tolist(), hh.tolist(), freqs, z_est.tolist(), afs.tolist(), strict=True
    ):
        name, direction, mtype = names[var][b]
        margin, below = separation_margin(w, operating_ranges[var])
        out[var].append(
            CriticalSpeed(
                speed=w,
                harmonic=h,
                branch=name,
                direction=direction,
                mode_type=mtype,
                frequency=f,
                damping_ratio=z,
                amplification_factor=af,
                required_margin=required_margin(af, below=below),
                margin=margin,
                unbalance_excited=direction == "forward" and h == 1.0,
            )
        )
    for crit in out:
        crit.sort(key=lambda c: c.speed)
    return out


@dataclass(frozen=True)
class _Diagrams:
    """Branches of a stack of variants on equal-length grids (intermediate of :func:`campbell_batch`)."""

    speed: FloatArray  # (v, n)
    freq: FloatArray  # (v, n, 4)
    zeta: FloatArray
    frac: FloatArray
    names: list[list[tuple[str, Direction, str]]]


def _diagrams(stack: ModelStack, assemblies: Sequence[str], speed: FloatArray) -> _Diagrams:
    from ambdesign.rotor import modes

    lam, frac = modes.branches(stack, speed)
    mag = np.abs(lam)
    zeta = np.where(mag > 0, -lam.real / np.where(mag > 0, mag, 1.0), 1.0)
    # Sylvester's law of inertia: Kc and the pencil (Kc, Mc) have the same number of negative eigenvalues
    n_neg = (np.linalg.eigvalsh(stack.stiffness_matrix) <= 0).sum(axis=-1)
    names = [_names(a, frac[i, 0], lam[i, 0], int(n_neg[i])) for i, a in enumerate(assemblies)]
    return _Diagrams(speed, np.abs(lam.imag), zeta, frac, names)


def _groups(speeds: Sequence[FloatArray]) -> dict[int, list[int]]:
    """Variant indices by grid length (equal-length grids stack along the leading axis)."""
    out: dict[int, list[int]] = {}
    for i, w in enumerate(speeds):
        out.setdefault(int(np.asarray(w).size), []).append(i)
    return out


def campbell_batch(
    models: Sequence[RotorModel],
    speeds: Sequence[FloatArray],
    *,
    harmonics: Sequence[tuple[float, ...]],
    operating_ranges: Sequence[tuple[float, float]],
    tilt_stiffnesses: Sequence[float] | None = None,
) -> list[Campbell]:
    """Campbell diagrams of many rotor models, every speed of every variant in one eigen-solve.

    Parameters
    ----------
    models : sequence of RotorModel
    speeds : sequence of ndarray, shape (n_i,)
        Each variant's increasing spin speeds [rad/s] (grids of equal length
        are solved as one stack).
    harmonics : sequence of tuple of float
        Each variant's excitation orders.
    operating_ranges : sequence of (float, float)
        Each variant's (N_min, N_max) [rad/s].
    tilt_stiffnesses : sequence of float, optional
        For the record only [N m/rad] (default nan).

    Returns
    -------
    list of Campbell
    """
    from ambdesign.rotor.modes import ModelStack

    v = len(models)
    tilt = list(tilt_stiffnesses) if tilt_stiffnesses is not None else [float("nan")] * v
    out: list[Campbell | None] = [None] * v
    for idx in _groups(speeds).values():
        stack = ModelStack.of([models[i] for i in idx])
        w = np.stack([np.asarray(speeds[i], dtype=float) for i in idx])
        dia = _diagrams(stack, [models[i].assembly for i in idx], w)
        divergent = np.array([any(d == "divergent" for _, d, _ in nm) for nm in dia.names], dtype=bool)
        # a divergent rotor has no critical speed: it leaves the clearance at any speed
        crit = _crossings_batch(
            stack,
            w,
            dia.freq,
            dia.names,
            ~divergent,
            harmonics=[tuple(harmonics[i]) for i in idx],
            operating_ranges=[operating_ranges[i] for i in idx],
        )
        stable = np.all(dia.zeta >= -1e-12, axis=(1, 2))
        for j, i in enumerate(idx):
            out[i] = Campbell(
                assembly=models[i].assembly,
                speed=w[j],
                branches=tuple(
                    Branch(n, d, t, dia.freq[j, :, b], dia.zeta[j, :, b], dia.frac[j, :, b])
                    for b, (n, d, t) in enumerate(dia.names[j])
                ),
                critical_speeds=tuple(crit[j]),
                harmonics=tuple(harmonics[i]),
                operating_range=operating_ranges[i],
                stable=bool(stable[j]),
                tilt_stiffness=tilt[i],
                note=models[i].note,
            )
    return [c for c in out if c is not None]


def campbell(
    model: RotorModel,
    speed: FloatArray,
    *,
    harmonics: tuple[float, ...] = (1.0,),
    operating_range: tuple[float, float],
    tilt_stiffness: float = float("nan"),
) -> Campbell:
    """Campbell diagram of a rotor model (:func:`campbell_batch` of one).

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
    return campbell_batch(
        [model],
        [speed],
        harmonics=[tuple(harmonics)],
        operating_ranges=[operating_range],
        tilt_stiffnesses=[tilt_stiffness],
    )[0]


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
    from ambdesign.rotor.modes import ModelStack

    stack = ModelStack.of([model])
    w = np.asarray(speed, dtype=float)[None]
    dia = _diagrams(stack, [model.assembly], w)
    return _crossings_batch(
        stack,
        w,
        dia.freq,
        dia.names,
        np.ones(1, bool),
        harmonics=[tuple(harmonics)],
        operating_ranges=[operating_range],
    )[0]


def speed_grid(design: Design, *, speed_max: float | None = None, points: int | None = None) -> FloatArray:
    """The analysis speed grid [rad/s] (spec's speed range and points; read-only, shared)."""
    a = design.analysis
    return _grid(a.speed_min, a.speed_max if speed_max is None else speed_max, points or a.speed_points)


@functools.lru_cache(maxsize=256)
def _grid(low: float, high: float, points: int) -> FloatArray:
    """``numpy.linspace(low, high, points)``, computed once per distinct grid (read-only)."""
    out = np.linspace(low, high, points)
    out.flags.writeable = False
    return out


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
    """Analysis entry point ``campbell`` (:func:`analyse_batch` of one)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[Campbell]:
    """Batch entry point of ``campbell`` (:data:`ambdesign.analyses.BATCHED`)."""
    from ambdesign.rotor.rigid import analyse_model

    return campbell_batch(
        [analyse_model(d, r) for d, r in zip(designs, results, strict=True)],
        [speed_grid(d) for d in designs],
        harmonics=[tuple(d.analysis.harmonics) for d in designs],
        operating_ranges=[(d.analysis.operating_min, d.analysis.operating_max) for d in designs],
        tilt_stiffnesses=[r["bearings"].tilt_stiffness for r in results],
    )
