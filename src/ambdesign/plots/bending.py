"""Bending figures: the first bending mode shapes, and the Campbell diagram of the beam model.

Heights in mm, speeds and whirl frequencies in rpm (as :mod:`ambdesign.plots.rotor`).
Each function draws one :class:`ambdesign.rotor.bending.Bending` and returns the
Figure; a result that was not computed draws its reason instead of data.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.rotor.bending import Bending

RPM = 60.0 / (2.0 * math.pi)
MM = 1e3


def _no_data(ax: Axes, reason: str) -> None:
    ax.text(
        0.5,
        0.5,
        f"No bending analysis: {reason}.",
        ha="center",
        va="center",
        wrap=True,
        transform=ax.transAxes,
    )
    ax.set_xticks([])
    ax.set_yticks([])


def _planes(ax: Axes, result: Bending) -> None:
    """Bearing planes as dotted verticals with their names, disks as squares on the axis."""
    for i, s in enumerate(sorted(result.supports, key=lambda s: s.z)):
        ax.axvline(s.z * MM, color="0.4", ls=":", lw=1.0)
        ax.annotate(
            s.name,
            (s.z * MM, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, -2 - 10 * (i % 2)),
            textcoords="offset points",
            ha="left",
            va="top",
            fontsize=8,
            color="0.3",
        )


def plot_bending_modes(result: Bending, *, ax: Axes | None = None) -> Figure:
    """Shapes u(z) of the first bending modes at rest on the bearings (largest |u| = 1).

    Bearing planes are dotted, the disks drawn as squares where they sit; the
    legend gives each mode's frequency.
    """
    fig, ax = figure(ax)
    if result.reason is not None:
        _no_data(ax, result.reason)
        return fig
    z = result.z * MM
    for i, (u, w) in enumerate(zip(result.shapes, result.shape_frequencies, strict=True)):
        ax.plot(
            z,
            u,
            color=COLORS[i % len(COLORS)],
            label=f"bending {i + 1}: {w * RPM:,.0f} rpm ({w / (2 * math.pi):,.0f} Hz)",
        )
    ax.axhline(0.0, color="black", lw=0.8)
    for k, d in enumerate(result.disk_z):
        ax.plot(
            [d * MM], [0.0], "s", ms=7, mfc="white", mec="black", zorder=5, label="disk" if k == 0 else None
        )
    _planes(ax, result)
    ax.set_xlim(z[0], z[-1])
    ax.set_ylim(-1.15, 1.25)
    ax.set_xlabel("height above O [mm]")
    ax.set_ylabel("radial displacement (normalised)")
    ax.set_title(f"First bending modes at rest, on the bearings ({result.elements} Timoshenko elements)")
    ax.legend(loc="lower left", fontsize=8)
    return fig


def plot_campbell_bending(result: Bending, *, ax: Axes | None = None) -> Figure:
    """Campbell diagram of the beam model: rigid-body and bending whirl, the 1x line, critical speeds.

    Forward whirl solid, backward dashed; the rigid-body branches grey, each
    bending mode its own colour. The speed axis runs past the first bending
    critical speed (circled, with its separation margin); the operating
    range is shaded.
    """
    fig, ax = figure(ax)
    if result.reason is not None:
        _no_data(ax, result.reason)
        return fig
    speed = result.speed * RPM
    for f in result.rigid_forward:
        ax.plot(speed, f * RPM, "-", color="0.6", lw=1.2)
    for f in result.rigid_backward:
        ax.plot(speed, f * RPM, "--", color="0.6", lw=1.2)
    ax.plot([], [], "-", color="0.6", lw=1.2, label="rigid-body whirl")
    top = float(speed[-1]) * 1.1
    if result.forward.size:
        top = max(top, float(np.max(result.forward[0])) * RPM * 1.1)
    for i, (fw, bw) in enumerate(zip(result.forward, result.backward, strict=False)):
        if float(np.min(bw)) * RPM > top:
            continue  # above the drawn range (listed in the report's table)
        c = COLORS[i % len(COLORS)]
        ax.plot(speed, fw * RPM, "-", color=c, label=f"bending {i + 1} forward")
        ax.plot(speed, bw * RPM, "--", color=c, label=f"bending {i + 1} backward")
    ax.plot(speed, speed, color="black", lw=1.0, label="1x excitation")
    ax.axvspan(0.0, result.max_speed * RPM, color="0.5", alpha=0.08, lw=0, label="operating range")
    first = result.first
    if first is not None:
        x = first.speed * RPM
        ax.plot([x], [x], "o", ms=7, mfc="white", mec="black", mew=1.5, zorder=5)
        ax.annotate(
            f"{first.name} critical {x:,.0f} rpm\n"
            f"margin {first.margin:+.0%} (API 617: {first.required_margin:.0%})",
            (x, x),
            xytext=(-8, 8),
            textcoords="offset points",
            ha="right",
            va="bottom",
            fontsize=8,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.85},
        )
    ax.set_xlim(speed[0], speed[-1])
    ax.set_ylim(0.0, top)
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel("whirl frequency [rpm]")
    ax.set_title("Campbell diagram of the beam model")
    ax.legend(loc="best", fontsize=8)
    return fig
