"""Stability margins of feedback loops from exact crossings, batched over designs.

The loop ``L`` is a product of SISO factors held as state-space stacks
(:class:`Factor`), evaluated at any points of the imaginary axis (continuous)
or the unit circle (discrete). The margins are found from the crossings
themselves, not read at grid points:

- a grid (the analysis grid, extended to cover every pole of the loop from a
  hundredth to a hundred times its magnitude for a continuous loop, and up to
  the Nyquist frequency for a discrete one, plus the natural frequency and
  half-power points of every pole too lightly damped for the grid,
  :func:`search_grid`) brackets the crossings;
- each bracket of ``|L| = 1`` (gain crossover) and ``Im L = 0`` (phase
  crossover) is refined by the Illinois variant of regula falsi on the exact
  response (Dowell and Jarratt 1971), all crossings of all designs at once;
- a discrete loop is real at the Nyquist frequency: when ``L(-1) < 0`` that
  point is a phase crossover too;
- the peaks of ``|S|`` and ``|T|`` are refined by golden-section search
  around the largest grid value (Kiefer 1953).

Gain margins for an open-loop unstable plant: each crossing of the negative
real axis at ``-1/k`` puts a closed-loop pole on the stability boundary at
gain ``k``, so the stable interval around ``k = 1`` is bounded by the
nearest such ``k`` on either side (Nyquist criterion; Skogestad and
Postlethwaite 2005, sec. 2.4). The delay margin is ``min(PM_i / w_i)`` over
the gain crossovers ``w_i`` with their phase margins ``PM_i`` taken in
``[0, 2 pi)`` (Skogestad and Postlethwaite 2005, sec. 2.4.3).

References
----------
.. [1] Skogestad, S. and Postlethwaite, I. (2005), Multivariable Feedback
   Control, 2nd ed., sec. 2.4.
.. [2] Dowell, M. and Jarratt, P. (1971), A modified regula falsi method for
   computing the root of an equation, BIT 11, 168-174.
.. [3] Kiefer, J. (1953), Sequential minimax search for a maximum, Proc.
   AMS 4, 502-506 (golden-section search).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.control.riccati import balance_matrices

FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]

#: Grid points per decade added where a continuous loop's poles lie.
POINTS_PER_DECADE = 200


@dataclass(frozen=True, eq=False)
class Factor:
    """A stack of SISO state-space systems, one per design (or one shared).

    Evaluated in modal form ``sum_j r_j / (x - lam_j) + D`` where the
    eigenvector matrix is well conditioned, by batched solves elsewhere.

    Attributes
    ----------
    A : ndarray, shape (k, n, n)
    B : ndarray, shape (k, n, 1)
    C : ndarray, shape (k, 1, n)
    D : ndarray, shape (k,)
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray

    @classmethod
    def from_matrices(cls, A: FloatArray, B: FloatArray, C: FloatArray, D: Any) -> Factor:
        """Stack (broadcast) the matrices of one or many systems."""
        A = np.asarray(A, float)
        A = A if A.ndim == 3 else A[None]
        k = A.shape[0]
        B = np.broadcast_to(np.asarray(B, float), (k, A.shape[1], 1))
        C = np.broadcast_to(np.asarray(C, float), (k, 1, A.shape[1]))
        D = np.broadcast_to(np.asarray(D, float).reshape(-1), (k,))
        return cls(A, B, C, D)

    def evaluate(self, x: ComplexArray) -> ComplexArray:
        """Response at points ``x``: shape (m,) shared by every system, or (k, m) -> (k, m)."""
        k, n = self.A.shape[0], self.A.shape[1]
        x = np.asarray(x, complex)
        rows = (k, x.shape[-1])
        if n == 0:
            return np.broadcast_to(self.D[:, None], rows).astype(complex)
        lam, res, good = self._modal()
        out = np.empty(rows, dtype=complex)
        if np.any(good):
            xg = x[None, :] if x.ndim == 1 else x[good]
            acc = np.zeros((int(good.sum()), x.shape[-1]), dtype=complex)
            for j in range(n):
                acc += res[good, j : j + 1] / (xg - lam[good, j : j + 1])
            out[good] = acc
        for i in np.flatnonzero(~good):
            xi = x if x.ndim == 1 else x[i]
            M = xi[:, None, None] * np.eye(n) - self.A[i]
            sol = np.linalg.solve(M, np.broadcast_to(self.B[i].astype(complex), (xi.size, n, 1)))
            out[i] = (self.C[i].astype(complex) @ sol)[:, 0, 0]
        return out + self.D[:, None]

    def _modal(self) -> tuple[ComplexArray, ComplexArray, NDArray[np.bool_]]:
        cache = self.__dict__.get("_modal_cache")
        if cache is not None:
            return cache
        d = balance_matrices(self.A)
        A = self.A / d[..., :, None] * d[..., None, :]
        B = self.B / d[..., :, None]
        C = self.C * d[..., None, :]
        lam, V = np.linalg.eig(A)
        good = np.linalg.cond(V) < 1e8
        res = np.zeros(lam.shape, dtype=complex)
        if np.any(good):
            left = (C[good] @ V[good])[:, 0, :]
            right = np.linalg.solve(V[good], B[good].astype(complex))[:, :, 0]
            res[good] = left * right
        object.__setattr__(self, "_modal_cache", (lam, res, good))
        return lam, res, good

    def poles(self) -> ComplexArray:
        """Eigenvalues, shape (k, n)."""
        return np.linalg.eigvals(self.A) if self.A.shape[1] else np.zeros((self.A.shape[0], 0), complex)


