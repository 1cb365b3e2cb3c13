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


#: damping ratio below which a branch grows at that speed (the tolerance of ``Campbell.stable``)
GROWING = -1e-12

#: the colour and words of a rotor that diverges (shared by every rotor figure)
UNSTABLE_COLOUR = "#b2182b"


def _number(x: float | None) -> float | None:
    """``x`` when it is a finite number, else None (a missing quantity may be None or nan)."""
    return None if x is None or not math.isfinite(x) else float(x)


def _style(direction: str) -> str:
    return {"forward": "-", "backward": "--"}.get(direction, ":")


def _growing_speeds(result: Campbell) -> Any:
    """Mask of the speeds at which some branch grows (damping ratio below :data:`GROWING`)."""
    import numpy as np

    grow = np.zeros(result.speed.shape, bool)
    for b in result.branches:
        grow |= b.damping_ratio < GROWING
    return grow


def _unstable_title(result: Campbell) -> str:
    """The second title line of an unstable rotor's diagram: which modes grow, over which speeds."""
    grow = _growing_speeds(result)
    kinds = sorted({b.mode_type for b in result.branches if (b.damping_ratio < GROWING).any()})
    what = f"{' and '.join(kinds)} mode{'s grow' if len(kinds) > 1 else ' grows'}" if kinds else "diverges"
    idx = grow.nonzero()[0]
    if grow.all():
        where = " at every speed"
    elif idx.size:
        where = f" at {result.speed[idx[0]] * RPM:,.0f}-{result.speed[idx[-1]] * RPM:,.0f} rpm"
    else:
        where = ""
    crit = "" if result.critical_speeds else "; no critical speeds"
    return f"UNSTABLE (static-stability): {what}{where}{crit}"


def _coinciding_pairs(result: Campbell, rtol: float = 0.01) -> dict[str, str]:
    """Forward and backward branches of one mode type within ``rtol`` of each other at every speed.

    Drawn on top of each other, the backward (dashed) one would be hidden under
    the forward (solid) one and its legend entry would name a curve nobody can
    see; the pair gets one entry instead, by branch name.
    """
    import numpy as np

    out: dict[str, str] = {}
    for fwd in result.branches:
        if fwd.direction != "forward":
            continue
        for bwd in result.branches:
            if bwd.direction == "backward" and bwd.mode_type == fwd.mode_type:
                scale = np.maximum(np.abs(fwd.frequency), np.finfo(float).tiny)
                if np.all(np.abs(fwd.frequency - bwd.frequency) <= rtol * scale):
                    text = f"{fwd.mode_type} forward and backward (within {rtol:.0%})"
                    out[fwd.name] = out[bwd.name] = text
    return out


