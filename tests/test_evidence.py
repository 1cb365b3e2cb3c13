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


# --- the evidence rules on their boundaries (synthetic data: every expected value by hand) -------


def _measured(f: np.ndarray) -> robust.ModellingError:
    z = np.zeros(f.size, complex)
    return robust.ModellingError("measured", np.asarray(f, float), z, z, z)


def test_loop_band_ends_at_the_first_point_where_t_has_fallen_below_a_tenth() -> None:
    """L = f_c / (j f) on a grid: crossover f_c, |T| = 1 / |1 + j f / f_c| = 0.1 at f = sqrt(99) f_c."""
    from ambdesign.control.evidence import loop_band

    f = np.geomspace(1.0, 1e4, 801)
    fc_true = 37.0
    L = fc_true / (1j * f)
    lo, hi = loop_band(f, L)
    # the highest grid point with |L| >= 1 is the crossover the band is stated from
    fc = f[np.flatnonzero(np.abs(L) >= 1.0)[-1]]
    assert lo == fc / 10.0
    T = np.abs(L / (1 + L))
    # by hand: the first grid point above f_c from which |T| stays below 0.1 (|T| falls monotonically)
    first_below = f[(f > fc) & (T < 0.1)][0]
    assert first_below > np.sqrt(99) * fc_true
    assert f[np.flatnonzero(f == first_below)[0] - 1] <= np.sqrt(99) * fc_true  # its neighbour is not
    assert hi == first_below


def test_points_per_decade_on_the_boundary() -> None:
    """Band 1-10 Hz: 21 points are 20 intervals in one decade (dense), 20 points are 19 (not)."""
    from ambdesign.control.evidence import MIN_POINTS_PER_DECADE, evidence

    assert MIN_POINTS_PER_DECADE == 20.0
    on = evidence(_measured(np.geomspace(1.0, 10.0, 21)), (1.0, 10.0))
    assert on.points_in_band == 21
    assert on.points_per_decade == pytest.approx(20.0, rel=1e-12)
    assert on.covered
    assert on.dense
    short = evidence(_measured(np.geomspace(1.0, 10.0, 20)), (1.0, 10.0))
    assert short.points_per_decade == pytest.approx(19.0, rel=1e-12)
    assert not short.dense
    assert "20 points in that band, 19 per decade" in short.problem()


def test_ten_points_in_the_band_on_the_boundary() -> None:
    """20 per decade but a band of 0.45 decade holds 10 points (enough); 0.4 decade holds 9 (not)."""
    from ambdesign.control.evidence import evidence

    f = 10.0 ** (np.arange(0, 41) / 20.0)  # 20 per decade from 1 to 100 Hz
    ten = evidence(_measured(f), (1.0, 10.0 ** (9 / 20)))
    assert ten.points_in_band == 10
    assert ten.points_per_decade == pytest.approx(20.0, rel=1e-9)
    assert ten.dense
    nine = evidence(_measured(f), (1.0, 10.0 ** (8 / 20)))
    assert nine.points_in_band == 9
    assert not nine.dense


def test_coverage_on_the_boundary() -> None:
    """Data ending exactly on the band's ends cover it; a point short at either end does not."""
    from ambdesign.control.evidence import evidence

    f = np.geomspace(1.0, 100.0, 201)
    exact = evidence(_measured(f), (float(f[0]), float(f[-1])))
    assert exact.covered
    assert exact.problem() == ""
    low_short = evidence(_measured(f[1:]), (float(f[0]), float(f[-1])))
    assert not low_short.covered
    high_short = evidence(_measured(f[:-1]), (float(f[0]), float(f[-1])))
    assert not high_short.covered
    assert "do not cover" in high_short.problem()
