"""The fast paths of the batched rotor analyses equal the straightforward computations.

Two savings of a design population (issue 24's candidates per second), each
against the computation it replaces, on random rotors that include statically
unstable and divergent ones, repeated eigenvalues, zero speed and gyroscopic
extremes:

- the static stability and the Campbell diagram share one LAPACK solve of the
  speed grid (:func:`ambdesign.rotor.modes.coupled_eigenvalues`): the shared
  eigenvalues are ``numpy.linalg.eigvals`` of the state matrices bit for bit,
  the second analysis asks LAPACK nothing, and a rotor one ulp away is solved
  afresh (never a stale result);
- the run-up's dwell tables and closed form skip each rotor's padding past its
  own sample count: against the former padded tables and loop (copied below as
  the reference), the exponentials are equal bit for bit and the forced
  response, peaks and histories to 1e-14 of their largest value (the sum over
  the four modes in another order).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from ambdesign.analyses import batch_group
from ambdesign.model import Design
from ambdesign.rotor import modes, ramp, rigid


def _random_model(rng: np.random.Generator, *, coupled: bool, kind: str = "") -> rigid.RotorModel:
    """A rigid rotor with random positive-definite mass matrix; ``kind`` picks an extreme."""
    m = rng.uniform(0.05, 2.0)
    it = m * rng.uniform(1e-4, 1e-2)
    c = rng.uniform(-0.3, 0.3) * np.sqrt(m * it) if coupled else 0.0
    kr, kt = rng.uniform(1e3, 1e5), rng.uniform(1.0, 200.0)
    kc = rng.uniform(-0.5, 0.5) * np.sqrt(kr * kt) if coupled else 0.0
    ia = it * rng.uniform(0.1, 1.9)
    zeta = rng.uniform(0.0, 0.08)
    if kind == "divergent":  # an indefinite stiffness matrix: a real growing mode
        kt = -abs(kt)
    elif kind == "repeated":  # K = w^2 M, no damping: both modes at one frequency at rest (double roots)
        kc, kt, zeta = kr / m * c, kr / m * it, 0.0
    elif kind == "gyroscopic":  # a disc: I_a nearly 2 I_t and a light tilt stiffness
        ia, kt = 1.99 * it, 1e-2
    elif kind == "undamped":
        zeta = 0.0
    mass = np.array([[m, c], [c, it]])
    k = np.array([[kr, kc], [kc, kt]])
    if kind == "repeated" and coupled:
        k = kr / m * mass
    d = rigid.modal_damping(mass, k, zeta) if zeta else np.zeros((2, 2))
    if kind == "unstable":  # negative damping: every mode grows
        d = -rigid.modal_damping(mass, np.abs(k), 0.02)
    if not coupled:
        d = np.diag(np.diag(d))
    planes = (
        rigid.Plane("top", 0.04, 5e-4, 1e-4),
        rigid.Plane("bottom", -0.01, 5e-4, 1e-4),
    )
    return rigid.RotorModel(
        assembly="free" if coupled else "fixed-point",
        mass_matrix=mass,
        damping_matrix=d,
        stiffness_matrix=k,
        inertia_polar=ia,
        unbalance=m * 20e-6 * np.array([1.0, rng.uniform(-0.02, 0.04)]),
        mass=m,
        inertia_transverse=it,
        cg_to_pivot=c / m if coupled else 0.0,
        planes=planes,
    )


KINDS = ("", "divergent", "unstable", "gyroscopic", "undamped", "repeated")


def _models(seed: int, *, coupled: bool, n: int = 24) -> list[rigid.RotorModel]:
    rng = np.random.default_rng(seed)
    out = [_random_model(rng, coupled=coupled, kind=KINDS[i % len(KINDS)]) for i in range(n)]
    return [m for m in out if m.decoupled != coupled]


@pytest.fixture
def lapack_calls(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[tuple[int, ...]]]:
    """The shapes of every ``numpy.linalg.eigvals`` call (the memo of earlier tests cleared)."""
    calls: list[tuple[int, ...]] = []
    real = np.linalg.eigvals

    def counted(a: Any) -> Any:
        calls.append(np.shape(a))
        return real(a)

    monkeypatch.setattr(np.linalg, "eigvals", counted)
    modes._kept.clear()
    yield calls
    modes._kept.clear()


def test_the_shared_grid_solve_is_lapack_bit_for_bit(lapack_calls: list[tuple[int, ...]]) -> None:
    """max_real_part then branches on one stack and grid: one LAPACK call, eigvals' own numbers."""
    models = _models(5, coupled=True)
    assert len(models) >= 18
    stack = modes.ModelStack.of(models)
    rng = np.random.default_rng(6)
    top = rng.uniform(100.0, 3000.0, len(models))
    top[::5] = 2e5  # gyroscopic extremes: the forward mode far above the backward one
    w = np.linspace(0.0, 1.0, 300)[None] * top[:, None]  # every grid starts at zero speed
    ref = np.linalg.eigvals(stack.state_matrices(w))
    lapack_calls.clear()
    re = modes.max_real_part(stack, w)
    lam, _ = modes.branches(stack, w)
    lam_all = modes.eigenvalues(stack, w)
    assert lapack_calls == [(len(models), 300, 4, 4)]
    np.testing.assert_array_equal(lam_all, ref)
    np.testing.assert_array_equal(re, ref.real.max(axis=-1))
    np.testing.assert_array_equal(np.sort_complex(lam), np.sort_complex(ref))
    assert (re > 1e-6).any()  # divergent rotors
    assert (re < 0).any()  # and stable ones
    at_rest = np.sort_complex(ref[:, 0])
    gap = np.abs(np.diff(at_rest, axis=-1)).min(axis=-1) / np.abs(at_rest).max(axis=-1)
    assert (gap < 1e-6).any()  # double roots at zero speed among them
    # a copy each time: a caller writing into its eigenvalues leaves the next caller's intact
    lam_all[:] = 0.0
    np.testing.assert_array_equal(modes.eigenvalues(stack, w), ref)
    assert len(lapack_calls) == 1


