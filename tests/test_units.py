"""The unit cache gives exactly what pint gives, and the tests never see the user's home (issue 17, item 1).

The expected SI values are the unit definitions (1 rpm = 2 pi / 60 rad/s, a
rotation rate in Hz is revolutions per second, 1 deg = pi / 180 rad, ...),
written out here, not read from the program.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import pytest

from ambdesign import units

#: (text, kind, SI value from the unit's definition)
CASES: tuple[tuple[str, str, float], ...] = (
    ("4000 rpm", "speed", 4000 * 2 * math.pi / 60),
    ("50 Hz", "speed", 50 * 2 * math.pi),  # rev/s as a rotation rate
    ("3 1/s", "speed", 3 * 2 * math.pi),
    ("12 rad/s", "speed", 12.0),
    ("50 Hz", "frequency", 50.0),
    ("100 rad/s", "frequency", 100 / (2 * math.pi)),
    ("600 rpm", "frequency", 10.0),
    ("2000 rpm/s", "angular_acceleration", 2000 * 2 * math.pi / 60),
    ("30 deg", "angle", 30 * math.pi / 180),
    ("1 N*m/deg", "tilt_stiffness", 180 / math.pi),
    ("18.02 N*m/rad", "tilt_stiffness", 18.02),
    ("85 um", "length", 85e-6),
    ("3.14 cm^2", "area", 3.14e-4),
    ("200 g", "mass", 0.2),
    ("5 mN*m", "torque", 5e-3),
    ("12 mH", "inductance", 12e-3),
    ("3 kHz", "rate", 3000.0),
    ("6.3 mm/s", "velocity", 6.3e-3),
    ("1.5 kW", "power", 1500.0),
)


def _reset(monkeypatch: pytest.MonkeyPatch) -> None:
    """Forget the in-process caches (the parsed-string LRU and the JSON cache in memory)."""
    monkeypatch.setattr(units, "_CACHE", None)
    monkeypatch.setattr(units, "_CACHE_DIRTY", False)
    units._parse_string.cache_clear()


def _convert_all() -> list[float]:
    return [units.to_si(text, kind) for text, kind, _ in CASES]


def test_conversions_are_the_unit_definitions_with_and_without_the_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    expected = [value for _, _, value in CASES]
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))

    # cache off: pint parses every string
    monkeypatch.setenv("AMBDESIGN_NO_CACHE", "1")
    _reset(monkeypatch)
    off = _convert_all()
    units.flush_cache()
    assert not (tmp_path / "ambdesign").exists(), "the cache was written while turned off"

    # cache on, cold: pint parses, the cache is written
    monkeypatch.delenv("AMBDESIGN_NO_CACHE")
    _reset(monkeypatch)
    cold = _convert_all()
    units.flush_cache()
    (path,) = (tmp_path / "ambdesign").glob("units-*.json")

    # cache on, warm: every value comes from the file (pint is not asked: its LRU is empty and must stay so)
    _reset(monkeypatch)
    warm = _convert_all()
    assert units._parse_string.cache_info().misses == 0
    assert path.is_file()

    for got in (off, cold, warm):
        assert got == pytest.approx(expected, rel=1e-12)
    assert off == cold == warm  # bit for bit: the cache stores what pint returned


def test_a_stale_cache_entry_is_not_trusted_across_versions(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The cache file is keyed by the ambdesign and pint versions: another version's file is not read."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = tmp_path / "ambdesign"
    folder.mkdir()
    (folder / "units-0.0.0-pint0.json").write_text('{"speed|50 Hz": 50.0}', encoding="utf-8")
    _reset(monkeypatch)
    assert units.to_si("50 Hz", "speed") == pytest.approx(100 * math.pi, rel=1e-12)


def test_the_tests_never_see_the_users_home(tmp_path_factory: pytest.TempPathFactory) -> None:
    """HOME, the unit cache and matplotlib's folders lie in the session's temporary home, not the user's."""
    import pwd

    import matplotlib

    real_home = Path(pwd.getpwuid(os.getuid()).pw_dir).resolve()
    home = Path(os.environ["HOME"]).resolve()
    assert home != real_home
    assert Path(tempfile.gettempdir()).resolve() in home.parents
    inside = {
        "Path.home()": Path.home(),
        "XDG_CACHE_HOME": Path(os.environ["XDG_CACHE_HOME"]),
        "the unit cache": units._cache_path(),
        "matplotlib's config folder": Path(matplotlib.get_configdir()),
        "matplotlib's cache folder": Path(matplotlib.get_cachedir()),
    }
    temporary = {home, tmp_path_factory.getbasetemp().resolve()}
    for what, path in inside.items():
        resolved = Path(path).resolve()
        assert real_home not in resolved.parents, f"{what} is in the user's home: {resolved}"
        assert temporary & {resolved, *resolved.parents}, f"{what} is outside the test's folders: {resolved}"
