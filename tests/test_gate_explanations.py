"""Explanations follow the outcome: a failing gate says what fails and by how much (issue 12, item 5).

Each case changes one input of the paper's reading of the fan (Table 1 alone,
fixed-point model) so that a gate fails, and checks that its explanation is
not the passing sentence and names the shortfall; the numbers quoted are the
gate's own value and limit.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from ambdesign.analyses import Results
from ambdesign.cli.app import app
from ambdesign.gates import evaluate
from ambdesign.magnets.bearings import totals
from ambdesign.model import Design, RunUp
from ambdesign.rotor.campbell import campbell
from ambdesign.rotor.rigid import assemble


def _gate(design: Design, gid: str):  # type: ignore[no-untyped-def]
    (g,) = evaluate(design, Results(design), only={gid})
    return g


def test_supercritical_radial_gate_says_it_fails(fan_fixed: Design) -> None:
    pbs = tuple(
        dataclasses.replace(
            b, stated=dataclasses.replace(b.stated, radial_stiffness=b.stated.radial_stiffness / 4)
        )  # type: ignore[arg-type]
        for b in fan_fixed.passive_bearings
    )
    d = dataclasses.replace(fan_fixed, passive_bearings=pbs)
    g = _gate(d, "radial-resonance-free")
    assert not g.passed
    assert "keeps" not in g.explanation
    assert f"{g.limit - g.value:,.0f} N/m short of m W_r^2" in g.explanation
    assert "supercritical" in g.explanation
    assert "Assumed: fixed-point model" in g.explanation
    passing = _gate(fan_fixed, "radial-resonance-free")
    assert passing.passed
    assert "keeps the radial critical speed" in passing.explanation


def test_unreachable_liftoff_says_it_does_not_settle(fan_fixed: Design) -> None:
    assert fan_fixed.liftoff is not None
    d = dataclasses.replace(fan_fixed, liftoff=dataclasses.replace(fan_fixed.liftoff, duration=0.02))
    g = _gate(d, "liftoff-settling")
    assert not g.passed
    assert "reaches and stays" not in g.explanation
    assert "does not settle" in g.explanation


def test_unbalance_gate_says_by_how_much_it_exceeds(fan_fixed: Design) -> None:
    r = dataclasses.replace(fan_fixed.rotor, eccentricity=4 * fan_fixed.rotor.eccentricity)
    g = _gate(dataclasses.replace(fan_fixed, rotor=r), "unbalance-amplitude")
    assert not g.passed
    assert f"exceeds {g.limit * 1e6:,.0f} um by {(g.value - g.limit) * 1e6:,.0f} um" in g.explanation


def test_runup_gate_says_by_how_much_it_exceeds(fan_fixed: Design) -> None:
    g = _gate(dataclasses.replace(fan_fixed, runup=RunUp(acceleration=100.0)), "runup-amplitude")
    assert not g.passed
    assert f"{(g.value - g.limit) * 1e6:,.0f} um beyond {g.limit * 1e6:,.0f} um" in g.explanation
    assert "within 500 um, it" not in g.explanation


def test_separation_gate_says_how_short(fan_fixed: Design) -> None:
    g = _gate(fan_fixed, "critical-speed-separation")
    assert not g.passed
    assert "short of the API 684 margin" in g.explanation
    assert "short by" in g.explanation


def test_centred_free_rotor_campbell_is_the_fixed_point_one(fan_fixed: Design) -> None:
    """L = 0 and sum k_i z_i = 0: free and fixed-point Campbell diagrams agree to 1e-9."""
    k1, k2 = (b.stated.radial_stiffness for b in fan_fixed.passive_bearings)  # type: ignore[union-attr]
    z1 = 0.02
    pbs = tuple(
        dataclasses.replace(b, position=z)
        for b, z in zip(fan_fixed.passive_bearings, (z1, -k1 * z1 / k2), strict=True)
    )
    d = dataclasses.replace(
        fan_fixed, rotor=dataclasses.replace(fan_fixed.rotor, cg_to_pivot=0.0), passive_bearings=pbs
    )
    free, fixed = assemble(d, totals(d)), assemble(d, totals(d), assembly="fixed-point")
    assert (free.assembly, fixed.assembly) == ("free", "fixed-point")
    w = np.linspace(0.0, 600.0, 300)
    a = campbell(free, w, operating_range=(0.0, 418.9))
    b = campbell(fixed, w, operating_range=(0.0, 418.9))
    fa = np.sort(np.array([x.frequency for x in a.branches]), axis=0)
    fb = np.sort(np.array([x.frequency for x in b.branches]), axis=0)
    np.testing.assert_allclose(fa, fb, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(
        [c.speed for c in a.critical_speeds], [c.speed for c in b.critical_speeds], rtol=1e-9
    )


def test_cli_campbell_of_the_unstable_fan_names_the_divergent_modes() -> None:
    unstable = Path(__file__).resolve().parents[1] / "configs" / "fan-unstable.yaml"
    res = CliRunner().invoke(app, ["campbell", str(unstable)])
    assert res.exit_code == 0, res.output  # the separation gate is relaxed to a warning in the fan
    assert "divergent" in res.output
    assert "see static-stability" in res.output
    assert "k_t < m g L?" not in res.output


def test_free_model_without_planes_is_a_located_spec_error(tmp_path, fan_fixed_path, write_spec) -> None:  # type: ignore[no-untyped-def]
    text = fan_fixed_path.read_text().replace("rotor:\n", "rotor:\n  model: free\n", 1)
    spec = write_spec(tmp_path, text)
    res = CliRunner().invoke(app, ["check", str(spec)])
    assert res.exit_code == 2
    assert "rotor.model" in res.output
    assert "instead received neither for I, II" in res.output
