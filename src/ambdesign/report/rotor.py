"""Report sections of the rotor: stiffness bounds, Campbell diagram, unbalance, run-up, bearings.

Numbers from the ``bounds``, ``campbell``, ``unbalance``, ``runup`` and
``bearings`` analyses; figures from :mod:`ambdesign.plots.rotor` (and the
passive-bearing plots when they exist).
"""

from __future__ import annotations

import math

from ambdesign.display import fmt
from ambdesign.report.document import Block, Body, Figure, Note, Omit, Paragraph, Table
from ambdesign.report.sections import Context, q, rpm, section

UNSTABLE = "Rotor unstable (see static-stability)"


def _stability_blocks(ctx: Context) -> list[Block]:
    """The rotor model in use and its static stability (``static_stability`` analysis)."""
    s = ctx.results["static_stability"]
    k = s.stiffness_matrix
    rows = [
        ("rotor model", s.model),
        ("k_r (radial, total)", q(k[0, 0], "N/m")),
        ("c = sum k_i z_i (coupling about O)", q(k[0, 1], "N/rad")),
        ("k_t - m g L (tilt about O)", q(k[1, 1], "N m/rad")),
        ("smallest eigenvalue of (Kc, Mc)", q(s.smallest_eigenvalue, "1/s²")),
    ]
    if s.model == "free" and math.isfinite(s.free_tilt_stiffness):
        rows.append(
            ("k_t - m g L - c²/k_r (tilt with translation free)", q(s.free_tilt_stiffness, "N m/rad"))
        )
        rows.append(("where the coupling vanishes, z = c / k_r", q(s.coupling_free_point, "mm", scale=1e3)))
    blocks: list[Block] = [
        Paragraph(s.note),
        Table(("quantity", "value"), tuple(rows), caption="Rotor model and static stability"),
    ]
    if not s.stable:
        g = next((g for g in ctx.outcome.gates if g.id == "static-stability"), None)
        blocks.append(
            Note(f"{UNSTABLE}: " + (g.explanation if g is not None else f"cause: {s.cause}."), "warning")
        )
    gt = ctx.gate_table(("static-stability",), caption="Static-stability gate")
    if gt is not None:
        blocks.append(gt)
    return blocks


@section("bounds", title="Static stability and stiffness bounds", analyses=("static_stability", "bounds"))
def _bounds(ctx: Context) -> Body:
    b = ctx.results["bounds"]
    r = ctx.design.rotor
    free = ctx.results["static_stability"].model == "free"
    rows = (
        ("radial, resonance-free", "m Ω_r²", q(b.radial_resonance_free, "N/m"), q(b.radial_stiffness, "N/m")),
        (
            "radial, unbalance amplitude",
            "m Ω_r² (1 + e/X)",
            q(b.radial_unbalance, "N/m"),
            q(b.radial_stiffness, "N/m"),
        ),
        ("tilt, static stability", "m g L", q(b.tilt_stability, "N m/rad"), q(b.tilt_stiffness, "N m/rad")),
        (
            "tilt, crossing-free (forward)",
            "m g L + Ω_r² (I_t - I_a)",
            q(b.tilt_crossing_free_forward, "N m/rad"),
            q(b.tilt_stiffness, "N m/rad"),
        ),
        (
            "tilt, crossing-free (backward)",
            "m g L + Ω_r² (I_t + I_a)",
            q(b.tilt_crossing_free_backward, "N m/rad"),
            q(b.tilt_stiffness, "N m/rad"),
        ),
    )
    key = (
        ("radial critical speed", "√(k_r / m)", rpm(b.radial_resonance)),
        ("tilt crossing, forward whirl", "√(K / (I_t - I_a))", rpm(b.crossing_forward)),
        ("tilt crossing, backward whirl", "√(K / (I_t + I_a))", rpm(b.crossing_backward)),
        (
            "radial unbalance amplitude at rated speed (undamped)",
            "m e Ω² / |k_r - m Ω²|",
            q(b.unbalance_amplitude, "um", scale=1e6),
        ),
    )
    blocks: list[Block] = [
        *_stability_blocks(ctx),
        Paragraph(
            f"The rotor ({fmt(r.mass)} kg, rated {rpm(r.rated_speed)}) needs its radial and tilting "
            "stiffness above these bounds; the design's totals are the sums over the passive "
            "bearings and the active bearing. The bounds are the paper's fixed-point formulas "
            "(eq. 1-5)"
            + (
                "; the free rotor's own crossings are in the Campbell section."
                if free
                else ", and the fixed-point model is the one in use (an assumption)."
            )
        ),
        Table(
            ("bound", "formula", "bound value", "design total"),
            rows,
            caption="Bounds against the design (the paper's fixed-point formulas, eq. 1-5)",
        ),
        Table(
            ("quantity", "formula", "design"),
            key,
            caption="Critical speeds of the design's stiffness by the fixed-point formulas (K = k_t - m g L)",
        ),
    ]
    gt = ctx.gate_table(
        ("radial-resonance-free", "radial-unbalance", "tilt-stability", "tilt-crossing-free"),
        caption="Stiffness gates",
    )
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary="Radial and tilting stiffness against the resonance, unbalance and crossing bounds.",
        assumptions=(
            "Bounds: rigid rotor spinning about the fixed point O (the active bearing's axial stiffness "
            "is taken as infinite, paper sec. 2), radial and tilt motions decoupled, undamped.",
            "Static stability: the full stiffness matrix of the model in use (radial, tilt, coupling, "
            "- m g L, the active bearing), positive definite by Sylvester's criterion.",
            "Unbalance as an eccentricity e at the CG; vibration limit X = half the bearing gap unless set.",
            "Gyroscopic coupling I_a Ω with the polar inertia as given in the spec.",
        ),
        equations=(
            "Yeh (2015) eq. 1-2: m x'' + k_r x = m e Ω² sin Ωt (radial).",
            "Yeh (2015) eq. 3-4: I_t θx'' + I_a Ω θy' + (k_θ - m g L) θx = m e Ω² L sin Ωt (tilt).",
            "Yeh (2015) eq. 5: whirl frequencies ω = (±I_a Ω + √(I_a² Ω² + 4 I_t K)) / (2 I_t).",
        ),
    )


