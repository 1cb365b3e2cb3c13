"""Where the rotor can touch: the clearance planes of a design.

A radial orbit matters only where a radial gap can close (physics notes
sec. 9): between concentric ring stacks (bearing II's radial air gap in the
paper's Fig. 6), at a touchdown or backup bearing, at the blade tips. Two
axially facing rings (bearing I's attracting pair, Fig. 5) have an axial gap
and touch nothing when the rotor moves radially. For a rigid rotor the radial
excursion at height z is ``|u_r + z u_phi|`` (:mod:`ambdesign.rotor.rigid`),
linear in z, so over the axial span of an air gap it is largest at one of the
span's ends: a concentric pair contributes a plane at each end of the rings'
axial overlap.

``rotor.clearances`` states the planes. When it is absent the defaults are:

- every bearing with ring geometry: for each rotor ring and stator ring that
  overlap axially and not radially (concentric), the radial air gap between
  them (inner radius of the outer ring less the outer radius of the inner
  one); the bearing's clearance is the smallest such gap, at both ends of the
  union of their axial overlaps (planes ``"<name> bottom"`` and
  ``"<name> top"``). Rings that overlap radially (axially facing) add none;
- every bearing without ring geometry: ``rotor.bearing_gap`` at its stated
  ``position`` (plane ``"<name>"``);
- when that gives no plane at all (the paper's reading of Table 1, no
  positions and no rings): ``rotor.bearing_gap`` at the pivot O (the active
  bearing's plane, plane ``"active"``: the radial amplitude X of the paper's
  eq. 1) and at the CG plane (z = L, plane ``"CG"``).

The steady limit of a plane is its ``limit`` when stated, else the fraction of
its clearance that ``vibration_limit`` is of ``bearing_gap`` (half, as in the
paper's sec. 2: 0.25 mm of a 0.5 mm gap). Static sag: the rotor axis is
vertical (z up) and gravity acts along it; its moment ``m g L theta`` is part
of the stiffness matrix, so the static radial offset at every plane is zero.

References
----------
Yeh (2015), sec. 2 (0.25 mm, half the bearing gap) and sec. 3, Fig. 5-6.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ambdesign.model import Clearance, Design, PassiveBearing, Ring


@dataclass(frozen=True)
class RingGap:
    """The radial air gap of one concentric rotor/stator ring pair.

    Attributes
    ----------
    gap : float
        Radial gap [m] (> 0).
    bottom, top : float
        Axial extent of the rings' overlap [m].
    """

    gap: float
    bottom: float
    top: float


def ring_gap(rotor: Ring, stator: Ring) -> RingGap | None:
    """The radial air gap between a rotor ring and a stator ring, None when they are not concentric.

    Concentric: the axial extents overlap (over a positive length) and the
    radial extents do not. Axially facing rings (radial extents overlapping,
    axial ones not) have no radial gap; rings overlapping in both would
    intersect and give none either.
    """
    bottom = max(rotor.z - rotor.height / 2, stator.z - stator.height / 2)
    top = min(rotor.z + rotor.height / 2, stator.z + stator.height / 2)
    if not top > bottom:
        return None
    if stator.inner_radius >= rotor.outer_radius:
        gap = stator.inner_radius - rotor.outer_radius
    elif rotor.inner_radius >= stator.outer_radius:
        gap = rotor.inner_radius - stator.outer_radius
    else:
        return None
    return RingGap(gap, bottom, top) if gap > 0 else None


def bearing_clearances(bearing: PassiveBearing) -> tuple[Clearance, ...]:
    """The clearance planes a bearing's ring geometry gives (empty when none is concentric)."""
    gaps = [g for r in bearing.rotor_rings for s in bearing.stator_rings if (g := ring_gap(r, s))]
    if not gaps:
        return ()
    gap = min(g.gap for g in gaps)
    bottom, top = min(g.bottom for g in gaps), max(g.top for g in gaps)
    return (Clearance(f"{bearing.name} bottom", bottom, gap), Clearance(f"{bearing.name} top", top, gap))


@dataclass(frozen=True)
class ClearancePlane:
    """A clearance plane with the limits the gates apply.

    Attributes
    ----------
    name : str
    z : float
        Height above O [m].
    radial : float
        Radial clearance [m] (the run-up's limit).
    limit : float
        Steady vibration limit [m].
    source : str
        Where it comes from (``rotor.clearances``, the rings' air gap, ``bearing_gap``).
    """

    name: str
    z: float
    radial: float
    limit: float
    source: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return dict(self.__dict__)


def clearances(design: Design) -> tuple[ClearancePlane, ...]:
    """Every clearance plane of a design, stated or by the defaults of the module docstring."""
    rotor = design.rotor
    ratio = rotor.vibration_limit / rotor.bearing_gap

    def plane(c: Clearance, source: str) -> ClearancePlane:
        lim = c.limit if c.limit is not None else c.radial * ratio
        return ClearancePlane(c.name, c.z, c.radial, lim, source)

    if rotor.clearances is not None:
        return tuple(plane(c, "rotor.clearances") for c in rotor.clearances)
    out: list[ClearancePlane] = []
    for b in design.passive_bearings:
        if b.has_geometry:
            out.extend(plane(c, f"bearing {b.name}'s radial air gap (rings)") for c in bearing_clearances(b))
        elif b.position is not None:
            out.append(plane(Clearance(b.name, b.position, rotor.bearing_gap), "rotor.bearing_gap"))
    if not out:
        ab = design.active_bearing
        if ab.position is not None:
            out.append(plane(Clearance("active", ab.position, rotor.bearing_gap), "rotor.bearing_gap at O"))
        out.append(
            plane(Clearance("CG", rotor.cg_to_pivot, rotor.bearing_gap), "rotor.bearing_gap at the CG plane")
        )
    return tuple(out)
