"""Measured data beside the model: the plant's measured frequency response against the nominal model."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ambdesign.control.robust import ModellingError


def plot_measured_frf(error: ModellingError, *, summary: str = "", ax: Any = None) -> Figure:
    """Measured response, the nominal model and their difference ``dG`` (magnitude and phase).

    Parameters
    ----------
    error : ModellingError
        From the robust-stability analysis: ``true`` is the measured response
        (sign-aligned with the model), ``nominal`` the design model on the same grid.
    summary : str
        The one-line summary of the file read, shown as the title.
    ax : array of two Axes, optional
        Magnitude and phase axes.

    Returns
    -------
    Figure
    """
    fig, axes = figure(ax, nrows=2, ncols=1, sharex=True) if ax is None else figure(ax[0])
    if ax is not None:
        axes = ax
    f = error.frequency
    measured = "measured" + (" (sign aligned)" if error.sign_flipped else "")
    axes[0].loglog(f, np.abs(error.true), ".", ms=3, color=COLORS[0], label=measured)
    axes[0].loglog(f, np.abs(error.nominal), color=COLORS[1], label="nominal model")
    axes[0].loglog(f, np.abs(error.error), color=COLORS[2], lw=1.0, label="modelling error |dG|")
    axes[0].set_ylabel("magnitude [m/A]")
    axes[0].legend(loc="upper right")  # the curves fall with frequency: that corner is free
    axes[0].set_title(summary or "Measured plant response and the nominal model", fontsize="small")
    wrap = lambda g: np.degrees(np.angle(g))  # noqa: E731
    axes[1].semilogx(f, wrap(error.true), ".", ms=3, color=COLORS[0], label=measured)
    axes[1].semilogx(f, wrap(error.nominal), color=COLORS[1], label="nominal model")
    axes[1].set_xlabel("frequency [Hz]")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_ylim(-180, 180)
    axes[1].set_yticks([-180, -90, 0, 90, 180])
    axes[0].set_xlim(f[0], f[-1])
    return fig
