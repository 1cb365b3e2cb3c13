"""Steady unbalance response against spin speed (the paper's Figure 15 quantity).

At constant speed W the unbalance forcing ``Fc W^2 e^{j W t}`` of
:mod:`ambdesign.rotor.rigid` drives a circular forward whirl ``u = U e^{j W t}``
with

    (Kc - W^2 Mc + j W (Dc + W Gc)) U = Fc W^2

(one batched 2x2 solve over all speeds, Cramer's rule). ``|U[0]|`` is the
radial amplitude of the pivot O, ``|U[1]|`` the tilt amplitude [rad], and
``|U[0] + z U[1]|`` the radial amplitude at the plane at height z, which is
what the bearing gap sees (Yeh 2015, eq. 1-4; for the fixed-point model
the undamped radial part is eq. 1's m e W^2 / (k_r - m W^2)).

Transient resonances: a forward synchronous critical speed (one the
unbalance drives) below the rated speed is passed during the run-up; the
machine does not dwell there, and :mod:`ambdesign.rotor.runup` checks the
amplitude while passing it. The steady check excludes a band around each,
of the API 684 required separation margin (:func:`ambdesign.rotor.campbell.required_margin`)
on either side; the rated speed itself is always checked.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor.rigid import RotorModel

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def steady_response(model: RotorModel, speed: FloatArray) -> ComplexArray:
    """Complex whirl amplitudes U at each speed.

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        [rad/s].

    Returns
    -------
    ndarray, shape (n, 2)
        ``[U_r, U_phi]``: displacement of O [m] and tilt [rad], complex
        (inf at an undamped resonance).
    """
    w = np.asarray(speed, dtype=float)[:, None, None]
    dyn = (
        model.stiffness_matrix
        - w**2 * model.mass_matrix
        + 1j * w * (model.damping_matrix + w * model.gyroscopic_matrix())
    )
    f = model.unbalance[None, :] * (w[:, :, 0] ** 2)
    a, b, c, d = dyn[:, 0, 0], dyn[:, 0, 1], dyn[:, 1, 0], dyn[:, 1, 1]
    det = a * d - b * c
    with np.errstate(divide="ignore", invalid="ignore"):
        u0 = (d * f[:, 0] - b * f[:, 1]) / det
        u1 = (a * f[:, 1] - c * f[:, 0]) / det
    u = np.stack([u0, u1], axis=1)
    return np.where(np.isfinite(u), u, np.inf)


@dataclass(frozen=True)
class UnbalanceResponse:
    """Steady unbalance response of a design.

    Attributes
    ----------
    speed : ndarray, shape (n,)
        [rad/s].
    radial : ndarray, shape (n,)
        Radial amplitude of the pivot O [m] (the fixed-point model's translation).
    tilt : ndarray, shape (n,)
        Tilt amplitude [rad].
    plane_names : tuple of str
    plane_z : tuple of float
        Heights of the checked planes [m].
    displacement : ndarray, shape (n, p)
        Radial amplitude at each plane [m].
    limit : float
        Rotor.vibration_limit [m].
    rated_speed : float
        [rad/s].
    at_rated : float
        Largest plane amplitude at rated speed [m].
    rated_displacement : ndarray, shape (p,)
        Amplitude at each plane at rated speed [m].
    excluded : tuple of (float, float)
        Speed bands excluded as transient resonances [rad/s].
    worst : float
        Largest plane amplitude over the operating range outside the
        excluded bands, and at rated speed [m].
    worst_speed : float
        Where it occurs [rad/s].
    worst_plane : str
    stable : bool
        False for a statically unstable rotor (:mod:`ambdesign.rotor.stability`):
        no steady response exists, every amplitude is nan.
    note : str
        The rotor model's note.
    """

    speed: FloatArray
    radial: FloatArray
    tilt: FloatArray
    plane_names: tuple[str, ...]
    plane_z: tuple[float, ...]
    displacement: FloatArray
    limit: float
    rated_speed: float
    at_rated: float
    rated_displacement: FloatArray
    excluded: tuple[tuple[float, float], ...]
    worst: float
    worst_speed: float
    worst_plane: str
    stable: bool = True
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return {
            "stable": self.stable,
            "model": self.note,
            "speed": self.speed.tolist(),
            "radial": self.radial.tolist(),
            "tilt": self.tilt.tolist(),
            "planes": [{"name": n, "z": z} for n, z in zip(self.plane_names, self.plane_z, strict=True)],
            "displacement": self.displacement.T.tolist(),
            "limit": self.limit,
            "rated_speed": self.rated_speed,
            "at_rated": self.at_rated,
            "rated_displacement": self.rated_displacement.tolist(),
            "excluded": [list(b) for b in self.excluded],
            "worst": self.worst,
            "worst_speed": self.worst_speed,
            "worst_plane": self.worst_plane,
        }


def plane_amplitudes(model: RotorModel, u: ComplexArray) -> FloatArray:
    """|u_r + z u_phi| at every plane of the model, (n, 2) -> (n, p) [m]."""
    z = np.array([p.z for p in model.planes])
    out: FloatArray = np.abs(u[:, :1] + z[None, :] * u[:, 1:2])
    return out


def transient_bands(
    campbell: Any, rated_speed: float, operating_range: tuple[float, float]
) -> list[tuple[float, float]]:
    """Speed bands around the unbalance-driven critical speeds passed below rated speed.

    A band is ``N_c (1 +- SM)`` with SM the API 684 required margin of that
    critical speed, for forward 1x critical speeds inside the operating range
    and below rated speed.
    """
    lo, hi = operating_range
    bands = []
    for c in campbell.critical_speeds:
        if c.unbalance_excited and lo <= c.speed < rated_speed and c.speed <= hi:
            sm = c.required_margin
            bands.append((c.speed * (1 - sm), c.speed * (1 + sm)))
    return bands


def unbalance_response(
    model: RotorModel,
    speed: FloatArray,
    *,
    rated_speed: float,
    limit: float,
    operating_range: tuple[float, float],
    excluded: list[tuple[float, float]] | tuple[tuple[float, float], ...] = (),
) -> UnbalanceResponse:
    """Steady unbalance response and its worst amplitude where the rotor dwells.

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        [rad/s].
    rated_speed : float
        [rad/s] (always checked).
    limit : float
        Vibration limit [m].
    operating_range : (float, float)
        [rad/s].
    excluded : sequence of (float, float)
        Transient-resonance speed bands not checked [rad/s].
    """
    w = np.asarray(speed, dtype=float)
    u = steady_response(model, w)
    disp = plane_amplitudes(model, u)
    rated = plane_amplitudes(model, steady_response(model, np.array([rated_speed])))[0]
    lo, hi = operating_range
    keep = (w >= lo) & (w <= hi)
    for a, b in excluded:
        keep &= ~((w >= a) & (w <= b))
    names = tuple(p.name for p in model.planes)
    worst, worst_speed, worst_plane = float(rated.max()), rated_speed, names[int(rated.argmax())]
    if keep.any():
        sub = disp[keep]
        k, p = np.unravel_index(int(np.argmax(sub)), sub.shape)
        if sub[k, p] > worst:
            worst, worst_speed, worst_plane = float(sub[k, p]), float(w[keep][k]), names[p]
    return UnbalanceResponse(
        speed=w,
        radial=np.abs(u[:, 0]),
        tilt=np.abs(u[:, 1]),
        plane_names=names,
        plane_z=tuple(p.z for p in model.planes),
        displacement=disp,
        limit=limit,
        rated_speed=rated_speed,
        at_rated=float(rated.max()),
        rated_displacement=rated,
        excluded=tuple(excluded),
        worst=worst,
        worst_speed=worst_speed,
        worst_plane=worst_plane,
    )


def analyse(design: Design, results: Any) -> UnbalanceResponse:
    """Analysis entry point ``unbalance`` (uses ``results["campbell"]`` for the transient bands)."""
    from ambdesign.rotor.campbell import speed_grid
    from ambdesign.rotor.rigid import analyse_model

    rotor = design.rotor
    op = (design.analysis.operating_min, design.analysis.operating_max)
    model = analyse_model(design, results)
    bands = transient_bands(results["campbell"], rotor.rated_speed, op)
    out = unbalance_response(
        model,
        speed_grid(design),
        rated_speed=rotor.rated_speed,
        limit=rotor.vibration_limit,
        operating_range=op,
        excluded=bands,
    )
    if results["static_stability"].stable:
        return dataclasses.replace(out, note=model.note)
    # a divergent rotor has no steady response: keep the speeds, drop every amplitude
    nan = np.full_like(out.radial, np.nan)
    return dataclasses.replace(
        out,
        radial=nan,
        tilt=nan.copy(),
        displacement=np.full_like(out.displacement, np.nan),
        at_rated=float("nan"),
        rated_displacement=np.full_like(out.rated_displacement, np.nan),
        worst=float("nan"),
        worst_speed=float("nan"),
        worst_plane="",
        stable=False,
        note=model.note,
    )
