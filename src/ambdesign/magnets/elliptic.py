"""Complete elliptic integrals K, E, Pi in plain numpy (Carlson's symmetric forms).

``scipy.special`` costs 0.1-0.3 s to import, more than the whole budget of
``ambdesign check`` allows for the passive bearings; these vectorised
duplication algorithms need numpy only and agree with ``scipy.special`` to a
few ulp (tests/test_passive_elliptic.py).

Parameter convention: ``m = k^2`` (as ``scipy.special.ellipk``) and the
characteristic ``n`` of Pi(n | m) = int_0^{pi/2} dt / ((1 - n sin^2 t) sqrt(1 - m sin^2 t)).

References
----------
.. [1] B. C. Carlson, "Numerical computation of real or complex elliptic
   integrals", Numerical Algorithms 10 (1995) 13-26.
.. [2] NIST DLMF, sections 19.25.1 (Legendre integrals as R_F, R_D, R_J) and
   19.36.1-19.36.2 (duplication algorithms and their series).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: duplication steps: each divides the spread of the arguments by 4; with the
#: arguments of the complete integrals (0, 1 - m, 1) the fifth-order series is
#: exact to double precision after 12 steps even for 1 - m near 1e-300.
_STEPS = 12


def elliprf(x: ArrayLike, y: ArrayLike, z: ArrayLike) -> FloatArray:
    """Carlson's R_F(x, y, z) for non-negative arguments (at most one zero).

    Duplication (DLMF 19.36.1, [1] eq. 2.2-2.4), fixed step count, vectorised.
    """
    x, y, z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z)))
    a = (x + y + z) / 3.0
    for _ in range(_STEPS):
        sx, sy, sz = np.sqrt(x), np.sqrt(y), np.sqrt(z)
        lam = sx * sy + sx * sz + sy * sz
        x, y, z, a = (x + lam) / 4.0, (y + lam) / 4.0, (z + lam) / 4.0, (a + lam) / 4.0
    X = 1.0 - x / a
    Y = 1.0 - y / a
    Z = -(X + Y)
    e2 = X * Y - Z * Z
    e3 = X * Y * Z
    return np.asarray(
        (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / np.sqrt(a),
        dtype=float,
    )


def elliprd(x: ArrayLike, y: ArrayLike, z: ArrayLike) -> FloatArray:
    """Carlson's R_D(x, y, z) = R_J(x, y, z, z) (DLMF 19.36.1 with its sum term)."""
    x, y, z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z)))
    a = (x + y + 3.0 * z) / 5.0
    s = np.zeros_like(a)
    f = 1.0
    for _ in range(_STEPS):
        sx, sy, sz = np.sqrt(x), np.sqrt(y), np.sqrt(z)
        lam = sx * sy + sx * sz + sy * sz
        s = s + f / (sz * (z + lam))
        f /= 4.0
        x, y, z, a = (x + lam) / 4.0, (y + lam) / 4.0, (z + lam) / 4.0, (a + lam) / 4.0
    X = 1.0 - x / a
    Y = 1.0 - y / a
    Z = -(X + Y) / 3.0
    e2 = X * Y - 6.0 * Z * Z
    e3 = (3.0 * X * Y - 8.0 * Z * Z) * Z
    e4 = 3.0 * (X * Y - Z * Z) * Z * Z
    e5 = X * Y * Z**3
    series = (
        1.0
        - 3.0 * e2 / 14.0
        + e3 / 6.0
        + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0
    )
    return np.asarray(f * series / (a * np.sqrt(a)) + 3.0 * s, dtype=float)


def _rc1(e: FloatArray) -> FloatArray:
    """R_C(1, 1 + e) for e > -1 (DLMF 19.2.18-19.2.19), with a series near e = 0."""
    out = np.empty_like(e)
    small = np.abs(e) < 1e-4
    pos = (e > 0) & ~small
    neg = (e < 0) & ~small
    ep = e[pos]
    out[pos] = np.arctan(np.sqrt(ep)) / np.sqrt(ep)
    en = -e[neg]
    out[neg] = np.arctanh(np.sqrt(en)) / np.sqrt(en)
    es = e[small]
    out[small] = 1.0 - es / 3.0 + es * es / 5.0 - es**3 / 7.0
    return out


