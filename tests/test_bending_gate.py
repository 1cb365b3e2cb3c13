"""The rigid-body-validity and shaft-mass-properties gates, the fan with a shaft, and the spec fields."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from ambdesign.analyses import Results
from ambdesign.errors import SpecError
from ambdesign.gates import evaluate
from ambdesign.gates.bending import MASS_TOLERANCE, RIGID_TOLERANCE
from ambdesign.model import Design, Disk, RotorGeometry, ShaftSection
from ambdesign.rotor.beam import mass_properties
from ambdesign.rotor.campbell import required_margin
from ambdesign.spec import load_spec, load_spec_text
from ambdesign.spec.materials import MATERIALS

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
RPM = 2 * math.pi / 60
GATES = {"rigid-body-validity", "shaft-mass-properties"}


@pytest.fixture(scope="module")
def fan_shaft() -> Design:
    return load_spec(CONFIGS / "fan-shaft.yaml")


def gates_of(design: Design) -> dict[str, object]:
    return {g.id: g for g in evaluate(design, Results(design), only=GATES)}


def with_geometry(design: Design, geometry: RotorGeometry, *, restate: bool) -> Design:
    """The design on another shaft; ``restate``: its stated mass properties made the geometry's."""
    rotor = dataclasses.replace(design.rotor, geometry=geometry)
    if restate:
        p = mass_properties(geometry)
        rotor = dataclasses.replace(
            rotor,
            mass=p.mass,
            cg_to_pivot=p.cg_to_pivot,
            inertia_transverse=p.inertia_transverse,
            inertia_polar=p.inertia_polar,
        )
    return dataclasses.replace(design, rotor=rotor)


def slender(design: Design) -> Design:
    """The same 0.2 kg on a 4 mm steel shaft 305 mm long, the impeller on its top (properties restated)."""
    g = design.rotor.geometry
    assert g is not None
    d, top = 0.004, 0.3
    shaft = (ShaftSection(top + 0.005, d, 0.0, MATERIALS["steel"]),)
    magnets = g.disks[:3]
    rest = (
        0.2 - sum(x.mass for x in magnets) - MATERIALS["steel"].density * math.pi * d**2 / 4 * (top + 0.005)
    )
    impeller = Disk(top, rest, 1.3366e-4 * rest / 0.135, 1.33 * 1.3366e-4 * rest / 0.135)
    return with_geometry(design, RotorGeometry(shaft, -0.005, (*magnets, impeller)), restate=True)


def test_fan_shaft_spec_is_fan_unstable_yaml_plus_the_shaft(
    unstable_design: Design, fan_shaft: Design
) -> None:
    """configs/fan-shaft.yaml changes nothing of fan-unstable.yaml but the name, the shaft and the disks."""
    fan_design = unstable_design
    assert fan_design.rotor.geometry is None
    assert fan_shaft.rotor.geometry is not None
    same = dataclasses.replace(
        fan_shaft, rotor=dataclasses.replace(fan_shaft.rotor, geometry=None), name=fan_design.name
    )
    assert dataclasses.replace(same, source="", measured=fan_design.measured) == dataclasses.replace(
        fan_design, source=""
    )


def test_fan_with_its_hub_and_shaft_is_rigid(fan_shaft: Design) -> None:
    g = gates_of(fan_shaft)
    v = g["rigid-body-validity"]
    assert v.status == "pass", v.explanation
    b = Results(fan_shaft)["bending"]
    first = b.first
    # a stiff 8 mm steel shaft 60 mm long: its first bending mode is far above 4,000 rpm
    assert first.speed > 20 * fan_shaft.rotor.rated_speed
    assert first.required_margin == pytest.approx(required_margin(math.inf, below=False))  # undamped: 26 %
    assert b.rigid_difference < RIGID_TOLERANCE
    assert v.value == pytest.approx(
        min(first.margin - first.required_margin, RIGID_TOLERANCE - b.rigid_difference)
    )
    assert "bending 1" in v.explanation
    assert "26% required (API 617)" in v.explanation
    assert g["shaft-mass-properties"].status == "pass"
    assert g["shaft-mass-properties"].value < 0.01


