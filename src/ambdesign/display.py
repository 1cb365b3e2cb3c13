"""Numbers for people: significant digits, thousands separators, display units.

Shared by the CLI tables and the report (both consumers); SI values come in,
text goes out. The display units are the ones an engineer reads: um, rpm,
ms, deg.
"""

from __future__ import annotations

import math
from typing import Any


def fmt(x: Any, digits: int = 4) -> str:
    """Format a number with ``digits`` significant digits, thousands separated."""
    if x is None:
        return "-"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(v):
        return "nan"
    if v in (float("inf"), float("-inf")):
        return "inf" if v > 0 else "-inf"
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
}


def display_unit(unit: str) -> tuple[str, float]:
    """The unit an engineer reads for an SI unit, and the factor from SI (``"m"`` -> ``("um", 1e6)``)."""
    shown, factor = _DISPLAY.get(unit, (unit, 1.0))
    return {"1": "", "N*m/rad": "N m/rad"}.get(shown, shown), factor


def display(value: float | None, unit: str) -> str:
    """A gate value in the unit an engineer reads (um, rpm, ms), with the unit."""
    if value is None:
        return "-"
    shown, factor = _DISPLAY.get(unit, (unit, 1.0))
    shown = {"1": "", "N*m/rad": "N m/rad"}.get(shown, shown)
    return f"{fmt(value * factor)} {shown}".rstrip()


def margin_text(margin: float, *, limit: float | None = None, unit: str = "1") -> str:
    """A relative margin for tables: ``+33.9%``, ``-0.049%``, or ``x418`` when huge.

    Against a zero limit a relative margin means nothing: it is then the
    signed distance in the gate's own unit (``-28,593 1/s^2``, ``+26.28 N``).
    """
    if math.isnan(margin):
        return "nan"
    if limit == 0.0:
        text = display(abs(margin), unit)
        return ("+" if margin >= 0 else "-") + text
    if margin > 9.0:
        return f"x{1.0 + margin:,.0f}"
    pct = margin * 100.0
    if pct == 0 or abs(pct) >= 1:
        return f"{pct:+.1f}%"
    return f"{pct:+.2g}%"
