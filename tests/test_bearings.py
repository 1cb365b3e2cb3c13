"""Bearing totals: stated or geometry properties, by each bearing's ``use``."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from ambdesign.errors import SpecError
from ambdesign.magnets.bearings import bearing_properties, totals
from ambdesign.magnets.rings import compute_bearing
from ambdesign.model import Design
from ambdesign.spec import load_spec_text

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def test_fan_totals_are_table_1_plus_active(fan_design: Design) -> None:
    t = totals(fan_design)
    assert [p.source for p in t.passive] == ["stated", "stated"]
    assert t.radial_stiffness == pytest.approx(8_000 + 38_000 + 1_000)
    assert t.tilt_stiffness == pytest.approx(16.62 + 1.4 + 0.01)
    assert t.axial_instability == pytest.approx(26_300 + 74_400)
    assert t.axial_force == pytest.approx(49.44 - 21.2)


def test_geometry_is_used_when_asked(fan_design: Design) -> None:
    bearings = tuple(dataclasses.replace(b, use="auto") for b in fan_design.passive_bearings)
    t = totals(dataclasses.replace(fan_design, passive_bearings=bearings))
    assert [p.source for p in t.passive] == ["geometry", "geometry"]
    computed = [compute_bearing(b) for b in bearings]
    assert t.radial_stiffness == pytest.approx(sum(c.radial_stiffness for c in computed) + 1_000)
    assert t.passive[0].stated is not None
    assert t.passive[0].stated["axial_instability"] == 26_300


def test_stated_only_bearing() -> None:
    from ambdesign.model import PassiveBearing, StatedBearingProperties

    b = PassiveBearing("X", stated=StatedBearingProperties(1.0, 2.0, 3.0, 4.0))
    p = bearing_properties(b)
    assert (p.source, p.radial_stiffness, p.axial_force) == ("stated", 1.0, 4.0)


def test_use_geometry_without_rings_is_a_spec_error(fan_path: Path) -> None:
    text = fan_path.read_text().replace("    use: stated                    #", "    use: geometry  #", 1)
    d = load_spec_text(text, base=CONFIGS)
    assert d.passive_bearings[0].use == "geometry"
    start = text.index("    rotor_rings:")
    end = text.index("  - name: II")
    with pytest.raises(SpecError, match="use: geometry"):
        load_spec_text(text[:start] + text[end:], base=CONFIGS)
