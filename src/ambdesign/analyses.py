"""The registry of analyses and a lazy, memoised results mapping.

An analysis is a pure calculator entry point ``fn(design, results) -> result``
(a frozen dataclass with ``to_dict()``), named here by a dotted path so that
nothing heavy is imported until an analysis is asked for. ``results`` lets an
analysis use another (the Campbell diagram uses the bearing totals); each is
computed once per design.

Adding an analysis is one line in :data:`ANALYSES`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, Mapping
from typing import Any, Protocol

from ambdesign.model import Design

#: analysis name -> "module:function"; order is the order of the JSON ``results``.
ANALYSES: dict[str, str] = {
    "bearings": "ambdesign.magnets.bearings:analyse",
    "bounds": "ambdesign.rotor.bounds:analyse",
    "static_stability": "ambdesign.rotor.stability:analyse",
    "campbell": "ambdesign.rotor.campbell:analyse",
    "unbalance": "ambdesign.rotor.unbalance:analyse",
    "runup": "ambdesign.rotor.runup:analyse",
    "actuator": "ambdesign.axial.actuator:analyse",
    "budget": "ambdesign.axial.budget:analyse",
    "plant": "ambdesign.axial.plant:analyse",
    "actuator_fit": "ambdesign.axial.actuator_data:analyse_fit",
    "frf": "ambdesign.control.frf_data:analyse",
    "controller": "ambdesign.control.ltr:analyse",
    "sampled_loop": "ambdesign.control.digital:analyse",
    "robust": "ambdesign.control.robust:analyse",
    "bandwidth_sweep": "ambdesign.control.robust:analyse_sweep",
    "liftoff": "ambdesign.timedomain.liftoff:analyse",
    "disturbance": "ambdesign.timedomain.disturbance:analyse",
}


class Result(Protocol):
    """What every analysis returns."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict, SI values."""
        ...


class Results(Mapping[str, Any]):
    """Lazily computed analysis results of one design.

    ``results["campbell"]`` computes the analysis on first access (and those it
    depends on), then keeps it.
    """

    def __init__(self, design: Design, *, overrides: Mapping[str, Any] | None = None) -> None:
        self.design = design
        self._done: dict[str, Any] = dict(overrides or {})
        self._running: list[str] = []

    def __getitem__(self, name: str) -> Any:
        if name in self._done:
            return self._done[name]
        if name not in ANALYSES:
            raise KeyError(name)
        if name in self._running:
            raise RuntimeError(f"circular analysis dependency: {' -> '.join([*self._running, name])}")
        self._running.append(name)
        try:
            fn = resolve(name)
            self._done[name] = fn(self.design, self)
        finally:
            self._running.pop()
        return self._done[name]

    def __iter__(self) -> Iterator[str]:
        return iter(k for k in ANALYSES if k in self._done)

    def __len__(self) -> int:
        return sum(1 for k in ANALYSES if k in self._done)

    def computed(self) -> dict[str, Any]:
        """The analyses computed so far, in registry order."""
        return {k: self._done[k] for k in ANALYSES if k in self._done}


def resolve(name: str) -> Callable[[Design, Results], Any]:
    """Import and return the entry point of analysis ``name``."""
    module, _, attr = ANALYSES[name].partition(":")
    fn: Callable[[Design, Results], Any] = getattr(importlib.import_module(module), attr)
    return fn