def test_slender_shaft_of_the_same_mass_fails_naming_the_mode_and_margin(fan_shaft: Design) -> None:
    d = slender(fan_shaft)
    assert mass_properties(d.rotor.geometry).mass == pytest.approx(0.2)
    g = gates_of(d)
    v = g["rigid-body-validity"]
    assert v.status == "fail"
    assert v.blocking
    first = Results(d)["bending"].first
    assert first.name == "bending 1"
    assert 0 < first.margin < first.required_margin  # above 4,000 rpm, but not by 26 %
    assert first.speed == pytest.approx(4649 * RPM, rel=0.02)  # regression pin (the overhung impeller's mode)
    short = first.required_margin - first.margin
    assert f"bending 1 short of its margin by {short:.1%}" in v.explanation
    assert f"{first.margin:+.1%}" in v.explanation
    assert v.explanation.startswith("The rigid-rotor analyses do not hold")
    assert g["shaft-mass-properties"].status == "pass"  # restated: the failure is the bending


def test_rigid_limit_of_a_stiff_shaft_is_the_rigid_model(fan_shaft: Design) -> None:
    """E x 100 on the fan's supports: the beam's rigid-body eigenvalues are the rigid model's (1e-5).

    Checks the supports' translation (k at the plane, the rest of k_t as a
    moment spring, - m g L at the CG) against ambdesign.rotor.rigid independently.
    """
    g = fan_shaft.rotor.geometry

    def stiffer(factor: float):  # type: ignore[no-untyped-def]
        steel = MATERIALS["steel"]
        stiff = dataclasses.replace(
            steel, youngs_modulus=factor * steel.youngs_modulus, shear_modulus=factor * steel.shear_modulus
        )
        geo = dataclasses.replace(
            g, sections=tuple(dataclasses.replace(s, material=stiff) for s in g.sections)
        )
        return Results(with_geometry(fan_shaft, geo, restate=True))["bending"]

    b, steel = stiffer(1e2), stiffer(1.0)
    assert b.rigid_difference < 1e-5
    assert b.rigid_difference < steel.rigid_difference / 100  # the difference is the shaft's flexibility
    np.testing.assert_allclose(b.rigid_eigenvalues, b.beam_eigenvalues, rtol=1e-5)  # matched one to one
    assert all(len(set(np.round(row, 3))) == 4 for row in b.beam_eigenvalues)


def test_mass_properties_differing_from_the_stated_warn(fan_shaft: Design) -> None:
    g = fan_shaft.rotor.geometry
    heavier = dataclasses.replace(g, disks=(*g.disks[:3], dataclasses.replace(g.disks[3], mass=0.16)))
    gates = gates_of(with_geometry(fan_shaft, heavier, restate=False))
    m = gates["shaft-mass-properties"]
    assert m.status == "warn"  # a failing warning gate (main's status name)
    assert not m.passed
    assert m.severity == "warning"
    assert not m.blocking
    assert m.value == pytest.approx((mass_properties(heavier).mass - 0.2) / 0.2, rel=1e-9)
    assert m.value > MASS_TOLERANCE
    assert "differ from the stated rotor by +12.5% in mass" in m.explanation


def test_without_a_shaft_both_gates_are_not_run(fan_design: Design) -> None:
    g = gates_of(fan_design)
    for gid in GATES:
        assert g[gid].status == "not-run"
        assert "no rotor.shaft in the spec" in g[gid].not_run


def test_bearing_off_the_shaft_is_not_run_with_the_reason(fan_shaft: Design) -> None:
    g = fan_shaft.rotor.geometry
    short = dataclasses.replace(
        g, sections=(dataclasses.replace(g.sections[0], length=0.03),), disks=g.disks[:1]
    )
    v = gates_of(with_geometry(fan_shaft, short, restate=True))["rigid-body-validity"]
    assert v.status == "not-run"
    assert "lies off the shaft" in v.not_run
    assert "bearing I" in v.not_run


