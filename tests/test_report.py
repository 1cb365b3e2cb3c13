"""The design report: its sections, renderers, determinism, CLI and the rendering check."""

from __future__ import annotations

import base64
import importlib.util
import io
import os
import re
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ambdesign.cli.app import app, main
from ambdesign.errors import DesignError
from ambdesign.io import dumps_json
from ambdesign.model import Design
from ambdesign.report import build, document, sections
from ambdesign.report.html import render_html
from ambdesign.report.markdown import render_markdown

ROOT = Path(__file__).resolve().parents[1]
STAMP = "2026-01-01T00:00:00Z"
ORDER = [
    "verdict",
    "spec",
    "bounds",
    "campbell",
    "unbalance",
    "runup",
    "bearings",
    "bending",
    "budget",
    "plant",
    "controller",
    "robust",
    "liftoff",
    "disturbance",
]


@pytest.fixture(scope="module")
def fan_report(fan_design: Design) -> document.Report:
    """The bundled fan's report, built once for the module."""
    return build.build_report(fan_design, spec_label="fan.yaml (bundled)", generated=STAMP)


# --------------------------------------------------------------------------- content


def test_core_sections_present(fan_report: document.Report) -> None:
    ids = [s.id for s in fan_report.sections]
    assert list(sections.sections()) == ORDER
    assert ids == [i for i in ORDER if i in ids]
    assert {"verdict", "spec", "bounds", "campbell", "bearings", "budget", "controller"} <= set(ids)
    # every registered section is either built or omitted with a reason
    assert {*ids, *(o.id for o in fan_report.omitted)} == set(sections.sections())
    for o in fan_report.omitted:
        assert o.reason


def test_every_section_states_assumptions_and_equations(fan_report: document.Report) -> None:
    for s in fan_report.sections:
        assert s.assumptions, s.id
        assert s.equations, s.id


def test_verdict_holds_the_gates_with_independent_numbers(
    fan_design: Design, fan_report: document.Report
) -> None:
    """The report's check document: every gate decided by its own rule, and numbers from closed forms.

    Expected values: Table 1 forces less the weight (49.44 - 21.2 - m g), eq. 6 solved for the
    steady current (tests/axial_fixtures.py), I^2 R, the 3 A limit; m W^2, m W^2 (1 + e/X) and m g L
    (Yeh 2015 sec. 2).
    """
    import math

    from scipy.constants import g as gravity

    from ambdesign.gates import definitions
    from axial_fixtures import eq6_current

    doc = fan_report.check
    gates = {gt["id"]: gt for gt in doc["gates"]}
    order = list(definitions())
    assert [gt["id"] for gt in doc["gates"]] == sorted(gates, key=order.index)  # report order, no repeats
    for gt in doc["gates"]:
        if gt["status"] == "not-run":  # the shaft gates: no rotor.shaft in fan.yaml
            assert gt["passed"] is False
            assert gt["value"] is None
            continue
        limit = float(gt["limit"])  # every gate of the fan runs: its limit is there, passing or failing
        if gt["value"] is None:  # no such quantity (a divergent rotor): it fails, a cause said why
            assert gt["passed"] is (gt["missing"] == "unbounded" and gt["sense"] == "min"), gt["id"]
            continue
        value = float(gt["value"])
        rule = value >= limit if gt["sense"] == "min" else value <= limit
        assert gt["passed"] is (rule and math.isfinite(value)), gt["id"]
    # a gate that did not run (no rotor.shaft) is reported, not blocking: the verdict is the run gates'
    blocking = [
        gt["id"]
        for gt in doc["gates"]
        if gt["severity"] == "error" and not gt["passed"] and gt["status"] != "not-run"
    ]
    assert doc["passed"] is (not blocking)
    assert fan_report.passed is doc["passed"]

    r, ab = fan_design.rotor, fan_design.active_bearing
    pull = 49.44 - 21.2 - r.mass * gravity
    current = eq6_current(ab, pull, ab.nominal_gap)
    assert gates["actuator-direction"]["value"] == pytest.approx(pull, rel=1e-12)
    assert gates["steady-current"]["value"] == pytest.approx(current, rel=1e-9)
    assert gates["coil-power"]["value"] == pytest.approx(current**2 * ab.coil_resistance, rel=1e-9)
    assert gates["current-headroom"]["value"] == pytest.approx((3.0 - current) / 3.0, rel=1e-9)
    assert gates["radial-resonance-free"]["limit"] == pytest.approx(r.mass * r.rated_speed**2, rel=1e-12)
    assert gates["radial-unbalance"]["limit"] == pytest.approx(
        r.mass * r.rated_speed**2 * (1 + r.eccentricity / r.vibration_limit), rel=1e-12
    )
    assert gates["tilt-stability"]["limit"] == pytest.approx(r.mass * gravity * r.cg_to_pivot, rel=1e-12)