@dataclass(frozen=True, eq=False)
class Loop:
    """A loop gain ``L = prod(factors) * x^-delay`` (discrete) for ``k`` designs.

    Attributes
    ----------
    factors : tuple of Factor
        Each with ``k`` or 1 systems.
    dt : float
        Sample time [s]; 0 for a continuous loop.
    delay : int
        Whole samples of computation delay (discrete only).
    """

    factors: tuple[Factor, ...]
    dt: float = 0.0
    delay: int = 0

    @property
    def size(self) -> int:
        """Number of designs k."""
        return max(f.A.shape[0] for f in self.factors)

    def points(self, frequency: FloatArray) -> ComplexArray:
        """``j w`` or ``exp(j w dt)`` at ``frequency`` [Hz]."""
        s = 2j * np.pi * np.asarray(frequency, float)
        return np.exp(s * self.dt) if self.dt > 0 else s

    def response(self, frequency: FloatArray) -> ComplexArray:
        """``L`` at ``frequency`` of shape (f,) (shared) or (k, f) [Hz] -> (k, f)."""
        x = self.points(frequency)
        k = self.size
        out: ComplexArray = np.ones((k, x.shape[-1]), dtype=complex)
        for f in self.factors:
            if f.A.shape[0] == k or x.ndim == 1:
                out = out * f.evaluate(x)
            else:  # one shared system at per-design points
                out = out * f.evaluate(x.reshape(-1)).reshape(x.shape)
        if self.dt > 0 and self.delay:
            out = out * x ** (-self.delay)
        return out

    def pole_frequencies(self) -> tuple[FloatArray, FloatArray]:
        """Natural frequencies [Hz] and damping ratios of every factor's poles (flattened)."""
        return _natural(np.concatenate([f.poles().ravel() for f in self.factors]), self.dt)


