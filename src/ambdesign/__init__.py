"""ambdesign: design-study tool for rotors on semi-active magnetic bearings.

Layers (one way): spec (YAML + pydantic, units) -> model (frozen SI
dataclasses) -> calculators (pure functions returning frozen result
dataclasses) -> consumers (gates, tables, plots, report, API, CLI).

The packages, in import order (each imports only the ground floor and the
packages before it; ``tests/test_architecture.py`` holds the same list):

- the ground floor: ``model``, ``units``, ``errors``, ``constants``,
  ``display``, ``io``, ``lti``, ``analyses``;
- the readers of measured data files: ``measured``;
- the physics, in the order of the paper's sections: ``magnets`` (sec. 3),
  ``rotor`` (sec. 2-3), ``axial`` (sec. 4.1), ``control`` (sec. 4.2),
  ``timedomain`` (sec. 5);
- the consumers: ``gates``, ``spec``, ``study``, ``plots``, ``report``, ``api``, ``cli``.

The public API (docs/api.md) is :mod:`ambdesign.api`, re-exported here on
first use (module ``__getattr__``), so ``import ambdesign`` stays light::

    design = ambdesign.load("configs/fan.yaml")
    outcome = ambdesign.check(design)
    plant = ambdesign.plant(design).to_control()
    ctrl = ambdesign.controller(design).to_control()
"""

from typing import Any

__version__ = "0.1.0"

#: the public API, defined in ambdesign.api
_API = ("Controller", "Plant", "bundled_spec", "check", "controller", "load", "plant", "results")

__all__ = [
    "Controller",
    "Plant",
    "__version__",
    "bundled_spec",
    "check",
    "controller",
    "load",
    "plant",
    "results",
]


def __getattr__(name: str) -> Any:
    if name in _API:
        from ambdesign import api

        return getattr(api, name)
    raise AttributeError(f"module 'ambdesign' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_API])
