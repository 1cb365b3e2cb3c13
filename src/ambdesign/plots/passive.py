"""Trade-off of passive ring bearings: radial stiffness against axial instability."""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING, Any

import numpy as np

from ambdesign.plots.style import COLORS, figure, place_labels

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.magnets.rings import PassiveStudy
    from ambdesign.model import Design


def plot_tradeoff(study: PassiveStudy, *, design: Design | None = None, ax: Axes | None = None) -> Figure:
    """Radial stiffness against axial instability for every bearing over the study's variants.

    One series per bearing (points labelled by variant), the Earnshaw line
    k_p = 2 k_r that rigid magnets without iron lie on (the computed values
    sit on it by construction), and, when ``design`` gives them, the stated
    values (Table 1 of the paper for the fan) with their distance from that
    line: the finding the figure is for.

    A study along one option (the values of one ``--study``, in order) is a
    sequence and drawn as a line; a grid of several options is not, and is
    drawn as points only.

    Parameters
    ----------
    study : PassiveStudy
        From :func:`ambdesign.magnets.rings.study` (or the nominal design as one point);
        may hold no point with ring geometry (a spec of stated values only).
    design : Design, optional
        Draws the stated values of its bearings.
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
    # spec/variants.py joins the values of separate --study options with " / ": a grid, no sequence
    grid = any(" / " in p.label for p in study.points)
    xs: list[float] = []
    ys: list[float] = []
    labels: list[tuple[float, float, str, dict[str, Any]]] = []
    for i, name in enumerate(names):
        colour = COLORS[i % len(COLORS)]
        pts = [(p.label, b) for p in study.points for b in p.bearings if b.name == name]
        x = [b.axial_instability for _, b in pts]
        y = [b.radial_stiffness for _, b in pts]
        xs += x
        ys += y
        ax.plot(x, y, marker="o", color=colour, label=f"bearing {name} (rings)",
                linestyle="-" if len(pts) > 1 and not grid else "none")
        if study.parameters:  # a study: each point says which variant it is
            labels += [
                (xi, yi, label, {"fontsize": 7, "color": colour})
                for (label, _b), xi, yi in zip(pts, x, y, strict=True)
            ]
    stated = [] if design is None else [pb for pb in design.passive_bearings if pb.stated is not None]
    for k, pb in enumerate(stated):
        s = pb.stated
        assert s is not None
        i = names.index(pb.name) if pb.name in names else len(names) + k
        colour = COLORS[i % len(COLORS)]
        ax.plot([s.axial_instability], [s.radial_stiffness], marker="s", ms=8, mfc="none", mew=1.6,
                color=colour, linestyle="none", label=f"bearing {pb.name} stated")
        xs.append(s.axial_instability)
        ys.append(s.radial_stiffness)
        if s.axial_instability:
            off = (s.axial_instability - 2.0 * s.radial_stiffness) / abs(s.axial_instability)
            text = f"{pb.name} stated: k_p {off:+.0%} from 2 k_r"
            style = {"fontsize": 8, "color": colour}
            labels.insert(0, (s.axial_instability, s.radial_stiffness, text, style))
    if not xs:
        raise ValueError(
            "expected at least one bearing with ring geometry or stated values, instead received none"
        )
    x_lo, x_hi = _padded(xs)
    y_lo, y_hi = _padded(ys)
    line = np.linspace(min(x_lo, 2 * y_lo), max(x_hi, 2 * y_hi), 2)
    ax.plot(line, line / 2.0, color="0.5", linestyle=":", linewidth=1.0, label="Earnshaw $k_p = 2 k_r$")
    ax.set_xlabel("axial instability $k_p = dF_z/dz$ [N/m]")
    ax.set_ylabel("radial stiffness $k_r$ [N/m]")
    what = ", ".join(study.parameters) if study.parameters else "passive bearings"
    ax.set_title("\n".join(textwrap.wrap(f"radial stiffness vs axial instability: {what}", 70)))
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    from matplotlib.ticker import FuncFormatter

    thousands = FuncFormatter(lambda v, _pos: f"{v:,.0f}")
    ax.xaxis.set_major_formatter(thousands)
    ax.yaxis.set_major_formatter(thousands)
    ax.legend(loc="upper left", fontsize=8)
    place_labels(ax, labels)
    return fig


def _padded(values: list[float]) -> tuple[float, float]:
    """Axis limits around ``values`` with a 20 % margin (at least 5 % of the largest)."""
    lo, hi = min(values), max(values)
    pad = max(0.2 * (hi - lo), 0.05 * max(abs(lo), abs(hi)), 1e-12)
    return max(0.0, lo - pad) if lo >= 0 else lo - pad, hi + pad
