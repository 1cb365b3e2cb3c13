"""MATLAB ``.mat`` files (version 4 to 7, as ``scipy.io.loadmat`` reads them).

A ``.mat`` file has no column units, so the spec names the variables and
gives their units (``frf: {file: rig.mat, frequency: f, frequency_unit: Hz,
response: H, response_unit: m/A}``, ``H`` complex); nothing is guessed.

Reading is bounded twice: the file itself (:func:`ambdesign.io.read_limited`,
at most :data:`ambdesign.measured.response.MAX_BYTES`), and each variable's
declared size, read from its header with ``scipy.io.whosmat`` before any data
are decompressed, so a small compressed file cannot claim a huge array. Only
the named variables are loaded. MATLAB 7.3 files are HDF5 files, which
``loadmat`` does not read: the message says to save with ``-v7``.

References
----------
The MathWorks, *MAT-File Format*, version 7 (2019); SciPy, ``scipy.io.loadmat``.
"""

from __future__ import annotations

import io
import math
import zlib
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DataError
from ambdesign.measured.columns import located, unit_factor

#: errors scipy.io raises on a malformed or truncated file
_READ_ERRORS = (
    ValueError,
    TypeError,
    KeyError,
    IndexError,
    OSError,
    EOFError,
    OverflowError,
    NotImplementedError,
    UnicodeDecodeError,
    zlib.error,
    AttributeError,
)


def load_variables(
    data: bytes, names: Sequence[str], *, name: str, max_points: int
) -> dict[str, NDArray[Any]]:
    """The named numeric variables of a MAT file's bytes, each flattened.

    Raises
    ------
    DataError
        Not a MAT file this reader supports, a variable missing, not numeric, or larger
        than ``max_points``.
    """
    import scipy.io

    try:
        listed = scipy.io.whosmat(io.BytesIO(data))
    except NotImplementedError:
        raise located(
            name,
            0,
            "expected a MATLAB file of version 4 to 7, instead received a version 7.3 "
            "(HDF5) file: save it with save(..., '-v7')",
        ) from None
    except _READ_ERRORS as exc:
        raise located(
            name,
            0,
            f"expected a MATLAB .mat file, instead received a file scipy.io cannot read "
            f"({type(exc).__name__})",
        ) from None
    declared = {str(v[0]): (tuple(int(d) for d in v[1]), str(v[2])) for v in listed}
    for var in names:
        if var not in declared:
            found = ", ".join(sorted(declared)[:10]) or "none"
            raise located(name, 0, f"expected a variable {var!r}, instead received the variables {found}")
        shape, cls = declared[var]
        if cls not in (
            "double",
            "single",
            "int8",
            "int16",
            "int32",
            "int64",
            "uint8",
            "uint16",
            "uint32",
            "uint64",
        ):
            raise located(name, 0, f"expected variable {var!r} to be numeric, instead received a {cls}")
        size = math.prod(shape)
        if size > max_points:
            raise located(
                name,
                0,
                f"expected variable {var!r} of at most {max_points:,} values, instead "
                f"received {size:,} ({'x'.join(map(str, shape))})",
            )
    try:
        loaded = scipy.io.loadmat(io.BytesIO(data), variable_names=list(names))
    except _READ_ERRORS as exc:
        raise located(
            name,
            0,
            f"expected a readable MATLAB .mat file, instead received one scipy.io cannot "
            f"read ({type(exc).__name__})",
        ) from None
    out: dict[str, NDArray[Any]] = {}
    for var in names:
        value = np.asarray(loaded[var])
        if not np.issubdtype(value.dtype, np.number):
            raise located(name, 0, f"expected variable {var!r} to be numeric, instead received {value.dtype}")
        if min(value.shape, default=1) > 1:
            raise located(
                name,
                0,
                f"expected variable {var!r} to be a vector, instead received a "
                f"{'x'.join(map(str, value.shape))} array",
            )
        out[var] = value.ravel()
    return out


def frf_from_mat(data: bytes, *, name: str, options: Any, quote: bool) -> Any:
    """A :class:`~ambdesign.measured.response.MeasuredFrf` from the named variables of a MAT file.

    ``options`` (an :class:`ambdesign.model.FrfFile`) names the frequency and
    complex response variables, their units, and optionally a coherence variable.
    """
    from ambdesign.measured.response import MAX_POINTS, finish

    names = [options.frequency, options.response]
    if options.coherence is not None:
        names.append(options.coherence)
    for var, unit_field in ((options.frequency, "frequency_unit"), (options.response, "response_unit")):
        if getattr(options, unit_field) is None:
            raise located(
                name,
                0,
                f"expected measured.frf.{unit_field} for variable {var!r} (a .mat file "
                "carries no units), instead received none",
            )
    values = load_variables(data, names, name=name, max_points=MAX_POINTS)
    f, h = values[options.frequency], values[options.response]
    if f.size != h.size:
        raise located(
            name,
            0,
            f"expected {options.frequency!r} and {options.response!r} of the same length, "
            f"instead received {f.size:,} and {h.size:,}",
        )
    if np.iscomplexobj(f):
        raise located(
            name,
            0,
            f"expected a real frequency variable {options.frequency!r}, instead received complex values",
        )
    if not np.iscomplexobj(h):
        raise located(
            name,
            0,
            f"expected a complex response variable {options.response!r} (magnitude and "
            "phase together), instead received real values",
        )
    try:
        fu = unit_factor(options.frequency_unit, "frequency")
        ru = unit_factor(options.response_unit, "receptance")
    except ValueError as exc:  # validated with the spec; kept for API callers
        raise DataError(f"{name}: {exc}") from None
    coherence = None
    if options.coherence is not None:
        coherence = np.asarray(values[options.coherence], float)
        if coherence.size != f.size:
            raise located(
                name,
                0,
                f"expected coherence {options.coherence!r} of the same length as "
                f"{options.frequency!r}, instead received {coherence.size:,}",
            )
    units = [f"{options.frequency} [{fu.text}]", f"{options.response} [{ru.text}]"]
    if options.coherence is not None:
        units.append(f"{options.coherence} [-]")
    return finish(
        name,
        "mat",
        np.asarray(f, float) * fu.factor,
        np.asarray(h, complex) * ru.factor,
        coherence,
        lines=None,
        header=(),
        units=tuple(units),
        coherence_min=options.coherence_min,
        quote=quote,
        where="element",
    )
