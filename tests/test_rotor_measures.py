"""Rotor measures against values computed here: which critical speed is worst, tilt fractions, free tilt.

- ``critical-speed-separation`` judges each crossing against its own API 684
  requirement, so the worst crossing is the one with the least margin *beyond its
  requirement*, not the least raw margin (two made-up crossings where the two
  orders disagree; the verdict follows from them by hand).
- A mode's tilt fraction is the share of its kinetic energy in rotation about the
  CG: the whole kinetic energy is ``q^H M q`` with the mass matrix about the pivot O,
  ``M = [[m, m L], [m L, I_t]]`` (built here from the spec's numbers), and the
  rotational part ``I_cg |phi|^2`` with ``I_cg = I_t - m L^2`` (parallel-axis theorem:
  the spec's ``I_t`` is about O). Pure rotation about the CG is all tilt, pure
  translation none.
- The free rotor's tilt-stability value is the tilting stiffness with translation
  free, ``k_t - c^2 / k_r`` about O without gravity (the gate's limit is ``m g L``), from
  the bearing totals and the ring force centres as in test_stability; gravity once.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ambdesign.analyses import Results
from ambdesign.constants import GRAVITY
from ambdesign.gates import evaluate
from ambdesign.model import Design
from ambdesign.rotor.modes import ModelStack, tilt_fraction


def _crossing(speed_rpm: float, margin: float, required: float) -> SimpleNamespace:
    return SimpleNamespace(speed=speed_rpm * math.pi / 30, harmonic=1.0, branch="tilt forward",
                           direction="forward", mode_type="tilt", frequency=speed_rpm / 60,
                           damping_ratio=0.05, amplification_factor=10.0, required_margin=required,
                           margin=margin, unbalance_excited=True)


def _separation(fan_fixed: Design, crossings: list[SimpleNamespace]):  # type: ignore[no-untyped-def]
    results = {
        "static_stability": SimpleNamespace(stable=True, model="fixed-point", note="(fixed-point)"),
        "campbell": SimpleNamespace(critical_speeds=crossings, operating_range=(0.0, 400.0),
                                    speed=np.array([0.0, 1000.0]), assembly="fixed-point"),
    }
    design = fan_fixed if "critical-speed-separation" not in fan_fixed.gates else _without_override(fan_fixed)
    (g,) = evaluate(design, results, only={"critical-speed-separation"})
    return g


def _without_override(d: Design) -> Design:
    import dataclasses

    gates = {k: (dataclasses.replace(v, limit=None) if k == "critical-speed-separation" else v)
             for k, v in d.gates.items()}
    return dataclasses.replace(d, gates=gates)


def test_worst_crossing_is_the_one_shortest_of_its_own_requirement(fan_fixed: Design) -> None:
    # A: 25 % from the range, 26 % required (short by 1 %); B: 10 %, 5 % required (5 % to spare).
    # The least raw margin is B's, which passes: taking it would call the design a PASS.
    a = _crossing(5000.0, 0.25, 0.26)
    b = _crossing(4400.0, 0.10, 0.05)
    for order in ([a, b], [b, a]):
        g = _separation(fan_fixed, order)
        assert g.value == 0.25
        assert g.limit == 0.26
        assert not g.passed
        assert "short by 1.0%" in g.explanation
    # with A keeping its requirement, B (5 % to spare) is the closest and everything passes
    a_ok = _crossing(5000.0, 0.40, 0.26)
    g = _separation(fan_fixed, [a_ok, b])
    assert g.passed
    assert g.value == 0.10
    assert g.limit == 0.05


@pytest.mark.parametrize("which", ["fixed", "free"])
def test_tilt_fraction_is_the_rotational_share_of_the_kinetic_energy(
    fan_design: Design, fan_fixed: Design, which: str
) -> None:
    design = fan_design if which == "free" else fan_fixed
    model = Results(design)["rotor_model"]
    r = design.rotor
    m, it = r.mass, r.inertia_transverse
    L = r.cg_to_pivot if model.assembly == "free" else 0.0
    assert (model.assembly == "free") == (which == "free")
    M = np.array([[m, m * L], [m * L, it]])
    rng = np.random.default_rng(4)
    q = rng.normal(size=(1, 3, 2, 5)) + 1j * rng.normal(size=(1, 3, 2, 5))
    # pure rotation about the CG (u_r = -L phi) and pure translation among them
    q[0, 0, :, 0] = [-L, 1.0]
    q[0, 0, :, 1] = [1.0, 0.0]
    frac = tilt_fraction(ModelStack.of([model]), q)
    energy = np.einsum("...ik,ij,...jk->...k", q.conj(), M, q).real  # q^H M q per mode
    rot = (it - m * L * L) * np.abs(q[..., 1, :]) ** 2
    np.testing.assert_allclose(frac, rot / energy, rtol=1e-12)
    assert frac[0, 0, 0] == pytest.approx(1.0, rel=1e-12)
    assert frac[0, 0, 1] == 0.0


def test_free_rotor_tilt_value_counts_gravity_once(fan_design: Design) -> None:
    from ambdesign.magnets.bearings import totals
    from ambdesign.magnets.rings import compute_bearing

    r = Results(fan_design)
    assert r["static_stability"].model == "free"
    b = totals(fan_design)
    centres = [compute_bearing(p).tilt_centre for p in fan_design.passive_bearings]
    c = sum(p.radial_stiffness * e for p, e in zip(b.passive, centres, strict=True))
    free_kt = b.tilt_stiffness - c * c / b.radial_stiffness  # about the coupling-free point, no gravity
    mgl = fan_design.rotor.mass * GRAVITY * fan_design.rotor.cg_to_pivot
    (g,) = evaluate(fan_design, r, only={"tilt-stability"})
    assert g.value == pytest.approx(free_kt, rel=1e-9)
    assert g.limit == pytest.approx(mgl, rel=1e-12)
    assert g.passed == (free_kt > mgl)


def test_divergence_rate_of_the_unstable_free_rotor(unstable_design: Design) -> None:
    """M q'' + K q = 0 with q = phi e^{sigma t}: sigma^2 = -lambda_1 of K phi = lambda M phi (scipy)."""
    import scipy.linalg

    r = Results(unstable_design)
    s = r["static_stability"]
    model = r["rotor_model"]
    assert not s.stable
    lam = scipy.linalg.eigh(model.stiffness_matrix, model.mass_matrix, eigvals_only=True)
    assert lam[0] < 0
    assert s.growth_rate == pytest.approx(math.sqrt(-lam[0]), rel=1e-12)
    # and the mode grows as e^{sigma t}: sigma^2 M phi + K phi = 0 for the eigenvector
    _, vec = scipy.linalg.eigh(model.stiffness_matrix, model.mass_matrix)
    phi = vec[:, 0]
    residual = s.growth_rate**2 * model.mass_matrix @ phi + model.stiffness_matrix @ phi
    assert np.linalg.norm(residual) <= 1e-9 * np.linalg.norm(model.stiffness_matrix @ phi)
