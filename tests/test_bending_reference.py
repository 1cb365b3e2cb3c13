"""The beam model against ROSS 3.1, an independent finite-element rotordynamics code (0.5 %).

Reference numbers: ``tests/reference/bending_ross.json``, written by
``tests/reference/make_bending_reference.py`` (ROSS's Timoshenko shaft
elements, disks and isotropic bearings; see that script for the model, the
cases and how to regenerate it). Each case is built here with
:mod:`ambdesign.rotor.beam` (one ambdesign element per ROSS element, no
gravity) and its eigenvalues at three speeds are compared both ways: every
ROSS eigenvalue has an ambdesign one within 0.5 %, and every ambdesign
eigenvalue in the range ROSS lists has a ROSS one within 0.5 %.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ambdesign.model import Disk, Material, RotorGeometry, ShaftSection
from ambdesign.rotor.bending import Support, support, whirl, whirl_full

REF = json.loads((Path(__file__).parent / "reference" / "bending_ross.json").read_text())
RPM = 2 * math.pi / 60
TOL = 5e-3


def build(case: dict):  # type: ignore[no-untyped-def]
    m = REF["material"]
    mat = Material("ref", m["rho"], m["E"], m["G_s"])
    sections = tuple(ShaftSection(e["L"], e["odl"], e["idl"], mat) for e in case["shaft"])
    nodes = np.concatenate([[0.0], np.cumsum([e["L"] for e in case["shaft"]])])
    disks = tuple(Disk(float(nodes[d["n"]]), d["m"], d["Ip"], d["Id"]) for d in case["disks"])
    sup = tuple(
        Support(f"B{i}", float(nodes[b["n"]]), b["k"], 0.0, b["c"]) for i, b in enumerate(case["bearings"])
    )
    return support(RotorGeometry(sections, 0.0, disks), sup, gravity=False, elements=len(sections))


@pytest.mark.parametrize("name", sorted(REF["cases"]))
def test_eigenvalues_match_ross_at_three_speeds(name: str) -> None:
    case = REF["cases"][name]
    rotor = build(case)
    assert rotor.shaft.elements == len(case["shaft"])
    for speed_rpm, ev in case["eigenvalues"].items():
        ross = np.array([complex(a, b) for a, b in ev])
        lam = whirl_full(rotor, float(speed_rpm) * RPM)
        ours = np.concatenate([lam, lam.conj()])  # the real 4-DOF-a-node form's eigenvalues
        for v in ross:
            assert np.min(np.abs(ours - v)) <= TOL * abs(v), (name, speed_rpm, v)
        for v in ours[np.abs(ours) < 0.999 * np.abs(ross).max()]:
            assert np.min(np.abs(ross - v)) <= TOL * abs(v), (name, speed_rpm, v)


def test_overhung_case_is_gyroscopic_and_two_disk_case_damped() -> None:
    """The references cover what they claim: forward and backward whirl split, damped eigenvalues."""
    over = REF["cases"]["overhung"]["eigenvalues"]
    top = max(over, key=float)
    assert (
        len({round(abs(complex(*v)), 3) for v in over[top]})
        > len({round(abs(complex(*v)), 3) for v in over["0.0"]}) / 2
    )
    damped = REF["cases"]["two-disk"]["eigenvalues"]["0.0"]
    assert max(-a for a, _ in damped) > 1e-3


#: first bending branch of the reduced Campbell against the full model: undamped (the overhung
#: case, 9e-6 measured) and with non-proportional bearing damping (two-disk, 0.50 % measured)
REDUCED_TOL = {"overhung": 1e-4, "two-disk": 1e-2}


@pytest.mark.parametrize("name", sorted(REF["cases"]))
def test_reduced_campbell_matches_full_model(name: str) -> None:
    """The Campbell path's modal reduction (default modes) keeps the first bending whirl of the full model."""
    case = REF["cases"][name]
    rotor = build(case)
    speeds = np.array([float(s) * RPM for s in case["eigenvalues"]])
    w = whirl(rotor, speeds)
    for i, s in enumerate(speeds):
        full = np.abs(whirl_full(rotor, float(s)).imag)
        for v in (w.bending(+1)[0, i], w.bending(-1)[0, i]):
            assert np.min(np.abs(full - v)) <= REDUCED_TOL[name] * v, (name, s, v)
