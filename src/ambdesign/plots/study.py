"""Figures of a design study: yield per gate, margin against the strongest parameter, exploration maps."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ambdesign.display import display_unit
from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.study.aggregate import StudyResult

PASS, FAIL = COLORS[2], COLORS[1]


def _axis(result: StudyResult, path: str) -> tuple[str, float]:
    from ambdesign.units import KINDS

    p = next(x for x in result.study.parameters if x.path == path)
    unit, factor = display_unit(KINDS[p.kind].si)
    return (f"{path} [{unit}]" if unit else path), factor


def _objective_axis(result: StudyResult, of: str) -> tuple[str, float]:
    if of in result.study.gates:
        from ambdesign.gates import definitions

        unit, factor = display_unit(definitions()[of].unit)
        return (f"{of} value [{unit}]" if unit else f"{of} value"), factor
    return _axis(result, of)


def plot_yields(result: StudyResult, *, ax: Axes | None = None) -> Figure:
    """Yield of every gate and overall.

    A Monte Carlo study draws each yield's confidence interval as an error
    bar; a grid is deterministic (every point evaluated, nothing sampled), so
    its bars are the share of grid points passing, without error bars.
    """
    fig, ax = figure(ax)
    s = result.study
    sampled = s.mode != "grid"
    rows = [(gid, result.gate_yield(j), s.severity[j]) for j, gid in enumerate(s.gates)]
    rows = [r for r in rows if r[1].count > 0]
    rows.append((f"overall ({result.judged_severity} gates)", result.overall(), result.judged_severity))
    y = np.arange(len(rows))[::-1]
    val = np.array([r[1].value for r in rows]) * 100
    lo = np.array([r[1].low for r in rows]) * 100 if sampled else val
    hi = np.array([r[1].high for r in rows]) * 100 if sampled else val
    colors = [COLORS[0] if sev == "error" else COLORS[4] for _, _, sev in rows]
    colors[-1] = COLORS[7]
    ax.barh(y, val, color=colors, alpha=0.8)
    if sampled:
        ax.errorbar(val, y, xerr=[val - lo, hi - val], fmt="none", ecolor="black", capsize=2, linewidth=1)
    ax.set_yticks(y, [r[0] for r in rows], fontsize=7)
    # the yield in figures: a 0 % bar has no length
    for yy, v, lo_v, hi_v in zip(y, val, lo, hi, strict=True):
        inside = v > 15
        ax.text(lo_v - 1.5 if inside else hi_v + 1.5, yy, f"{v:.1f} %", va="center", fontsize=6.5,
                ha="right" if inside else "left", color="white" if inside else "black")
    ax.set_xlim(0, 100)
    key = "blue: error gates" + (", orange: warnings" if any(r[2] != "error" for r in rows) else "")
    if sampled:
        ax.set_xlabel(f"yield [%] ({s.confidence:.0%} interval; {key})")
        ax.set_title(f"yield per gate, {len(result.index):,} samples")
    else:
        ax.set_xlabel(f"grid points passing [%] ({key})")
        ax.set_title(f"share of the grid passing each gate, {len(result.index):,} points")
    return fig


def plot_margin(result: StudyResult, *, ax: Axes | None = None) -> Figure:
    """Worst error-gate margin of every sample against the parameter that drives it most."""
    fig, ax = figure(ax)
    sens = [x for x in result.sensitivity() if np.isfinite(x["rho"])]
    path = sens[0]["path"] if sens else result.study.parameters[0].path
    j = [p.path for p in result.study.parameters].index(path)
    label, factor = _axis(result, path)
    x = result.values[:, j] * factor
    m = result.worst_margin
    ok = result.sample_passed
    drew_ok = _scatter(ax, x, m * 100, ok, "passes every error gate", s=6, color=PASS)
    drew_fail = _scatter(ax, x, m * 100, ~ok, "fails", s=6, color=FAIL)
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xlabel(label)
    ax.set_ylabel("worst error-gate margin [%]")
    rho = f"\n(the parameter that drives it most: Spearman rho {sens[0]['rho']:+.2f})" if sens else ""
    none = "" if ok.any() else f"; none of {len(m):,} passes"
    ax.set_title(f"worst error-gate margin of each sample{none}{rho}", fontsize=9)
    if drew_ok or drew_fail:
        ax.legend(loc="best")
    else:
        ax.text(0.5, 0.5, "no sample has a worst margin to draw", transform=ax.transAxes, ha="center",
                va="center", color=FAIL)
    return fig


def _scatter(ax: Axes, x: Any, y: Any, sel: Any, label: str, **kw: Any) -> bool:
    """Scatter the selected points with their count in the label; nothing (no legend entry) when none."""
    sel = np.asarray(sel, bool) & np.isfinite(x) & np.isfinite(y)
    n = int(np.count_nonzero(sel))
    if n:
        ax.scatter(x[sel], y[sel], label=f"{label} ({n:,})", **kw)
    return n > 0


_BESIDE: dict[str, Any] = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0,
                           "fontsize": 8}


def plot_exploration(result: StudyResult, *, ax: Axes | None = None) -> Figure:
    """Feasible map over the first two grid parameters, or the Pareto front of the two objectives.

    Only the kinds of point present are drawn and listed (the count beside
    each); with no feasible point the title says so. The legend sits beside
    the axes, clear of the grid.
    """
    fig, ax = figure(ax)
    s = result.study
    ok = result.sample_passed
    none = "" if ok.any() else f": none of the {len(ok):,} points is feasible"
    if len(s.objectives) == 2:
        (a, b) = s.objectives
        (la, fa), (lb, fb) = _objective_axis(result, a.of), _objective_axis(result, b.of)
        xa, xb = result.objective(a.of) * fa, result.objective(b.of) * fb
        _scatter(ax, xa, xb, ~ok, "infeasible", s=8, marker="x", color=FAIL)
        _scatter(ax, xa, xb, ok, "feasible", s=8, color=COLORS[5])
        front = result.pareto()  # a mask over the samples
        if front.any():
            order = np.argsort(xa[front])
            ax.plot(xa[front][order], xb[front][order], "o-", color=COLORS[0],
                    label=f"Pareto front ({int(np.count_nonzero(front)):,})")
        ax.set_xlabel(f"{la} ({a.goal}imise)")
        ax.set_ylabel(f"{lb} ({b.goal}imise)")
        ax.set_title("feasible designs and their Pareto front" + none)
        ax.legend(**_BESIDE)
        return fig
    if len(s.parameters) == 1:
        label, factor = _axis(result, s.parameters[0].path)
        x = result.values[:, 0] * factor
        m = result.worst_margin * 100
        ax.plot(x, m, color=COLORS[0], label="worst error-gate margin")
        _scatter(ax, x, m, ok, "feasible", s=10, color=PASS)
        _scatter(ax, x, m, ~ok, "infeasible", s=10, color=FAIL)
        ax.axhline(0.0, color="black", linewidth=0.8)
        ax.set_xlabel(label)
        ax.set_ylabel("worst error-gate margin [%]")
        ax.set_title("worst error-gate margin along the grid" + none)
        ax.legend(**_BESIDE)
        return fig
    lx, fx = _axis(result, s.parameters[0].path)
    ly, fy = _axis(result, s.parameters[1].path)
    x, y = result.values[:, 0] * fx, result.values[:, 1] * fy
    _scatter(ax, x, y, ok, "feasible (every error gate)", s=14, color=PASS, marker="s")
    _scatter(ax, x, y, ~ok, "infeasible", s=14, color=FAIL, marker="x")
    ax.set_xlabel(lx)
    ax.set_ylabel(ly)
    more = (
        f" (all levels of {len(s.parameters) - 2} more parameter(s) overlaid)"
        if len(s.parameters) > 2
        else ""
    )
    ax.set_title("feasible map" + more + none)
    ax.legend(**_BESIDE)
    return fig


def plot_study(result: StudyResult) -> Figure:
    """The study figure: yields and margin (Monte Carlo), or yields and the exploration map."""
    fig, axes = figure(ncols=2, figsize=(12.0, 4.8))
    plot_yields(result, ax=axes[0])
    if result.study.mode == "grid":
        plot_exploration(result, ax=axes[1])
    else:
        plot_margin(result, ax=axes[1])
    return fig
