"""Numbers for people: significant digits and display units."""

from __future__ import annotations

import math

import pytest

from ambdesign.display import NonFiniteError, difference_text, display, fmt, gate_margin, margin_text


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (35091.93, "35,092"),
        (0.0431493, "0.04315"),
        (1.4e-5, "1.400e-05"),
        (0.0, "0"),
        (None, "-"),
        (2.5e7, "2.500e+07"),
    ],
)
def test_fmt(value: float | None, text: str) -> None:
    assert fmt(value) == text


def test_display_units() -> None:
    assert display(4000 * 2 * math.pi / 60, "rad/s") == "4,000 rpm"
    assert display(2.5e-4, "m") == "250.0 um"
    assert display(0.2305, "s") == "230.5 ms"
    assert display(math.radians(55.0), "rad") == "55.00 deg"
    assert display(1.105, "1") == "1.105"
    # a ring's magnet: pi (r_o^2 - r_i^2) h = pi (6.762^2 - 5.762^2) mm^2 x 3.7 mm = 0.1456 cm^3
    assert display(math.pi * (6.762e-3**2 - 5.762e-3**2) * 3.7e-3, "m^3") == "0.1456 cm^3"


def test_margin_text() -> None:
    assert margin_text(0.339) == "+33.9%"
    assert margin_text(-0.000493) == "-0.049%"
    assert margin_text(416.85) == "x418"


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_formatting_refuses_non_finite_numbers(bad: float) -> None:
    """A NaN or an infinity reaching a printer is a calculator's mistake: it raises, it never prints."""
    for call in (
        lambda: fmt(bad),
        lambda: display(bad, "m"),
        lambda: margin_text(bad),
        lambda: margin_text(bad, limit=0.0, unit="N"),
        lambda: difference_text(bad, "N"),
    ):
        with pytest.raises(NonFiniteError, match="expected a finite number"):
            call()
    assert isinstance(NonFiniteError("x"), ValueError)


def test_gate_margin_relative_or_difference() -> None:
    """Relative where it means something; the signed difference with the unit where it explodes."""
    from types import SimpleNamespace as G

    assert gate_margin(G(margin=0.133, difference=0.266, unit="1")) == "+13.3%"
    # tilt-stability of a rotor that tips over: -5.768 against +0.04315 N m/rad (a sign change)
    assert gate_margin(G(margin=None, difference=-5.811, unit="N*m/rad")) == "-5.811 N m/rad"
    assert gate_margin(G(margin=None, difference=26.28, unit="N")) == "+26.28 N"
    assert gate_margin(G(margin=None, difference=None, unit="m")) == "-"
    assert margin_text(None) == "-"
    assert display(None, "m") == "-"
