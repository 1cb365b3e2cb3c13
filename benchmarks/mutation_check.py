"""Mutation check of the test suite: plant one-line bugs, run the tests that should see them.

Each mutant below replaces one exact snippet of one source file by a
plausible wrong version (a factor lost, a sign flipped, a comparison made
strict, a Runge-Kutta stage taken from the wrong point ...) and names the
test files that cover that code. For every mutant the script copies the
repository's ``src``, ``tests``, ``configs``, ``docs`` and ``pyproject.toml``
into one temporary folder (once), writes the mutated file there, runs those
tests with ``pytest -x`` against the copy and restores the file. The
working tree is never written: a planted bug cannot be left behind.

A mutant is *killed* when the tests fail and *survives* when they pass.
Before anything runs, every chosen mutant's snippet must occur exactly once
in its file (:func:`snippet_problems`, which ``tests/test_mutation_check.py``
runs on the working tree): a snippet the code no longer holds would test
nothing, so it is an error of the script (exit 2, nothing run), never a line
of the report. Not part of CI; run it after changing tests or physics::

    python benchmarks/mutation_check.py               # every mutant (about 15 min on one core)
    python benchmarks/mutation_check.py --list        # the list, nothing run
    python benchmarks/mutation_check.py units-hz gate-min-boundary   # some of them

Exit status 0 when every mutant was killed, 1 when any survived, 2 when a snippet does not
match exactly once (or a named test file is missing).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COPIED = ("src", "tests", "configs", "docs", "pyproject.toml", "README.md")


@dataclass(frozen=True)
class Mutant:
    """One planted bug: ``old`` (exactly once in ``path``) becomes ``new``; ``tests`` should fail."""

    id: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    why: str


def _m(id: str, path: str, old: str, new: str, tests: str, why: str) -> Mutant:  # noqa: PLR0917 - a table row
    return Mutant(id, "src/ambdesign/" + path, old, new, tuple(f"tests/{t}.py" for t in tests.split()), why)


SPEC = "test_spec test_units test_spec_fuzz"
GATES = "test_gate_boundaries test_cli_check"
LIFTOFF = "test_integrators test_simulate"
PASSIVE = "test_passive test_bearings"
ROTOR = "test_rotor test_campbell"
BENDING = "test_bending test_bending_gate test_bending_reference"
ACTUATOR = "test_actuator test_budget"
CONTROL = "test_ltr test_robust"
SAMPLED = "test_sampled_closed_form test_sampled_loop"
REMEDY = "test_sampled_remedies"
STATS = "test_study_statistics test_study"

MUTANTS: tuple[Mutant, ...] = (
    # --- the three survivors of the issue-17 audit
    _m("units-hz", "units.py", "value *= 2.0 * math.pi", "value *= math.pi", SPEC,
       "a rotation rate in Hz converted with pi instead of 2 pi"),
    _m("gate-min-boundary", "gates/__init__.py", "passed = v >= limit if", "passed = v > limit if", GATES,
       "a min gate failing on its limit"),
    _m("rk4-stage4-continuous", "timedomain/integrator.py",
       "g4, v4 = (g, 0.0) if held else (g + h * v3, v + h * a3)",
       "g4, v4 = (g, 0.0) if held else (g + h * v2, v + h * a2)", LIFTOFF,
       "the fourth RK4 stage evaluated from the second slope"),
    # --- units and gates
    _m("units-rad-per-s-as-hz", "units.py", "value /= 2.0 * math.pi", "value /= math.pi", SPEC,
       "rad/s read as a frequency with pi instead of 2 pi"),
    _m("gate-max-boundary", "gates/__init__.py", "else v <= limit", "else v < limit", GATES,
       "a max gate failing on its limit"),
    _m("gate-margin-signed-scale", "gates/__init__.py", "scale = abs(limit) if limit != 0 else 1.0",
       "scale = limit if limit != 0 else 1.0", GATES, "the margin divided by a negative limit"),
    _m("constants-mu0", "constants.py", "MU_0: Final = 1.25663706127e-6", "MU_0: Final = 1.2566370614e-6",
       "test_constants test_actuator", "the pre-2019 exact mu_0 (4 pi 1e-7)"),
    _m("spec-mass-sign", "spec/quantity.py", 'MassGt0 = Quantity("mass", gt=0)', 'MassGt0 = Quantity("mass")',
       "test_spec_fuzz", "a spec with a zero or negative rotor mass accepted"),
    # --- lift-off integrator
    _m("rk4-stage4-discrete", "timedomain/integrator.py", "g4, v4 = g + h * v3, v + h * a3",
       "g4, v4 = g + half * v3, v + half * a3", LIFTOFF, "the sampled loop's fourth stage at half a step"),
    _m("rk4-controller-weights", "timedomain/integrator.py",
       "x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)",
       "x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k3)", LIFTOFF,
       "the controller state's RK4 update reuses the third slope"),
    _m("rk4-coil-stage4", "timedomain/integrator.py", "c4 = _coil_rate(amp, ihold, ic + h * c3)",
       "c4 = _coil_rate(amp, ihold, ic + half * c3)", LIFTOFF, "the coil's fourth stage at half a step"),
    _m("settling-band-absolute", "timedomain/integrator.py", "tol = band * abs(target - start)", "tol = band",
       LIFTOFF, "the settling band not scaled by the travel"),
    _m("overshoot-direction", "timedomain/integrator.py",
       "past = np.sign(travel) * (np.asarray(value) - target)", "past = np.asarray(value) - target",
       LIFTOFF, "overshoot of a downward manoeuvre measured upward"),
    _m("coil-model-gain", "axial/plant.py",
       "return StateSpace(np.full((1, 1), -rate), np.full((1, 1), rate), np.ones((1, 1)), np.zeros((1, 1)))",
       "return StateSpace(np.full((1, 1), -rate), np.full((1, 1), 1.0), np.ones((1, 1)), np.zeros((1, 1)))",
       "test_sampled_loop test_simulate test_disturbance", "the coil lag r / (s + r) without its gain r"),
    _m("zoh-loop-sign", "control/sampled_loop.py", "out[:, :n, :n] = Ap - Bp @ (Dk @ Cp)",
       "out[:, :n, :n] = Ap + Bp @ (Dk @ Cp)", "test_sampled_loop test_simulate",
       "the sampled loop closed with positive feed-through"),
    _m("expm-scaling", "control/sampled_loop.py", "X = M / np.exp2(s)[..., None, None]",
       "X = M / np.exp2(s + 1)[..., None, None]", "test_sampled_loop test_simulate",
       "scaling and squaring one squaring short: exp(M / 2)"),
    # --- passive magnets
    _m("rings-mutual-inductance", "magnets/rings.py",
       "return np.asarray(np.sqrt(s2) * ((1.0 - 0.5 * m) * k - e), dtype=float)",
       "return np.asarray(np.sqrt(s2) * ((1.0 - m) * k - e), dtype=float)", PASSIVE,
       "Maxwell's mutual inductance of two loops with (1 - m) for (1 - m/2)"),
    _m("rings-radial-stiffness", "magnets/rings.py", "radial = float((-0.5 * c * d_p).sum())",
       "radial = float((-c * d_p).sum())", PASSIVE, "the radial stiffness twice too large"),
    _m("elliptic-rj-series", "magnets/elliptic.py", "e2 = X * Y - 6.0 * Z * Z", "e2 = X * Y - 5.0 * Z * Z",
       PASSIVE, "a wrong coefficient in Carlson's R_J series"),
    # --- rotor
    _m("bounds-radial-eccentricity", "rotor/bounds.py",
       "return rotor.mass * rotor.rated_speed**2 * (1.0 + rotor.eccentricity / rotor.vibration_limit)",
       "return rotor.mass * rotor.rated_speed**2 * (1.0 - rotor.eccentricity / rotor.vibration_limit)",
       "test_bounds test_validation", "k_r >= m W^2 (1 - e/X): the unbalance bound below resonance"),
    _m("bounds-forward-crossing", "rotor/bounds.py", "fwd = math.sqrt(K / (it - ia)) if it > ia else None",
       "fwd = math.sqrt(K / (it + ia)) if it > ia else None", "test_bounds test_validation",
       "the forward crossing computed with the backward inertia"),
    _m("bounds-mgl", "rotor/bounds.py", "return rotor.mass * GRAVITY * rotor.cg_to_pivot",
       "return rotor.mass * rotor.cg_to_pivot", "test_bounds", "m g L without g"),
    _m("rigid-gyroscopic-sign", "rotor/rigid.py", "g[1, 1] = -1j * self.inertia_polar",
       "g[1, 1] = 1j * self.inertia_polar", ROTOR, "forward and backward whirl swapped"),
    _m("campbell-amplification", "rotor/campbell.py",
       "core = 17.0 * (1.0 - 1.0 / (amplification - 1.5))",
       "core = 17.0 * (1.0 - 1.0 / (amplification - 2.5))",
       "test_campbell", "API 684's separation margin with the wrong offset"),
    _m("unbalance-force-speed", "rotor/unbalance.py",
       "f0, f1 = stack.unbalance[:, None, 0] * w2, stack.unbalance[:, None, 1] * w2",
       "f0, f1 = stack.unbalance[:, None, 0] * (w2 + 1.0), stack.unbalance[:, None, 1] * (w2 + 1.0)",
       "test_runup", "the unbalance force with a spurious static part"),
    # issue 23: clearance planes, the binding plane, the damping of a divergent mode, remedies
    _m("clearance-gap-outer", "rotor/clearance.py", "gap = stator.inner_radius - rotor.outer_radius",
       "gap = stator.outer_radius - rotor.outer_radius", "test_clearance",
       "a concentric pair's air gap measured to the stator's outer face"),
    _m("unbalance-binds-largest-orbit", "rotor/unbalance.py",
       "ratio = np.where(keep[:, :, None] & valid[:, None, :], disp / lim[:, None, :], -np.inf)",
       "ratio = np.where(keep[:, :, None] & valid[:, None, :], disp, -np.inf)", "test_clearance",
       "the steady gate binding at the largest orbit, not the largest orbit / limit"),
    _m("runup-binds-largest-peak", "rotor/runup.py", "p = int(np.argmax(peaks / c.limits))",
       "p = int(np.argmax(peaks))", "test_clearance",
       "the run-up gate binding at the largest peak, not the largest peak / clearance"),
    _m("damping-skips-divergent", "rotor/rigid.py", "omega = np.sqrt(np.abs(lam))",
       "omega = np.sqrt(np.clip(lam, 0.0, None))", "test_clearance",
       "a divergent mode left undamped by the modal damping"),
    _m("ramp-plane-weight", "rotor/ramp.py", "target *= self.wt[i]", "target *= 1.0", "test_remedies",
       "the run-up search ignoring each plane's own limit"),
    _m("remedy-added-stiffness-coupling", "gates/remedies.py", "q = kr * z * z - 2.0 * c * z + kt",
       "q = kr * z * z + 2.0 * c * z + kt", "test_remedies",
       "the added-stiffness threshold with the coupling's sign reversed"),
    _m("runup-phase", "rotor/ramp.py", "mu[:, 2:] = np.moveaxis(lam_r, -1, 1) - 1j * w[:, None, :]",
       "mu[:, 2:] = np.moveaxis(lam_r, -1, 1) - 2j * w[:, None, :]", "test_runup test_integrators",
       "the unbalance phase of a ramp W^2 / alpha instead of W^2 / (2 alpha) (the frame turning at 2 W)"),
    _m("runup-angular-acceleration-force", "rotor/ramp.py",
       "self.drive.imag[:] = -self.acc * self.h",
       "self.drive.imag[:] = self.acc * self.h", "test_runup test_integrators",
       "the tangential (alpha) part of the unbalance force with the wrong sign"),
    # --- axial actuator and budget
    _m("actuator-current-gain", "axial/actuator.py", "gain = 2.0 * c * kN * mmf0 / u**2",
       "gain = c * kN * mmf0 / u**2", ACTUATOR, "k_i of eq. 7 without the factor 2"),
    _m("actuator-negative-stiffness", "axial/actuator.py", "stiffness = 2.0 * bias / u",
       "stiffness = 3.0 * bias / u", ACTUATOR, "k_s = 3 F_b / u instead of 2 F_b / u"),
    _m("actuator-leakage", "axial/actuator.py", "a = eta * active.magnet_thickness / active.magnet_mu_r",
       "a = active.magnet_thickness / active.magnet_mu_r", ACTUATOR, "the leakage factor eta dropped"),
    _m("budget-weight", "axial/budget.py", "weights = [-d.rotor.mass * GRAVITY for d in designs]",
       "weights = [-d.rotor.mass for d in designs]", ACTUATOR, "the weight in kg instead of N"),
    _m("budget-net-force", "axial/budget.py", "net0 = required - lin.bias_force",
       "net0 = required + lin.bias_force", ACTUATOR, "the magnet's bias pull counted upward"),
    _m("plant-instability-sign", "axial/plant.py",
       "A = np.array([[0.0, 1.0], [total_stiffness / mass, 0.0]])",
       "A = np.array([[0.0, 1.0], [-total_stiffness / mass, 0.0]])", "test_plant test_ltr",
       "the unstable axial plant made a stable oscillator"),
    _m("design-plant-without-coil", "axial/plant.py", "nominal = series(coil_lag(rate), ph)",
       "nominal = ph", "test_design_plant", "the physics design plant without the coil that runs (issue 21)"),
    _m("consistency-pole-tolerance", "axial/plant.py", "POLE_TOLERANCE = math.sqrt(STIFFNESS_FACTOR)",
       "POLE_TOLERANCE = STIFFNESS_FACTOR", "test_plant_consistency",
       "the pole's tolerance as wide as the stiffness's, not its square root"),
    _m("liftoff-peak-is-command", "gates/liftoff.py", "Measure(r.peak_current, PAPER_PEAK_CURRENT,",
       "Measure(r.peak_command, PAPER_PEAK_CURRENT,", "test_liftoff_saturation",
       "the controller's command reported as the coil's peak current (issue 21)"),
    _m("steady-current-while-saturated", "timedomain/liftoff.py",
       "return self.settled and self.steady_saturated_fraction == 0.0 and not self.limit_cycling",
       "return self.settled and not self.limit_cycling", "test_liftoff_saturation",
       "a steady current reported while the integrator is held by the limit (issue 21)"),
    # --- control
    _m("ltr-low-frequency-noise", "control/lqg.py", "L_L = 1.0 / dc", "L_L = dc", CONTROL,
       "the LTR noise shaping L_L = G(0) instead of G(0)^-1"),
    _m("ltr-kalman-gain", "control/lqg.py", "H = S @ _t(aug.C) / k.reshape(-1, 1, 1)",
       "H = S @ _t(aug.C) * k.reshape(-1, 1, 1)", CONTROL, "H = S C' mu instead of S C' / mu"),
    # control/margins.py computes the margins the gates use
    _m("margin-phase", "control/margins.py", "pm_all = np.angle(-Lc)", "pm_all = np.angle(Lc)",
       CONTROL + " test_loop_margins", "the phase margin not measured from -180 deg"),
    _m("margin-lower-gain", "control/margins.py",
       'gm_low, f_low = _argreduce(di2[low], kk[low], wp[low], k, how="max", empty=0.0)',
       'gm_low, f_low = _argreduce(di2[low], kk[low], wp[low], k, how="min", empty=0.0)',
       CONTROL + " test_loop_margins", "the lower gain margin from the farthest crossing, not the nearest"),
    _m("margin-delay-units", "control/margins.py", "dm_all = np.mod(pm_all, 2 * np.pi) / (2 * np.pi * wc)",
       "dm_all = np.mod(pm_all, 2 * np.pi) / wc", CONTROL + " test_loop_margins",
       "the delay margin with the crossover in Hz taken as rad/s"),
    _m("margin-sensitivity", "control/margins.py",
       "ps, fs = _peak(loop, gk, lg, S, lambda v: np.abs(1.0 / (1.0 + v)))",
       "ps, fs = _peak(loop, gk, lg, S, lambda v: np.abs(1.0 / (1.0 - v)))", CONTROL + " test_loop_margins",
       "the peak sensitivity refined on positive feedback"),
    _m("tustin-factor", "control/loop.py", "k = 2.0 / dt", "k = 1.0 / dt",
       "test_ltr test_simulate test_export",
       "Tustin's s = (z - 1) / (dt (z + 1)) without the 2"),
    _m("robust-mode-damping", "control/uncertainty.py", "A[2 * i + 1, 2 * i + 1] = -2 * m.damping_ratio * w",
       "A[2 * i + 1, 2 * i + 1] = -m.damping_ratio * w", "test_robust",
       "a structural mode with half its damping"),
    _m("ltr-stack-mixes-plants", "control/ltr.py", "loop=g_resp[i] * k_resp[i],",
       "loop=g_resp[0] * k_resp[i],", "test_ltr_batch",
       "a stacked design's loop built on the first plant of the stack (issue 24)"),
    _m("robust-stack-mixes-errors", "control/robust.py",
       "f, np.stack([e.nominal for e in errors]), dg,",
       "f, np.stack([errors[0].nominal for e in errors]), dg,",
       "test_ltr_batch", "a stacked robust test on the first plant's nominal response (issue 24)"),
    _m("fit-rms", "control/fitting.py", "return float(np.sqrt(np.mean(rel**2))), float(np.median(rel))",
       "return float(np.mean(rel)), float(np.median(rel))", "test_fit",
       "the rms misfit reported as the mean"),
    _m("disturbance-stiffness", "timedomain/disturbance.py",
       "return np.asarray(-current_gain / t_d, dtype=np.complex128)",
       "return np.asarray(current_gain / t_d, dtype=np.complex128)", "test_disturbance",
       "the disturbance stiffness with the wrong sign"),
    _m("disturbance-negative-stiffness", "timedomain/disturbance.py", "k_s = -float(f[2] - f[3]) / (2 * dg)",
       "k_s = -float(f[2] - f[3]) / dg", "test_disturbance", "a central difference over half its span"),
    # --- issue 27: the sampled loop, the margins, the evidence, the study statistics (the last wave)
    _m("digital-prewarp-hz", "control/digital.py",
       "prewarp=[None if inputs[i][3] is None else 2 * math.pi * inputs[i][3] for _, i in by_rate],",
       "prewarp=[None if inputs[i][3] is None else inputs[i][3] for _, i in by_rate],", REMEDY,
       "the remedy search prewarps at the crossover in Hz where rad/s is meant"),
    _m("digital-decay-rate", "control/digital.py",
       "return math.log(self.radius) * self.sample_rate if",
       "return math.log(self.radius) / self.sample_rate if",
       REMEDY, "the slowest pole's real part ln|z| / fs instead of ln|z| fs"),
    _m("digital-rate-bisection-edge", "control/digital.py",
       "            if good:\n                hi[i] = mid\n            else:\n                lo[i] = mid",
       "            if good:\n                lo[i] = mid\n            else:\n                hi[i] = mid",
       REMEDY,
       "the passing-rate bisection keeps the wrong edge"),
    _m("digital-rate-wrong-end", "control/digital.py", "return [hi.get(i) for i in range(k)]",
       "return [lo.get(i) for i in range(k)]", REMEDY,
       "the remedy reports the failing end of the bracket as the passing rate"),
    _m("digital-bandwidth-wrong-end", "control/digital.py",
       "out[i] = float(bands[i][part][-1]) if part.any() else None",
       "out[i] = float(bands[i][part][0]) if part.any() else None", REMEDY,
       "the smallest passing bandwidth reported instead of the largest"),
    _m("digital-remedy-rounding", "control/digital.py",
       "return (math.ceil(x / scale) if up else math.floor(x / scale)) * scale",
       "return round(x / scale) * scale", REMEDY,
       "the remedy rounded to nearest: 4983 Hz printed as 4.98 kHz, which fails"),
    _m("given-prewarp-hz", "control/given.py",
       "prewarp_frequency=None if pw is None else 2 * math.pi * pw)", "prewarp_frequency=pw)", REMEDY,
       "a given controller prewarped at its crossover in Hz where rad/s is meant"),
    _m("delay-first-register", "control/sampled_loop.py", "C2[:, 0, N - 1] = 1.0", "C2[:, 0, m] = 1.0",
       SAMPLED, "the delay line's output from its first register: z^-1 whatever the delay"),
    # (the simulation's delay line, with_delay, is delay_line on a stack of one since h28: one mutant)
    _m("force-zero-gap", "measured/force.py", "bad = (values <= 0) if positive",
       "bad = (values < 0) if positive", "test_measured",
       "a measured force curve with a zero air gap read as data (the fit divides by it)"),
    _m("tustin-stack-prewarp", "control/sampled_loop.py", "kk = w / np.tan(w * dt / 2.0)",
       "kk = w / np.tan(w * dt)", REMEDY, "the batched prewarp map with tan(w T) for tan(w T / 2)"),
    _m("margins-nyquist-never", "control/margins.py", "if loop.dt > 0:  # the Nyquist point: L is real there",
       "if loop.dt < 0:  # the Nyquist point: L is real there", SAMPLED,
       "z = -1 never taken as a phase crossover"),
    _m("margins-nyquist-at-fs", "control/margins.py", "        nyq = 0.5 / dt\n        f = f[f < nyq]",
       "        nyq = 1.0 / dt\n        f = f[f < nyq]", SAMPLED,
       "a discrete loop's grid extended to the sample rate instead of half of it"),
    # (replacing the explicit Nyquist point, extra.append(np.array([nyq])), is equivalent: the
    # decades up to it end on it exactly, np.geomspace pins its endpoints, np.unique drops the copy)
    _m("margins-grid-without-nyquist", "control/margins.py", "g = g[g <= 0.5 / dt]",
       "g = g[g < 0.5 / dt]", SAMPLED, "the discrete grid one point short of the Nyquist frequency"),
    _m("margins-upper-farthest", "control/margins.py",
       'gm_up, f_up = _argreduce(di2[up], kk[up], wp[up], k, how="min", empty=math.inf)',
       'gm_up, f_up = _argreduce(di2[up], kk[up], wp[up], k, how="max", empty=math.inf)', SAMPLED,
       "the upper gain margin from the farthest phase crossover, not the nearest"),
    _m("evidence-band-top-short", "control/evidence.py",
       "hi = float(f[min(beyond[-1] + 1, f.size - 1)]) if beyond.size else fc",
       "hi = float(f[beyond[-1]]) if beyond.size else fc", "test_evidence",
       "the band where the loop matters ends one grid point short"),
    _m("evidence-ppd-count", "control/evidence.py", "ppd = (inside.size - 1) / decades if",
       "ppd = inside.size / decades if", "test_evidence", "points per decade counting points, not intervals"),
    _m("evidence-ten-points", "control/evidence.py", "and self.points_in_band >= 10",
       "and self.points_in_band > 10", "test_evidence", "ten points in the band not enough"),
    _m("evidence-ppd-strict", "control/evidence.py",
       "return self.points_per_decade >= MIN_POINTS_PER_DECADE and",
       "return self.points_per_decade > MIN_POINTS_PER_DECADE and", "test_evidence",
       "exactly 20 points per decade not enough"),
    _m("evidence-coverage-low", "control/evidence.py",
       "return (self.data_low <= self.needed_low * (1 + 1e-9)",
       "return (self.data_low >= self.needed_low * (1 + 1e-9)", "test_evidence",
       "the low end of the data compared the wrong way"),
    _m("evidence-band-from-crossover", "control/evidence.py", "return fc / EVIDENCE_BELOW_CROSSOVER, hi",
       "return fc, hi", "test_evidence", "the band starting at the crossover, not a decade below"),
    _m("dsp-delay-line-newest", "control/dsp.py", "written, self.demand = self.line.pop(0)",
       "written, self.demand = self.line.pop()", "test_dsp",
       "the DSP's delay line writes the newest command (no delay)"),
    _m("dsp-anti-windup-sign", "control/dsp.py", "if out == cmd or (-f.c_i * step) * cmd < 0:",
       "if out == cmd or (-f.c_i * step) * cmd > 0:", "test_dsp",
       "conditional integration while the update drives the command further into saturation"),
    _m("dsp-integrator-output-sign", "control/dsp.py", "u += f.c_i * self.xi", "u -= f.c_i * self.xi",
       "test_dsp", "the integrator mode's output with the wrong sign"),
    _m("stability-schur", "rotor/stability.py", "free_kt = np.where(kr > 0, kt - c * c / kr, np.nan)",
       "free_kt = np.where(kr > 0, kt - c / kr, np.nan)", "test_stability test_rotor_measures",
       "the free tilt stiffness k_t - c / k_r (the coupling not squared)"),
    _m("stability-growth", "rotor/stability.py", "growth = np.sqrt(np.where(stable, 0.0, -lam1))",
       "growth = np.sqrt(np.where(stable, 0.0, -lam1 / 2))", "test_rotor_measures test_stability",
       "the divergence rate sqrt(-lambda / 2) instead of sqrt(-lambda)"),
    _m("gate-free-tilt-gravity-twice", "gates/stiffness.py",
       "value = s.free_tilt_stiffness + b.tilt_stability",
       "value = s.free_tilt_stiffness", "test_rotor_measures",
       "the free rotor's tilt value with m g L taken off twice"),
    _m("modes-tilt-parallel-axis", "rotor/modes.py", "it - m * L**2, it)", "it + m * L**2, it)",
       "test_rotor_measures", "a mode's tilt energy with the parallel-axis term of the wrong sign"),
    _m("modes-tilt-lever", "rotor/modes.py", "trans = m * np.abs(r + L * phi) ** 2",
       "trans = m * np.abs(r - L * phi) ** 2", "test_rotor_measures",
       "the CG's displacement u_r - L phi instead of u_r + L phi"),
    _m("ramp-phi1-series", "rotor/ramp.py",
       "_PHI1 = [1.0 / float(np.prod(np.arange(1, k + 2))) for k in range(7)]",
       "_PHI1 = [1.0 / float(np.prod(np.arange(1, k + 1))) for k in range(7)]", "test_runup_batch",
       "phi_1's Taylor series with 1/k! for 1/(k + 1)!"),
    _m("ramp-eig2-vector", "rotor/ramp.py", "vec[..., 1, :] = np.where(first, x, a21[..., None])",
       "vec[..., 1, :] = np.where(first, y, a21[..., None])", "test_runup_batch",
       "the closed-form eigenvector from the other diagonal entry"),
    _m("runup-search-quasi-static-force", "rotor/runup_search.py",
       "f = stack.unbalance[:, None, :] * (w[..., 0] ** 2)", "f = stack.unbalance[:, None, :] * w[..., 0]",
       "test_runup_batch test_runup", "the quasi-static unbalance force m e W instead of m e W^2"),
    _m("runup-search-coarse-pass", "rotor/runup_search.py", "rest = np.nonzero(~(coarse > limit))[0]",
       "rest = np.nonzero(coarse > limit)[0]", "test_runup_batch test_runup",
       "the coarse pre-check refines the rotors that already failed"),
    _m("sampling-seed-plus-k", "study/sampling.py",
       "return np.random.default_rng([study.seed, k]).random((n, d))",
       "return np.random.default_rng(study.seed + k).random((n, d))", STATS,
       "chunk streams seeded seed + k: seed 7's chunk 1 is seed 8's chunk 0"),
    _m("sampling-lhs-same-strata", "study/sampling.py",
       "qmc.LatinHypercube(d, rng=np.random.default_rng([study.seed, k]))",
       "qmc.LatinHypercube(d, rng=np.random.default_rng(study.seed))", STATS,
       "every LHS chunk with the same strata"),
    _m("sampling-lognormal-scale", "study/sampling.py",
       "scale=mean / math.sqrt(1.0 + (std / mean) ** 2)", "scale=mean", STATS,
       "a lognormal whose median is the stated mean (its mean too high)"),
    _m("sampling-sobol-fast-forward", "study/sampling.py", "engine.fast_forward(start)",
       "engine.fast_forward(start + 1)", STATS, "a Sobol chunk one point off its slice of the sequence"),
    _m("aggregate-gate-yield-denominator", "study/aggregate.py",
       "int((p[have] == 1.0).sum()), int(have.sum()), confidence=",
       "int((p[have] == 1.0).sum()), p.size, confidence=", STATS,
       "a gate's yield divided by every sample, not the samples it applies to"),
    _m("aggregate-not-applicable-fails", "study/aggregate.py",
       "ok = np.all(np.isnan(p) | (p == 1.0), axis=1)", "ok = np.all(p == 1.0, axis=1)", STATS,
       "a gate that does not apply fails the sample"),
    _m("evaluate-invalid-not-applicable", "study/evaluate.py", "passed[i, :] = 0.0  # not evaluated",
       "passed[i, :] = np.nan  # not evaluated", STATS,
       "invalid variants counted as not applicable instead of failing"),
    _m("gate-gain-margin-farther-edge", "gates/control.py",
       "value = min(up, 1.0 / low if low > 0 else math.inf)",
       "value = max(up, 1.0 / low if low > 0 else math.inf)", REMEDY,
       "the gain-margin gate takes the farther edge (2.5 kHz: FAIL 1.10 becomes PASS 2.06)"),
    _m("gate-separation-raw-margin", "gates/rotor.py",
       "worst = min(c.critical_speeds, key=lambda cs: cs.margin - required(cs))",
       "worst = min(c.critical_speeds, key=lambda cs: cs.margin)", "test_rotor_measures test_campbell",
       "the worst critical speed by raw margin, not by margin against its requirement"),
    _m("gate-delay-margin-limit", "gates/control.py", "limit = DELAY_MARGIN_SAMPLES * s.sample_period",
       "limit = DELAY_MARGIN_SAMPLES / s.sample_period", "test_sampled_remedies test_gate_explanations",
       "the delay-margin limit in samples per second"),
    # --- the validation page
    _m("rows-tolerance", "report/rows.py", "agrees = abs(value - paper) <= tolerance * abs(paper)",
       "agrees = abs(value - paper) <= 2 * tolerance * abs(paper)", "test_validation",
       "validation rows compared at twice their tolerance"),
    # --- bending (issue 26)
    _m("beam-rotary-m8", "rotor/beam.py", "m7, m8 = 6 / 5, 1 / 10 - phi / 2",
       "m7, m8 = 6 / 5, 1 / 10 + phi / 2", BENDING,
       "the Timoshenko rotary-inertia coupling term with the wrong shear sign"),
    _m("beam-polar-factor", "rotor/beam.py", "return k, mt + mr, 2 * mr", "return k, mt + mr, mr",
       BENDING,
       "the shaft's polar inertia taken as its diametral one (gyroscopic coupling halved)"),
    _m("beam-shear-phi", "rotor/beam.py", "phi = 12 * e * inertia / (kappa * g * area * l**2)",
       "phi = 12 * e * inertia / (kappa * g * area * l)", BENDING,
       "the shear parameter with l instead of l^2"),
    _m("bending-moment-spring", "rotor/bending.py", "s.tilt_stiffness - s.radial_stiffness * z * z",
       "s.tilt_stiffness", BENDING, "a bearing's tilting stiffness counted twice (k z^2 and k_t)"),
    _m("bending-api617-above", "rotor/bending.py", "required_margin(af, below=False)",
       "required_margin(af, below=True)", BENDING,
       "the API margin below the range asked above it (16 % for 26 %)"),
)


def snippet_problems(mutants: tuple[Mutant, ...] | list[Mutant], root: Path = ROOT) -> list[str]:
    """The script's matching step: one line per mutant that cannot be planted under ``root``.

    A mutant can be planted when its file exists, its snippet occurs exactly once, the
    replacement differs from it, and every test file it names exists.
    """
    out = []
    for m in mutants:
        target = root / m.path
        if not target.is_file():
            out.append(f"{m.id}: {m.path} does not exist")
            continue
        count = target.read_text(encoding="utf-8").count(m.old)
        if count != 1:
            out.append(f"{m.id}: snippet found {count} times in {m.path} (expected exactly once)")
        if m.new == m.old:
            out.append(f"{m.id}: the replacement equals the snippet")
        missing = [t for t in m.tests if not (root / t).is_file()]
        if missing:
            out.append(f"{m.id}: test file{'s' if len(missing) > 1 else ''} {', '.join(missing)} missing")
    ids = [m.id for m in mutants]
    out.extend(f"{i}: id used twice" for i in sorted({i for i in ids if ids.count(i) > 1}))
    return out


def _copy_tree(dest: Path) -> None:
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        elif src.exists():
            shutil.copy2(src, dest / name)


def _run_tests(copy: Path, tests: tuple[str, ...], timeout: float) -> tuple[bool, float, str]:
    """(passed, seconds, last line) of pytest on the copy."""
    env = dict(os.environ, PYTHONPATH=str(copy / "src"), PYTHONDONTWRITEBYTECODE="1")
    env.pop("AMBDESIGN_NO_CACHE", None)
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=copy, env=env, capture_output=True, text=True, timeout=timeout,
                              check=False)
    except subprocess.TimeoutExpired:
        return False, time.perf_counter() - start, "timed out (counted as killed)"
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    failed = [ln.split(" - ")[0] for ln in lines if ln.startswith(("FAILED", "ERROR"))]
    last = lines[-1] if lines else proc.stderr[-200:]
    return proc.returncode == 0, time.perf_counter() - start, (failed[0] if failed else last)


def main(argv: list[str] | None = None) -> int:
    """Run the mutants named on the command line (all by default) and print the verdicts."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("ids", nargs="*", help="mutant ids (default: all)")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per mutant")
    parser.add_argument("--baseline", action="store_true", help="first run every named test file unmutated")
    args = parser.parse_args(argv)
    known = {m.id: m for m in MUTANTS}
    unknown = [i for i in args.ids if i not in known]
    if unknown:
        parser.error(f"unknown mutant ids {unknown}; --list shows them")
    chosen = [known[i] for i in args.ids] if args.ids else list(MUTANTS)
    if args.list:
        for m in chosen:
            print(f"{m.id:34s} {m.path.removeprefix('src/ambdesign/'):28s} {m.why}")
        return 0

    problems = snippet_problems(chosen)
    if problems:
        for line in problems:
            print(f"error: {line}", file=sys.stderr)
        print(f"error: {len(problems)} mutant(s) cannot be planted: update MUTANTS to the code "
              "(nothing was run)", file=sys.stderr)
        return 2
    killed: list[str] = []
    survived: list[str] = []
    with tempfile.TemporaryDirectory(prefix="ambdesign-mutants-") as tmp:
        copy = Path(tmp)
        _copy_tree(copy)
        if args.baseline:
            files = tuple(sorted({t for m in chosen for t in m.tests}))
            ok, secs, last = _run_tests(copy, files, args.timeout)
            print(f"baseline ({len(files)} files): {'green' if ok else 'RED'} in {secs:.0f} s: {last}")
            if not ok:
                return 1
        for m in chosen:
            target = copy / m.path
            original = target.read_text(encoding="utf-8")
            target.write_text(original.replace(m.old, m.new), encoding="utf-8")
            try:
                ok, secs, last = _run_tests(copy, m.tests, args.timeout)
            finally:
                target.write_text(original, encoding="utf-8")
            (survived if ok else killed).append(m.id)
            print(f"{'SURVIVED' if ok else 'killed  '}  {m.id:34s} {secs:5.0f} s  {last}", flush=True)
    total = len(chosen)
    print(f"\n{len(killed)} of {total} killed, {len(survived)} survived")
    if survived:
        print("survivors: " + ", ".join(survived))
    return 0 if not survived else 1


if __name__ == "__main__":
    raise SystemExit(main())
