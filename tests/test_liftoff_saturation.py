"""Lift-off current and saturation are each what their names say (issue 21).

The peak current is the coil current the simulation integrates, never above
the amplifier's limit; the controller's command beyond it is saturation,
reported as time at the limit and its stretches; a steady current exists only
when the integrator is not held by the limit. Expected numbers: the closed
form of a mask's stretches, the fan's 1 A and 3 A limits, the paper's 2.5 A
and 0.1 A (sec. 5).
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from ambdesign import gates
from ambdesign.analyses import Results
from ambdesign.io import dumps_json
from ambdesign.model import Design
from ambdesign.timedomain.liftoff import saturation_intervals

LIFTOFF_GATES = {"liftoff-settling", "liftoff-peak-current", "liftoff-steady-current"}


def test_saturation_intervals_of_a_mask() -> None:
    t = np.arange(10) * 0.1
    mask = np.array([0, 1, 1, 0, 0, 1, 0, 0, 1, 1], bool)
    got = saturation_intervals(t, mask)
    expected = ((0.1, 0.3), (0.5, 0.6), (0.8, 0.9))  # the last lasts to the record's end
    assert len(got) == len(expected)
    for (a, b), (c, d) in zip(got, expected, strict=True):
        assert a == pytest.approx(c, abs=1e-12)
        assert b == pytest.approx(d, abs=1e-12)
    assert saturation_intervals(t, np.zeros(10, bool)) == ()


@pytest.fixture(scope="module")
def small_amp(fan_design: Design) -> tuple[Design, Results]:
    """The fan with a 1 A amplifier: the lift-off needs more (the steady pull alone is 0.3 A)."""
    a = dataclasses.replace(fan_design.active_bearing, current_limit=1.0)
    d = dataclasses.replace(fan_design, active_bearing=a)
    return d, Results(d)


def test_peak_current_is_the_coil_current(small_amp: tuple[Design, Results]) -> None:
    d, results = small_amp
    r = results["liftoff"]
    assert r.current_limit == 1.0
    assert r.peak_command > 5.0  # what the controller asked for
    assert r.peak_current <= 1.0 + 1e-12  # what the coil carried: the amplifier clips the command
    assert r.peak_current > 0.99
    g = {x.id: x for x in gates.evaluate(d, results, only=LIFTOFF_GATES)}
    peak = g["liftoff-peak-current"]
    assert peak.value == r.peak_current
    assert peak.limit == 2.5  # the paper's, whatever the amplifier's
    text = peak.explanation
    assert f"peaked at {r.peak_current:.3g} A" in text
    assert "at its 1 A limit" in text
    assert f"asked for up to {r.peak_command:.3g} A" in text


def test_saturation_is_time_at_the_limit(small_amp: tuple[Design, Results]) -> None:
    _, results = small_amp
    r = results["liftoff"]
    dt = float(r.time[1] - r.time[0])
    spans = r.saturation_intervals
    assert spans
    total = sum(b - a for a, b in spans)
    # each stretch ends at the first sample off the limit (or the record's last sample)
    assert total == pytest.approx(r.saturated_time, abs=(len(spans) + 1) * dt)
    beyond = np.abs(r.current_command) > r.current_limit
    assert r.saturated_time == pytest.approx(np.count_nonzero(beyond) * dt, rel=1e-12)
    for a, b in spans:
        inside = (r.time >= a) & (r.time < b)
        assert np.all(beyond[inside])
    doc = json.loads(dumps_json(r.to_dict()))
    assert len(doc["saturation_intervals"]) == len(spans)
    assert doc["current_settled"] is False


def test_no_steady_current_while_held_by_the_limit(small_amp: tuple[Design, Results]) -> None:
    d, results = small_amp
    r = results["liftoff"]
    assert r.steady_saturated_fraction > 0.5
    assert not r.current_settled
    (g,) = gates.evaluate(d, results, only={"liftoff-steady-current"})
    assert g.value is None  # no steady current exists: no number (the explanation says why)
    assert not g.passed
    assert "settles at" not in g.explanation
    assert "held by the limit, not settled" in g.explanation
    assert "No steady current exists" in g.explanation
    (s,) = gates.evaluate(d, results, only={"liftoff-settling"})
    assert "at its 1 A limit" in s.explanation  # the cause, beside the failure


def test_unsaturated_fan(fan_design: Design) -> None:
    """The bundled fan: 2.38 A peak with a 3 A amplifier, no saturation, the integrator settles."""
    results = Results(fan_design)
    r = results["liftoff"]
    assert r.saturated_time == 0.0
    assert r.saturation_intervals == ()
    assert r.steady_saturated_fraction == 0.0
    assert r.current_settled
    assert r.peak_command == pytest.approx(r.peak_current, rel=0.2)  # no limit between them
    g = {x.id: x for x in gates.evaluate(fan_design, results, only=LIFTOFF_GATES)}
    assert g["liftoff-peak-current"].passed
    assert "never reached its 3 A limit" in g["liftoff-peak-current"].explanation
    steady = g["liftoff-steady-current"]
    assert steady.value == pytest.approx(abs(r.steady_current), rel=1e-15)
    assert f"settles at {r.steady_current:+.3g} A" in steady.explanation
    # the steady current is the pull the actuator must supply: the budget's, to the settling noise
    assert r.steady_current == pytest.approx(results["budget"].steady_current, rel=0.02)


def test_current_settled_needs_each_condition(fan_design: Design) -> None:
    """Settled gap, off the limit over the last 10 %, no limit cycle: each one is needed."""
    r = Results(fan_design)["liftoff"]
    assert r.current_settled
    assert not dataclasses.replace(r, steady_saturated_fraction=0.25).current_settled
    assert not dataclasses.replace(r, settling_time=math.inf).current_settled
    assert not dataclasses.replace(r, current_ripple=0.06 * r.current_limit).current_settled
    assert dataclasses.replace(r, current_ripple=0.04 * r.current_limit).current_settled
