"""The measured frequency response every reader returns, and the checks every format shares.

:class:`MeasuredFrf` holds strictly increasing frequencies [Hz] and the complex
response [m/A], with what was understood of the file; :func:`finish` applies the
checks that do not depend on the format (finite values, positive strictly
increasing frequencies, coherence in [0, 1] and its threshold, the point limit).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DataError
from ambdesign.measured.columns import located

FrfFormat = Literal["magnitude-phase", "real-imag", "uff58", "mat"]

#: largest FRF file read [bytes]
MAX_BYTES = 10_000_000
#: most data points (a 100,000-point response is ten times a dense analyser sweep)
MAX_POINTS = 100_000
#: longest CSV line [characters]
MAX_LINE_CHARS = 1_000
#: default coherence threshold: points below it are left out (a common acceptance level for
#: an averaged H1 estimate; Bendat & Piersol, Random Data, 4th ed. 2010, sec. 9.2.3)
COHERENCE_MIN = 0.8

#: what a message shows instead of file content it may not quote
HIDDEN = "(content not shown: the file lies outside the spec's folder)"


@dataclass(frozen=True, eq=False)
class MeasuredFrf:
    """A measured plant frequency response.

    Attributes
    ----------
    path : str or None
        File read (None when the design names no measured response).
    format : {"magnitude-phase", "real-imag", "uff58", "mat"} or None
        How the response was given: CSV magnitude and phase, CSV real and
        imaginary parts, a UFF dataset 58, a MATLAB variable.
    frequency : ndarray, shape (k,)
        Strictly increasing frequencies [Hz] (points removed by coherence left out).
    response : ndarray, shape (k,)
        Complex response, position per coil current [m/A].
    header : tuple of str
        The comment lines of the file (without ``#``) or the dataset's ID lines.
    units : tuple of str
        The columns or variables as understood, each ``name [unit]``.
    excluded : int
        Points left out because their coherence was below ``coherence_min``.
    coherence_min : float or None
        The threshold applied (None: the file has no coherence).

    The JSON (:meth:`to_dict`) also carries ``summary``, the one line the
    commands print (:meth:`summary`).
    """

    path: str | None
    format: FrfFormat | None
    frequency: NDArray[Any] = field(repr=False)
    response: NDArray[Any] = field(repr=False)
    header: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    excluded: int = 0
    coherence_min: float | None = None

    @property
    def available(self) -> bool:
        """Whether measured data are present."""
        return self.path is not None and self.frequency.size > 0

    def summary(self) -> str:
        """One line: the file, points, frequency span, units understood, points excluded."""
        if not self.available:
            return "no measured frequency response"
        from ambdesign.display import fmt

        f = self.frequency
        text = (
            f"{Path(str(self.path)).name}: {f.size:,} points, {fmt(f[0])} to {fmt(f[-1])} Hz, "
            f"{', '.join(self.units)}"
        )
        if self.coherence_min is not None:
            text += f"; {self.excluded:,} excluded by coherence < {self.coherence_min:g}"
        return text

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the data stay in the file; its name only, so the JSON does not
        depend on where the spec lives)."""
        f = self.frequency
        return {
            "path": None if self.path is None else Path(self.path).name,
            "format": self.format,
            "points": int(f.size),
            "frequency_min": float(f[0]) if f.size else None,
            "frequency_max": float(f[-1]) if f.size else None,
            "units": list(self.units),
            "excluded": self.excluded,
            "coherence_min": self.coherence_min,
            "summary": self.summary(),
        }


def quoter(quote: bool) -> Any:
    """The excerpt function of messages: a short escaped excerpt, or nothing of the file."""
    from ambdesign.io import excerpt

    def q(value: str) -> str:
        return excerpt(value) if quote else HIDDEN

    return q


def finish(
    name: str,
    layout: FrfFormat,
    frequency: NDArray[Any],
    response: NDArray[Any],
    coherence: NDArray[Any] | None,
    *,
    lines: NDArray[Any] | None,
    header: tuple[str, ...],
    units: tuple[str, ...],
    coherence_min: float,
    quote: bool,
    where: str = "point",
) -> MeasuredFrf:
    """The checks every format shares: finite values, positive strictly increasing frequencies,
    coherence in [0, 1] and its threshold, at least two points left.

    ``lines`` are the CSV line numbers of the points (None: the points are located by their
    1-based index, named ``where``).
    """
    q = quoter(quote)

    def at(k: int) -> str:
        return f"{name}:{int(lines[k])}" if lines is not None else f"{name}: {where} {k + 1}"

    if frequency.size > MAX_POINTS:
        raise located(name, 0, f"expected at most {MAX_POINTS:,} points, instead received {frequency.size:,}")
    if frequency.size < 2:
        raise located(name, 0, f"expected at least 2 points, instead received {frequency.size}")
    finite = np.isfinite(frequency) & np.isfinite(response)
    if not finite.all():
        k = int(np.flatnonzero(~finite)[0])
        raise DataError(
            f"{at(k)}: expected finite values, instead received a non-finite frequency or response"
        )
    nonpos = np.flatnonzero(frequency <= 0)
    if nonpos.size:
        k = int(nonpos[0])
        raise DataError(
            f"{at(k)}: expected a positive frequency, instead received {q(f'{frequency[k]:g} Hz')}"
        )
    step = np.diff(frequency)
    bad = np.flatnonzero(step <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        what = "a duplicated frequency" if step[k - 1] == 0 else "a lower frequency"
        raise DataError(
            f"{at(k)}: expected strictly increasing frequencies (after {frequency[k - 1]:g} Hz), "
            f"instead received {what}: {q(f'{frequency[k]:g} Hz')}"
        )
    excluded = 0
    threshold: float | None = None
    if coherence is not None:
        off = np.flatnonzero(~np.isfinite(coherence) | (coherence < 0) | (coherence > 1))
        if off.size:
            k = int(off[0])
            raise DataError(
                f"{at(k)}: expected a coherence from 0 to 1, instead received {q(f'{coherence[k]:g}')}"
            )
        keep = coherence >= coherence_min
        excluded = int((~keep).sum())
        threshold = float(coherence_min)
        if keep.sum() < 2:
            raise located(
                name,
                0,
                f"expected at least 2 points with coherence >= {coherence_min:g}, "
                f"instead received {int(keep.sum())} of {keep.size}",
            )
        frequency, response = frequency[keep], response[keep]
    return MeasuredFrf(
        name,
        layout,
        np.ascontiguousarray(frequency, float),
        np.ascontiguousarray(response, complex),
        header,
        units,
        excluded,
        threshold,
    )


def empty() -> MeasuredFrf:
    """No measured response."""
    return MeasuredFrf(None, None, np.zeros(0), np.zeros(0, complex))
