"""ambdesign: design-study tool for rotors on semi-active magnetic bearings.

Layers (one way): spec (YAML + pydantic, units) -> model (frozen SI
dataclasses) -> calculators (pure functions returning frozen result
dataclasses) -> consumers (gates, tables, plots, report, CLI).
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
