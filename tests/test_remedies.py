"""Remedies the tool prints are the ones it checked (ambdesign.gates.remedies, issue 23).

Every remedy a failing gate prints is parsed from its sentence and applied to
the design *as printed* (its rounded numbers, built here from the sentence,
not by the code under test), and the gate must then pass. The least added
stiffness is compared with the closed form ``|det K| / (k_r z^2 - 2 c z + K_t)``
minimised over the rotor's length by scipy (bounded Brent), and with a
bisection on the eigenvalues of ``K + dk v v^T``.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from tests.conftest import ROOT, UNSTABLE

from ambdesign.analyses import Results
from ambdesign.constants import GRAVITY
from ambdesign.gates import evaluate
from ambdesign.gates.remedies import stability_candidates
from ambdesign.magnets.rings import compute_bearing
from ambdesign.model import Design, PassiveBearing, RunUp, StatedBearingProperties
from ambdesign.spec import load_spec

HEAVY = ROOT / "tests" / "data" / "heavy_rings.yaml"

_NUM = r"([-+]?[\d,]*\.?\d+(?:e[-+]?\d+)?)"
ADD = re.compile(rf"add {_NUM} N/m of radial stiffness at z = {_NUM} mm")
MOVE_STATED = re.compile(
    rf"move bearing (\S+)'s plane by {_NUM} mm to z = {_NUM} mm with its stated tilt stiffness about O "
    rf"moved with it to {_NUM} N m/rad"
)
MOVE_RINGS = re.compile(rf"move bearing (\S+)'s rings \(rotor and stator\) by {_NUM} mm")
RAISE = re.compile(
    rf"raise bearing (\S+)'s stated tilt stiffness about O by {_NUM} N m/rad to {_NUM} N m/rad"
)


def _f(text: str) -> float:
    return float(text.replace(",", ""))


def _replace_bearing(design: Design, name: str, **kw: object) -> Design:
    pbs = tuple(dataclasses.replace(b, **kw) if b.name == name else b for b in design.passive_bearings)
    return dataclasses.replace(design, passive_bearings=pbs)


def printed_remedies(design: Design, sentence: str) -> list[tuple[str, Design]]:
    """Each remedy of a static-stability sentence applied to the design as the sentence prints it."""
    out = []
    for m in ADD.finditer(sentence):
        k, z = _f(m[1]), _f(m[2]) * 1e-3
        added = PassiveBearing(
            "added", StatedBearingProperties(k, k * z * z, 2 * k, 0.0), position=z, use="stated"
        )
        out.append((m[0], dataclasses.replace(design, passive_bearings=(*design.passive_bearings, added))))
    for m in MOVE_STATED.finditer(sentence):
        b = next(b for b in design.passive_bearings if b.name == m[1])
        assert b.stated is not None
        stated = dataclasses.replace(b.stated, tilt_stiffness=_f(m[4]))
        out.append((m[0], _replace_bearing(design, m[1], position=_f(m[3]) * 1e-3, stated=stated)))
    for m in MOVE_RINGS.finditer(sentence):
        b = next(b for b in design.passive_bearings if b.name == m[1])
        d = _f(m[2]) * 1e-3
        out.append(
            (
                m[0],
                _replace_bearing(
                    design,
                    m[1],
                    rotor_rings=tuple(dataclasses.replace(r, z=r.z + d) for r in b.rotor_rings),
                    stator_rings=tuple(dataclasses.replace(r, z=r.z + d) for r in b.stator_rings),
                ),
            )
        )
    for m in RAISE.finditer(sentence):
        b = next(b for b in design.passive_bearings if b.name == m[1])
        assert b.stated is not None
        out.append(
            (
                m[0],
                _replace_bearing(design, m[1], stated=dataclasses.replace(b.stated, tilt_stiffness=_f(m[3]))),
            )
        )
    return out


def _stated(design: Design, name: str, **kw: float) -> Design:
    b = next(b for b in design.passive_bearings if b.name == name)
    assert b.stated is not None
    return _replace_bearing(design, name, stated=dataclasses.replace(b.stated, **kw))


def _fan_variants(rng: np.random.Generator, n: int) -> list[Design]:
    """The fan on its rings (free rotor, Table 1 at the force centres) with stiffnesses and L varied."""
    fan = load_spec(UNSTABLE)
    out = []
    for _ in range(n):
        d = _stated(
            fan, "I", radial_stiffness=8000 * rng.uniform(0.5, 1.5), tilt_stiffness=rng.uniform(5, 25)
        )
        d = _stated(d, "II", radial_stiffness=38000 * rng.uniform(0.5, 1.5))
        rotor = dataclasses.replace(d.rotor, cg_to_pivot=rng.uniform(0.0, 0.03))
        out.append(dataclasses.replace(d, rotor=rotor))
    return out


def _heavy_variants(rng: np.random.Generator, n: int) -> list[Design]:
    """tests/data/heavy_rings.yaml (rings used) with the lowest stack raised towards O: it tips over."""
    heavy = load_spec(HEAVY)
    out = []
    for _ in range(n):
        lift = rng.uniform(0.030, 0.055)
        iii = next(b for b in heavy.passive_bearings if b.name == "III")
        d = _replace_bearing(
            heavy,
            "III",
            rotor_rings=tuple(dataclasses.replace(r, z=r.z + lift) for r in iii.rotor_rings),
            stator_rings=tuple(dataclasses.replace(r, z=r.z + lift) for r in iii.stator_rings),
        )
        out.append(
            dataclasses.replace(d, rotor=dataclasses.replace(d.rotor, cg_to_pivot=rng.uniform(0.02, 0.04)))
        )
    return out


@pytest.mark.slow
def test_every_printed_stability_remedy_applied_as_printed_passes() -> None:
    """Random failing variants of the fan and of tests/data: each printed remedy, as printed, passes."""
    rng = np.random.default_rng(23)
    checked = 0
    kinds: set[str] = set()
    failing = 0
    for d in _fan_variants(rng, 5) + _heavy_variants(rng, 4):
        (g,) = evaluate(d, Results(d), only={"static-stability"})
        if g.passed:
            continue
        failing += 1
        remedies = printed_remedies(d, g.explanation)
        assert ("Fix (checked" in g.explanation) == bool(remedies), g.explanation
        for text, fixed in remedies:
            (after,) = evaluate(fixed, Results(fixed), only={"static-stability"}, explain=False)
            assert after.passed, f"{text}: {after.value:.4g} 1/s^2 after it"
            checked += 1
            kinds.add(text.split(" ")[0] + (" rings" if "rings" in text else ""))
    assert failing >= 6  # the variants are failing ones
    assert checked >= 12
    assert kinds >= {"add", "move", "move rings", "raise"}


def test_the_other_gates_a_remedy_moves_are_named() -> None:
    """On the fan: what the sentence says each remedy makes pass or fail is what the copy's gates do."""
    fan = load_spec(UNSTABLE)
    res = Results(fan)
    (g,) = evaluate(fan, res, only={"static-stability"})
    before = {x.id: x.status for x in evaluate(fan, res, explain=False) if x.severity == "error"}
    remedies = printed_remedies(fan, g.explanation)
    assert len(remedies) == 3
    parts = re.split(r" \(\d\) ", g.explanation)[1:]
    assert len(parts) == 3
    for text, fixed in remedies:
        (part,) = [p for p in parts if p.startswith(text)]
        after = {
            x.id: x.status for x in evaluate(fixed, Results(fixed), explain=False) if x.severity == "error"
        }
        moved = {gid for gid in after if gid != "static-stability" and after[gid] != before[gid]}
        said = (
            re.findall(r"([a-z]+(?:-[a-z]+)+)", part.split("; it also makes ")[-1])
            if "also" in part
            else []
        )
        assert sorted(said) == sorted(moved), part  # each moved gate named, and named once


