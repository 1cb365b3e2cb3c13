"""Validation rows for the rotor and the passive bearings (paper sec. 2-3, Table 1).

Registered with :func:`ambdesign.report.rows.provider`; the page is assembled
by :mod:`ambdesign.report.validation`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from ambdesign.report.rows import (
    PAPER_POLAR_INERTIA,
    RPM,
    Row,
    claim,
    equal,
    inequality,
    provider,
    stated_design,
    with_polar_inertia,
    within,
)

if TYPE_CHECKING:
    from ambdesign.model import Design

_GARBLED_IA = (
    "Inconsistent printed parameter: with the printed I_a = 1.4e-4 kg m^2 the bound is this "
    "(eq. 5 by hand: m g L + Ω_r² (I_t ∓ I_a) = 28.1 forward, 77.2 backward, hence the bounds); "
    "the paper's figure follows from I_a = 1.4e-5 kg m^2 (next rows), an exponent lost or "
    "mistyped in print."
)


@provider("bounds", title="Stiffness bounds (sec. 2)", modules=("ambdesign.rotor.bounds",))
def _bounds_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.rotor import bounds

    rotor = design.rotor
    fwd, bwd = bounds.tilt_crossing_free_bounds(rotor)
    fwd5, bwd5 = bounds.tilt_crossing_free_bounds(with_polar_inertia(design, PAPER_POLAR_INERTIA).rotor)
    t = "bounds"
    return [
        equal(
            t,
            "Radial resonance-free bound m Ω_r²",
            "sec. 2",
            paper=35_092.0,
            value=bounds.radial_resonance_free_bound(rotor),
            unit="N/m",
            tolerance=2e-5,
            expect="agrees",
            reason="Exact; printed to 1 N/m.",
            digits=5,
        ),
        equal(
            t,
            "Radial unbalance-amplitude bound m Ω_r² (1 + e/X)",
            "sec. 2",
            paper=47_000.0,
            value=bounds.radial_unbalance_bound(rotor),
            unit="N/m",
            tolerance=0.011,
            expect="agrees",
            reason="The exact bound is 47,023 N/m; the paper rounds it to the thousand "
            "(tolerance half a printed unit, 500 N/m).",
            digits=5,
        ),
        inequality(
            t,
            "Tilt stability: design k_θ above m g L",
            "sec. 2, eq. 3-4",
            limit=bounds.tilt_stability_bound(rotor),
            value=results["bearings"].tilt_stiffness,
            sense="above",
            unit="N m/rad",
            expect="agrees",
            printed="k_θ > m g L (= 0.0432 N m/rad, not printed)",
            reason="The paper states the condition only; m g L = 0.2 x 9.807 x 0.022 = 0.0432 N m/rad.",
        ),
        equal(
            t,
            "Crossing-free tilt bound, backward whirl, printed I_a",
            "sec. 2, eq. 5, Fig. 4",
            paper=55.0,
            printed="55 N m/rad",
            value=bwd,
            unit="N m/rad",
            tolerance=0.01,
            expect="differs",
            bounds=(77.15 / 55 - 1, 77.25 / 55 - 1),
            reason=_GARBLED_IA,
            digits=3,
        ),
        equal(
            t,
            "Crossing-free tilt bound, forward whirl, printed I_a",
            "sec. 2, eq. 5, Fig. 4",
            paper=55.0,
            printed="55 N m/rad",
            value=fwd,
            unit="N m/rad",
            tolerance=0.01,
            expect="differs",
            bounds=(28.05 / 55 - 1, 28.15 / 55 - 1),
            reason=_GARBLED_IA,
            digits=3,
        ),
        equal(
            t,
            "Crossing-free tilt bound (backward binds), I_a = 1.4e-5",
            "sec. 2, eq. 5",
            paper=55.0,
            printed="55 N m/rad",
            value=max(fwd5, bwd5),
            unit="N m/rad",
            tolerance=0.01,
            expect="agrees",
            reason="Reproduces with I_a = 1.4e-5 kg m^2 (forward then needs "
            f"{fwd5:.1f} N m/rad); printed to 2 significant figures.",
            digits=3,
        ),
    ]


@provider(
    "totals",
    title="Bearing totals (sec. 3, 4.1)",
    modules=("ambdesign.magnets.bearings",),
)
def _totals_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.magnets.bearings import totals

    stated = totals(stated_design(design))
    passive_radial = sum(p.radial_stiffness for p in stated.passive)
    passive_tilt = sum(p.tilt_stiffness for p in stated.passive)
    t = "totals"
    return [
        equal(
            t,
            "Total passive radial stiffness (Table 1 sum)",
            "sec. 3",
            paper=46_000.0,
            value=passive_radial,
            unit="N/m",
            tolerance=1e-9,
            expect="agrees",
            reason="Sum of Table 1.",
            digits=5,
        ),
        equal(
            t,
            "Total radial stiffness with the active bearing",
            "sec. 3, 4.1",
            paper=47_000.0,
            value=stated.radial_stiffness,
            unit="N/m",
            tolerance=1e-9,
            expect="agrees",
            reason="Table 1 plus the active bearing's 1,000 N/m; 23 N/m short of the exact "
            "unbalance bound, which the spec relaxes to a warning with the paper's reason.",
            digits=5,
        ),
        equal(
            t,
            "Total passive tilting stiffness (Table 1 sum)",
            "sec. 3",
            paper=18.02,
            value=passive_tilt,
            unit="N m/rad",
            tolerance=1e-9,
            expect="agrees",
            reason="Sum of Table 1 (the active bearing adds 0.01 N m/rad).",
        ),
    ]


@provider(
    "crossings",
    title="Tilt resonance and critical speeds (sec. 2, 3, 5)",
    modules=("ambdesign.rotor.bounds",),
)
def _crossing_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.magnets.bearings import totals
    from ambdesign.rotor import bounds

    stated = totals(stated_design(design))
    k_t = sum(p.tilt_stiffness for p in stated.passive)  # the paper's 18.02
    fwd, bwd = bounds.tilt_crossings(design.rotor, k_t)
    rotor5 = with_polar_inertia(design, PAPER_POLAR_INERTIA).rotor
    fwd5, bwd5 = bounds.tilt_crossings(rotor5, k_t)
    rpm_ = [None if w is None else w * RPM for w in (fwd, bwd, fwd5, bwd5)]
    f, b, f5, b5 = rpm_
    t = "crossings"
    rows = [
        equal(
            t,
            "Tilt resonance of k_θ = 18.02 N m/rad (first crossing, backward), printed I_a",
            "sec. 3",
            paper=2_200.0,
            value=b if b is not None else math.nan,
            unit="rpm",
            tolerance=0.05,
            expect="differs",
            bounds=(1_925 / 2_200 - 1, 1_935 / 2_200 - 1),
            reason="Inconsistent printed parameter: with I_a = 1.4e-4 the crossings are "
            f"{b:,.0f} rpm (backward) and {f:,.0f} rpm (forward); the paper's 2,200 follows "
            "from I_a = 1.4e-5 (next row). Bounds: eq. 5's backward root by hand with the printed "
            "I_a, √(K / (I_t + I_a)) = 1,930 rpm.",
        ),
        equal(
            t,
            "Tilt resonance of k_θ = 18.02 N m/rad (first crossing, backward), I_a = 1.4e-5",
            "sec. 3",
            paper=2_200.0,
            value=b5 if b5 is not None else math.nan,
            unit="rpm",
            tolerance=0.05,
            expect="agrees",
            reason=f"Crossings at {b5:,.0f} (backward) and {f5:,.0f} rpm (forward) bracket the "
            "paper's value; 2,200 is quoted to two significant figures, as read off Fig. 4 "
            "(tolerance 5 %).",
        ),
        within(
            t,
            "Tilt crossings inside the measured vibration peak, printed I_a",
            "sec. 5, Fig. 15",
            low=2_000.0,
            high=3_000.0,
            values=(b, f),
            unit="rpm",
            expect="differs",
            bounds=(1_925.0, 3_205.0),
            printed="peak between 2,000 and 3,000 rpm",
            reason="With the printed I_a the crossings (1,930 and 3,201 rpm, eq. 5 by hand, hence the "
            "bounds) fall outside the measured band: the printed I_a is inconsistent with the "
            "experiment too.",
        ),
        within(
            t,
            "Tilt crossings inside the measured vibration peak, I_a = 1.4e-5",
            "sec. 5, Fig. 15",
            low=2_000.0,
            high=3_000.0,
            values=(b5, f5),
            unit="rpm",
            expect="agrees",
            printed="peak between 2,000 and 3,000 rpm",
            reason="Both crossings lie in the band where the paper measures the largest radial vibration.",
        ),
    ]
    radial = results["bounds"].radial_resonance
    rows.append(
        inequality(
            t,
            "Radial critical speed of k_r = 47,000 N/m above rated speed",
            "sec. 2",
            limit=design.rotor.rated_speed * RPM,
            value=(radial or 0.0) * RPM,
            sense="above",
            unit="rpm",
            expect="agrees",
            reason=f"√(k_r/m) = {(radial or 0.0) * RPM:,.0f} rpm: the resonance is placed above "
            "the rated 4,000 rpm, as the paper designs it (the number itself is not printed).",
        )
    )
    rows.extend(_unbalance_rows(design, results))
    return rows


def _unbalance_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.analyses import ANALYSES

    if "unbalance" not in ANALYSES:
        return []
    from ambdesign.analyses import Results

    fixed = Results(fixed_point_design(design))
    u = fixed["unbalance"]  # the paper's model (Table 1, pivot held)
    rows = [
        inequality(
            "crossings",
            "Steady radial vibration at rated speed within half the bearing gap, at the clearance planes "
            "(fixed-point model)",
            "sec. 2, 5, Fig. 15",
            limit=u.limit * 1e6,
            value=u.at_rated * 1e6,
            sense="below",
            unit="um",
            expect="agrees",
            printed="< 250 um (half the 0.5 mm gap)",
            reason=f"Damped steady response (modal damping {design.rotor.damping_ratio:g}, assumed) with "
            f"47,000 N/m, at the spec's clearance planes (bearing II's radial air gap, the paper's 0.5 mm): "
            f"binding at {u.worst_plane}, well inside. At O alone (the paper's eq. 1 amplitude, no "
            "clearance there: the thrust disk's gap is axial) it is 248 um, 'just enough'.",
        )
    ]
    return rows + _runup_rows(design, fixed, results)


def _runup_rows(design: Design, fixed: Any, results: Any) -> list[Row]:
    """The paper's "as long as the rotor accelerates fast enough" at the clearance planes, both readings."""
    from ambdesign.analyses import Results

    t = "crossings"
    r = fixed["runup"]
    if r.acceleration is None or not r.stable:
        return []
    paper_ia = Results(with_polar_inertia(fixed_point_design(design), PAPER_POLAR_INERTIA))["runup"]
    acc = f"{r.acceleration:,.0f} rad/s^2"
    rows = [
        inequality(
            t,
            f"Run-up through the tilt resonance without contact at the clearance planes (fixed-point "
            f"model, printed I_a, the spec's assumed {acc})",
            "sec. 3",
            limit=r.limit * 1e6,
            value=r.peak_displacement * 1e6,
            sense="below",
            unit="um",
            expect="agrees",
            printed="'as long as the rotor accelerates fast enough, it will not collide'",
            reason=f"Binding at {r.peak_plane} (bearing II's 0.5 mm radial air gap): "
            f"{r.peak_displacement * 1e6:,.0f} um near {r.peak_speed * RPM:,.0f} rpm, within the gap at the "
            "assumed rate (the paper gives none; `ambdesign runup` gives the least one). With the first "
            "rings' clearance planes (configs/fan-unstable.yaml, higher up the rotor) the same reading "
            "peaks at 617 um and needs about 1,400 rad/s^2.",
        ),
        inequality(
            t,
            f"Run-up without contact at the clearance planes, fixed-point model with I_a = 1.4e-5 kg m^2 "
            f"(the paper's own 2,200 rpm), {acc}",
            "sec. 3",
            limit=paper_ia.limit * 1e6,
            value=paper_ia.peak_displacement * 1e6,
            sense="below",
            unit="um",
            expect="agrees",
            printed="'it will not collide with the stator'",
            reason=f"Binding at {paper_ia.peak_plane}: with the I_a the paper's resonance speed implies the "
            "rotor passes its tilt resonance within bearing II's radial air gap at the assumed rate.",
        ),
    ]
    free = results["static_stability"]
    if free.model == "free":
        from ambdesign.gates import evaluate

        u, ru = results["unbalance"], results["runup"]
        # the verdicts check gives: every clearance plane against its own limit (gates/rotor.py)
        judged = evaluate(design, results, only={"unbalance-amplitude", "runup-amplitude"}, explain=False)
        holds = bool(free.stable) and all(g.ran and g.passed for g in judged) and len(judged) == 2
        rows.append(
            claim(
                t,
                "Steady unbalance and run-up within the clearance planes, free rigid body on the rings",
                "sec. 2-3",
                printed="within 0.25 mm steady; no contact in the run-up",
                holds=holds,
                value_text=(
                    f"steady {u.worst * 1e6:,.0f} um at {u.worst_plane}, run-up "
                    f"{ru.peak_displacement * 1e6:,.0f} um at {ru.peak_plane} ({acc})"
                    if free.stable
                    else f"no orbit: statically unstable ({free.smallest_eigenvalue:,.0f} 1/s^2)"
                ),
                expect="agrees",
                reason="Table 1 at the force centres of the spec's rings (bearing II's found by "
                "`ambdesign design configs/fan-rings.design.yaml`), judged by the gates "
                "unbalance-amplitude and runup-amplitude at bearing II's 0.5 mm radial air gap, both ends "
                "of the stacks: "
                + ("the free rotor is statically stable and both stay inside." if holds else "it fails."),
            )
        )
    return rows


