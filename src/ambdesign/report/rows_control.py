"""Validation rows for the controller, robust stability and the time domain (paper sec. 4.2, 5).

Registered with :func:`ambdesign.report.rows.provider`; the page is assembled
by :mod:`ambdesign.report.validation`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ambdesign.report.rows import Row, claim, equal, inequality, provider

if TYPE_CHECKING:
    from ambdesign.model import Design

PACKAGED_FRF = Path(__file__).resolve().parents[1] / "data" / "fan-frf.csv"
"""The synthetic measured response of the fan shipped with the package (configs/make_fan_frf.py)."""


_EQ12_NUM = (8.23e9, 1.358e13, 5.635e15, 1.602e17)


_EQ12_DEN = (1.0, 9224.0, 4.157e7, 1.147e11, 1.621e14, 0.0)


@provider("controller", title="LQG/LTR controller (eq. 12)", modules=("ambdesign.control.ltr",))
def _controller_rows(design: Design, results: Any) -> list[Row]:
    import numpy as np

    c = results["controller"]
    paper_zeros = np.sort(np.roots(_EQ12_NUM).real)
    paper_poles = np.roots(_EQ12_DEN)
    ours_zeros = np.sort(np.asarray(c.controller_zeros).real)
    ours_poles = np.asarray(c.controller_poles)
    t = "controller"

    def nearest(target: float, zeros: Any) -> float:
        return float(zeros[np.argmin(np.abs(zeros - target))])

    stable_pole = _stable_plant_pole(c)
    unstable = float(np.max(c.unstable_poles)) if len(c.unstable_poles) else math.nan
    has_int_paper = bool(np.any(np.abs(paper_poles) < 1e-9))
    has_int_ours = bool(np.any(np.abs(ours_poles) < 1e-6 * np.max(np.abs(ours_poles))))
    w = 2 * math.pi * c.crossover
    paper_k = abs(np.polyval(_EQ12_NUM, 1j * w) / np.polyval(_EQ12_DEN, 1j * w))
    ours_k = float(np.abs(np.interp(c.crossover, c.frequency, np.abs(c.controller_response))))
    return [
        claim(
            t,
            "Controller structure: integrator, 4 more poles, 3 zeros",
            "eq. 12",
            printed="s (4th order) in the denominator, 3rd-order numerator",
            holds=has_int_paper == has_int_ours and len(ours_poles) == 5 and len(ours_zeros) == 3,
            value_text=f"{len(ours_poles)} poles ({'one' if has_int_ours else 'none'} at s = 0), "
            f"{len(ours_zeros)} zeros",
            expect="agrees",
            reason="Integrator-augmented LQG/LTR on the third-order eq. 10 gives a fifth-order controller.",
        ),
        equal(
            t,
            "Controller zero at the plant's stable pole (LTR cancellation)",
            "eq. 12, eq. 10",
            paper=nearest(-stable_pole, paper_zeros),
            value=nearest(-stable_pole, ours_zeros),
            unit="rad/s",
            tolerance=0.05,
            expect="agrees",
            reason=f"LTR cancels the stable plant pole (-{stable_pole:.0f} rad/s, eq. 10); eq. 12's zero is "
            "a root of its printed 4-digit numerator and the paper's recovery weight is not printed "
            "(tolerance 5 %).",
        ),
        equal(
            t,
            "Controller zero at the mirrored unstable plant pole",
            "eq. 12, eq. 10",
            paper=nearest(-unstable, paper_zeros),
            value=nearest(-unstable, ours_zeros),
            unit="rad/s",
            tolerance=0.05,
            expect="agrees",
            reason=f"Cheap-control LQR places a zero at the mirror image of the unstable pole "
            f"(-{unstable:.0f} rad/s) as the recovery weight grows; the paper's finite q leaves it 3.5 % "
            "away (tolerance 5 %).",
        ),
        equal(
            t,
            "Third controller zero (sets the low-frequency loop shape)",
            "eq. 12",
            paper=float(paper_zeros[np.argmax(paper_zeros)]),
            value=float(ours_zeros[np.argmax(ours_zeros)]),
            unit="rad/s",
            tolerance=0.05,
            expect="differs",
            bounds=(-6.0, -1.0),
            reason="Modelling choice: this zero depends on the fictitious-noise intensity and the recovery "
            "weight; the paper prints neither in SI, and ambdesign's recovery weight is the smallest "
            "meeting its recovery-error limit. It must stay below the crossover and above the paper's "
            "zero: 2 to 7 times the paper's (the bounds).",
        ),
        equal(
            t,
            "Fastest controller pole |s|",
            "eq. 12",
            paper=float(np.max(np.abs(paper_poles))),
            value=float(np.max(np.abs(ours_poles))),
            unit="rad/s",
            tolerance=0.05,
            expect="differs",
            bounds=(3.0, 20.0),
            reason="Modelling choice: the regulator poles move out as the recovery weight q grows; "
            f"ambdesign's automatic q = {c.recovery:.2g} is not the paper's (unprinted) one: 4 to 21 times "
            "the paper's fastest pole (the bounds), beyond the crossover yet below the 10 kHz sampling.",
        ),
        equal(
            t,
            f"Controller gain |K| at the achieved crossover ({c.crossover:.0f} Hz)",
            "eq. 12",
            paper=float(paper_k),
            value=ours_k,
            unit="A/m",
            tolerance=0.05,
            expect="differs",
            bounds=(float(1e4 / paper_k - 1), float(1e6 / paper_k - 1)),
            reason="Unstated units: eq. 12 has a small fraction of the gain that stabilises eq. 10 in SI "
            "(A per m), presumably a sensor or amplifier gain the paper does not state; a structural "
            "reference only. A stabilising gain must exceed 1 / |G(0)| = 1e4 A/m (eq. 10) and a loop "
            "crossing near 200 Hz stays below 100 times that: bounds 1e4 to 1e6 A/m.",
        ),
        _sampled_row(t, results),
    ]


def _sampled_row(topic: str, results: Any) -> Row:
    """The 50 Hz design as the DSP runs it (issue 13): the spec's rate and delay are assumptions."""
    s = results["sampled_loop"]
    if s.stable:
        text = (f"|z| = {s.radius:.4f}; x{s.gain_margin_lower:.3g} to x{s.gain_margin_upper:.3g}, "
                f"{math.degrees(s.phase_margin):.1f} deg, max|S| {s.peak_sensitivity:.3g}")
    else:
        text = f"UNSTABLE, |z| = {s.radius:.4f}"
    return claim(
        topic,
        f"The controller runs stably on the DSP ({s.sample_rate / 1e3:g} kHz, {s.delay} sample of "
        "delay, ZOH plant), with the gates' margins",
        "sec. 5 (experiments; sample rate not printed)",
        printed="implemented and run on the rig",
        holds=bool(s.meets_defaults),
        value_text=text,
        expect="agrees",
        reason="The paper does not print its sample rate; the spec assumes 10 kHz and one sample "
        "of computation delay, and the sampled loop uses eq. 10 alone (its 942 rad/s pole is the "
        "coil's R/L, not added again). Under those assumptions the loop is stable with gain margin "
        ">= 2 and phase margin >= 30 deg, so no assumption had to change (docs/control.md).",
    )


