"""Campbell diagram and critical speeds (ambdesign.rotor.campbell), the campbell command and plot."""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign.analyses import Results
from ambdesign.cli.app import app
from ambdesign.magnets.bearings import totals
from ambdesign.model import Design, GateConfig
from ambdesign.rotor import bounds
from ambdesign.rotor.campbell import (
    amplification_factor,
    branch_frequencies,
    campbell,
    campbell_of_design,
    eigensolve,
    required_margin,
    separation_margin,
    with_tilt_stiffness,
)
from ambdesign.rotor.rigid import assemble

RPM = 60 / (2 * np.pi)


def undamped(design: Design) -> Design:
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, damping_ratio=0.0))


def branch(c, name):
    return next(b for b in c.branches if b.name == name)


# --- tier 1: closed forms ---------------------------------------------------------------


@pytest.mark.parametrize("ia", [1.4e-4, 1.4e-5, 3.5e-4])
def test_tilt_eigenvalues_equal_eq5_closed_form(fan_fixed: Design, ia: float) -> None:
    """Undamped fixed-point tilt whirl = square root of the paper's eq. 5, to 1e-9 relative."""
    d = undamped(dataclasses.replace(fan_fixed, rotor=dataclasses.replace(fan_fixed.rotor, inertia_polar=ia)))
    b = totals(d)
    speed = np.linspace(0.0, 600.0, 301)
    c = campbell(assemble(d, b), speed, operating_range=(0.0, d.rotor.rated_speed))
    expected = np.array([bounds.tilt_whirl(d.rotor, b.tilt_stiffness, w) for w in speed])
    np.testing.assert_allclose(branch(c, "tilt forward").frequency, expected[:, 0], rtol=1e-9)
    np.testing.assert_allclose(branch(c, "tilt backward").frequency, expected[:, 1], rtol=1e-9)
    # eq. 5 itself: w^2 = (2 I_t K + W^2 I_a^2 +- sqrt(W^4 I_a^4 + 4 I_t K W^2 I_a^2)) / (2 I_t^2)
    K = b.tilt_stiffness - bounds.tilt_stability_bound(d.rotor)
    it = d.rotor.inertia_transverse
    root = np.sqrt(speed**4 * ia**4 + 4 * it * K * speed**2 * ia**2)
    w2 = (2 * it * K + speed**2 * ia**2 + np.array([root, -root])) / (2 * it**2)
    np.testing.assert_allclose(branch(c, "tilt forward").frequency ** 2, w2[0], rtol=1e-9)
    np.testing.assert_allclose(branch(c, "tilt backward").frequency ** 2, w2[1], rtol=1e-9)


def test_zero_speed_frequencies_are_the_non_spinning_ones(fan_fixed: Design) -> None:
    d = undamped(fan_fixed)
    b = totals(d)
    f, zeta, _ = branch_frequencies(assemble(d, b), np.array([0.0]))
    k_tilt = b.tilt_stiffness - bounds.tilt_stability_bound(d.rotor)
    radial = math.sqrt(b.radial_stiffness / d.rotor.mass)
    tilt = math.sqrt(k_tilt / d.rotor.inertia_transverse)
    # order: backward radial, backward tilt, forward radial, forward tilt
    np.testing.assert_allclose(f[0], [radial, tilt, radial, tilt], rtol=1e-12)
    np.testing.assert_allclose(zeta, 0.0, atol=1e-12)


def test_harmonic_crossings(fan_fixed: Design) -> None:
    """2x crossing of the forward tilt branch: w_f(W) = 2 W, i.e. K = W^2 (4 I_t - 2 I_a)."""
    d = undamped(fan_fixed)
    d = dataclasses.replace(d, analysis=dataclasses.replace(d.analysis, harmonics=(1.0, 2.0)))
    b = totals(d)
    c = campbell_of_design(d, b)
    K = b.tilt_stiffness - bounds.tilt_stability_bound(d.rotor)
    it, ia = d.rotor.inertia_transverse, d.rotor.inertia_polar
    two = [x for x in c.critical(harmonic=2.0) if x.branch == "tilt forward"]
    assert len(two) == 1
    assert two[0].speed == pytest.approx(math.sqrt(K / (4 * it - 2 * ia)), rel=1e-9)
    assert not two[0].unbalance_excited


