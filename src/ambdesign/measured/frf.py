"""Measured plant frequency responses: CSV with units, UFF dataset 58 and MATLAB files.

Whatever the format, the result is a :class:`MeasuredFrf`: strictly
increasing frequencies [Hz] and the complex response, position per coil
current [m/A], with what was understood of the file (its units, the points a
coherence threshold removed) for the one-line summary the commands print.

CSV (``.csv``, ``.txt`` and any other suffix) is read by :func:`parse_frf`:

- a header row names the columns in any order, each ``name [unit]``:
  ``frequency`` (Hz, rad/s, rpm, kHz, ...), the response as ``real`` and
  ``imag`` (a receptance unit: ``m/A``, ``um/A``, ``mm/A``, ...) or as
  ``magnitude`` (a receptance unit, or ``dB`` re 1 m/A unless the cell says
  ``[dB re 1 um/A]``) with ``phase`` (``deg`` or ``rad``, wrapped or
  unwrapped), and optionally ``coherence [-]``;
- the two layouts ambdesign itself writes keep working without brackets:
  ``frequency_hz,magnitude,phase_deg`` and ``frequency_hz,real,imag`` (m/A);
- ``#`` starts a comment line.

A table with no units (other than those two layouts) is an error that says
what to add: a unit is never guessed. Points whose coherence is below the
threshold (``coherence_min``, default :data:`COHERENCE_MIN`) are left out
and counted. The other formats are in :mod:`ambdesign.measured.uff` and
:mod:`ambdesign.measured.mat`.

Every problem is a :class:`~ambdesign.errors.DataError` naming ``file:line``
(or the file and the variable); messages quote at most a short escaped
excerpt (none when the file lies outside the spec's folder). Reading is
bounded: a regular file of at most :data:`MAX_BYTES`, lines of at most
:data:`MAX_LINE_CHARS` characters, at most :data:`MAX_POINTS` points
(docs/security.md).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.measured.columns import Unit, located, split_cell, unit_factor
from ambdesign.measured.response import (
    COHERENCE_MIN,
    HIDDEN,
    MAX_BYTES,
    MAX_LINE_CHARS,
    MAX_POINTS,
    FrfFormat,
    MeasuredFrf,
    empty,
    finish,
    quoter,
)

__all__ = [
    "COHERENCE_MIN",
    "HIDDEN",
    "LAYOUTS",
    "MAX_BYTES",
    "MAX_LINE_CHARS",
    "MAX_POINTS",
    "FrfFormat",
    "MeasuredFrf",
    "empty",
    "file_format",
    "finish",
    "format_frf",
    "parse_frf",
    "quoter",
    "read_frf",
]


LAYOUTS: dict[str, tuple[str, str, str]] = {
    "magnitude-phase": ("frequency_hz", "magnitude", "phase_deg"),
    "real-imag": ("frequency_hz", "real", "imag"),
}

#: accepted column names (first entry: the name used in summaries and messages)
_NAMES: dict[str, tuple[str, ...]] = {
    "frequency": ("frequency", "freq", "f"),
    "real": ("real", "re"),
    "imag": ("imag", "imaginary", "im"),
    "magnitude": ("magnitude", "mag", "amplitude", "abs"),
    "phase": ("phase", "arg"),
    "coherence": ("coherence", "coh"),
}
#: names that carry their unit, as ambdesign wrote them
_UNIT_IN_NAME: dict[str, tuple[str, str]] = {
    "frequency_hz": ("frequency", "Hz"),
    "phase_deg": ("phase", "deg"),
    "phase_rad": ("phase", "rad"),
}
_KIND = {
    "frequency": "frequency",
    "real": "receptance",
    "imag": "receptance",
    "magnitude": "receptance",
    "phase": "angle",
    "coherence": "dimensionless",
}
#: the header cells a message offers as an example
EXAMPLE = "'frequency [Hz], magnitude [dB re 1 m/A], phase [deg]' or 'frequency [Hz], real [m/A], imag [m/A]'"


def _columns(cells: list[str], name: str, line: int, q: Any) -> tuple[list[str], list[Unit | None], bool]:
    """Canonical column names, their units (None: no unit) and whether the layout is a legacy one."""
    lowered = tuple(c.strip().lower() for c in cells)
    for layout in LAYOUTS.values():
        if lowered == layout:
            legacy_names = ["frequency", *("phase" if n == "phase_deg" else n for n in layout[1:])]
            second = Unit("deg", math.pi / 180) if legacy_names[2] == "phase" else Unit("m/A", 1.0)
            return legacy_names, [Unit("Hz", 1.0), Unit("m/A", 1.0), second], True
    names: list[str] = []
    units: list[Unit | None] = []
    for cell in cells:
        try:
            raw, unit_text = split_cell(cell)
        except ValueError:
            raise located(
                name, line, f"expected header cells 'name [unit]', e.g. {EXAMPLE}, instead received {q(cell)}"
            ) from None
        if raw in _UNIT_IN_NAME and unit_text is None:
            canon, unit_text = _UNIT_IN_NAME[raw]
        else:
            canon = next((k for k, v in _NAMES.items() if raw in v), "")
        if not canon:
            raise located(
                name,
                line,
                f"expected columns named frequency, real, imag, magnitude, phase or "
                f"coherence, instead received {q(cell)}",
            )
        if canon in names:
            raise located(name, line, f"expected each column once, instead received {canon!r} twice")
        unit: Unit | None = None
        if unit_text is not None:
            try:
                unit = unit_factor(unit_text, _KIND[canon], decibel=canon == "magnitude")
            except ValueError as exc:
                raise located(name, line, f"column {canon!r}: {exc}") from None
        names.append(canon)
        units.append(unit)
    return names, units, False


def parse_frf(
    text: str, *, name: str = "<frf>", quote: bool = True, coherence_min: float = COHERENCE_MIN
) -> MeasuredFrf:
    """Parse the CSV text of a measured frequency response (units in the header).

    Parameters
    ----------
    text : str
        File contents.
    name : str
        File name used in messages.
    quote : bool
        Whether messages may quote short excerpts of the content.
    coherence_min : float
        Points whose coherence is below this are left out (only with a coherence column).

    Returns
    -------
    MeasuredFrf

    Raises
    ------
    DataError
        ``name:line: expected ..., instead received ...``.
    """
    from ambdesign.io import csv_records

    q = quoter(quote)
    header_lines, records = csv_records(text, name, max_records=MAX_POINTS + 1, max_line_chars=MAX_LINE_CHARS)
    if not records:
        raise located(
            name,
            0,
            f"expected a header row naming the columns with their units, e.g. {EXAMPLE}, "
            "instead received no data lines",
        )
    header_line, cells = records[0]
    names, units, _legacy = _columns(cells, name, header_line, q)
    have = set(names)
    if "frequency" not in have:
        raise located(
            name,
            header_line,
            f"expected a frequency column, e.g. 'frequency [Hz]', instead "
            f"received the columns {q(','.join(cells))}",
        )
    if {"real", "imag"} <= have:
        layout: FrfFormat = "real-imag"
        parts = ("real", "imag")
    elif "magnitude" in have and "phase" in have:
        layout = "magnitude-phase"
        parts = ("magnitude", "phase")
    else:
        raise located(
            name,
            header_line,
            "expected the response as 'real' and 'imag' columns or as "
            "'magnitude' and 'phase' columns, instead received the columns "
            f"{q(','.join(cells))}",
        )
    extra = have - {"frequency", *parts, "coherence"}
    if extra:
        raise located(
            name,
            header_line,
            f"expected either real/imag or magnitude/phase, instead received "
            f"both kinds of columns ({', '.join(sorted(extra))} as well)",
        )
    missing = [n for n, u in zip(names, units, strict=True) if u is None]
    if missing:
        raise located(
            name,
            header_line,
            f"expected a unit in brackets for every column, e.g. {EXAMPLE} "
            f"(a unit is never guessed), instead received none for "
            f"{', '.join(missing)}",
        )
    rows = records[1:]
    if len(rows) < 2:
        raise located(name, 0, f"expected at least 2 data rows, instead received {len(rows)}")
    values = np.empty((len(rows), len(names)))
    for i, (lineno, row) in enumerate(rows):
        if len(row) != len(names):
            raise located(
                name,
                lineno,
                f"expected {len(names)} comma-separated values, instead received "
                f"{len(row)}: {q(','.join(row))}",
            )
        for j, cell in enumerate(row):
            try:
                v = float(cell)
            except ValueError:
                raise located(
                    name, lineno, f"expected a number in column {names[j]!r}, instead received {q(cell)}"
                ) from None
            if not math.isfinite(v):
                raise located(
                    name,
                    lineno,
                    f"expected a finite number in column {names[j]!r}, instead received {q(cell)}",
                )
            values[i, j] = v
    col = {n: values[:, j] for j, n in enumerate(names)}
    unit = {n: u for n, u in zip(names, units, strict=True) if u is not None}
    lines = np.array([ln for ln, _ in rows])
    frequency = col["frequency"] * unit["frequency"].factor
    if layout == "real-imag":
        response = col["real"] * unit["real"].factor + 1j * col["imag"] * unit["imag"].factor
    else:
        mag_unit = unit["magnitude"]
        if mag_unit.decibel:
            magnitude = mag_unit.factor * 10.0 ** (col["magnitude"] / 20.0)
        else:
            bad = np.flatnonzero(col["magnitude"] < 0)
            if bad.size:
                k = int(bad[0])
                raise located(
                    name,
                    int(lines[k]),
                    f"expected a magnitude >= 0, instead received {q(rows[k][1][names.index('magnitude')])}",
                )
            magnitude = col["magnitude"] * mag_unit.factor
        response = magnitude * np.exp(1j * col["phase"] * unit["phase"].factor)
    coherence = col.get("coherence")
    shown = tuple(f"{n} [{unit[n].text}]" for n in names)
    return finish(
        name,
        layout,
        frequency,
        response,
        coherence,
        lines=lines,
        header=tuple(header_lines),
        units=shown,
        coherence_min=coherence_min,
        quote=quote,
    )


def read_frf(
    path: str | Path,
    *,
    quote: bool = True,
    options: Any = None,
) -> MeasuredFrf:
    """Read a measured frequency response in any supported format (bounded, regular files only).

    Parameters
    ----------
    path : str or Path
        The file.
    quote : bool
        Whether messages may quote short excerpts of the content.
    options : ambdesign.model.FrfFile or None
        How to read it (format, variable names, units, coherence threshold);
        None: by the file's suffix with the defaults.
    """
    from ambdesign.io import read_limited, read_text_limited

    p = Path(path)
    fmt = file_format(p, None if options is None else options.format)
    threshold = COHERENCE_MIN if options is None else options.coherence_min
    if fmt == "mat":
        from ambdesign.measured import mat

        if options is None or options.frequency is None or options.response is None:
            raise located(
                str(p),
                0,
                "expected measured.frf as a mapping naming the MATLAB variables and "
                "their units, {file, frequency, frequency_unit, response, "
                "response_unit}, instead received only the file name",
            )
        data = read_limited(p, limit=MAX_BYTES, what="MATLAB file")
        return mat.frf_from_mat(data, name=str(p), options=options, quote=quote)
    if fmt == "uff58":
        from ambdesign.measured import uff

        data = read_limited(p, limit=MAX_BYTES, what="UFF file")
        return uff.frf_from_uff(data, name=str(p), options=options, quote=quote)
    text = read_text_limited(p, limit=MAX_BYTES, what="frequency-response CSV file")
    return parse_frf(text, name=str(p), quote=quote, coherence_min=threshold)


#: file suffixes of the formats other than CSV
SUFFIXES: dict[str, str] = {".mat": "mat", ".uff": "uff58", ".unv": "uff58", ".uf": "uff58"}


def file_format(path: Path, given: str | None) -> str:
    """``csv``, ``uff58`` or ``mat``: as given, else by the file's suffix (CSV for any other)."""
    if given is not None and given != "auto":
        return given
    return SUFFIXES.get(path.suffix.lower(), "csv")


def format_frf(
    frequency: NDArray[np.float64],
    response: NDArray[np.complex128],
    *,
    layout: Literal["magnitude-phase", "real-imag"] = "magnitude-phase",
    header: tuple[str, ...] = (),
) -> str:
    """CSV text of a frequency response in the legacy layout (the inverse of :func:`parse_frf`).

    Values are written with 10 significant digits.
    """
    lines = [f"# {h}" if h else "#" for h in header]
    lines.append(",".join(LAYOUTS[layout]))
    for f, g in zip(frequency, response, strict=True):
        if layout == "magnitude-phase":
            a, b = abs(g), math.degrees(math.atan2(g.imag, g.real))
        else:
            a, b = g.real, g.imag
        lines.append(f"{f:.10g},{a:.10g},{b:.10g}")
    return "\n".join(lines) + "\n"
