"""Numbers for people: significant digits, thousands separators, display units.

Shared by the CLI tables and the report (both consumers); SI values come in,
text goes out. The display units are the ones an engineer reads: um, rpm,
ms, deg.

A quantity that does not exist is None and prints as ``-``; a NaN or an
infinity is refused (:class:`NonFiniteError`), so a calculator that lets one
through is found by the test that prints it, not by a user reading ``nan``.
"""

from __future__ import annotations

import math
from typing import Any


class NonFiniteError(ValueError):
    """A NaN or an infinity reached a formatting function (a calculator should have said None)."""


def finite(x: Any) -> float:
    """``x`` as a float, refusing NaN and infinities (:class:`NonFiniteError`)."""
    v = float(x)
    if not math.isfinite(v):
        raise NonFiniteError(
            f"expected a finite number to print, instead received {v!r}: a quantity that does "
            "not exist is None (with a reason), never a NaN or an infinity carried to a printer"
        )
    return v


def fmt(x: Any, digits: int = 4) -> str:
    """Format a number with ``digits`` significant digits, thousands separated (None: ``-``).

    Raises
    ------
    NonFiniteError
        For NaN and infinities.
    """
    if x is None:
        return "-"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    v = finite(v)
    if v == 0:
        return "0"
    mag = abs(v)
    if 1e-3 <= mag < 1e6:
        decimals = max(0, digits - 1 - int(_floor_log10(mag)))
        return f"{v:,.{decimals}f}"
    return f"{v:.{digits - 1}e}"


def _floor_log10(x: float) -> int:
    return math.floor(math.log10(x))


_DISPLAY: dict[str, tuple[str, float]] = {
    "m": ("um", 1e6),
    "rad/s": ("rpm", 60.0 / (2.0 * 3.141592653589793)),
    "s": ("ms", 1e3),
    "rad": ("deg", 180.0 / 3.141592653589793),
    "m^3": ("cm^3", 1e6),  # magnet volumes
}


def display_unit(unit: str) -> tuple[str, float]:
    """The unit an engineer reads for an SI unit, and the factor from SI (``"m"`` -> ``("um", 1e6)``)."""
    shown, factor = _DISPLAY.get(unit, (unit, 1.0))
    return {"1": "", "N*m/rad": "N m/rad"}.get(shown, shown), factor


def display(value: float | None, unit: str) -> str:
    """A gate value in the unit an engineer reads (um, rpm, ms), with the unit (None: ``-``)."""
    if value is None:
        return "-"
    shown, factor = display_unit(unit)
    return f"{fmt(finite(value) * factor)} {shown}".rstrip()


def margin_text(margin: float | None, *, limit: float | None = None, unit: str = "1") -> str:
    """A relative margin for tables: ``+33.9%``, ``-0.049%``, or ``x418`` when huge (None: ``-``).

    Against a zero limit a relative margin means nothing: it is then the
    signed distance in the gate's own unit (``-28,593 1/s^2``, ``+26.28 N``).
    """
    if margin is None:
        return "-"
    margin = finite(margin)
    if limit == 0.0:
        return difference_text(margin, unit)
    if margin > 9.0:
        return f"x{1.0 + margin:,.0f}"
    pct = margin * 100.0
    if pct == 0 or abs(pct) >= 1:
        return f"{pct:+.1f}%"
    return f"{pct:+.2g}%"


def difference_text(difference: float, unit: str) -> str:
    """A signed distance to a limit in the unit an engineer reads: ``-28,593 1/s^2``, ``+26.28 N``."""
    d = finite(difference)
    return ("+" if d >= 0 else "-") + display(abs(d), unit)


def gate_margin(gate: Any) -> str:
    """The margin cell of an evaluated gate: relative when it means something, else the difference.

    ``gate`` has ``margin`` and ``difference`` (:class:`ambdesign.gates.Gate`):
    ``+13.3%``; ``-5.811 N m/rad`` for a value of the other sign than its
    limit (tilt-stability of a rotor that tips over) or against a limit of 0;
    ``-`` when the gate has no value.
    """
    if gate.margin is not None:
        return margin_text(gate.margin)
    if gate.difference is not None:
        return difference_text(gate.difference, gate.unit)
    return "-"
