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


def static_stability(
    model: RotorModel, speed: FloatArray, *, stations: tuple[Station, ...] | None = None
) -> StaticStability:
    """Static stability of a rotor model, the cause and the least fixes.

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        Speeds at which the spinning rotor's eigenvalues are reported [rad/s].
    stations : tuple of Station, optional
        The free rotor's bearings (for the plane-move fix and the candidate planes).
    """
    k = model.stiffness_matrix
    lam1 = float(smallest_eigenvalue(model.mass_matrix, k))
    stable = lam1 > 0.0
    kr, c, kt = float(k[0, 0]), float(k[0, 1]), float(k[1, 1])
    free_kt = kt - c * c / kr if kr > 0 else math.nan
    cause = ""
    if not stable:
        cause = "negative radial stiffness" if kr <= 0 else "k_t < m g L" if kt <= 0 else "coupling"
    planes = [0.0, *(s.position for s in stations or () if s.name != "active")]
    adds = [(added_radial_stiffness(k, z), z) for z in planes]
    add, add_z = min(adds, key=lambda t: (t[0], abs(t[1])))
    move_name, move = "", math.nan
    if not stable and stations:
        moves = [(plane_move(k, s), s.name) for s in stations if s.name != "active"]
        moves = [(d, n) for d, n in moves if math.isfinite(d)]
        if moves:
            move, move_name = min(moves, key=lambda t: abs(t[0]))
    w = np.asarray(speed, dtype=float)
    re = np.linalg.eigvals(model.state_matrices(w)).real.max(axis=1)
    tol = 1e-9 * np.sqrt(abs(lam1)) if lam1 != 0 else 1e-12
    bad = w[re > tol]
    span = (float(bad.min()), float(bad.max())) if bad.size else (math.nan, math.nan)
    return StaticStability(
        model=model.assembly,
        note=model.note,
        stiffness_matrix=k.copy(),
        smallest_eigenvalue=lam1,
        stable=stable,
        growth_rate=math.sqrt(-lam1) if not stable else 0.0,
        radial_stiffness=kr,
        coupling=c,
        tilt_stiffness=kt,
        free_tilt_stiffness=free_kt,
        coupling_free_point=c / kr if kr > 0 else math.nan,
        cause=cause,
        added_radial=add,
        added_radial_plane=add_z,
        move_bearing=move_name,
        move=move,
        spin_unstable_speeds=span,
        max_real_part=float(re.max()),
    )


def analyse(design: Design, results: Any) -> StaticStability:
    """Analysis entry point ``static_stability``."""
    from ambdesign.rotor.campbell import speed_grid
    from ambdesign.rotor.rigid import analyse_model

    model = analyse_model(design, results)
    return static_stability(model, speed_grid(design), stations=model.stations)


def is_stable(results: Any) -> bool:
    """Whether the design's rotor is statically stable (for the dependent analyses and gates)."""
    return bool(results["static_stability"].stable)
