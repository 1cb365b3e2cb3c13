"""Derived quantities a design problem may minimise, maximise or match (the documented list).

Each is read from a candidate's design and analysis results after its gates
(:func:`ambdesign.study.evaluate.evaluate_values` ``quantities``), in SI:

========================================  ======  ==============================================
name                                      unit    what
========================================  ======  ==============================================
``magnet_volume``                         m^3     every passive bearing's rings, rotor and stator
``rotor_magnet_volume``                   m^3     the rings on the rotor only
``magnet_mass``                           kg      ``magnet_volume`` x the problem's ``magnet_density``
``rotor_magnet_mass``                     kg      ``rotor_magnet_volume`` x ``magnet_density``
``radial_stiffness``                      N/m     total k_r (passive bearings in use + active)
``tilt_stiffness``                        N*m/rad total k_t about O
``axial_instability``                     N/m     total passive axial instability k_p
``axial_force``                           N       total passive axial force (up positive)
``passive_bearings[B].<property>``        as is   bearing B's property in use (stated or rings)
``passive_bearings[B].geometry.<prop.>``  as is   bearing B's property from its rings, even with
                                                  ``use: stated`` (to fit rings to stated values)
``coil_power``                            W       the ``coil-power`` gate's value
``steady_current``                        A       the ``steady-current`` gate's value
========================================  ======  ==============================================

``<property>`` is one of ``radial_stiffness``, ``tilt_stiffness``,
``axial_instability``, ``axial_force``. A ring's volume is
pi (r_o^2 - r_i^2) h (an annulus of height h).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

#: name -> (SI unit, unit kind of ambdesign.units or None, description)
SIMPLE: dict[str, tuple[str, str | None, str]] = {
    "magnet_volume": ("m^3", None, "volume of every passive bearing's rings"),
    "rotor_magnet_volume": ("m^3", None, "volume of the rings on the rotor"),
    "magnet_mass": ("kg", "mass", "magnet_volume x magnet_density"),
    "rotor_magnet_mass": ("kg", "mass", "rotor_magnet_volume x magnet_density"),
    "radial_stiffness": ("N/m", "stiffness", "total radial stiffness k_r"),
    "tilt_stiffness": ("N*m/rad", "tilt_stiffness", "total tilt stiffness k_t about O"),
    "axial_instability": ("N/m", "stiffness", "total passive axial instability k_p"),
    "axial_force": ("N", "force", "total passive axial force, up positive"),
}

#: derived quantities that are a gate's value: name -> gate id
GATE_VALUES: dict[str, str] = {"coil_power": "coil-power", "steady_current": "steady-current"}

#: a bearing property -> (SI unit, unit kind)
PROPERTIES: dict[str, tuple[str, str]] = {
    "radial_stiffness": ("N/m", "stiffness"),
    "tilt_stiffness": ("N*m/rad", "tilt_stiffness"),
    "axial_instability": ("N/m", "stiffness"),
    "axial_force": ("N", "force"),
}

_BEARING = re.compile(r"^passive_bearings\[([^\[\]]+)\]\.(?:(geometry)\.)?([a-z_]+)$")


def describe(name: str, bearings: list[str]) -> tuple[str, str | None]:
    """(SI unit, unit kind) of a derived quantity (kind None: read a target as an SI number).

    Raises
    ------
    ValueError
        ``name`` is not on the documented list (the message lists it).
    """
    if name in SIMPLE:
        unit, kind, _ = SIMPLE[name]
        return unit, kind
    if name in GATE_VALUES:
        return ("W", "power") if name == "coil_power" else ("A", "current")
    m = _BEARING.match(name)
    if m is not None and m.group(3) in PROPERTIES:
        if m.group(1) not in bearings:
            raise ValueError(
                f"expected a passive bearing name ({', '.join(bearings)}), instead received "
                f"{m.group(1)!r} in {name!r}"
            )
        return PROPERTIES[m.group(3)]
    known = [
        *SIMPLE,
        *GATE_VALUES,
        "passive_bearings[B].<property>",
        "passive_bearings[B].geometry.<property>",
    ]
    raise ValueError(
        f"expected a derived quantity ({', '.join(known)}; <property> one of "
        f"{', '.join(PROPERTIES)}), instead received {name!r}"
    )


@dataclass(frozen=True)
class Reader:
    """Reads the named (non-gate) quantities of one candidate: ``reader(design, results)``.

    A frozen dataclass of plain data, so a Dask worker receives it by value.

    Attributes
    ----------
    names : tuple of str
        Quantities of :data:`SIMPLE` or bearing properties, in output order.
    magnet_density : float
        [kg/m^3] for the magnet masses.
    """

    names: tuple[str, ...]
    magnet_density: float

    def __call__(self, design: Any, results: Any) -> list[float]:
        """The quantities [SI], in the order of ``names``."""
        return [self._one(name, design, results) for name in self.names]

    def _one(self, name: str, design: Any, results: Any) -> float:
        if name in ("magnet_volume", "magnet_mass", "rotor_magnet_volume", "rotor_magnet_mass"):
            rotor_only = name.startswith("rotor_")
            volume = sum(
                ring_volume(r)
                for b in design.passive_bearings
                for r in (b.rotor_rings if rotor_only else (*b.rotor_rings, *b.stator_rings))
            )
            return volume * self.magnet_density if name.endswith("_mass") else volume
        if name in SIMPLE:
            return float(getattr(results["bearings"], name))
        m = _BEARING.match(name)
        assert m is not None  # describe() admitted only these names
        bearing, geometry, prop = m.groups()
        if geometry:
            from ambdesign.magnets.bearings import geometry_properties

            b = next(x for x in design.passive_bearings if x.name == bearing)
            if not b.has_geometry:
                return math.nan
            return float(geometry_properties(b)[prop])
        props = next(p for p in results["bearings"].passive if p.name == bearing)
        return float(getattr(props, prop))


def ring_volume(ring: Any) -> float:
    """Volume of an axially polarised annular ring, pi (r_o^2 - r_i^2) h [m^3]."""
    return math.pi * (ring.outer_radius**2 - ring.inner_radius**2) * ring.height
