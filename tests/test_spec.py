"""The spec layer: units, locations, every problem at once, and robustness."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
import yaml

from ambdesign.errors import SpecError
from ambdesign.model import Design
from ambdesign.spec import json_schema, load_spec, load_spec_text
from ambdesign.spec.yamlload import MAX_BYTES
from ambdesign.units import to_si

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
LOCATED = re.compile(r"^[^:]+:\d+:\d+ \S+: expected .*instead received .*$")


def fan_text(fan_path: Path) -> str:
    return fan_path.read_text(encoding="utf-8")


def problems_of(text: str, file: str = "fan.yaml") -> list[str]:
    with pytest.raises(SpecError) as info:
        load_spec_text(text, file=file, base=CONFIGS)
    return [str(p) for p in info.value.problems]


# --- the bundled fan ------------------------------------------------------------------------


def test_fan_loads_in_si(fan_design: Design) -> None:
    r = fan_design.rotor
    assert r.mass == 0.2
    assert r.rated_speed == pytest.approx(4000 * 2 * math.pi / 60)
    assert r.eccentricity == pytest.approx(85e-6)
    assert r.cg_to_pivot == pytest.approx(0.022)
    assert fan_design.active_bearing.pole_area_outer == pytest.approx(7.06e-4)
    assert fan_design.controller.bandwidth == 50.0
    assert fan_design.controller.sample_rate == 10_000.0
    assert fan_design.analysis.speed_max == pytest.approx(5000 * 2 * math.pi / 60)


def test_identified_plant_factors_multiply(fan_design: Design) -> None:
    tf = fan_design.plant.identified
    assert tf is not None
    # eq. 10 denominator (0.21 s^2 - 1e5)(s/942 + 1): constant term -1e5, s^3 term 0.21/942.
    assert tf.den[-1] == pytest.approx(-1e5)
    assert tf.den[0] == pytest.approx(0.21 / 942, rel=1e-6)
    assert tf.num[-1] == pytest.approx(10.0)


def test_package_copy_is_identical(fan_path: Path) -> None:
    from importlib.resources import files

    for name in ("fan.yaml", "fan-frf.csv", "actuator-force.csv"):
        config = fan_path.parent / name
        packaged = Path(str(files("ambdesign") / "data" / name))
        if config.exists() or packaged.exists():
            assert packaged.read_bytes() == config.read_bytes(), name


# --- units -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("4000 rpm", "speed", 4000 * 2 * math.pi / 60),
        ("66.6667 Hz", "speed", 66.6667 * 2 * math.pi),  # a rotation rate in Hz is rev/s
        ("50 Hz", "frequency", 50.0),
        ("314.159265 rad/s", "frequency", 50.0),  # an angular rate given for a frequency
        ("85 um", "length", 85e-6),
        ("18.02 N*m/rad", "tilt_stiffness", 18.02),
        ("1 N*m/deg", "tilt_stiffness", 180 / math.pi),
        ("3.14 cm^2", "area", 3.14e-4),
        ("6.3 mm/s", "velocity", 6.3e-3),
        ("2000 rpm/s", "angular_acceleration", 2000 * 2 * math.pi / 60),
        ("12 mH", "inductance", 12e-3),
        ("30 deg", "angle", math.radians(30)),  # phase margins: SI radians
        ("0.5", "angle", 0.5),
        ("-50 1/s", "rate", -50.0),  # pole real parts
        ("3 kHz", "rate", 3000.0),
        (0.2, "mass", 0.2),
        ("0.2", "mass", 0.2),
    ],
)
def test_units(text: object, kind: str, expected: float) -> None:
    assert to_si(text, kind) == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize(
    ("text", "kind"),
    [
        ("4000 rpm", "length"),
        ("5 kg", "stiffness"),
        ("nan", "mass"),
        ("inf", "length"),
        ("", "mass"),
        ("3 rad/s", "rate"),
    ],
)
def test_unit_errors(text: str, kind: str) -> None:
    from ambdesign.units import UnitError

    with pytest.raises(UnitError, match=r"expected .* instead received"):
        to_si(text, kind)


def test_unit_cache_gives_pints_value(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ambdesign import units

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("AMBDESIGN_NO_CACHE", raising=False)
    monkeypatch.setattr(units, "_CACHE", None)
    first = units.to_si("7.5 mm", "length")
    units.flush_cache()
    assert list((tmp_path / "ambdesign").glob("units-*.json"))
    monkeypatch.setattr(units, "_CACHE", None)
    assert units.to_si("7.5 mm", "length") == first == units._parse_string("7.5 mm", "length")


# --- problems, located -------------------------------------------------------------------------


def test_dimension_error_is_located(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("cg_to_pivot: 22 mm", "cg_to_pivot: 22 rpm")
    (line,) = problems_of(text)
    assert LOCATED.match(line), line
    assert "rotor.cg_to_pivot" in line
    assert "'22 rpm'" in line
    lineno = next(i for i, t in enumerate(text.splitlines(), 1) if "cg_to_pivot" in t)
    assert line.startswith(f"fan.yaml:{lineno}:")


def test_every_problem_reported_at_once(fan_path: Path) -> None:
    text = (
        fan_text(fan_path)
        .replace("mass: 0.2 kg", "mass: -0.2 kg")
        .replace("turns: 300", "turns: 300\n  colour: red")
        .replace("bearing_gap: 0.5 mm", "bearing_gap: .nan")
    )
    lines = problems_of(text)
    assert len(lines) == 3, lines
    assert all(LOCATED.match(x) for x in lines), lines
    joined = "\n".join(lines)
    assert "rotor.mass" in joined
    assert "active_bearing.colour" in joined
    assert "rotor.bearing_gap" in joined


def test_unknown_key_did_you_mean(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("rated_speed: 4000 rpm", "rated_sped: 4000 rpm")
    lines = problems_of(text)
    assert any("did you mean 'rated_speed'" in x for x in lines), lines
    assert any("rotor.rated_speed" in x and "required" in x for x in lines), lines


def test_duplicate_key_rejected(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("mass: 0.2 kg", "mass: 0.2 kg\n  mass: 0.3 kg")
    (line,) = problems_of(text)
    assert "rotor.mass" in line
    assert "once" in line


def test_unknown_gate_id(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("  tilt-crossing-free:", "  tilt-crosing-free:")
    (line,) = problems_of(text)
    assert "did you mean 'tilt-crossing-free'" in line


def test_relaxed_gate_needs_reason(fan_path: Path) -> None:
    text = fan_text(fan_path) + "  tilt-stability: {severity: warning}\n"
    (line,) = problems_of(text)
    assert "gates.tilt-stability" in line
    assert "reason" in line


def test_gate_limit_parsed_in_gate_unit(fan_path: Path) -> None:
    text = fan_text(fan_path) + "  tilt-stability: {limit: 1 N*m/deg, reason: unit test}\n"
    d = load_spec_text(text, base=CONFIGS)
    assert d.gates["tilt-stability"].limit == pytest.approx(180 / math.pi)
    bad = fan_text(fan_path) + "  tilt-stability: {limit: 3 mm, reason: unit test}\n"
    (line,) = problems_of(bad)
    assert "gates.tilt-stability.limit" in line


def test_impossible_values(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("vibration_limit: 0.25 mm", "vibration_limit: 0.6 mm")
    (line,) = problems_of(text)
    assert "vibration_limit <= bearing_gap" in line


def test_bandwidth_above_nyquist(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("sample_rate: 10 kHz", "sample_rate: 80 Hz")
    (line,) = problems_of(text)
    assert "Nyquist" in line


def test_missing_data_file(fan_path: Path, tmp_path: Path) -> None:
    text = fan_text(fan_path).replace("  frf: fan-frf.csv", "  frf: nowhere.csv", 1)
    assert "nowhere.csv" in text
    spec = tmp_path / "s.yaml"
    spec.write_text(text)
    with pytest.raises(SpecError, match=r"measured\.frf: expected an existing data file"):
        load_spec(spec)


def test_balance_grade_gives_eccentricity(fan_path: Path) -> None:
    text = fan_text(fan_path).replace("eccentricity: 85 um", "balance_grade: 6.3 mm/s")
    d = load_spec_text(text, base=CONFIGS)
    assert d.rotor.eccentricity == pytest.approx(6.3e-3 / d.rotor.rated_speed)  # ISO 21940-11


def test_stack_shorthand(fan_path: Path) -> None:
    stack = (
        "    rotor_stack: {count: 4, inner_radius: 10 mm, outer_radius: 14 mm, height: 3 mm,"
        " z: 5 mm, first: up, remanence: 1.23 T}\n"
        "    stator_stack: {count: 3, inner_radius: 15 mm, outer_radius: 20 mm, height: 3 mm,"
        " pitch: 3 mm, z: 5.2 mm, first: down, remanence: 1.23 T}\n"
    )
    # the fan's bearing II gives its stacks by their foot (``bottom``); replace them by the ``z`` form
    text, n = re.subn(
        r"^    rotor_stack: \{[^}]*\}\n    stator_stack: \{[^}]*\}\n",
        lambda _: stack,
        fan_text(fan_path),
        flags=re.MULTILINE,
    )
    assert n == 1
    d = load_spec_text(text, base=CONFIGS)
    b = d.passive_bearings[1]
    assert len(b.rotor_rings) == 4
    assert len(b.stator_rings) == 3
    assert [r.z for r in b.rotor_rings] == pytest.approx([0.0005, 0.0035, 0.0065, 0.0095])
    assert [math.copysign(1, r.polarization) for r in b.rotor_rings] == [1, -1, 1, -1]
    assert b.stator_rings[1].z == pytest.approx(0.0052)


def test_not_yaml_mapping() -> None:
    (line,) = problems_of("- 1\n- 2\n")
    assert "mapping" in line
    (line,) = problems_of("rotor: {mass: [1, 2\n")
    assert "valid YAML" in line


def test_alias_bomb_fails_fast() -> None:
    lines = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for i in range(1, 9):
        prev, cur = chr(96 + i), chr(97 + i)
        lines.append(f"{cur}: &{cur} [" + ",".join([f"*{prev}"] * 9) + "]")
    (line,) = problems_of("\n".join(lines) + "\n")
    assert "alias" in line


def test_huge_file_fails_fast(tmp_path: Path) -> None:
    p = tmp_path / "big.yaml"
    p.write_text("#" * (MAX_BYTES + 10))
    with pytest.raises(SpecError, match="at most"):
        load_spec(p)


def test_python_tags_are_not_executed() -> None:
    for text in ("name: !!python/object/apply:os.system ['true']\n", "name: !!python/name:os.system\n"):
        (line,) = problems_of(text)
        assert "expected plain YAML" in line, line


def test_json_schema_lists_sections_and_gates() -> None:
    schema = json_schema()
    assert {"rotor", "active_bearing", "controller", "gates"} <= set(schema["properties"])
    assert "tilt-crossing-free" in schema["properties"]["gates"]["propertyNames"]["enum"]
    yaml.safe_dump(schema)  # serialisable


def test_file_level_problems(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="instead received a folder"):
        load_spec(tmp_path)
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(SpecError, match="expected UTF-8 text"):
        load_spec(bad)
