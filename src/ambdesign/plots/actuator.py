"""Figure 7 style: the active bearing's pull against gap for several currents."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ambdesign.plots.style import COLORS, figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ambdesign.axial.actuator import ForceCurves, ForceData
    from ambdesign.axial.budget import AxialBudget


def plot_force_curves(
    curves: ForceCurves,
    *,
    data: ForceData | None = None,
    budget: AxialBudget | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Pull against gap, one line per current; data points and the required pull on top.

    Parameters
    ----------
    curves : ForceCurves
        The force law on a grid (:func:`ambdesign.axial.actuator.force_curves`).
    data : ForceData, optional
        Force data drawn as markers, coloured like the curve of the same current.
    budget : AxialBudget, optional
        Draws the pull the rotor needs, F_req(z) = F_req(z0) + k_p (z - z0)
        (dashed), and the nominal gap; where it crosses a curve the rotor is
        in equilibrium at that constant current.
    ax : Axes, optional

    Returns
    -------
    Figure
    """
    fig, ax = figure(ax)
    gap_mm = curves.gap * 1e3
    for k, (i, f) in enumerate(zip(curves.current, curves.force, strict=True)):
        ax.plot(gap_mm, f, color=COLORS[k % len(COLORS)], label=f"eq. 6, i = {i:g} A")
    if data is not None:
        for k, i in enumerate(curves.current):
            sel = np.isclose(data.current, i)
            if sel.any():
                ax.plot(
                    data.gap[sel] * 1e3,
                    data.force[sel],
                    "o",
                    ms=4,
                    mfc="none",
                    color=COLORS[k % len(COLORS)],
                    label=f"data, i = {i:g} A",
                )
        other = ~np.isin(np.round(data.current, 9), np.round(curves.current, 9))
        if other.any():
            ax.plot(data.gap[other] * 1e3, data.force[other], "x", color="0.4", label="data, other currents")
    if budget is not None:
        pull = budget.required_pull + budget.passive_stiffness * (curves.gap - budget.gap)
        ax.plot(gap_mm, pull, "--", color="0.2", label="pull the rotor needs (budget)")
        ax.axvline(
            budget.gap * 1e3, color="0.5", lw=0.8, ls=":", label=f"nominal gap {budget.gap * 1e3:g} mm"
        )
        current = budget.steady_current
        holds = (
            f"holds at z0 with {current:.3g} A"
            if current is not None and np.isfinite(current)
            else "no current holds z0 (the actuator would have to push)"
        )
        ax.plot(budget.gap * 1e3, budget.required_pull, "ks", ms=6, label=holds)
        zc = budget.zero_current_gap
        if np.isfinite(zc):
            pull_zc = budget.required_pull + budget.passive_stiffness * (zc - budget.gap)
            ax.plot(zc * 1e3, pull_zc, "kD", ms=6, mfc="white", label=f"zero current at {zc * 1e3:.3g} mm")
    eta = f"eta = {curves.leakage_factor:.4g}"
    if curves.current_factor != 1.0:
        eta += f", kappa = {curves.current_factor:.4g}"
    ax.set_title(f"Active bearing pull against gap ({eta})")
    ax.set_xlabel("air gap [mm]")
    ax.set_ylabel("downward pull [N]")
    ax.set_xlim(gap_mm[0], gap_mm[-1])
    top = float(curves.force.max())
    bottom = min(0.0, float(curves.force.min()))
    if data is not None:
        top = max(top, float(data.force.max()))
        bottom = min(bottom, float(data.force.min()))
    if budget is not None:
        top = max(top, float(pull.max()))
        bottom = min(bottom, float(pull.min()))  # a rotor that must be pushed somewhere in the range
    ax.set_ylim(bottom, top + 0.5 * (top - bottom))  # room for the legend above the curves
    ax.legend(ncols=2, loc="upper right")
    return fig