@dataclass(frozen=True, eq=False)
class Margins:
    """Margins of ``k`` loops (every field shape (k,)).

    Attributes
    ----------
    crossover : ndarray
        Highest gain-crossover frequency [Hz] (NaN: none).
    phase_margin : ndarray
        Smallest phase margin over the gain crossovers [rad], in (-pi, pi] (NaN: none).
    delay_margin : ndarray
        Smallest added delay that destabilises [s] (inf: no gain crossover).
    gain_margin_upper : ndarray
        Factor the loop gain may grow by (inf: no phase crossover above).
    gain_margin_lower : ndarray
        Factor (< 1) it may fall to (0: no phase crossover below).
    upper_frequency, lower_frequency : ndarray
        Where those phase crossovers are [Hz] (NaN: none).
    peak_sensitivity, peak_sensitivity_frequency : ndarray
        ``max |1 / (1 + L)|`` and where [Hz].
    peak_complementary_sensitivity : ndarray
        ``max |L / (1 + L)|``.
    frequency_max : float
        Top of the searched range [Hz] (the Nyquist frequency for a discrete loop).
    """

    crossover: FloatArray
    phase_margin: FloatArray
    delay_margin: FloatArray
    gain_margin_upper: FloatArray
    gain_margin_lower: FloatArray
    upper_frequency: FloatArray
    lower_frequency: FloatArray
    peak_sensitivity: FloatArray
    peak_sensitivity_frequency: FloatArray
    peak_complementary_sensitivity: FloatArray
    frequency_max: float

    def one(self, i: int = 0) -> dict[str, float]:
        """Design ``i`` as a dict of floats (JSON-ready apart from inf/NaN)."""
        names = ("crossover", "phase_margin", "delay_margin", "gain_margin_upper",
                 "gain_margin_lower", "upper_frequency", "lower_frequency", "peak_sensitivity",
                 "peak_sensitivity_frequency", "peak_complementary_sensitivity")
        return {n: float(getattr(self, n)[i]) for n in names}


def search_grid(loop: Loop, frequency: FloatArray) -> FloatArray:
    """The bracketing grid [Hz]: ``frequency`` extended over the loop's poles (module docstring).

    Outside the given range it adds :data:`POINTS_PER_DECADE` log-spaced points: down to a
    hundredth of the slowest pole and up to a hundred times the fastest (continuous), or
    up to the Nyquist frequency with points crowding towards it (discrete). Inside, a
    pole so lightly damped that its half-power band ``2 zeta`` is narrower than the grid's
    relative step gets its natural frequency and half-power points.
    """
    fn, zeta = loop.pole_frequencies()
    return _grid(fn, zeta, frequency, loop.dt)


def design_grids(loop: Loop, frequency: FloatArray) -> FloatArray:
    """:func:`search_grid` of each design alone, shape (g,) when they agree, else (k, g) [Hz].

    Rows shorter than the longest repeat their last point: a repeated point adds no
    bracket and no new maximum, so each row gives its design's margins as alone.
    """
    k = loop.size
    poles = [f.poles() for f in loop.factors]
    grids = []
    for i in range(k):
        lam = np.concatenate([p[i if p.shape[0] == k else 0].ravel() for p in poles])
        grids.append(_grid(*_natural(lam, loop.dt), frequency, loop.dt))
    if all(g.shape == grids[0].shape and np.array_equal(g, grids[0]) for g in grids[1:]):
        return grids[0]
    width = max(g.size for g in grids)
    out = np.empty((k, width))
    for i, g in enumerate(grids):
        out[i, : g.size] = g
        out[i, g.size :] = g[-1]
    return out


