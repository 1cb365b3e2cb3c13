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


#: the magnitude panel's floor [dB]: a loop this far below 1 no longer matters for the margins
MAGNITUDE_FLOOR_DB = -60.0


def _db(x: Any) -> Any:
    """``20 log10 |x|``, NaN below :data:`MAGNITUDE_FLOOR_DB` (not drawn: the axes span what is)."""
    with np.errstate(divide="ignore"):
        out = 20 * np.log10(np.abs(x))
    return np.where(out >= MAGNITUDE_FLOOR_DB, out, np.nan)


def _span(values: list[Any], pad: float) -> tuple[float, float]:
    """Axis limits around every finite value drawn, ``pad`` beyond each end."""
    data = np.concatenate([np.asarray(v, dtype=float).ravel() for v in values])
    data = data[np.isfinite(data)]
    return float(data.min()) - pad, float(data.max()) + pad


def _deg(x: float | None) -> str:
    return "-" if x is None or not np.isfinite(x) else f"{np.degrees(x):.0f} deg"


def _wrapped_phase(x: Any) -> Any:
    """Phase of ``x`` [deg] in [-360, 0), centred on -180 deg where the margins are read.

    A multiple of 360 deg is arbitrary; near Nyquist the hold and the delay wind
    a sampled loop round several turns, which unwrapped would stretch the axis
    to -700 deg. Each jump of the wrapping is a break in the curve (NaN), not a
    vertical line.
    """
    p = np.mod(np.degrees(np.angle(x)), 360.0) - 360.0
    jump = np.abs(np.diff(p)) > 180.0
    out = np.asarray(p, dtype=float).copy()
    out[1:][jump] = np.nan  # the sample after a wrap starts a new piece
    return out


