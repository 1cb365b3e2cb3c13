"""Reading measured frequency responses (CSV) at the edge of the package.

Two column layouts are accepted, named by a header row (``#`` starts a
comment line, e.g. a description of how the data were made):

- ``frequency_hz, magnitude, phase_deg``: magnitude [m/A], phase [deg];
- ``frequency_hz, real, imag``: real and imaginary parts [m/A].

Every problem is a :class:`~ambdesign.errors.DataError` naming
``file:line``; a message quotes at most a short escaped excerpt of the file
(none when the file lies outside the spec's folder). Reading is bounded:
a regular file of at most :data:`MAX_BYTES`, lines of at most
:data:`MAX_LINE_CHARS` characters and at most :data:`MAX_POINTS` rows
(docs/security.md). The analysis ``frf`` (the measured response of
``design.measured.frf``) lives here too, so that calculators never touch
files.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DataError

FrfFormat = Literal["magnitude-phase", "real-imag"]

#: largest FRF file read [bytes]
MAX_BYTES = 10_000_000
#: most data rows (a 100,000-point response is ten times a dense analyser sweep)
MAX_POINTS = 100_000
#: longest line [characters]
MAX_LINE_CHARS = 1_000

#: what a message shows instead of file content it may not quote
HIDDEN = "(content not shown: the file lies outside the spec's folder)"

LAYOUTS: dict[FrfFormat, tuple[str, str, str]] = {
    "magnitude-phase": ("frequency_hz", "magnitude", "phase_deg"),
    "real-imag": ("frequency_hz", "real", "imag"),
}


@dataclass(frozen=True, eq=False)
class MeasuredFrf:
    """A measured plant frequency response.

    Attributes
    ----------
    path : str or None
        File read (None when the design names no measured response).
    format : {"magnitude-phase", "real-imag"} or None
        Column layout of the file.
    frequency : ndarray, shape (k,)
        Strictly increasing frequencies [Hz].
    response : ndarray, shape (k,)
        Complex response, position per coil current [m/A].
    header : tuple of str
        The comment lines of the file (without ``#``).
    """

    path: str | None
    format: FrfFormat | None
    frequency: NDArray[Any] = field(repr=False)
    response: NDArray[Any] = field(repr=False)
    header: tuple[str, ...] = ()

    @property
    def available(self) -> bool:
        """Whether measured data are present."""
        return self.path is not None and self.frequency.size > 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the data stay in the file; its name only, so the JSON does not
        depend on where the spec lives)."""
        from pathlib import Path

        f = self.frequency
        return {
            "path": None if self.path is None else Path(self.path).name,
            "format": self.format,
            "points": int(f.size),
            "frequency_min": float(f[0]) if f.size else None,
            "frequency_max": float(f[-1]) if f.size else None,
        }


def parse_frf(text: str, *, name: str = "<frf>", quote: bool = True) -> MeasuredFrf:
    """Parse the CSV text of a measured frequency response.

    Parameters
    ----------
    text : str
        File contents.
    name : str
        File name used in messages.
    quote : bool
        Whether messages may quote short excerpts of the content.

    Returns
    -------
    MeasuredFrf

    Raises
    ------
    DataError
        ``name:line: expected ..., instead received ...``.
    """
    from ambdesign.io import csv_records, excerpt

    def q(value: str) -> str:
        return excerpt(value) if quote else HIDDEN

    header_lines, records = csv_records(text, name, max_records=MAX_POINTS + 1, max_line_chars=MAX_LINE_CHARS)
    columns: list[str] | None = [c.lower() for c in records[0][1]] if records else None
    header_line = records[0][0] if records else 0
    rows = records[1:]
    if columns is None:
        raise DataError(
            f"{name}: expected a header row 'frequency_hz,magnitude,phase_deg' or "
            "'frequency_hz,real,imag', instead received no data lines"
        )
    layout: FrfFormat | None = None
    for key, names in LAYOUTS.items():
        if tuple(columns) == names:
            layout = key
    if layout is None:
        raise DataError(
            f"{name}:{header_line}: expected the columns 'frequency_hz,magnitude,phase_deg' or "
            f"'frequency_hz,real,imag', instead received {q(','.join(columns))}"
        )
    if len(rows) < 2:
        raise DataError(f"{name}: expected at least 2 data rows, instead received {len(rows)}")
    values = np.empty((len(rows), 3))
    for i, (lineno, cells) in enumerate(rows):
        if len(cells) != 3:
            raise DataError(
                f"{name}:{lineno}: expected 3 comma-separated values, instead received "
                f"{len(cells)}: {q(','.join(cells))}"
            )
        for j, cell in enumerate(cells):
            try:
                v = float(cell)
            except ValueError:
                raise DataError(
                    f"{name}:{lineno}: expected a number in column {columns[j]!r}, "
                    f"instead received {q(cell)}"
                ) from None
            if not math.isfinite(v):
                raise DataError(
                    f"{name}:{lineno}: expected a finite number in column {columns[j]!r}, "
                    f"instead received {q(cell)}"
                )
            values[i, j] = v
        if values[i, 0] <= 0:
            raise DataError(
                f"{name}:{lineno}: expected a positive frequency_hz, instead received {q(cells[0])}"
            )
        if i and values[i, 0] <= values[i - 1, 0]:
            raise DataError(
                f"{name}:{lineno}: expected frequency_hz increasing (after "
                f"{values[i - 1, 0]:g}), instead received {q(cells[0])}"
            )
        if layout == "magnitude-phase" and values[i, 1] < 0:
            raise DataError(
                f"{name}:{lineno}: expected a magnitude >= 0 [m/A], instead received {q(cells[1])}"
            )
    if layout == "magnitude-phase":
        response = values[:, 1] * np.exp(1j * np.radians(values[:, 2]))
    else:
        response = values[:, 1] + 1j * values[:, 2]
    return MeasuredFrf(name, layout, values[:, 0].copy(), response, tuple(header_lines))


def read_frf(path: str | Path, *, quote: bool = True) -> MeasuredFrf:
    """Read a measured frequency response CSV (see :func:`parse_frf`; bounded, regular files only)."""
    from ambdesign.io import read_text_limited

    p = Path(path)
    text = read_text_limited(p, limit=MAX_BYTES, what="frequency-response CSV file")
    return parse_frf(text, name=str(p), quote=quote)


def format_frf(
    frequency: NDArray[np.float64],
    response: NDArray[np.complex128],
    *,
    layout: FrfFormat = "magnitude-phase",
    header: tuple[str, ...] = (),
) -> str:
    """CSV text of a frequency response (the inverse of :func:`parse_frf`).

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


def empty() -> MeasuredFrf:
    """No measured response."""
    return MeasuredFrf(None, None, np.zeros(0), np.zeros(0, complex))


def analyse(design: Any, results: Any) -> MeasuredFrf:
    """Analysis ``frf``: the measured response named by ``design.measured.frf`` (or none)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Any], results: Sequence[Any]) -> list[MeasuredFrf]:
    """Batch entry point ``frf``: each distinct file read and parsed once, shared by its variants.

    Variants share a result when they name the same path (as written, which the
    result and its messages carry), with the same quoting permission, and the
    file's status (device, inode, size, modification time) is the same when each
    is reached: a study's variants all name the spec's file. Anything else
    (no status, or a changed one) is read as alone, so every error is the
    scalar path's own.
    """
    out: list[MeasuredFrf] = []
    done: dict[tuple[Any, ...], MeasuredFrf] = {}
    none: MeasuredFrf | None = None
    for design in designs:
        path = design.measured.frf
        if path is None:
            none = empty() if none is None else none
            out.append(none)
            continue
        quote = design.measured.quote_content
        key = _file_key(path, quote)
        hit = None if key is None else done.get(key)
        if hit is None:
            hit = read_frf(path, quote=quote)
            if key is not None:
                done[key] = hit
        out.append(hit)
    return out


def _file_key(path: str | Path, quote: bool) -> tuple[Any, ...] | None:
    """What makes two reads of ``path`` the same read (None: not a regular file, read it alone)."""
    import os
    import stat

    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    if not stat.S_ISREG(st.st_mode):
        return None
    return (str(path), quote, st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
