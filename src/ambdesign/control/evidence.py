"""The small-gain test's evidence: does the modelling error cover the band where the loop matters.

The band is stated from the loop itself: from a tenth of the crossover (well
below it, where the integrator and the unstable pole shape the loop) to where
the complementary sensitivity ``|T|`` has fallen to 0.1 above it (beyond that a
modelling error is attenuated by an order of magnitude before it can matter).
A measured response must span it with at least :data:`MIN_POINTS_PER_DECADE`
points per decade; structural modes are evaluated on the analysis grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from ambdesign.control.uncertainty import ModellingError

FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]


#: The band where the loop matters starts this factor below the crossover (docs/control.md).
EVIDENCE_BELOW_CROSSOVER = 10.0
#: ... and ends where |T| has fallen to this level above the crossover (an order of magnitude).
EVIDENCE_T_LEVEL = 0.1
#: Fewest points per decade of measured response inside that band: a mode of 2 % damping
#: has a half-power band of 0.017 decades, which 20 per decade still steps across, so the
#: test also evaluates at the modes (``error_from_modes``); below 20 even smooth fits alias.
MIN_POINTS_PER_DECADE = 20.0


@dataclass(frozen=True)
class Evidence:
    """What the modelling error covers against where the loop matters (the small-gain test's evidence).

    Attributes
    ----------
    source : str
        ``measured`` or ``structural_modes``.
    data_low, data_high : float
        Band of the data [Hz] (the analysis grid for structural modes).
    needed_low, needed_high : float
        ``crossover / 10`` to where ``|T|`` falls to 0.1 above crossover [Hz].
    points_per_decade : float
        Measured points per decade inside the needed band (inf for structural modes).
    points_in_band : int
    """

    source: str
    data_low: float
    data_high: float
    needed_low: float
    needed_high: float
    points_per_decade: float
    points_in_band: int

    @property
    def covered(self) -> bool:
        """The data span the needed band."""
        return (self.data_low <= self.needed_low * (1 + 1e-9)
                and self.data_high >= self.needed_high * (1 - 1e-9))

    @property
    def dense(self) -> bool:
        """Enough points per decade (:data:`MIN_POINTS_PER_DECADE`), and at least 10 in the band."""
        return self.points_per_decade >= MIN_POINTS_PER_DECADE and self.points_in_band >= 10

    @property
    def ok(self) -> bool:
        """Covered and dense."""
        return self.covered and self.dense

    def summary(self) -> str:
        """One clause: the data band, its density and the needed band."""
        ppd = ("" if not math.isfinite(self.points_per_decade)
               else f", {self.points_per_decade:.3g} points/decade")
        return (f"{self.source.replace('_', ' ')} {self.data_low:.4g}-{self.data_high:.4g} Hz{ppd}; "
                f"the loop matters {self.needed_low:.4g}-{self.needed_high:.4g} Hz "
                f"(crossover / {EVIDENCE_BELOW_CROSSOVER:g} to |T| = {EVIDENCE_T_LEVEL:g})")

    def problem(self) -> str:
        """Why the evidence does not suffice (empty when it does)."""
        out = []
        if not self.covered:
            out.append("the data do not cover the band where the loop matters")
        if not self.dense:
            out.append(f"{self.points_in_band} points in that band, {self.points_per_decade:.3g} per "
                       f"decade (needs >= {MIN_POINTS_PER_DECADE:g} per decade and >= 10 points)")
        return "; ".join(out)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {
            "source": self.source, "data_low": self.data_low, "data_high": self.data_high,
            "needed_low": self.needed_low, "needed_high": self.needed_high,
            "points_per_decade": self.points_per_decade if math.isfinite(self.points_per_decade)
            else None,
            "points_in_band": self.points_in_band, "covered": self.covered, "dense": self.dense,
        }


def loop_band(frequency: FloatArray, loop_response: ComplexArray) -> tuple[float, float]:
    """Where the loop matters [Hz]: ``crossover / 10`` to where ``|T|`` falls to 0.1 above it.

    ``crossover`` is the highest ``|L| = 1`` crossing on the grid; when ``|T|`` stays above
    0.1 to the grid's end the band ends there.
    """
    f = np.asarray(frequency, float)
    mag = np.abs(loop_response)
    above = np.flatnonzero((mag[:-1] >= 1.0) & (mag[1:] < 1.0))
    fc = float(f[above[-1]]) if above.size else float(f[int(np.argmin(np.abs(np.log(mag))))])
    T = mag / np.abs(1.0 + loop_response)
    beyond = np.flatnonzero((f > fc) & (T >= EVIDENCE_T_LEVEL))
    hi = float(f[min(beyond[-1] + 1, f.size - 1)]) if beyond.size else fc
    return fc / EVIDENCE_BELOW_CROSSOVER, hi


def evidence(error: ModellingError, band: tuple[float, float]) -> Evidence:
    """The :class:`Evidence` of ``error`` for the loop band ``band`` [Hz]."""
    f = error.frequency
    lo, hi = band
    if error.source == "structural_modes":
        return Evidence("structural_modes", float(f[0]), float(f[-1]), lo, hi, math.inf,
                        int(np.count_nonzero((f >= lo) & (f <= hi))))
    inside = f[(f >= lo) & (f <= hi)]
    a, b = max(lo, float(f[0])), min(hi, float(f[-1]))
    decades = math.log10(b / a) if b > a else 0.0
    ppd = (inside.size - 1) / decades if decades > 0 and inside.size > 1 else 0.0
    return Evidence("measured", float(f[0]), float(f[-1]), lo, hi, ppd, int(inside.size))
