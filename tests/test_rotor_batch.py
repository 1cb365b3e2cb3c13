"""The rotor analyses batched over a leading axis of variants equal each variant computed alone.

A study evaluates a chunk of variants through the batch entry points of
:data:`ambdesign.analyses.BATCHED`; ``check`` takes the same code path with a
batch of one. The variants below differ in every input the rotor analyses
read (mass, inertias, CG height, stiffnesses, bearing planes, damping, rated
speed and its speed grid, fixed-point and free models, one statically
unstable rotor of each model), so a batch that mixed up or shared numbers
between variants would differ from the alone computation.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
from tests.conftest import UNSTABLE

from ambdesign.analyses import Results, compute_batch
from ambdesign.model import Design
from ambdesign.rotor import modes, rigid
from ambdesign.spec import load_spec

RPM = 2 * math.pi / 60
REL = 1e-12


def _rotor(design: Design, **kw: Any) -> Design:
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, **kw))


def _speeds(design: Design, rated_rpm: float, points: int | None = None) -> Design:
    """Rated speed and the speed grid derived from it (1.25 x rated, as the spec derives it)."""
    a = design.analysis
    w = rated_rpm * RPM
    analysis = dataclasses.replace(
        a, speed_max=1.25 * w, operating_max=w, speed_points=points or a.speed_points
    )
    return dataclasses.replace(_rotor(design, rated_speed=w), analysis=analysis)


def _placed(design: Design, z: tuple[float, float], z_active: float = 0.0) -> Design:
    pbs = tuple(dataclasses.replace(b, position=p) for b, p in zip(design.passive_bearings, z, strict=True))
    ab = dataclasses.replace(design.active_bearing, position=z_active)
    return dataclasses.replace(design, passive_bearings=pbs, active_bearing=ab)


def _stated(design: Design, name: str, **kw: float) -> Design:
    pbs = tuple(
        dataclasses.replace(b, stated=dataclasses.replace(b.stated, **kw)) if b.name == name else b
        for b in design.passive_bearings
    )
    return dataclasses.replace(design, passive_bearings=pbs)


def variants(fan_design: Design) -> list[Design]:
    """Different variants: fixed-point and free, stable and not, different grids."""
    fixed = _rotor(fan_design, model="fixed-point")
    return [
        fixed,  # the paper's reading: stable, tilt crossings inside the range
        _speeds(_rotor(fixed, mass=0.23, inertia_transverse=3.3e-4), 3500.0),
        _speeds(_rotor(fixed, inertia_polar=1.4e-5, damping_ratio=0.05), 4600.0),
        _rotor(fixed, cg_to_pivot=0.03),
        _stated(fixed, "I", tilt_stiffness=-2.0),  # k_t < m g L: statically unstable (tilt)
        fan_design,  # free rotor with the found rings' force centres: statically stable
        load_spec(UNSTABLE),  # the first rings' force centres: statically unstable (coupling)
        _placed(_rotor(fan_design, damping_ratio=0.0), (0.035, 0.004)),  # free, undamped
        _speeds(_stated(_placed(fan_design, (0.03, -0.01), 0.002), "II", radial_stiffness=30000.0), 3000.0),
        _speeds(_rotor(fixed, eccentricity=60e-6), 4000.0, points=250),  # another grid length
    ]


def close(a: Any, b: Any, path: str = "") -> None:
    """Recursive equality of to_dict() trees, floats to rel 1e-12 (nan equal to nan)."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        assert a.keys() == b.keys(), path
        for k in a:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)), path
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        if math.isnan(a) or math.isnan(b):
            assert math.isnan(a), path
            assert math.isnan(b), path
        elif math.isinf(a) or math.isinf(b):
            assert a == b, path
        else:
            assert abs(a - b) <= REL * max(abs(a), abs(b)), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, path


@pytest.mark.parametrize("name", ["rotor_model", "static_stability", "campbell", "unbalance"])
def test_batch_equals_each_variant_alone(fan_design: Design, name: str) -> None:
    designs = variants(fan_design)
    batch = [Results(d) for d in designs]
    compute_batch(batch, [name])
    for d, r in zip(designs, batch, strict=True):
        assert name in r.computed()
        close(r[name].to_dict(), Results(d)[name].to_dict(), name)
    if name != "rotor_model":
        return
    models = [r["rotor_model"] for r in batch]
    assert {m.assembly for m in models} == {"fixed-point", "free"}
    # the variants differ in what they read: no two models share their matrices
    keys = {
        (
            m.mass_matrix.tobytes(),
            m.stiffness_matrix.tobytes(),
            m.damping_matrix.tobytes(),
            m.unbalance.tobytes(),
        )
        for m in models
    }
    assert len(keys) == len(models)


