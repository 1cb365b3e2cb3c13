"""Report section of the shaft's bending modes and the rigid-rotor validity check.

Numbers from the ``bending`` analysis (:mod:`ambdesign.rotor.bending`); figures
from :mod:`ambdesign.plots.bending`. Without ``rotor.shaft`` the section is
left out with the reason.
"""

from __future__ import annotations

import math

from ambdesign.report.document import Block, Body, Omit, Paragraph, Table
from ambdesign.report.sections import Context, q, rpm, section


@section("bending", title="Bending modes and rigid-rotor validity", analyses=("bending",))
def _bending(ctx: Context) -> Body | Omit:
    b = ctx.results["bending"]
    if b.reason is not None:
        return Omit(b.reason)
    assert b.geometry is not None
    assert b.stated is not None
    g, s = b.geometry, b.stated
    mass_rows = (
        ("mass", q(g.mass, "kg"), q(s.mass, "kg")),
        ("CG height L", q(g.cg_to_pivot, "mm", scale=1e3), q(s.cg_to_pivot, "mm", scale=1e3)),
        ("transverse inertia about O", q(g.inertia_transverse, "kg m²"), q(s.inertia_transverse, "kg m²")),
        ("polar inertia", q(g.inertia_polar, "kg m²"), q(s.inertia_polar, "kg m²")),
    )
    crit_rows = tuple(
        (
            c.name,
            rpm(c.speed),
            fmt_share(c.rigid_fraction),
            "undamped" if not math.isfinite(c.amplification_factor) else f"{c.amplification_factor:.3g}",
            f"{c.required_margin:.0%}",
            f"{c.margin:+.1%}",
        )
        for c in b.criticals
    )
    freq_rows = tuple(
        (f"bending {i + 1}", rpm(ff), rpm(fs))
        for i, (ff, fs) in enumerate(zip(b.free_free, b.shape_frequencies, strict=True))
    )
    blocks: list[Block] = [
        Paragraph(
            f"The shaft and its {len(b.disk_z)} disk(s) as {b.elements} Timoshenko beam elements (shear "
            "deformation, rotary inertia, gyroscopic coupling), on the rigid model's bearings: each "
            "bearing's radial stiffness at its plane, the rest of its tilting stiffness as a moment "
            f"spring there. {b.note}"
        ),
        Table(
            ("quantity", "shaft and disks", "stated (rigid analyses)"),
            mass_rows,
            caption="Mass properties of the geometry against the stated ones",
        ),
        Table(
            ("mode", "free-free at rest", "on the bearings at rest"),
            freq_rows,
            caption="Bending natural frequencies",
        ),
        ctx.plot(
            "ambdesign.plots.bending:plot_bending_modes",
            b,
            name="modes",
            caption="Shapes of the first bending modes at rest on the bearings (bearing planes dotted, "
            "disks as squares).",
        ),
        ctx.plot(
            "ambdesign.plots.bending:plot_campbell_bending",
            b,
            name="campbell",
            caption="Campbell diagram of the beam model: rigid-body whirl grey, bending modes in colour, "
            "forward solid, backward dashed; the first bending critical speed circled.",
        ),
        Table(
            ("critical speed", "speed", "rigid share", "AF", "required SM", "margin"),
            crit_rows,
            caption="Forward synchronous critical speeds of the beam model and the API 617 margin above "
            f"the maximum operating speed {rpm(b.max_speed)}",
        ),
        Paragraph(
            f"The rigid model's undamped whirl eigenvalues at 0 and {rpm(b.max_speed)} differ from the "
            f"beam model's rigid-body ones by up to {b.rigid_difference:.2%}."
        ),
    ]
    gt = ctx.gate_table(("rigid-body-validity", "shaft-mass-properties"), caption="Rigid-rotor gates")
    if gt is not None:
        blocks.append(gt)
    first = b.first
    return Body(
        blocks=tuple(blocks),
        summary=(
            f"first bending critical {rpm(first.speed)}, {first.margin:+.0%} from the maximum "
            "operating speed."
            if first is not None
            else "no forward synchronous bending critical speed."
        ),
        assumptions=(
            "Isotropic bearings; no material damping of the shaft (a bending mode's amplification "
            "factor comes from the bearings' radial damping alone).",
            "Disks rigid, at a node; the active bearing's controlled axial stiffness does not act on "
            "bending.",
        ),
        equations=(
            "Nelson (1980); Friswell et al. (2010) ch. 5: Timoshenko element matrices.",
            "API 617 (2014): SM = min(26, 10 + 17 (1 - 1/(AF - 1.5))) % above the maximum continuous speed.",
        ),
    )


def fmt_share(x: float) -> str:
    """A kinetic-energy share as a percentage."""
    return f"{x:.0%}"
