"""Bearing properties and their totals over the rotor.

Each passive bearing's radial, tilting and axial stiffness and axial force
come from its ring geometry when the spec gives one (``ambdesign.magnets.rings``,
coaxial rigid-magnet model), from its stated values otherwise, unless the
spec says ``use: stated`` (the bundled fan: Table 1 drives the analyses and
the chosen geometry is shown beside it). The active
bearing adds its own radial and tilting stiffness (the paper, sec. 4.1:
1,000 N/m and 0.01 N m/rad); its axial behaviour belongs to the budget.

Totals are plain sums: the bearings act in parallel on the rigid rotor about
the pivot O (paper, sec. 3: "the total radial stiffness ... 46,000 N/m").
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

from ambdesign.model import Design, PassiveBearing

Source = Literal["stated", "geometry"]


@dataclass(frozen=True)
class BearingProperties:
    """Properties of one bearing at the nominal pose.

    Attributes
    ----------
    name : str
    source : {"stated", "geometry"}
        Where the numbers come from.
    radial_stiffness : float
        [N/m], positive restoring.
    tilt_stiffness : float
        About the pivot O [N m/rad], positive restoring.
    axial_instability : float
        [N/m], positive destabilising.
    axial_force : float
        [N], positive up.
    stated : dict or None
        The stated values when the geometry is used (for the report's difference).
    """

    name: str
    source: Source
    radial_stiffness: float
    tilt_stiffness: float
    axial_instability: float
    axial_force: float
    stated: dict[str, float] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return asdict(self)


@dataclass(frozen=True)
class BearingTotals:
    """Sums over all bearings.

    Attributes
    ----------
    passive : tuple of BearingProperties
        Each passive bearing.
    active_radial_stiffness, active_tilt_stiffness : float
        The active bearing's contributions [N/m], [N m/rad].
    radial_stiffness : float
        Total radial stiffness k_r [N/m].
    tilt_stiffness : float
        Total tilting stiffness k_t about O [N m/rad].
    axial_instability : float
        Total passive axial instability k_p [N/m].
    axial_force : float
        Total passive axial force [N], positive up.
    """

    passive: tuple[BearingProperties, ...]
    active_radial_stiffness: float
    active_tilt_stiffness: float
    radial_stiffness: float
    tilt_stiffness: float
    axial_instability: float
    axial_force: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        d = asdict(self)
        d["passive"] = [p.to_dict() for p in self.passive]
        return d


def uses_geometry(bearing: PassiveBearing) -> bool:
    """Whether the analyses take this bearing's properties from its ring geometry."""
    if bearing.use == "stated":
        return False
    return bearing.has_geometry


def geometry_properties(bearing: PassiveBearing) -> dict[str, float]:
    """Properties computed from the ring geometry (``ambdesign.magnets.rings``, coaxial rigid magnets)."""
    from ambdesign.magnets.rings import compute_bearing

    r = compute_bearing(bearing)
    return {
        "radial_stiffness": r.radial_stiffness,
        "tilt_stiffness": r.tilt_stiffness,
        "axial_instability": r.axial_instability,
        "axial_force": r.axial_force,
    }


def bearing_properties(bearing: PassiveBearing) -> BearingProperties:
    """Properties of one passive bearing: geometry or stated (``bearing.use``), the other for comparison."""
    stated = asdict(bearing.stated) if bearing.stated is not None else None
    if uses_geometry(bearing):
        return BearingProperties(
            name=bearing.name, source="geometry", stated=stated, **geometry_properties(bearing)
        )
    if stated is None:  # the spec layer forbids this; keep calculators honest
        raise ValueError(f"passive bearing {bearing.name!r} has neither geometry nor stated values")
    # With `use: stated` the geometry is not computed here: `ambdesign passive` and the report
    # show the two side by side; the gates only need the properties in use.
    return BearingProperties(name=bearing.name, source="stated", **stated)


def totals(design: Design) -> BearingTotals:
    """Bearing totals of a design (passive plus the active bearing's radial and tilt)."""
    props = tuple(bearing_properties(b) for b in design.passive_bearings)
    ab = design.active_bearing
    return BearingTotals(
        passive=props,
        active_radial_stiffness=ab.radial_stiffness,
        active_tilt_stiffness=ab.tilt_stiffness,
        radial_stiffness=sum(p.radial_stiffness for p in props) + ab.radial_stiffness,
        tilt_stiffness=sum(p.tilt_stiffness for p in props) + ab.tilt_stiffness,
        axial_instability=sum(p.axial_instability for p in props),
        axial_force=sum(p.axial_force for p in props),
    )


def analyse(design: Design, results: Any) -> BearingTotals:
    """Analysis entry point (see :mod:`ambdesign.analyses`)."""
    return totals(design)