def test_bending_result_json_is_finite(fan_shaft: Design) -> None:
    import json

    text = json.dumps(Results(fan_shaft)["bending"].to_dict(), allow_nan=False)
    assert '"computed": true' in text


# --- spec -----------------------------------------------------------------------------------


SHAFT = """
  shaft_bottom: -5 mm
  shaft:
    - {length: 60 mm, outer_diameter: 8 mm, material: steel}
    - {length: 10 mm, outer_diameter: 12 mm, inner_diameter: 4 mm,
       material: {density: 4.43 g/cm^3, youngs_modulus: 113.8 GPa, shear_modulus: 44 GPa}}
  disks:
    - {z: 20 mm, mass: 100 g, inertia_polar: 1e-4 kg*m^2, inertia_transverse: 6e-5 kg*m^2}
"""


def fan_with(text: str) -> str:
    fan = (CONFIGS / "fan.yaml").read_text(encoding="utf-8")
    return fan.replace("  damping_ratio: 0.02 ", text.rstrip("\n") + "\n  damping_ratio: 0.02 ", 1)


def test_shaft_spec_converts_to_si() -> None:
    d = load_spec_text(fan_with(SHAFT), base=CONFIGS)
    g = d.rotor.geometry
    assert g.bottom == pytest.approx(-0.005)
    assert g.top == pytest.approx(0.065)
    assert g.sections[0].material == MATERIALS["steel"]
    assert g.sections[1].inner_diameter == pytest.approx(0.004)
    assert g.sections[1].material.density == pytest.approx(4430.0)
    assert g.sections[1].material.youngs_modulus == pytest.approx(113.8e9)
    assert g.disks[0].mass == pytest.approx(0.1)


@pytest.mark.parametrize(
    ("text", "where", "expected"),
    [
        (SHAFT.replace("z: 20 mm", "z: 90 mm"), "rotor.disks[0].z", "expected a disk on the shaft"),
        (
            SHAFT.replace("inner_diameter: 4 mm", "inner_diameter: 12 mm"),
            "rotor.shaft[1]",
            "inner_diameter < outer_diameter",
        ),
        (
            SHAFT.replace("material: steel", "material: wood"),
            "rotor.shaft[0].material",
            "expected a material name (steel, aluminium, titanium)",
        ),
        (
            SHAFT.replace("shear_modulus: 44 GPa", "shear_modulus: 20 GPa"),
            "rotor.shaft[1].material",
            "Poisson",
        ),
        (SHAFT.replace("length: 60 mm", "length: 60 kg"), "rotor.shaft[0].length", "instead received"),
        (
            "\n  disks:\n    - {z: 20 mm, mass: 100 g, inertia_polar: 1e-4 kg*m^2, "
            "inertia_transverse: 6e-5 kg*m^2}\n",
            "rotor",
            "expected rotor.shaft with rotor.disks",
        ),
    ],
)
def test_bad_shaft_specs_are_located_problems(text: str, where: str, expected: str) -> None:
    with pytest.raises(SpecError) as info:
        load_spec_text(fan_with(text), file="fan.yaml", base=CONFIGS)
    msgs = [str(p) for p in info.value.problems]
    assert any(where in m and expected in m for m in msgs), msgs
    assert all(m.startswith("fan.yaml:") for m in msgs)


# --- figures, report, bundled copy ----------------------------------------------------------


def test_mode_shape_figure_draws_the_result(fan_shaft: Design) -> None:
    from ambdesign.plots.bending import plot_bending_modes

    b = Results(fan_shaft)["bending"]
    ax = plot_bending_modes(b).axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_label().startswith("bending")]
    assert len(lines) == len(b.shapes) == 3
    for ln, u, w in zip(lines, b.shapes, b.shape_frequencies, strict=True):
        np.testing.assert_allclose(ln.get_xdata(), b.z * 1e3)
        np.testing.assert_allclose(ln.get_ydata(), u)
        assert f"{w * 60 / (2 * math.pi):,.0f} rpm" in ln.get_label()
        assert np.max(np.abs(u)) == pytest.approx(1.0)


