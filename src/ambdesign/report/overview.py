"""Report sections: the verdict with its gates, and the spec with units.

Registered in :data:`ambdesign.report.sections.SECTION_MODULES`; each section is one
function (see :mod:`ambdesign.report.document`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ambdesign.display import fmt
from ambdesign.report.document import Block, Body, Note, Paragraph, Table
from ambdesign.report.sections import Context, dataclass_rows, field_value, gates_table, section


def _rings_table(title: str, rings: Sequence[Any]) -> Table:
    cols = ("ring", "inner radius", "outer radius", "height", "z (mid-plane)", "polarisation", "µr")
    rows = tuple(
        (
            str(i + 1),
            field_value("inner_radius", r.inner_radius),
            field_value("outer_radius", r.outer_radius),
            field_value("height", r.height),
            field_value("z", r.z),
            field_value("polarization", r.polarization),
            field_value("mu_r", r.mu_r),
        )
        for i, r in enumerate(rings)
    )
    return Table(columns=cols, rows=rows, caption=title)


@section("verdict", title="Verdict and gates")
def _verdict(ctx: Context) -> Body:
    o = ctx.outcome
    n_err = sum(1 for g in o.gates if g.blocking)
    warned = [g for g in o.gates if g.ran and not g.passed and g.severity == "warning"]
    skipped = [g for g in o.gates if not g.ran]
    verdict = "PASS" if o.passed else f"FAIL ({n_err} error gate{'s' if n_err != 1 else ''})"
    blocks: list[Block] = [
        Paragraph(
            f"Verdict: {verdict}. {len(o.gates) - len(skipped)} gates evaluated, "
            f"{sum(g.passed for g in o.gates)} pass, {len(warned)} fail at warning severity"
            + (f", {len(skipped)} not run (each with its reason)" if skipped else "")
            + ". "
            "A design passes when no gate of error severity fails; a failing warning gate "
            "is reported without failing the design, and a gate the spec relaxed shows the "
            "designer's reason beside it."
        ),
        gates_table(o.gates, caption="Every gate (the same list as ambdesign check)"),
    ]
    for g in warned:
        if g.reason:
            text = f"{g.id} fails but is relaxed to a warning in the spec: {g.reason}"
        else:
            text = f"{g.id} fails at its default warning severity: {g.explanation}"
        blocks.append(Note(text, "warning"))
    return Body(
        blocks=tuple(blocks),
        summary=f"{verdict}: {len(o.gates)} gates.",
        assumptions=(
            "Margins are relative: (value - limit) / |limit| for lower limits, "
            "(limit - value) / |limit| for upper limits; positive when passing.",
        ),
        equations=("Gate definitions: ambdesign.gates (one function per gate, its equation cited there).",),
    )


@section("spec", title="The design spec")
def _spec(ctx: Context) -> Body:
    d = ctx.design
    blocks: list[Block] = [
        Paragraph(
            f"Spec: {ctx.outcome.spec}. Every value below is the spec's, converted to SI "
            "on loading and shown here in the unit an engineer reads."
        ),
        Table(("rotor", "value"), dataclass_rows(d.rotor), caption="Rotor"),
    ]
    for b in d.passive_bearings:
        rows = dataclass_rows(b, skip=("name",))
        if b.stated is not None:
            rows = rows + tuple((f"stated {k}", v) for k, v in dataclass_rows(b.stated))
        blocks.append(
            Table((f"passive bearing {b.name}", "value"), rows, caption=f"Passive bearing {b.name}")
        )
        if b.rotor_rings:
            blocks.append(_rings_table(f"Bearing {b.name}: rotor rings", b.rotor_rings))
        if b.stator_rings:
            blocks.append(_rings_table(f"Bearing {b.name}: stator rings", b.stator_rings))
    blocks.append(
        Table(("active bearing", "value"), dataclass_rows(d.active_bearing), caption="Active axial bearing")
    )
    plant_rows: list[tuple[str, str]] = [("source", d.plant.source)]
    if d.plant.identified is not None:
        plant_rows += [
            ("identified numerator", ", ".join(f"{c:.6g}" for c in d.plant.identified.num)),
            ("identified denominator", ", ".join(f"{c:.6g}" for c in d.plant.identified.den)),
        ]
    plant_rows += [
        (
            f"structural mode {i + 1}",
            f"{fmt(m.frequency)} Hz, ζ = {fmt(m.damping_ratio)}, gain {m.gain:.3g} m/A",
        )
        for i, m in enumerate(d.plant.structural_modes)
    ]
    blocks.append(
        Table(("plant", "value"), tuple(plant_rows), caption="Axial plant (coefficients in s, SI, m/A)")
    )
    blocks.append(Table(("controller", "value"), dataclass_rows(d.controller), caption="Controller"))
    if d.liftoff is not None:
        blocks.append(Table(("lift-off", "value"), dataclass_rows(d.liftoff), caption="Lift-off"))
    if d.runup is not None:
        blocks.append(Table(("run-up", "value"), dataclass_rows(d.runup), caption="Run-up"))
    # file names only: absolute paths would make the report depend on the machine
    measured = tuple((k, v if v == "-" else Path(v).name) for k, v in dataclass_rows(d.measured))
    if any(v != "-" for _, v in measured):
        blocks.append(Table(("measured data", "file"), measured, caption="Measured data files"))
    blocks.append(Table(("analysis option", "value"), dataclass_rows(d.analysis), caption="Analysis options"))
    if d.gates:
        blocks.append(
            Table(
                ("gate", "enabled", "severity", "limit (SI)", "reason"),
                tuple(
                    (
                        gid,
                        "yes" if c.enabled else "no",
                        c.severity or "default",
                        "default" if c.limit is None else f"{c.limit:.6g}",
                        c.reason or "-",
                    )
                    for gid, c in d.gates.items()
                ),
                caption="Gate settings of the spec",
                numeric=(False, False, False, True, False),
            )
        )
    return Body(
        blocks=tuple(blocks),
        summary="Every input with its unit.",
        assumptions=("Values the paper does not print are marked 'assumed' in the spec file itself.",),
        equations=("Units: pint at the spec's edge, SI inside (ambdesign.units).",),
    )