def _stable_plant_pole(c: Any) -> float:
    """Magnitude of the stable real pole of the design plant [rad/s] (eq. 10's s/942 + 1)."""
    import numpy as np

    poles = np.linalg.eigvals(c.plant.A)
    stable = poles[(poles.real < 0) & (np.abs(poles.imag) < 1e-9)]
    return float(np.abs(stable).max()) if stable.size else math.nan


@provider("robust", title="Robust stability (eq. 11, Fig. 9)", modules=("ambdesign.control.robust",))
def _robust_rows(design: Design, results: Any) -> list[Row]:
    t = "robust"
    data_note = ""
    if design.measured.frf is None and design.plant.structural_modes == () and PACKAGED_FRF.exists():
        from ambdesign.analyses import Results

        # as `--frf`: the spec names no response, the packaged synthetic one stands in
        design = dataclasses.replace(
            design, measured=dataclasses.replace(design.measured, frf=str(PACKAGED_FRF))
        )
        results = Results(design)
        data_note = " (run with --frf on the packaged fan-frf.csv: the spec names no response)"
    sweep = results["bandwidth_sweep"].sweep
    if sweep is None:
        return [
            Row(
                topic=t,
                quantity="Small-gain bandwidth story (50 Hz passes, 60 Hz fails)",
                source="sec. 4.2, Fig. 9",
                paper_text="50 Hz adopted, 60 Hz touches at 200 Hz",
                value_text="-",
                status="not computed",
                expect="agrees",  # the page claims the bandwidth story; not computing it is not as expected
                reason="The spec names no measured frequency response and no structural modes.",
                kind="claim",
            )
        ]
    import numpy as np

    bw = np.asarray(sweep.bandwidths)

    def at(f: float) -> int:
        return int(np.argmin(np.abs(bw - f)))

    i50, i60 = at(50.0), at(60.0)
    return [
        claim(
            t,
            "Designated 50 Hz passes the small-gain test",
            "sec. 4.2, Fig. 9",
            printed="50 Hz adopted",
            holds=bool(sweep.passed[i50]),
            value_text=f"ratio {sweep.ratio[i50]:.3g} at {bw[i50]:g} Hz",
            expect="agrees",
            reason="On the synthetic measured response configs/fan-frf.csv (eq. 10 plus structural modes, "
            "its 200 Hz mode tuned to tell the paper's story: a consistency check of the tool, not "
            f"independent evidence){data_note}.",
        ),
        claim(
            t,
            "Designated 60 Hz fails the small-gain test",
            "sec. 4.2, Fig. 9",
            printed="the two curves intersect at 60 Hz",
            holds=not bool(sweep.passed[i60]),
            value_text=f"ratio {sweep.ratio[i60]:.3g} at {bw[i60]:g} Hz",
            expect="agrees",
            reason="Same data; the ratio falls through 1 between the two bandwidths.",
        ),
        equal(
            t,
            "Frequency where the 60 Hz design touches the error",
            "sec. 4.2, Fig. 9",
            paper=200.0,
            value=float(sweep.worst_frequency[i60]),
            unit="Hz",
            tolerance=0.1,
            expect="agrees",
            printed="the first structural mode, about 200 Hz",
            reason="The synthetic response carries its first structural mode near 200 Hz ('about').",
        ),
    ]