@section("campbell", title="Campbell diagram and critical speeds", analyses=("campbell",))
def _campbell(ctx: Context) -> Body:
    c = ctx.results["campbell"]
    rows = tuple(
        (
            rpm(x.speed),
            f"{x.harmonic:g}x",
            x.branch,
            q(x.frequency, "Hz"),
            q(x.damping_ratio, digits=3),
            "undamped" if math.isinf(x.amplification_factor) else q(x.amplification_factor, digits=3),
            f"{x.required_margin:.0%}",
            f"{x.margin:+.1%}",
            "yes" if x.unbalance_excited else "no",
        )
        for x in c.critical_speeds
    )
    div = [b.name for b in c.branches if b.direction == "divergent"]
    warn: list[Block] = []
    if div:
        warn.append(
            Note(
                f"{UNSTABLE}: the modes {', '.join(div)} have real eigenvalues at rest and diverge; "
                "they have no whirl direction and no critical speed, and the gates that depend on the "
                "rotor fail.",
                "warning",
            )
        )
    blocks: list[Block] = [
        *warn,
        Paragraph(c.note),
        Paragraph(
            f"Whirl frequencies of the {c.assembly} rotor model from {rpm(float(c.speed[0]))} to "
            f"{rpm(float(c.speed[-1]))} with the design's total tilting stiffness "
            f"{q(c.tilt_stiffness, 'N m/rad')}; the rotor is "
            f"{'stable' if c.stable else 'UNSTABLE'} at every speed. A critical speed is a crossing "
            "of a whirl branch with an excitation line; the unbalance drives only the forward ones."
        ),
        ctx.plot(
            "ambdesign.plots.rotor:plot_campbell",
            c,
            name="campbell",
            caption="Campbell diagram: forward whirl solid, backward dashed, the 1x line black, "
            "critical speeds circled, the operating range shaded.",
        ),
        Paragraph(f"{UNSTABLE}: no critical speeds (the rotor diverges at every speed).")
        if div
        else Table(
            (
                "critical speed",
                "order",
                "branch",
                "whirl frequency",
                "damping ratio",
                "AF",
                "required SM",
                "margin",
                "unbalance-excited",
            ),
            rows,
            caption="Critical speeds and API 684 separation margins (negative: inside the operating range)",
            numeric=(True, True, False, True, True, True, True, True, False),
        ),
    ]
    blocks.append(_figure4(ctx))
    gt = ctx.gate_table(("critical-speed-separation",), caption="Critical-speed gate")
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=f"{UNSTABLE.lower()}: divergent modes, no critical speeds."
        if div
        else f"{len(c.critical_speeds)} critical speeds, "
        + ", ".join(f"{x.branch} at {rpm(x.speed)}" for x in c.critical_speeds[:3])
        + ("..." if len(c.critical_speeds) > 3 else "."),
        assumptions=(
            "Rigid rotor, 4 degrees of freedom (x, y, tilt about x and y), isotropic bearings.",
            "Free rigid rotor (coupled cylindrical and conical modes) whenever every bearing plane is "
            "known (stated positions or ring geometry); otherwise, or with rotor.model: fixed-point, the "
            "paper's fixed-point model about O (an assumption).",
            f"Modal damping ratio {ctx.design.rotor.damping_ratio:g} on every whirl mode (spec).",
            "Amplification factor from the modal damping, AF = √(1 - ζ²) / (2ζ).",
        ),
        equations=(
            "Yeh (2015) eq. 3-5 and Figure 4 (whirl frequencies against speed).",
            "API 684 (2005) sec. 2.3: SM = min(16, 17 (1 - 1/(AF - 1.5))) % below, "
            "min(26, 10 + 17 (1 - 1/(AF - 1.5))) % above the operating range.",
        ),
    )


