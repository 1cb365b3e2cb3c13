"""Rotor-dynamics figures: Campbell diagram, unbalance response, run-up envelope.

Speeds and whirl frequencies in rpm (the paper's Figure 4 draws both in
rpm, so the 1x line is the diagonal), amplitudes in micrometres. Each
function draws one result and returns the Figure; nothing is saved here.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from ambdesign.plots.style import COLORS, figure, place_labels

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.rotor.campbell import Campbell
    from ambdesign.rotor.runup import RunUp
    from ambdesign.rotor.unbalance import UnbalanceResponse

RPM = 60.0 / (2.0 * math.pi)
UM = 1e6


def _rpm_to_hz(r: Any) -> Any:
    return r / 60.0


def _hz_to_rpm(f: Any) -> Any:
    return f * 60.0


def _shade_operating(ax: Axes, lo: float, hi: float) -> None:
    ax.axvspan(lo * RPM, hi * RPM, color="0.5", alpha=0.08, lw=0, label="operating range")


def plot_campbell(result: Campbell, *, ax: Axes | None = None) -> Figure:
    """Campbell diagram: whirl branches, excitation lines, critical speeds marked and labelled.

    Forward branches solid, backward dashed. Without overlays the colour says
    the mode type; with overlays (other tilting stiffnesses, the paper's
    Figure 4) each stiffness has its own colour, its tilt (conical) branches
    and crossings are drawn, and the design's translation branches once in grey.
    """
    from matplotlib.lines import Line2D

    fig, ax = figure(ax)
    speed = result.speed * RPM
    top = 0.0
    handles: list[Any] = []
    overlay = bool(result.overlays)
    tilt_types = ("tilt", "conical")
    marks: list[tuple[float, float, str, str]] = []  # x, y, label, colour
    if not overlay:
        for b in result.branches:
            colour = COLORS[1] if b.mode_type.split()[0] in tilt_types else COLORS[0]
            style = {"forward": "-", "backward": "--"}.get(b.direction, ":")
            (line,) = ax.plot(speed, b.frequency * RPM, style, color=colour, label=b.name)
            handles.append(line)
            top = max(top, float(b.frequency.max() * RPM))
        marks += [
            (c.speed * RPM, c.harmonic * c.speed * RPM, c.direction, "black") for c in result.critical_speeds
        ]
    else:
        for b in result.branches:
            if b.mode_type.split()[0] in tilt_types:
                continue
            style = {"forward": "-", "backward": "--"}.get(b.direction, ":")
            ax.plot(speed, b.frequency * RPM, style, color="0.55", lw=1.2)
            top = max(top, float(b.frequency.max() * RPM))
        handles.append(
            Line2D([], [], color="0.55", lw=1.2, label=f"translation (k_t = {result.tilt_stiffness:.4g})")
        )
        marks += [
            (c.speed * RPM, c.harmonic * c.speed * RPM, c.direction, "0.4")
            for c in result.critical_speeds
            if c.mode_type.split()[0] not in tilt_types
        ]
        for i, diag in enumerate(result.overlays):
            colour = COLORS[(i + 1) % len(COLORS)]
            for b in diag.branches:
                if b.mode_type.split()[0] not in tilt_types:
                    continue
                style = {"forward": "-", "backward": "--"}.get(b.direction, ":")
                ax.plot(speed, b.frequency * RPM, style, color=colour)
                top = max(top, float(b.frequency.max() * RPM))
            handles.append(
                Line2D([], [], color=colour, label=f"tilt, k_t = {diag.tilt_stiffness:.4g} N m/rad")
            )
            marks += [
                (c.speed * RPM, c.harmonic * c.speed * RPM, c.direction, colour)
                for c in diag.critical_speeds
                if c.mode_type.split()[0] in tilt_types
            ]
        handles.append(Line2D([], [], color="black", ls="-", label="forward whirl"))
        handles.append(Line2D([], [], color="black", ls="--", label="backward whirl"))
    for h in result.harmonics:
        (line,) = ax.plot(speed, h * speed, color="black", lw=1.0, label=f"{h:g}x excitation")
        handles.append(line)
    _shade_operating(ax, *result.operating_range)
    merged: dict[tuple[int, int], list[Any]] = {}
    for x, y, direction, colour in marks:
        merged.setdefault((round(x), round(y)), [x, y, [], colour])[2].append(
            direction[0:3].replace("for", "fwd").replace("bac", "bwd")
        )
    labels = []
    for x, y, dirs, colour in merged.values():
        ax.plot([x], [y], "o", ms=6, mfc="white", mec=colour, mew=1.5, zorder=5)
        labels.append((x, y, f"{x:,.0f} rpm {'+'.join(dirs)}", {
            "fontsize": 8, "color": colour, "zorder": 6,
            "bbox": {"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
        }))
    ax.set_xlim(speed[0], speed[-1])
    ax.set_ylim(0, max(top, speed[-1] * max(result.harmonics)) * 1.05)
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel("whirl frequency [rpm]")
    sec = ax.secondary_yaxis("right", functions=(_rpm_to_hz, _hz_to_rpm))
    sec.set_ylabel("whirl frequency [Hz]")
    ax.set_title(f"Campbell diagram ({result.assembly} rotor model)")
    from matplotlib.patches import Patch

    handles.append(Patch(color="0.5", alpha=0.08 * 2, lw=0, label="operating range"))  # the shading
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    # critical-speed labels inside the axes, clear of each other, the legend and the 1x lines
    excitation = tuple(ln for ln in ax.get_lines() if str(ln.get_label()).endswith("x excitation"))
    place_labels(ax, labels, avoid=excitation)
    return fig


def plot_unbalance(result: UnbalanceResponse, *, ax: Axes | None = None) -> Figure:
    """Steady unbalance amplitude at each plane against speed, with the limit and transient bands."""
    fig, ax = figure(ax)
    speed = result.speed * RPM
    for i, name in enumerate(result.plane_names):
        z = result.plane_z[i]
        ax.semilogy(
            speed,
            result.displacement[:, i] * UM,
            color=COLORS[i % len(COLORS)],
            label=f"plane {name} (z = {z * 1e3:.3g} mm)",
        )
    ax.semilogy(speed, result.radial * UM, ":", color="0.3", label="translation of O")
    ax.axhline(result.limit * UM, color="black", lw=1.2, ls="--", label=f"limit {result.limit * UM:,.0f} um")
    for k, (a, b) in enumerate(result.excluded):
        ax.axvspan(
            a * RPM,
            b * RPM,
            color=COLORS[4],
            alpha=0.15,
            lw=0,
            label="transient resonance (run-up gate)" if k == 0 else None,
        )
    ax.axvline(result.rated_speed * RPM, color="0.4", lw=0.8)
    ax.annotate(
        "rated",
        (result.rated_speed * RPM, 1),
        xycoords=("data", "axes fraction"),
        xytext=(3, -12),
        textcoords="offset points",
        fontsize=8,
        color="0.3",
    )
    if result.stable:
        ax.plot([result.worst_speed * RPM], [result.worst * UM], "o", mfc="white", mec="black", zorder=5)
        ax.annotate(
            f"{result.worst * UM:,.0f} um",
            (result.worst_speed * RPM, result.worst * UM),
            xytext=(-8, 8),
            textcoords="offset points",
            fontsize=8,
            ha="right",
        )
    finite = result.displacement[result.displacement < math.inf]
    lo = max(float(finite[finite > 0].min()) * UM if finite.size else 1e-3, result.limit * UM * 1e-3)
    hi = max(float(finite.max()) * UM if finite.size else 1.0, result.limit * UM) * 2
    ax.set_ylim(lo, hi)
    ax.set_xlim(speed[0], speed[-1])
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel("unbalance response amplitude [um]")
    ax.set_title("Steady unbalance response")
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    if not result.stable:
        _unstable_text(ax, "no steady unbalance response")
    return fig


def _unstable_text(ax: Axes, what: str) -> None:
    """The statement that replaces the curves of a statically unstable rotor."""
    ax.text(
        0.5,
        0.5,
        f"rotor unstable (see static-stability):\n{what}",
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=11,
        color="#b2182b",
    )


def plot_runup(result: RunUp, *, ax: Axes | None = None) -> Figure:
    """Run-up envelope at each plane against time, speed on a second axis, limit and peak marked."""
    fig, ax = figure(ax)
    t = result.time
    for i, name in enumerate(result.plane_names):
        ax.plot(t, result.displacement[:, i] * UM, color=COLORS[i % len(COLORS)], label=f"plane {name}")
    ax.axhline(
        result.limit * UM, color="black", lw=1.2, ls="--", label=f"run-up limit {result.limit * UM:,.0f} um"
    )
    if result.vibration_limit != result.limit:
        ax.axhline(
            result.vibration_limit * UM,
            color="0.3",
            lw=1.0,
            ls=":",
            label=f"steady limit {result.vibration_limit * UM:,.0f} um",
        )
    if t.size:
        k = int(result.displacement.max(axis=1).argmax())
        ax.plot([t[k]], [result.peak_displacement * UM], "o", mfc="white", mec="black", zorder=5)
        ax.set_xlim(0, float(t[-1]))
        sp = ax.twinx()
        sp.plot(t, result.speed * RPM, color="0.45", lw=1.0, ls="-.", label="spin speed")
        sp.set_ylabel("spin speed [rpm]", color="0.35")
        sp.set_ylim(0, result.rated_speed * RPM * 1.1)
        sp.spines["top"].set_visible(False)
        sp.grid(False)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = sp.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_ylim(0, max(result.peak_displacement if t.size else 0.0, result.limit) * UM * 1.15)
    if not t.size:
        ax.set_xlim(0, 1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("radial displacement envelope [um]")
    acc = (
        "no acceleration in the spec"
        if result.acceleration is None
        else f"{result.acceleration:,.4g} rad/s^2"
    )
    ax.set_title(f"Run-up 0 to {result.rated_speed * RPM:,.0f} rpm at {acc}")
    if t.size:
        # the peak's label clear of the limit lines and, where it can be, of every curve
        limits = tuple(ln for ln in ax.get_lines() if "limit" in str(ln.get_label()))
        curves = tuple(ln for ln in [*ax.get_lines(), *sp.get_lines()] if ln not in limits)
        place_labels(
            ax,
            [(float(t[k]), result.peak_displacement * UM,
              f"peak {result.peak_displacement * UM:,.0f} um\nat {result.peak_speed * RPM:,.0f} rpm",
              {"fontsize": 8})],
            avoid=limits,
            prefer_clear=curves,
        )
    if not result.stable:
        _unstable_text(ax, "no run-up peak, no minimum acceleration")
    return fig
