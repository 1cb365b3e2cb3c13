"""The free rigid rotor against ROSS, an independent rotordynamics code (0.1 %).

Reference numbers: ``tests/reference/rigid_rotor_ross.json``, written by
``tests/reference/make_rigid_rotor_reference.py`` (ROSS on a stiff, nearly
massless shaft with one disk carrying the rotor's mass and inertias and radial
springs at the bearing planes; see that script for the model and how to
regenerate it). Each case here is the same rotor stated the ambdesign way:
bearings with a ``position`` and stated radial stiffness k, tilting stiffness
k z^2 about O (a spring at its plane), and m g L added to one tilting
stiffness because ROSS has no gravity (ambdesign's Kc then equals ROSS's K).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from ambdesign.constants import GRAVITY
from ambdesign.magnets.bearings import totals
from ambdesign.model import Design, PassiveBearing, StatedBearingProperties
from ambdesign.rotor.campbell import whirl_crossings
from ambdesign.rotor.rigid import assemble
from ambdesign.rotor.stability import smallest_eigenvalue

REF = json.loads((Path(__file__).parent / "reference" / "rigid_rotor_ross.json").read_text())
RPM = 2 * np.pi / 60
TOL = 1e-3


def as_design(base: Design, case: dict) -> Design:
    """The ROSS case as an ambdesign design (free rigid rotor, undamped)."""
    m, L = case["mass"], case["cg_to_pivot"]
    rotor = dataclasses.replace(
        base.rotor,
        mass=m,
        inertia_transverse=case["inertia_cg"] + m * L**2,
        inertia_polar=case["inertia_polar"],
        cg_to_pivot=L,
        damping_ratio=0.0,
        model="free",
    )
    pbs = []
    for i, b in enumerate(case["bearings"]):
        k, z = b["k"], b["z"]
        kt = k * z**2 + (m * GRAVITY * L if i == 0 else 0.0)  # cancels ambdesign's - m g L
        pbs.append(
            PassiveBearing(name=f"B{i}", stated=StatedBearingProperties(k, kt, 2 * k, 0.0), position=z)
        )
    ab = dataclasses.replace(base.active_bearing, radial_stiffness=0.0, tilt_stiffness=0.0, position=0.0)
    return dataclasses.replace(base, rotor=rotor, passive_bearings=tuple(pbs), active_bearing=ab)


@pytest.mark.parametrize("name", sorted(REF["cases"]))
def test_eigenvalues_match_ross_at_three_speeds(fan_design: Design, name: str) -> None:
    case = REF["cases"][name]
    d = as_design(fan_design, case)
    model = assemble(d, totals(d))
    assert model.assembly == "free"
    for speed_rpm, ev in case["eigenvalues"].items():
        ross = np.array([complex(a, b) for a, b in ev])
        lam = np.linalg.eigvals(model.state_matrices(np.array([float(speed_rpm) * RPM]))[0])
        ours = np.concatenate([lam, lam.conj()])  # the real 4-DOF form's eight eigenvalues
        for v in ross:
            assert np.min(np.abs(ours - v)) <= TOL * abs(v), (name, speed_rpm, v)
        for v in ours:
            assert np.min(np.abs(ross - v)) <= TOL * abs(v), (name, speed_rpm, v)


@pytest.mark.parametrize("name", sorted(REF["cases"]))
def test_1x_crossings_match_ross(fan_design: Design, name: str) -> None:
    case = REF["cases"][name]
    d = as_design(fan_design, case)
    lo, hi = (r * RPM for r in REF["crossing_range_rpm"])
    crossings = whirl_crossings(assemble(d, totals(d)), np.linspace(lo, hi, 800), operating_range=(0.0, hi))
    ours = sorted(cs.speed for cs in crossings)
    np.testing.assert_allclose(ours, case["crossings_1x"], rtol=TOL)


def test_unstable_case_is_indefinite_and_centred_is_decoupled(fan_design: Design) -> None:
    """The references cover what they claim: one indefinite stiffness matrix, one decoupled rotor."""
    models = {
        n: assemble(as_design(fan_design, c), totals(as_design(fan_design, c)))
        for n, c in REF["cases"].items()
    }
    assert smallest_eigenvalue(models["unstable"].mass_matrix, models["unstable"].stiffness_matrix) < 0
    assert smallest_eigenvalue(models["offset"].mass_matrix, models["offset"].stiffness_matrix) > 0
    assert models["centred"].decoupled
    assert not models["offset"].decoupled
