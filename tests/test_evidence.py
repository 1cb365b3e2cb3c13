"""The small-gain test knows its evidence: the FRF must span the band where the loop matters
(crossover / 10 to |T| = 0.1) with >= 20 points per decade (docs/control.md)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.control import robust
from ambdesign.model import Design

CSV = Path(__file__).resolve().parents[1] / "configs" / "fan-frf.csv"


def _with_frf(design: Design, rows: list[str], tmp: Path) -> Design:
    header = [ln for ln in CSV.read_text(encoding="utf-8").splitlines()
              if ln.startswith("#") or (ln and not ln[0].isdigit())]
    path = tmp / "cut.csv"
    path.write_text("\n".join([*header, *rows]) + "\n", encoding="utf-8")
    return dataclasses.replace(design, measured=dataclasses.replace(design.measured, frf=str(path)))


def _rows() -> list[str]:
    """The data rows (after the comment lines and the column-name line, kept by _with_frf)."""
    lines = [ln for ln in CSV.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    return [ln for ln in lines if ln[0].isdigit()]


def _freq(row: str) -> float:
    return float(row.split(",", maxsplit=1)[0])


def test_full_response_covers_the_fan_loop(fan_design: Design) -> None:
    r = Results(fan_design)
    ev = r["robust"].evidence
    c = r["controller"]
    assert ev.ok
    assert ev.needed_low == pytest.approx(c.crossover / 10, rel=0.01)
    # |T| at the band's top has fallen to 0.1 (the grid point past it)
    T = np.abs(c.loop / (1 + c.loop))
    assert np.interp(ev.needed_high, c.frequency, T) <= 0.1 * 1.05
    g = {x.id: x for x in gates.evaluate(fan_design, r, only={"robust-stability"})}
    assert g["robust-stability"].passed
    assert "the loop matters" in g["robust-stability"].explanation


def test_response_cut_below_the_crossover_fails(fan_design: Design, tmp_path: Path) -> None:
    """An FRF stopping below 100 Hz passed at 60 Hz before (it misses the 200 Hz mode)."""
    cut = _with_frf(fan_design, [r for r in _rows() if _freq(r) < 100.0], tmp_path)
    design = dataclasses.replace(cut, controller=dataclasses.replace(cut.controller, bandwidth=60.0))
    r = Results(design)
    assert r["robust"].ratio > 1  # on the data it has, the test would pass
    g = {x.id: x for x in gates.evaluate(design, r, only={"robust-stability"})}
    assert not g["robust-stability"].passed
    assert "do not cover" in g["robust-stability"].explanation
    assert "measured 10-98" in g["robust-stability"].explanation  # it states the band it has


def test_two_rows_fail(fan_design: Design, tmp_path: Path) -> None:
    rows = _rows()
    two = _with_frf(fan_design, [rows[0], rows[-1]], tmp_path)
    r = Results(two)
    ev = r["robust"].evidence
    assert ev.covered
    assert not ev.dense
    g = {x.id: x for x in gates.evaluate(two, r, only={"robust-stability"})}
    assert not g["robust-stability"].passed
    assert "per decade" in g["robust-stability"].explanation


def test_relaxed_gate_warns(fan_design: Design, tmp_path: Path) -> None:
    from ambdesign.model import GateConfig

    cut = _with_frf(fan_design, [r for r in _rows() if _freq(r) < 100.0], tmp_path)
    relaxed = dataclasses.replace(cut, gates={**cut.gates, "robust-stability": GateConfig(
        severity="warning", reason="a study on partial data")})
    g = {x.id: x for x in gates.evaluate(relaxed, Results(relaxed), only={"robust-stability"})}
    assert not g["robust-stability"].passed
    assert g["robust-stability"].severity == "warning"
    assert not g["robust-stability"].blocking


def test_sweep_states_and_checks_its_evidence(fan_design: Design, tmp_path: Path) -> None:
    cut = _with_frf(fan_design, [r for r in _rows() if _freq(r) < 100.0], tmp_path)
    s = robust.sweep_design(cut, Results(cut), step=30.0)
    assert s is not None
    assert s.evidence is not None
    assert not s.evidence.ok
    full = robust.sweep_design(fan_design, Results(fan_design), step=30.0)
    assert full is not None
    assert full.evidence is not None
    assert full.evidence.ok
