"""Measured actuator force curves: pull against gap, for one or several coil currents.

CSV (any suffix but ``.mat``): a header row names the columns in any order,
each ``name [unit]``: ``gap`` (a length: ``mm``, ``um``, ``m``), ``force`` (a
force: ``N``, ``mN``) and ``current`` (``A``, ``mA``); as in the paper's
Figure 7, one row per point. The layout ambdesign wrote,
``current_a, gap_mm, force_n`` (or ``gap_m``), keeps working. A curve without
a current column is a pull-against-gap curve at one current, which the spec
gives (``actuator_force: {file: pull.csv, current_value: 0 A}``); nothing is
guessed.

MATLAB (``.mat``): the spec names the variables and their units
(``{file: rig.mat, gap: g, gap_unit: mm, force: F, force_unit: N,
current: I, current_unit: A}``); ``current`` may be one value for all points.

Every problem is a :class:`~ambdesign.errors.DataError` naming ``file:line``
(or the variable); messages quote at most a short escaped excerpt (none when
the file lies outside the spec's folder); reading is bounded
(:data:`MAX_BYTES`, :data:`MAX_POINTS`, :data:`MAX_LINE_CHARS`;
docs/security.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.measured.columns import Unit, located, split_cell, unit_factor

#: largest force-data file read [bytes]
MAX_BYTES = 10_000_000
#: most data rows
MAX_POINTS = 100_000
#: longest line [characters]
MAX_LINE_CHARS = 1_000
#: what a message shows instead of file content it may not quote
HIDDEN = "(content not shown: the file lies outside the spec's folder)"

#: names that carry their unit, as ambdesign wrote them
_UNIT_IN_NAME: dict[str, tuple[str, str]] = {
    "current_a": ("current", "A"),
    "gap_mm": ("gap", "mm"),
    "gap_m": ("gap", "m"),
    "force_n": ("force", "N"),
}
_NAMES = {"current": ("current", "i"), "gap": ("gap", "air_gap", "z"), "force": ("force", "pull", "f")}
_KIND = {"current": "current", "gap": "length", "force": "force"}
EXAMPLE = "'current [A], gap [mm], force [N]'"
#: columns whose values must be positive: an air gap, and a pull (the actuator only attracts; the
#: force fit, :func:`ambdesign.axial.actuator.fit_force`, asks the same)
_POSITIVE = {"gap": "a positive gap", "force": "a positive (downward) pull"}


def _out_of_window(si: dict[str, NDArray[Any]]) -> list[tuple[str, int, str]]:
    """The first point of each column outside what the fit can use: (role, index, what was expected).

    A gap and a pull must be positive; every value, as a spec value of its kind, zero or of a
    magnitude inside the kind's window (:attr:`ambdesign.units.Kind.lo` to ``hi`` [SI]), which
    keeps the fit's arithmetic finite (a gap of 1e-320 mm overflowed it).
    """
    from ambdesign.units import KINDS

    out = []
    for role, values in si.items():
        kind = KINDS[_KIND[role]]
        size = np.abs(values)
        positive = role in _POSITIVE
        bad = (values <= 0) if positive else np.zeros(values.shape, bool)
        bad |= (size != 0) & ((size < kind.lo) | (size > kind.hi))
        if bad.any():
            head = _POSITIVE[role] if positive else f"a {role} of zero or"
            out.append((role, int(np.flatnonzero(bad)[0]),
                        f"{head} of magnitude {kind.lo:g} to {kind.hi:g} {kind.si}"))
    return out


@dataclass(frozen=True, eq=False)
class ForceTable:
    """Measured pull against gap, in SI.

    Attributes
    ----------
    path : str
        File read.
    current, gap, force : ndarray, shape (n,)
        Coil current [A], air gap [m] and downward pull [N] of each point.
    header : tuple of str
        The file's comment lines.
    units : tuple of str
        The columns or variables as understood, each ``name [unit]``.
    """

    path: str
    current: NDArray[Any] = field(repr=False)
    gap: NDArray[Any] = field(repr=False)
    force: NDArray[Any] = field(repr=False)
    header: tuple[str, ...] = ()
    units: tuple[str, ...] = ()

    def summary(self) -> str:
        """One line: the file, points, currents, gap span, units understood."""
        from ambdesign.display import fmt

        currents = np.unique(self.current)
        span = (
            f"{fmt(currents[0])} A" if currents.size == 1 else f"{fmt(currents[0])} to {fmt(currents[-1])} A"
        )
        return (
            f"{Path(self.path).name}: {self.gap.size:,} points at {currents.size} current"
            f"{'' if currents.size == 1 else 's'} ({span}), gap {fmt(self.gap.min() * 1e3)} to "
            f"{fmt(self.gap.max() * 1e3)} mm, {', '.join(self.units)}"
        )


def _quoter(quote: bool) -> Any:
    from ambdesign.io import excerpt

    def q(value: str) -> str:
        return excerpt(value) if quote else HIDDEN

    return q


def parse_force(
    text: str, *, name: str = "<actuator force>", quote: bool = True, current_value: float | None = None
) -> ForceTable:
    """Parse the CSV text of a force curve (units in the header, or the legacy layout).

    Parameters
    ----------
    text : str
        File contents.
    name : str
        File name for messages.
    quote : bool
        Whether messages may quote short excerpts of the content.
    current_value : float or None
        The coil current of every point when the table has no current column [A].

    Raises
    ------
    DataError
        No header, unknown or unitless columns, unreadable or non-finite numbers, fewer than 3 points.
    """
    from ambdesign.io import csv_records

    q = _quoter(quote)
    header, rows = csv_records(text, name, max_records=MAX_POINTS + 1, max_line_chars=MAX_LINE_CHARS)
    if not rows:
        raise located(
            name,
            0,
            f"expected a header row naming the columns with units, e.g. {EXAMPLE}, instead received no data",
        )
    head_line, head = rows[0]
    names: list[str] = []
    units: list[Unit] = []
    for cell in head:
        try:
            raw, unit_text = split_cell(cell)
        except ValueError:
            raise located(
                name,
                head_line,
                f"expected header cells 'name [unit]', e.g. {EXAMPLE}, instead received {q(cell)}",
            ) from None
        if raw in _UNIT_IN_NAME and unit_text is None:
            canon, unit_text = _UNIT_IN_NAME[raw]
        else:
            canon = next((k for k, v in _NAMES.items() if raw in v), "")
        if not canon or canon in names:
            raise located(
                name,
                head_line,
                f"expected columns current, gap and force (each once), e.g. "
                f"{EXAMPLE}, instead received {q(','.join(head))}",
            )
        if unit_text is None:
            raise located(
                name,
                head_line,
                f"expected a unit in brackets for column {canon!r}, e.g. {EXAMPLE} "
                "(a unit is never guessed), instead received none",
            )
        try:
            units.append(unit_factor(unit_text, _KIND[canon]))
        except ValueError as exc:
            raise located(name, head_line, f"column {canon!r}: {exc}") from None
        names.append(canon)
    if "gap" not in names or "force" not in names:
        raise located(
            name,
            head_line,
            f"expected columns gap and force (and current), e.g. {EXAMPLE}, "
            f"instead received {q(','.join(head))}",
        )
    if "current" not in names and current_value is None:
        raise located(
            name,
            head_line,
            "expected a current column, or the curve's one current as "
            "measured.actuator_force.current_value, instead received neither",
        )
    values = np.empty((len(rows) - 1, len(names)))
    for k, (lineno, cells) in enumerate(rows[1:]):
        if len(cells) != len(names):
            raise located(
                name,
                lineno,
                f"expected {len(names)} values, instead received {len(cells)} ({q(','.join(cells))})",
            )
        for j, cell in enumerate(cells):
            try:
                v = float(cell)
            except ValueError:
                raise located(
                    name,
                    lineno,
                    f"expected a number in column {head[j].strip().lower()}, instead received {q(cell)}",
                ) from None
            if not math.isfinite(v):
                raise located(
                    name,
                    lineno,
                    f"expected a finite number in column {head[j].strip().lower()}, "
                    f"instead received {q(cell)}",
                )
            values[k, j] = v
    if values.shape[0] < 3:
        raise located(name, 0, f"expected at least 3 data rows, instead received {values.shape[0]}")
    si = {n: values[:, j] * u.factor for j, (n, u) in enumerate(zip(names, units, strict=True))}
    for role, k, what in _out_of_window(si):
        j = names.index(role)
        raise located(name, rows[1 + k][0], f"expected {what} in column {head[j].strip().lower()}, "
                                            f"instead received {q(rows[1 + k][1][j])}")
    # without a current column the spec's one current was required above
    current = si["current"] if "current" in si else np.full(values.shape[0], float(current_value or 0.0))
    shown = tuple(f"{n} [{u.text}]" for n, u in zip(names, units, strict=True))
    if "current" not in names:
        shown += (f"current {current_value:g} A (from the spec)",)
    return ForceTable(name, current, si["gap"], si["force"], tuple(header), shown)


def force_from_mat(data: bytes, *, name: str, options: Any) -> ForceTable:
    """A :class:`ForceTable` from the named variables of a MAT file (``options``: a
    :class:`ambdesign.model.ForceFile`)."""
    from ambdesign.measured.mat import load_variables

    needed = [("gap", options.gap, options.gap_unit), ("force", options.force, options.force_unit)]
    if options.current is not None:
        needed.append(("current", options.current, options.current_unit))
    elif options.current_value is None:
        raise located(
            name,
            0,
            "expected measured.actuator_force.current (a variable) or current_value, "
            "instead received neither",
        )
    for role, var, unit in needed:
        if var is None:
            raise located(
                name,
                0,
                f"expected measured.actuator_force.{role} naming the MATLAB variable, instead received none",
            )
        if unit is None:
            raise located(
                name,
                0,
                f"expected measured.actuator_force.{role}_unit for variable {var!r} "
                "(a .mat file carries no units), instead received none",
            )
    values = load_variables(data, [v for _, v, _ in needed], name=name, max_points=MAX_POINTS)
    si: dict[str, NDArray[Any]] = {}
    shown = []
    for role, var, unit in needed:
        u = unit_factor(str(unit), _KIND[role])
        if np.iscomplexobj(values[str(var)]):
            raise located(name, 0, f"expected real values in variable {var!r}, instead received complex ones")
        si[role] = np.asarray(values[str(var)], float) * u.factor
        shown.append(f"{var} [{u.text}]")
    n = si["gap"].size
    current = si.get("current", np.full(n, float(options.current_value or 0.0)))
    if current.size == 1:
        current = np.full(n, float(current[0]))
    if si["force"].size != n or current.size != n:
        raise located(
            name,
            0,
            f"expected gap, force and current variables of one length (or one current), "
            f"instead received {n:,}, {si['force'].size:,} and {current.size:,}",
        )
    if n < 3:
        raise located(name, 0, f"expected at least 3 points, instead received {n}")
    finite = np.isfinite(si["gap"]) & np.isfinite(si["force"]) & np.isfinite(current)
    if not finite.all():
        k = int(np.flatnonzero(~finite)[0])
        raise located(name, 0, f"element {k + 1}: expected finite values, instead received a non-finite one")
    variable = {role: var for role, var, _ in needed}
    for role, k, what in _out_of_window(si):
        raise located(name, 0, f"element {k + 1} of variable {variable[role]!r}: expected {what}, "
                               f"instead received {np.ravel(values[str(variable[role])])[k]:g}")
    if options.current is None:
        shown.append(f"current {options.current_value:g} A (from the spec)")
    return ForceTable(name, current, si["gap"], si["force"], (), tuple(shown))


def read_force(path: str | Path, *, quote: bool = True, options: Any = None) -> ForceTable:
    """Read a force curve in any supported format (bounded, regular files only)."""
    from ambdesign.io import read_limited, read_text_limited

    p = Path(path)
    fmt = (
        options.format
        if options is not None and options.format != "auto"
        else ("mat" if p.suffix.lower() == ".mat" else "csv")
    )
    if fmt == "mat":
        if options is None:
            raise located(
                p.name,
                0,
                "expected measured.actuator_force as a mapping naming the MATLAB "
                "variables and their units, instead received only the file name",
            )
        return force_from_mat(
            read_limited(p, limit=MAX_BYTES, what="MATLAB file"), name=p.name, options=options
        )
    text = read_text_limited(p, limit=MAX_BYTES, what="actuator force CSV file")
    return parse_force(
        text, name=p.name, quote=quote, current_value=None if options is None else options.current_value
    )