def test_a_rotor_one_ulp_away_is_solved_afresh(lapack_calls: list[tuple[int, ...]]) -> None:
    """Any change of the inputs (a stiffness, a damping term, I_a, a speed) misses the memo."""
    models = _models(8, coupled=True, n=6)
    w = np.linspace(0.0, 900.0, 50)[None].repeat(len(models), axis=0)
    base = modes.ModelStack.of(models)
    modes.eigenvalues(base, w)
    changed: list[tuple[modes.ModelStack, np.ndarray]] = []
    for field in ("stiffness_matrix", "damping_matrix", "mass_matrix"):
        a = getattr(base, field).copy()
        a[2, 0, 1] = np.nextafter(a[2, 0, 1], np.inf)
        changed.append((modes.ModelStack(**{**base.__dict__, field: a}), w))
    g = base.gyroscopic_matrix.copy()
    g[1, 1, 1] = np.nextafter(g[1, 1, 1].imag, -np.inf) * 1j
    changed.append((modes.ModelStack(**{**base.__dict__, "gyroscopic_matrix": g}), w))
    w2 = w.copy()
    w2[3, 17] = np.nextafter(w2[3, 17], np.inf)
    changed.append((base, w2))
    for stack, speeds in changed:
        n = len(lapack_calls)
        got = modes.eigenvalues(stack, speeds)
        assert len(lapack_calls) == n + 1
        np.testing.assert_array_equal(got, np.linalg.eigvals(stack.state_matrices(speeds)))


