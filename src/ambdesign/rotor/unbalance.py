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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design
from ambdesign.rotor.rigid import RotorModel

if TYPE_CHECKING:
    from ambdesign.rotor.modes import ModelStack

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def steady_response(model: RotorModel, speed: FloatArray) -> ComplexArray:
    """Complex whirl amplitudes U at each speed (:func:`steady_response_batch` of one).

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
    from ambdesign.rotor.modes import ModelStack

    return steady_response_batch(ModelStack.of([model]), np.asarray(speed, dtype=float)[None])[0]


def steady_response_batch(stack: ModelStack, speed: FloatArray) -> ComplexArray:
    """Complex whirl amplitudes of every variant at each of its speeds, one stacked Cramer's rule.

    Parameters
    ----------
    stack : ModelStack
    speed : ndarray, shape (v, n)
        [rad/s].

    Returns
    -------
    ndarray, shape (v, n, 2)
        ``[U_r, U_phi]`` (inf at an undamped resonance).
    """
    w = np.asarray(speed, dtype=float)
    w2 = w**2
    jw = 1j * w

    def entry(i: int, j: int) -> ComplexArray:
        """(Kc - W^2 Mc + j W (Dc + W Gc))_ij at every speed, (v, n); Gc = -j I_a diag(0, 1)."""
        k, m = stack.stiffness_matrix[:, None, i, j], stack.mass_matrix[:, None, i, j]
        d = stack.damping_matrix[:, None, i, j]
        if (i, j) != (1, 1):
            out: ComplexArray = k - w2 * m + jw * d
            return out
        g = stack.gyroscopic_matrix[:, None, i, j]
        return k - w2 * m + jw * (d + w * g)

    # entries 01 and 10 both: the modal damping Mc Phi Z Phi^T Mc is symmetric only to rounding
    a, b, c, d = entry(0, 0), entry(0, 1), entry(1, 0), entry(1, 1)
    f0, f1 = stack.unbalance[:, None, 0] * w2, stack.unbalance[:, None, 1] * w2
    det = a * d - b * c
    u = np.empty((*w.shape, 2), complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        u[..., 0] = (d * f0 - b * f1) / det
        u[..., 1] = (a * f1 - c * f0) / det
    out: ComplexArray = np.where(np.isfinite(u), u, np.inf)
    return out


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
        Steady limit of the binding plane [m] (the plane's, or the gate's from the spec).
    rated_speed : float
        [rad/s].
    at_rated : float
        Amplitude of the binding plane at rated speed [m].
    rated_displacement : ndarray, shape (p,)
        Amplitude at each plane at rated speed [m].
    excluded : tuple of (float, float)
        Speed bands excluded as transient resonances [rad/s].
    worst : float
        Amplitude of the binding plane, the plane and speed where amplitude /
        limit is largest over the operating range outside the excluded bands
        and at rated speed [m].
    worst_speed : float
        Where it occurs [rad/s].
    worst_plane : str
        The binding plane.
    plane_limits : tuple of float
        Steady limit of each plane [m].
    plane_worst : ndarray, shape (p,)
        Each plane's largest amplitude over the same speeds [m].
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
    plane_limits: tuple[float, ...] = ()
    plane_worst: FloatArray = dataclasses.field(default_factory=lambda: np.zeros(0))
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
            "planes": [
                {"name": n, "z": z, "limit": lim, "worst": _json(float(x))}
                for n, z, lim, x in zip(
                    self.plane_names, self.plane_z, self.plane_limits, self.plane_worst, strict=True
                )
            ],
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


def _json(x: float) -> float | None:
    """A finite number, or None (a divergent rotor has no amplitude)."""
    return x if np.isfinite(x) else None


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


def unbalance_response_batch(
    models: Sequence[RotorModel],
    speeds: Sequence[FloatArray],
    *,
    rated_speeds: Sequence[float],
    limits: Sequence[float | None],
    operating_ranges: Sequence[tuple[float, float]],
    excluded: Sequence[Sequence[tuple[float, float]]] | None = None,
) -> list[UnbalanceResponse]:
    """Steady unbalance responses of many rotor models, one stacked solve per grid length.

    Parameters
    ----------
    models : sequence of RotorModel
    speeds : sequence of ndarray, shape (n_i,)
        Each variant's speeds [rad/s].
    rated_speeds : sequence of float
        Rated speed [rad/s] of each (always checked).
    limits : sequence of float or None
        The gate's limit from the spec [m] for every plane of each, None: each
        plane's own (:class:`ambdesign.rotor.rigid.Plane`).
    operating_ranges : sequence of (float, float)
        [rad/s].
    excluded : sequence of sequence of (float, float), optional
        Each variant's transient-resonance speed bands, not checked [rad/s].

    Returns
    -------
    list of UnbalanceResponse
    """
    from ambdesign.rotor.campbell import _groups
    from ambdesign.rotor.modes import ModelStack

    v = len(models)
    bands_all = [tuple(b) for b in excluded] if excluded is not None else [()] * v
    grids = [np.asarray(w, dtype=float) for w in speeds]
    out: list[UnbalanceResponse | None] = [None] * v
    for idx in _groups(grids).values():
        ms = [models[i] for i in idx]
        stack = ModelStack.of(ms)
        w = np.stack([grids[i] for i in idx])
        u = steady_response_batch(stack, w)  # (g, n, 2)
        rated_w = np.array([rated_speeds[i] for i in idx], dtype=float)[:, None]
        u_rated = steady_response_batch(stack, rated_w)  # (g, 1, 2)
        width = max(len(m.planes) for m in ms)
        z = np.full((len(idx), width), np.nan)
        lim = np.full((len(idx), width), np.nan)
        for j, (i, m) in enumerate(zip(idx, ms, strict=True)):
            z[j, : len(m.planes)] = [p.z for p in m.planes]
            lim[j, : len(m.planes)] = _limits(m, limits[i])
        valid = ~np.isnan(z)
        disp = _plane_amplitudes(z, u)  # (g, n, p)
        rated = _plane_amplitudes(z, u_rated)[:, 0]  # (g, p)
        lo = np.array([operating_ranges[i][0] for i in idx])[:, None]
        hi = np.array([operating_ranges[i][1] for i in idx])[:, None]
        keep = (w >= lo) & (w <= hi)
        nb = max((len(bands_all[i]) for i in idx), default=0)
        if nb:
            bands = np.full((len(idx), nb, 2), np.nan)
            for j, i in enumerate(idx):
                if bands_all[i]:
                    bands[j, : len(bands_all[i])] = bands_all[i]
            inside = (w[:, :, None] >= bands[:, None, :, 0]) & (w[:, :, None] <= bands[:, None, :, 1])
            keep &= ~inside.any(axis=-1)
        # orbit / limit: the binding plane is where it is largest, not where the orbit is
        with np.errstate(invalid="ignore"):
            r_ratio = np.where(valid, rated / lim, -np.inf)
            ratio = np.where(keep[:, :, None] & valid[:, None, :], disp / lim[:, None, :], -np.inf)
        r_arg = np.argmax(r_ratio, axis=-1)
        rows = np.arange(len(idx))
        r_max = r_ratio[rows, r_arg]
        sub = ratio.reshape(len(idx), -1)
        flat = np.argmax(sub, axis=-1)
        s_max = sub[rows, flat]
        # worst over the kept speeds when above the rated speed's (nan compares as the old argmax did)
        over = keep.any(axis=-1) & (s_max > r_max)
        k_at, p_at = np.divmod(flat, width)
        # each plane's largest orbit where the rotor dwells (kept speeds and rated speed)
        per = np.maximum(np.where(keep[:, :, None], disp, -np.inf).max(axis=1), rated)  # (g, p)
        for j, i in enumerate(idx):
            m = ms[j]
            p = len(m.planes)
            names = tuple(pl.name for pl in m.planes)
            if over[j]:
                k, q = int(k_at[j]), int(p_at[j])
                worst, worst_speed = float(disp[j, k, q]), float(w[j, k])
            else:
                q = int(r_arg[j])
                worst, worst_speed = float(rated[j, q]), rated_speeds[i]
            out[i] = UnbalanceResponse(
                speed=w[j],
                radial=np.abs(u[j, :, 0]),
                tilt=np.abs(u[j, :, 1]),
                plane_names=names,
                plane_z=tuple(pl.z for pl in m.planes),
                displacement=disp[j, :, :p],
                limit=float(lim[j, q]),
                rated_speed=rated_speeds[i],
                at_rated=float(rated[j, q]),
                rated_displacement=rated[j, :p],
                excluded=bands_all[i],
                worst=worst,
                worst_speed=worst_speed,
                worst_plane=names[q],
                plane_limits=tuple(float(x) for x in lim[j, :p]),
                plane_worst=per[j, :p],
            )
    return [r for r in out if r is not None]


def _limits(model: RotorModel, override: float | None) -> list[float]:
    """Each plane's steady limit [m]: the gate's limit from the spec for every plane, else the plane's own."""
    return [p.limit if override is None else override for p in model.planes]


