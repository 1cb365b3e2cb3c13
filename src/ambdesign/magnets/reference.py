"""The independent reference for passive ring bearings: magpylib meshing and finite differences.

magpylib (>= 6.3) computes the force and torque on a meshed target magnet in
the exact field of the source magnets (``magpylib.getFT``: each cell a point
dipole, F = grad(m . B), T = m x B + r x F). Nothing here uses the axial
symmetry the fast method (:mod:`ambdesign.magnets.rings`) relies on: the rotor's
rings are moved in 3-D (shifted along x and z, turned about the y axis
through the pivot) and the stiffnesses are central differences of force and
torque over those poses.

The mesh of every rotor ring is near-cubic annular-sector cells of edge c;
c is halved until every property changes by less than ``rtol`` (default
1e-3: the dipole-cell error falls about as c^4, 16-fold per level, so the
finer of two levels that differ by 1e-3 is good to about 1e-4)
between two levels (convergence is not monotonic, so two consecutive levels
must agree), and the finest level is returned.

This module imports magpylib and is never on the ``ambdesign check`` path.

References
----------
.. [1] M. Ortner, L. G. Coliado Bandeira, "Magpylib: A free Python package for
   magnetic field computation", SoftwareX 11, 100466, 2020; magpylib 6.3
   ``getFT`` documentation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ambdesign.errors import DesignError
from ambdesign.magnets.result import PassiveBearingResult, result_from_moments
from ambdesign.model import PassiveBearing, Ring

#: finite-difference steps: translation [m] and tilt [rad]; the truncation
#: error is (step / gap)^2 / 6, below 1e-6 for gaps >= 0.1 mm.
TRANSLATION_STEP = 1e-7
TILT_STEP = 1e-5


@dataclass(frozen=True)
class ReferenceRun:
    """One mesh level of the reference.

    Attributes
    ----------
    level : int
        Refinement level (the cell edge halves at each level).
    cell : float
        Cell edge [m].
    cells : int
        Total number of rotor cells.
    values : dict of str to float
        axial_force [N], radial_stiffness [N/m], axial_instability [N/m],
        tilt_stiffness [N m/rad], coupling [N/rad].
    """

    level: int
    cell: float
    cells: int
    values: dict[str, float]


def _magnet(ring: Ring) -> Any:
    import magpylib as magpy

    if ring.inner_radius > 0.0:
        return magpy.magnet.CylinderSegment(
            dimension=(ring.inner_radius, ring.outer_radius, ring.height, 0.0, 360.0),
            polarization=(0.0, 0.0, ring.polarization),
            position=(0.0, 0.0, ring.z),
        )
    return magpy.magnet.Cylinder(
        dimension=(2.0 * ring.outer_radius, ring.height),
        polarization=(0.0, 0.0, ring.polarization),
        position=(0.0, 0.0, ring.z),
    )


def _mesh(ring: Ring, cell: float) -> tuple[int, int, int]:
    """(n_phi, n_r, n_h) near-cubic divisions of a ring for a cell edge ``cell`` [m]."""
    arc = math.pi * (ring.inner_radius + ring.outer_radius)
    width = ring.outer_radius - ring.inner_radius
    return (
        max(8, round(arc / cell)),
        max(1, round(width / cell)),
        max(1, round(ring.height / cell)),
    )


def poses_force_torque(
    bearing: PassiveBearing,
    *,
    pivot: float,
    cell: float,
    eps: float = 1e-7,
    step: float = TRANSLATION_STEP,
    tilt_step: float = TILT_STEP,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Force and torque (about the pivot) on the rotor rings in seven poses.

    Poses: nominal, x +- step, z +- step, tilt about y through the pivot +- tilt_step.

    Parameters
    ----------
    cell : float
        Edge of the near-cubic mesh cells of the rotor rings [m].

    Returns
    -------
    force, torque : ndarray, shape (7, 3)
        [N], [N m] in the poses above.
    cells : int
        Number of rotor cells.
    """
    import magpylib as magpy
    from scipy.spatial.transform import Rotation

    sources = [_magnet(r) for r in bearing.stator_rings]
    angles = np.array([0.0, 0.0, 0.0, 0.0, 0.0, tilt_step, -tilt_step])
    shift = np.zeros((7, 3))
    shift[1, 0], shift[2, 0], shift[3, 2], shift[4, 2] = step, -step, step, -step
    rot = Rotation.from_rotvec(np.outer(angles, [0.0, 1.0, 0.0]))
    p0 = np.array([0.0, 0.0, pivot])
    targets, mesh, cells = [], {}, 0
    for r in bearing.rotor_rings:
        m = _magnet(r)
        centre = np.array([0.0, 0.0, r.z])
        m.position = p0 + rot.apply(centre - p0) + shift
        m.orientation = rot
        mesh[m] = _mesh(r, cell)
        cells += int(np.prod(mesh[m]))
        targets.append(m)
    body = magpy.Collection(*targets)
    force, torque = magpy.getFT(
        sources, body, pivot=np.broadcast_to(p0, (7, 3)), meshing=mesh, eps=eps, squeeze=False
    )
    # shape (sources, path, targets, 3): sum the sources, one target
    return force.sum(axis=0)[:, 0, :], torque.sum(axis=0)[:, 0, :], cells