def test_the_memo_keeps_its_budget(
    lapack_calls: list[tuple[int, ...]], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Past KEEP_BYTES the oldest solves go; the latest is always kept (the pair of analyses shares it)."""
    models = _models(9, coupled=True, n=6)
    stack = modes.ModelStack.of(models)
    grids = [np.linspace(0.0, top, 40)[None].repeat(len(models), axis=0) for top in (500.0, 600.0, 700.0)]
    monkeypatch.setattr(modes, "KEEP_BYTES", 1)
    for w in grids:
        modes.eigenvalues(stack, w)
    assert len(modes._kept) == 1
    modes.eigenvalues(stack, grids[-1])
    assert len(lapack_calls) == 3
    modes.eigenvalues(stack, grids[0])
    assert len(lapack_calls) == 4


def test_a_study_group_solves_its_grid_once(fan_design: Design, lapack_calls: list[tuple[int, ...]]) -> None:
    """Static stability and Campbell of a group of free-rotor variants: one grid solve for both."""
    import dataclasses

    designs = []
    for k in (0.8, 1.0, 1.3, 2.0):
        pbs = tuple(
            dataclasses.replace(
                b, stated=dataclasses.replace(b.stated, radial_stiffness=k * b.stated.radial_stiffness)
            )
            for b in fan_design.passive_bearings
        )
        designs.append(dataclasses.replace(fan_design, passive_bearings=pbs))
    group = batch_group(designs)
    for r in group:
        assert r["rotor_model"].assembly == "free"
        assert not r["rotor_model"].decoupled
    group[0]["static_stability"]
    group[0]["campbell"]
    grid = [s for s in lapack_calls if len(s) == 4 and s[1] > 1]
    assert grid == [(len(designs), designs[0].analysis.speed_points, 4, 4)]


# --- the run-up's dwell: the former padded computation, kept here as the reference ---------------


def _padded_tables(basis: ramp.Basis, vs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The former ``ramp.dwell_tables``: every rotor on the longest rotor's sample grid."""
    n_max = int(basis.dwell_steps[vs].max())
    i = np.arange(1, n_max + 1)
    valid = i[None, :] <= basis.dwell_steps[vs, None]
    dt = basis.dwell[vs] / basis.dwell_steps[vs]
    t = np.where(valid, dt[:, None] * i[None, :], 0.0)
    mu = basis.hold_mu[vs]
    n_blocks = -(-n_max // ramp.STEP_BLOCK)
    start = np.exp(mu[:, None, :] * (dt[:, None] * (np.arange(n_blocks) * ramp.STEP_BLOCK + 1.0))[..., None])
    step = np.exp(mu * dt[:, None])
    powers = np.ones((vs.size, ramp.STEP_BLOCK, 4), complex)
    powers[:, 1:] = np.cumprod(np.broadcast_to(step[:, None, :], (vs.size, ramp.STEP_BLOCK - 1, 4)), axis=1)
    e = (start[:, :, None, :] * powers[:, None, :, :]).reshape(vs.size, -1, 4)[:, :n_max]
    zt = mu[:, None, :] * t[..., None]
    forced = t[..., None] * ramp.phi1(zt, e) * (basis.hold_beta[vs] * basis.rated[vs, None] ** 2)[:, None, :]
    e[~valid] = 0.0
    q = np.einsum("vrm,vim->vir", basis.hold_rows[vs], forced)
    q[~valid] = 0.0
    return e, q


def _padded_dwell(basis: ramp.Basis, cs: Any, peak: np.ndarray, hist: np.ndarray, slot: np.ndarray) -> None:
    """The former ``ramp._dwell``: every case over the longest dwell, on the padded tables."""
    e, q = _padded_tables(basis, np.arange(basis.stack.size))
    z, wt = basis.stack.z, basis.stack.weight
    qp = (q[:, :, :1] + z[:, None, :] * q[:, :, 1:2]) * wt[:, None, :]
    rows_p = (basis.hold_rows[:, None, 0, :] + z[..., None] * basis.hold_rows[:, None, 1, :]) * wt[..., None]
    e_t, q_t, qp_t = (np.ascontiguousarray(a.transpose(0, 2, 1)) for a in (e, q, qp))
    for c0 in range(0, cs.vi.size, 32):
        sl = slice(c0, c0 + 32)
        v = cs.vi[sl]
        a = rows_p[v] * cs.x[:, sl].T[:, None, :]
        u = np.einsum("bpm,bmi->bpi", a, e_t[v]) + qp_t[v]
        peak[cs.ids[sl]] = np.maximum(peak[cs.ids[sl]], np.abs(u).max(axis=(1, 2)))
    mine = np.nonzero(slot[cs.ids] >= 0)[0]
    if mine.size:
        v = cs.vi[mine]
        u2 = np.einsum("brm,bmi->bri", basis.hold_rows[v] * cs.x[:, mine].T[:, None, :], e_t[v]) + q_t[v]
        for c, k, uk in zip(cs.ids[mine], basis.dwell_steps[v], u2, strict=True):
            hist[slot[c], basis.steps : basis.steps + k] = uk[:, :k].T


@pytest.mark.parametrize("coupled", [True, False])
def test_the_dwell_without_padding_equals_the_padded_one(
    coupled: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Tables, peaks and histories of random rotors (dwell counts from 50 to 4,000 samples)."""
    models = [
        m for m in _models(11 if coupled else 12, coupled=coupled, n=30) if not m.stiffness_matrix[1, 1] < 0
    ]
    stack = ramp.Stack.of(models)
    rng = np.random.default_rng(13)
    rated = rng.uniform(200.0, 1500.0, stack.size)
    near = np.sqrt(stack.stiffness[:, 0, 0] / stack.mass[:, 0, 0]) * 1.01  # slow beats: long dwells
    rated[::3] = near[::3]
    basis = ramp.prepare(stack, rated, steps=60)
    assert basis.dwell_steps.min() < 200  # ragged: padding to skip
    assert basis.dwell_steps.max() > 1000
    vs = np.arange(stack.size)
    e, q, valid = ramp.dwell_tables(basis, vs)
    e_ref, q_ref = _padded_tables(basis, vs)
    np.testing.assert_array_equal(e, e_ref)
    scale = np.abs(q_ref).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(q / scale, q_ref / scale, rtol=0, atol=1e-14)
    assert not q[~valid].any()
    case_v = np.concatenate([vs, vs[::3]])
    acc = np.concatenate([rng.uniform(50.0, 5000.0, vs.size), np.full(vs[::3].size, 300.0)])
    keep = list(range(0, case_v.size, 2))
    got = ramp.run(basis, case_v, acc, keep=keep)
    monkeypatch.setattr(ramp, "_dwell", _padded_dwell)
    ref = ramp.run(ramp.prepare(stack, rated, steps=60), case_v, acc, keep=keep)
    np.testing.assert_allclose(got.peak, ref.peak, rtol=1e-14, atol=0)
    for c in keep:
        h, hr = got.history[c], ref.history[c]
        assert h.shape == hr.shape
        s = np.abs(hr).max()
        np.testing.assert_allclose(h / s, hr / s, rtol=0, atol=1e-14)
