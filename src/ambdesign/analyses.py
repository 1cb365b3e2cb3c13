"""The registry of analyses and a lazy, memoised results mapping.

An analysis is a pure calculator entry point ``fn(design, results) -> result``
(a frozen dataclass with ``to_dict()``), named here by a dotted path so that
nothing heavy is imported until an analysis is asked for. ``results`` lets an
analysis use another (the Campbell diagram uses the bearing totals); each is
computed once per design.

Adding an analysis is one line in :data:`ANALYSES`. An analysis that can
evaluate many variants at once also names its batch entry point
``fn(designs, results) -> list of results`` in :data:`BATCHED`; its scalar
entry point is that function on a batch of one, so ``check`` and a study take
the same code path (:func:`compute_batch`).

A design study evaluates a chunk of variants as a *batch group*
(:func:`batch_group`): the variants' results are linked, and the first time
any member asks for a batched analysis it is computed for every member of the
group that lacks it, by one call of the batch entry point. The gates of
``check`` then run per variant on those results, so the analyses a study
computes are exactly those its gates ask for, batched, with no separate list
to keep in step with the gates.
"""

from __future__ import annotations

import importlib
import weakref
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any, Protocol

from ambdesign.model import Design

#: analysis name -> "module:function"; order is the order of the JSON ``results``.
ANALYSES: dict[str, str] = {
    "bearings": "ambdesign.magnets.bearings:analyse",
    "bounds": "ambdesign.rotor.bounds:analyse",
    "rotor_model": "ambdesign.rotor.rigid:analyse",
    "static_stability": "ambdesign.rotor.stability:analyse",
    "campbell": "ambdesign.rotor.campbell:analyse",
    "unbalance": "ambdesign.rotor.unbalance:analyse",
    "runup": "ambdesign.rotor.runup:analyse",
    "bending": "ambdesign.rotor.bending:analyse",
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


#: analysis name -> "module:function" of its batch entry point ``fn(designs, results) -> list``,
#: which stacks the variants' numbers along a leading axis (STYLE.md: batch over a leading axis).
BATCHED: dict[str, str] = {
    "bounds": "ambdesign.rotor.bounds:analyse_batch",
    "rotor_model": "ambdesign.rotor.rigid:analyse_batch",
    "static_stability": "ambdesign.rotor.stability:analyse_batch",
    "campbell": "ambdesign.rotor.campbell:analyse_batch",
    "unbalance": "ambdesign.rotor.unbalance:analyse_batch",
    "frf": "ambdesign.control.frf_data:analyse_batch",
    "runup": "ambdesign.rotor.runup:analyse_batch",
    "actuator": "ambdesign.axial.actuator:analyse_batch",
    "budget": "ambdesign.axial.budget:analyse_batch",
    "plant": "ambdesign.axial.plant:analyse_batch",
    "controller": "ambdesign.control.ltr:analyse_batch",
    "sampled_loop": "ambdesign.control.digital:analyse_batch",
    "robust": "ambdesign.control.robust:analyse_batch",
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
        #: the batch group this member belongs to (:func:`batch_group`), None alone
        self._group: _Group | None = None

    def __getitem__(self, name: str) -> Any:
        if name in self._done:
            return self._done[name]
        if name not in ANALYSES:
            raise KeyError(name)
        if name in self._running:
            raise RuntimeError(f"circular analysis dependency: {' -> '.join([*self._running, name])}")
        group = self._group
        if group is not None and name in BATCHED and name not in group.failed:
            group.compute(name)
            if name in self._done:
                return self._done[name]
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


class _Group:
    """Linked results of a chunk of variants (:func:`batch_group`).

    The group holds its members by weak reference (each member holds the group): no
    reference cycle, so a chunk's results, tens of megabytes of responses and run-ups,
    are freed as soon as the caller drops them, not at the next cyclic collection
    (which let a 10,000-sample study keep three or four chunks alive: 580 MB).
    """

    def __init__(self, members: Sequence[Results]) -> None:
        self.members = [weakref.ref(r) for r in members]
        #: batched analyses whose batch call raised: computed per member from then on
        self.failed: set[str] = set()

    def compute(self, name: str) -> None:
        """Compute batched analysis ``name`` for every member lacking it, in one call.

        When the batch call raises (a variant it cannot take), nothing is
        stored and the analysis is computed per member on demand instead, so
        each member's own error (or result) is what its gates see.
        """
        from ambdesign.errors import CALCULATION

        alive = (ref() for ref in self.members)
        todo = [r for r in alive if r is not None and name not in r._done and name not in r._running]
        if not todo:
            return
        try:
            compute_batch(todo, [name])
        except CALCULATION:
            self.failed.add(name)


def batch_group(designs: Sequence[Design]) -> list[Results]:
    """Lazy results of many designs, linked so that batched analyses run once for all.

    ``batch_group(designs)[i][name]`` is the same value as
    ``Results(designs[i])[name]`` (the batch entry points equal their batch of
    one), but a batched analysis asked of one member is computed for every
    member lacking it by one call of its batch entry point
    (:data:`BATCHED`); unbatched analyses stay per member.
    """
    members = [Results(d) for d in designs]
    group = _Group(members)
    for r in members:
        r._group = group
    return members


def compute_batch(batch: Sequence[Results], names: Iterable[str] | None = None) -> None:
    """Compute the batched analyses of many designs at once, in registry order.

    Each :data:`BATCHED` analysis (of ``names``, default all) missing from a
    member of ``batch`` is computed for all of those members by one call of its
    batch entry point and stored as if computed lazily; the analyses it uses
    come from each member's results as usual. Analyses without a batch entry
    point stay lazy (computed per design when a gate asks).

    Parameters
    ----------
    batch : sequence of Results
        One per design variant.
    names : iterable of str, optional
        Batched analyses to compute (default: every one in :data:`BATCHED`).
    """
    wanted = set(BATCHED if names is None else names) & set(BATCHED)
    for name in ANALYSES:
        if name not in wanted:
            continue
        todo = [r for r in batch if name not in r._done]
        if not todo:
            continue
        module, _, attr = BATCHED[name].partition(":")
        fn = getattr(importlib.import_module(module), attr)
        for r in todo:
            r._running.append(name)
        try:
            out = fn([r.design for r in todo], todo)
        finally:
            for r in todo:
                r._running.pop()
        for r, value in zip(todo, out, strict=True):
            r._done[name] = value
