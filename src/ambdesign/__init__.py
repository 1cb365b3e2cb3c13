"""ambdesign: design-study tool for rotors on semi-active magnetic bearings.

Layers (one way): spec (YAML + pydantic, units) -> model (frozen SI
dataclasses) -> calculators (pure functions returning frozen result
dataclasses) -> consumers (gates, tables, plots, report, CLI).

The packages, in import order (each imports only the ground floor and the
packages before it; ``tests/test_architecture.py`` holds the same list):

- the ground floor: ``model``, ``units``, ``errors``, ``constants``,
  ``display``, ``io``, ``lti``, ``analyses``;
- the physics, in the order of the paper's sections: ``magnets`` (sec. 3),
  ``rotor`` (sec. 2-3), ``axial`` (sec. 4.1), ``control`` (sec. 4.2),
  ``timedomain`` (sec. 5);
- the consumers: ``gates``, ``spec``, ``study``, ``plots``, ``report``, ``cli``.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