def test_campbell_figure_draws_the_branches_and_the_critical(fan_shaft: Design) -> None:
    from ambdesign.plots.bending import plot_campbell_bending

    d = slender(fan_shaft)
    b = Results(d)["bending"]
    ax = plot_campbell_bending(b).axes[0]
    by_label = {ln.get_label(): ln for ln in ax.get_lines()}
    np.testing.assert_allclose(by_label["bending 1 forward"].get_ydata(), b.forward[0] * 60 / (2 * math.pi))
    np.testing.assert_allclose(by_label["bending 1 backward"].get_ydata(), b.backward[0] * 60 / (2 * math.pi))
    assert b.speed[-1] >= 1.25 * b.first.speed * (1 - 1e-12)  # the axis runs past the critical
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "bending 1 critical 4,6" in texts
    assert f"margin {b.first.margin:+.0%}" in texts


def test_figures_without_a_shaft_say_why(fan_design: Design) -> None:
    from ambdesign.plots.bending import plot_bending_modes, plot_campbell_bending

    b = Results(fan_design)["bending"]
    for fn in (plot_bending_modes, plot_campbell_bending):
        ax = fn(b).axes[0]
        assert not ax.get_lines()
        assert "no rotor.shaft in the spec" in ax.texts[0].get_text()


def test_report_section_is_built_with_a_shaft_and_omitted_without(
    fan_design: Design, fan_shaft: Design
) -> None:
    from ambdesign.gates.verdict import run_check
    from ambdesign.report.document import Omit
    from ambdesign.report.sections import Context, sections

    fn = sections()["bending"].fn
    r = Results(fan_design)
    omitted = fn(Context(fan_design, r, run_check(fan_design, spec_label="fan.yaml", results=r)))
    assert isinstance(omitted, Omit)
    assert "no rotor.shaft" in omitted.reason
    r = Results(fan_shaft)
    body = fn(Context(fan_shaft, r, run_check(fan_shaft, spec_label="fan-shaft.yaml", results=r), "bending"))
    assert "first bending critical 245," in body.summary
    tables = [blk for blk in body.blocks if hasattr(blk, "rows")]
    assert any("rigid-body-validity" in " ".join(row) for t in tables for row in t.rows)


def test_bundled_copy_of_fan_shaft_is_identical() -> None:
    from importlib.resources import files

    bundled = (files("ambdesign") / "data" / "fan-shaft.yaml").read_text(encoding="utf-8")
    assert bundled == (CONFIGS / "fan-shaft.yaml").read_text(encoding="utf-8")


def test_fixed_point_rigid_model_puts_every_stiffness_at_o(fan_shaft: Design) -> None:
    """rotor.model: fixed-point: the beam carries the totals at O, k_r radial and k_t as moment."""
    d = dataclasses.replace(fan_shaft, rotor=dataclasses.replace(fan_shaft.rotor, model="fixed-point"))
    r = Results(d)
    b = r["bending"]
    assert [s.z for s in b.supports] == [0.0]
    bearings = r["bearings"]
    assert b.supports[0].radial_stiffness == pytest.approx(bearings.radial_stiffness, rel=1e-12)
    assert b.supports[0].moment_stiffness == pytest.approx(bearings.tilt_stiffness, rel=1e-12)
    assert "fixed-point" in b.note
    assert gates_of(d)["rigid-body-validity"].ran


def test_gate_order_is_the_module_order_whatever_was_imported_first() -> None:
    """This module imports ambdesign.gates.bending before any registry call; the report order holds."""
    import subprocess
    import sys

    code = (
        "import ambdesign.gates.bending\n"
        "from ambdesign.gates import GATE_MODULES, definitions\n"
        "mods = [d.fn.__module__ for d in definitions().values()]\n"
        "assert mods == sorted(mods, key=GATE_MODULES.index), mods\n"
        "print(list(definitions())[:2])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert "static-stability" in out.stdout