def test_rotor_model_is_computed_once_per_design(fan_design: Design) -> None:
    """The rotor analyses read the same model object (``results["rotor_model"]``)."""
    r = Results(fan_design)
    model = rigid.analyse_model(fan_design, r)
    assert model is r["rotor_model"]
    assert r["static_stability"].note == model.note
    assert r["campbell"].note == model.note


def test_ring_geometry_is_shared_by_equal_ring_inputs_only(
    fan_design: Design, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Bearings with the same rings (other values differing) share one ring computation;
    other rings get their own, equal to ``compute_bearing`` of that bearing."""
    from ambdesign.magnets import rings

    calls: list[str] = []
    real = rings.compute_bearing

    def counting(bearing: Any, **kw: Any) -> Any:
        calls.append(bearing.name)
        return real(bearing, **kw)

    monkeypatch.setattr(rings, "compute_bearing", counting)
    monkeypatch.setattr(rigid, "_RING_MEMO", {})
    stiffer = [_stated(fan_design, "I", radial_stiffness=8000.0 * (1 + 0.01 * i)) for i in range(5)]
    models = rigid.assemble_batch(stiffer, [Results(d)["bearings"] for d in stiffer])
    assert sorted(calls) == ["I", "II"]  # once per bearing for the five variants
    assert len({m.stiffness_matrix.tobytes() for m in models}) == 5
    b1 = fan_design.passive_bearings[0]
    moved = tuple(dataclasses.replace(r, z=r.z + 1e-3) for r in b1.rotor_rings)
    other = dataclasses.replace(
        fan_design,
        passive_bearings=(dataclasses.replace(b1, rotor_rings=moved), *fan_design.passive_bearings[1:]),
    )
    calls.clear()
    z, _ = rigid.bearing_plane(other.passive_bearings[0])
    assert calls == ["I"]
    assert z == real(other.passive_bearings[0]).tilt_centre
    z0, _ = rigid.bearing_plane(b1)
    assert z0 == real(b1).tilt_centre != z
    # -0.0 and 0.0 compare equal but are different inputs: not shared
    assert rigid._ring_key(
        dataclasses.replace(b1, rotor_rings=(dataclasses.replace(b1.rotor_rings[0], mu_r=-0.0),))
    ) != (
        rigid._ring_key(
            dataclasses.replace(b1, rotor_rings=(dataclasses.replace(b1.rotor_rings[0], mu_r=0.0),))
        )
    )
    np.testing.assert_equal(len(calls), 1)


def test_variants_cover_the_branches_of_the_batch(fan_design: Design) -> None:
    """The variants above exercise what the batch must keep apart: both models, stable and
    unstable rotors of each, decoupled and coupled, critical speeds, two grid lengths."""
    rs = [Results(d) for d in variants(fan_design)]
    models = [r["rotor_model"] for r in rs]
    stable = [r["static_stability"].stable for r in rs]
    kinds = {(m.assembly, s) for m, s in zip(models, stable, strict=True)}
    assert kinds == {("fixed-point", True), ("fixed-point", False), ("free", True), ("free", False)}
    assert {m.decoupled for m in models} == {True, False}
    assert all(r["campbell"].critical_speeds for r, s in zip(rs, stable, strict=True) if s)
    assert len({r["campbell"].speed.size for r in rs}) == 2
    assert len({float(r["campbell"].speed[-1]) for r in rs}) >= 4


def test_gates_of_a_batch_equal_each_variant_alone(fan_design: Design) -> None:
    """Every gate value, limit and margin of a batch group equals the variant computed alone."""
    from ambdesign.analyses import batch_group
    from ambdesign.gates import evaluate

    designs = variants(fan_design)
    group = batch_group(designs)
    for d, r in zip(designs, group, strict=True):
        alone = {g.id: g for g in evaluate(d, Results(d))}
        for g in evaluate(d, r):
            a = alone[g.id]
            close(
                [g.value, g.limit, g.margin, g.passed, g.explanation],
                [a.value, a.limit, a.margin, a.passed, a.explanation],
                g.id,
            )


def _decoupled_and_coupled(fan_design: Design) -> list[rigid.RotorModel]:
    ds = variants(fan_design)
    return [Results(d)["rotor_model"] for d in ds]


def test_closed_form_modes_equal_lapack(fan_design: Design) -> None:
    """The decoupled blocks' closed-form roots are the eigenvalues of the 4x4 first-order
    matrices (numpy.linalg.eigvals, an independent method) to 1e-12 of their magnitude; the
    largest real part likewise; a coupled model is solved by eigvals itself."""
    models = _decoupled_and_coupled(fan_design)
    stack = modes.ModelStack.of(models)
    w = np.linspace(0.0, 700.0, 57)[None].repeat(len(models), axis=0)
    lam = modes.eigenvalues(stack, w)
    lam_e, _ = modes.eigen(stack, w)
    np.testing.assert_array_equal(lam, lam_e)
    ref = np.linalg.eigvals(stack.state_matrices(w))
    for i, m in enumerate(models):
        for k in range(w.shape[1]):
            got, want = lam[i, k], ref[i, k]
            dist = np.abs(got[:, None] - want[None, :])  # each root against each reference root
            scale = np.abs(want).max()
            assert dist.min(axis=1).max() <= 1e-12 * scale, (i, k, m.decoupled)
            assert dist.min(axis=0).max() <= 1e-12 * scale, (i, k, m.decoupled)
    np.testing.assert_allclose(
        modes.max_real_part(stack, w), ref.real.max(axis=-1), rtol=0, atol=1e-12 * np.abs(ref).max()
    )
    assert any(m.decoupled for m in models)
    assert not all(m.decoupled for m in models)


def test_conjugate_pair_and_quadratic_limits() -> None:
    """Real coefficients with complex roots give an exact conjugate pair; tiny c gives the
    small root c/b without cancellation (x^2 + 1e8 x + 1 = 0: roots -1e8 and -1e-8)."""
    big, small = modes.quadratic_roots(np.array([0.3]), np.array([4.0]), real=True)
    assert small[0] == np.conj(big[0])
    assert abs(big[0] * small[0] - 4.0) < 1e-15 * 4.0
    big, small = modes.quadratic_roots(np.array([1e8]), np.array([1.0]))
    assert big[0] == pytest.approx(-1e8, rel=1e-15)
    assert small[0] == pytest.approx(-1e-8, rel=1e-15)
    big, small = modes.quadratic_roots(np.array([0.0]), np.array([0.0]))
    assert big[0] == 0
    assert small[0] == 0


def test_branch_order_is_the_stable_sort() -> None:
    """The pairwise ranking equals numpy's stable argsort by imaginary part, then the key within
    each pair (the sort the branches are defined by), ties included."""
    rng = np.random.default_rng(3)
    v, n = 6, 200
    im = rng.integers(-2, 3, size=(v, n, 4)).astype(float)  # many ties
    lam = rng.normal(size=(v, n, 4)) + 1j * im
    frac = rng.integers(0, 2, size=(v, n, 4)).astype(float)
    stack = modes.ModelStack.of([_model(d) for d in ([True, False] * 3)])
    got = modes.order(stack, lam, frac)
    by_im = np.argsort(im, axis=-1, kind="stable")
    key = np.where(stack.decoupled[:, None, None], frac, np.abs(im))
    want = []
    for half in (by_im[..., :2], by_im[..., 2:]):
        k = np.take_along_axis(key, half, -1)
        want.append(np.take_along_axis(half, np.argsort(k, axis=-1, kind="stable"), -1))
    np.testing.assert_array_equal(got, np.concatenate(want, axis=-1))


def _model(decoupled: bool) -> rigid.RotorModel:
    c = 0.0 if decoupled else 0.01
    return rigid.RotorModel(
        assembly="fixed-point" if decoupled else "free",
        mass_matrix=np.array([[1.0, c], [c, 0.1]]),
        damping_matrix=np.zeros((2, 2)),
        stiffness_matrix=np.array([[1e4, 0.0], [0.0, 10.0]]),
        inertia_polar=0.05,
        unbalance=np.zeros(2),
        mass=1.0,
        inertia_transverse=0.1,
        cg_to_pivot=c,
        planes=(),
    )
