"""Unit strings and the unit cache under hostile input (issue 14).

The grammar: a number, known multiplicative units with small integer exponents, nothing pint
could evaluate into a huge computation. The cache: it proves itself (checksums, validation,
a key over the parsing code and pint's version), leaves no temporary file on any failure and
survives parallel writers. Expected values are pint's own conversions or exact SI factors.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
import time
from importlib.metadata import version
from pathlib import Path

import pytest

from ambdesign import units
from ambdesign.units import KINDS, MAX_EXPONENT, UnitError, check_grammar, to_si

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh, enabled unit cache in ``tmp_path`` (in-memory state reset)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("AMBDESIGN_NO_CACHE", raising=False)
    monkeypatch.setattr(units, "_CACHE", None)
    monkeypatch.setattr(units, "_CACHE_DIRTY", False)
    return tmp_path / "ambdesign"


def cache_file(cache_dir: Path) -> Path:
    (path,) = cache_dir.glob("units-*.json")
    return path


# --- the grammar -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["9**9**9 g", "9^9^9 g", "1 m^9", "1 s^-5", "2 (kg)", "1 kg + 1 g", "1 g**(9**9)", "1e4000 m",
     "1 " + "m*" * 20 + "m", "1" * 60 + " m", "1 m " + "x" * 200, "__import__('os') m", "1 m; 2 m"],
)
def test_grammar_refuses_what_pint_would_evaluate(text: str) -> None:
    t0 = time.process_time()  # CPU time: the work done, not the machine's load
    with pytest.raises(UnitError, match="instead received"):
        to_si(text, "mass")
    assert time.process_time() - t0 < 1.0


@pytest.mark.parametrize(
    ("text", "kind", "si"),
    [
        ("0.2 kg", "mass", 0.2),
        ("200 g", "mass", 0.2),
        ("3e-4 kg*m^2", "inertia", 3e-4),
        ("3e-4 kg m**2", "inertia", 3e-4),
        ("18.02 N*m/rad", "tilt_stiffness", 18.02),
        ("-50 1/s", "rate", -50.0),
        ("12 µm", "length", 12e-6),
        ("2.4 Ω", "resistance", 2.4),
        ("4000 rpm", "speed", 4000 * 2 * math.pi / 60),  # rev/min -> rad/s, exact
        ("0 rpm", "speed", 0.0),
    ],
)
def test_grammar_keeps_every_ordinary_unit(text: str, kind: str, si: float) -> None:
    assert to_si(text, kind) == pytest.approx(si, rel=1e-12)


def test_exponent_limit_is_the_documented_one() -> None:
    assert check_grammar(f"1 m^{MAX_EXPONENT}") == ["m"]
    with pytest.raises(ValueError, match=f"expected at most {MAX_EXPONENT}"):
        check_grammar(f"1 m^{MAX_EXPONENT + 1}")


@pytest.mark.parametrize(("text", "unit"), [("1 dB kg", "dB"), ("3 decade kg", "decade"), ("2 degC", "degC")])
def test_logarithmic_and_offset_units_cannot_multiply(text: str, unit: str) -> None:
    with pytest.raises(UnitError, match=f"'{unit}' is a logarithmic or offset unit"):
        to_si(text, "mass" if unit != "degC" else "dimensionless")


def test_unknown_unit_is_named() -> None:
    with pytest.raises(UnitError, match="unknown unit 'bogon'"):
        to_si("1 bogon", "mass")


@pytest.mark.parametrize("digits", [400, -400, 5000])
def test_huge_integers_are_described_not_converted(digits: int) -> None:
    value = (-1 if digits < 0 else 1) * 10 ** abs(digits)
    with pytest.raises(UnitError, match=r"an integer of (401|thousands of) digits"):
        to_si(value, "length")


def test_every_kind_has_a_finite_documented_window() -> None:
    for k in KINDS.values():
        assert 0 < k.lo < 1 < k.hi < 1e13, k
        assert to_si(k.example, k.name) == 0 or k.lo <= abs(to_si(k.example, k.name)) <= k.hi
        with pytest.raises(UnitError, match="documented limits"):
            to_si(k.hi * 10, k.name)
        with pytest.raises(UnitError, match="documented limits"):
            to_si(k.lo / 10, k.name)


def test_pint_parse_is_time_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    ureg = units.registry()

    class Slow:
        def Quantity(self, text: str) -> object:
            time.sleep(5)
            return ureg.Quantity(text)

        def __getattr__(self, name: str) -> object:
            return getattr(ureg, name)

    monkeypatch.setattr(units, "registry", Slow)
    monkeypatch.setattr(units, "PARSE_SECONDS", 0.2)
    units._parse_string.cache_clear()
    t0 = time.perf_counter()
    with pytest.raises(UnitError, match=r"took more than 0\.2 s"):
        units._parse_string("7 kg", "mass")
    assert time.perf_counter() - t0 < 2
    units._parse_string.cache_clear()


# --- the cache proves itself -------------------------------------------------------------------


def test_cache_key_hashes_the_parsing_code_and_pint_version(cache_dir: Path) -> None:
    to_si("7.25 mm", "length")
    units.flush_cache()
    h = hashlib.sha256()
    h.update(Path(units.__file__).read_bytes())
    from ambdesign import __version__

    h.update(f"|{__version__}|pint {version('pint')}".encode())
    assert cache_file(cache_dir).name == f"units-{h.hexdigest()[:16]}.json"


def _poison(cache_dir: Path, key: str, entry: object) -> None:
    path = cache_file(cache_dir)
    doc = json.loads(path.read_text())
    assert key in doc
    doc[key] = entry
    path.write_text(json.dumps(doc))
    units._CACHE = None


def test_poisoned_entry_is_discarded(cache_dir: Path) -> None:
    right = to_si("4000 rpm", "speed")
    units.flush_cache()
    _poison(cache_dir, "speed|4000 rpm", [1.0, "0123456789abcdef"])  # wrong value, wrong checksum
    assert to_si("4000 rpm", "speed") == right


@pytest.mark.parametrize(
    "entry", [["NaN", "x"], [float("nan"), "x"], "0.2", [0.2], [True, "x"], [1e300, "x"], None]
)
def test_invalid_entries_are_discarded(cache_dir: Path, entry: object) -> None:
    to_si("0.2 kg", "mass")
    units.flush_cache()
    path = cache_file(cache_dir)
    doc = json.loads(path.read_text())
    doc["mass|0.2 kg"] = entry
    path.write_text(json.dumps(doc).replace('"NaN"', "NaN"))
    units._CACHE = None
    assert to_si("0.2 kg", "mass") == 0.2  # valid input accepted, never blamed on the cache


def test_entry_with_a_valid_checksum_but_out_of_window_is_discarded(cache_dir: Path) -> None:
    to_si("0.2 kg", "mass")
    units.flush_cache()
    bad = 1e300  # checksummed correctly, but no mass is 1e300 kg
    _poison(cache_dir, "mass|0.2 kg", [bad, units._checksum("mass|0.2 kg", bad)])
    assert to_si("0.2 kg", "mass") == 0.2


def test_a_damaged_file_is_rebuilt(cache_dir: Path) -> None:
    to_si("3 mm", "length")
    units.flush_cache()
    cache_file(cache_dir).write_text("{not json")
    units._CACHE = None
    assert to_si("3 mm", "length") == pytest.approx(3e-3, rel=1e-15)
    units.flush_cache()
    assert json.loads(cache_file(cache_dir).read_text())["length|3 mm"][0] == pytest.approx(3e-3, rel=1e-15)


def test_cache_that_is_a_folder_leaves_no_temporary_file(cache_dir: Path) -> None:
    to_si("1 g", "mass")
    units._CACHE_DIRTY = True
    target = units._cache_path()
    target.mkdir(parents=True)
    for _ in range(3):
        units._CACHE_DIRTY = True
        units.flush_cache()  # never an error: the cache only saves time
    assert [p.name for p in cache_dir.iterdir()] == [target.name]
    assert list(target.iterdir()) == []


def test_failed_write_removes_its_temporary_file(cache_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    to_si("2 g", "mass")
    units._CACHE_DIRTY = True

    def full_disk(*args: object, **kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(json, "dump", full_disk)
    units.flush_cache()
    assert [p.name for p in cache_dir.iterdir()] == []


def test_parallel_writers_merge_without_corruption(cache_dir: Path) -> None:
    code = (
        "import sys; from ambdesign import units\n"
        "for i in range(40): units.to_si(f'{sys.argv[1]}.{i} mm', 'length')\n"
        "units.flush_cache()\n"
    )
    env = {**os.environ, "XDG_CACHE_HOME": str(cache_dir.parent), "PYTHONPATH": str(ROOT / "src")}
    env.pop("AMBDESIGN_NO_CACHE", None)
    procs = [subprocess.Popen([sys.executable, "-c", code, str(n)], env=env) for n in range(1, 5)]
    assert [p.wait(timeout=120) for p in procs] == [0, 0, 0, 0]
    doc = json.loads(cache_file(cache_dir).read_text())  # one valid file, whoever wrote last
    units._CACHE = None
    loaded = units._cache()
    assert len(loaded) == len(doc)  # every entry on disk proves itself
    assert len(doc) >= 40  # at least the last writer's entries; merging keeps earlier ones
    assert [p for p in cache_dir.iterdir() if p.suffix == ".tmp"] == []