def _natural(lam: ComplexArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """Natural frequencies [Hz] and damping ratios of poles ``lam`` (z-plane when ``dt > 0``)."""
    if dt > 0:
        lam = np.log(lam[np.abs(lam) > 1e-300].astype(complex)) / dt
    wn = np.abs(lam)
    keep = wn > 0
    zeta = -lam.real[keep] / wn[keep]
    return wn[keep] / (2 * np.pi), zeta


def _grid(fn: FloatArray, zeta: FloatArray, frequency: FloatArray, dt: float) -> FloatArray:
    """:func:`search_grid` from the loop's pole frequencies ``fn`` [Hz] and damping ratios."""
    f = np.asarray(frequency, float)
    f = f[f > 0]
    extra: list[FloatArray] = []
    if dt > 0:
        nyq = 0.5 / dt
        f = f[f < nyq]
        top = float(f[-1]) if f.size else nyq * 1e-4
        bottom = float(f[0]) if f.size else nyq * 1e-4
        lo = min(bottom, nyq * 1e-4)
        if lo < bottom:
            extra.append(_decades(lo, bottom))
        if top < nyq:
            extra.append(_decades(top, nyq))
        extra.append(nyq * (1 - np.geomspace(1e-6, 1e-2, 20)))
        extra.append(np.array([nyq]))
    else:
        sig = fn[fn > 0]
        if sig.size:
            lo, hi = 1e-2 * float(sig.min()), 1e2 * float(sig.max())
            if lo < f[0]:
                extra.append(_decades(lo, float(f[0])))
            if hi > f[-1]:
                extra.append(_decades(float(f[-1]), hi))
    step = float(np.max(np.diff(np.log(f)))) if f.size > 1 else 1.0
    light = (zeta > 0) & (2 * zeta < step) & (fn > 0)
    extra.extend(fn[light] * (1 + kk * zeta[light]) for kk in (-1.0, 0.0, 1.0))
    g = np.unique(np.concatenate([f, *extra]))
    g = g[g > 0]
    if dt > 0:
        g = g[g <= 0.5 / dt]
    out: FloatArray = g
    return out


def _decades(lo: float, hi: float) -> FloatArray:
    """:data:`POINTS_PER_DECADE` log-spaced points from ``lo`` to ``hi`` [Hz]."""
    n = max(2, math.ceil(math.log10(hi / lo) * POINTS_PER_DECADE))
    out: FloatArray = np.geomspace(lo, hi, n)
    return out


def _refine(fun: Any, lo: FloatArray, hi: FloatArray, idx: NDArray[np.intp],
            iterations: int = 60, *, separate: bool = False) -> FloatArray:
    """Roots of ``fun(log f, design index)`` bracketed by ``[lo, hi]`` (log Hz), Illinois regula falsi.

    The iteration stops when every bracket has converged; with ``separate`` each
    design's brackets stop when that design's have (as it would alone), so a
    design's roots do not depend on the other designs of the batch. ``fun`` must
    be elementwise (each point's value independent of the others).
    """
    if lo.size == 0:
        return lo
    a, b = lo.copy(), hi.copy()
    fa, fb = fun(a, idx), fun(b, idx)
    side = np.zeros(a.size, int)
    x_prev = b.copy()
    live = np.arange(a.size)  # the brackets still iterating
    for _ in range(iterations):
        aa, bb, faa, fbb = a[live], b[live], fa[live], fb[live]
        with np.errstate(invalid="ignore", divide="ignore"):
            x = bb - fbb * (bb - aa) / (fbb - faa)
        bad = ~np.isfinite(x) | (x <= np.minimum(aa, bb)) | (x >= np.maximum(aa, bb))
        x = np.where(bad, 0.5 * (aa + bb), x)
        fx = fun(x, idx[live])
        same = np.sign(fx) == np.sign(fbb)
        # keep the end with the other sign; Illinois halving when an end is kept twice
        a_new = np.where(same, aa, bb)
        fa_new = np.where(same, faa, fbb)
        keep = np.where(same, 1, -1)
        twice = keep == side[live]
        fa_new = np.where(twice & same, 0.5 * fa_new, fa_new)
        side[live] = keep
        a[live], fa[live], b[live], fb[live] = a_new, fa_new, x, fx
        done = (np.abs(x - a_new) < 1e-13) | (np.abs(x - x_prev[live]) < 1e-12)
        if not separate:
            if np.all(done):
                break
        else:
            pending = np.bincount(idx[live], weights=~done, minlength=int(idx.max()) + 1)
            x_prev[live] = x
            live = live[pending[idx[live]] > 0]
            if live.size == 0:
                break
            continue
        x_prev = b.copy()
    return b


def margins(loop: Loop, frequency: FloatArray, *, separate: bool = False) -> Margins:
    """Crossovers, margins and peak sensitivities of ``loop`` (module docstring).

    Parameters
    ----------
    loop : Loop
        ``k`` loops; the closed loop with ``u = -L``-feedback is assumed
        nominally stable (the margins describe the stable interval around
        gain 1).
    frequency : ndarray, shape (f,)
        Analysis grid [Hz]; extended as described.
    separate : bool
        Give every design the numbers it has alone: its own search grid
        (:func:`design_grids`) and its own stopping of the crossing refinement.
        By default the designs (a sweep's bandwidths) share one grid over all
        their poles.

    Returns
    -------
    Margins
        ``frequency_max``: the top of the searched range (the largest over the designs).
    """
    grid = design_grids(loop, frequency) if separate else search_grid(loop, frequency)
    k = loop.size
    lg = np.broadcast_to(np.log(grid), (k, grid.shape[-1]))  # one row per design
    gk = np.broadcast_to(grid, lg.shape)
    top = gk[:, -1]
    L = loop.response(grid)  # (k, f)

    # ---- gain crossovers: log|L| changes sign
    with np.errstate(divide="ignore"):  # |L| = 0 (a zero on the grid): log -inf, a sign like any other
        g = np.log(np.abs(L))
    di, fi = np.nonzero(np.sign(g[:, :-1]) * np.sign(g[:, 1:]) < 0)
    wc = np.exp(_refine(lambda x, i: np.log(np.abs(_eval(loop, x, i))), lg[di, fi], lg[di, fi + 1], di,
                        separate=separate))
    Lc = _eval(loop, np.log(wc), di)
    pm_all = np.angle(-Lc)  # pi + arg L wrapped to (-pi, pi]
    dm_all = np.mod(pm_all, 2 * np.pi) / (2 * np.pi * wc)
    crossover = _reduce(di, wc, k, np.maximum, math.nan)
    phase_margin = _reduce(di, pm_all, k, np.minimum, math.nan)
    delay_margin = _reduce(di, dm_all, k, np.minimum, math.inf)

    # ---- phase crossovers: Im L changes sign, at Re L < 0
    im = L.imag
    di2, fi2 = np.nonzero(np.sign(im[:, :-1]) * np.sign(im[:, 1:]) < 0)
    wp = np.exp(_refine(lambda x, i: _eval(loop, x, i).imag, lg[di2, fi2], lg[di2, fi2 + 1], di2,
                        separate=separate))
    Lp = _eval(loop, np.log(wp), di2)
    if loop.dt > 0:  # the Nyquist point: L is real there
        nyq_val = L[:, -1]
        di2 = np.concatenate([di2, np.arange(k)])
        wp = np.concatenate([wp, top])
        Lp = np.concatenate([Lp, nyq_val.real + 0j])
    neg = (Lp.real < 0) & (np.abs(Lp.imag) <= 1e-6 * np.abs(Lp) + 1e-300)
    with np.errstate(divide="ignore"):
        kk = np.where(neg, -1.0 / Lp.real, math.nan)
    up = neg & (kk > 1.0)
    low = neg & (kk < 1.0)
    gm_up, f_up = _argreduce(di2[up], kk[up], wp[up], k, how="min", empty=math.inf)
    gm_low, f_low = _argreduce(di2[low], kk[low], wp[low], k, how="max", empty=0.0)

    # ---- peaks of |S| and |T|, refined around the grid maximum
    S = np.abs(1.0 / (1.0 + L))
    T = np.abs(L / (1.0 + L))
    ps, fs = _peak(loop, gk, lg, S, lambda v: np.abs(1.0 / (1.0 + v)))
    pt, _ = _peak(loop, gk, lg, T, lambda v: np.abs(v / (1.0 + v)))
    return Margins(
        crossover=crossover, phase_margin=phase_margin, delay_margin=delay_margin,
        gain_margin_upper=gm_up, gain_margin_lower=gm_low,
        upper_frequency=f_up, lower_frequency=f_low,
        peak_sensitivity=ps, peak_sensitivity_frequency=fs,
        peak_complementary_sensitivity=pt, frequency_max=float(np.max(top)),
    )


def _eval(loop: Loop, logf: FloatArray, idx: NDArray[np.intp]) -> ComplexArray:
    """``L_idx(exp(logf))`` for paired design indices and log frequencies (1-d)."""
    if logf.size == 0:
        return np.zeros(0, complex)
    k = loop.size
    # Arrange the points as a (k, m) array, one column block per occurrence of a design.
    counts = np.bincount(idx, minlength=k)
    m = int(counts.max())
    order = np.argsort(idx, kind="stable")
    pos = np.empty(idx.size, int)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    pos[order] = np.arange(idx.size) - np.repeat(starts, counts)
    F = np.ones((k, m))
    F[idx, pos] = np.exp(logf)
    return loop.response(F)[idx, pos]


def _reduce(idx: NDArray[np.intp], v: FloatArray, k: int, op: Any, empty: float) -> FloatArray:
    out = np.full(k, math.nan if math.isnan(empty) else empty)
    seen = np.zeros(k, bool)
    for j, val in zip(idx.tolist(), v.tolist(), strict=True):
        out[j] = val if not seen[j] else op(out[j], val)
        seen[j] = True
    return out


def _argreduce(idx: NDArray[np.intp], v: FloatArray, w: FloatArray, k: int, *, how: str,
               empty: float) -> tuple[FloatArray, FloatArray]:
    best = np.full(k, empty)
    where = np.full(k, math.nan)
    for j, val, ww in zip(idx.tolist(), v.tolist(), w.tolist(), strict=True):
        if (how == "min" and val < best[j]) or (how == "max" and val > best[j]):
            best[j], where[j] = val, ww
    return best, where


def _peak(loop: Loop, grid: FloatArray, lg: FloatArray, values: FloatArray,
          fun: Any) -> tuple[FloatArray, FloatArray]:
    """Golden-section refinement of each row's maximum of ``fun(L)`` around its grid argmax.

    ``grid``, ``lg``: the grid of each row [Hz] and its logarithm, shape (k, f).
    """
    k = values.shape[0]
    i = np.argmax(values, axis=1)
    idx = np.arange(k)
    a = lg[idx, np.maximum(i - 1, 0)]
    b = lg[idx, np.minimum(i + 1, lg.shape[1] - 1)]
    r = (math.sqrt(5) - 1) / 2
    c = b - r * (b - a)
    d = a + r * (b - a)
    fc = fun(_eval(loop, c, idx))
    fd = fun(_eval(loop, d, idx))
    for _ in range(30):  # bracket shrinks by 0.618 per step: 30 steps reach 5e-7 of it
        left = fc > fd  # the maximum lies in [a, d]
        a, b = np.where(left, a, c), np.where(left, d, b)
        c_new = np.where(left, b - r * (b - a), d)
        d_new = np.where(left, c, a + r * (b - a))
        f_new = fun(_eval(loop, np.where(left, c_new, d_new), idx))
        fc, fd = np.where(left, f_new, fd), np.where(left, fc, f_new)
        c, d = c_new, d_new
    xm = 0.5 * (c + d)
    fm = fun(_eval(loop, xm, idx))
    grid_best = values[idx, i]
    better = fm > grid_best
    return np.where(better, fm, grid_best), np.where(better, np.exp(xm), grid[idx, i])


def stack(systems: Sequence[Any]) -> Factor:
    """A :class:`Factor` from StateSpace objects of equal order."""
    return Factor.from_matrices(
        np.stack([s.A for s in systems]), np.stack([s.B[:, :1] for s in systems]),
        np.stack([s.C[:1] for s in systems]), np.array([s.D[0, 0] for s in systems]))
