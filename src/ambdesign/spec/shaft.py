"""The spec schema of the shaft and disks (``rotor.shaft``, ``rotor.disks``), for the bending modes.

Part of :mod:`ambdesign.spec.schema` (kept apart: one topic, and that module's
size); the same conventions: SI numbers or strings with units, unknown keys
are errors, a docstring under a field is its description.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, WithJsonSchema, model_validator

from ambdesign.spec.quantity import (
    DensityGt0,
    InertiaGe0,
    Length,
    LengthGe0,
    LengthGt0,
    MassGt0,
    ModulusGt0,
)


class _Section(BaseModel):
    # as ambdesign.spec.schema's sections
    model_config = ConfigDict(
        extra="forbid", frozen=True, populate_by_name=True, use_attribute_docstrings=True
    )


class MaterialSpec(_Section):
    """An isotropic shaft material given by its properties."""

    density: DensityGt0
    """Density rho."""
    youngs_modulus: ModulusGt0
    """Young's modulus E."""
    shear_modulus: ModulusGt0
    """Shear modulus G (E / (2 (1 + nu)) for an isotropic material)."""

    @model_validator(mode="after")
    def _poisson(self) -> MaterialSpec:
        nu = self.youngs_modulus / (2 * self.shear_modulus) - 1
        if not -1 < nu <= 0.5:
            raise ValueError(
                "expected E / (2 G) - 1 (Poisson's ratio) in (-1, 0.5], instead received "
                f"{nu:.3g} (E = {self.youngs_modulus:g} Pa, G = {self.shear_modulus:g} Pa)"
            )
        return self


def _named_material(value: Any) -> Any:
    """A material name -> its properties (``ambdesign.spec.materials``); anything else as it stands."""
    from ambdesign.spec.materials import MATERIALS

    if isinstance(value, str):
        if value not in MATERIALS:
            raise ValueError(
                f"expected a material name ({', '.join(MATERIALS)}) or {{density, youngs_modulus, "
                f"shear_modulus}}, instead received {value!r}"
            )
        m = MATERIALS[value]
        return {"density": m.density, "youngs_modulus": m.youngs_modulus, "shear_modulus": m.shear_modulus}
    return value


#: a section's material: a name or its properties (one type, so an error names one of them)
MaterialField = Annotated[
    MaterialSpec,
    BeforeValidator(_named_material),
    WithJsonSchema(
        {
            "anyOf": [
                {"enum": ["steel", "aluminium", "titanium"]},
                {
                    "type": "object",
                    "required": ["density", "youngs_modulus", "shear_modulus"],
                    "additionalProperties": False,
                    "properties": {
                        k: {"type": ["number", "string"]}
                        for k in ("density", "youngs_modulus", "shear_modulus")
                    },
                },
            ]
        }
    ),
]


class ShaftSectionSpec(_Section):
    """One axial section of the shaft, a circular tube (solid when inner_diameter is 0)."""

    length: LengthGt0
    """Axial length of the section."""
    outer_diameter: LengthGt0
    """Outer diameter."""
    inner_diameter: LengthGe0 = 0.0
    """Inner diameter (0: solid)."""
    material: MaterialField
    """A material name (steel, aluminium, titanium: docs/rotor.md) or its properties
    {density, youngs_modulus, shear_modulus}."""

    @model_validator(mode="after")
    def _bore(self) -> ShaftSectionSpec:
        if self.inner_diameter >= self.outer_diameter:
            raise ValueError(
                f"expected inner_diameter < outer_diameter ({self.outer_diameter:g} m), "
                f"instead received {self.inner_diameter:g} m"
            )
        return self


class DiskSpec(_Section):
    """A rigid disk on the shaft (hub, impeller, magnet carrier)."""

    z: Length
    """Height of the disk's centre of mass in the rotor frame (pivot O at 0, up +)."""
    mass: MassGt0
    """Mass of the disk."""
    inertia_polar: InertiaGe0
    """Polar inertia about the spin axis."""
    inertia_transverse: InertiaGe0
    """Diametral inertia about the disk's own centre of mass."""