_TABLE1 = (
    ("radial_stiffness", "radial stiffness", "N/m"),
    ("tilt_stiffness", "tilting stiffness", "N m/rad"),
    ("axial_instability", "axial instability", "N/m"),
    ("axial_force", "axial force", "N"),
)


_RING_STUDY = "II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4"


_FOOTNOTE = {"3+3": 33_450.0, "3+4": 38_000.0, "4+4": 44_510.0}


def fixed_point_design(design: Design) -> Design:
    """The paper's reading: Table 1 values on the fixed-point rotor model (``rotor.model: fixed-point``)."""
    import dataclasses

    d = stated_design(design)
    return dataclasses.replace(d, rotor=dataclasses.replace(d.rotor, model="fixed-point"))


@provider(
    "rotor-model",
    title="Rotor model: the paper's fixed-point reading and the free rigid body (sec. 2, 3)",
    modules=("ambdesign.rotor.stability",),
)
def _rotor_model_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.analyses import Results
    from ambdesign.constants import GRAVITY

    t = "rotor-model"
    fixed = Results(fixed_point_design(design))["static_stability"]
    free = results["static_stability"]
    mgl = design.rotor.mass * GRAVITY * design.rotor.cg_to_pivot
    rows = [
        inequality(
            t,
            "Tilt statically stable, k_θ > m g L, fixed-point model (pivot O held radially)",
            "sec. 2, eq. 3-4",
            limit=mgl,
            value=fixed.tilt_stiffness + mgl,
            sense="above",
            unit="N m/rad",
            expect="agrees",
            printed="k_θ > m g L: stable",
            reason="The paper's model: translation and tilt decoupled, so the tilt needs only k_θ > m g L.",
        )
    ]
    if free.model != "free":
        return rows
    rows.append(
        inequality(
            t,
            "Tilt statically stable as a free rigid body on the spec's rings, k_θ - c²/k_r > m g L",
            "sec. 2, eq. 3-4 (free body)",
            limit=mgl,
            value=free.free_tilt_stiffness + mgl,
            sense="above",
            unit="N m/rad",
            expect="agrees",
            printed="k_θ > m g L: stable",
            reason=f"Table 1 stiffnesses at the force centres of the spec's rings (coupling c = "
            f"{free.coupling:,.0f} N/rad, vanishing {free.coupling_free_point * 1e3:.1f} mm above O): "
            "c²/k_r stays below k_θ - m g L, so the stiffness matrix is positive definite without O held. "
            "Bearing II's rings were found for it (docs/passive.md); the first rings, whose force centre "
            "was 18.6 mm above O (configs/fan-unstable.yaml), gave -5.8 N m/rad: the paper's fixed-point "
            "reading hides that the free body's stability depends on where the bearings act.",
        )
    )
    return rows