def elliprj(x: ArrayLike, y: ArrayLike, z: ArrayLike, p: ArrayLike) -> FloatArray:
    """Carlson's R_J(x, y, z, p) for non-negative x, y, z (at most one zero) and p > 0.

    Duplication with the R_C sum of [1] eq. 2.36-2.39 (DLMF 19.36.2).
    """
    x, y, z, p = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z, p)))
    a = (x + y + z + 2.0 * p) / 5.0
    delta = (p - x) * (p - y) * (p - z)
    s = np.zeros_like(a)
    f = 1.0
    for m in range(_STEPS):
        sx, sy, sz, sp = np.sqrt(x), np.sqrt(y), np.sqrt(z), np.sqrt(p)
        lam = sx * sy + sx * sz + sy * sz
        d = (sp + sx) * (sp + sy) * (sp + sz)
        e = delta * 4.0 ** (-3.0 * m) / (d * d)
        s = s + f * _rc1(e) / d
        f /= 4.0
        x, y, z, p = (x + lam) / 4.0, (y + lam) / 4.0, (z + lam) / 4.0, (p + lam) / 4.0
        a = (a + lam) / 4.0
    X = 1.0 - x / a
    Y = 1.0 - y / a
    Z = 1.0 - z / a
    P = -(X + Y + Z) / 2.0
    e2 = X * Y + X * Z + Y * Z - 3.0 * P * P
    e3 = X * Y * Z + 2.0 * e2 * P + 4.0 * P**3
    e4 = (2.0 * X * Y * Z + e2 * P + 3.0 * P**3) * P
    e5 = X * Y * Z * P * P
    series = (
        1.0
        - 3.0 * e2 / 14.0
        + e3 / 6.0
        + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0
    )
    return np.asarray(f * series / (a * np.sqrt(a)) + 6.0 * s, dtype=float)


def ellipk(m: ArrayLike) -> FloatArray:
    """Complete elliptic integral of the first kind K(m), 0 <= m < 1 (DLMF 19.25.1)."""
    m = np.asarray(m, dtype=float)
    return elliprf(0.0, 1.0 - m, 1.0)


def ellipe(m: ArrayLike) -> FloatArray:
    """Complete elliptic integral of the second kind E(m), 0 <= m <= 1 (DLMF 19.25.1)."""
    m = np.asarray(m, dtype=float)
    y = 1.0 - m
    return np.asarray(elliprf(0.0, y, 1.0) - m / 3.0 * elliprd(0.0, y, 1.0), dtype=float)


def ellipkm_e(m: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """K(m) and E(m) together by the arithmetic-geometric mean (DLMF 19.8.1, 19.8.6).

    K = pi / (2 AGM(1, sqrt(1 - m))), E = K (1 - sum_n 2^(n-1) c_n^2) with
    c_0^2 = m, c_(n+1) = (a_n - b_n) / 2; quadratic convergence: 9 steps reach
    double precision for 1 - m down to 1e-16 (tests compare with scipy.special).
    """
    m = np.asarray(m, dtype=float)
    a = np.ones_like(m)
    b = np.sqrt(1.0 - m)
    s = 0.5 * m
    f = 0.5
    for _ in range(9):
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), np.sqrt(a * b)
        f *= 2.0
        s = s + f * c * c
    k = np.pi / (2.0 * a)
    return k, np.asarray(k * (1.0 - s), dtype=float)


def ellippi(n: ArrayLike, m: ArrayLike) -> FloatArray:
    """Complete elliptic integral of the third kind Pi(n | m), n < 1, 0 <= m < 1.

    Pi(n | m) = K(m) + (n / 3) R_J(0, 1 - m, 1, 1 - n) (DLMF 19.25.2).
    """
    n = np.asarray(n, dtype=float)
    m = np.asarray(m, dtype=float)
    return np.asarray(ellipk(m) + n / 3.0 * elliprj(0.0, 1.0 - m, 1.0, 1.0 - n), dtype=float)