def plot_loop(design: LtrDesign, *, sampled: Any = None, ax: Any = None) -> Figure:
    """Open-loop ``|L|``, target ``|G_KF|``, ``|S|``, ``|T|`` and the phase of ``L``.

    The legends sit beside the panels (never over a curve); magnitudes are drawn
    down to :data:`MAGNITUDE_FLOOR_DB` and the magnitude axis spans them; the
    phase is wrapped into [-360, 0) deg (:func:`_wrapped_phase`) and its axis
    spans the phase drawn. An unstable sampled loop is said so in the title.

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
    if ax is None:
        fig, axes = figure(nrows=2, ncols=1, sharex=True, figsize=(9.0, 5.6))
    else:
        fig, axes = figure(ax[0])
        axes = ax
    mag, ph = axes[0], axes[1]
    f = design.frequency
    L = design.loop
    S = 1 / (1 + L)
    mags: list[Any] = []
    has_sampled = sampled is not None and sampled.frequency.size > 0

    def draw(x: Any, y: Any, *args: Any, **kw: Any) -> None:
        mags.append(y)
        mag.semilogx(x, y, *args, **kw)

    draw(f, _db(L), color=COLORS[0], label="loop L = G K")
    target = getattr(design, "target_loop", None)
    if target is not None:
        draw(f, _db(target), "--", color=COLORS[0], lw=1.0, label="target G_KF")
    if has_sampled:
        draw(sampled.frequency, _db(sampled.response), color=COLORS[3], lw=1.0,
             label=f"sampled L, {sampled.sample_rate / 1e3:g} kHz,\ndelay {sampled.delay}")
        draw(sampled.frequency, _db(1 / (1 + sampled.response)), "--", color=COLORS[1], lw=1.0,
             label="sampled S")
    draw(f, _db(S), color=COLORS[1], label="sensitivity S")
    draw(f, _db(L * S), color=COLORS[2], label="complementary T")
    mag.axhline(0, color="0.3", lw=0.7)
    zone = design.sensitivity_zone_limits[0]
    zone_db = 20 * np.log10(zone)
    mag.axhline(zone_db, color=COLORS[1], lw=0.8, ls=":", label=f"ISO 14839-3 A/B ({zone:g})")
    mag.axvline(design.crossover, color="0.5", lw=0.8, ls=":")
    mag.set_ylabel("magnitude [dB]")
    lo, hi = _span([*mags, [0.0, zone_db]], 5.0)
    mag.set_ylim(lo, hi)
    mag.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0)
    what = (f"LQG/LTR loop, designated {design.bandwidth:g} Hz" if design.bandwidth
            else "given controller")
    head = (f"{what}:\ncrossover {design.crossover:.0f} Hz, PM {_deg(design.phase_margin)}, "
            f"max|S| {design.peak_sensitivity:.2f}")
    if sampled is not None and sampled.stable:
        head += f"; sampled PM {_deg(sampled.phase_margin)}"
    elif sampled is not None:
        head += (f"\nsampled loop at {sampled.sample_rate / 1e3:g} kHz UNSTABLE "
                 f"(closed-loop pole radius {sampled.radius:.3g} > 1)")
    mag.set_title(head, color="#b2182b" if sampled is not None and not sampled.stable else "black")
    phases = [_wrapped_phase(L)]
    if has_sampled:
        sp = np.where(np.isfinite(_db(sampled.response)), _wrapped_phase(sampled.response), np.nan)
        phases.append(sp)
        ph.semilogx(sampled.frequency, sp, color=COLORS[3], lw=1.0, label="phase of sampled L")
    ph.semilogx(f, phases[0], color=COLORS[0], label="phase of L")
    ph.axhline(-180, color="0.3", lw=0.7, label="-180 deg")
    ph.axvline(design.crossover, color="0.5", lw=0.8, ls=":", label=f"crossover {design.crossover:.0f} Hz")
    p_lo, p_hi = _span([*phases, [-180.0]], 15.0)
    p_lo, p_hi = max(p_lo, -360.0), min(p_hi, 0.0)
    ph.set_ylim(p_lo, p_hi)
    ph.set_yticks([t for t in range(-360, 1, 90) if p_lo <= t <= p_hi])
    ph.set_xlim(float(f[0]), float(f[-1]))
    ph.set_xlabel("frequency [Hz]")
    ph.set_ylabel("phase [deg], mod 360")
    ph.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0)
    return fig


def failed_tests(sweep: Sweep, i: int) -> list[str]:
    """Which tests the ``i``-th swept design fails, each with its value against its limit.

    The small-gain test (eq. 11, ratio > 1) and, when the sweep judged the
    sampled loops, the sampled-loop gates (:class:`~ambdesign.control.sweep_sampled.SampledGates`:
    stable, gain margin, phase margin, delay margin, peak sensitivity). Empty for a passing design.
    """
    from ambdesign.control import sampled_loop as sl
    from ambdesign.control.sweep_sampled import PEAK_SENSITIVITY_LIMIT

    if sweep.passed[i]:
        return []
    out = []
    if not sweep.ratio[i] > 1.0:
        out.append(f"small-gain {sweep.ratio[i]:.3f} < 1")
    g = sweep.sampled
    if g is not None:
        if not g.radius[i] < 1.0:
            out.append("sampled loop unstable")
        else:
            if not g.gain_margin[i] >= sl.GAIN_MARGIN:
                out.append(f"sampled gain margin {g.gain_margin[i]:.2f} < {sl.GAIN_MARGIN:g}")
            if not g.phase_margin[i] >= sl.PHASE_MARGIN:
                out.append(f"sampled PM {np.degrees(g.phase_margin[i]):.0f} < "
                           f"{np.degrees(sl.PHASE_MARGIN):.0f} deg")
            if not g.delay_margin[i] >= sl.DELAY_MARGIN_SAMPLES / g.sample_rate:
                out.append(f"delay margin {g.delay_margin[i] * g.sample_rate:.2f} < "
                           f"{sl.DELAY_MARGIN_SAMPLES:g} sample")
            if not g.peak_sensitivity[i] <= PEAK_SENSITIVITY_LIMIT:
                out.append(f"sampled max|S| {g.peak_sensitivity[i]:.2f} > {PEAK_SENSITIVITY_LIMIT:g}")
    if not out:  # neither of the above: the nominal (continuous) closed loop is unstable
        out.append("closed loop unstable")
    return out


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
        Draw the curves into this Axes (without the second panel); by default a
        figure with a second panel: the small-gain ratio of every swept design
        against its bandwidth, marked by the test it fails (:func:`failed_tests`).

    Returns
    -------
    Figure
    """
    panel = None
    if ax is None:
        fig, axes = figure(nrows=2, ncols=1, figsize=(10.0, 6.4), height_ratios=(2.0, 1.0))
        ax, panel = axes[0], axes[1]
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
    crossed = False
    for k, i in enumerate(sorted(picks)):
        bold = chosen is not None and i == int(np.argmin(np.abs(b - chosen)))
        fails = failed_tests(sweep, i)
        more = f", +{len(fails) - 1} more" if len(fails) > 1 else ""
        verdict = "passes" if not fails else f"fails: {fails[0]}{more}"
        ax.loglog(
            f,
            sweep.inverse_ks[i],
            color=COLORS[k % (len(COLORS) - 1)],
            lw=2.2 if bold else 1.2,
            label=f"1/|K S|, f_b = {b[i]:g} Hz ({verdict})",
        )
        if not sweep.ratio[i] > 1.0:  # where 1/|K S| dips below |dG| (only for the small-gain failures)
            j = int(np.argmin(np.abs(f - sweep.worst_frequency[i])))
            ax.plot(f[j], sweep.inverse_ks[i][j], "x", color=COLORS[k % (len(COLORS) - 1)], ms=8)
            crossed = True
    if crossed:
        from matplotlib.lines import Line2D

        handles, _ = ax.get_legend_handles_labels()
        handles.append(Line2D([], [], ls="none", marker="x", color="black", ms=8,
                              label="where the small-gain test fails"))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("magnitude [m/A]")
    title = "Small-gain test (eq. 11): robust where 1/|K S| > |dG|"
    if sweep.largest_passing is not None:
        title += f"\nlargest passing designated bandwidth {sweep.largest_passing:g} Hz"
    else:
        title += f"\nno swept bandwidth passes ({b[0]:g}-{b[-1]:g} Hz)"
    # from the axes' left edge: a centred title over an axes narrowed by the legend beside it
    # would run out of the figure on the left
    ax.set_title(title, loc="left", color="black" if sweep.largest_passing is not None else "#b2182b")
    where = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0}  # beside the curves
    if crossed:
        ax.legend(handles=handles, fontsize=8, **where)
    else:
        ax.legend(fontsize=8, **where)
    if panel is not None:
        _ratio_panel(panel, sweep, chosen)
    return fig