def _figure4(ctx: Context) -> Figure | Note:
    """The paper's Figure 4: tilt whirl for k_t = 1 and 8 N m/rad and the design's own."""
    from ambdesign.rotor.campbell import campbell_of_design

    bearings = ctx.results["bearings"]
    stiffnesses = (1.0, 8.0, bearings.tilt_stiffness)
    over = campbell_of_design(ctx.design, bearings, tilt_stiffnesses=stiffnesses)
    return ctx.plot(
        "ambdesign.plots.rotor:plot_campbell",
        over,
        name="figure4",
        caption="The paper's Figure 4: tilt whirl for k_t = 1 and 8 N m/rad and the design's "
        f"{q(bearings.tilt_stiffness, 'N m/rad')}, with the spec's polar inertia "
        f"{ctx.design.rotor.inertia_polar:.3g} kg m².",
    )


@section("unbalance", title="Unbalance response", analyses=("unbalance",))
def _unbalance(ctx: Context) -> Body:
    u = ctx.results["unbalance"]
    r = ctx.design.rotor
    if not u.stable:
        return _unstable_body(ctx, "unbalance-amplitude", "no steady unbalance response exists")
    rows = [
        ("eccentricity e", q(r.eccentricity, "um", scale=1e6)),
        ("vibration limit X", q(u.limit, "um", scale=1e6)),
        ("largest amplitude at rated speed", q(u.at_rated, "um", scale=1e6)),
        (
            "largest amplitude over the operating range outside transient bands",
            f"{q(u.worst, 'um', scale=1e6)} at {rpm(u.worst_speed)}, plane {u.worst_plane}",
        ),
    ]
    rows += [
        (f"plane {n}", f"z = {q(z, 'mm', scale=1e3)}") for n, z in zip(u.plane_names, u.plane_z, strict=True)
    ]
    rows += [("transient band (left to the run-up gate)", f"{rpm(a)} to {rpm(b)}") for a, b in u.excluded]
    blocks: list[Block] = [
        Paragraph(
            "Steady synchronous response to the mass unbalance, the tilt converted to displacement "
            "at the bearing planes (the paper's Figure 15). Bands around resonances the rotor passes "
            "during run-up are excluded here and checked by the run-up simulation instead."
        ),
        ctx.plot(
            "ambdesign.plots.rotor:plot_unbalance",
            u,
            name="unbalance",
            caption="Steady unbalance amplitude at each bearing plane against speed, with the "
            "vibration limit and the transient resonance bands.",
        ),
        Table(("quantity", "value"), tuple(rows), caption="Unbalance response"),
    ]
    gt = ctx.gate_table(("unbalance-amplitude",), caption="Unbalance gate")
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=f"{q(u.at_rated, 'um', scale=1e6, digits=3)} at rated speed against "
        f"{q(u.limit, 'um', scale=1e6, digits=3)}.",
        assumptions=(
            "Unbalance as a static eccentricity at the CG; the forcing m e Ω² rotates with the rotor.",
            f"Modal damping ratio {r.damping_ratio:g} (the paper gives none; undamped amplitudes are "
            "infinite at resonance).",
            "Steady state at each speed (no transient); the run-up section covers passing resonances.",
        ),
        equations=("Yeh (2015) eq. 1-4 with the unbalance forcing on the right-hand side; Figure 15.",),
    )


