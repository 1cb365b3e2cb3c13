"""Layout checks for figures (tests/test_figures.py): no text outside the figure or its axes, no overprint.

Measured with matplotlib's own renderer: each Text artist's window extent
(its tight bounding box in pixels) after a full draw, the same boxes
``bbox_inches="tight"`` uses.
"""

from __future__ import annotations

from typing import Any

TOLERANCE = 1.0  # [px] rounding of the renderer's extents


def _inside(inner: Any, outer: Any, tol: float = TOLERANCE) -> bool:
    return bool(
        inner.x0 >= outer.x0 - tol and inner.y0 >= outer.y0 - tol
        and inner.x1 <= outer.x1 + tol and inner.y1 <= outer.y1 + tol
    )


def layout_problems(fig: Any) -> list[str]:
    """Every text that runs outside the figure, every annotation outside its axes, every overprint.

    - every visible text (titles, labels, tick labels, legends, annotations)
      lies inside the figure;
    - every text drawn in an axes (``ax.texts``: annotations, labels placed in
      data coordinates) lies inside that axes' box;
    - no two such texts of one axes overlap, and none overlaps the axes' legend.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    box = fig.bbox
    problems: list[str] = []
    from matplotlib.axis import Tick
    from matplotlib.text import Text

    # the figure's tight box (what savefig(bbox_inches="tight") would keep) holds every drawn
    # artist, tick labels included (only the ticks inside the view are drawn)
    tight = fig.get_tightbbox(renderer).transformed(fig.dpi_scale_trans)
    if not _inside(tight, box):
        problems.append(f"the figure's tight box {_fmt(tight)} runs outside the figure {_fmt(box)}")
    ticks = {id(t) for tick in fig.findobj(Tick) for t in (tick.label1, tick.label2)}
    for t in fig.findobj(Text):
        if id(t) in ticks or not t.get_visible() or not t.get_text().strip():
            continue
        ext = t.get_window_extent(renderer)
        if not _inside(ext, box):
            problems.append(f"text {t.get_text()!r} runs outside the figure ({_fmt(ext)} vs {_fmt(box)})")
    for ax in fig.axes:
        abox = ax.get_window_extent(renderer)
        placed = [t for t in ax.texts if t.get_visible() and t.get_text().strip()]
        exts = [t.get_window_extent(renderer) for t in placed]
        for t, ext in zip(placed, exts, strict=True):
            if not _inside(ext, abox):
                problems.append(f"label {t.get_text()!r} runs outside its axes ({_fmt(ext)} vs {_fmt(abox)})")
        problems.extend(
            f"labels {placed[i].get_text()!r} and {placed[j].get_text()!r} overprint"
            for i in range(len(placed))
            for j in range(i + 1, len(placed))
            if exts[i].overlaps(exts[j])
        )
        legend = ax.get_legend()
        if legend is not None and legend.get_visible():
            lbox = legend.get_window_extent(renderer)
            if not _inside(lbox, box):
                problems.append("legend runs outside the figure")
            for t, ext in zip(placed, exts, strict=True):
                if ext.overlaps(lbox):
                    problems.append(f"label {t.get_text()!r} is under the legend")
    return problems


def _fmt(b: Any) -> str:
    return f"[{b.x0:.0f}, {b.y0:.0f}, {b.x1:.0f}, {b.y1:.0f}]"


def texts(fig: Any) -> list[str]:
    """Every visible text of the figure (titles, labels, legend entries, annotations)."""
    from matplotlib.text import Text

    return [t.get_text() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
