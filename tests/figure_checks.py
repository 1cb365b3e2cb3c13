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


def draw(fig: Any) -> Any:
    """Draw ``fig`` on an Agg canvas (as savefig would) and return its renderer."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def problems(fig: Any) -> list[str]:
    """:func:`layout_problems`, :func:`legend_problems` and :func:`data_problems` of one drawing."""
    renderer = draw(fig)
    return (layout_problems(fig, renderer) + legend_problems(fig, renderer)
            + data_problems(fig, renderer))


def layout_problems(fig: Any, renderer: Any = None) -> list[str]:
    """Every text that runs outside the figure, every annotation outside its axes, every overprint.

    - every visible text (titles, labels, tick labels, legends, annotations)
      lies inside the figure;
    - every text drawn in an axes (``ax.texts``: annotations, labels placed in
      data coordinates) lies inside that axes' box;
    - no two such texts of one axes overlap, and none overlaps the axes' legend.
    """
    renderer = renderer or draw(fig)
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


# --- what a figure draws: legends against the drawn artists, axes against the data ---------------


def _rgba(c: Any) -> tuple[float, ...]:
    from matplotlib.colors import to_rgba

    return tuple(round(v, 3) for v in to_rgba(c)[:3])


def _ls(line: Any) -> str:
    """A line's style as a name ("-", "--", ":", "-.", "None"), from its dash pattern."""
    ls = line.get_linestyle()
    names = {"solid": "-", "dashed": "--", "dotted": ":", "dashdot": "-.", "none": "None", "": "None"}
    return names.get(ls, ls)


def _visible_points(artist: Any, ax: Any, renderer: Any) -> int:
    """How many finite points of a line or scatter fall inside the axes' box (in pixels)."""
    import numpy as np
    from matplotlib.collections import PathCollection
    from matplotlib.lines import Line2D

    if isinstance(artist, Line2D):
        from matplotlib.path import Path

        xy = artist.get_transform().transform(np.asarray(artist.get_xydata(), dtype=float))
        finite = xy[np.all(np.isfinite(xy), axis=1)]
        box = ax.get_window_extent(renderer)
        if len(finite) >= 2 and Path(finite).intersects_bbox(box, filled=False):
            return max(1, _inside_count(finite, box))  # a segment crosses the axes
    elif isinstance(artist, PathCollection):
        off = artist.get_offsets()
        if len(off) == 0:
            return 0
        xy = artist.get_offset_transform().transform(np.asarray(off, dtype=float))
    else:
        return 0
    return _inside_count(xy, ax.get_window_extent(renderer))


def _inside_count(xy: Any, box: Any) -> int:
    import numpy as np

    ok = np.all(np.isfinite(xy), axis=1)
    x, y = xy[ok, 0], xy[ok, 1]
    t = TOLERANCE
    inside = (x >= box.x0 - t) & (x <= box.x1 + t) & (y >= box.y0 - t) & (y <= box.y1 + t)
    return int(np.count_nonzero(inside))


def drawn_lines(ax: Any, renderer: Any) -> list[Any]:
    """The lines of ``ax`` (and of axes sharing its box: a twin) with a point inside the axes."""
    fig = ax.get_figure()
    box = ax.get_position().bounds
    axes = [a for a in fig.axes if a.get_visible() and a.get_position().bounds == box]
    return [ln for a in axes for ln in a.get_lines() if ln.get_visible() and _visible_points(ln, a, renderer)]


