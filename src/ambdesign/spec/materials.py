"""Named shaft materials for ``rotor.shaft[*].material`` (isotropic, room temperature).

Values (density, Young's modulus E, shear modulus G) and their sources:

- ``steel``: structural and machinery steel, rho = 7850 kg/m^3 (EN 1991-1-1,
  Table A.4), E = 210 GPa and G = E / (2 (1 + 0.3)) = 81 GPa (EN 1993-1-1,
  sec. 3.2.6).
- ``aluminium``: wrought aluminium alloys, rho = 2700 kg/m^3, E = 70 GPa,
  G = 27 GPa (EN 1999-1-1, sec. 3.2.5).
- ``titanium``: Ti-6Al-4V (grade 5, annealed), rho = 4430 kg/m^3,
  E = 113.8 GPa, G = 44 GPa (ASM Aerospace Specification Metals data sheet
  for Ti-6Al-4V; MMPDS gives 110-116 GPa).

A material not listed is given as ``{density, youngs_modulus, shear_modulus}``.
"""

from __future__ import annotations

from ambdesign.model import Material

#: name -> material (SI)
MATERIALS: dict[str, Material] = {
    "steel": Material("steel", 7850.0, 210e9, 81e9),
    "aluminium": Material("aluminium", 2700.0, 70e9, 27e9),
    "titanium": Material("titanium", 4430.0, 113.8e9, 44e9),
}
