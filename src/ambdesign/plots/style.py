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


def renderer_of(fig: Figure) -> Any:
    """A renderer for measuring text, after laying the figure out (Agg, as savefig would)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


#: label offsets tried in turn [points]: beside, above, below, then further out
_OFFSETS = tuple(
    (dx * k, dy * k, ha, va)
    for k in (1, 2, 3)
    for dx, dy, ha, va in (
        (7, 5, "left", "bottom"), (-7, 5, "right", "bottom"), (7, -5, "left", "top"),
        (-7, -5, "right", "top"), (0, 9, "center", "bottom"), (0, -9, "center", "top"),
        (10, 0, "left", "center"), (-10, 0, "right", "center"),
    )
)


def place_labels(
    ax: Axes,
    items: list[tuple[float, float, str, dict[str, Any]]],
    *,
    avoid: tuple[Any, ...] = (),
    prefer_clear: tuple[Any, ...] = (),
) -> list[Any]:
    """Annotate points so that no label overlaps another, the legend or a given line, or leaves the axes.

    Each label is tried at the offsets of :data:`_OFFSETS` in turn and kept at
    the first free one (measured with the renderer's text extents); a label
    with no free place is left out rather than printed over another.

    Parameters
    ----------
    items : list of (x, y, text, annotate keyword options)
        Points in data coordinates.
    avoid : tuple of Line2D
        Lines a label must never cross (limit lines).
    prefer_clear : tuple of Line2D
        Lines a label should not cross when a place clear of them exists (the curves).

    Returns
    -------
    list of Annotation
        The labels placed.
    """
    from matplotlib.path import Path

    fig = ax.get_figure()
    assert fig is not None
    renderer = renderer_of(fig)  # type: ignore[arg-type]
    abox = ax.get_window_extent(renderer)
    taken = []
    legend = ax.get_legend()
    if legend is not None:
        taken.append(legend.get_window_extent(renderer))

    def paths(lines: tuple[Any, ...]) -> list[Any]:
        return [Path(ln.get_transform().transform(ln.get_xydata())) for ln in lines]

    must, nice = paths(avoid), paths(prefer_clear)
    placed = []
    for x, y, text, kw in items:
        for obstacles in (must + nice, must):
            ann = None
            for dx, dy, ha, va in _OFFSETS:
                ann = ax.annotate(
                    text, (x, y), xytext=(dx, dy), textcoords="offset points", ha=ha, va=va, **kw
                )
                bb = ann.get_window_extent(renderer)
                inside = bb.x0 >= abox.x0 and bb.x1 <= abox.x1 and bb.y0 >= abox.y0 and bb.y1 <= abox.y1
                free = not any(bb.overlaps(t) for t in taken)
                if inside and free and not any(p.intersects_bbox(bb, filled=False) for p in obstacles):
                    taken.append(bb)
                    placed.append(ann)
                    break
                ann.remove()
                ann = None
            if ann is not None:
                break
    return placed
