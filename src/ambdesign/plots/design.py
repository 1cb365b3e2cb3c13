"""Figures of a design synthesis: convergence, and the front of two objectives with the chosen design."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ambdesign.display import display_unit
from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.design.outputs import DesignResult


def _label(result: DesignResult, k: int) -> tuple[str, float]:
    o = result.problem.objectives[k]
    if o.source == "gate-margin":
        return f"{o.label} [%]", 100.0
    unit, factor = display_unit(o.unit or "1")
    return (f"{o.label} [{unit}]" if unit else o.label), factor


def plot_convergence(result: DesignResult, *, ax: Axes | None = None) -> Figure:
    """Best feasible first objective (or the least violation while none is feasible) per generation."""
    fig, ax = figure(ax)
    conv = result.convergence()
    gen = np.array([c["generation"] for c in conv])
    best = [c["best"][0] if c["best"] is not None else None for c in conv]
    have = np.array([b is not None for b in best])
    label, factor = _label(result, 0)
    if have.any():
        ax.plot(
            gen[have],
            np.array([b for b in best if b is not None]) * factor,
            "o-",
            color=COLORS[0],
            markersize=3,
            label=f"best feasible {result.problem.objectives[0].label} so far",
        )
        ax.set_ylabel(label, fontsize=8)
    viol = np.array([c["least_violation"] for c in conv], dtype=float)
    if not have.all():
        tw = ax.twinx() if have.any() else ax
        shown = np.maximum(viol[~have], 1e-12)
        tw.plot(gen[~have], shown, "s--", color=COLORS[1], markersize=3,
                label="least total violation (none feasible yet)")
        if shown.max() > 10.0 * shown.min():  # a log axis only where it spans a decade
            tw.set_yscale("log")  # (a narrower span gives ticks that all read alike)
        else:
            tw.ticklabel_format(axis="y", style="plain", useOffset=False)
        tw.set_ylabel("least total constraint violation", fontsize=8)
    # one legend for both axes, below them, so that it hides neither curve
    drawn = [ax] if have.all() or not have.any() else [ax, tw]
    handles = [h for a in drawn for h in a.get_legend_handles_labels()[0]]
    ax.legend(
        handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False
    )
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # generations are whole numbers
    ax.set_xlabel("generation")
    ax.set_title(
        f"convergence ({len(result.evaluated.errors):,} candidates, {result.problem.algorithm})", fontsize=9
    )
    return fig


def plot_front(result: DesignResult, *, ax: Axes | None = None) -> Figure:
    """Two objectives: every candidate, the feasible ones, the front, the chosen design marked."""
    fig, ax = figure(ax)
    ev = result.evaluated
    (lx, fx), (ly, fy) = _label(result, 0), _label(result, 1)
    f = ev.objectives
    finite = np.all(np.isfinite(f[:, :2]), axis=1)
    ok = ev.feasible & finite
    bad = ~ev.feasible & finite
    ax.scatter(f[bad, 0] * fx, f[bad, 1] * fy, s=6, color="0.75", label=f"infeasible ({int(bad.sum())})")
    ax.scatter(f[ok, 0] * fx, f[ok, 1] * fy, s=8, color=COLORS[5], label=f"feasible ({int(ok.sum())})")
    front = np.array(result.choice.front, dtype=int)
    if len(front):
        ax.plot(
            f[front, 0] * fx,
            f[front, 1] * fy,
            "o-",
            color=COLORS[0],
            markersize=4,
            label=f"front ({len(front)})",
        )
    yc = result.problem.yield_constraint
    sampled = np.array([i for i in result.choice.front if i in result.yields], dtype=int)
    if yc is not None and len(sampled):
        # each front member whose tolerance yield was sampled, ringed by whether it reaches min
        y = np.array([result.yields[i][0] / result.yields[i][1] for i in sampled])
        for met, color, name in ((True, COLORS[2], "reaches"), (False, COLORS[3], "below")):
            pick = sampled[(y >= yc.minimum) == met]
            if len(pick):
                ax.scatter(
                    f[pick, 0] * fx,
                    f[pick, 1] * fy,
                    s=70,
                    facecolors="none",
                    edgecolors=color,
                    linewidths=1.2,
                    label=f"yield {name} {yc.minimum:.0%} ({len(pick)})",
                )
    b = result.choice.best
    if np.all(np.isfinite(f[b, :2])):
        ax.plot(
            f[b, 0] * fx,
            f[b, 1] * fy,
            "*",
            color=COLORS[1],
            markersize=14,
            label="chosen" if result.feasible else "closest (infeasible)",
        )
    ax.set_xlabel(lx, fontsize=8)
    ax.set_ylabel(ly, fontsize=8)
    ax.legend(fontsize=7)
    ax.set_title("objectives of every candidate", fontsize=9)
    return fig


def plot_design(result: DesignResult) -> Figure:
    """The design figure: convergence, and for two or more objectives the front of the first two."""
    if len(result.problem.objectives) < 2:
        fig, ax = figure(figsize=(6.4, 4.4))
        plot_convergence(result, ax=ax)
        return fig
    fig, axes = figure(ncols=2, figsize=(12.0, 4.8))
    plot_convergence(result, ax=axes[0])
    plot_front(result, ax=axes[1])
    return fig