def test_bounds_section_shows_the_bounds_result(fan_design: Design, fan_report: document.Report) -> None:
    """Each bound of the section read back as a number equals its closed form (Yeh 2015 sec. 2, eq. 5)."""
    from scipy.constants import g as gravity

    r = fan_design.rotor
    w2 = r.rated_speed**2
    mgl = r.mass * gravity * r.cg_to_pivot
    expected = {
        "radial, resonance-free": (r.mass * w2, "N/m"),
        "radial, unbalance amplitude": (r.mass * w2 * (1 + r.eccentricity / r.vibration_limit), "N/m"),
        "tilt, static stability": (mgl, "N m/rad"),
        "tilt, crossing-free (forward)": (mgl + w2 * (r.inertia_transverse - r.inertia_polar), "N m/rad"),
        "tilt, crossing-free (backward)": (mgl + w2 * (r.inertia_transverse + r.inertia_polar), "N m/rad"),
    }
    sec = next(s for s in fan_report.sections if s.id == "bounds")
    table = next(x for x in sec.blocks if isinstance(x, document.Table) and x.caption.startswith("Bounds"))
    rows = {row[0]: row for row in table.rows}
    for label, (value, unit) in expected.items():
        number, _, shown_unit = rows[label][2].partition(" ")
        assert shown_unit == unit, label
        assert float(number.replace(",", "")) == pytest.approx(value, rel=5e-4), label  # 4 digits shown
    assert rows["radial, resonance-free"][2] == "35,092 N/m"  # the paper's printed figure


def test_spec_section_shows_display_units(fan_report: document.Report) -> None:
    sec = next(s for s in fan_report.sections if s.id == "spec")
    rotor = next(x for x in sec.blocks if isinstance(x, document.Table) and x.caption == "Rotor")
    values = dict(rotor.rows)
    assert values["rated_speed"] == "4,000 rpm"
    assert values["eccentricity"] == "85 um"
    assert values["cg_to_pivot"] == "22 mm"
    assert values["inertia_polar"] == "0.00014 kg m²"


def test_every_figure_is_a_readable_png(fan_report: document.Report) -> None:
    import matplotlib.image as mpimg
    import numpy as np

    names = [f.name for f in fan_report.figures]
    assert len(names) == len(set(names))
    for f in fan_report.figures:
        img = mpimg.imread(io.BytesIO(f.png), format="png")
        assert img.shape[:2] == (f.height, f.width), f.name
        assert np.ptp(img[..., :3]) > 0.1, f"{f.name} is blank"
        assert f.caption


# --------------------------------------------------------------------------- registry


def _isolated_sections(monkeypatch: pytest.MonkeyPatch) -> dict[str, sections.SectionDef]:
    registry: dict[str, sections.SectionDef] = {}
    monkeypatch.setattr(sections, "SECTIONS", registry)
    return registry


def test_section_with_unknown_analysis_is_omitted(
    fan_design: Design, monkeypatch: pytest.MonkeyPatch
) -> None:
    _isolated_sections(monkeypatch)

    @sections.section("nowhere", title="Nowhere", analyses=("no-such-analysis",))
    def _nowhere(ctx: sections.Context) -> document.Body:
        raise AssertionError("must not run")

    r = build.build_report(fan_design, spec_label="x", generated=STAMP)
    assert r.sections == ()
    assert r.omitted[0].id == "nowhere"
    assert "no-such-analysis" in r.omitted[0].reason


