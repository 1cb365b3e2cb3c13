"""Tests of the axial plant (ambdesign.axial.plant): eq. 8 from physics against the identified eq. 10."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ambdesign.analyses import Results
from ambdesign.axial import actuator, plant
from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace
from ambdesign.model import Plant, TransferFunction
from axial_fixtures import EQ10, active_bearing, eq7, fan_design


@pytest.fixture(scope="module")
def fan() -> plant.PlantResult:
    return Results(fan_design())["plant"]


def test_physics_plant_is_eq8(fan: plant.PlantResult) -> None:
    k_i, K, m = fan.current_gain, fan.total_stiffness, fan.mass
    s = np.array([3.0j, 250.0 + 40j, 2j * np.pi * 1000])
    np.testing.assert_allclose(fan.physics.evaluate(s), -k_i / (m * s**2 - K), rtol=1e-12)
    assert fan.physics_dcgain == pytest.approx(k_i / K, rel=1e-14)
    assert fan.physics_dcgain > 0  # more pull moves the unstable equilibrium up
    assert fan.physics_unstable_pole == pytest.approx(math.sqrt(K / m), rel=1e-14)
    assert sorted(fan.physics.poles().real) == pytest.approx(
        [-fan.physics_unstable_pole, fan.physics_unstable_pole]
    )


def test_fan_physics_numbers(fan: plant.PlantResult) -> None:
    # eta = 0.946 at 0.2 mm (eq. 7 written out in tests/axial_fixtures.py), k_p = 26,300 + 74,400
    _, k_i, k_s = eq7(fan_design().active_bearing)
    assert fan.current_gain == pytest.approx(k_i, rel=1e-12)  # 16.246 N/A
    assert fan.total_stiffness == pytest.approx(k_s + 100_700, rel=1e-12)  # 122,014 N/m
    assert fan.physics_unstable_pole == pytest.approx(math.sqrt((k_s + 100_700) / 0.2), rel=1e-12)
    assert fan.physics_dcgain == pytest.approx(k_i / (k_s + 100_700), rel=1e-12)  # 1.33e-4 m/A


def test_identified_eq10_is_compared_and_sign_aligned(fan: plant.PlantResult) -> None:
    # eq. 10 as printed has G(0) = 10 / -100,000 = -1e-4 m/A, the opposite sign to physics
    assert fan.identified_dcgain == pytest.approx(-1e-4, rel=1e-12)
    assert fan.identified_sign_flipped is True
    assert fan.identified is not None
    assert fan.identified.dcgain() == pytest.approx(1e-4, rel=1e-9)
    assert fan.identified_unstable_pole == pytest.approx(math.sqrt(100_000 / 0.21), rel=1e-9)  # 690.07
    assert fan.gain_ratio == pytest.approx(1e-4 / fan.physics_dcgain, rel=1e-12)  # 0.751
    assert fan.pole_ratio == pytest.approx(math.sqrt(100_000 / 0.21) / fan.physics_unstable_pole, rel=1e-9)
    assert fan.response_difference is not None
    assert fan.response_difference > 0.2


def test_either_sign_of_identified_model_gives_the_same_design_plant() -> None:
    negated = TransferFunction(tuple(-x for x in EQ10.num), EQ10.den)
    a = Results(fan_design(plant=Plant(source="identified", identified=EQ10)))["plant"]
    b = Results(fan_design(plant=Plant(source="identified", identified=negated)))["plant"]
    assert a.identified_sign_flipped is True
    assert b.identified_sign_flipped is False
    f = np.array([1.0, 30.0, 200.0, 2000.0])
    np.testing.assert_allclose(a.nominal.freqresp(f), b.nominal.freqresp(f), rtol=1e-12)
    assert a.gain_ratio == b.gain_ratio


def test_source_selects_the_nominal_plant() -> None:
    ident = Results(fan_design(plant=Plant(source="identified", identified=EQ10)))["plant"]
    phys = Results(fan_design(plant=Plant(source="physics", identified=EQ10)))["plant"]
    alone = Results(fan_design(plant=Plant(source="physics")))["plant"]
    assert isinstance(ident.nominal, StateSpace)
    assert ident.nominal is ident.identified
    assert phys.nominal is phys.physics
    assert alone.identified is None
    assert alone.gain_ratio is None
    assert alone.nominal.order == 2


def test_identified_without_model_or_static_gain_is_a_design_error() -> None:
    with pytest.raises(DesignError, match=r"expected plant\.identified"):
        Results(fan_design(plant=Plant(source="identified")))["plant"]
    integrating = TransferFunction((1.0,), (1.0, 0.0))
    with pytest.raises(DesignError, match="finite non-zero static gain"):
        Results(fan_design(plant=Plant(source="identified", identified=integrating)))["plant"]


def test_eq9_needs_unit_leakage_at_half_a_millimetre() -> None:
    # eq. 9 prints 11.9 / (0.2 s^2 - 114,000); the printed parameters at z0 = 0.2 mm give
    # 16.2 / (0.2 s^2 - 122,000) (eta 0.946) or 15.5 / (0.2 s^2 - 121,200) (eta 1)
    for eta, k_i, K in ((0.946, 16.246, 122_014), (1.0, 15.538, 121_196)):
        d = fan_design(leakage_factor=eta)
        p = Results(d)["plant"]
        assert p.current_gain == pytest.approx(k_i, abs=1e-3)
        assert p.total_stiffness == pytest.approx(K, abs=1)
    lin = actuator.linearise(active_bearing(leakage_factor=1.0), gap=0.5e-3)
    p = plant.axial_plant(
        fan_design(),
        current_gain=lin.current_gain,
        negative_stiffness=lin.negative_stiffness,
        passive_stiffness=100_700.0,
    )
    assert p.physics_num[0] == pytest.approx(-11.9, rel=2e-3)
    assert -p.physics_den[2] == pytest.approx(114_000, rel=4e-3)


def test_cross_check_with_python_control(fan: plant.PlantResult) -> None:
    import control

    ref = control.tf(list(fan.physics_num), list(fan.physics_den))
    f = np.geomspace(1, 1e4, 50)
    mine = fan.physics.freqresp(f)
    theirs = np.asarray(ref(2j * np.pi * f)).ravel()
    np.testing.assert_allclose(mine, theirs, rtol=1e-10)
    assert fan.identified is not None
    ident = control.tf(list(-np.asarray(EQ10.num)), list(EQ10.den))
    np.testing.assert_allclose(
        fan.identified.freqresp(f), np.asarray(ident(2j * np.pi * f)).ravel(), rtol=1e-9
    )


def test_plant_to_dict_is_json_ready(fan: plant.PlantResult) -> None:
    import json

    from ambdesign.io import dumps_json

    doc = json.loads(dumps_json(fan.to_dict()))
    assert doc["source"] == "identified"
    assert len(doc["nominal"]["A"]) == 3
    assert doc["identified_sign_flipped"] is True


def test_frozen() -> None:
    p = Results(fan_design())["plant"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.source = "physics"  # type: ignore[misc]