# --- tier 3: the paper's numbers ----------------------------------------------------------


def test_fan_tilt_crossings_printed_polar_inertia(fan_fixed: Design) -> None:
    """Printed I_a = 1.4e-4: 3,201 rpm forward, 1,930 rpm backward (physics notes sec. 2)."""
    d = undamped(fan_fixed)
    b = totals(d)
    c = Results(d)["campbell"]
    fwd = c.critical(direction="forward")
    tilt_f = next(x for x in fwd if x.branch == "tilt forward")
    tilt_b = next(x for x in c.critical(direction="backward") if x.branch == "tilt backward")
    cf, cb = bounds.tilt_crossings(d.rotor, b.tilt_stiffness)
    assert tilt_f.speed == pytest.approx(cf, rel=1e-9)
    assert tilt_b.speed == pytest.approx(cb, rel=1e-9)
    # published, at the paper's 18.02 N m/rad (Table 1 without the active bearing's 0.01)
    c18 = campbell(with_tilt_stiffness(d, b, 18.02), c.speed, operating_range=c.operating_range)
    assert round(next(x for x in c18.critical_speeds if x.branch == "tilt forward").speed * RPM) == 3201
    assert round(next(x for x in c18.critical_speeds if x.branch == "tilt backward").speed * RPM) == 1930
    assert tilt_f.unbalance_excited
    assert not tilt_b.unbalance_excited


def test_fan_tilt_crossings_implied_polar_inertia(fan_fixed_ia_1p4e5: Design) -> None:
    """I_a = 1.4e-5 (what the paper's 55 N m/rad follows from): 2,394 / 2,285 rpm."""
    d = undamped(fan_fixed_ia_1p4e5)
    b = totals(d)
    c = campbell(with_tilt_stiffness(d, b, 18.02), np.linspace(0, 600, 400), operating_range=(0, 420.0))
    f = next(x for x in c.critical_speeds if x.branch == "tilt forward")
    bk = next(x for x in c.critical_speeds if x.branch == "tilt backward")
    assert round(f.speed * RPM) == 2394
    assert round(bk.speed * RPM) == 2285


def test_radial_resonance_of_47000_n_per_m_is_4630_rpm(fan_fixed: Design) -> None:
    d = undamped(fan_fixed)
    assert totals(d).radial_stiffness == pytest.approx(47_000)
    c = Results(d)["campbell"]
    radial = [x for x in c.critical_speeds if x.mode_type == "radial"]
    assert {x.direction for x in radial} == {"forward", "backward"}
    for x in radial:
        assert x.speed * RPM == pytest.approx(4630, abs=1.0)
        assert x.speed == pytest.approx(math.sqrt(47_000 / 0.2), rel=1e-9)


def test_figure_4_overlays(fan_fixed: Design) -> None:
    d = undamped(fan_fixed)
    b = totals(d)
    c = campbell_of_design(d, b, tilt_stiffnesses=(1.0, 8.0, 18.02))
    assert [o.tilt_stiffness for o in c.overlays] == [1.0, 8.0, 18.02]
    for o in c.overlays:
        cf, cb = bounds.tilt_crossings(d.rotor, o.tilt_stiffness)
        got = {x.branch: x.speed for x in o.critical_speeds}
        assert got["tilt forward"] == pytest.approx(cf, rel=1e-9)
        assert got["tilt backward"] == pytest.approx(cb, rel=1e-9)


# --- tier 2: invariants, API 684 ------------------------------------------------------------


def test_batched_equals_per_speed_loop(fan_design: Design) -> None:
    d = dataclasses.replace(
        fan_design,
        passive_bearings=tuple(
            dataclasses.replace(p, position=z)
            for p, z in zip(fan_design.passive_bearings, (0.035, 0.004), strict=True)
        ),
    )
    model = assemble(d, totals(d))
    assert model.assembly == "free"
    speed = np.linspace(0, 600, 25)
    lam, _ = eigensolve(model, speed)
    a = model.state_matrices(speed)
    for k in range(speed.size):
        np.testing.assert_allclose(
            np.sort_complex(lam[k]), np.sort_complex(np.linalg.eigvals(a[k])), rtol=1e-10
        )