def test_the_least_added_stiffness_is_the_closed_form_over_the_rotors_length() -> None:
    """The fan (free rotor): Table 1 at the rings' force centres, the active bearing at O."""
    fan = load_spec(UNSTABLE)
    centres = [compute_bearing(b).tilt_centre for b in fan.passive_bearings]
    kr = 8000.0 + 38000.0 + 1000.0
    c = 8000.0 * centres[0] + 38000.0 * centres[1]
    r = fan.rotor
    kt = 16.62 + 1.4 + 0.01 - r.mass * GRAVITY * r.cg_to_pivot
    det = kr * kt - c * c
    assert det < 0
    # the rotor's length: O (the thrust disk) to the top of bearing I's rotor ring, 43.377 + 2.5 mm
    lo, hi = 0.0, 43.377e-3 + 2.5e-3

    def need(z: float) -> float:
        return abs(det) / (kr * z * z - 2 * c * z + kt)

    # the denominator is negative between its roots (11.4 and 33.6 mm): stiffness there makes it worse;
    # minimise over the two parts of the length where it is positive
    z1, z2 = sorted(np.roots([kr, -2 * c, kt]).real)
    assert lo < z1 < z2 < hi
    parts = [(lo, z1 - 1e-9), (z2 + 1e-9, hi)]
    best = [minimize_scalar(need, bounds=p, method="bounded", options={"xatol": 1e-12}) for p in parts]
    closed = min(min(need(a), need(b)) for a, b in parts)
    assert closed <= min(float(x.fun) for x in best) * (1 + 1e-9)
    (add,) = [x for x in stability_candidates(fan, Results(fan)) if x.kind == "add-stiffness"]
    assert add.exact == pytest.approx(closed, rel=1e-9)
    assert add.z == pytest.approx(hi, abs=1e-4)  # printed to 0.1 mm
    assert add.exact < need(0.0)  # less than the 15,185 N/m at O the gate printed before
    # independent check: bisection on the smallest eigenvalue of K + dk v v^T at that plane
    k = np.array([[kr, c], [c, kt]])
    v = np.array([1.0, hi])
    a, b = 0.0, 1e6
    for _ in range(200):
        mid = 0.5 * (a + b)
        a, b = (a, mid) if np.linalg.eigvalsh(k + mid * np.outer(v, v)).min() > 0 else (mid, b)
    assert add.exact == pytest.approx(b, rel=1e-9)
    # the printed number: 1 % above the least, rounded up at the third digit
    assert add.stiffness == math.ceil(add.exact * 1.01 / 100) * 100


@pytest.mark.slow
def test_the_printed_minimum_run_up_acceleration_passes(fan_fixed: Design) -> None:
    """runup-amplitude's "needs >= N rad/s^2", applied as printed, passes (random damping and I_a)."""
    rng = np.random.default_rng(5)
    pattern = re.compile(r"needs >= ([\d,]+) rad/s\^2")
    checked = 0
    for _ in range(5):
        rotor = dataclasses.replace(
            fan_fixed.rotor, damping_ratio=rng.uniform(0.01, 0.04), inertia_polar=rng.uniform(1.4e-5, 1.5e-4)
        )
        d = dataclasses.replace(fan_fixed, rotor=rotor, runup=RunUp(acceleration=rng.uniform(20.0, 200.0)))
        (g,) = evaluate(d, Results(d), only={"runup-amplitude"})
        m = pattern.search(g.explanation)
        if g.passed or m is None:
            continue
        fixed = dataclasses.replace(d, runup=RunUp(acceleration=_f(m[1])))
        (after,) = evaluate(fixed, Results(fixed), only={"runup-amplitude"})
        assert after.passed, (m[0], after.explanation)
        checked += 1
    assert checked >= 3
