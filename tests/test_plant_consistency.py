"""The ``plant-consistency`` gate: does the identified model (eq. 10) still describe the spec's rotor?

Expected numbers come from closed forms computed here from the spec's
parameters: the physics static gain ``k_i / (k_s + k_p)`` and unstable pole
``sqrt((k_s + k_p) / m)`` of eq. 8, the identified ``10 / 100,000`` m/A and
``sqrt(100,000 / 0.21)`` rad/s read off eq. 10 as printed, and, for the measured
response, python-control's evaluation of eq. 10 against the CSV read here
with the standard library. Tolerances: 1e-9 relative on closed forms (rounding
of the coefficients' products), 1e-4 on the medians (eq. 10 from its printed
factors here, from the spec's 6-digit 1/5027 and 1/942 there).
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.axial import plant
from ambdesign.cli.app import app
from ambdesign.model import Design, Plant
from ambdesign.spec import load_spec
from axial_fixtures import EQ10, fan_design

runner = CliRunner()

#: eq. 10 as printed: |G(0)| = 10 / 100,000 m/A, unstable pole sqrt(100,000 / 0.21) rad/s
EQ10_GAIN = 10 / 100_000
EQ10_POLE = math.sqrt(100_000 / 0.21)


def _gate(design: Design) -> gates.Gate:
    (g,) = gates.evaluate(design, Results(design), only={"plant-consistency"})
    return g


@pytest.fixture(scope="module")
def fan_gate(fan_design: Design) -> gates.Gate:
    return _gate(fan_design)


@pytest.fixture(scope="module")
def heavy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``ambdesign init``, then the rotor's mass changed from 0.2 to 0.5 kg (eq. 10 and the FRF kept)."""
    folder = tmp_path_factory.mktemp("heavy")
    spec = folder / "fan.yaml"
    result = runner.invoke(app, ["init", str(spec)])
    assert result.exit_code == 0, result.output
    text = spec.read_text(encoding="utf-8")
    assert text.count("mass: 0.2 kg") == 1
    # the 0.3 kg added at the CG, L = 22 mm above O, adds m L^2 to I_t about O (parallel axes): the
    # 0.2 kg rotor's I_t with 0.5 kg would be no rigid body (I_a <= 2 (I_t - m L^2), issue 22)
    assert text.count("inertia_transverse: 3e-4 kg*m^2") == 1
    text = text.replace("inertia_transverse: 3e-4 kg*m^2", "inertia_transverse: 4.452e-4 kg*m^2")
    spec.write_text(text.replace("mass: 0.2 kg", "mass: 0.5 kg"), encoding="utf-8")
    return spec


def test_bundled_fan_passes(fan_design: Design, fan_gate: gates.Gate) -> None:
    """Eq. 10 against the fan's physics: gain -24.9 % and pole -11.7 %, inside x1.5 and x1.22."""
    p = Results(fan_design)["plant"]
    gain = EQ10_GAIN / (p.current_gain / p.total_stiffness)
    pole = EQ10_POLE / math.sqrt(p.total_stiffness / 0.2)
    assert gain == pytest.approx(0.751, abs=1e-3)  # 1e-4 / (16.246 / 122,014)
    assert pole == pytest.approx(0.8835, abs=1e-4)  # 690.07 / 781.07
    assert fan_gate.status == "pass"
    assert fan_gate.severity == "warning"
    # the value is the larger of |ln ratio| / ln tolerance (the FRF's share is far below)
    expected = max(abs(math.log(gain)) / math.log(1.5), abs(math.log(pole)) / math.log(math.sqrt(1.5)))
    assert fan_gate.value == pytest.approx(expected, rel=1e-9)
    assert fan_gate.value < 1.0
    assert fan_gate.limit == 1.0
    assert "agrees with the spec's physics and the measured response" in fan_gate.explanation
    assert "-24.9 %" in fan_gate.explanation
    assert "-11.7 %" in fan_gate.explanation