def _plane_amplitudes(z: FloatArray, u: ComplexArray) -> FloatArray:
    """|u_r + z u_phi| at planes z (v, p) for responses u (v, n, 2) -> (v, n, p) [m]."""
    out: FloatArray = np.abs(u[..., :1] + z[:, None, :] * u[..., 1:2])
    return out


def unbalance_response(
    model: RotorModel,
    speed: FloatArray,
    *,
    rated_speed: float,
    limit: float | None = None,
    operating_range: tuple[float, float],
    excluded: list[tuple[float, float]] | tuple[tuple[float, float], ...] = (),
) -> UnbalanceResponse:
    """Steady unbalance response and its worst amplitude where the rotor dwells (a batch of one).

    Parameters
    ----------
    model : RotorModel
    speed : ndarray, shape (n,)
        [rad/s].
    rated_speed : float
        [rad/s] (always checked).
    limit : float, optional
        Vibration limit at every plane [m] (default each plane's own).
    operating_range : (float, float)
        [rad/s].
    excluded : sequence of (float, float)
        Transient-resonance speed bands not checked [rad/s].
    """
    return unbalance_response_batch(
        [model],
        [speed],
        rated_speeds=[rated_speed],
        limits=[limit],
        operating_ranges=[operating_range],
        excluded=[tuple(excluded)],
    )[0]


