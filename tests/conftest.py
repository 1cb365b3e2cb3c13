"""Shared fixtures: the bundled fan spec and its design; hermetic caches and home folder."""

from __future__ import annotations

import dataclasses
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import settings

from ambdesign.model import Design
from ambdesign.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"
#: the failing example: the fan with its first bearing II rings, statically unstable as a free body
UNSTABLE = ROOT / "configs" / "fan-unstable.yaml"

# The long fuzz run of docs/security.md: ``--hypothesis-profile=fuzz-long`` (tests/test_fuzz_cli.py
# takes its case count from it; tests that set max_examples themselves keep theirs).
settings.register_profile("fuzz-long", max_examples=1500, deadline=None)


_SAVED_ENV: dict[str, str | None] = {}
_HOME: list[Path] = []


def pytest_configure(config: pytest.Config) -> None:
    """No test reads or writes the user's home or cache folders (STYLE.md: tests are hermetic).

    HOME, XDG_CACHE_HOME and MPLCONFIGDIR point into a temporary folder of the
    session, also for the subprocesses the CLI tests start. Set here, before
    the test modules are collected: matplotlib fixes its folders when it is
    first imported, which a test module may do at import time.
    """
    home = Path(tempfile.mkdtemp(prefix="ambdesign-tests-home-"))
    _HOME.append(home)
    env = {"HOME": home, "XDG_CACHE_HOME": home / ".cache", "MPLCONFIGDIR": home / ".config" / "matplotlib"}
    for key, value in env.items():
        _SAVED_ENV[key] = os.environ.get(key)
        os.environ[key] = str(value)
    _SAVED_ENV["AMBDESIGN_NO_CACHE"] = os.environ.pop("AMBDESIGN_NO_CACHE", None)


def pytest_collection_finish(session: pytest.Session) -> None:
    """Start ruff and mypy in the background when tests/test_tooling.py is collected (tooling_runs)."""
    wanted = {item.name.removeprefix("test_").removesuffix("_clean") for item in session.items
              if item.path.name == "test_tooling.py"}
    if wanted:
        import tooling_runs

        for name in sorted(wanted & set(tooling_runs.COMMANDS)):
            tooling_runs.start(name)


def pytest_unconfigure(config: pytest.Config) -> None:
    """Give the environment back and remove the session's home folder; end unread tool runs."""
    import sys

    if "tooling_runs" in sys.modules:
        sys.modules["tooling_runs"].stop_all()
    for key, value in _SAVED_ENV.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    for home in _HOME:
        shutil.rmtree(home, ignore_errors=True)


@pytest.fixture(autouse=True)
def _fresh_unit_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every test starts with an empty unit cache of its own (in memory and on disk)."""
    from ambdesign import units

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("cache")))
    monkeypatch.setattr(units, "_CACHE", None)
    monkeypatch.setattr(units, "_CACHE_DIRTY", False)


@pytest.fixture(autouse=True)
def _default_memory_budget() -> Iterator[None]:
    """Every test starts and ends with the default memory budget.

    An in-process CLI run with ``--max-memory 50`` (the study fuzz cases) leaves its budget set
    until the next CLI run resets it; a test that then loads a study directly was refused at 50 MB
    whenever no CLI test happened to run in between (seen when the files ran in another order).
    """
    from ambdesign.limits import set_memory_budget

    set_memory_budget(None)
    yield
    set_memory_budget(None)


@pytest.fixture(scope="session")
def fan_path() -> Path:
    """Path of configs/fan.yaml."""
    return FAN


@pytest.fixture(scope="session")
def unstable_path() -> Path:
    """Path of configs/fan-unstable.yaml (the failing example)."""
    return UNSTABLE


@pytest.fixture(scope="session")
def unstable_design() -> Design:
    """configs/fan-unstable.yaml as a Design: the fan with its first rings, statically unstable."""
    return load_spec(UNSTABLE)


@pytest.fixture(scope="session")
def fan_design() -> Design:
    """The bundled fan as a Design (the paper's printed parameters)."""
    return load_spec(FAN)


@pytest.fixture(scope="session")
def fan_design_ia_1p4e5(fan_design: Design) -> Design:
    """The fan with I_a = 1.4e-5 kg m^2, the value the paper's own 55 N m/rad follows from."""
    return dataclasses.replace(fan_design, rotor=dataclasses.replace(fan_design.rotor, inertia_polar=1.4e-5))


@pytest.fixture
def write_spec() -> object:
    """``write_spec(folder, text, name)``: a spec beside copies of the fan's data files."""
    return _write_spec


def _write_spec(folder: Path, text: str, name: str = "spec.yaml") -> Path:
    """Write a spec into ``folder`` beside copies of the fan's data files (paths are relative)."""
    for data in FAN.parent.glob("*.csv"):
        shutil.copy(data, folder / data.name)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def table_1_only(text: str) -> str:
    """The fan spec text without its ring geometry: Table 1 values alone, bearing planes unknown."""
    head, rest = text.split("passive_bearings:\n", 1)
    section, tail = rest.split("\nactive_bearing:", 1)
    keep = []
    for line in section.splitlines():
        indent = len(line) - len(line.lstrip(" "))
        bearing_head = line.startswith(("  - name", "    stated:"))
        stated_value = indent == 6 and not line.lstrip().startswith(("- {", "#"))
        if bearing_head or stated_value:
            keep.append(line)
    return head + "passive_bearings:\n" + "\n".join(keep) + "\n\nactive_bearing:" + tail


@pytest.fixture(scope="session")
def fan_fixed_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The paper's reading of the fan: Table 1 alone (no rings, so no bearing planes: the fixed-point
    model), beside copies of its data files. From configs/fan-unstable.yaml, whose stated clearances
    (the paper's 0.5 mm gap at the first rings' planes, 22.065 and 28.065 mm) are kept: the bundled
    fan's come from its rings, which this reading drops."""
    text = table_1_only(UNSTABLE.read_text(encoding="utf-8"))
    return _write_spec(tmp_path_factory.mktemp("fan_fixed"), text, "fan.yaml")


@pytest.fixture(scope="session")
def fan_fixed(fan_fixed_path: Path) -> Design:
    """The paper's reading of the fan (Table 1 alone, fixed-point model)."""
    return load_spec(fan_fixed_path)


@pytest.fixture(scope="session")
def fan_fixed_ia_1p4e5(fan_fixed: Design) -> Design:
    """The fixed-point fan with I_a = 1.4e-5 kg m^2 (the paper's own 55 N m/rad follows from it)."""
    return dataclasses.replace(fan_fixed, rotor=dataclasses.replace(fan_fixed.rotor, inertia_polar=1.4e-5))