def test_heavier_rotor_after_init_raises_it(heavy: Path) -> None:
    """0.5 kg with the 0.2 kg rotor's eq. 10: the physics pole drops to sqrt(k / 0.5), 39.7 % off."""
    design = load_spec(heavy)
    g = _gate(design)
    p = Results(design)["plant"]
    pole_ratio = EQ10_POLE / math.sqrt(p.total_stiffness / 0.5)
    assert pole_ratio == pytest.approx(1.397, abs=1e-3)
    assert g.status == "warn"  # a failing warning gate: the word the table prints
    assert g.severity == "warning"
    assert g.value == pytest.approx(math.log(pole_ratio) / math.log(math.sqrt(1.5)), rel=1e-9)
    text = g.explanation
    assert "DISAGREES" in text
    assert "(unstable pole)" in text  # only the pole: the static gain has no mass in it
    assert "+39.7 %" in text
    assert "0.5 kg" in text
    # the mass that would put sqrt((k_s + k_p) / m) on eq. 10's pole, with the spec's stiffness
    assert f"m = {p.total_stiffness / EQ10_POLE**2:.3g} kg" in text
    assert "the measured response agrees with the identified model" in text
    # the verdict: a warning, so the heavy rotor's exit code does not change for it; the CLI says warn
    out = runner.invoke(app, ["check", str(heavy)])
    assert "plant-consistency" in out.output


def test_every_control_gate_was_identical_for_the_heavy_rotor(fan_design: Design, heavy: Path) -> None:
    """Why the gate exists: the identified plant hides the mass from every control gate."""
    ids = {"closed-loop-stable", "gain-margin", "phase-margin", "peak-sensitivity", "robust-stability"}
    light = {g.id: g.value for g in gates.evaluate(fan_design, Results(fan_design), only=ids)}
    design = load_spec(heavy)
    heavy_values = {g.id: g.value for g in gates.evaluate(design, Results(design), only=ids)}
    assert heavy_values == light


def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    lines = path.read_text(encoding="utf-8").splitlines()
    rows = list(csv.reader(line for line in lines if not line.startswith("#")))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return data[:, 0], data[:, 1] * np.exp(1j * np.radians(data[:, 2]))


def test_measured_response_comparison_is_the_lowest_decade_median(fan_design: Design) -> None:
    """Median |G_meas - G_eq10| / |G_eq10| over 10-100 Hz, by python-control on the CSV read here."""
    import control as ct

    assert fan_design.measured.frf is not None
    f, measured = _read_csv(Path(fan_design.measured.frf))
    low = f <= f[0] * 10
    # eq. 10 from its printed factors, in the project's sign (G(0) > 0)
    eq10 = ct.tf([-10 / 5027, -10], np.polymul([0.21, 0, -100_000], [1 / 942, 1]).tolist())
    g = np.asarray(eq10(2j * np.pi * f[low])).ravel()
    expected = float(np.median(np.abs(measured[low] - g) / np.abs(g)))
    r = Results(fan_design)
    c = plant.consistency(r["plant"], r["frf"].frequency, r["frf"].response)
    assert c.frf_points == int(low.sum())
    # eq. 10 from its printed factors here, from the spec's rounded 1/5027 and 1/942 there (6 digits)
    assert c.frf_difference == pytest.approx(expected, rel=1e-4)
    assert c.frf_difference < 0.02  # the file: eq. 10 plus modes (their static part) and 0.2 % noise
    # the opposite sign convention of the measurement gives the same comparison
    flipped = plant.consistency(r["plant"], r["frf"].frequency, -r["frf"].response)
    assert flipped.frf_difference == pytest.approx(c.frf_difference, rel=1e-12)
    assert c.usage["frf"] == pytest.approx(c.frf_difference / plant.FRF_TOLERANCE, rel=1e-12)


def test_a_response_of_another_rotor_raises_it(fan_design: Design) -> None:
    """Eq. 10 against a response measured on a rotor with half the static gain: the FRF disagrees."""
    r = Results(fan_design)
    c = plant.consistency(r["plant"], r["frf"].frequency, 0.5 * r["frf"].response)
    assert c.frf_difference == pytest.approx(0.5, rel=0.02)  # |0.5 G - G| / |G| up to the file's noise
    assert c.usage["frf"] > 1


@pytest.mark.parametrize(("factor", "fails"),
                         [(1.49, False), (1.51, True), (1 / 1.49, False), (1 / 1.51, True)])