def test_free_rotor_branches_are_continuous(fan_design: Design) -> None:
    d = dataclasses.replace(
        fan_design,
        passive_bearings=tuple(
            dataclasses.replace(p, position=z)
            for p, z in zip(fan_design.passive_bearings, (0.035, 0.004), strict=True)
        ),
    )
    c = campbell_of_design(d, totals(d), points=800)
    assert c.assembly == "free"
    for b in c.branches:
        step = np.abs(np.diff(b.frequency))
        assert step.max() < 5 * np.median(step) + 1e-9
    types = {b.mode_type.split()[0] for b in c.branches}
    assert types <= {"cylindrical", "conical"}


def test_damping_ratio_and_amplification_factor(fan_fixed: Design) -> None:
    c = Results(fan_fixed)["campbell"]
    radial = next(x for x in c.critical_speeds if x.branch == "radial forward")
    assert radial.damping_ratio == pytest.approx(0.02, rel=1e-9)
    assert radial.amplification_factor == pytest.approx(math.sqrt(1 - 0.02**2) / 0.04, rel=1e-9)
    assert amplification_factor(0.0) == math.inf


@pytest.mark.parametrize(
    ("af", "below", "expected"),
    [
        (2.4, True, 0.0),
        (2.4, False, 0.0),
        (10.0, True, 0.17 * (1 - 1 / 8.5)),
        (10.0, False, 0.10 + 0.17 * (1 - 1 / 8.5)),
        (100.0, True, 0.16),
        (100.0, False, 0.26),
        (math.inf, True, 0.16),
        (math.inf, False, 0.26),
    ],
)
def test_api_684_required_margin(af: float, below: bool, expected: float) -> None:
    assert required_margin(af, below=below) == pytest.approx(expected, rel=1e-12)


def test_separation_margin_conventions() -> None:
    assert separation_margin(100.0, (200.0, 400.0)) == (pytest.approx(0.5), True)
    assert separation_margin(500.0, (200.0, 400.0)) == (pytest.approx(0.25), False)
    m, below = separation_margin(250.0, (200.0, 400.0))
    assert m == pytest.approx(-0.2)
    assert below
    m, below = separation_margin(350.0, (0.0, 400.0))
    assert m == pytest.approx(-0.125)
    assert not below


def test_unstable_tilt_is_reported(fan_fixed: Design) -> None:
    d = undamped(fan_fixed)
    b = totals(d)
    c = campbell(with_tilt_stiffness(d, b, 0.01), np.linspace(0, 400, 50), operating_range=(0, 400.0))
    assert not c.stable


def test_to_dict_is_json_ready(fan_fixed: Design) -> None:
    from ambdesign.io import dumps_json

    d = json.loads(dumps_json(Results(fan_fixed)["campbell"].to_dict()))
    assert len(d["branches"]) == 4
    assert d["critical_speeds"]


# --- gate, CLI, plot --------------------------------------------------------------------------


def test_separation_gate_fails_for_the_fan_and_names_the_worst(fan_fixed: Design) -> None:
    from ambdesign.gates import evaluate

    (g,) = evaluate(fan_fixed, Results(fan_fixed), only={"critical-speed-separation"})
    assert not g.passed
    assert g.severity == "warning"  # relaxed in the bundled spec, with the paper's reasons
    assert g.reason is not None
    assert g.value == pytest.approx(-(4000 - 1930.4) / 4000, abs=1e-3)
    assert "tilt backward" in g.explanation


