"""Controller figures: the loop (Bode magnitudes and phase), Figure 9 (robust stability)
and Figure 8 (measured response against the fit)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ambdesign.control.fitting import FitResult
    from ambdesign.control.ltr import LtrDesign
    from ambdesign.control.robust import Sweep


def plot_loop(design: LtrDesign, *, sampled: Any = None, ax: Any = None) -> Figure:
    """Open-loop ``|L|``, target ``|G_KF|``, ``|S|``, ``|T|`` and the phase of ``L``.

    Parameters
    ----------
    design : LtrDesign or GivenDesign
        (no target loop for a given controller).
    sampled : SampledLoop, optional
        Adds the sampled loop ``L(e^{j w T})`` (delay and ZOH included) up to Nyquist.
    ax : array of two Axes, optional
        Magnitude and phase axes.

    Returns
    -------
    Figure
    """
    fig, axes = figure(ax, nrows=2, ncols=1, sharex=True) if ax is None else figure(ax[0])
    if ax is not None:
        axes = ax
    mag, ph = axes[0], axes[1]
    f = design.frequency
    L = design.loop
    S = 1 / (1 + L)
    db = lambda x: 20 * np.log10(np.abs(x))  # noqa: E731
    mag.semilogx(f, db(L), color=COLORS[0], label="loop L = G K")
    target = getattr(design, "target_loop", None)
    if target is not None:
        mag.semilogx(f, db(target), "--", color=COLORS[0], lw=1.0, label="target G_KF")
    if sampled is not None and sampled.frequency.size:
        mag.semilogx(sampled.frequency, db(sampled.response), color=COLORS[3], lw=1.0,
                     label=f"sampled L, {sampled.sample_rate / 1e3:g} kHz, delay {sampled.delay}")
        mag.semilogx(sampled.frequency, db(1 / (1 + sampled.response)), "--", color=COLORS[1],
                     lw=1.0, label="sampled S")
    mag.semilogx(f, db(S), color=COLORS[1], label="sensitivity S")
    mag.semilogx(f, db(L * S), color=COLORS[2], label="complementary T")
    mag.axhline(0, color="0.3", lw=0.7)
    zone = design.sensitivity_zone_limits[0]
    mag.axhline(20 * np.log10(zone), color=COLORS[1], lw=0.8, ls=":", label=f"ISO 14839-3 A/B ({zone:g})")
    mag.axvline(design.crossover, color="0.5", lw=0.8, ls=":")
    mag.set_ylabel("magnitude [dB]")
    mag.set_ylim(-60, 80)  # room above the curves for the legend
    mag.legend(loc="upper right", ncols=2, fontsize="small")
    what = (f"LQG/LTR loop, designated {design.bandwidth:g} Hz" if design.bandwidth
            else "given controller")
    mag.set_title(
        f"{what}:\ncrossover {design.crossover:.0f} Hz, "
        f"PM {np.degrees(design.phase_margin):.0f} deg, max|S| {design.peak_sensitivity:.2f}"
        + (f"; sampled PM {np.degrees(sampled.phase_margin):.0f} deg" if sampled is not None
           and sampled.stable else "")
    )
    if sampled is not None and sampled.frequency.size:
        sp = np.degrees(np.unwrap(np.angle(sampled.response)))
        j = int(np.argmin(np.abs(sampled.frequency - design.crossover)))
        sp -= 360.0 * np.round((sp[j] + 180.0) / 360.0)
        ph.semilogx(sampled.frequency, sp, color=COLORS[3], lw=1.0, label="phase of sampled L")
    phase = np.degrees(np.unwrap(np.angle(L)))
    # show the phase around -180 deg, where the margin is read (a multiple of 360 deg is arbitrary)
    i_c = int(np.argmin(np.abs(f - design.crossover)))
    phase -= 360.0 * np.round((phase[i_c] + 180.0) / 360.0)
    ph.semilogx(f, phase, color=COLORS[0], label="phase of L")
    ph.axhline(-180, color="0.3", lw=0.7, label="-180 deg")
    ph.axvline(design.crossover, color="0.5", lw=0.8, ls=":", label=f"crossover {design.crossover:.0f} Hz")
    ph.set_xlabel("frequency [Hz]")
    ph.set_ylabel("phase [deg]")
    ph.legend(loc="lower center")
    return fig


def plot_robust(sweep: Sweep, *, chosen: float | None = None, curves: int = 5, ax: Any = None) -> Figure:
    """Figure 9: ``1 / |K S|`` for several designated bandwidths beside ``|dG|``.

    Parameters
    ----------
    sweep : Sweep
    chosen : float, optional
        Bandwidth drawn bold [Hz] (nearest swept one).
    curves : int
        Number of bandwidths drawn (spread over the sweep, the chosen one and
        the largest passing one always included).
    ax : Axes, optional
        Draw the curves into this Axes (without the zoom panel); by default a
        figure with a second panel: the small-gain ratio near the frequency
        where the decisive designs touch the error.

    Returns
    -------
    Figure
    """
    zoom = None
    if ax is None:
        fig, axes = figure(nrows=2, ncols=1, figsize=(7.0, 6.4), height_ratios=(2.2, 1.0))
        ax, zoom = axes[0], axes[1]
    else:
        fig, ax = figure(ax)
    b = sweep.bandwidths
    picks = set(np.unique(np.linspace(0, b.size - 1, min(curves, b.size)).round().astype(int)).tolist())
    if chosen is not None:
        picks.add(int(np.argmin(np.abs(b - chosen))))
    if sweep.largest_passing is not None:
        i_pass = int(np.argmin(np.abs(b - sweep.largest_passing)))
        picks.add(i_pass)
        if i_pass + 1 < b.size:
            picks.add(i_pass + 1)  # the first failing one
    f = sweep.frequency
    ax.loglog(
        f,
        sweep.error_magnitude * sweep.safety_factor,
        color="0.15",
        lw=1.2,
        label="|dG|" + (f" x {sweep.safety_factor:g}" if sweep.safety_factor != 1 else ""),
    )
    for k, i in enumerate(sorted(picks)):
        bold = chosen is not None and i == int(np.argmin(np.abs(b - chosen)))
        verdict = "passes" if sweep.passed[i] else "fails"
        ax.loglog(
            f,
            sweep.inverse_ks[i],
            color=COLORS[k % (len(COLORS) - 1)],
            lw=2.2 if bold else 1.2,
            label=f"1/|K S|, f_b = {b[i]:g} Hz ({verdict})",
        )
        if not sweep.passed[i]:
            j = int(np.argmin(np.abs(f - sweep.worst_frequency[i])))
            ax.plot(f[j], sweep.inverse_ks[i][j], "x", color=COLORS[k % (len(COLORS) - 1)], ms=8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("magnitude [m/A]")
    title = "Small-gain test (eq. 11): robust where 1/|K S| > |dG|"
    if sweep.largest_passing is not None:
        title += f"\nlargest passing designated bandwidth {sweep.largest_passing:g} Hz"
    ax.set_title(title)
    ax.legend(loc="lower left", fontsize=8)
    # zoom on the worst frequency of the first failing (or last) design, in a panel of its own
    # (an inset would hide the curves): the small-gain ratio 1 / (|dG| |K S|) against 1, where
    # neighbouring bandwidths that coincide on the magnitude plot fall either side of the limit
    fails = np.flatnonzero(~sweep.passed)
    j0 = float(sweep.worst_frequency[fails[0] if fails.size else -1])
    sel = (f > j0 / 1.08) & (f < j0 * 1.08)
    if zoom is not None and np.count_nonzero(sel) > 3:
        dg = sweep.error_magnitude[sel] * sweep.safety_factor
        lowest = []
        for k, i in enumerate(sorted(picks)):
            ratio = sweep.inverse_ks[i][sel] / dg
            lowest.append(float(ratio.min()))
            zoom.plot(f[sel], ratio, color=COLORS[k % (len(COLORS) - 1)],
                      lw=2.2 if chosen is not None and i == int(np.argmin(np.abs(b - chosen))) else 1.2)
        zoom.axhline(1.0, color="0.15", lw=1.0, ls="--", label="limit 1 (eq. 11)")
        lo, hi = min([*lowest, 1.0]), max([*lowest, 1.0])
        span = max(hi - lo, 0.02)
        zoom.set_ylim(lo - 0.3 * span, hi + 0.6 * span)  # the minima of the drawn designs around 1
        zoom.set_xlim(float(f[sel][0]), float(f[sel][-1]))
        zoom.set_xlabel("frequency [Hz]")
        zoom.set_ylabel("small-gain ratio\n1 / (|dG| |K S|)")
        zoom.legend(loc="upper right", fontsize=8)
    elif zoom is not None:
        zoom.set_visible(False)
    return fig


def plot_fit(result: FitResult, *, ax: Any = None) -> Figure:
    """Figure 8: measured response (magnitude and phase) against the fitted model.

    Parameters
    ----------
    result : FitResult
    ax : array of two Axes, optional

    Returns
    -------
    Figure
    """
    fig, axes = figure(ax, nrows=2, ncols=1, sharex=True) if ax is None else figure(ax[0])
    if ax is not None:
        axes = ax
    f = result.frequency
    label = "fit, eq. 10 form" if result.form == "paper" else f"fit, order {int(result.parameters['order'])}"
    axes[0].loglog(f, np.abs(result.data), ".", ms=3, color=COLORS[0], label="measured")
    axes[0].loglog(f, np.abs(result.fitted), color=COLORS[1], label=label)
    axes[0].set_ylabel("magnitude [m/A]")
    axes[0].legend(loc="lower left")
    axes[0].set_title(f"Plant frequency response and fit (median error {result.median_relative_error:.1%})")
    axes[1].semilogx(f, np.degrees(np.angle(result.data)), ".", ms=3, color=COLORS[0], label="measured")
    axes[1].semilogx(f, np.degrees(np.angle(result.fitted)), color=COLORS[1], label=label)
    axes[1].set_xlabel("frequency [Hz]")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_ylim(-180, 180)
    axes[1].set_yticks([-180, -90, 0, 90, 180])
    return fig
