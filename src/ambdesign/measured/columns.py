"""Column names and units of a measured-data table: ``name [unit]`` header cells.

Analyser exports name each column and give its unit in brackets,
``frequency [Hz]``, ``real [um/A]``, ``magnitude [dB re 1 um/A]``,
``phase [deg]``, ``coherence [-]``. A unit is read by the spec's bounded unit
grammar (:func:`ambdesign.units.to_si` of ``"1 <unit>"``), so it has the same
limits and the same dimension checks as a spec value; decibels, which that
grammar refuses on purpose, are read here: ``dB`` is 20 log10 of the
magnitude over a reference, 1 m/A unless the cell states one
(``dB re 1 um/A``).

Nothing is guessed: a cell without a unit is accepted only where its name
carries the unit (``frequency_hz``, ``phase_deg``, ``gap_mm``, ...) or in the
two legacy layouts ambdesign itself wrote (magnitude and real/imaginary parts
in m/A).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ambdesign.errors import DataError

#: a header cell: a name, then optionally a unit in brackets
_CELL = re.compile(r"^\s*(?P<name>[A-Za-z][A-Za-z0-9_ .-]*?)\s*(?:\[(?P<unit>[^\[\]]*)\])?\s*$")
#: a decibel unit, optionally with its reference: ``dB``, ``dB re 1 um/A``, ``dB re um/A``
_DB = re.compile(r"^\s*dB(?:\s+re\s+(?P<ref>.+?))?\s*$", re.IGNORECASE)


@dataclass(frozen=True)
class Unit:
    """A column's unit as understood.

    Attributes
    ----------
    text : str
        The unit as written (``"um/A"``, ``"dB re 1 um/A"``), for summaries.
    factor : float
        SI value of one unit (for ``dB``: the SI value of the reference).
    decibel : bool
        Whether the column holds 20 log10(|x| / reference).
    """

    text: str
    factor: float
    decibel: bool = False


def split_cell(cell: str) -> tuple[str, str | None]:
    """``(name, unit text or None)`` of a header cell, the name lower-cased.

    Raises
    ------
    ValueError
        The cell is not a name optionally followed by one bracketed unit.
    """
    m = _CELL.match(cell)
    if m is None:
        raise ValueError(
            f"expected a column name with an optional unit in brackets, e.g. 'real [um/A]', "
            f"instead received {cell!r}"
        )
    unit = m.group("unit")
    return m.group("name").strip().lower(), (None if unit is None else unit.strip())


def unit_factor(text: str, kind: str, *, decibel: bool = False) -> Unit:
    """The SI value of one ``text`` of the given kind (:data:`ambdesign.units.KINDS`).

    Parameters
    ----------
    text : str
        Unit as written in the header or the spec (``"um/A"``, ``"rad/s"``, ``"-"``).
    kind : str
        The dimension the column must have.
    decibel : bool
        Whether ``dB`` (with an optional ``re <reference>``) is allowed; the
        reference has the given kind.

    Raises
    ------
    ValueError
        Unknown unit, wrong dimension (message in the project's form).
    """
    from ambdesign.units import UnitError, to_si

    t = text.strip()
    if kind == "dimensionless" and t in ("", "-", "1"):
        return Unit(t or "-", 1.0)
    if decibel:
        m = _DB.match(t)
        if m is not None:
            ref = m.group("ref")
            if ref is None:
                return Unit(t, 1.0, True)
            ref = ref.strip()
            try:
                value = to_si(ref if re.match(r"^[-+0-9.]", ref) else f"1 {ref}", kind)
            except UnitError as exc:
                raise ValueError(f"a decibel reference {exc}") from None
            if not value > 0:
                raise ValueError(f"expected a positive decibel reference, instead received {ref!r}")
            return Unit(t, value, True)
    try:
        value = to_si(f"1 {t}", kind)
    except UnitError as exc:
        raise ValueError(str(exc)) from None
    return Unit(t, value)


def located(name: str, line: int, message: str) -> DataError:
    """A :class:`DataError` at ``name:line`` (line 0: the file as a whole)."""
    return DataError(f"{name}:{line}: {message}" if line else f"{name}: {message}")
