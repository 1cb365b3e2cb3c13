"""Trade-off of passive ring bearings: radial stiffness against axial instability."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.magnets.rings import PassiveStudy


def plot_tradeoff(study: PassiveStudy, *, ax: Axes | None = None) -> Figure:
    """Radial stiffness against axial instability for every bearing over the study's variants.

    One series per bearing (points labelled by variant) and the Earnshaw line
    k_p = 2 k_r that rigid magnets without iron lie on.

    Parameters
    ----------
    study : PassiveStudy
        From :func:`ambdesign.magnets.rings.study` (or the nominal design as one point).
    ax : Axes, optional
        Draw into this Axes.
    """
    fig, ax = figure(ax)
    names: list[str] = []
    for p in study.points:
        for b in p.bearings:
            studied = not study.parameters or b.name in study.studied
            if b.name not in names and studied:
                names.append(b.name)
    kmax = 0.0
    xs: list[float] = []
    ys: list[float] = []
    for i, name in enumerate(names):
        pts = [(p.label, b) for p in study.points for b in p.bearings if b.name == name]
        x = [b.axial_instability for _, b in pts]
        y = [b.radial_stiffness for _, b in pts]
        kmax = max([kmax, *x])
        xs += x
        ys += y
        ax.plot(
            x,
            y,
            marker="o",
            color=COLORS[i % len(COLORS)],
            label=f"bearing {name}",
            linestyle="-" if len(pts) > 1 else "none",
        )
        for k, ((label, _b), xi, yi) in enumerate(zip(pts, x, y, strict=True)):
            if label != "nominal":
                ax.annotate(
                    label,
                    (xi, yi),
                    textcoords="offset points",
                    fontsize=8,
                    xytext=(-6, 8) if k % 2 == 0 else (6, -12),
                    ha="right" if k % 2 == 0 else "left",
                )
    # zoom on the variants (they sit far from the origin), the Earnshaw line across the view
    x_lo, x_hi = _padded(xs)
    y_lo, y_hi = _padded(ys)
    if kmax > 0:
        line = np.linspace(min(x_lo, 2 * y_lo), max(x_hi, 2 * y_hi), 2)
        ax.plot(line, line / 2.0, color="0.5", linestyle=":", linewidth=1.0, label="Earnshaw $k_p = 2 k_r$")
    ax.set_xlabel("axial instability $k_p = dF_z/dz$ [N/m]")
    ax.set_ylabel("radial stiffness $k_r$ [N/m]")
    title = ", ".join(study.parameters) if study.parameters else "passive bearings"
    ax.set_title(f"radial stiffness vs axial instability: {title}")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    from matplotlib.ticker import FuncFormatter

    thousands = FuncFormatter(lambda v, _pos: f"{v:,.0f}")
    ax.xaxis.set_major_formatter(thousands)
    ax.yaxis.set_major_formatter(thousands)
    ax.legend(loc="upper left")
    return fig


def _padded(values: list[float]) -> tuple[float, float]:
    """Axis limits around ``values`` with a 20 % margin (at least 5 % of the largest)."""
    lo, hi = min(values), max(values)
    pad = max(0.2 * (hi - lo), 0.05 * max(abs(lo), abs(hi)), 1e-12)
    return max(0.0, lo - pad) if lo >= 0 else lo - pad, hi + pad