def test_separation_gate_limit_override(fan_fixed: Design) -> None:
    from ambdesign.gates import evaluate

    d = dataclasses.replace(
        fan_fixed,
        analysis=dataclasses.replace(fan_fixed.analysis, operating_min=0.0, operating_max=1000 / RPM),
        gates={"critical-speed-separation": GateConfig(limit=0.10)},
    )
    (g,) = evaluate(d, Results(d), only={"critical-speed-separation"})
    # worst is now the backward tilt at 1,930 rpm, 93 % above a 1,000 rpm range
    assert g.limit == 0.10
    assert g.passed
    assert g.value == pytest.approx((1930.4 - 1000) / 1000, rel=1e-3)


def without_gate_override(text: str, gate_id: str) -> str:
    """Spec text with the ``gates:`` entry of ``gate_id`` removed (the gate at its default severity)."""
    out, n = re.subn(rf"^  {re.escape(gate_id)}:\n(?:    .*\n)+", "", text, flags=re.MULTILINE)
    assert n == 1, f"no gates entry {gate_id!r} in the spec text"
    return out


def test_cli_campbell_table_json_and_plot(tmp_path: Path, fan_fixed_path: Path, write_spec: Any) -> None:
    runner = CliRunner()
    res = runner.invoke(
        app,
        ["campbell", str(fan_fixed_path), "--tilt-stiffness", "1,8,18.02", "--plot", str(tmp_path / "c.png")],
    )
    # the bundled fan relaxes the separation gate to a warning, with the paper's reasons: it fails, warns
    assert res.exit_code == 0, res.output
    assert "warn" in res.output
    assert "relaxed: The paper sizes the radial stiffness" in res.output
    assert "3,201 rpm" in res.output
    assert "1,930 rpm" in res.output
    assert "4,628 rpm" in res.output
    assert (tmp_path / "c.png").stat().st_size > 10_000
    res = runner.invoke(
        app, ["campbell", str(fan_fixed_path), "--json", "-", "--max-speed", "6000 rpm", "--points", "50"]
    )
    data = json.loads(res.stdout)
    assert data["campbell"]["speed"][-1] == pytest.approx(6000 / RPM)
    assert len(data["campbell"]["speed"]) == 50
    gate = data["gates"][0]
    assert gate["id"] == "critical-speed-separation"
    assert (gate["passed"], gate["severity"]) == (False, "warning")
    assert gate["reason"]
    # without the relaxation the separation gate is an error: exit 1
    strict = write_spec(
        tmp_path, without_gate_override(fan_fixed_path.read_text(), "critical-speed-separation")
    )
    res = runner.invoke(app, ["campbell", str(strict)])
    assert res.exit_code == 1, res.output
    assert "FAIL" in res.output
    assert "relaxed:" not in res.output


@pytest.mark.parametrize(
    "bad", [["--tilt-stiffness", "1,x"], ["--tilt-stiffness", "-1"], ["--max-speed", "3 kg"]]
)
def test_cli_campbell_bad_input_exit_2(bad: list[str]) -> None:
    from ambdesign.cli.app import main

    with pytest.raises(SystemExit) as exc:
        main(["campbell", *bad])
    assert exc.value.code == 2


def test_plot_campbell_draws_the_branches(fan_fixed: Design) -> None:
    from ambdesign.plots.rotor import plot_campbell

    c = Results(fan_fixed)["campbell"]
    fig = plot_campbell(c)
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    np.testing.assert_allclose(lines["tilt forward"].get_ydata(), branch(c, "tilt forward").frequency * RPM)
    np.testing.assert_allclose(lines["1x excitation"].get_ydata(), c.speed * RPM)
    texts = [t.get_text() for t in ax.texts]
    assert any(t.startswith("3,201 rpm") for t in texts)
    assert ax.get_xlabel() == "spin speed [rpm]"
    assert "rpm" in ax.get_ylabel()


def test_plot_campbell_overlays(fan_fixed: Design) -> None:
    from ambdesign.plots.rotor import plot_campbell

    c = campbell_of_design(fan_fixed, totals(fan_fixed), tilt_stiffnesses=(1.0, 8.0, 18.02))
    ax = plot_campbell(c).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "tilt, k_t = 18.02 N m/rad" in labels
    assert "tilt, k_t = 1 N m/rad" in labels
