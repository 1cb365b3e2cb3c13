"""Passive ring bearings: closed forms, limits, invariants, the fan geometry, CLI, plot, gate.

The magpylib cross-checks are in tests/test_passive_reference.py.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import scipy.special as sp
import yaml
from scipy.integrate import quad
from typer.testing import CliRunner

from ambdesign.errors import DesignError, OutputExistsError, SpecError
from ambdesign.magnets import elliptic
from ambdesign.magnets import rings as passive
from ambdesign.model import PassiveBearing, Ring
from ambdesign.spec import load_spec, load_spec_text

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"  # its passive bearings carry the chosen rings (use: stated)
BR = 1.23


def pair(*, gap: float = 2e-3, j2: float = BR, r_in: float = 4e-3, r_out: float = 10e-3,
         h: float = 4e-3, z: float = 0.0) -> PassiveBearing:
    """Rotor ring at z, an equal stator ring above it."""
    return PassiveBearing(
        "pair",
        rotor_rings=(Ring(r_in, r_out, h, z, BR),),
        stator_rings=(Ring(r_in, r_out, h, z + h + gap, j2),),
    )


def concentric(offset: float) -> PassiveBearing:
    """Rotor ring inside an equal-height stator ring, same polarization (repelling)."""
    return PassiveBearing(
        "conc",
        rotor_rings=(Ring(6e-3, 10e-3, 3e-3, offset, BR),),
        stator_rings=(Ring(11e-3, 15e-3, 3e-3, 0.0, BR),),
    )


def shifted(b: PassiveBearing, dz: float) -> PassiveBearing:
    return dataclasses.replace(
        b, rotor_rings=tuple(dataclasses.replace(r, z=r.z + dz) for r in b.rotor_rings)
    )


# --- elliptic integrals (Carlson 1995, DLMF 19) against scipy.special ---------------------------


def test_elliptic_integrals_match_scipy() -> None:
    m = np.concatenate([np.linspace(0.0, 0.999, 400), 1.0 - np.logspace(-14, -2, 40)])
    k, e = elliptic.ellipkm_e(m)
    np.testing.assert_allclose(k, sp.ellipk(m), rtol=2e-14)
    np.testing.assert_allclose(e, sp.ellipe(m), rtol=2e-14)
    np.testing.assert_allclose(elliptic.ellipk(m), sp.ellipk(m), rtol=2e-14)
    rng = np.random.default_rng(1)
    x, y, z = rng.random(300), rng.random(300), rng.random(300) + 0.1
    p = 3 * rng.random(300) + 1e-6
    np.testing.assert_allclose(elliptic.elliprf(x, y, z), sp.elliprf(x, y, z), rtol=4e-15)
    np.testing.assert_allclose(elliptic.elliprd(x, y, z), sp.elliprd(x, y, z), rtol=4e-15)
    np.testing.assert_allclose(elliptic.elliprj(x, y, z, p), sp.elliprj(x, y, z, p), rtol=1e-14)
    n = np.linspace(-3.0, 0.99, 50)
    mm = np.linspace(0.0, 0.99, 50)
    pi_ref = sp.ellipk(mm) + n / 3 * sp.elliprj(0.0, 1 - mm, 1.0, 1 - n)
    np.testing.assert_allclose(elliptic.ellippi(n, mm), pi_ref, rtol=1e-14)
    # Pi(0 | m) = K(m) and Pi(n | 0) = pi / (2 sqrt(1 - n)) (DLMF 19.6.1, 19.6.3)
    np.testing.assert_allclose(elliptic.ellippi(0.0, mm), sp.ellipk(mm), rtol=1e-15)
    np.testing.assert_allclose(elliptic.ellippi(n, 0.0), np.pi / (2 * np.sqrt(1 - n)), rtol=1e-14)


def test_mu_0_is_codata() -> None:
    import scipy.constants

    assert scipy.constants.mu_0 == passive.MU_0


# --- loop kernels --------------------------------------------------------------------------------


@pytest.mark.parametrize(("a", "b"), [(0.01, 0.01), (0.01, 0.015), (0.02, 0.005)])
def test_loop_kernels_are_derivative_and_integral_of_the_mutual_inductance(a: float, b: float) -> None:
    u = np.array([-0.01, 0.0005, 0.003, 0.02])
    aa, bb = np.full_like(u, a), np.full_like(u, b)
    h = 1e-7
    num = (passive.loop_mutual(aa, bb, u + h) - passive.loop_mutual(aa, bb, u - h)) / (2 * h)
    np.testing.assert_allclose(passive.loop_mutual_du(aa, bb, u), num, rtol=1e-6)
    def n_of(x: float) -> float:
        return float(passive.loop_mutual_integral(np.array([a]), np.array([b]), np.array([x]))[0])

    u0 = 0.0005  # away from the log singularity of M at u = 0 when a = b
    for ui in u[u > 0]:
        ref, _ = quad(lambda s: float(passive.loop_mutual(np.array(a), np.array(b), np.array(s))),
                      u0, ui, epsabs=0, epsrel=1e-12, limit=200)
        assert n_of(ui) - n_of(u0) == pytest.approx(ref, rel=1e-9, abs=1e-18)
        assert n_of(-ui) == pytest.approx(-n_of(ui), rel=1e-14)  # odd
    assert n_of(0.0) == 0.0


def test_loop_mutual_far_field_is_dipole_dipole() -> None:
    # M -> mu_0 pi a^2 b^2 / (2 z^3) for z >> a, b (two coaxial magnetic dipoles)
    a, b, z = 1e-3, 2e-3, 0.5
    m = float(passive.loop_mutual(np.array(a), np.array(b), np.array(z)))
    assert m == pytest.approx(math.pi * a**2 * b**2 / (2 * z**3), rel=1e-4)


# --- bearing properties: limits and invariants ---------------------------------------------------


def test_far_field_force_is_dipole_dipole() -> None:
    # coaxial dipoles m = J V / mu_0: F = -3 mu_0 m1 m2 / (2 pi z^4) (attracting when aligned)
    r, h, z = 2e-3, 2e-3, 0.2
    b = PassiveBearing("d", rotor_rings=(Ring(0.0, r, h, 0.0, BR),),
                       stator_rings=(Ring(0.0, r, h, z, BR),))
    m = BR * math.pi * r**2 * h / passive.MU_0
    f = passive.compute_bearing(b).axial_force
    # finite size of the cylinders: O((r/z)^2)
    assert f == pytest.approx(3 * passive.MU_0 * m * m / (2 * math.pi * z**4), rel=1e-3)


@pytest.mark.parametrize("b", [pair(), pair(j2=-BR), concentric(0.4e-3), concentric(-1e-3)])
def test_axial_stiffness_is_the_derivative_of_the_force_and_obeys_earnshaw(b: PassiveBearing) -> None:
    r = passive.compute_bearing(b)
    h = 1e-7
    fd = (passive.compute_bearing(shifted(b, h)).axial_force
          - passive.compute_bearing(shifted(b, -h)).axial_force) / (2 * h)
    assert r.axial_instability == pytest.approx(fd, rel=1e-6)
    # Earnshaw for rigid coaxial magnets: dF_z/dz = 2 k_r
    assert abs(r.earnshaw_residual) < 1e-12
    assert r.axial_instability == pytest.approx(2 * r.radial_stiffness, rel=1e-12)


def test_signs_attraction_and_repulsion() -> None:
    att = passive.compute_bearing(pair())
    assert att.axial_force > 0  # the stator above pulls the rotor up
    assert att.radial_stiffness > 0
    assert att.axial_instability > 0
    rep = passive.compute_bearing(pair(j2=-BR))
    assert rep.axial_force < 0
    assert rep.radial_stiffness < 0
    conc = passive.compute_bearing(concentric(-0.2e-3))
    assert conc.radial_stiffness > 0  # concentric repelling rings centre radially
    assert conc.axial_force < 0  # rotor below: pushed further down


def test_force_is_odd_in_offset_for_identical_heights() -> None:
    for d in (0.1e-3, 0.5e-3, 2e-3):
        fp = passive.compute_bearing(concentric(d)).axial_force
        fm = passive.compute_bearing(concentric(-d)).axial_force
        assert fp == pytest.approx(-fm, rel=1e-12)
    assert abs(passive.compute_bearing(concentric(0.0)).axial_force) < 1e-12


def test_scaling_with_size_and_polarization() -> None:
    # all lengths x s: F x s^2, k x s, k_t x s^3; F bilinear in J1 J2
    b, s = concentric(0.3e-3), 1.7
    r1 = passive.compute_bearing(b, pivot=-0.01)

    def scale(ring: Ring) -> Ring:
        return Ring(ring.inner_radius * s, ring.outer_radius * s, ring.height * s, ring.z * s,
                    ring.polarization)

    big = PassiveBearing("s", rotor_rings=tuple(map(scale, b.rotor_rings)),
                         stator_rings=tuple(map(scale, b.stator_rings)))
    r2 = passive.compute_bearing(big, pivot=-0.01 * s)
    assert r2.axial_force == pytest.approx(r1.axial_force * s**2, rel=1e-10)
    assert r2.radial_stiffness == pytest.approx(r1.radial_stiffness * s, rel=1e-10)
    assert r2.tilt_stiffness == pytest.approx(r1.tilt_stiffness * s**3, rel=1e-9)
    assert r2.coupling == pytest.approx(r1.coupling * s**2, rel=1e-9)
    half = dataclasses.replace(
        b, stator_rings=tuple(dataclasses.replace(r, polarization=r.polarization / 2)
                              for r in b.stator_rings))
    r3 = passive.compute_bearing(half, pivot=-0.01)
    assert r3.axial_force == pytest.approx(r1.axial_force / 2, rel=1e-12)
    assert r3.tilt_stiffness == pytest.approx(r1.tilt_stiffness / 2, rel=1e-12)


def test_parallel_axis_rule_for_the_pivot() -> None:
    # k_t(p) = k_t(e) + (e - p) F_z + (e - p)^2 k_r, e and k_t(e) independent of the pivot
    b = pair(z=0.03)
    rs = [passive.compute_bearing(b, pivot=p) for p in (-0.02, 0.0, 0.025, 0.05)]
    for r in rs:
        assert r.tilt_centre == pytest.approx(rs[0].tilt_centre, rel=1e-9)
        assert r.tilt_stiffness_centre == pytest.approx(rs[0].tilt_stiffness_centre, rel=1e-7, abs=1e-9)
        d = r.tilt_centre - r.pivot
        assert r.tilt_stiffness == pytest.approx(
            r.tilt_stiffness_centre + d * r.axial_force + d * d * r.radial_stiffness, rel=1e-9)
        assert r.coupling == pytest.approx(d * r.radial_stiffness, rel=1e-9)


def test_quadrature_has_converged() -> None:
    design = load_spec(FAN)
    for b in design.passive_bearings:
        m1 = passive._moments(b, 0.0, passive.QUADRATURE_NODES)
        m2 = passive._moments(b, 0.0, 4 * passive.QUADRATURE_NODES)
        assert m1.tilt == pytest.approx(m2.tilt, rel=1e-9)
        assert m1.coupling == pytest.approx(m2.coupling, rel=1e-9)


def test_overlapping_rings_and_missing_geometry_are_rejected() -> None:
    b = pair(gap=-1e-3)
    with pytest.raises(DesignError, match="overlapping"):
        passive.compute_bearing(b)
    with pytest.raises(DesignError, match="expected rotor and stator ring geometry"):
        passive.compute_bearing(PassiveBearing("x"))


def test_calculator_import_stays_light() -> None:
    code = ("import sys, ambdesign.magnets.rings; "
            "print(any(m in sys.modules for m in ('scipy', 'scipy.special', 'magpylib', 'matplotlib')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --- the fan geometry (configs/fan.yaml, beside Table 1): Table 1 as close as rigid magnets allow


def test_fan_geometry_reproduces_table_1_where_rigid_magnets_can() -> None:
    d = load_spec(FAN)
    r1, r2 = (passive.compute_bearing(b) for b in d.passive_bearings)
    # Table 1, bearing I: 8,000 N/m, 16.62 N m/rad, 49.44 N reached; 26,300 N/m cannot (Earnshaw)
    assert r1.axial_force == pytest.approx(49.44, rel=1e-3)
    assert r1.radial_stiffness == pytest.approx(8000, rel=1e-3)
    assert r1.tilt_stiffness == pytest.approx(16.62, rel=1e-3)
    assert r1.axial_instability == pytest.approx(16000, rel=1e-3)
    # bearing II (found by configs/fan-rings.design.yaml): all four Table 1 values within the 3 % of
    # its finite elements, the force downward, and Earnshaw exact for rigid magnets
    assert r2.radial_stiffness == pytest.approx(38000, rel=0.03)
    assert r2.tilt_stiffness == pytest.approx(1.4, rel=0.03)
    assert r2.axial_instability == pytest.approx(74400, rel=0.03)
    assert r2.axial_force == pytest.approx(-21.2, rel=0.03)
    assert r2.axial_instability == pytest.approx(2 * r2.radial_stiffness, rel=1e-9)
    # the paper's 0.5 mm radial air gap between the stacks
    ii = d.passive_bearings[1]
    gap = ii.stator_rings[0].inner_radius - ii.rotor_rings[0].outer_radius
    assert gap == pytest.approx(0.5e-3, rel=1e-9)


def test_fan_geometry_totals_when_the_analyses_use_the_rings() -> None:
    # the bundled fan keeps Table 1 in the analyses (use: stated); with use: geometry its rings
    # give the totals: Figure 4's 18.02 N m/rad passive tilt (+ 0.01 active) within the 3 % of
    # Table 1's finite elements (17.98: bearing II's 1.362 against 1.4), Earnshaw's k_p = 2 k_r
    from ambdesign.magnets.bearings import totals

    d = load_spec(FAN)
    assert [(b.use, b.has_geometry) for b in d.passive_bearings] == [("stated", True)] * 2
    geo = dataclasses.replace(
        d, passive_bearings=tuple(dataclasses.replace(b, use="geometry") for b in d.passive_bearings))
    t = totals(geo)
    assert [p.source for p in t.passive] == ["geometry", "geometry"]
    computed = [passive.compute_bearing(b) for b in geo.passive_bearings]
    assert t.radial_stiffness == pytest.approx(sum(c.radial_stiffness for c in computed) + 1000, rel=1e-12)
    assert t.tilt_stiffness - t.active_tilt_stiffness == pytest.approx(18.02, rel=0.03)
    assert t.axial_instability == pytest.approx(2 * (t.radial_stiffness - 1000), rel=1e-6)
    assert t.axial_force == pytest.approx(sum(c.axial_force for c in computed), rel=1e-12)


def test_fan_rings_are_what_design_fan_passive_writes() -> None:
    # configs/fan.yaml's passive_bearings section is generated: after changing the solver in
    # benchmarks/design_fan_passive.py run it with --write (rewrites both copies of the fan)
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "design_fan_passive", ROOT / "benchmarks" / "design_fan_passive.py")
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    fan = FAN.read_text(encoding="utf-8")
    assert mod.with_section(fan, mod.design()) == fan
    assert mod.FAN_SPECS[0] == FAN


def test_ring_count_study_has_the_papers_ordering() -> None:
    # paper footnote 1: 3+3 33,450 < 3+4 38,000 < 4+4 44,510 N/m, 4+4 excessive axial instability
    from ambdesign.spec.variants import study_variants

    params, variants = study_variants(
        FAN, ["II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4"])
    st = passive.study(variants, parameters=tuple(params), studied=("II",))
    k = {p.label: next(b for b in p.bearings if b.name == "II") for p in st.points}
    assert k["3+3"].radial_stiffness < k["3+4"].radial_stiffness < k["4+4"].radial_stiffness
    assert k["4+4"].axial_instability > 1.25 * k["3+4"].axial_instability


# --- spec: the stack's `bottom` ------------------------------------------------------------------


def _stack_spec(stack: str) -> str:
    """The fan with bearing II's stacks replaced by a 3-ring rotor stack at z = 0 and ``stack``."""
    text, n = re.subn(
        r"^    rotor_stack: \{[^}]*\}\n    stator_stack: \{[^}]*\}\n",
        lambda _: "    rotor_stack: {count: 3, inner_radius: 10 mm, outer_radius: 14 mm, height: 3 mm,"
        " z: 0 mm}\n    stator_stack: " + stack + "\n",
        FAN.read_text(), flags=re.MULTILINE,
    )
    assert n == 1
    return text


