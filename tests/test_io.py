"""The one writer: atomic, never overwriting without force, ordinary permissions."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest

from ambdesign.errors import OutputExistsError
from ambdesign.io import dumps_json, write_json, write_text


def test_refuses_to_overwrite(tmp_path: Path) -> None:
    p = tmp_path / "a.txt"
    write_text(p, "one")
    with pytest.raises(OutputExistsError, match="--force"):
        write_text(p, "two")
    assert p.read_text() == "one"
    write_text(p, "two", force=True)
    assert p.read_text() == "two"
    assert [x.name for x in tmp_path.iterdir()] == ["a.txt"]  # no temporary left behind


def test_permissions_follow_umask(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        p = write_text(tmp_path / "b.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o644


def test_json_is_deterministic_and_safe(tmp_path: Path) -> None:
    obj = {"b": float("inf"), "a": [1.0, float("nan")], "c": 1 + 2j}
    assert dumps_json(obj) == dumps_json(dict(reversed(obj.items())))
    # no non-finite number in any JSON: null (docs/json.md); a strict parser reads it
    text = dumps_json(obj)
    assert '"inf"' not in text
    assert '"nan"' not in text
    expected = {"a": [1.0, None], "b": None, "c": {"imag": 2.0, "real": 1.0}}
    assert json.loads(text, parse_constant=_refuse) == expected
    write_json(tmp_path / "c.json", obj)
    assert (tmp_path / "c.json").read_text() == dumps_json(obj)


def _refuse(name: str) -> None:
    raise AssertionError(f"non-finite constant {name} in JSON")
