"""The measured actuator force curve of a design: the analysis ``actuator_fit``.

The readers (CSV with units in its header, the legacy ``current_a, gap_mm,
force_n`` layout, MATLAB files) are in :mod:`ambdesign.measured.force`, at
the edge of the package; this module turns what they read into the
:class:`~ambdesign.axial.actuator.ForceData` the fit takes, and reads
``design.measured.actuator_force`` with the design's reading options, so that
calculators never touch files.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ambdesign.axial.actuator import ForceData, ForceFit
from ambdesign.measured.force import HIDDEN, MAX_BYTES, MAX_LINE_CHARS, MAX_POINTS
from ambdesign.model import Design

__all__ = ["HIDDEN", "MAX_BYTES", "MAX_LINE_CHARS", "MAX_POINTS", "ActuatorFitResult", "analyse_fit",
           "parse_force_data", "read_force_data"]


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
    data : str
        One line on what was read (points, currents, gap span, units understood).
    """

    path: str | None
    fit: ForceFit | None
    header: tuple[str, ...] = ()
    data: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "path": self.path,
            "fit": None if self.fit is None else self.fit.to_dict(),
            "header": list(self.header),
            "data": self.data,
        }


def parse_force_data(
    text: str, *, name: str = "<actuator force>", quote: bool = True, current_value: float | None = None
) -> tuple[ForceData, tuple[str, ...]]:
    """Parse the CSV text of force-against-gap data (:func:`ambdesign.measured.force.parse_force`).

    Returns
    -------
    ForceData
        Points in SI.
    tuple of str
        Comment lines (without the leading ``#``).
    """
    from ambdesign.measured.force import parse_force

    table = parse_force(text, name=name, quote=quote, current_value=current_value)
    return _force_data(table), table.header


def read_force_data(
    path: str | Path, *, quote: bool = True, options: Any = None
) -> tuple[ForceData, tuple[str, ...]]:
    """Read a force curve in any supported format (:func:`ambdesign.measured.force.read_force`)."""
    data, header, _ = read_force_table(path, quote=quote, options=options)
    return data, header


def read_force_table(
    path: str | Path, *, quote: bool = True, options: Any = None
) -> tuple[ForceData, tuple[str, ...], str]:
    """:func:`read_force_data` and the one-line summary of what was read."""
    from ambdesign.measured.force import read_force

    table = read_force(path, quote=quote, options=options)
    return _force_data(table), table.header, table.summary()


def _force_data(table: Any) -> ForceData:
    return ForceData(current=table.current, gap=table.gap, force=table.force, source=table.path)


def analyse_fit(design: Design, results: Any) -> ActuatorFitResult:
    """Analysis ``actuator_fit``: fit the force law to ``design.measured.actuator_force``."""
    from ambdesign.axial.actuator import fit_force

    path = design.measured.actuator_force
    if path is None:
        return ActuatorFitResult(path=None, fit=None)
    data, header, summary = read_force_table(
        path, quote=design.measured.quote_content, options=design.measured.actuator_force_file
    )
    fit = fit_force(design.active_bearing, data)
    return ActuatorFitResult(path=path, fit=fit, header=header, data=summary)