@provider("passive", title="Passive bearings (Table 1, sec. 3)", modules=("ambdesign.magnets.rings",))
def _passive_rows(design: Design, results: Any) -> list[Row]:
    t = "passive"
    rows: list[Row] = []
    for b in stated_design(design).passive_bearings:
        st = b.stated
        assert st is not None
        rows.append(
            equal(
                t,
                f"Bearing {b.name}: axial instability against Earnshaw's 2 k_r",
                "Table 1",
                paper=st.axial_instability,
                value=2.0 * st.radial_stiffness,
                unit="N/m",
                tolerance=0.05,
                expect="agrees" if b.name == "II" else "differs",
                # bearing I: 2 x 8,000 against 26,300, Table 1 arithmetic
                bounds=None if b.name == "II" else (16_000 / 26_300 - 1.001, 16_000 / 26_300 - 0.999),
                printed=f"{st.axial_instability:,.0f} N/m",
                reason="Earnshaw's theorem, exact for rigid magnets without iron, makes a coaxial pair's "
                "axial instability twice its radial stiffness (gate earnshaw-consistency). Bearing II "
                "obeys it within 2 %; bearing I breaks it by 39 %: the finite-element model has iron or "
                "µr > 1, or Table 1 is inconsistent.",
                digits=5,
            )
        )
    with_rings = [b for b in design.passive_bearings if b.has_geometry and b.stated is not None]
    if not with_rings:
        rows.append(_not_computed(t, "Table 1 from ring geometry", "The spec gives no ring geometry."))
        return rows
    from ambdesign.magnets.rings import compute_bearing

    for b in with_rings:
        g = compute_bearing(b)
        st = b.stated
        assert st is not None
        for key, label, unit in _TABLE1:
            forced = b.name == "I" and key == "axial_instability"
            rows.append(
                equal(
                    t,
                    f"Bearing {b.name} {label} from the spec's ring geometry",
                    "Table 1",
                    paper=getattr(st, key),
                    value=getattr(g, key),
                    unit=unit,
                    tolerance=0.05,
                    expect="differs" if forced else "agrees",
                    # I: 2 k_r with k_r within 5 % of 8,000 N/m
                    bounds=(2 * 8_000 * 0.95 / 26_300 - 1, 2 * 8_000 * 1.05 / 26_300 - 1) if forced else None,
                    reason=(
                        "Earnshaw: rigid magnets give exactly 2 k_r, so no geometry reaches Table 1's "
                        "26,300 N/m with 8,000 N/m radial (bounds: 2 k_r with k_r within 5 % of 8,000)."
                        if forced
                        else "Modelling choice: the paper gives no dimensions; bearing II's rings were found "
                        "by `ambdesign design configs/fan-rings.design.yaml` for all four Table 1 values "
                        "within 3 % at the paper's 0.5 mm gap, every error gate passing (docs/passive.md)."
                        if b.name == "II"
                        else "Modelling choice: the paper gives no dimensions; the spec's rings are chosen "
                        "so the coaxial rigid-magnet model (no iron) comes within 5 % of Table 1 "
                        "(docs/passive.md)."
                    ),
                    digits=4,
                )
            )
    rows.extend(_ring_count_rows())
    return rows