def test_stack_bottom_sets_the_centre() -> None:
    d = load_spec_text(
        _stack_spec("{count: 4, inner_radius: 15 mm, outer_radius: 20 mm, height: 3 mm, bottom: -4.5 mm}"),
        base=ROOT / "configs")
    zs = [r.z for r in d.passive_bearings[1].stator_rings]
    np.testing.assert_allclose(zs, [-3e-3, 0.0, 3e-3, 6e-3], atol=1e-15)
    pol = [r.polarization for r in d.passive_bearings[1].stator_rings]
    assert pol == [BR, -BR, BR, -BR]


@pytest.mark.parametrize("extra", ["", ", z: 0 mm, bottom: 1 mm"])
def test_stack_needs_exactly_one_of_z_and_bottom(extra: str) -> None:
    with pytest.raises(SpecError, match="exactly one of z"):
        load_spec_text(
            _stack_spec("{count: 2, inner_radius: 15 mm, outer_radius: 20 mm, height: 3 mm" + extra + "}"),
            base=ROOT / "configs")


# --- gate, CLI, plot ------------------------------------------------------------------------------


def test_earnshaw_gate_on_the_papers_stated_values() -> None:
    from ambdesign.analyses import Results
    from ambdesign.gates import NotRun
    from ambdesign.gates.passive import earnshaw_consistency

    d = load_spec(FAN)
    m = earnshaw_consistency(d, Results(d))
    assert m is not None
    assert m.value == pytest.approx((26300 - 16000) / 26300, rel=1e-12)  # bearing I, 39 %
    assert "bearing I" in m.explanation
    stripped = dataclasses.replace(
        d, passive_bearings=tuple(dataclasses.replace(b, stated=None) for b in d.passive_bearings))
    skipped = earnshaw_consistency(stripped, Results(stripped))
    assert isinstance(skipped, NotRun)  # nothing stated to compare: the gate does not run, and says why
    assert "radial_stiffness and axial_instability" in skipped.reason


