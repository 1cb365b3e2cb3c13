"""The batched run-up (ambdesign.rotor.runup.analyse_batch, ambdesign.rotor.ramp).

A batch of different rotors must give each rotor's numbers computed alone; the
pieces that replace the former per-rotor code are checked against independent
computations (LAPACK eigenvalues, the step-by-step recursion at constant speed,
the steady response of ambdesign.rotor.unbalance).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ambdesign.analyses import BATCHED, Results, compute_batch
from ambdesign.magnets.bearings import totals
from ambdesign.model import Clearance, Design, RunUp
from ambdesign.rotor import ramp, runup, runup_search, unbalance
from ambdesign.rotor.rigid import assemble, eig_blocks


def _rotor(design: Design, **kw: object) -> Design:
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, **kw))


def _stated(design: Design, index: int, **kw: float) -> Design:
    pbs = list(design.passive_bearings)
    pbs[index] = dataclasses.replace(pbs[index], stated=dataclasses.replace(pbs[index].stated, **kw))
    return dataclasses.replace(design, passive_bearings=tuple(pbs))


def _variants(fan_fixed: Design) -> list[Design]:
    """Rotors differing in every input the run-up reads."""
    positioned = tuple(
        dataclasses.replace(b, position=z)
        for b, z in zip(fan_fixed.passive_bearings, (0.0, 0.01), strict=True)
    )
    return [
        fan_fixed,
        _rotor(fan_fixed, mass=0.21, eccentricity=95e-6),
        _stated(_rotor(fan_fixed, rated_speed=450.0), 0, radial_stiffness=8400.0, tilt_stiffness=16.0),
        dataclasses.replace(_rotor(fan_fixed, damping_ratio=0.03), runup=RunUp(acceleration=300.0)),
        dataclasses.replace(fan_fixed, runup=None),  # no acceleration: the search only
        _stated(fan_fixed, 0, tilt_stiffness=120.0),  # no crossing below rated: quasi-static passes
        _stated(fan_fixed, 0, tilt_stiffness=-1.38),  # total tilt 0.02 N m/rad < m g L: statically unstable
        # free rotor: coupled, three clearance planes of different limits
        dataclasses.replace(
            _rotor(
                fan_fixed,
                clearances=(
                    Clearance("I", 0.0, 0.5e-3),
                    Clearance("II", 0.01, 0.4e-3, 0.15e-3),
                    Clearance("tips", 0.04, 1e-3),
                ),
            ),
            passive_bearings=positioned,
        ),
        _rotor(fan_fixed, mass=0.195, rated_speed=400.0),
    ]


def _assert_same(batch: runup.RunUp, alone: runup.RunUp) -> None:
    assert batch.stable == alone.stable
    assert batch.note == alone.note
    assert batch.peak_plane == alone.peak_plane
    assert batch.acceleration == alone.acceleration
    for name in ("peak_radial", "peak_tilt", "peak_displacement", "peak_speed", "duration"):
        np.testing.assert_allclose(getattr(batch, name), getattr(alone, name), rtol=1e-12)
    m, n = batch.minimum, alone.minimum
    np.testing.assert_allclose(
        [m.acceleration, m.maximum, *m.bracket], [n.acceleration, n.maximum, *n.bracket], rtol=1e-12
    )
    assert m.evaluations == n.evaluations
    for name in ("time", "speed", "radial", "tilt", "displacement"):
        np.testing.assert_allclose(getattr(batch, name), getattr(alone, name), rtol=1e-12, atol=0)


def test_a_batch_of_different_rotors_equals_each_alone(fan_fixed: Design) -> None:
    designs = _variants(fan_fixed)
    batch = runup.analyse_batch(designs, [Results(d) for d in designs])
    alone = [runup.analyse(d, Results(d)) for d in designs]
    for b, a in zip(batch, alone, strict=True):
        _assert_same(b, a)
    # the set covers what it claims: an unstable rotor, a quasi-static pass, no acceleration,
    # a finite minimum, a passing window closed above, a coupled rotor
    assert [r.stable for r in batch].count(False) == 1
    assert batch[5].minimum.acceleration == 0.0
    assert batch[5].minimum.evaluations == 0
    assert batch[4].acceleration is None
    assert batch[4].time.size == 0
    assert batch[4].minimum.evaluations > 12
    assert any(math.isfinite(r.minimum.maximum) for r in batch)
    assert len(batch[7].plane_names) == 3
    assert len({r.minimum.acceleration for r in batch if r.stable}) >= 5


def test_compute_batch_registers_runup(fan_fixed: Design) -> None:
    designs = _variants(fan_fixed)[:4]
    results = [Results(d) for d in designs]
    assert "runup" in BATCHED
    compute_batch(results, ["runup"])
    for d, r in zip(designs, results, strict=True):
        _assert_same(r["runup"], runup.analyse(d, Results(d)))


def test_the_scalar_helpers_are_the_batch_of_one(fan_fixed: Design) -> None:
    """runup(), minimum_acceleration() and simulate() give the analysis' numbers."""
    model = assemble(fan_fixed, totals(fan_fixed))
    res = runup.analyse(fan_fixed, Results(fan_fixed))
    direct = runup.runup(
        model,
        acceleration=700.0,
        rated_speed=fan_fixed.rotor.rated_speed,
        limit=res.limit,
        vibration_limit=res.vibration_limit,
    )
    assert direct.peak_displacement == res.peak_displacement
    np.testing.assert_array_equal(direct.displacement, res.displacement)
    m = runup.minimum_acceleration(model, res.limit, rated_speed=fan_fixed.rotor.rated_speed, rtol=2e-3)
    assert m == res.minimum
    traj = runup.simulate(model, np.array([700.0]), fan_fixed.rotor.rated_speed)
    np.testing.assert_array_equal(traj.displacement[0], res.displacement)
    np.testing.assert_array_equal(traj.time[0], res.time)