@provider("liftoff", title="Lift-off (sec. 5, Fig. 11-12)", modules=("ambdesign.timedomain.liftoff",))
def _liftoff_rows(design: Design, results: Any) -> list[Row]:
    lo = results["liftoff"]
    t = "liftoff"
    if lo is None:
        return []
    steady = results["budget"].steady_current  # the static force balance, an independent method
    return [
        inequality(
            t,
            "Lift-off settling time",
            "sec. 5, Fig. 11",
            limit=0.3,
            value=lo.settling_time,
            sense="below",
            unit="s",
            expect="agrees",
            printed="within 0.3 s",
            reason="The paper's Fig. 11 shows the lift-off settled within 0.3 s; the reference "
            "trajectory's time constant and the settling band are assumed in the spec (the paper gives "
            "neither).",
        ),
        inequality(
            t,
            "Lift-off peak coil current",
            "sec. 5, Fig. 12",
            limit=2.5,
            value=lo.peak_current,
            sense="below",
            unit="A",
            expect="agrees",
            printed="< 2.5 A",
            reason="Modelling choice: depends on the assumed time constant, touchdown gap and amplifier "
            "limit, and on the controller's gain in SI (eq. 12's units are not stated).",
        ),
        inequality(
            t,
            "Steady current after lift-off",
            "sec. 5, Fig. 12",
            limit=0.1,
            value=abs(lo.steady_current),
            sense="below",
            unit="A",
            expect="differs",
            bounds=(0.98 * abs(steady), 1.02 * abs(steady)),
            printed="< 0.1 A",
            reason="Set by the static axial budget (Table 1 forces), see the budget rows: once settled, the "
            f"current is the static force balance's {abs(steady):.3f} A (bounds ± 2 %).",
        ),
    ]


@provider(
    "disturbance",
    title="Disturbance rejection (sec. 5, Fig. 13)",
    modules=("ambdesign.timedomain.disturbance",),
)
def _disturbance_rows(design: Design, results: Any) -> list[Row]:
    d = results["disturbance"]
    t = "disturbance"
    return [
        claim(
            t,
            "Static axial stiffness above 1e7 N/m",
            "sec. 5, Fig. 13",
            printed="> 1e7 N/m",
            holds=d.static_unbounded or d.static_stiffness > 1e7,
            value_text=("unbounded at DC (integrator); " if d.static_unbounded else "")
            + f"{d.static_stiffness:.3g} N/m at {d.static_frequency:g} Hz"
            + (
                f", > 1e7 below {d.paper_stiffness_frequency:.3g} Hz"
                if d.paper_stiffness_frequency is not None
                else ""
            ),
            expect="agrees",
            reason="The integrator makes the static (DC) stiffness unbounded; the paper's measured value "
            "is a low-frequency reading of Figure 13.",
        ),
        claim(
            t,
            "Disturbance rejection nearly independent of speed (0, 2,000, 4,000 rpm)",
            "sec. 5, Fig. 13",
            printed="'fairly consistent' at the three speeds",
            holds=not d.speed_dependent,
            value_text="identical at every speed" if not d.speed_dependent else "speed-dependent",
            expect="agrees",
            reason="Modelling choice: the axial loop has no gyroscopic coupling, so the model predicts "
            "exactly the same curve; the measured small differences are outside the model.",
        ),
    ]