def analyse(design: Design, results: Any) -> UnbalanceResponse:
    """Analysis entry point ``unbalance`` (:func:`analyse_batch` of one)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[UnbalanceResponse]:
    """Batch entry point of ``unbalance`` (uses ``results["campbell"]`` for the transient bands)."""
    from ambdesign.rotor.campbell import speed_grid
    from ambdesign.rotor.rigid import analyse_model

    models = [analyse_model(d, r) for d, r in zip(designs, results, strict=True)]
    ops = [(d.analysis.operating_min, d.analysis.operating_max) for d in designs]
    outs = unbalance_response_batch(
        models,
        [speed_grid(d) for d in designs],
        rated_speeds=[d.rotor.rated_speed for d in designs],
        limits=[_override(d) for d in designs],
        operating_ranges=ops,
        excluded=[
            transient_bands(r["campbell"], d.rotor.rated_speed, op)
            for d, r, op in zip(designs, results, ops, strict=True)
        ],
    )
    return [
        _with_stability(out, model, stable=bool(r["static_stability"].stable))
        for out, model, r in zip(outs, models, results, strict=True)
    ]


def _override(design: Design) -> float | None:
    """The ``unbalance-amplitude`` limit the spec sets for every plane, or None."""
    cfg = design.gates.get("unbalance-amplitude")
    return None if cfg is None else cfg.limit


def _with_stability(out: UnbalanceResponse, model: RotorModel, *, stable: bool) -> UnbalanceResponse:
    """The response with the model's note; a divergent rotor keeps the speeds and drops every amplitude."""
    if stable:
        return dataclasses.replace(out, note=model.note)
    # a divergent rotor has no steady response
    nan = np.full_like(out.radial, np.nan)
    return dataclasses.replace(
        out,
        radial=nan,
        tilt=nan.copy(),
        displacement=np.full_like(out.displacement, np.nan),
        at_rated=float("nan"),
        rated_displacement=np.full_like(out.rated_displacement, np.nan),
        plane_worst=np.full_like(out.plane_worst, np.nan),
        worst=float("nan"),
        worst_speed=float("nan"),
        worst_plane="",
        stable=False,
        note=model.note,
    )
