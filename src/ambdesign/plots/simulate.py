"""Lift-off (the paper's Figures 11-12) and dynamic stiffness (Figure 13) plots."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.plots.limits import ReferenceLimit
    from ambdesign.timedomain.disturbance import DisturbanceResult, SineDwellResult
    from ambdesign.timedomain.liftoff import LiftOffResult

_RPM = 60.0 / (2.0 * math.pi)


def _label(r: LiftOffResult) -> str:
    if r.sample_rate:
        return f"discrete {r.sample_rate / 1e3:g} kHz"
    return "continuous"


def plot_liftoff(
    result: LiftOffResult,
    *,
    ax: Sequence[Axes] | None = None,
    others: Sequence[LiftOffResult] = (),
    limits: Mapping[str, ReferenceLimit] | None = None,
) -> Figure:
    """Gap and coil current against time during lift-off.

    The current panel spans the currents drawn and the limits drawn (the
    negative coil current limit only when the current goes negative); the
    time the amplifier spends at the coil current limit is shaded (the
    result's ``saturation_intervals``) and its total, ``saturated_time``, given
    in the legend. A run that does
    not settle says so in the title. The legends sit beside the panels.

    Parameters
    ----------
    result : LiftOffResult
        The run drawn in full (gap, reference, current).
    ax : pair of Axes, optional
        (gap axes, current axes); a new two-panel figure when omitted.
    others : sequence of LiftOffResult
        Further runs (e.g. the continuous controller) drawn as thin lines.
    limits : mapping of gate id to ReferenceLimit, optional
        Limit lines to draw (:func:`ambdesign.plots.limits.reference_limits`:
        the paper's only on the paper's fan, or the spec's); none by default.

    Returns
    -------
    Figure
    """
    if ax is None:
        fig, axes = figure(nrows=2, ncols=1, sharex=True, figsize=(9.0, 5.6))
        ax_gap, ax_cur = axes[0], axes[1]
    else:
        ax_gap, ax_cur = ax[0], ax[1]
        fig, _ = figure(ax_gap)
    ax_gap.plot(result.time, result.gap_reference * 1e3, color=COLORS[7], lw=1.0, ls="--",
                label="reference (critically damped)")
    ax_gap.plot(result.time, result.gap * 1e3, color=COLORS[0], label=f"gap, {_label(result)}")
    ax_cur.plot(result.time, result.current, color=COLORS[0], label=f"current, {_label(result)}")
    for n, other in enumerate(others):
        c = COLORS[(n + 1) % len(COLORS)]
        ax_gap.plot(other.time, other.gap * 1e3, color=c, lw=1.2, ls="--", label=f"gap, {_label(other)}")
        ax_cur.plot(other.time, other.current, color=c, lw=1.2, ls="--",
                    label=f"current, {_label(other)}")
    band = result.settling_band * abs(result.touchdown_gap - result.nominal_gap) * 1e3
    g0 = result.nominal_gap * 1e3
    ax_gap.axhspan(g0 - band, g0 + band, color=COLORS[2], alpha=0.15, lw=0,
                   label=f"settling band ±{result.settling_band:.0%}")
    if math.isfinite(result.settling_time):
        ax_gap.axvline(result.settling_time, color=COLORS[2], lw=1.0, ls=":",
                       label=f"settled {result.settling_time * 1e3:.0f} ms")
    limits = limits or {}
    if "liftoff-settling" in limits:
        lim_t = limits["liftoff-settling"]
        ax_gap.axvline(lim_t.value, color=COLORS[4], lw=1.2, ls="-.", label=lim_t.label)
    ax_gap.set_ylabel("actuator gap [mm]")
    title = (f"lift-off from the {result.stop_side} stop "
             f"({result.touchdown_gap * 1e3:g} mm to {g0:g} mm)")
    settled = math.isfinite(result.settling_time)
    if not settled:
        title += f"\nnot settled within the {float(result.time[-1]):.2g} s simulated"
    ax_gap.set_title(title, color="black" if settled else "#b2182b")
    beside = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0, "fontsize": 8}
    ax_gap.legend(**beside)
    lim = result.current_limit
    drawn = [result.current, *(o.current for o in others)]
    ax_cur.axhline(lim, color=COLORS[7], lw=0.8, ls=":", label=f"coil current limit ±{lim:g} A")
    levels = [lim]
    if min(float(c.min()) for c in drawn) < 0:  # the negative limit only where the current goes
        ax_cur.axhline(-lim, color=COLORS[7], lw=0.8, ls=":")
        levels.append(-lim)
    for gid, colour in (("liftoff-peak-current", COLORS[4]), ("liftoff-steady-current", COLORS[3])):
        if gid in limits:
            ax_cur.axhline(limits[gid].value, color=colour, lw=1.2, ls="-.", label=limits[gid].label)
            levels.append(limits[gid].value)
    if result.saturation_intervals:
        total = result.saturated_time
        for k, (a, b) in enumerate(result.saturation_intervals):
            ax_cur.axvspan(a, b, color="#b2182b", alpha=0.12, lw=0,
                           label=f"at the limit {total * 1e3:,.0f} ms\n(command beyond ±{lim:g} A)"
                           if k == 0 else None)
    lo = min(0.0, *levels, *(float(c.min()) for c in drawn))
    hi = max(*levels, *(float(c.max()) for c in drawn))
    pad = 0.06 * (hi - lo)
    ax_cur.set_ylim(lo - pad, hi + pad)
    ax_cur.set_xlim(float(result.time[0]), float(result.time[-1]))
    ax_cur.set_xlabel("time [s]")
    ax_cur.set_ylabel("coil current [A]")
    ax_cur.legend(**beside)
    return fig


def plot_stiffness(
    result: DisturbanceResult,
    *,
    ax: Axes | None = None,
    dwell: SineDwellResult | None = None,
    limits: Mapping[str, ReferenceLimit] | None = None,
) -> Figure:
    """Dynamic axial stiffness against frequency (the paper's Figure 13).

    Parameters
    ----------
    result : DisturbanceResult
    ax : Axes, optional
    dwell : SineDwellResult, optional
        Sine-dwell points of the time simulation, drawn as markers.
    limits : mapping of gate id to ReferenceLimit, optional
        The ``static-stiffness`` limit line, when given (see :func:`plot_liftoff`).

    Returns
    -------
    Figure
    """
    fig, a = figure(ax)
    speeds = ", ".join(f"{w * _RPM:,.0f}" for w in result.speeds)
    a.loglog(result.frequency, result.stiffness, color=COLORS[0],
             label=f"design plant, {speeds} rpm (identical: no gyroscopic coupling)")
    a.loglog(result.frequency, result.stiffness_simulated, color=COLORS[1], lw=1.0, ls="--",
             label="simulated plant at its operating point")
    if dwell is not None:
        a.loglog(dwell.frequency, dwell.stiffness_time, ls="none", marker="o", mfc="none",
                 color=COLORS[1], label="sine dwell (nonlinear time simulation)")
    if limits and "static-stiffness" in limits:
        a.axhline(limits["static-stiffness"].value, color=COLORS[7], lw=1.0, ls="-.",
                  label=limits["static-stiffness"].label)
    a.plot([result.static_frequency], [result.static_stiffness], ls="none", marker="s",
           color=COLORS[2], label=f"{result.static_frequency:g} Hz: {result.static_stiffness:.3g} N/m")
    a.plot([result.minimum_frequency], [result.minimum_stiffness], ls="none", marker="v",
           color=COLORS[3],
           label=f"minimum {result.minimum_stiffness:.3g} N/m at {result.minimum_frequency:.3g} Hz")
    a.set_xlabel("frequency [Hz]")
    a.set_ylabel("dynamic axial stiffness |k| [N/m]")
    a.set_title("disturbance rejection: dynamic stiffness |F / z|\n(force injected as current x k_i)")
    a.legend(loc="upper center", fontsize=8)
    return fig