def test_omit_and_design_error_are_notes(fan_design: Design, monkeypatch: pytest.MonkeyPatch) -> None:
    _isolated_sections(monkeypatch)

    @sections.section("a", title="A")
    def _a(ctx: sections.Context) -> document.Omit:
        return document.Omit("no lift-off settings")

    @sections.section("b", title="B")
    def _b(ctx: sections.Context) -> document.Body:
        raise DesignError("expected a stabilising controller, instead received none")

    @sections.section("c", title="C")
    def _c(ctx: sections.Context) -> document.Body:
        missing = ctx.plot("ambdesign.no_such_module:plot_x", None, name="x", caption="x")
        return document.Body(blocks=(document.Paragraph("ok"), missing), assumptions=("a",), equations=("e",))

    r = build.build_report(fan_design, spec_label="x", generated=STAMP)
    assert [o.reason for o in r.omitted] == [
        "no lift-off settings",
        "does not apply to this design: expected a stabilising controller, instead received none",
    ]
    (c,) = r.sections
    assert isinstance(c.blocks[1], document.Note)
    assert "not part of this ambdesign build" in c.blocks[1].text


def test_other_errors_propagate(fan_design: Design, monkeypatch: pytest.MonkeyPatch) -> None:
    _isolated_sections(monkeypatch)

    @sections.section("bad", title="Bad")
    def _bad(ctx: sections.Context) -> document.Body:
        raise ZeroDivisionError

    with pytest.raises(ZeroDivisionError):
        build.build_report(fan_design, spec_label="x", generated=STAMP)


def test_table_rejects_ragged_rows() -> None:
    with pytest.raises(ValueError, match="expected 2 cells"):
        document.Table(("a", "b"), (("1",),))


# --------------------------------------------------------------------------- renderers


def test_renderings_are_deterministic(fan_design: Design, fan_report: document.Report) -> None:
    """A second build gives the same bytes (figures included); a subset keeps the test fast."""
    import dataclasses

    subset = {"verdict", "spec", "bounds", "campbell", "budget"}
    again = build.build_report(fan_design, spec_label="fan.yaml (bundled)", generated=STAMP, only=subset)
    ref = dataclasses.replace(
        fan_report, sections=tuple(s for s in fan_report.sections if s.id in subset), omitted=()
    )
    assert len(again.figures) >= 3
    assert render_html(again) == render_html(ref)
    assert render_markdown(again) == render_markdown(ref)


def test_html_is_self_contained_and_prints(fan_report: document.Report) -> None:
    html = render_html(fan_report)
    assert html.startswith("<!DOCTYPE html>")
    assert "@media print" in html
    assert "break-before: page" in html
    # nothing is fetched: every src is a data URI, no external link or style sheet
    srcs = re.findall(r'src="([^"]*)"', html)
    assert all(s.startswith("data:image/png;base64,") for s in srcs)
    assert len(srcs) == len(fan_report.figures)
    assert not re.search(r'(href|src)="(https?:)?//', html)
    assert "<link" not in html
    for s in fan_report.sections:
        assert f'id="{s.id}"' in html
    for src in srcs:
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_markdown_names_its_figures(fan_report: document.Report) -> None:
    text, files = render_markdown(fan_report)
    assert text.startswith(f"# {fan_report.title}")
    assert set(files) == {f"figures/{f.name}.png" for f in fan_report.figures}
    for rel in files:
        assert f"]({rel})" in text
    for s in fan_report.sections:
        assert f"## {s.title}" in text


def test_markdown_escapes_table_pipes() -> None:
    r = document.Report(
        title="t",
        design_name="d",
        spec="s",
        version="0",
        generated=STAMP,
        passed=True,
        sections=(
            document.Section(
                id="x",
                title="X",
                blocks=(document.Table(("a", "b"), (("|x|", "2"),)),),
                assumptions=(),
                equations=(),
            ),
        ),
        omitted=(),
        check={},
    )
    text, _ = render_markdown(r)
    assert "| \\|x\\| | 2 |" in text


def test_write_report_refuses_to_overwrite(tmp_path: Path, fan_report: document.Report) -> None:
    from ambdesign.errors import OutputExistsError

    out = tmp_path / "r"
    written = build.write_report(fan_report, out)
    assert [p.name for p in written[:3]] == ["report.html", "report.md", "check.json"]
    assert (out / "check.json").read_text() == dumps_json(fan_report.check)
    before = (out / "report.html").read_bytes()
    with pytest.raises(OutputExistsError, match="--force"):
        build.write_report(fan_report, out)
    assert (out / "report.html").read_bytes() == before
    build.write_report(fan_report, out, force=True)