def plot_campbell(result: Campbell, *, ax: Axes | None = None) -> Figure:
    """Campbell diagram: whirl branches, excitation lines, critical speeds marked and labelled.

    Line style says the whirl direction (forward solid, backward dashed,
    divergent dotted: a mode whose eigenvalue is real at the lowest speed, of
    a statically unstable rotor). Without overlays the colour says the mode
    type, and every stretch of a branch that grows at its speed (damping
    ratio < 0) is drawn under a wide red band; the title says when the rotor
    is unstable. With overlays (other tilting stiffnesses, the paper's
    Figure 4) the colour says the stiffness: each one's tilt (conical)
    branches and crossings are drawn, nested from wide to narrow so that
    coinciding branches all stay visible, and the design's translation
    branches once in grey. The legend lists only what is drawn, with the
    line styles drawn.
    """
    import numpy as np
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig, ax = figure(ax)
    speed = result.speed * RPM
    top = 0.0
    handles: list[Any] = []
    overlay = bool(result.overlays)
    tilt_types = ("tilt", "conical")
    marks: list[tuple[float, float, str, str]] = []  # x, y, label, colour
    if not overlay:
        grow_drawn = False
        seen: set[tuple[str, str]] = set()
        pairs = _coinciding_pairs(result)
        for b in result.branches:
            colour = COLORS[1] if b.mode_type.split()[0] in tilt_types else COLORS[0]
            f = b.frequency * RPM
            grow = b.damping_ratio < GROWING
            if grow.any():  # under the branch, so the branch's own style stays readable
                # one speed step either side, so that the band runs on where tracking passes the
                # growing eigenvalue from one branch of a pair to its twin at the same frequency
                band = grow | np.r_[grow[1:], False] | np.r_[False, grow[:-1]]
                ax.plot(speed, np.where(band, f, np.nan), color=UNSTABLE_COLOUR, lw=6, alpha=0.3,
                        solid_capstyle="butt", zorder=1)
                grow_drawn = True
            (line,) = ax.plot(speed, f, _style(b.direction), color=colour, zorder=2)
            top = max(top, float(f.max()))
            if b.direction == "divergent":  # a pair (growing and decaying) on one frequency: one entry
                key = (b.mode_type, "divergent")
                if key not in seen:
                    seen.add(key)
                    line.set_label(f"{b.mode_type} divergent pair (real at 0 rpm)")
                    handles.append(line)
            elif b.name in pairs:  # forward and backward on one frequency: one entry says both
                if b.direction == "forward":
                    line.set_label(pairs[b.name])
                    handles.append(line)
            else:
                line.set_label(b.name)
                handles.append(line)
        if grow_drawn:
            handles.append(Line2D([], [], color=UNSTABLE_COLOUR, lw=6, alpha=0.3, solid_capstyle="butt",
                                  label="growing at that speed (damping < 0)"))
        marks += [
            (c.speed * RPM, c.harmonic * c.speed * RPM, c.direction, "black") for c in result.critical_speeds
        ]
    else:
        styles: set[str] = set()
        for b in result.branches:
            if b.mode_type.split()[0] in tilt_types:
                continue
            ax.plot(speed, b.frequency * RPM, _style(b.direction), color="0.55", lw=1.2)
            styles.add(b.direction)
            top = max(top, float(b.frequency.max() * RPM))
        names = sorted({b.mode_type for b in result.branches if b.mode_type.split()[0] not in tilt_types})
        handles.append(Patch(color="0.55", label=f"{'/'.join(names) or 'translation'}, "
                             f"k_t = {result.tilt_stiffness:.4g} N m/rad"))
        marks += [
            (c.speed * RPM, c.harmonic * c.speed * RPM, c.direction, "0.4")
            for c in result.critical_speeds
            if c.mode_type.split()[0] not in tilt_types
        ]
        n = len(result.overlays)
        for i, diag in enumerate(result.overlays):
            colour = COLORS[(i + 1) % len(COLORS)]
            width = 1.4 + 1.8 * (n - 1 - i)  # the first widest, drawn first: coinciding curves all show
            kinds = set()
            for b in diag.branches:
                if b.mode_type.split()[0] not in tilt_types:
                    continue
                ax.plot(speed, b.frequency * RPM, _style(b.direction), color=colour, lw=width,
                        zorder=2 + i, solid_capstyle="butt", dash_capstyle="round")
                styles.add(b.direction)
                kinds.add(b.mode_type)
                top = max(top, float(b.frequency.max() * RPM))
            state = "" if diag.stable else " (unstable)"
            handles.append(Patch(color=colour, label=f"{'/'.join(sorted(kinds)) or 'tilt'}, "
                                 f"k_t = {diag.tilt_stiffness:.4g} N m/rad{state}"))
            marks += [
                (c.speed * RPM, c.harmonic * c.speed * RPM, c.direction, colour)
                for c in diag.critical_speeds
                if c.mode_type.split()[0] in tilt_types
            ]
        words = {"forward": "forward whirl", "backward": "backward whirl",
                 "divergent": "divergent (real at 0 rpm)"}
        handles += [Line2D([], [], color="black", lw=1.2, ls=_style(k), label=words[k])
                    for k in ("forward", "backward", "divergent") if k in styles]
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
    z_mark = 5 + len(result.overlays)  # above every overlaid curve
    for x, y, dirs, colour in merged.values():
        ax.plot([x], [y], "o", ms=6, mfc="white", mec=colour, mew=1.5, zorder=z_mark)
        labels.append((x, y, f"{x:,.0f} rpm {'+'.join(dirs)}", {
            "fontsize": 8, "color": colour, "zorder": z_mark + 1,
            "bbox": {"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
        }))
    ax.set_xlim(speed[0], speed[-1])
    ax.set_ylim(0, max(top, speed[-1] * max(result.harmonics)) * 1.05)
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel("whirl frequency [rpm]")
    sec = ax.secondary_yaxis("right", functions=(_rpm_to_hz, _hz_to_rpm))
    sec.set_ylabel("whirl frequency [Hz]")
    title = f"Campbell diagram ({result.assembly} rotor model)"
    if not result.stable:
        ax.set_title(f"{title}\n{_unstable_title(result)}", color=UNSTABLE_COLOUR, fontsize=10)
    else:
        ax.set_title(title)
    handles.append(Patch(color="0.5", alpha=0.08 * 2, lw=0, label="operating range"))  # the shading
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    # critical-speed labels inside the axes, clear of each other, the legend and the 1x lines
    excitation = tuple(ln for ln in ax.get_lines() if str(ln.get_label()).endswith("x excitation"))
    place_labels(ax, labels, avoid=excitation)
    return fig


def plot_unbalance(result: UnbalanceResponse, *, ax: Axes | None = None) -> Figure:
    """Steady unbalance amplitude at each plane against speed, with the limit and transient bands.

    Only curves with data are drawn (and listed): a statically unstable rotor
    has no steady response, and the axes say so instead; the translation of
    O is not drawn twice when a bearing plane lies at O (it is that plane's
    curve, and its label says so).
    """
    import numpy as np

    fig, ax = figure(ax)
    speed = result.speed * RPM
    drawn: list[Any] = []
    radial = np.asarray(result.radial, dtype=float) * UM
    radial_at = ""
    for i, name in enumerate(result.plane_names):
        z = result.plane_z[i]
        y = np.asarray(result.displacement[:, i], dtype=float) * UM
        shown = np.isfinite(y) & (y > 0)
        if not shown.any():
            continue
        same = bool(np.array_equal(np.isfinite(radial), np.isfinite(y))
                    and np.allclose(y[shown], radial[shown], rtol=1e-9, atol=0))
        label = f"plane {name} (z = {z * 1e3:.3g} mm)"
        if same and not radial_at:
            radial_at = name
            label = f"plane {name} (z = {z * 1e3:.3g} mm: the translation of O)"
        ax.semilogy(speed, y, color=COLORS[i % len(COLORS)], label=label)
        drawn.append(y[shown])
    if not radial_at and (np.isfinite(radial) & (radial > 0)).any():
        ax.semilogy(speed, radial, ":", color="0.3", label="translation of O")
    limit = result.limit * UM
    _limit_lines(ax, result.plane_names, result.plane_limits, result.limit, "limit")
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
    worst, worst_speed = _number(result.worst), _number(result.worst_speed)
    if drawn and worst is not None and worst_speed is not None:
        ax.plot([worst_speed * RPM], [worst * UM], "o", mfc="white", mec="black", zorder=5)
        ax.annotate(
            f"{worst * UM:,.0f} um",
            (worst_speed * RPM, worst * UM),
            xytext=(-8, 8),
            textcoords="offset points",
            fontsize=8,
            ha="right",
        )
    if drawn:
        data = np.concatenate(drawn)
        lo = max(float(data.min()), limit * 1e-3)
        hi = max(float(data.max()), limit, *(x * UM for x in result.plane_limits)) * 2
    else:  # nothing but the limit to show: a decade either side of it
        lo, hi = limit / 10, limit * 10
    ax.set_yscale("log")
    ax.set_ylim(lo, hi)
    ax.set_xlim(speed[0], speed[-1])
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel("unbalance response amplitude [um]")
    ax.set_title("Steady unbalance response")
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    if not drawn:
        _no_data_text(ax, "statically unstable (see static-stability):\nno steady unbalance response"
                      if not result.stable else "no finite response at any speed")
    return fig


def _no_data_text(ax: Axes, text: str) -> None:
    """The statement that replaces the curves of a figure with nothing to draw."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=11,
            color=UNSTABLE_COLOUR)


def _limit_lines(
    ax: Axes, names: tuple[str, ...], limits: tuple[float, ...], limit: float, what: str
) -> None:
    """One dashed line at the limit shared by every clearance plane, or one per plane in its colour."""
    if len(set(limits)) <= 1:
        ax.axhline(limit * UM, color="black", lw=1.2, ls="--", label=f"{what} {limit * UM:,.0f} um")
        return
    for i, (name, lim) in enumerate(zip(names, limits, strict=True)):
        label = f"{what} {name} {lim * UM:,.0f} um"
        ax.axhline(lim * UM, color=COLORS[i % len(COLORS)], lw=1.2, ls="--", label=label)


def plot_runup(result: RunUp, *, ax: Axes | None = None) -> Figure:
    """Run-up envelope at each plane against time, speed on a second axis, limit and peak marked.

    Without a history (a statically unstable rotor, or a spec without an
    acceleration) the axes span the planned ramp, rated speed / acceleration
    (or 1 s without one), show the limits and say why there is no curve.
    """
    fig, ax = figure(ax)
    t = result.time
    for i, name in enumerate(result.plane_names):
        if t.size:
            ax.plot(t, result.displacement[:, i] * UM, color=COLORS[i % len(COLORS)], label=f"plane {name}")
    _limit_lines(ax, result.plane_names, tuple(result.plane_limits), result.limit, "run-up limit")
    if result.vibration_limit != result.limit:
        ax.axhline(
            result.vibration_limit * UM,
            color="0.3",
            lw=1.0,
            ls=":",
            label=f"steady limit {result.vibration_limit * UM:,.0f} um",
        )
    peak = _number(result.peak_displacement) if t.size else None
    sp = None
    if t.size:
        # the binding plane's peak (the plane whose peak is the largest fraction of its limit)
        col = result.plane_names.index(result.peak_plane) if result.peak_plane in result.plane_names else None
        k = int((result.displacement.max(axis=1) if col is None else result.displacement[:, col]).argmax())
        if peak is not None:
            ax.plot([t[k]], [peak * UM], "o", mfc="white", mec="black", zorder=5)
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
    else:
        duration = _number(result.duration)
        ax.set_xlim(0, duration if duration is not None and duration > 0 else 1.0)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_ylim(0, max(peak or 0.0, result.limit, *result.plane_limits) * UM * 1.15)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("radial displacement envelope [um]")
    acc = (
        "no acceleration in the spec"
        if result.acceleration is None
        else f"{result.acceleration:,.4g} rad/s^2"
    )
    ax.set_title(f"Run-up 0 to {result.rated_speed * RPM:,.0f} rpm at {acc}")
    if t.size and peak is not None and sp is not None:
        # the peak's label clear of the limit lines and, where it can be, of every curve
        limits = tuple(ln for ln in ax.get_lines() if "limit" in str(ln.get_label()))
        curves = tuple(ln for ln in [*ax.get_lines(), *sp.get_lines()] if ln not in limits)
        over = " (over the limit)" if peak > result.limit else ""
        place_labels(
            ax,
            [(float(t[k]), peak * UM,
              f"peak {peak * UM:,.0f} um{over}\nat {result.peak_speed * RPM:,.0f} rpm",
              {"fontsize": 8, "color": UNSTABLE_COLOUR if over else "black"})],
            avoid=limits,
            prefer_clear=curves,
        )
    if not t.size:
        why = ("statically unstable (see static-stability):\nno run-up peak, no minimum acceleration"
               if not result.stable else "no acceleration in the spec: no run-up simulated")
        _no_data_text(ax, why)
    return fig
