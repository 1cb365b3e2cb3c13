"""Fitting a rational model to a measured frequency response (the paper's Figure 8).

Two methods:

- ``form="paper"``: the paper's eq. 10 structure, written
  ``G(s) = g (s/z + 1) / ((s^2/p_u^2 - 1)(s/p + 1))`` (so ``G(0) = -g``; eq. 10
  as printed is g = 1e-4 m/A, p_u = 690 rad/s, z = 5027, p = 942), fitted by
  ``scipy.optimize.least_squares`` on the logarithms of ``p_u, z, p`` (scale-free, positive) with ``g`` solved
  linearly at every step, relative complex residuals and a soft-L1 loss so
  that structural-mode peaks do not pull the fit (Figure 8: "matches ...
  except for the first structural frequency").
- ``form="rational"``: vector fitting of a strictly proper model of a given
  order (Gustavsen and Semlyen 1999), weighted by ``1/|G|``. Unstable poles
  are *not* flipped into the left half plane (the usual VF step), because
  this plant is open-loop unstable.

References
----------
.. [1] Gustavsen, B. and Semlyen, A. (1999), Rational approximation of
   frequency domain responses by vector fitting, IEEE Trans. Power Delivery
   14(3), 1052-1061.
.. [2] Yeh (2015), sec. 4.1, eq. 10 and Figure 8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DataError

FitForm = Literal["paper", "rational"]


@dataclass(frozen=True, eq=False)
class FitResult:
    """A fitted SISO model.

    Attributes
    ----------
    form : {"paper", "rational"}
    num, den : ndarray
        Transfer-function coefficients in s, highest power first [m/A].
    num_factors, den_factors : tuple of tuple of float
        The same as products of factors (the spec's ``plant.identified`` syntax).
    poles, zeros : ndarray
        [rad/s].
    parameters : dict of str to float
        For ``form="paper"``: ``gain`` g, ``unstable_pole`` p_u, ``zero`` z and
        ``pole`` p (G = g (s/z + 1) / ((s^2/p_u^2 - 1)(s/p + 1))).
    rms_relative_error : float
        RMS of ``|G_fit - G_data| / |G_data|`` over the data.
    median_relative_error : float
        Its median (robust to structural modes).
    frequency : ndarray, shape (k,)
        Data frequencies [Hz].
    data, fitted : ndarray, shape (k,)
        Data and fitted responses [m/A].
    """

    form: FitForm
    num: NDArray[Any]
    den: NDArray[Any]
    num_factors: tuple[tuple[float, ...], ...]
    den_factors: tuple[tuple[float, ...], ...]
    poles: NDArray[Any]
    zeros: NDArray[Any]
    parameters: dict[str, float]
    rms_relative_error: float
    median_relative_error: float
    frequency: NDArray[Any] = field(repr=False)
    data: NDArray[Any] = field(repr=False)
    fitted: NDArray[Any] = field(repr=False)

    def evaluate(self, frequency: NDArray[Any]) -> NDArray[Any]:
        """Fitted response at ``frequency`` [Hz]."""
        s = 2j * np.pi * np.asarray(frequency, dtype=float)
        out: NDArray[Any] = np.polyval(self.num, s) / np.polyval(self.den, s)
        return out

    def spec_yaml(self) -> str:
        """The ``plant:`` block of a spec (factors, as in configs/fan.yaml)."""

        def lst(factors: tuple[tuple[float, ...], ...]) -> str:
            return "[" + ", ".join("[" + ", ".join(f"{c:.6g}" for c in f) + "]" for f in factors) + "]"

        return (
            "plant:\n"
            "  source: identified\n"
            f"  identified:                      # fitted by ambdesign fit ({self.form})\n"
            f"    num: {lst(self.num_factors)}\n"
            f"    den: {lst(self.den_factors)}\n"
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""

        def cx(z: NDArray[Any]) -> list[list[float]]:
            return [[float(v.real), float(v.imag)] for v in np.asarray(z, complex)]

        return {
            "form": self.form,
            "num": self.num.tolist(),
            "den": self.den.tolist(),
            "num_factors": [list(f) for f in self.num_factors],
            "den_factors": [list(f) for f in self.den_factors],
            "poles": cx(self.poles),
            "zeros": cx(self.zeros),
            "parameters": self.parameters,
            "rms_relative_error": self.rms_relative_error,
            "median_relative_error": self.median_relative_error,
        }


def _errors(fitted: NDArray[Any], data: NDArray[Any]) -> tuple[float, float]:
    rel = np.abs(fitted - data) / np.abs(data)
    return float(np.sqrt(np.mean(rel**2))), float(np.median(rel))


def _check(frequency: NDArray[Any], response: NDArray[Any], n_params: int) -> None:
    if frequency.shape != response.shape or frequency.ndim != 1:
        raise DataError(
            f"expected frequency and response of one shape, instead received {frequency.shape} "
            f"and {response.shape}"
        )
    if frequency.size < 2 * n_params:
        raise DataError(
            f"expected at least {2 * n_params} data points for this fit, instead received "
            f"{frequency.size}"
        )
    if np.any(response == 0):
        raise DataError("expected a non-zero response at every frequency, instead received zeros")


# --------------------------------------------------------------------------- the paper's form


def _paper_shape(s: NDArray[Any], log_pu: Any, log_z: Any, log_p: Any) -> NDArray[Any]:
    pu, z, p = np.exp(log_pu), np.exp(log_z), np.exp(log_p)
    out: NDArray[Any] = (s / z + 1) / ((s**2 / pu**2 - 1) * (s / p + 1))
    return out


def fit_paper_form(frequency: NDArray[Any], response: NDArray[Any]) -> FitResult:
    """Fit ``g (s/z + 1) / ((s^2/p_u^2 - 1)(s/p + 1))`` (the paper's eq. 10 structure).

    Parameters
    ----------
    frequency : ndarray, shape (k,)
        [Hz].
    response : ndarray, shape (k,)
        Measured ``G(j w)`` [m/A].

    Returns
    -------
    FitResult
        ``parameters`` = gain g [m/A] (G(0) = -g), unstable_pole, zero, pole [rad/s].
    """
    from scipy.optimize import least_squares

    f = np.asarray(frequency, dtype=float)
    g = np.asarray(response, dtype=complex)
    _check(f, g, 4)
    s = 2j * np.pi * f
    w_lo, w_hi = 2 * math.pi * f[0], 2 * math.pi * f[-1]
    # coarse grid start (vectorised): unstable pole, zero and pole over the data band and beyond
    pu0 = np.geomspace(w_lo / 3, w_hi * 3, 25)
    z0 = np.geomspace(w_lo, w_hi * 30, 12)
    p0 = np.geomspace(w_lo, w_hi * 30, 12)
    P, Z, Q = np.meshgrid(np.log(pu0), np.log(z0), np.log(p0), indexing="ij")
    shape = _paper_shape(s[None, :], P.reshape(-1, 1), Z.reshape(-1, 1), Q.reshape(-1, 1))
    gain = _real_gain(shape, g)
    cost = np.sum(np.abs((gain[:, None] * shape - g) / g) ** 2, axis=1)
    best = int(np.argmin(cost))
    x0 = np.array([P.ravel()[best], Z.ravel()[best], Q.ravel()[best]])

    def residual(x: NDArray[Any]) -> NDArray[Any]:
        sh = _paper_shape(s, x[0], x[1], x[2])
        r = (_real_gain(sh, g) * sh - g) / g
        return np.concatenate([r.real, r.imag])

    sol = least_squares(residual, x0, loss="soft_l1", f_scale=0.05, x_scale=1.0)
    pu, z, p = (float(v) for v in np.exp(sol.x))
    sh = _paper_shape(s, sol.x[0], sol.x[1], sol.x[2])
    k = float(_real_gain(sh, g))
    num_factors = ((k,), (1 / z, 1.0))
    den_factors = ((1 / pu**2, 0.0, -1.0), (1 / p, 1.0))
    num = k * np.array([1 / z, 1.0])
    den = np.polymul(den_factors[0], den_factors[1])
    fitted = k * sh
    rms, med = _errors(fitted, g)
    return FitResult(
        form="paper",
        num=num,
        den=den,
        num_factors=num_factors,
        den_factors=den_factors,
        poles=np.array([pu, -pu, -p], dtype=complex),
        zeros=np.array([-z], dtype=complex),
        parameters={"gain": k, "unstable_pole": pu, "zero": z, "pole": p, "dc_gain": -k},
        rms_relative_error=rms,
        median_relative_error=med,
        frequency=f,
        data=g,
        fitted=fitted,
    )


def _real_gain(shape: NDArray[Any], data: NDArray[Any]) -> Any:
    """Real g minimising sum |(g shape - data) / data|^2 along the last axis."""
    a = shape / data
    return np.sum(np.real(a), axis=-1) / np.sum(np.abs(a) ** 2, axis=-1)


# --------------------------------------------------------------------------- vector fitting


def _basis(s: NDArray[Any], poles: NDArray[Any]) -> NDArray[Any]:
    """Real-coefficient partial-fraction basis: one column per real pole, two per pair."""
    cols = []
    for a in poles:
        if abs(a.imag) == 0:
            cols.append(1 / (s - a.real))
        elif a.imag > 0:
            cols.append(1 / (s - a) + 1 / (s - np.conj(a)))
            cols.append(1j / (s - a) - 1j / (s - np.conj(a)))
    return np.stack(cols, axis=1)


def _relocation_matrix(poles: NDArray[Any]) -> tuple[NDArray[Any], NDArray[Any]]:
    """Real state matrix of the poles and the input vector of the sigma basis (GS 1999, App. A)."""
    blocks: list[tuple[NDArray[Any], NDArray[Any]]] = []
    for a in poles:
        if abs(a.imag) == 0:
            blocks.append((np.array([[a.real]]), np.array([1.0])))
        elif a.imag > 0:
            blocks.append(
                (np.array([[a.real, a.imag], [-a.imag, a.real]]), np.array([2.0, 0.0]))
            )
    n = sum(b[0].shape[0] for b in blocks)
    A = np.zeros((n, n))
    b = np.zeros(n)
    i = 0
    for Ab, bb in blocks:
        m = Ab.shape[0]
        A[i : i + m, i : i + m] = Ab
        b[i : i + m] = bb
        i += m
    return A, b


def _clean_poles(p: NDArray[Any]) -> NDArray[Any]:
    """Conjugate-symmetric set: nearly real poles made real, one of each pair kept with imag > 0."""
    scale = np.maximum(np.abs(p), 1e-300)
    real = np.abs(p.imag) < 1e-9 * scale
    out = list(p[real].real.astype(complex))
    cplx = p[~real]
    out += list(cplx[cplx.imag > 0])
    full = []
    for a in out:
        full.append(a)
        if a.imag > 0:
            full.append(np.conj(a))
    return np.array(full, dtype=complex)


def fit_rational(
    frequency: NDArray[Any], response: NDArray[Any], *, order: int, iterations: int = 20
) -> FitResult:
    """Vector fitting of a strictly proper rational model of a given order.

    Parameters
    ----------
    frequency : ndarray, shape (k,)
        [Hz].
    response : ndarray, shape (k,)
        [m/A].
    order : int
        Number of poles (>= 1).
    iterations : int
        Pole-relocation iterations.

    Returns
    -------
    FitResult
    """
    if order < 1:
        raise DataError(f"expected a fit order >= 1, instead received {order!r}")
    f = np.asarray(frequency, dtype=float)
    g = np.asarray(response, dtype=complex)
    _check(f, g, 2 * order)
    s = 2j * np.pi * f
    w = np.geomspace(2 * math.pi * f[0], 2 * math.pi * f[-1], max(1, order // 2))
    poles_l: list[complex] = []
    for wk in w[: order // 2]:
        poles_l += [complex(-wk / 100, wk), complex(-wk / 100, -wk)]
    if order % 2:
        poles_l.append(complex(-2 * math.pi * math.sqrt(f[0] * f[-1]), 0.0))
    poles = np.array(poles_l, dtype=complex)
    weight = 1 / np.abs(g)
    for _ in range(iterations):
        Phi = _basis(s, poles)
        M = np.hstack([Phi, -g[:, None] * Phi]) * weight[:, None]
        rhs = g * weight
        Mr = np.vstack([M.real, M.imag])
        rr = np.concatenate([rhs.real, rhs.imag])
        x = np.linalg.lstsq(Mr, rr, rcond=None)[0]
        c_sigma = x[Phi.shape[1] :]
        A, b = _relocation_matrix(poles)
        poles = _clean_poles(np.linalg.eigvals(A - np.outer(b, c_sigma)))
    Phi = _basis(s, poles)
    Mr = np.vstack([(Phi * weight[:, None]).real, (Phi * weight[:, None]).imag])
    rr = np.concatenate([(g * weight).real, (g * weight).imag])
    coef = np.linalg.lstsq(Mr, rr, rcond=None)[0]
    fitted = Phi @ coef
    # back to polynomials: sum of the basis terms over the common denominator
    den = np.real(np.poly(poles))
    num = np.zeros(len(poles))
    i = 0
    for a in poles:
        if abs(a.imag) == 0:
            rest = np.real(np.poly(poles[np.arange(len(poles)) != _index(poles, a)]))
            num = num + coef[i] * np.pad(rest, (len(num) - len(rest), 0))
            i += 1
        elif a.imag > 0:
            others = np.array([p for p in poles if not (np.isclose(p, a) or np.isclose(p, np.conj(a)))])
            rest = np.real(np.poly(others)) if others.size else np.ones(1)
            # c1 (1/(s-a) + 1/(s-a*)) + c2 (j/(s-a) - j/(s-a*)) = (2 c1 (s - Re a) - 2 c2 Im a) / |s-a|^2
            pair_num = np.array([2 * coef[i], -2 * coef[i] * a.real - 2 * coef[i + 1] * a.imag])
            term = np.polymul(pair_num, rest)
            num = num + np.pad(term, (len(num) - len(term), 0))
            i += 2
    nz = np.flatnonzero(np.abs(num) > 1e-12 * np.abs(num).max())
    num = num[nz[0] :] if nz.size else np.zeros(1)
    # the errors of the model handed back (num / den), not of its pole-residue form: the two
    # differ by the rounding of the conversion (0.1 % of the error on the fan's response)
    fitted = np.polyval(num, s) / np.polyval(den, s)
    rms, med = _errors(fitted, g)
    zeros = np.roots(num) if num.size > 1 else np.zeros(0, complex)
    return FitResult(
        form="rational",
        num=num,
        den=den,
        num_factors=(tuple(float(c) for c in num),),
        den_factors=(tuple(float(c) for c in den),),
        poles=poles,
        zeros=zeros.astype(complex),
        parameters={"order": float(order)},
        rms_relative_error=rms,
        median_relative_error=med,
        frequency=f,
        data=g,
        fitted=fitted,
    )


def _index(poles: NDArray[Any], a: complex) -> int:
    return int(np.argmin(np.abs(poles - a)))


def fit(
    frequency: NDArray[Any],
    response: NDArray[Any],
    *,
    form: FitForm = "paper",
    order: int | None = None,
) -> FitResult:
    """Fit the paper's form (eq. 10) or a rational model of ``order`` poles.

    Parameters
    ----------
    frequency : ndarray, shape (k,)
        [Hz].
    response : ndarray, shape (k,)
        [m/A].
    form : {"paper", "rational"}
    order : int, optional
        Required for ``form="rational"``.
    """
    if form == "paper":
        return fit_paper_form(frequency, response)
    if order is None:
        raise DataError("expected --order N for a rational fit, instead received none")
    return fit_rational(frequency, response, order=order)