# --------------------------------------------------------------------------- CLI


def _main(*args: str) -> int:
    """Run through main(), the real error boundary, and return the exit code."""
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    return int(exc.value.code or 0)


def test_cli_report_writes_the_folder(tmp_path: Path, fan_report: document.Report) -> None:
    out = tmp_path / "out"
    runner = CliRunner()
    res = runner.invoke(app, ["report", "-o", str(out), "--quiet"])
    assert res.exit_code == (0 if fan_report.passed else 1), res.output
    for name in ("report.html", "report.md", "check.json"):
        assert (out / name).is_file()
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert pngs == sorted(f"{f.name}.png" for f in fan_report.figures)
    md = (out / "report.md").read_text()
    for png in pngs:
        assert f"figures/{png}" in md
    # again without --force: refused, exit 2, nothing half-written
    assert _main("report", "-o", str(out), "--quiet") == 2


def test_cli_report_bad_spec_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nrotor: {mass: 4000 rpm}\n")
    assert _main("report", str(bad), "-o", str(tmp_path / "o"), "--quiet") == 2
    assert "rotor.mass" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------- rendering check


def _render_module() -> object:
    spec = importlib.util.spec_from_file_location("render_report", ROOT / "docs" / "render_report.py")
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
@pytest.mark.skipif(
    shutil.which("chromium") is None and not os.environ.get("CI"),
    reason="Debian's chromium is not installed (CI installs it and never skips this test)",
)
def test_report_renders_in_headless_chromium(tmp_path: Path, fan_report: document.Report) -> None:
    """docs/render_report.py: Chromium renders the page, screenshots are not blank, it prints."""
    build.write_report(fan_report, tmp_path / "r")
    mod = _render_module()
    problems = mod.render(tmp_path / "r", tmp_path / "shots")  # type: ignore[attr-defined]
    assert problems == []
    assert (tmp_path / "shots" / "full.png").stat().st_size > 10_000


# --------------------------------------------------------------------------- other designs


@pytest.fixture(scope="module")
def geometry_frf_report() -> document.Report:
    """The fan with ring geometry, its shaft and the synthetic measured response: every optional section."""
    import dataclasses

    from ambdesign.cli.common import load_design
    from ambdesign.spec import load_spec

    fan = load_design(ROOT / "configs" / "fan.yaml", frf=ROOT / "configs" / "fan-frf.csv")
    rings = tuple(dataclasses.replace(b, use="geometry") for b in fan.passive_bearings)
    shaft = load_spec(ROOT / "configs" / "fan-shaft.yaml").rotor.geometry
    rotor = dataclasses.replace(fan.rotor, geometry=shaft)
    design = dataclasses.replace(fan, passive_bearings=rings, rotor=rotor)
    return build.build_report(design, spec_label="configs/fan.yaml (rings in use)", generated=STAMP)


def test_optional_sections_appear_when_the_spec_allows(geometry_frf_report: document.Report) -> None:
    ids = [s.id for s in geometry_frf_report.sections]
    assert ids == ORDER
    assert geometry_frf_report.omitted == ()
    names = {f.name for f in geometry_frf_report.figures}
    assert {"robust-small-gain", "bearings-tradeoff", "campbell-campbell", "liftoff-liftoff"} <= names
    bearings = next(s for s in geometry_frf_report.sections if s.id == "bearings")
    tables = [b for b in bearings.blocks if isinstance(b, document.Table)]
    diff = next(b for b in tables if b.caption.startswith("Ring geometry"))
    assert {row[0] for row in diff.rows} == {"I", "II"}


def test_missing_measured_response_omits_robust_with_reason(fan_design: Design) -> None:
    import dataclasses

    bare = dataclasses.replace(
        fan_design,
        measured=dataclasses.replace(fan_design.measured, frf=None),
        plant=dataclasses.replace(fan_design.plant, structural_modes=()),
    )
    r = build.build_report(bare, spec_label="x", generated=STAMP, only={"robust"})
    assert r.sections == ()
    assert "modelling error" in r.omitted[0].reason
