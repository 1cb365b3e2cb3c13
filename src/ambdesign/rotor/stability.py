"""Static stability of the rigid rotor: is its stiffness matrix positive definite?

The rotor at rest is statically stable when the potential energy
``q^T K q / 2`` of every small displacement is positive: the full stiffness
matrix Kc of :mod:`ambdesign.rotor.rigid` (bearing radial and tilting
stiffnesses, their coupling ``sum k_i z_i``, the ``- m g L`` of gravity on
the tilt, the active bearing's radial and tilt terms) must be positive
definite. For the 2x2 symmetric ``Kc = [[k_r, c], [c, K_t]]`` that is
``k_r > 0`` and ``K_t - c^2 / k_r > 0``: the Schur complement is the tilting
stiffness left when the rotor may translate freely, i.e. about the point
``z_c = c / k_r`` above O where the coupling vanishes (Sylvester's criterion;
the parallel-axis rule of :mod:`ambdesign.magnets.rings`).

The measure is the smallest eigenvalue lambda_1 of the pencil
``Kc phi = lambda Mc phi`` [1/s^2]: the square of the softest non-spinning
natural frequency, negative when the rotor diverges (as ``e^{sigma t}``,
``sigma = sqrt(-lambda_1)``). Mc is positive definite, so lambda_1 has the
sign of the smallest eigenvalue of Kc (Sylvester's law of inertia) and is
independent of the units of translation and tilt, which Kc's own
eigenvalues are not.

Spin: the gyroscopic matrix is skew, so it does no work and cannot make the
potential energy positive. A rotor whose Kc has an even number of negative
eigenvalues (both x and y of an isotropic rotor) can be gyroscopically
stabilised at high speed when undamped, but any damping in the stationary
frame destroys that (Kelvin-Tait-Chetaev theorem; Meirovitch 1970, sec. 6.12;
Genta 2005, sec. 5.5): static stability is required.

Fixes (each the exact threshold, found in closed form):

- radial stiffness Dk added at the plane z_0: ``det(Kc + Dk v v^T) = det Kc
  + Dk v^T adj(Kc) v`` with ``v = [1, z_0]`` (matrix determinant lemma), so
  ``Dk = -det Kc / (K_t - 2 c z_0 + k_r z_0^2)`` (and at least ``-k_r``);
- bearing i (stiffness k_i, axial force F_i, plane z_i) moved by d: its
  coupling grows by k_i d and its tilting stiffness about O by
  ``F_i d + k_i (2 z_i d + d^2)`` (the parallel-axis rule), so
  ``det(d) = det Kc + d [k_r (F_i + 2 k_i z_i) - 2 c k_i] + d^2 k_i (k_r - k_i)``;
  the root of smallest |d| is the shortest move.

References
----------
J. J. Sylvester (1852), law of inertia; L. Meirovitch, *Methods of Analytical
Dynamics*, McGraw-Hill, 1970, sec. 6.12 (Kelvin-Tait-Chetaev); G. Genta,
*Dynamics of Rotating Systems*, Springer, 2005, sec. 5.5.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor.rigid import RotorModel, Station

FloatArray = NDArray[np.float64]


def smallest_eigenvalue(mass: NDArray[Any], stiffness: NDArray[Any]) -> FloatArray:
    """Smallest eigenvalue of ``K phi = lambda M phi`` for a stack of 2x2 symmetric pairs.

    Closed form of ``det(K - lambda M) = 0``:
    ``lambda = (-b - sqrt(b^2 - 4 a c)) / (2 a)`` with ``a = det M``,
    ``b = -(K00 M11 + K11 M00 - 2 K01 M01)``, ``c = det K``.

    Parameters
    ----------
    mass, stiffness : ndarray, shape (..., 2, 2)
        M positive definite, K symmetric.

    Returns
    -------
    ndarray, shape (...)
        lambda_1 [1/s^2].
    """
    m = np.asarray(mass, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    a = m[..., 0, 0] * m[..., 1, 1] - m[..., 0, 1] ** 2
    b = -(k[..., 0, 0] * m[..., 1, 1] + k[..., 1, 1] * m[..., 0, 0] - 2.0 * k[..., 0, 1] * m[..., 0, 1])
    c = k[..., 0, 0] * k[..., 1, 1] - k[..., 0, 1] ** 2
    disc = np.sqrt(np.clip(b * b - 4.0 * a * c, 0.0, None))
    # the root with the larger magnitude first, the other from the product c/a: no cancellation
    big = (-b - np.where(b >= 0, disc, -disc)) / (2.0 * a)
    with np.errstate(divide="ignore", invalid="ignore"):
        small = np.where(big != 0, c / (a * np.where(big != 0, big, 1.0)), 0.0)
    out: FloatArray = np.minimum(big, small)
    return out


def added_radial_stiffness(stiffness: FloatArray, plane: float) -> float:
    """Least radial stiffness at height ``plane`` that makes Kc positive semi-definite [N/m].

    ``-det Kc / (K_t - 2 c z_0 + k_r z_0^2)``, at least ``-k_r`` (module
    docstring); 0 when already stable, inf when no radial stiffness at that
    plane can do it.
    """
    k = np.asarray(stiffness, dtype=float)
    det = float(k[0, 0] * k[1, 1] - k[0, 1] ** 2)
    if k[0, 0] >= 0 and k[1, 1] >= 0 and det >= 0:
        return 0.0
    q = float(k[1, 1] - 2.0 * k[0, 1] * plane + k[0, 0] * plane**2)
    if q <= 0:
        return math.inf
    return max(-det / q, -float(k[0, 0]), 0.0)


def plane_move(stiffness: FloatArray, station: Station) -> float:
    """Shortest move of a bearing's plane that makes Kc positive semi-definite [m] (signed; nan if none).

    Root of smallest |d| of ``det Kc + B d + A d^2`` (module docstring).
    """
    k = np.asarray(stiffness, dtype=float)
    kr, c = float(k[0, 0]), float(k[0, 1])
    det = kr * float(k[1, 1]) - c * c
    ki, zi, fi = station.radial_stiffness, station.position, station.axial_force
    if kr <= 0 or ki == 0:
        return math.nan
    a = ki * (kr - ki)
    b = kr * (fi + 2.0 * ki * zi) - 2.0 * c * ki
    if a == 0:
        return -det / b if b != 0 else math.nan
    disc = b * b - 4.0 * a * det
    if disc < 0:
        return math.nan
    roots = [(-b + s * math.sqrt(disc)) / (2.0 * a) for s in (1.0, -1.0)]
    return min(roots, key=abs)


@dataclass(frozen=True)
class StaticStability:
    """Result of the ``static_stability`` analysis.

    Attributes
    ----------
    model : str
        ``free`` or ``fixed-point`` (the rotor model's assembly).
    note : str
        The model's note (:attr:`ambdesign.rotor.rigid.RotorModel.note`).
    stiffness_matrix : ndarray, shape (2, 2)
        Kc [N/m, N, N m].
    smallest_eigenvalue : float
        lambda_1 of ``Kc phi = lambda Mc phi`` [1/s^2].
    stable : bool
        lambda_1 > 0.
    growth_rate : float
        sqrt(-lambda_1) when unstable [1/s], else 0.
    radial_stiffness, coupling, tilt_stiffness : float
        k_r [N/m], c [N/rad], K_t = k_t - m g L [N m/rad] (the entries of Kc).
    free_tilt_stiffness : float
        K_t - c^2 / k_r [N m/rad] (nan when k_r <= 0).
    coupling_free_point : float
        c / k_r [m] (nan when k_r <= 0).
    cause : str
        ``negative radial stiffness``, ``k_t < m g L``, ``coupling`` or ``""``.
    added_radial : float
        Least radial stiffness to add [N/m] (0 when stable) ...
    added_radial_plane : float
        ... at this height [m] (O or a bearing plane, whichever needs least).
    move_bearing : str
        Bearing whose plane move fixes it with the shortest move (``""`` if none).
    move : float
        That move [m] (signed, up +; nan if none).
    spin_unstable_speeds : tuple of float
        (lowest, highest) speed of the Campbell grid where an eigenvalue of the
        spinning rotor has a positive real part [rad/s] (nan, nan when none).
    max_real_part : float
        Largest real part of the spinning rotor's eigenvalues over the grid [1/s].
    """

    model: str
    note: str
    stiffness_matrix: FloatArray
    smallest_eigenvalue: float
    stable: bool
    growth_rate: float
    radial_stiffness: float
    coupling: float
    tilt_stiffness: float
    free_tilt_stiffness: float
    coupling_free_point: float
    cause: str
    added_radial: float
    added_radial_plane: float
    move_bearing: str
    move: float
    spin_unstable_speeds: tuple[float, float]
    max_real_part: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        d = dict(self.__dict__)
        d["stiffness_matrix"] = self.stiffness_matrix.tolist()
        d["spin_unstable_speeds"] = list(self.spin_unstable_speeds)
        return d


def _added_radial(k: FloatArray, planes: FloatArray) -> FloatArray:
    """:func:`added_radial_stiffness` of a stack (v, 2, 2) at planes (v, p) [N/m]."""
    with np.errstate(all="ignore"):  # IEEE results (inf, nan) where the scalar form gives them too
        k00, k01, k11 = k[:, 0, 0, None], k[:, 0, 1, None], k[:, 1, 1, None]
        det = k00 * k11 - k01**2
        psd = (k00 >= 0) & (k11 >= 0) & (det >= 0)
        q = k11 - 2.0 * k01 * planes + k00 * planes**2
        need = np.maximum(np.maximum(-det / q, -k00), 0.0)
    out: FloatArray = np.where(psd, 0.0, np.where(q <= 0, np.inf, need))
    return out


def _plane_moves(k: FloatArray, ki: FloatArray, zi: FloatArray, fi: FloatArray) -> FloatArray:
    """:func:`plane_move` of a stack (v, 2, 2) for stations (v, s) [m] (nan where none)."""
    with np.errstate(all="ignore"):  # evaluated for every variant; only unstable ones use it
        kr, c, k11 = k[:, 0, 0, None], k[:, 0, 1, None], k[:, 1, 1, None]
        det = kr * k11 - c * c
        a = ki * (kr - ki)
        b = kr * (fi + 2.0 * ki * zi) - 2.0 * c * ki
        disc = b * b - 4.0 * a * det
        root = np.sqrt(np.where(disc >= 0, disc, 0.0))
        plus, minus = (-b + root) / (2.0 * a), (-b - root) / (2.0 * a)
        linear = np.where(b != 0, -det / b, np.nan)
        quad = np.where(disc < 0, np.nan, np.where(np.abs(minus) < np.abs(plus), minus, plus))
    out: FloatArray = np.where((kr <= 0) | (ki == 0), np.nan, np.where(a == 0, linear, quad))
    return out


def _padded(rows: Sequence[Sequence[float]], fill: float = np.nan) -> FloatArray:
    """Ragged rows as a (v, max length) array padded with ``fill``."""
    width = max((len(r) for r in rows), default=0)
    out = np.full((len(rows), width), fill)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


def static_stability_batch(
    models: Sequence[RotorModel],
    speeds: Sequence[FloatArray],
    *,
    stations: Sequence[tuple[Station, ...] | None] | None = None,
) -> list[StaticStability]:
    """Static stability of many rotor models, one stacked evaluation.

    Parameters
    ----------
    models : sequence of RotorModel
    speeds : sequence of ndarray, shape (n_i,)
        Each variant's speeds for the spinning rotor's eigenvalues [rad/s]
        (grids of equal length are solved as one stack).
    stations : sequence of (tuple of Station or None), optional
        Each free rotor's bearings (for the plane-move fix and the candidate planes).

    Returns
    -------
    list of StaticStability
    """
    from ambdesign.rotor.campbell import _groups
    from ambdesign.rotor.modes import ModelStack, max_real_part

    v = len(models)
    sts = list(stations) if stations is not None else [None] * v
    stack = ModelStack.of(models)
    k = stack.stiffness_matrix
    lam1 = smallest_eigenvalue(stack.mass_matrix, k)
    stable = lam1 > 0.0
    kr, c, kt = k[:, 0, 0], k[:, 0, 1], k[:, 1, 1]
    with np.errstate(all="ignore"):
        free_kt = np.where(kr > 0, kt - c * c / kr, np.nan)
        free_point = np.where(kr > 0, c / kr, np.nan)
    # least radial stiffness: at O or a passive bearing's plane, whichever needs least (then nearest O)
    passive = [[s for s in st or () if s.name != "active"] for st in sts]
    planes = _padded([[0.0, *(s.position for s in p)] for p in passive])
    valid = ~np.isnan(planes)
    adds = np.where(valid, _added_radial(k, np.where(valid, planes, 0.0)), np.inf)
    dist = np.where(valid, np.abs(planes), np.inf)
    col = np.broadcast_to(np.arange(planes.shape[1]), planes.shape)
    best = np.lexsort((col, dist, adds), axis=-1)[:, 0]
    rows = np.arange(v)
    add, add_z = adds[rows, best], planes[rows, best]
    # shortest bearing-plane move (unstable free rotors)
    ki = _padded([[s.radial_stiffness for s in p] for p in passive])
    moves = _plane_moves(
        k,
        ki,
        _padded([[s.position for s in p] for p in passive]),
        _padded([[s.axial_force for s in p] for p in passive]),
    )
    absmove = np.where(np.isfinite(moves), np.abs(moves), np.inf)
    jmove = np.argmin(absmove, axis=-1) if absmove.shape[1] else np.zeros(v, dtype=int)
    has_move = ~stable & np.isfinite(absmove).any(axis=-1) if absmove.shape[1] else np.zeros(v, bool)
    # the spinning rotor's eigenvalues over each variant's grid
    max_re = np.empty(v)
    span_lo, span_hi = np.full(v, np.nan), np.full(v, np.nan)
    tol = np.where(lam1 != 0, 1e-9 * np.sqrt(np.abs(lam1)), 1e-12)
    grids: list[FloatArray] = [np.asarray(w, dtype=float) for w in speeds]
    for idx in _groups(grids).values():
        ix = np.asarray(idx)
        w = np.stack([grids[i] for i in idx])
        re = max_real_part(stack.take(ix), w)  # (g, n)
        bad = re > tol[ix, None]
        any_bad = bad.any(axis=-1)
        span_lo[ix] = np.where(any_bad, np.where(bad, w, np.inf).min(axis=-1), np.nan)
        span_hi[ix] = np.where(any_bad, np.where(bad, w, -np.inf).max(axis=-1), np.nan)
        max_re[ix] = re.max(axis=-1)
    growth = np.sqrt(np.where(stable, 0.0, -lam1))
    out = []
    for i, model in enumerate(models):
        cause = ""
        if not stable[i]:
            cause = "negative radial stiffness" if kr[i] <= 0 else "k_t < m g L" if kt[i] <= 0 else "coupling"
        move_name, move = "", math.nan
        if has_move[i]:
            move_name, move = passive[i][int(jmove[i])].name, float(moves[i, jmove[i]])
        out.append(
            StaticStability(
                model=model.assembly,
                note=model.note,
                stiffness_matrix=k[i].copy(),
                smallest_eigenvalue=float(lam1[i]),
                stable=bool(stable[i]),
                growth_rate=float(growth[i]),
                radial_stiffness=float(kr[i]),
                coupling=float(c[i]),
                tilt_stiffness=float(kt[i]),
                free_tilt_stiffness=float(free_kt[i]),
                coupling_free_point=float(free_point[i]),
                cause=cause,
                added_radial=float(add[i]),
                added_radial_plane=float(add_z[i]),
                move_bearing=move_name,
                move=move,
                spin_unstable_speeds=(float(span_lo[i]), float(span_hi[i])),
                max_real_part=float(max_re[i]),
            )
        )
    return out


def static_stability(
    model: RotorModel, speed: FloatArray, *, stations: tuple[Station, ...] | None = None
) -> StaticStability:
    """Static stability of a rotor model, the cause and the least fixes (a batch of one).

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        Speeds at which the spinning rotor's eigenvalues are reported [rad/s].
    stations : tuple of Station, optional
        The free rotor's bearings (for the plane-move fix and the candidate planes).
    """
    return static_stability_batch([model], [speed], stations=[stations])[0]


def analyse(design: Design, results: Any) -> StaticStability:
    """Analysis entry point ``static_stability`` (:func:`analyse_batch` of one)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[StaticStability]:
    """Batch entry point of ``static_stability`` (:data:`ambdesign.analyses.BATCHED`)."""
    from ambdesign.rotor.campbell import speed_grid
    from ambdesign.rotor.rigid import analyse_model

    models = [analyse_model(d, r) for d, r in zip(designs, results, strict=True)]
    return static_stability_batch(
        models, [speed_grid(d) for d in designs], stations=[m.stations for m in models]
    )


def is_stable(results: Any) -> bool:
    """Whether the design's rotor is statically stable (for the dependent analyses and gates)."""
    return bool(results["static_stability"].stable)
