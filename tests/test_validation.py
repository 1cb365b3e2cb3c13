"""The validation page: rows against the paper, and docs/validation.md up to date with the code."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ambdesign.cli.app import app, main
from ambdesign.report import rows
from ambdesign.report import validation as va

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "validation.md"

ROWS = va.validation_rows()
MIN_ROWS = 20


def _id(row: rows.Row) -> str:
    return f"{row.topic}: {row.quantity}"


def test_enough_rows() -> None:
    assert len(ROWS) >= MIN_ROWS
    assert len({_id(r) for r in ROWS}) == len(ROWS), "row names must be unique"


@pytest.mark.parametrize("row", ROWS, ids=_id)
def test_row_comes_out_as_the_page_claims(row: rows.Row) -> None:
    """Rows that must agree agree at their stated tolerance; known differences stay differences."""
    assert row.as_expected, f"{row.quantity}: {row.status}, the page claims {row.expect}"


@pytest.mark.parametrize("row", ROWS, ids=_id)
def test_every_row_states_its_expectation(row: rows.Row) -> None:
    """No row passes by default: each expects to agree, or to differ within the bounds of its reason."""
    assert row.expect in ("agrees", "differs")
    assert row.status != "not computed", f"{row.quantity}: not computed for the bundled fan"
    if row.expect == "differs":
        assert row.bounds is not None
        low, high = row.bounds
        assert low < high
        assert all(q is not None and math.isfinite(q) for q in row.bounded_quantities)
    else:
        assert row.bounds is None


@pytest.mark.parametrize("row", ROWS, ids=_id)
def test_every_row_is_explained(row: rows.Row) -> None:
    assert row.reason
    assert row.source
    if row.status == "differs":
        assert len(row.reason) > 20, "a difference needs its reason"


def test_published_bounds_at_source_tolerance() -> None:
    """The headline numbers (Yeh 2015 sec. 2) directly, at the precision printed."""
    by = {r.quantity: r for r in ROWS}
    r = by["Radial resonance-free bound m Ω_r²"]
    assert r.value == pytest.approx(35_092, abs=0.5)
    assert by["Radial unbalance-amplitude bound m Ω_r² (1 + e/X)"].value == pytest.approx(47_023, abs=0.5)
    assert by["Crossing-free tilt bound, backward whirl, printed I_a"].value == pytest.approx(77.2, abs=0.05)
    assert by["Crossing-free tilt bound, forward whirl, printed I_a"].value == pytest.approx(28.1, abs=0.05)
    assert by["Crossing-free tilt bound (backward binds), I_a = 1.4e-5"].value == pytest.approx(
        55.1, abs=0.05
    )


def test_relative_difference_and_kinds() -> None:
    r = rows.equal(
        "t", "q", "s", paper=100.0, value=101.0, unit="N", tolerance=0.02, expect="agrees", reason="r"
    )
    assert r.relative_difference == pytest.approx(0.01)
    assert r.status == "agrees"
    assert r.difference_text == "+1.00%"
    r = rows.equal(
        "t", "q", "s", paper=100.0, value=103.0, unit="N", tolerance=0.02, expect="agrees", reason="r"
    )
    assert r.status == "differs"
    assert not r.as_expected
    r = rows.inequality(
        "t", "q", "s", limit=1.0, value=2.0, sense="below", unit="", expect="differs", bounds=(1.5, 2.5),
        reason="r",
    )
    assert r.status == "differs"
    assert r.as_expected
    assert r.relative_difference is None
    r = rows.within("t", "q", "s", low=1, high=3, values=(2.0, None), unit="", expect="agrees", reason="r")
    assert r.status == "differs"
    assert not r.as_expected


def _differs(value: float, bounds: tuple[float, float]) -> rows.Row:
    return rows.equal("t", "q", "s", paper=100.0, value=value, unit="N", tolerance=0.01, expect="differs",
                      bounds=bounds, reason="r")


def test_a_difference_must_stay_within_its_bounds() -> None:
    """+40 % expected within +35 to +45 %: inside passes, drifting either way fails, agreeing fails."""
    assert _differs(140.0, (0.35, 0.45)).as_expected
    assert _differs(135.0, (0.35, 0.45)).as_expected  # on the bound
    assert not _differs(146.0, (0.35, 0.45)).as_expected
    assert not _differs(130.0, (0.35, 0.45)).as_expected
    assert not _differs(100.5, (-0.5, 0.5)).as_expected  # agrees: the known difference vanished
    below = rows.inequality("t", "q", "s", limit=0.1, value=0.3, sense="below", unit="A", expect="differs",
                            bounds=(0.29, 0.31), reason="r")
    assert below.as_expected
    assert below.bounds_text == "differs, 0.29 to 0.31 A"
    drifted = rows.inequality("t", "q", "s", limit=0.1, value=0.5, sense="below", unit="A", expect="differs",
                              bounds=(0.29, 0.31), reason="r")
    assert drifted.status == "differs"
    assert not drifted.as_expected
    inside = rows.within("t", "q", "s", low=2000, high=3000, values=(1930.0, 3201.0), unit="rpm",
                         expect="differs", bounds=(1925, 3205), reason="r")
    assert inside.as_expected
    outside = rows.within("t", "q", "s", low=2000, high=3000, values=(1930.0, 3300.0), unit="rpm",
                          expect="differs", bounds=(1925, 3205), reason="r")
    assert not outside.as_expected
    claimed = rows.claim("t", "q", "s", printed="p", holds=False, value_text="v", expect="differs",
                         value=0.9, bounds=(0.72, 0.78), reason="r")
    assert not claimed.as_expected
    assert _differs(140.0, (0.35, 0.45)).bounds_text == "differs by +35% to +45%"


def test_a_row_without_an_expectation_cannot_be_made() -> None:
    with pytest.raises(ValueError, match=r"needs its difference.s bounds"):
        rows.equal("t", "q", "s", paper=1.0, value=2.0, unit="", tolerance=0.1, expect="differs", reason="r")
    with pytest.raises(ValueError, match="expect"):
        rows.equal("t", "q", "s", paper=1.0, value=2.0, unit="", tolerance=0.1, expect=None,  # type: ignore[arg-type]
                   reason="r")
    with pytest.raises(ValueError, match="low < high"):
        _differs(140.0, (0.45, 0.35))
    with pytest.raises(ValueError, match="takes no bounds"):
        rows.equal("t", "q", "s", paper=1.0, value=1.0, unit="", tolerance=0.1, expect="agrees",
                   bounds=(0.0, 1.0), reason="r")


def _table_lines(text: str) -> dict[str, list[str]]:
    """Row number -> cells of every table row of a rendered page."""
    out = {}
    for line in text.splitlines():
        if line.startswith("| ") and line[2:3].isdigit():
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            out[cells[0]] = cells
    return out


def test_page_is_up_to_date() -> None:
    """docs/validation.md matches what `ambdesign validate` generates now.

    The same rows in the same order with the same status; rows that must agree
    identical cell by cell. Values of the other rows may drift with modelling
    changes elsewhere without failing CI, but the page should then be
    regenerated: ``ambdesign validate -o docs/validation.md --force``.
    """
    page = _table_lines(PAGE.read_text(encoding="utf-8"))
    fresh = _table_lines(va.render_markdown(ROWS))
    stale = "docs/validation.md is stale: run `ambdesign validate -o docs/validation.md --force`"
    assert list(page) == list(fresh), stale
    for row, (num, cells) in zip(ROWS, fresh.items(), strict=True):
        old = page[num]
        assert old[1] == cells[1], f"{stale} (row {num} quantity)"
        assert old[6] == cells[6], f"{stale} (row {num}: {row.quantity} status)"
        if row.expect == "agrees":
            assert old == cells, f"{stale} (row {num}: {row.quantity})"


def test_cli_validate(tmp_path: Path) -> None:
    runner = CliRunner()
    res = runner.invoke(app, ["validate"])
    assert res.exit_code == 0, res.output
    assert "agree" in res.output
    out = tmp_path / "v.md"
    assert runner.invoke(app, ["validate", "-o", str(out)]).exit_code == 0
    assert out.read_text() == va.render_markdown(ROWS)
    with pytest.raises(SystemExit) as exc:  # through the error boundary: no --force
        main(["validate", "-o", str(out)])
    assert exc.value.code == 2
    res = runner.invoke(app, ["validate", "-o", "-"])
    assert res.output == va.render_markdown(ROWS)


def test_missing_provider_module_is_a_row(monkeypatch: pytest.MonkeyPatch) -> None:
    providers = dict(rows.PROVIDERS)
    monkeypatch.setattr(rows, "PROVIDERS", providers)

    @rows.provider("future", title="Future topic", modules=("ambdesign.no_such_module",))
    def _future(design: object, results: object) -> list[rows.Row]:
        raise AssertionError("must not run")

    page = va.validation_rows()
    assert page[-1].status == "not computed"
    assert "ambdesign.no_such_module" in page[-1].reason


def test_cli_validate_exits_1_on_an_unexpected_row(monkeypatch: pytest.MonkeyPatch) -> None:
    providers = dict(rows.PROVIDERS)
    monkeypatch.setattr(rows, "PROVIDERS", providers)

    @rows.provider("broken", title="Broken", modules=())
    def _broken(design: object, results: object) -> list[rows.Row]:
        return [
            rows.equal(
                "broken",
                "q",
                "s",
                paper=1.0,
                value=2.0,
                unit="",
                tolerance=0.01,
                expect="agrees",
                reason="a row that must agree and does not",
            )
        ]

    res = CliRunner().invoke(app, ["validate"])
    assert res.exit_code == 1