def _ratio_panel(ax: Any, sweep: Sweep, chosen: float | None) -> None:
    """The small-gain ratio of every swept design against its bandwidth, marked by what it fails.

    Neighbouring bandwidths that coincide on the magnitude plot (55 and 56 Hz
    for the fan) fall either side of the limit here; a design that passes the
    small-gain test but fails a sampled-loop gate is marked as such.
    """
    b = sweep.bandwidths
    ax.plot(b, sweep.ratio, color="0.6", lw=1.0, zorder=1)
    small = ~(sweep.ratio > 1.0)
    other = ~sweep.passed & ~small
    for sel, style, label in (
        (sweep.passed, {"marker": "o", "color": COLORS[2]}, "passes"),
        (small, {"marker": "x", "color": COLORS[1]}, "fails the small-gain test"),
        (other, {"marker": "s", "mfc": "none", "color": COLORS[4]},
         "passes small-gain, fails a sampled-loop gate"),
    ):
        if sel.any():
            ax.plot(b[sel], sweep.ratio[sel], ls="none", ms=5, label=label, zorder=3, **style)
    ax.axhline(1.0, color="0.15", lw=1.0, ls="--", label="limit 1 (eq. 11)")
    if sweep.largest_passing is not None:
        ax.axvline(sweep.largest_passing, color=COLORS[2], lw=0.8, ls=":",
                   label=f"largest passing {sweep.largest_passing:g} Hz")
    if chosen is not None:
        i = int(np.argmin(np.abs(b - chosen)))
        ax.plot([b[i]], [sweep.ratio[i]], ls="none", marker="o", ms=10, mfc="none", mec="black",
                mew=1.2, label=f"chosen {b[i]:g} Hz", zorder=4)
    lo, hi = min(float(sweep.ratio.min()), 1.0), max(float(sweep.ratio.max()), 1.0)
    pad = 0.1 * max(hi - lo, 0.02)
    ax.set_ylim(lo - pad, hi + pad)
    span = float(b[-1] - b[0]) or 1.0
    ax.set_xlim(float(b[0]) - 0.02 * span, float(b[-1]) + 0.02 * span)
    ax.set_xlabel("designated bandwidth f_b [Hz]")
    ax.set_ylabel("small-gain ratio\nmin 1 / (|dG| |K S|)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)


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
    # the phase axis spans the phases drawn, to 15 deg steps, within +-180 deg (np.angle's range)
    deg = np.degrees(np.angle(np.concatenate([result.data, result.fitted])))
    lo = max(-180.0, 15.0 * np.floor((float(deg.min()) - 5.0) / 15.0))
    hi = min(180.0, 15.0 * np.ceil((float(deg.max()) + 5.0) / 15.0))
    axes[1].set_ylim(lo, hi)
    return fig
