"""Exact input keys: variants of a batch whose inputs are identical share one result.

A batch entry point (:data:`ambdesign.analyses.BATCHED`) computes one result
per distinct set of inputs and hands the same object to every variant that
reads exactly those inputs. "Exactly" means bit for bit: :func:`input_key`
turns the inputs an analysis reads into a hashable key whose equality is
equality of every array's dtype, shape and bytes and of every float's bits
(``float.hex``, so ``0.0`` and ``-0.0`` differ and a NaN equals a NaN), so
that a dictionary finds the variants to share in one pass rather than by
comparing every pair. A frozen value object of the model (a spec section such
as ``design.controller``) is compared by its own equality, field by field.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable, Sequence
from typing import Any, cast

import numpy as np

from ambdesign.lti import StateSpace


def input_key(value: Any, memo: dict[int, tuple[Hashable, Any]] | None = None) -> Hashable:
    """A hashable key equal for two values exactly when they are bit-identical (module docstring).

    Handles arrays, floats, ints, bools, strings, None, :class:`StateSpace`,
    dataclasses (field by field), tuples, lists and dicts, nested.

    Parameters
    ----------
    value : object
    memo : dict, optional
        Keys already made, by ``id`` of the object: variants of a batch share many
        objects (one controller design, one frequency grid), each keyed once. The
        memo holds each keyed object with its key, so that no ``id`` is reused
        while it lives (a mutable object must not change while its key is held).

    Raises
    ------
    TypeError
        For a value of any other type (a key must not be approximate).
    """
    if value is None or isinstance(value, (bool, int, str)):
        return (type(value).__name__, value)
    if isinstance(value, float):
        return ("f", value.hex())
    if memo is None:
        return _compound_key(value, None)
    hit = memo.get(id(value))
    if hit is None:
        hit = memo[id(value)] = (_compound_key(value, memo), value)
    return hit[0]


def _compound_key(value: Any, memo: dict[int, tuple[Hashable, Any]] | None) -> Hashable:
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        if a.dtype == object:
            return ("o", a.shape, tuple(input_key(v, memo) for v in a.ravel().tolist()))
        return ("a", a.dtype.str, a.shape, a.tobytes())
    if isinstance(value, np.generic):
        return input_key(value.item(), memo) if not isinstance(value, np.floating) else (
            "f", float(value).hex())
    if isinstance(value, StateSpace):
        return ("ss", input_key(value.A, memo), input_key(value.B, memo), input_key(value.C, memo),
                input_key(value.D, memo), input_key(value.dt, memo))
    if isinstance(value, (tuple, list)):
        return (type(value).__name__, tuple(input_key(v, memo) for v in value))
    if isinstance(value, dict):
        return ("d", tuple((input_key(k, memo), input_key(v, memo)) for k, v in value.items()))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        params = getattr(type(value), "__dataclass_params__", None)
        if params is not None and params.frozen and params.eq:
            # a frozen value object of the model (the spec's settings): its own equality, as
            # ltr.analyse_batch always compared them so; validated settings hold no -0.0 or NaN
            try:
                hash(value)
            except TypeError:
                pass
            else:
                return ("eq", type(value).__qualname__, cast("Hashable", value))
        return ("dc", type(value).__qualname__,
                tuple((f.name, input_key(getattr(value, f.name), memo)) for f in dataclasses.fields(value)))
    raise TypeError(f"expected an input of a known kind for an exact key, instead received {type(value)!r}")


def representatives(keys: Sequence[Hashable]) -> tuple[list[int], list[int]]:
    """Index of the first variant with the same key, for each variant, and the distinct ones.

    Returns
    -------
    rep : list of int, length n
        ``rep[i]``: the first ``j <= i`` with ``keys[j] == keys[i]``.
    distinct : list of int
        The ``i`` with ``rep[i] == i``, in order.
    """
    first: dict[Hashable, int] = {}
    rep = [first.setdefault(k, i) for i, k in enumerate(keys)]
    return rep, [i for i, r in enumerate(rep) if r == i]


class BatchKeys:
    """The exact keys of one batch, and what its variants share made once.

    Holds the memo of :func:`input_key` and the analysis frequency grid of each
    distinct ``design.analysis`` setting (:func:`ambdesign.control.lqg.design_frequencies`
    is a function of ``frequency_min``, ``frequency_max`` and ``frequency_points`` alone),
    so that the variants of a study hold one grid object, keyed once. Use one per
    batch call.
    """

    def __init__(self) -> None:
        self.memo: dict[int, tuple[Hashable, Any]] = {}
        self._grids: dict[tuple[str, str, int], Any] = {}

    def key(self, value: Any) -> Hashable:
        """:func:`input_key` of ``value`` with this batch's memo."""
        return input_key(value, self.memo)

    def frequencies(self, design: Any) -> Any:
        """The design's analysis grid [Hz], one array per distinct setting."""
        from ambdesign.control.lqg import design_frequencies

        a = design.analysis
        k = (float(a.frequency_min).hex(), float(a.frequency_max).hex(), int(a.frequency_points))
        grid = self._grids.get(k)
        if grid is None:
            grid = self._grids[k] = design_frequencies(design)
        return grid