@section("runup", title="Run-up through resonance", analyses=("runup",))
def _runup(ctx: Context) -> Body | Omit:
    u = ctx.results["runup"]
    if not u.stable:
        return _unstable_body(ctx, "runup-amplitude", "no run-up peak and no minimum acceleration exist")
    if u.acceleration is None:
        return Omit("the spec gives no run-up acceleration or motor torque.")
    m = u.minimum
    rows = (
        ("spin acceleration", f"{q(u.acceleration, 'rad/s²')} (from {u.acceleration_source})"),
        ("ramp time 0 to rated", q(u.duration, "s")),
        (
            "peak displacement",
            f"{q(u.peak_displacement, 'um', scale=1e6)} at {rpm(u.peak_speed)}, plane {u.peak_plane}",
        ),
        ("peak radial amplitude of O", q(u.peak_radial, "um", scale=1e6)),
        ("peak tilt", q(u.peak_tilt, "mrad", scale=1e3)),
        ("run-up limit", q(u.limit, "um", scale=1e6)),
        ("minimum acceleration keeping the peak within the limit", q(m.acceleration, "rad/s²")),
    )
    blocks: list[Block] = [
        Paragraph(
            "The paper accepts the gyroscopic tilt resonance 'as long as the rotor accelerates fast "
            "enough'. This simulation ramps the spin speed from 0 to rated at the spec's acceleration, "
            "the unbalance phase being the integral of the speed, and reports the peak amplitude and "
            "the smallest acceleration that keeps it within the limit."
        ),
        ctx.plot(
            "ambdesign.plots.rotor:plot_runup",
            u,
            name="runup",
            caption="Displacement envelope at each bearing plane during the run-up, spin speed on the "
            "right axis, limit dashed.",
        ),
        Table(("quantity", "value"), rows, caption="Run-up"),
    ]
    gt = ctx.gate_table(("runup-amplitude",), caption="Run-up gate")
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=f"peak {q(u.peak_displacement, 'um', scale=1e6, digits=3)} against "
        f"{q(u.limit, 'um', scale=1e6, digits=3)}; "
        f"minimum acceleration {q(m.acceleration, 'rad/s²', digits=3)}.",
        assumptions=(
            "Constant spin acceleration (or motor torque / polar inertia), starting at rest.",
            "The same linear rotor model and modal damping as the Campbell diagram; the spin speed is "
            "imposed (no coupling back to the motor).",
            "Minimum acceleration found by bisection on the peak amplitude.",
        ),
        equations=("Yeh (2015) eq. 1-4 integrated in time with Ω(t) = α t and forcing phase ∫Ω dt; sec. 3.",),
    )


def _unstable_body(ctx: Context, gate_id: str, what: str) -> Body:
    """A rotor section of a statically unstable rotor: the fact, no numbers."""
    blocks: list[Block] = [Note(f"{UNSTABLE}: {what} for a divergent rotor.", "warning")]
    gt = ctx.gate_table((gate_id,), caption="Gate")
    if gt is not None:
        blocks.append(gt)
    return Body(
        blocks=tuple(blocks),
        summary=f"{UNSTABLE.lower()}: {what}.",
        assumptions=(ctx.results["static_stability"].note,),
        equations=(
            "Static stability: Kc positive definite (Sylvester's criterion), smallest eigenvalue of "
            "Kc phi = lambda Mc phi (ambdesign.rotor.stability).",
        ),
    )


