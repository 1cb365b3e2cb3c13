"""Universal File Format dataset 58: a function at a nodal degree of freedom, as analysers write it.

Dataset 58 is the exchange format of modal and vibration analysers
(I-DEAS Universal File Format, dataset 58 "Function at Nodal DOF"; SDRC 1993,
as documented by Siemens). A frequency response function is function type 4
(record 6, field 1) with a complex ordinate; its abscissa is frequency
(specific data type 18). pyuff reads it, ASCII or binary.

Units come from the record's unit labels (abscissa, ordinate numerator and
denominator, e.g. ``Hz``, ``m`` and ``A``), read by the spec's unit grammar,
or from the spec (``frequency_unit``, ``response_unit``), which take
precedence; a record with neither is an error that says what to add.
A file with several functions needs ``record`` (the 1-based index of the
dataset 58 to read).

pyuff reads from a path, so the bytes already read and checked (confined,
regular, at most :data:`ambdesign.measured.response.MAX_BYTES`) are written to a
private temporary file for it: it never opens the user's path itself.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any

import numpy as np

from ambdesign.errors import DataError
from ambdesign.measured.columns import located, unit_factor

#: function type of a frequency response function (record 6, field 1)
FRF_FUNCTION_TYPE = 4


def read_datasets(data: bytes, *, name: str) -> list[dict[str, Any]]:
    """Every dataset 58 of a UFF file's bytes, as pyuff's dictionaries.

    Raises
    ------
    DataError
        Not a file pyuff can read, or no dataset 58 in it.
    """
    import pyuff

    fd, tmp = tempfile.mkstemp(suffix=".uff", prefix="ambdesign-")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        try:
            reader = pyuff.UFF(tmp)
            types = list(np.atleast_1d(reader.get_set_types()))
            picked = [i for i, t in enumerate(types) if int(t) == 58]
            sets = [reader.read_sets(i) for i in picked]
        # pyuff raises the base Exception for any malformed file (pyuff.py, read_sets/_refresh),
        # so nothing narrower catches it; it is turned into a located error, not swallowed
        except Exception as exc:
            raise located(
                name,
                0,
                "expected a Universal File Format file with a dataset 58, instead "
                f"received a file pyuff cannot read ({type(exc).__name__})",
            ) from None
    finally:
        os.unlink(tmp)
    if not sets:
        raise located(
            name,
            0,
            "expected a Universal File Format file with a dataset 58 (function at nodal "
            "DOF), instead received none",
        )
    return sets


def _label(dset: dict[str, Any], key: str) -> str:
    value = dset.get(key, "")
    text = value.decode("ascii", "replace") if isinstance(value, bytes) else str(value)
    return text.strip()


def frf_from_uff(data: bytes, *, name: str, options: Any, quote: bool) -> Any:
    """A :class:`~ambdesign.measured.response.MeasuredFrf` from a dataset 58 of a UFF file."""
    from ambdesign.measured.response import COHERENCE_MIN, MAX_POINTS, finish

    sets = read_datasets(data, name=name)
    record = None if options is None else options.record
    if record is None:
        if len(sets) > 1:
            raise located(
                name,
                0,
                f"expected one dataset 58, or measured.frf.record naming one, instead received {len(sets)}",
            )
        dset = sets[0]
        record = 1
    else:
        if not 1 <= record <= len(sets):
            raise located(
                name, 0, f"expected measured.frf.record from 1 to {len(sets)}, instead received {record}"
            )
        dset = sets[record - 1]
    where = f"dataset 58 no. {record}"
    func_type = dset.get("func_type")
    if func_type != FRF_FUNCTION_TYPE:
        raise located(
            name,
            0,
            f"{where}: expected a frequency response function (function type 4), "
            f"instead received function type {func_type!r}",
        )
    x = np.asarray(dset.get("x", ()), float).ravel()
    h = np.asarray(dset.get("data", ()))
    if h.size > MAX_POINTS or x.size > MAX_POINTS:
        raise located(
            name, 0, f"{where}: expected at most {MAX_POINTS:,} points, instead received {h.size:,}"
        )
    if not np.iscomplexobj(h):
        raise located(
            name,
            0,
            f"{where}: expected complex ordinates (a frequency response), instead received real values",
        )
    h = h.ravel()
    if x.size != h.size:
        raise located(
            name,
            0,
            f"{where}: expected as many abscissae as ordinates, instead received {x.size:,} and {h.size:,}",
        )
    f_text = (
        options.frequency_unit
        if options is not None and options.frequency_unit
        else _label(dset, "abscissa_axis_units_lab")
    )
    num, den = _label(dset, "ordinate_axis_units_lab"), _label(dset, "orddenom_axis_units_lab")
    r_text = (
        options.response_unit
        if options is not None and options.response_unit
        else (f"{num}/{den}" if num and den else "")
    )
    if not f_text:
        raise located(
            name,
            0,
            f"{where}: expected an abscissa unit label (e.g. Hz) or "
            "measured.frf.frequency_unit, instead received neither",
        )
    if not r_text:
        raise located(
            name,
            0,
            f"{where}: expected ordinate unit labels (e.g. m over A) or "
            "measured.frf.response_unit, instead received neither",
        )
    try:
        fu = unit_factor(f_text, "frequency")
        ru = unit_factor(r_text, "receptance")
    except ValueError as exc:
        raise DataError(f"{name}: {where}: {exc}") from None
    header = tuple(t for t in (_label(dset, f"id{i}") for i in range(1, 6)) if t)
    threshold = COHERENCE_MIN if options is None else options.coherence_min
    return finish(
        name,
        "uff58",
        x * fu.factor,
        h.astype(complex) * ru.factor,
        None,
        lines=None,
        header=header,
        units=(f"frequency [{fu.text}]", f"response [{ru.text}]"),
        coherence_min=threshold,
        quote=quote,
        where=f"{where}, point",
    )
