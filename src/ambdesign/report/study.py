"""The report's study section: yields, what drives the failures, the worst samples, the figure.

Built from a finished :class:`~ambdesign.study.aggregate.StudyResult`
(``ambdesign report --study STUDY.yaml``); nothing is recomputed here.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ambdesign.display import display, margin_text
from ambdesign.report.document import Block, Paragraph, Section, Table

if TYPE_CHECKING:
    from ambdesign.study.aggregate import StudyResult


def _pct(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.2%}"


def study_section(result: StudyResult) -> Section:
    """The report section of a study (id ``study``)."""
    from ambdesign.gates import definitions
    from ambdesign.plots.study import plot_study
    from ambdesign.report.sections import render_figure
    from ambdesign.units import KINDS

    s = result.study
    defs = definitions()
    o = result.overall()
    conf = f"{s.confidence:.0%}"
    method = "Wilson score" if result.method == "wilson" else "Clopper-Pearson"
    kind = f"{len(result.index):,} {s.sampler} samples" if s.mode == "montecarlo" else (
        f"{len(result.index):,} grid points")
    edits = (" with " + ", ".join(f"{k}: {v}" for k, v in s.overrides)) if s.overrides else ""
    blocks: list[Block] = [
        Paragraph(
            f"Study {s.file} of {s.spec_label}{edits}: {kind}, seed {s.seed}, {len(s.gates)} gates. "
            "Overall yield "
            f"(every error gate passes): {_pct(o.value)} ({o.passed:,} of {o.count:,}), {conf} {method} "
            f"interval {_pct(o.low)} to {_pct(o.high)}."
        )
    ]
    params = []
    for p in s.parameters:
        unit = KINDS[p.kind].si
        if p.distribution == "grid":
            how = f"{len(p.levels)} levels {display(min(p.levels), unit)} to {display(max(p.levels), unit)}"
        elif p.distribution in ("normal", "lognormal"):
            how = f"{p.distribution}, mean {display(p.args[0], unit)}, std {display(p.args[1], unit)}"
        else:
            how = f"{p.distribution}, " + " / ".join(display(a, unit) for a in p.args)
        params.append((p.path, display(p.nominal, unit), how))
    blocks.append(Table(("parameter", "nominal", "varied as"), tuple(params), caption="Varied spec fields",
                        numeric=(False, True, False)))
    rows = []
    for j, gid in enumerate(s.gates):
        y = result.gate_yield(j)
        m = result.margin[:, j]
        have = ~np.isnan(m)
        lowest = float(m[have].min()) if have.any() else math.nan
        rows.append((gid, s.severity[j], _pct(y.value), f"{_pct(y.low)} - {_pct(y.high)}",
                     f"{y.passed:,} / {y.count:,}",
                     margin_text(lowest if math.isfinite(lowest) else None, unit=defs[gid].unit)))
    judged = result.judged_severity
    rows.append((f"overall ({judged} gates)", judged, _pct(o.value), f"{_pct(o.low)} - {_pct(o.high)}",
                 f"{o.passed:,} / {o.count:,}", _finite_margin(float(result.worst_margin.min()))))
    blocks.append(Table(("gate", "severity", "yield", f"{conf} interval", "passed", "worst margin"),
                        tuple(rows), caption="Yield per gate",
                        numeric=(False, False, True, True, True, True)))
    sens = [x for x in result.sensitivity() if not math.isnan(x["rho"])]
    if sens:
        srows = []
        for x in sens:
            gates = {g: r for g, r in x["gates"].items() if not math.isnan(r)}
            top = x["drives"]
            srows.append((x["path"], f"{x['rho']:+.3f}", f"{x['p_value']:.2g}",
                          f"{top} ({gates[top]:+.2f})" if top else "-"))
        blocks.append(Table(("parameter", "Spearman rho", "p-value", "failing gate it moves most"),
                            tuple(srows),
                            caption="What drives the worst error-gate margin (rank correlation)",
                            numeric=(False, True, True, False)))
    worst = result.worst(5)
    wrows = []
    for w in worst:
        vals = ", ".join(f"{p.path} = {display(w['values'][p.path], KINDS[p.kind].si)}" for p in s.parameters)
        if w["error"]:
            why = w["error"]
        elif not w["gate"]:
            why = "-"
        elif math.isfinite(w["margin"]):
            why = f"{w['gate']} {margin_text(w['margin'])}"
        else:
            why = f"{w['gate']} fails without a value"
        wrows.append((str(w["sample"]), "pass" if w["passed"] else "FAIL", why, vals))
    blocks.append(Table(("sample", "result", "worst gate", "values"), tuple(wrows),
                        caption="The samples with the lowest worst margin",
                        numeric=(True, False, False, False)))
    blocks.append(render_figure(plot_study(result), name="study-yield",
                                caption="Yield per gate with its confidence interval; "
                                + ("the feasible map or Pareto front." if s.mode == "grid" else
                                   "the worst error-gate margin against the parameter that drives it most.")))
    return Section(
        id="study",
        title="Tolerance study" if s.mode == "montecarlo" else "Design-space exploration",
        blocks=tuple(blocks),
        assumptions=(
            "Each variant is the spec with the sampled values, validated like a spec; an invalid variant "
            "fails (no evidence that it passes).",
            "The parameters are independent; their distributions are the study file's.",
            "Time-domain gates are left out unless the study lists them.",
        ),
        equations=(
            f"{method} interval for a binomial proportion (scipy.stats.binomtest; Wilson 1927, "
            "Clopper and Pearson 1934).",
            "Spearman rank correlation (scipy.stats.spearmanr).",
        ),
        summary=f"overall yield {_pct(o.value)} ({conf} interval {_pct(o.low)} - {_pct(o.high)})",
    )


def _finite_margin(m: float) -> str:
    """The worst margin of a study; ``-`` when a gate failed without a value (-inf) or none applied."""
    return margin_text(m if math.isfinite(m) else None)