def test_dwell_sample_times_are_those_of_the_eig_blocks_formula(fan_fixed: Design) -> None:
    """Duration and count from the beats at rated speed; reference: rigid.eig_blocks (the former code)."""
    for d in _variants(fan_fixed):
        model = assemble(d, totals(d))
        w = d.rotor.rated_speed
        lam, _ = eig_blocks(model.momentum_state_matrices(np.array([w])), decoupled=model.decoupled)
        beat = np.abs(lam[0].imag - w)
        beat = beat[beat > 1e-9]
        duration = min(5.0, 3.0 * 2 * math.pi / float(beat.min()))
        steps = int(min(4000, max(50, math.ceil(duration / (2 * math.pi / float(beat.max()) / 12.0)))))
        assert runup.dwell_settings(model, w) == (duration, steps)


def test_closed_form_dwell_equals_the_step_recursion(fan_fixed: Design) -> None:
    """z(t) = e^{Lambda t}(z0 - zp) + zp e^{jWt} against 600 fixed-frame exponential steps, 1e-12."""
    model = assemble(fan_fixed, totals(fan_fixed))
    w, duration, n = 0.9 * fan_fixed.rotor.rated_speed, 0.35, 600
    traj = runup.constant_speed(model, w, duration, steps=n)
    a = model.momentum_state_matrices(np.array([w]))[0]
    lam, vec = np.linalg.eig(a)
    vinv = np.linalg.inv(vec)
    beta = vinv @ np.concatenate([np.zeros(2), model.unbalance])
    h = duration / n
    p = (vec * np.exp(lam * h)) @ vinv
    g = (np.exp(1j * w * h) - np.exp(lam * h)) / (1j * w - lam)
    state = np.zeros(4, complex)
    ref = np.empty((n, 2), complex)
    for k in range(n):
        state = p @ state + vec @ (g * beta * w**2 * np.exp(1j * w * h * k))
        ref[k] = state[:2]
    scale = np.abs(ref).max(axis=0)
    np.testing.assert_allclose(traj.u[0] / scale, ref / scale, rtol=0, atol=1e-12)


def test_eig2_matches_lapack() -> None:
    rng = np.random.default_rng(3)
    a = rng.normal(size=(200, 2, 2)) + 1j * rng.normal(size=(200, 2, 2))
    a[:20] *= 1e-3
    lam, vec = ramp.eig2(a)
    ref = np.sort_complex(np.linalg.eigvals(a))
    np.testing.assert_allclose(np.sort_complex(lam), ref, rtol=1e-13, atol=0)
    residual = np.abs(a @ vec - vec * lam[:, None, :]).max(axis=1)
    assert np.all(residual < 1e-14 * np.abs(a).max(axis=(1, 2))[:, None] * np.abs(vec).max(axis=1))


def test_phi1_against_expm1() -> None:
    """(e^z - 1) / z with its series near 0: equal to expm1(z) / z (numpy's, no cancellation) to 1e-14."""
    z = np.concatenate([np.geomspace(1e-9, 30, 200) * np.exp(1j * np.linspace(0, 6, 200)), [-80 + 3j]])
    np.testing.assert_allclose(ramp.phi1(z, np.exp(z)), np.expm1(z) / z, rtol=1e-14)
    assert ramp.phi1(np.zeros(1, complex), np.ones(1, complex))[0] == 1.0


def test_quasi_static_peaks_are_the_steady_response(fan_fixed: Design) -> None:
    designs = [d for d in _variants(fan_fixed) if d.passive_bearings[0].position is None]
    models = [assemble(d, totals(d)) for d in designs]
    rated = np.array([d.rotor.rated_speed for d in designs])
    got = runup_search.quasi_static_peaks(ramp.Stack.of(models), rated, points=4000)
    for g, model, w in zip(got, models, rated, strict=True):
        speeds = np.linspace(0.0, w, 4000)
        ref = unbalance.plane_amplitudes(model, unbalance.steady_response(model, speeds)).max()
        assert g == pytest.approx(ref, rel=1e-14)


def test_stopping_at_the_limit_keeps_the_verdicts(fan_fixed: Design) -> None:
    """A case dropped above its limit still reads above it; the others have their full peaks."""
    model = assemble(fan_fixed, totals(fan_fixed))
    pl = runup.plan(model, fan_fixed.rotor.rated_speed)
    acc = np.geomspace(10.0, 1e5, 40)
    full = runup.peak_displacement(pl, acc)
    limit = np.full(acc.size, 0.45e-3)
    stopped = ramp.run(pl.basis, np.zeros(acc.size, int), acc, limit=limit).peak
    assert 5 < (full > limit).sum() < acc.size - 5
    np.testing.assert_array_equal(stopped > limit, full > limit)
    np.testing.assert_array_equal(stopped[full <= limit], full[full <= limit])


def test_a_zero_acceleration_is_refused(fan_fixed: Design) -> None:
    """As the former per-variant path: a located error, not a run-up of infinite duration."""
    from ambdesign.errors import DesignError

    d = dataclasses.replace(fan_fixed, runup=RunUp(acceleration=0.0))
    with pytest.raises(DesignError, match="accelerations > 0"):
        runup.analyse(d, Results(d))