def _ring_count_rows() -> list[Row]:
    """The sec. 3 footnote study (3+3, 3+4, 4+4 rings), as ``ambdesign passive --study`` runs it."""
    from ambdesign.magnets.rings import study
    from ambdesign.spec import bundled_spec_path
    from ambdesign.spec.variants import study_variants

    params, variants = study_variants(bundled_spec_path(), [_RING_STUDY], label="fan.yaml (bundled)")
    result = study(variants, parameters=tuple(params), studied=("II",))
    radial = {p.label: next(b.radial_stiffness for b in p.bearings if b.name == "II") for p in result.points}
    t = "passive"
    rows = [
        equal(
            t,
            f"Bearing II radial stiffness with {label} rings (outer + inner)",
            "sec. 3 footnote",
            paper=_FOOTNOTE[label],
            value=radial[label],
            unit="N/m",
            tolerance=0.05,
            expect="agrees" if label == "3+3" else "differs",
            bounds=None if label == "3+3" else (0.05, 0.10),
            reason="Modelling choice: the study varies the ring counts of the spec's geometry (rigid "
            "magnets, no iron, bearing II's rings found for Table 1 at 3+4); the paper's finite-element "
            "geometry is not published. 3+3 comes within 1 % of the paper's; 4+4 comes out 5 to 10 % "
            "stiffer (the bounds).",
            digits=5,
        )
        for label in ("3+3", "4+4")
        if label in radial
    ]
    order = [radial.get(k, math.nan) for k in ("3+3", "3+4", "4+4")]
    rows.append(
        claim(
            t,
            "Ring-count ordering: 3+3 < 3+4 < 4+4 in radial stiffness",
            "sec. 3 footnote",
            printed="33,450 < 38,000 < 44,510 N/m",
            holds=order[0] < order[1] < order[2],
            value_text=" < ".join(f"{x:,.0f}" for x in order) + " N/m",
            expect="agrees",
            reason=f"`ambdesign passive --study '{_RING_STUDY}'` on the bundled fan's chosen rings: the "
            "paper's ordering, which motivates its 3 + 4 compromise.",
        )
    )
    return rows