@section("bearings", title="Passive bearings", analyses=("bearings",))
def _bearings(ctx: Context) -> Body:
    t = ctx.results["bearings"]
    rows = [
        (
            p.name,
            p.source,
            q(p.radial_stiffness, "N/m"),
            q(p.tilt_stiffness, "N m/rad"),
            q(p.axial_instability, "N/m"),
            q(p.axial_force, "N"),
        )
        for p in t.passive
    ]
    rows.append(
        (
            "active (radial/tilt only)",
            "stated",
            q(t.active_radial_stiffness, "N/m"),
            q(t.active_tilt_stiffness, "N m/rad"),
            "-",
            "-",
        )
    )
    rows.append(
        (
            "total",
            "",
            q(t.radial_stiffness, "N/m"),
            q(t.tilt_stiffness, "N m/rad"),
            q(t.axial_instability, "N/m"),
            q(t.axial_force, "N"),
        )
    )
    blocks: list[Block] = [
        Table(
            (
                "bearing",
                "source",
                "radial stiffness",
                "tilting stiffness",
                "axial instability",
                "axial force (+ up)",
            ),
            tuple(rows),
            caption="Bearing properties at the nominal pose (the paper's Table 1 layout)",
            numeric=(False, False, True, True, True, True),
        )
    ]
    diffs = _geometry_against_stated(ctx)
    if diffs:
        blocks.append(
            Table(
                ("bearing", "analyses use", "property", "stated", "from geometry", "difference"),
                tuple(diffs),
                caption="Ring geometry (coaxial rigid-magnet model) against the stated values",
                numeric=(False, False, False, True, True, True),
            )
        )
    gt = ctx.gate_table(("earnshaw-consistency",), caption="Passive-bearing gate")
    if gt is not None:
        blocks.append(gt)
    blocks.extend(_passive_extras(ctx))
    return Body(
        blocks=tuple(blocks),
        summary="Radial, tilting and axial properties per bearing and in total.",
        assumptions=(
            "Bearings act in parallel on the rigid rotor: totals are sums (paper sec. 3).",
            "Stated values are the paper's finite-element Table 1; geometry, when given, is computed "
            "with the coaxial rigid-magnet model (µr = 1, no iron).",
            "Tilting stiffness about the pivot O.",
        ),
        equations=(
            "Yeh (2015) Table 1 (finite elements) and sec. 4.1 (active bearing 1,000 N/m, 0.01 N m/rad).",
            "Earnshaw: k_z = -2 k_r for a coaxial rigid-magnet pair (physics notes sec. 3).",
        ),
    )


def _geometry_against_stated(ctx: Context) -> list[tuple[str, ...]]:
    """Rows of stated against geometry-computed properties, for bearings that give both.

    With ``use: stated`` the analyses take the stated values and the geometry
    is only shown here; with ``use: geometry`` (or ``auto``) the geometry drives
    them. Either way the geometry comes from :func:`ambdesign.magnets.rings.compute_bearing`.
    """
    both = [b for b in ctx.design.passive_bearings if b.has_geometry and b.stated is not None]
    if not both:
        return []
    from ambdesign.magnets.rings import compute_bearing

    rows: list[tuple[str, ...]] = []
    for b in both:
        g = compute_bearing(b)
        st = b.stated
        assert st is not None
        for key, label, unit in (
            ("radial_stiffness", "radial stiffness", "N/m"),
            ("tilt_stiffness", "tilting stiffness", "N m/rad"),
            ("axial_instability", "axial instability", "N/m"),
            ("axial_force", "axial force", "N"),
        ):
            stated, computed = getattr(st, key), getattr(g, key)
            diff = f"{(computed - stated) / abs(stated):+.1%}" if stated else "-"
            rows.append((b.name, str(b.use), label, q(stated, unit), q(computed, unit), diff))
    return rows


def _passive_extras(ctx: Context) -> list[Block]:
    """The radial-stiffness / axial-instability trade-off of the bearings that give ring geometry."""
    bearings = tuple(b for b in ctx.design.passive_bearings if b.has_geometry)
    if not bearings:
        return []
    from ambdesign.magnets.rings import study

    nominal = study([("design", {}, bearings)], parameters=(), studied=())
    return [
        ctx.plot(
            "ambdesign.plots.passive:plot_tradeoff",
            nominal,
            design=ctx.design,
            name="tradeoff",
            caption="Radial stiffness against axial instability computed from the ring geometry, "
            "with Earnshaw's line k_z = 2 k_r (the price of radial stiffness) and the stated "
            "values, where the spec gives them, with their distance from that line.",
        )
    ]
