"""Validation rows for the actuator, the axial budget and the plant (paper sec. 4.1, eq. 6-10).

Registered with :func:`ambdesign.report.rows.provider`; the page is assembled
by :mod:`ambdesign.report.validation`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

from ambdesign.report.rows import Row, claim, equal, inequality, provider

if TYPE_CHECKING:
    from ambdesign.model import Design

_F_B_PRINTED = 21.385


@provider(
    "actuator",
    title="Active bearing force law (eq. 6-7, 9)",
    modules=("ambdesign.axial.actuator:linearise",),
)
def _actuator_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.axial.actuator import linearise

    ab = design.active_bearing
    eta1 = dataclasses.replace(ab, leakage_factor=1.0, current_factor=1.0)
    lin = results["actuator"]
    lin1 = linearise(eta1)
    far = linearise(eta1, gap=design.rotor.bearing_gap)
    k_p = results["bearings"].axial_instability
    t = "actuator"
    return [
        equal(
            t,
            "Magnet bias force F_b at z0 = 0.2 mm, η = 1",
            "sec. 4.1",
            paper=_F_B_PRINTED,
            value=lin1.bias_force,
            unit="N",
            tolerance=5e-5,
            expect="agrees",
            reason="The printed 21.385 N follows from eq. 7 without the leakage correction.",
            digits=5,
        ),
        equal(
            t,
            f"Magnet bias force F_b at z0 = 0.2 mm, η = {ab.leakage_factor:g}",
            "sec. 4.1",
            paper=_F_B_PRINTED,
            value=lin.bias_force,
            unit="N",
            tolerance=5e-5,
            expect="differs",
            bounds=(-0.0112, -0.0105),
            reason="Inconsistent printed parameter: the paper applies η = 0.946 to eq. 7 but prints F_b "
            "for η = 1; ambdesign uses η = 0.946 throughout (a modelling choice, the paper's stated one). "
            "F_b ∝ (η a / (z0 + η a))² with a = l / µ_r puts it 1.09 % below (the bounds).",
            digits=5,
        ),
        equal(
            t,
            "Current gain k_i at z0 = 0.2 mm (eq. 9 numerator)",
            "eq. 9",
            paper=11.9,
            value=lin.current_gain,
            unit="N/A",
            tolerance=0.0042,
            expect="differs",
            bounds=(0.355, 0.375),
            reason="Inconsistent printed parameter: eq. 7 with the printed Table 2 values gives "
            f"{lin.current_gain:.3g} N/A (η = {ab.leakage_factor:g}) or {lin1.current_gain:.3g} (η = 1) "
            "at 0.2 mm; the leakage factor does not account for 30 %. Eq. 9 follows from a 0.5 mm gap "
            "(next rows): k_i ∝ η a / (z + η a)² from 0.5 mm, η = 1 to 0.2 mm, η = 0.946 predicts "
            "+36.5 % (bounds +35.5 to +37.5 %).",
            digits=3,
        ),
        equal(
            t,
            "Axial instability k_s + k_p at z0 = 0.2 mm (eq. 9 denominator)",
            "eq. 9",
            paper=114_000.0,
            value=lin.negative_stiffness + k_p,
            unit="N/m",
            tolerance=0.0044,
            expect="differs",
            bounds=(0.065, 0.075),
            reason=f"k_s = {lin.negative_stiffness:,.0f} N/m at 0.2 mm plus Table 1's k_p = {k_p:,.0f} N/m; "
            "no choice of k_p or η brings both eq. 9 coefficients back at the nominal gap. "
            "k_s ∝ (η a)² / (z + η a)³ from the 0.5 mm reading predicts +7.0 % (bounds +6.5 to +7.5 %).",
            digits=4,
        ),
        equal(
            t,
            "Current gain k_i at a 0.5 mm gap, η = 1",
            "eq. 9",
            paper=11.9,
            value=far.current_gain,
            unit="N/A",
            tolerance=0.0042,
            expect="agrees",
            reason="Eq. 7 evaluated at 0.5 mm (the printed bearing gap, and the touchdown gap) with η = 1 "
            "reproduces eq. 9's gain: the paper's eq. 9 was most likely linearised there, not at z0 "
            "(printed to 3 significant figures).",
            digits=3,
        ),
        equal(
            t,
            "Axial instability k_s + k_p at a 0.5 mm gap, η = 1",
            "eq. 9",
            paper=114_000.0,
            value=far.negative_stiffness + k_p,
            unit="N/m",
            tolerance=0.0044,
            expect="agrees",
            reason="The same reading reproduces eq. 9's stiffness: two printed numbers from one round gap.",
            digits=4,
        ),
        *_fit_rows(design, results),
    ]


def _fit_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.analyses import ANALYSES

    if "actuator_fit" not in ANALYSES:
        return []
    fit = results["actuator_fit"].fit
    if fit is None:
        return []
    t = "actuator"
    return [
        equal(
            t,
            "Leakage factor η fitted to the force data",
            "sec. 4, Fig. 7",
            paper=0.946,
            value=fit.leakage_factor,
            unit="",
            tolerance=0.005,
            expect="agrees",
            reason="On the spec's force data, which are synthetic (eq. 6 with η = 0.946 and 1 % noise, "
            "the paper's FEM points are not published): a check of the fit, not independent evidence.",
        ),
        inequality(
            t,
            "Largest relative error of the fitted force law",
            "sec. 4, Fig. 7",
            limit=3.0,
            value=fit.max_error * 100.0,
            sense="below",
            unit="%",
            expect="agrees",
            printed="< 3 %",
            reason="Same synthetic data; the 1 % noise sets the residual.",
        ),
    ]


@provider("budget", title="Axial budget (sec. 4.1, 5)", modules=("ambdesign.axial.budget",))
def _budget_rows(design: Design, results: Any) -> list[Row]:
    b = results["budget"]
    lo, hi = b.target_gap_range
    lin = b.linearisation
    up = results["bearings"].axial_force  # net passive force, positive up
    cancelled = (lin.bias_force + design.rotor.mass * _g()) / up if up > 0 else math.nan
    t = "budget"
    return [
        claim(
            t,
            "Bias force and weight cancel most of the passive upward force",
            "sec. 4.1",
            printed="'cancel most of the upward force'",
            holds=cancelled > 0.5,
            value_text=f"{cancelled:.0%} of the {up:,.2f} N net upward passive force",
            expect="agrees",
            reason="F_b plus the weight against the passive bearings' upward force at z0 (Table 1 forces).",
        ),
        inequality(
            t,
            "Steady coil current holding the rotor at z0",
            "sec. 5, Fig. 12",
            limit=0.1,
            value=abs(b.steady_current),
            sense="below",
            unit="A",
            expect="differs",
            bounds=(0.29, 0.31),
            printed="< 0.1 A (measured)",
            reason=f"Modelling choice: with Table 1's forces the actuator must pull {b.required_pull:.2f} N, "
            f"{b.net_force_zero_current:.2f} N more than its magnet bias, which needs "
            f"{abs(b.steady_current):.3f} A at 0.2 mm. A few newtons of error in Table 1's finite-element "
            "forces (or the set-point the paper actually used) account for it; the paper says the "
            "current can be reduced by moving the gap (next row). Bounds: eq. 6 solved for the current "
            "at Table 1's 49.44 - 21.2 N less the 1.96 N weight, 0.298 A.",
        ),
        claim(
            t,
            "A slightly different nominal gap brings the steady current below 0.1 A",
            "sec. 5",
            printed="'can be further reduced by slightly modifying the nominal air gap'",
            holds=math.isfinite(lo) and math.isfinite(hi),
            value_text=f"steady current <= {b.target_current:g} A for z0 from {lo * 1e3:.3f} to "
            f"{hi * 1e3:.3f} mm ({b.target_gap_shift * 1e6:+.1f} um)",
            expect="agrees",
            reason="The budget solved on the nonlinear force law, the passive forces moving with the gap.",
        ),
    ]


def _g() -> float:
    from scipy import constants

    return float(constants.g)


@provider("plant", title="Axial plant (eq. 8-10)", modules=("ambdesign.axial.plant",))
def _plant_rows(design: Design, results: Any) -> list[Row]:
    p = results["plant"]
    t = "plant"
    rows = [
        equal(
            t,
            "Static gain |G(0)| of the physics plant at z0",
            "eq. 9",
            paper=11.9 / 114_000.0,
            value=abs(p.physics_dcgain),
            unit="m/A",
            tolerance=0.006,
            expect="differs",
            bounds=(0.26, 0.29),
            printed="11.9 / 114,000 = 1.044e-4 m/A",
            reason="Follows from the k_i and k_s + k_p rows: eq. 9 was linearised at 0.5 mm, ambdesign "
            "linearises at the nominal 0.2 mm; 1.365 / 1.070 - 1 = +27.6 % (bounds +26 to +29 %).",
        ),
        equal(
            t,
            "Unstable pole of the physics plant at z0",
            "eq. 9",
            paper=math.sqrt(114_000.0 / 0.2),
            value=p.physics_unstable_pole,
            unit="rad/s",
            tolerance=0.003,
            expect="differs",
            bounds=(0.030, 0.039),
            printed="√(114,000 / 0.2) = 755 rad/s",
            reason="As above (k_s at 0.2 mm is larger than at 0.5 mm): √1.070 - 1 = +3.5 % "
            "(bounds +3.0 to +3.9 %).",
        ),
    ]
    if p.identified_dcgain is not None:
        rows += [
            equal(
                t,
                "Static gain |G(0)| of the identified model",
                "eq. 10",
                paper=10.0 / 100_000.0,
                value=abs(p.identified_dcgain),
                unit="m/A",
                tolerance=1e-6,
                expect="agrees",
                printed="10 / 100,000 = 1e-4 m/A (sign lost in extraction)",
                reason="The spec's eq. 10 as factors; the printed sign is lost, the plant module flips it "
                "to the physics convention (G(0) = +k_i / (k_s + k_p) > 0: z up, current adds pull) "
                "and says so.",
            ),
            equal(
                t,
                "Unstable pole of the identified model",
                "eq. 10",
                paper=math.sqrt(100_000.0 / 0.21),
                value=p.identified_unstable_pole,
                unit="rad/s",
                tolerance=1e-6,
                expect="agrees",
                printed="√(100,000 / 0.21) = 690 rad/s",
                reason="Reproduces eq. 10's factors.",
            ),
            claim(
                t,
                "The identified model differs only slightly from the physics model",
                "sec. 4.1",
                printed="'only differs slightly from the theoretical model'",
                holds=abs(p.gain_ratio - 1.0) < 0.1 and abs(p.pole_ratio - 1.0) < 0.1,
                value_text=f"gain ratio {p.gain_ratio:.3f}, pole ratio {p.pole_ratio:.3f} (physics at z0)",
                expect="differs",
                value=p.gain_ratio,
                bounds=(0.72, 0.78),
                reason="True against the paper's own eq. 9 (gain 0.96, pole 0.91), not against eq. 8 at "
                "the nominal gap with the printed parameters (25 % in gain: identified 1e-4 m/A over "
                "the physics 1.33e-4, bounds on the gain ratio 0.72 to 0.78): see the eq. 9 rows.",
            ),
        ]
    return rows
