"""The one figure style of ambdesign: readable in print, labelled with units."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Colour cycle (colour-blind safe, Okabe-Ito), used by every plot.
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")

RC: dict[str, Any] = {
    "figure.figsize": (7.0, 4.4),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.hashsalt": "ambdesign",  # deterministic SVG ids
    "pdf.compression": 6,
}


def figure(ax: Axes | None = None, *, nrows: int = 1, ncols: int = 1, **kw: Any) -> tuple[Figure, Any]:
    """A new figure with the project style, or the figure of a given ``ax``.

    Returns
    -------
    fig, ax
        ``ax`` is an Axes, or an array of Axes when ``nrows * ncols > 1``.
    """
    import matplotlib
    from matplotlib.figure import Figure  # no pyplot: any backend (or none) can save it

    if ax is not None:
        fig = ax.get_figure()
        assert fig is not None
        return fig, ax  # type: ignore[return-value]
    with matplotlib.rc_context(RC):  # type: ignore[arg-type]
        fig = Figure(figsize=kw.pop("figsize", RC["figure.figsize"]), layout="constrained")
        axes = fig.subplots(nrows, ncols, **kw)
    for a in axes.flat if hasattr(axes, "flat") else [axes]:
        apply_style(a)
    return fig, axes


def apply_style(ax: Axes) -> None:
    """Apply the project style to an existing Axes."""
    from cycler import cycler

    ax.set_prop_cycle(cycler(color=COLORS))
    ax.grid(True, alpha=RC["grid.alpha"], linewidth=RC["grid.linewidth"])
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    ax.tick_params(labelsize=RC["font.size"] - 1)