def legend_problems(fig: Any, renderer: Any = None) -> list[str]:
    """Every legend entry that names nothing drawn, or shows a style no drawn artist has.

    - a line entry must match a drawn line with a point inside the axes by
      colour, line style and marker; a black entry (a style key, e.g.
      "backward whirl" over coloured curves) by line style and marker only;
    - a scatter entry must match a drawn scatter with points, by face colour;
    - a patch entry (a shading, a bar, a colour key) must match a drawn patch
      or span by face colour, or a drawn line by colour (the colour key of
      curves drawn in several styles);
    - no two entries have the same text.
    """
    from matplotlib.collections import PathCollection, PolyCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    renderer = renderer or draw(fig)
    problems: list[str] = []
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None or not legend.get_visible():
            continue
        lines = drawn_lines(ax, renderer)
        scatters = [c for c in ax.collections
                    if isinstance(c, PathCollection) and _visible_points(c, ax, renderer)]
        faces = {_rgba(p.get_facecolor()) for p in ax.patches if p.get_visible()}
        faces |= {_rgba(c.get_facecolor()[0]) for c in ax.collections
                  if isinstance(c, PolyCollection) and len(c.get_facecolor())}
        line_colours = {_rgba(ln.get_color()) for ln in lines}
        labels = [t.get_text() for t in legend.get_texts()]
        problems.extend(f"legend entry {dup!r} appears {labels.count(dup)} times"
                        for dup in {t for t in labels if labels.count(t) > 1})
        for handle, text in zip(legend.legend_handles, labels, strict=True):
            if isinstance(handle, Line2D):
                key = (_ls(handle), handle.get_marker())
                same_style = [ln for ln in lines if (_ls(ln), ln.get_marker()) == key]
                coloured = [ln for ln in same_style if _rgba(ln.get_color()) == _rgba(handle.get_color())]
                style_key = _rgba(handle.get_color()) == (0.0, 0.0, 0.0)
                if not coloured and not (style_key and same_style):
                    problems.append(f"legend entry {text!r} ({key}, {handle.get_color()}) matches "
                                    "no drawn line")
            elif isinstance(handle, PathCollection):
                fc = _rgba(handle.get_facecolor()[0]) if len(handle.get_facecolor()) else None
                if not any(len(c.get_facecolor()) and _rgba(c.get_facecolor()[0]) == fc for c in scatters):
                    problems.append(f"legend entry {text!r} matches no drawn points")
            elif isinstance(handle, Patch):
                fc = _rgba(handle.get_facecolor())
                if fc not in faces and fc not in line_colours:
                    problems.append(f"legend entry {text!r} (patch {fc}) matches nothing drawn")
    return problems


def coverage(ax: Any, renderer: Any) -> tuple[float, float]:
    """Share of the axes' width and height that the drawn lines and points span (in pixels, 0-1)."""
    import numpy as np
    from matplotlib.collections import PathCollection

    box = ax.get_window_extent(renderer)
    pts = []
    for ln in drawn_lines(ax, renderer):
        xy = ln.get_transform().transform(np.asarray(ln.get_xydata(), dtype=float))
        pts.append(xy[np.all(np.isfinite(xy), axis=1)])
    for c in ax.collections:
        if isinstance(c, PathCollection) and len(c.get_offsets()):
            xy = c.get_offset_transform().transform(np.asarray(c.get_offsets(), dtype=float))
            pts.append(xy[np.all(np.isfinite(xy), axis=1)])
    if not pts:
        return 0.0, 0.0
    xy = np.concatenate(pts)
    x = np.clip(xy[:, 0], box.x0, box.x1)
    y = np.clip(xy[:, 1], box.y0, box.y1)
    return float((x.max() - x.min()) / box.width), float((y.max() - y.min()) / box.height)


def clipped(ax: Any, renderer: Any) -> list[str]:
    """Lines with finite points outside the axes' box (drawn data the axes cut off).

    On a logarithmic y axis, points below the bottom are allowed: a log axis
    cannot reach zero, and the bottom is chosen a few decades below the limit.
    A straight line of two points (a reference line such as k_p = 2 k_r,
    drawn across the axes) is not data and may run past them.
    """
    import numpy as np

    box = ax.get_window_extent(renderer)
    log_y = ax.get_yscale() == "log"
    out = []
    for ln in ax.get_lines():
        if not ln.get_visible():
            continue
        xy = ln.get_transform().transform(np.asarray(ln.get_xydata(), dtype=float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if len(xy) == 2:
            continue
        t = TOLERANCE
        outside = (xy[:, 0] < box.x0 - t) | (xy[:, 0] > box.x1 + t) | (xy[:, 1] > box.y1 + t)
        if not log_y:
            outside |= xy[:, 1] < box.y0 - t
        if outside.any():
            out.append(f"{ln.get_label()!r}: {int(np.count_nonzero(outside))} points outside the axes")
    return out


def data_problems(fig: Any, renderer: Any = None, *, min_coverage: float = 0.6) -> list[str]:
    """Axes that cut drawn data off, or whose drawn data spans less than ``min_coverage`` of them.

    Axes that say why they have no data (a text in axes coordinates) are only
    checked for clipping.
    """
    renderer = renderer or draw(fig)
    problems = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        problems += [f"{ax.get_title()[:40]!r}: {c}" for c in clipped(ax, renderer)]
        if why_no_data(ax) or (not ax.get_lines() and not ax.collections):
            continue
        w, h = coverage(ax, renderer)
        if min(w, h) < min_coverage:
            problems.append(f"{ax.get_title()[:40]!r}: the data spans {w:.0%} of the width, {h:.0%} "
                            f"of the height")
    return problems


def why_no_data(ax: Any) -> str:
    """The text an axes shows in place of missing data (placed in axes coordinates), or ''."""
    return "\n".join(t.get_text() for t in ax.texts
                     if t.get_transform() == ax.transAxes and t.get_text().strip())
