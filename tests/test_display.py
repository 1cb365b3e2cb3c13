"""Numbers for people: significant digits and display units."""

from __future__ import annotations

import math

import pytest

from ambdesign.display import display, fmt, margin_text


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (35091.93, "35,092"),
        (0.0431493, "0.04315"),
        (1.4e-5, "1.400e-05"),
        (0.0, "0"),
        (None, "-"),
        (math.inf, "inf"),
        (math.nan, "nan"),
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


def test_margin_text() -> None:
    assert margin_text(0.339) == "+33.9%"
    assert margin_text(-0.000493) == "-0.049%"
    assert margin_text(416.85) == "x418"