def test_static_gain_tolerance_is_a_factor_either_way(factor: float, fails: bool) -> None:
    """k_s + k_p (hence |G(0)|) off by x1.5 is the edge; the identified pole moves with it (sqrt)."""
    d = fan_design(plant=Plant(source="identified", identified=EQ10))
    p = Results(d)["plant"]
    # an identified model with the physics' pole and a static gain `factor` times the physics'
    k, m = p.total_stiffness, p.mass
    tf = dataclasses.replace(EQ10, num=(factor * p.current_gain,), den=(m, 0.0, -k))
    c = plant.consistency(Results(fan_design(plant=Plant(source="identified", identified=tf)))["plant"])
    assert c.pole_ratio == pytest.approx(1.0, rel=1e-9)
    assert c.gain_ratio == pytest.approx(factor, rel=1e-9)
    assert (c.usage["gain"] > 1) is fails


def test_no_unstable_pole_in_one_model_is_a_disagreement() -> None:
    """An identified model with a stable pole pair against the unstable physics: no ratio, no pass."""
    d = fan_design()
    k_i = Results(d)["plant"].current_gain
    stable = dataclasses.replace(EQ10, num=(k_i,), den=(0.2, 0.0, 122_000.0))
    design = fan_design(plant=Plant(source="identified", identified=stable))
    g = _gate(design)
    c = plant.consistency(Results(design)["plant"])
    assert c.pole_mismatch
    assert c.pole_ratio is None
    assert g.status == "warn"  # a failing warning gate: the word the table prints
    assert "has an unstable pole and the identified model none" in g.explanation


def test_not_run_without_an_identified_model() -> None:
    g = _gate(fan_design(plant=Plant(source="physics")))
    assert g.status == "not-run"
    assert "no plant.identified" in (g.not_run or "")


def test_tolerances_follow_one_stiffness_factor() -> None:
    """Gain ~ 1 / (k_s + k_p), pole ~ sqrt(k_s + k_p): the same factor 1.5 on the stiffness."""
    assert plant.GAIN_TOLERANCE == plant.STIFFNESS_FACTOR == 1.5
    assert math.sqrt(1.5) == pytest.approx(plant.POLE_TOLERANCE, rel=1e-15)


def test_consistency_needs_an_identified_model() -> None:
    from ambdesign.errors import DesignError

    with pytest.raises(DesignError, match="identified plant model"):
        plant.consistency(Results(fan_design(plant=Plant(source="physics")))["plant"])


def test_study_gives_the_gate_of_check(tmp_path: Path) -> None:
    """A design study over the rotor's mass (a chunk evaluated as one batch): each sample's
    plant-consistency equals ``check`` on its variant alone, and the heavy samples raise it."""
    import shutil

    from ambdesign.spec import bundled_spec_path
    from ambdesign.study.evaluate import evaluate_chunk, variant_design
    from ambdesign.study.sampling import chunk_values
    from ambdesign.study.schema import load_study

    data = bundled_spec_path().parent
    for name in ("fan.yaml", "fan-frf.csv", "actuator-force.csv"):
        shutil.copy(data / name, tmp_path / name)
    study = tmp_path / "study.yaml"
    study.write_text(
        "spec: fan.yaml\nsamples: 6\nchunk_size: 6\nseed: 3\nsampler: random\n"
        # up to 0.6 kg at L = 22 mm needs I_t about O >= m L^2 + I_a / 2 (a rigid body, issue 22)
        "overrides: {rotor.inertia_transverse: 4.5e-4 kg*m^2}\n"
        "gates: [plant-consistency]\n"
        "parameters:\n  - {path: rotor.mass, distribution: uniform, low: 0.15 kg, high: 0.6 kg}\n",
        encoding="utf-8",
    )
    s = load_study(study)
    chunk = evaluate_chunk(s, 0)
    assert chunk.errors == ("",) * 6
    values = chunk_values(s, 0)
    verdicts = set()
    for i in range(6):
        design = variant_design(s, values[i], label=f"sample {i}")
        g = _gate(design)
        assert chunk.value[i, 0] == pytest.approx(g.value, rel=1e-12), i
        assert chunk.passed[i, 0] == (1.0 if g.passed else 0.0), i
        # the pole's tolerance x1.22 is a mass within a factor 1.5 of eq. 10's implied 0.256 kg
        heavy_or_light = not (0.2562 / 1.5 < design.rotor.mass < 0.2562 * 1.5)
        assert g.passed is not heavy_or_light, design.rotor.mass
        verdicts.add(g.passed)
    assert verdicts == {True, False}
