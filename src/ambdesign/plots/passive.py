"""Trade-off of passive ring bearings: radial stiffness against axial instability."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.passive import PassiveStudy


def plot_tradeoff(study: PassiveStudy, *, ax: Axes | None = None) -> Figure:
    """Radial stiffness against axial instability for every bearing over the study's variants.

    One series per bearing (points labelled by variant) and the Earnshaw line
    k_p = 2 k_r that rigid magnets without iron lie on.

    Parameters
    ----------
    study : PassiveStudy
        From :func:`ambdesign.passive.study` (or the nominal design as one point).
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
    for i, name in enumerate(names):
        pts = [(p.label, b) for p in study.points for b in p.bearings if b.name == name]
        x = [b.axial_instability for _, b in pts]
        y = [b.radial_stiffness for _, b in pts]
        kmax = max([kmax, *x])
        ax.plot(x, y, marker="o", color=COLORS[i % len(COLORS)], label=f"bearing {name}",
                linestyle="-" if len(pts) > 1 else "none")
        for k, ((label, _b), xi, yi) in enumerate(zip(pts, x, y, strict=True)):
            if label != "nominal":
                ax.annotate(label, (xi, yi), textcoords="offset points", fontsize=8,
                            xytext=(-6, 8) if k % 2 == 0 else (6, -12),
                            ha="right" if k % 2 == 0 else "left")
    if kmax > 0:
        ax.plot([0.0, 1.05 * kmax], [0.0, 0.525 * kmax], color="0.5", linestyle=":",
                linewidth=1.0, label="Earnshaw $k_p = 2 k_r$")
    ax.set_xlabel("axial instability $k_p = dF_z/dz$ [N/m]")
    ax.set_ylabel("radial stiffness $k_r$ [N/m]")
    title = ", ".join(study.parameters) if study.parameters else "passive bearings"
    ax.set_title(f"radial stiffness vs axial instability: {title}")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="upper left")
    return fig
