"""Bearing properties and their totals over the rotor.

Each passive bearing's radial, tilting and axial stiffness and axial force
come from its ring geometry when the spec gives one (``ambdesign.passive``,
coaxial rigid-magnet model), from its stated values otherwise. The active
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
        The stated values when geometry overrides them (for the report's difference).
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


def bearing_properties(bearing: PassiveBearing) -> BearingProperties:
    """Properties of one passive bearing: from geometry when given, else stated."""
    stated = None
    if bearing.stated is not None:
        stated = asdict(bearing.stated)
    if bearing.has_geometry:
        from ambdesign.passive import compute_bearing

        r = compute_bearing(bearing)
        return BearingProperties(
            name=bearing.name,
            source="geometry",
            radial_stiffness=r.radial_stiffness,
            tilt_stiffness=r.tilt_stiffness,
            axial_instability=r.axial_instability,
            axial_force=r.axial_force,
            stated=stated,
        )
    if bearing.stated is None:  # the spec layer forbids this; keep calculators honest
        raise ValueError(f"passive bearing {bearing.name!r} has neither geometry nor stated values")
    s = bearing.stated
    return BearingProperties(
        name=bearing.name,
        source="stated",
        radial_stiffness=s.radial_stiffness,
        tilt_stiffness=s.tilt_stiffness,
        axial_instability=s.axial_instability,
        axial_force=s.axial_force,
    )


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
