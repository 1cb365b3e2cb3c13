"""Shared fixtures: the bundled fan spec and its design."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from ambdesign.model import Design
from ambdesign.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"


@pytest.fixture(scope="session")
def fan_path() -> Path:
    """Path of configs/fan.yaml."""
    return FAN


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
    import shutil

    for data in FAN.parent.glob("*.csv"):
        shutil.copy(data, folder / data.name)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path