@provider(
    "bending",
    title="Rigid rotor: bending modes of a chosen shaft and hub (sec. 2)",
    modules=("ambdesign.rotor.bending",),
)
def _bending_rows(design: Design, results: Any) -> list[Row]:
    """The paper's rigid-rotor premise, on the shaft and hub of configs/fan-shaft.yaml (bundled copy)."""
    from importlib.resources import files

    from ambdesign.analyses import Results
    from ambdesign.gates.bending import RIGID_TOLERANCE
    from ambdesign.spec import load_spec

    t = "bending"
    shafted = load_spec(str(files("ambdesign") / "data" / "fan-shaft.yaml"), display="fan-shaft.yaml")
    b = Results(shafted)["bending"]
    first = b.first
    if b.reason is not None or first is None:
        return [_not_computed(t, "First bending critical speed", b.reason or "no bending critical speed")]
    top = b.max_speed * RPM
    asked = (1 + first.required_margin) * top
    chosen = (
        "The paper gives no shaft drawing: configs/fan-shaft.yaml chooses an 8 mm steel shaft 60 mm long "
        "with the magnets and impeller as rigid disks, its mass properties within 0.03 % of sec. 2's."
    )
    return [
        inequality(
            t,
            "First bending critical speed above the maximum operating speed by the API 617 margin",
            "sec. 2 (rigid rotor assumed); API 617",
            limit=asked,
            value=first.speed * RPM,
            sense="above",
            unit="rpm",
            expect="agrees",
            printed=f"rigid rotor (assumed); API 617 asks > {asked:,.0f} rpm",
            reason=f"{chosen} The {b.elements}-element Timoshenko model puts its first bending critical "
            f"{first.margin:+.0%} above {top:,.0f} rpm, undamped ({first.required_margin:.0%} asked).",
            digits=5,
        ),
        inequality(
            t,
            "Rigid model's whirl eigenvalues against the beam model's rigid-body ones (largest difference)",
            "sec. 2, eq. 3-4",
            limit=RIGID_TOLERANCE * 100,
            value=b.rigid_difference * 100,
            sense="below",
            unit="%",
            expect="agrees",
            printed=f"rigid rotor (assumed); < {RIGID_TOLERANCE:.0%} asked",
            reason=f"{chosen} At 0 and {top:,.0f} rpm the shaft's flexibility moves the rigid-body modes by "
            f"{b.rigid_difference:.2%}, against the {RIGID_TOLERANCE:.0%} tolerance of rigid-body-validity.",
            digits=3,
        ),
    ]


def _not_computed(topic: str, quantity: str, reason: str) -> Row:
    return Row(
        topic=topic,
        quantity=quantity,
        source="-",
        paper_text="-",
        value_text="-",
        status="not computed",
        expect="agrees",  # the page claims the row; not computing it is not as expected
        reason=reason,
        kind="claim",
    )
