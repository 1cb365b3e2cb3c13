"""The minimum-acceleration search of :mod:`ambdesign.rotor.runup` for many rotors in lockstep.

The bracketing grid and the batched bisection of
:func:`ambdesign.rotor.runup.minimum_acceleration`, every rotor's rounds
integrated together by :func:`ambdesign.rotor.ramp.run`, and the quasi-static
peak (the run-up peak as the acceleration tends to 0) that decides whether a
rotor needs a search at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.rotor import ramp

FloatArray = NDArray[Any]
IntArray = NDArray[Any]
BoolArray = NDArray[Any]


def quasi_static_peaks(stack: ramp.Stack, rated: FloatArray, *, points: int, stride: int = 1) -> FloatArray:
    """Largest weighted steady plane amplitude from 0 to rated speed per rotor, shape (V,).

    Weighted by :attr:`ambdesign.rotor.ramp.Stack.weight` ([m] with unit weights).

    :func:`ambdesign.rotor.unbalance.steady_response` and ``plane_amplitudes``
    stacked, the same operations element by element, on ``np.linspace(0,
    rated, points)[::stride]``.
    """
    w = np.linspace(0.0, np.asarray(rated, float), points, axis=-1)[:, ::stride][..., None, None]
    dyn = (
        stack.stiffness[:, None]
        - w**2 * stack.mass[:, None]
        + 1j * w * (stack.damping[:, None] + w * stack.gyroscopic()[:, None])
    )
    f = stack.unbalance[:, None, :] * (w[..., 0] ** 2)
    a, b, c, d = dyn[..., 0, 0], dyn[..., 0, 1], dyn[..., 1, 0], dyn[..., 1, 1]
    det = a * d - b * c
    with np.errstate(divide="ignore", invalid="ignore"):
        u0 = (d * f[..., 0] - b * f[..., 1]) / det
        u1 = (a * f[..., 1] - c * f[..., 0]) / det
    u0 = np.where(np.isfinite(u0), u0, np.inf)
    u1 = np.where(np.isfinite(u1), u1, np.inf)
    out: FloatArray = (
        np.abs(u0[..., None] + stack.z[:, None, :] * u1[..., None]) * stack.weight[:, None, :]
    ).max(axis=(1, 2))
    return out


def quasi_static_passes(stack: ramp.Stack, rated: FloatArray, limit: FloatArray, *, points: int) -> BoolArray:
    """``quasi_static_peaks <= limit`` per rotor, shape (V,).

    Every 32nd speed first: a rotor failing there fails (those speeds are part
    of the full set); only the others are evaluated at all ``points``.
    """
    coarse = quasi_static_peaks(stack, rated, points=points, stride=32)
    out = np.zeros(stack.size, bool)
    rest = np.nonzero(~(coarse > limit))[0]
    if rest.size:
        out[rest] = quasi_static_peaks(stack.take(rest), rated[rest], points=points) <= limit[rest]
    return out


@dataclass(frozen=True)
class Search:
    """Result of :func:`search` per searched rotor (see :class:`MinimumAcceleration`).

    Attributes
    ----------
    acceleration, maximum : ndarray, shape (S,)
        [rad/s^2].
    bracket : ndarray, shape (S, 2)
        (failing, passing) [rad/s^2].
    evaluations : ndarray of int, shape (S,)
    extra : Runs
        The extra cases integrated with the bracketing grid (all kept; histories by extra index).
    """

    acceleration: FloatArray
    maximum: FloatArray
    bracket: FloatArray
    evaluations: IntArray
    extra: ramp.Runs


def search(
    basis: ramp.Basis,
    variants: IntArray,
    limit: FloatArray,
    *,
    rtol: float,
    batch: int,
    grid_points: int,
    search_range: tuple[float, float],
    extra: tuple[IntArray, FloatArray] = (np.zeros(0, int), np.zeros(0)),
) -> Search:
    """Minimum (and maximum) acceleration within ``limit`` for rotors ``variants``, in lockstep.

    The algorithm of :func:`ambdesign.rotor.runup.minimum_acceleration` for
    every rotor at once: one run of the log-spaced bracketing grid (with the
    ``extra`` cases, e.g. the spec's accelerations), then rounds of ``batch``
    log-spaced interior points for every bracket still wider than ``1 +
    rtol``, all brackets of a round integrated together.

    Parameters
    ----------
    basis : Basis
    variants : ndarray of int, shape (S,)
    limit : ndarray, shape (S,)
        [m].
    extra : (ndarray of int, ndarray)
        Rotors and accelerations of further cases to integrate with the grid.
    """
    lo, hi = search_range
    vs = np.asarray(variants, int)
    lim = np.asarray(limit, float)
    n_s = vs.size
    grid = np.geomspace(lo, hi, grid_points)
    ev, ea = extra
    cases_v = np.concatenate([np.repeat(vs, grid_points), ev])
    cases_a = np.concatenate([np.tile(grid, n_s), ea])
    n_grid = n_s * grid_points
    cases_l = np.concatenate([np.repeat(lim, grid_points), np.full(ev.size, np.inf)])
    first = ramp.run(basis, cases_v, cases_a, keep=range(n_grid, n_grid + ev.size), limit=cases_l)
    ok = first.peak[:n_grid].reshape(n_s, grid_points) <= lim[:, None]
    acc = np.full(n_s, np.inf)
    maximum = np.full(n_s, np.inf)
    bracket = np.tile([hi, np.inf], (n_s, 1))
    evaluations = np.full(n_s, grid_points)
    passing: BoolArray = np.asarray(ok.any(axis=1), bool)
    i: IntArray = np.argmax(ok, axis=1)
    at_lo = passing & (i == 0)
    acc[at_lo] = lo
    bracket[at_lo] = (0.0, lo)
    # brackets (failing, passing): the lower edge of the window, then its upper edge
    after = ~ok & (np.arange(grid_points)[None, :] > i[:, None]) & passing[:, None]
    has_after = after.any(axis=1)
    j = np.argmax(after, axis=1)
    low = np.nonzero(passing & (i > 0))[0]
    up = np.nonzero(has_after)[0]
    owner = np.concatenate([low, up])
    kind = np.concatenate([np.zeros(low.size, int), np.ones(up.size, int)])
    a_fail = np.concatenate([grid[i[low] - 1], grid[j[up]]])
    a_pass = np.concatenate([grid[i[low]], grid[j[up] - 1]])
    for_case = np.arange(owner.size)
    active = np.maximum(a_pass / a_fail, a_fail / a_pass) - 1.0 > rtol
    while active.any():
        b = for_case[active]
        inner = np.geomspace(a_fail[b], a_pass[b], batch + 2, axis=-1)[:, 1:-1]  # from a_fail to a_pass
        own = np.repeat(owner[b], batch)
        peaks = ramp.run(basis, vs[own], inner.ravel(), limit=lim[own]).peak.reshape(b.size, batch)
        np.add.at(evaluations, owner[b], batch)
        bad = peaks > lim[owner[b], None]
        any_bad = bad.any(axis=1)
        last = batch - 1 - np.argmax(bad[:, ::-1], axis=1)
        rows = np.arange(b.size)
        new_fail = np.where(any_bad, inner[rows, last], a_fail[b])
        follow = inner[rows, np.minimum(last + 1, batch - 1)]
        new_pass = np.where(any_bad, np.where(last + 1 < batch, follow, a_pass[b]), inner[:, 0])
        a_fail[b], a_pass[b] = new_fail, new_pass
        active[b] = np.maximum(new_pass / new_fail, new_fail / new_pass) - 1.0 > rtol
    low_b, up_b = kind == 0, kind == 1
    acc[owner[low_b]] = a_pass[low_b]
    bracket[owner[low_b], 0] = a_fail[low_b]
    bracket[owner[low_b], 1] = a_pass[low_b]
    maximum[owner[up_b]] = a_pass[up_b]
    extra_runs = ramp.Runs(first.peak[n_grid:], {e: first.history[n_grid + e] for e in range(ev.size)})
    return Search(acc, maximum, bracket, evaluations, extra_runs)


@dataclass(frozen=True)
class MinimumAcceleration:
    """Result of :func:`minimum_acceleration`.

    Attributes
    ----------
    acceleration : float
        Smallest constant acceleration [rad/s^2] keeping the peak within
        ``limit``: 0 when even a quasi-static run-up does (no resonance of
        concern), inf when none in the search range does.
    maximum : float
        Upper end of that passing window [rad/s^2]: a very fast start also
        rings the modes near rated speed; inf when every faster acceleration
        of the search grid passes too.
    limit : float
        [m].
    bracket : (float, float)
        Final bracket of ``acceleration`` [rad/s^2] (failing, passing).
    evaluations : int
        Run-ups integrated.
    """

    acceleration: float
    maximum: float
    limit: float
    bracket: tuple[float, float]
    evaluations: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "acceleration": self.acceleration,
            "maximum": self.maximum,
            "limit": self.limit,
            "bracket": list(self.bracket),
            "evaluations": self.evaluations,
        }


@dataclass(frozen=True)
class SearchSettings:
    rtol: float
    batch: int
    grid_points: int
    search_range: tuple[float, float]


def minima(
    basis: ramp.Basis,
    limit: FloatArray,
    passes: BoolArray,
    settings: SearchSettings,
    extra: tuple[IntArray, FloatArray] = (np.zeros(0, int), np.zeros(0)),
    *,
    reported: FloatArray | None = None,
) -> tuple[list[MinimumAcceleration], ramp.Runs]:
    """The searches of every rotor of ``basis`` (none where the quasi-static peak ``passes``).

    ``limit`` is in the units of the basis' weighted peaks; ``reported`` the
    limit each result names [m] (default ``limit``).
    """
    lo = settings.search_range[0]
    todo = np.nonzero(~passes)[0]
    found = search(
        basis,
        todo,
        limit[todo],
        rtol=settings.rtol,
        batch=settings.batch,
        grid_points=settings.grid_points,
        search_range=settings.search_range,
        extra=extra,
    )
    named = limit if reported is None else reported
    out = [MinimumAcceleration(0.0, math.inf, float(lim), (0.0, lo), 0) for lim in named]
    for s, v in enumerate(todo):
        out[v] = MinimumAcceleration(
            float(found.acceleration[s]),
            float(found.maximum[s]),
            float(named[v]),
            (float(found.bracket[s, 0]), float(found.bracket[s, 1])),
            int(found.evaluations[s]),
        )
    return out, found.extra


class DeferredSearch:
    """The minimum-acceleration searches of one stack of rotors, run together when first asked for."""

    def __init__(
        self, basis: ramp.Basis, limit: FloatArray, settings: SearchSettings, reported: FloatArray
    ) -> None:
        self._basis: ramp.Basis | None = basis
        self._limit = limit
        self._reported = reported
        self._settings = settings
        self._found: list[MinimumAcceleration] | None = None

    def result(self, k: int) -> MinimumAcceleration:
        """Rotor k's search (every rotor's, by one lockstep search, on the first call)."""
        if self._found is None:
            basis = self._basis
            assert basis is not None
            passes = quasi_static_passes(basis.stack, basis.rated, self._limit, points=4000)
            self._found = minima(basis, self._limit, passes, self._settings, reported=self._reported)[0]
            self._basis = None  # the eigen-data are no longer needed
        return self._found[k]


class DeferredMinimum:
    """The :class:`MinimumAcceleration` of one rotor of a run-up batch, searched on first use.

    The search is the dearest part of the run-up (tens of integrations per
    rotor) and no gate's value or verdict reads it: ``runup-amplitude`` judges
    the peak at the spec's acceleration, and the minimum acceleration only
    completes the sentence that explains it. ``check`` shows that sentence, so
    it searches (as before, a batch of one); a design study records values and
    verdicts only, so its variants are not searched unless their explanation
    is read. The first access searches every rotor of the batch at once
    (:func:`ambdesign.rotor.runup_search.search`).
    """

    __slots__ = ("_k", "_search")

    def __init__(self, search: DeferredSearch, k: int) -> None:
        self._search = search
        self._k = k

    def resolve(self) -> MinimumAcceleration:
        """The search result."""
        return self._search.result(self._k)

    @property
    def acceleration(self) -> float:
        """See :class:`MinimumAcceleration`."""
        return self.resolve().acceleration

    @property
    def maximum(self) -> float:
        """See :class:`MinimumAcceleration`."""
        return self.resolve().maximum

    @property
    def limit(self) -> float:
        """See :class:`MinimumAcceleration`."""
        return self.resolve().limit

    @property
    def bracket(self) -> tuple[float, float]:
        """See :class:`MinimumAcceleration`."""
        return self.resolve().bracket

    @property
    def evaluations(self) -> int:
        """See :class:`MinimumAcceleration`."""
        return self.resolve().evaluations

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return self.resolve().to_dict()

    def __eq__(self, other: object) -> bool:
        """Equal to a :class:`MinimumAcceleration` (or deferred one) with the same result."""
        if isinstance(other, DeferredMinimum):
            other = other.resolve()
        return isinstance(other, MinimumAcceleration) and self.resolve() == other

    __hash__ = None  # type: ignore[assignment]  # equal by value, like the frozen dataclass it stands for
