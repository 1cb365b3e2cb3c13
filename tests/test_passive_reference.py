"""The fast passive-bearing model against magpylib (getFT meshing, finite differences).

Three geometries: an attracting pair, a repelling concentric pair, and a 3+4
alternating stack with an offset. The mesh (near-cubic cells, a sixth of the
smallest gap) was found converged to better than 2e-5 by
:func:`ambdesign.magnets.reference.refine` (one level finer changes every
property by less than that); the fast method must agree within 1e-3.
"""

from __future__ import annotations

import pytest

from ambdesign.magnets.reference import initial_cell, reference_values, refine
from ambdesign.magnets.rings import compute_bearing
from ambdesign.model import PassiveBearing, Ring

BR = 1.23
PROPS = ("axial_force", "radial_stiffness", "axial_instability", "tilt_stiffness", "coupling")


def _stack(n: int, r_in: float, r_out: float, h: float, *, zc: float, first: float) -> tuple[Ring, ...]:
    z0 = zc - (n - 1) * h / 2
    return tuple(Ring(r_in, r_out, h, z0 + i * h, BR * first * (-1) ** i) for i in range(n))


GEOMETRIES = {
    "attracting pair": PassiveBearing(
        "a", rotor_rings=(Ring(4e-3, 10e-3, 4e-3, 0.0, BR),),
        stator_rings=(Ring(4e-3, 10e-3, 4e-3, 6e-3, BR),)),
    "repelling concentric pair": PassiveBearing(
        "r", rotor_rings=(Ring(6e-3, 10e-3, 3e-3, -0.5e-3, BR),),
        stator_rings=(Ring(12e-3, 16e-3, 3e-3, 0.0, BR),)),
    "3+4 stack with offset": PassiveBearing(
        "s", rotor_rings=_stack(4, 4e-3, 8e-3, 3e-3, zc=0.0, first=1.0),
        stator_rings=_stack(3, 10e-3, 14e-3, 3e-3, zc=1e-3, first=-1.0)),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_fast_method_agrees_with_magpylib(name: str) -> None:
    b = GEOMETRIES[name]
    pivot = -0.01
    fast = compute_bearing(b, pivot=pivot)
    ref, _cells = reference_values(b, pivot=pivot, cell=initial_cell(b) / 2)
    for k in PROPS:
        assert getattr(fast, k) == pytest.approx(ref[k], rel=1e-3), k
    # Earnshaw holds for the reference too (an independent 3-D computation)
    assert ref["axial_instability"] == pytest.approx(2 * ref["radial_stiffness"], rel=1e-3)


@pytest.mark.slow
def test_refinement_stops_when_two_levels_agree() -> None:
    b = GEOMETRIES["attracting pair"]
    runs = refine(b, pivot=0.0, rtol=1e-3)
    assert len(runs) >= 2
    assert runs[-1].cell == pytest.approx(runs[-2].cell / 2)
    fast = compute_bearing(b)
    assert runs[-1].values["radial_stiffness"] == pytest.approx(fast.radial_stiffness, rel=1e-3)


@pytest.mark.slow
def test_method_reference_through_compute_bearing() -> None:
    b = GEOMETRIES["attracting pair"]
    r = compute_bearing(b, method="reference")
    assert r.method == "reference"
    assert r.axial_force == pytest.approx(compute_bearing(b).axial_force, rel=1e-3)
