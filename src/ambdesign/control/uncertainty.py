"""The additive modelling error ``dG = G_true - G_nominal`` of the robust-stability test.

``dG`` comes from a measured frequency response (``G_measured - G``) or, before
any measurement exists, from the structural modes of the spec (the paper's
eq. 11 tests ``|dG| |K S| < 1``, :mod:`ambdesign.control.robust`). Each function
takes many nominal plants at once (a study's physics plants, one per variant),
their responses one stacked evaluation; the one-plant forms are its batch of one.

References
----------
.. [1] Zhou, K., Doyle, J. C. and Glover, K. (1996), Robust and Optimal Control,
   Theorem 9.1 (additive uncertainty, SISO).
.. [2] Yeh, T.-J. et al. (2015), eq. 11.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.control import loop, lqg
from ambdesign.errors import DataError
from ambdesign.lti import StateSpace
from ambdesign.model import Design, StructuralMode

# numpy dtype generics are not tracked precisely by mypy here; shapes and units are in the docs.
FloatArray = NDArray[Any]
ComplexArray = NDArray[Any]
ErrorSource = Literal["measured", "structural_modes"]


def mode_response(modes: tuple[StructuralMode, ...], frequency: FloatArray) -> ComplexArray:
    """Sum of structural-mode responses ``g w^2 / (s^2 + 2 zeta w s + w^2)`` [m/A].

    Parameters
    ----------
    modes : tuple of StructuralMode
    frequency : ndarray, shape (f,)
        [Hz].

    Returns
    -------
    ndarray, shape (f,)
    """
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    out = np.zeros(s.shape, dtype=complex)
    for m in modes:
        w = 2 * math.pi * m.frequency
        out += m.gain * w**2 / (s**2 + 2 * m.damping_ratio * w * s + w**2)
    return out


def modes_state_space(modes: tuple[StructuralMode, ...]) -> StateSpace:
    """State-space sum of structural modes (modal coordinates, one pair per mode)."""
    n = 2 * len(modes)
    A = np.zeros((n, n))
    B = np.zeros((n, 1))
    C = np.zeros((1, n))
    for i, m in enumerate(modes):
        w = 2 * math.pi * m.frequency
        A[2 * i, 2 * i + 1] = w
        A[2 * i + 1, 2 * i] = -w
        A[2 * i + 1, 2 * i + 1] = -2 * m.damping_ratio * w
        B[2 * i + 1, 0] = w
        C[0, 2 * i] = m.gain
    return StateSpace(A, B, C, np.zeros((1, 1)))


def true_plant(nominal: StateSpace, modes: tuple[StructuralMode, ...]) -> StateSpace:
    """Nominal plant plus structural modes in parallel (the "true" plant of a study)."""
    M = modes_state_space(modes)
    n, k = nominal.order, M.order
    A = np.block([[nominal.A, np.zeros((n, k))], [np.zeros((k, n)), M.A]])
    return StateSpace(A, np.vstack([nominal.B, M.B]), np.hstack([nominal.C, M.C]), nominal.D + M.D)


@dataclass(frozen=True, eq=False)
class ModellingError:
    """Additive modelling error ``dG = G_true - G_nominal`` on a frequency grid.

    Attributes
    ----------
    source : {"measured", "structural_modes"}
    frequency : ndarray, shape (f,)
        [Hz].
    nominal : ndarray, shape (f,)
        ``G_nominal(j w)`` [m/A].
    true : ndarray, shape (f,)
        Measured response, or nominal plus modes [m/A].
    error : ndarray, shape (f,)
        ``dG`` [m/A].
    sign_flipped : bool
        The measured data had the opposite sign convention (compared as ``-G_measured``).
    warnings : tuple of str
    """

    source: ErrorSource
    frequency: FloatArray = field(repr=False)
    nominal: ComplexArray = field(repr=False)
    true: ComplexArray = field(repr=False)
    error: ComplexArray = field(repr=False)
    sign_flipped: bool = False
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        mag = np.abs(self.error)
        i = int(np.argmax(mag))
        return {
            "source": self.source,
            "points": int(self.frequency.size),
            "peak_error": float(mag[i]),
            "peak_error_frequency": float(self.frequency[i]),
            "sign_flipped": self.sign_flipped,
            "warnings": list(self.warnings),
        }


def error_from_measured(
    nominal: StateSpace, frequency: FloatArray, measured: ComplexArray
) -> ModellingError:
    """``dG = G_measured - G_nominal`` at the measured frequencies (a batch of one).

    The sign convention of an identified model is easily lost (the paper's
    eq. 10); when the measured response is opposite in sign to the nominal
    at the lowest decade of the data it is compared as ``-G_measured`` and
    a warning says so.

    Parameters
    ----------
    nominal : StateSpace
    frequency : ndarray, shape (f,)
        [Hz].
    measured : ndarray, shape (f,)
        [m/A].

    Returns
    -------
    ModellingError
    """
    return errors_from_measured([nominal], frequency, measured)[0]


def errors_from_measured(
    nominals: Sequence[StateSpace], frequency: FloatArray, measured: ComplexArray
) -> list[ModellingError]:
    """:func:`error_from_measured` of many nominal plants against one measurement.

    The nominal responses are one stacked evaluation (:func:`loop.freqresp_stack`);
    each error is then what its plant gives alone.

    Raises
    ------
    DataError
        For the first plant the measurement does not follow at its lowest decade.
    """
    f = np.asarray(frequency, dtype=float)
    low = f <= f[0] * 10
    out = []
    for g in loop.freqresp_stack(nominals, f):
        agreement = np.real(np.sum(measured[low] * np.conj(g[low])))
        warnings: list[str] = []
        flipped = bool(agreement < 0)
        true = -measured if flipped else measured
        if flipped:
            warnings.append(
                "the measured response has the opposite sign to the nominal plant at low frequency: "
                "compared as -G_measured"
            )
        rel = np.abs(true[low] - g[low]) / np.abs(g[low])
        if np.median(rel) > 0.5:
            raise DataError(
                "expected the measured response to follow the nominal plant at its lowest decade "
                f"(relative error < 0.5), instead received a median relative error of {np.median(rel):.3g}"
            )
        out.append(ModellingError("measured", f, g, true, true - g, flipped, tuple(warnings)))
    return out


def error_from_modes(
    nominal: StateSpace, modes: tuple[StructuralMode, ...], frequency: FloatArray
) -> ModellingError:
    """``dG`` = the structural modes, on ``frequency`` plus each mode's resonance (a batch of one).

    The natural frequencies and their half-power points are added to the
    grid so that lightly damped peaks are never stepped over.
    """
    return errors_from_modes([nominal], modes, frequency)[0]


def errors_from_modes(
    nominals: Sequence[StateSpace], modes: tuple[StructuralMode, ...], frequency: FloatArray
) -> list[ModellingError]:
    """:func:`error_from_modes` of many nominal plants with the same modes (one stacked response)."""
    extra = [m.frequency * (1 + k * m.damping_ratio) for m in modes for k in (-1.0, 0.0, 1.0)]
    f = np.unique(np.concatenate([np.asarray(frequency, dtype=float), np.asarray(extra, float)]))
    dg = mode_response(modes, f)
    return [ModellingError("structural_modes", f, g, g + dg, dg) for g in loop.freqresp_stack(nominals, f)]


def modelling_error(
    design: Design, nominal: StateSpace, measured: Any | None
) -> ModellingError | None:
    """The design's modelling error: measured data first, else the spec's structural modes.

    Parameters
    ----------
    design : Design
    nominal : StateSpace
    measured : MeasuredFrf or None
        From the analysis ``frf``.
    """
    errors = modelling_errors(design, [nominal], measured)
    return None if errors is None else errors[0]


def modelling_errors(
    design: Design, nominals: Sequence[StateSpace], measured: Any | None
) -> list[ModellingError] | None:
    """:func:`modelling_error` of many nominal plants with the design's data (None: no data)."""
    if measured is not None and measured.available:
        return errors_from_measured(nominals, measured.frequency, measured.response)
    if design.plant.structural_modes:
        return errors_from_modes(nominals, design.plant.structural_modes, lqg.design_frequencies(design))
    return None