def test_cli_passive_table_study_json_and_plot(tmp_path: Path) -> None:
    from ambdesign.cli.app import app

    runner = CliRunner()
    res = runner.invoke(app, ["passive"])
    assert res.exit_code == 0, res.output
    assert "breaks Earnshaw" in res.output
    assert "use the stated values of I, II" in res.output
    out, fig = tmp_path / "p.json", tmp_path / "p.png"
    res = runner.invoke(app, [  # the bundled fan carries its rings: studies need no other spec
        "passive", "--study", "II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4",
        "--json", str(out), "--plot", str(fig)])
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text())
    assert [p["label"] for p in doc["study"]["points"]] == ["3+3", "3+4", "4+4"]
    b1 = doc["bearings"][0]
    assert b1["source"] == "geometry"
    assert b1["in_use"] == "stated"  # the bundled fan keeps Table 1 in the analyses
    assert b1["difference"]["axial_instability"] == pytest.approx(16000 / 26300 - 1, abs=2e-3)
    assert doc["total"]["tilt_stiffness"] == pytest.approx(18.02, rel=0.03)
    assert fig.stat().st_size > 0
    res = runner.invoke(app, ["passive", str(FAN), "--json", str(out)])
    assert isinstance(res.exception, OutputExistsError)  # exists, no --force