def reference_values(
    bearing: PassiveBearing, *, pivot: float, cell: float, eps: float = 1e-7
) -> tuple[dict[str, float], int]:
    """The five bearing properties at one mesh (central differences over the poses)."""
    f, t, cells = poses_force_torque(bearing, pivot=pivot, cell=cell, eps=eps)
    h, a = TRANSLATION_STEP, TILT_STEP
    values = {
        "axial_force": float(f[0, 2]),
        "radial_stiffness": float(-(f[1, 0] - f[2, 0]) / (2 * h)),
        "axial_instability": float((f[3, 2] - f[4, 2]) / (2 * h)),
        "tilt_stiffness": float(-(t[5, 1] - t[6, 1]) / (2 * a)),
        "coupling": float(-(f[5, 0] - f[6, 0]) / (2 * a)),
    }
    return values, cells


def initial_cell(bearing: PassiveBearing) -> float:
    """Coarsest cell edge [m]: a third of the smallest gap between rotor and stator rings
    or a quarter of the thinnest ring dimension, whichever is smaller."""
    gaps = []
    for r in bearing.rotor_rings:
        for s in bearing.stator_rings:
            dz = abs(r.z - s.z) - (r.height + s.height) / 2
            dr = max(s.inner_radius - r.outer_radius, r.inner_radius - s.outer_radius)
            gaps.append(max(dz, dr))
    sizes = [min(r.height, r.outer_radius - r.inner_radius) for r in bearing.rotor_rings]
    return min(min(gaps) / 3.0, min(sizes) / 4.0)


def refine(
    bearing: PassiveBearing,
    *,
    pivot: float = 0.0,
    rtol: float = 1e-3,
    cell: float | None = None,
    max_level: int = 4,
    eps: float = 1e-7,
) -> list[ReferenceRun]:
    """Halve the cell edge until two consecutive levels agree within ``rtol`` on every property.

    Parameters
    ----------
    cell : float, optional
        Cell edge of level 0 [m] (default :func:`initial_cell`).

    Returns
    -------
    list of ReferenceRun
        All levels computed, coarsest first; the last is the converged one.

    Raises
    ------
    DesignError
        Not converged at ``max_level``.
    """
    c0 = initial_cell(bearing) if cell is None else cell
    runs: list[ReferenceRun] = []
    for level in range(max_level + 1):
        values, cells = reference_values(bearing, pivot=pivot, cell=c0 / 2**level, eps=eps)
        runs.append(ReferenceRun(level, c0 / 2**level, cells, values))
        if len(runs) >= 2 and _agree(runs[-2].values, values, rtol, bearing):
            return runs
    raise DesignError(
        f"bearing {bearing.name!r}: expected the magpylib reference to converge within "
        f"{rtol:g} by level {max_level}, instead received changes "
        f"{_changes(runs[-2].values, runs[-1].values, bearing)}"
    )


def _scales(values: dict[str, float], bearing: PassiveBearing) -> dict[str, float]:
    """Scale of each property for relative changes (coupling relative to k_r x ring size)."""
    size = max(r.outer_radius for r in bearing.rotor_rings)
    return {
        "axial_force": abs(values["axial_force"]),
        "radial_stiffness": abs(values["radial_stiffness"]),
        "axial_instability": abs(values["axial_instability"]),
        "tilt_stiffness": max(abs(values["tilt_stiffness"]), abs(values["radial_stiffness"]) * size**2),
        "coupling": max(abs(values["coupling"]), abs(values["radial_stiffness"]) * size),
    }


def _changes(old: dict[str, float], new: dict[str, float], bearing: PassiveBearing) -> dict[str, float]:
    sc = _scales(new, bearing)
    return {k: abs(new[k] - old[k]) / sc[k] if sc[k] > 0 else 0.0 for k in new}


def _agree(old: dict[str, float], new: dict[str, float], rtol: float, bearing: PassiveBearing) -> bool:
    return all(v <= rtol for v in _changes(old, new, bearing).values())


def compute_reference(
    bearing: PassiveBearing, *, pivot: float = 0.0, rtol: float = 1e-3
) -> PassiveBearingResult:
    """Bearing properties by magpylib with mesh refinement (the ``--method reference``).

    Parameters
    ----------
    bearing : PassiveBearing
        With ring geometry.
    pivot : float
        Tilt pivot [m] (rotor frame).
    rtol : float
        Convergence tolerance between two mesh levels.
    """
    if not bearing.has_geometry:
        raise DesignError(
            f"bearing {bearing.name!r}: expected ring geometry, instead received stated values only"
        )
    v = refine(bearing, pivot=pivot, rtol=rtol)[-1].values
    return result_from_moments(
        bearing.name,
        "reference",
        pivot,
        force=v["axial_force"],
        radial=v["radial_stiffness"],
        axial_instability=v["axial_instability"],
        coupling=v["coupling"],
        tilt=v["tilt_stiffness"],
    )


def relative_difference(a: float, b: float) -> float:
    """|a - b| / |b| (inf when b = 0 and a != 0)."""
    if b == 0.0:
        return 0.0 if a == 0.0 else math.inf
    return abs(a - b) / abs(b)
