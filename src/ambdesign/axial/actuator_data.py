"""Reading actuator force-against-gap data (CSV) at the edge of the package.

The layout is named by a header row (``#`` starts a comment line, e.g. how
the data were made):

    current_a, gap_mm, force_n        (or gap_m for a gap in metres)

one row per point: coil current [A], air gap [mm or m], downward pull [N],
as in the paper's Figure 7 (pull against gap, one curve per current).
Every problem is a :class:`~ambdesign.errors.DataError` naming ``file:line``;
messages quote at most a short escaped excerpt of the file (none when it lies
outside the spec's folder). Reading is bounded like the FRF reader's
(:data:`MAX_BYTES`, :data:`MAX_POINTS`, :data:`MAX_LINE_CHARS`; docs/security.md).

The analysis ``actuator_fit`` (the force fit of ``design.measured.actuator_force``)
lives here so that calculators never touch files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ambdesign.axial.actuator import ForceData, ForceFit
from ambdesign.errors import DataError
from ambdesign.model import Design

#: largest force-data file read [bytes]
MAX_BYTES = 10_000_000
#: most data rows
MAX_POINTS = 100_000
#: longest line [characters]
MAX_LINE_CHARS = 1_000
#: what a message shows instead of file content it may not quote
HIDDEN = "(content not shown: the file lies outside the spec's folder)"

#: accepted gap columns and their factor to metres
GAP_COLUMNS: dict[str, float] = {"gap_mm": 1e-3, "gap_m": 1.0}


@dataclass(frozen=True)
class ActuatorFitResult:
    """The force fit of a design's measured actuator data (analysis ``actuator_fit``).

    Attributes
    ----------
    path : str or None
        File read (None when the design names none).
    fit : ForceFit or None
        The fit (None without data).
    header : tuple of str
        The file's comment lines.
    """

    path: str | None
    fit: ForceFit | None
    header: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "path": self.path,
            "fit": None if self.fit is None else self.fit.to_dict(),
            "header": list(self.header),
        }


def parse_force_data(
    text: str, *, name: str = "<actuator force>", quote: bool = True
) -> tuple[ForceData, tuple[str, ...]]:
    """Parse the CSV text of force-against-gap data.

    Parameters
    ----------
    text : str
        File contents.
    name : str
        File name for messages.
    quote : bool
        Whether messages may quote short excerpts of the content.

    Returns
    -------
    ForceData
        Points in SI.
    tuple of str
        Comment lines (without the leading ``#``).

    Raises
    ------
    DataError
        No header, unknown columns, unreadable or non-finite numbers, fewer than 3 points.
    """
    from ambdesign.io import csv_records, excerpt

    def q(value: str | list[str]) -> str:
        if not quote:
            return HIDDEN
        return excerpt(value if isinstance(value, str) else ",".join(value))

    header, rows = csv_records(text, name, max_records=MAX_POINTS + 1, max_line_chars=MAX_LINE_CHARS)
    if not rows:
        raise DataError(f"{name}: expected a header row current_a,gap_mm,force_n, instead received no data")
    head_line, head = rows[0]
    columns = [c.strip().lower() for c in head]
    gap_cols = [c for c in columns if c in GAP_COLUMNS]
    if "current_a" not in columns or "force_n" not in columns or len(gap_cols) != 1:
        raise DataError(
            f"{name}:{head_line}: expected columns current_a, gap_mm (or gap_m) and force_n, "
            f"instead received {q(head)}"
        )
    idx = [columns.index("current_a"), columns.index(gap_cols[0]), columns.index("force_n")]
    values = np.empty((len(rows) - 1, 3))
    for k, (lineno, cells) in enumerate(rows[1:]):
        if len(cells) != len(columns):
            raise DataError(
                f"{name}:{lineno}: expected {len(columns)} values, instead received {len(cells)} ({q(cells)})"
            )
        for j, col in enumerate(idx):
            try:
                v = float(cells[col])
            except ValueError:
                raise DataError(
                    f"{name}:{lineno}: expected a number in column {columns[col]}, "
                    f"instead received {q(cells[col])}"
                ) from None
            if not math.isfinite(v):
                raise DataError(
                    f"{name}:{lineno}: expected a finite number in column {columns[col]}, "
                    f"instead received {q(cells[col])}"
                )
            values[k, j] = v
    if values.shape[0] < 3:
        raise DataError(f"{name}: expected at least 3 data rows, instead received {values.shape[0]}")
    data = ForceData(
        current=values[:, 0],
        gap=values[:, 1] * GAP_COLUMNS[gap_cols[0]],
        force=values[:, 2],
        source=name,
    )
    return data, tuple(header)


def read_force_data(path: str | Path, *, quote: bool = True) -> tuple[ForceData, tuple[str, ...]]:
    """Read a force-against-gap CSV file (see :func:`parse_force_data`; bounded, regular files only)."""
    from ambdesign.io import read_text_limited

    p = Path(path)
    text = read_text_limited(p, limit=MAX_BYTES, what="actuator force CSV file")
    return parse_force_data(text, name=p.name, quote=quote)


def analyse_fit(design: Design, results: Any) -> ActuatorFitResult:
    """Analysis ``actuator_fit``: fit the force law to ``design.measured.actuator_force``."""
    from ambdesign.axial.actuator import fit_force

    path = design.measured.actuator_force
    if path is None:
        return ActuatorFitResult(path=None, fit=None)
    data, header = read_force_data(path, quote=design.measured.quote_content)
    return ActuatorFitResult(path=path, fit=fit_force(design.active_bearing, data), header=header)