@pytest.mark.parametrize("bad", ["II.rotor_stack.count", "II.rotor_stack.count+II.z=3", "XX.a=1",
                                 "II.rotor_stack.count=2.5"])
def test_cli_study_bad_input_exits_2(bad: str) -> None:
    from ambdesign.cli.app import main

    with pytest.raises(SystemExit) as exc:
        main(["passive", str(FAN), "--study", bad])
    assert exc.value.code == 2


def test_cli_study_of_stated_only_bearings_exits_2(
    tmp_path: Path, write_spec: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    from ambdesign.cli.app import main

    data = yaml.safe_load(FAN.read_text())
    for b in data["passive_bearings"]:  # Table 1 only, as the paper gives it
        for key in ("use", "remanence", "rotor_rings", "stator_rings", "rotor_stack", "stator_stack"):
            b.pop(key, None)
    spec = write_spec(tmp_path, yaml.safe_dump(data, sort_keys=False), "stated-only.yaml")
    assert not any(b.has_geometry for b in load_spec(spec).passive_bearings)
    with pytest.raises(SystemExit) as exc:
        main(["passive", str(spec), "--study", "rotor.bearing_gap=0.5 mm,0.6 mm"])
    assert exc.value.code == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "expected passive bearings with ring geometry" in err
    assert "only stated values" in err
    assert "fan-geometry.yaml" not in err


def test_plot_tradeoff_data() -> None:
    from ambdesign.plots.passive import plot_tradeoff
    from ambdesign.spec.variants import study_variants

    params, variants = study_variants(FAN, ["II.rotor_stack.count=3,4"])
    st = passive.study(variants, parameters=tuple(params), studied=("II",))
    fig = plot_tradeoff(st)
    ax = fig.axes[0]
    line = ax.lines[0]
    ks = [next(b for b in p.bearings if b.name == "II") for p in st.points]
    np.testing.assert_allclose(line.get_xdata(), [b.axial_instability for b in ks])
    np.testing.assert_allclose(line.get_ydata(), [b.radial_stiffness for b in ks])
    assert "N/m" in ax.get_xlabel()
    assert "N/m" in ax.get_ylabel()


def test_cli_pivot_moves_the_tilt_and_drops_its_difference() -> None:
    from ambdesign.cli.app import app

    res = CliRunner().invoke(app, ["passive", str(FAN), "--pivot", "10 mm", "--json", "-"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["pivot"] == pytest.approx(0.01)
    b = doc["bearings"][0]
    assert b["difference"]["tilt_stiffness"] is None
    d = load_spec(FAN).passive_bearings[0]
    assert b["values"]["tilt_stiffness"] == pytest.approx(
        passive.compute_bearing(d, pivot=0.01).tilt_stiffness, rel=1e-12)


def _swap(b: PassiveBearing) -> PassiveBearing:
    return PassiveBearing(b.name, rotor_rings=b.stator_rings, stator_rings=b.rotor_rings)


@pytest.mark.parametrize("seed", range(6))
def test_newtons_third_law_couples_the_charge_and_current_models(seed: int) -> None:
    # the rotor is a target of face charges, the stator a source of current sheets: swapping
    # them evaluates the same interaction through the other model, so F must change sign and
    # k_r, dF_z/dz must stay (relative displacement)
    rng = np.random.default_rng(seed)
    r_in = rng.uniform(0.0, 8e-3, 2)
    r_out = r_in + rng.uniform(1e-3, 8e-3, 2)
    h = rng.uniform(1e-3, 6e-3, 2)
    dz = (h.sum() / 2 + rng.uniform(0.3e-3, 5e-3)) * rng.choice([-1.0, 1.0])
    if seed % 2:  # concentric: the stator ring outside the rotor ring, axially overlapping
        r_in[1] = r_out[0] + rng.uniform(0.3e-3, 3e-3)
        r_out[1] = r_in[1] + rng.uniform(1e-3, 8e-3)
        dz = rng.uniform(-2e-3, 2e-3)
    b = PassiveBearing(
        "rnd",
        rotor_rings=(Ring(r_in[0], r_out[0], h[0], 0.0, BR),),
        stator_rings=(Ring(r_in[1], r_out[1], h[1], dz, BR * rng.choice([-1.0, 1.0])),),
    )
    r, s = passive.compute_bearing(b), passive.compute_bearing(_swap(b))
    assert s.axial_force == pytest.approx(-r.axial_force, rel=1e-10)
    assert s.radial_stiffness == pytest.approx(r.radial_stiffness, rel=1e-10)
    assert s.axial_instability == pytest.approx(r.axial_instability, rel=1e-10)
