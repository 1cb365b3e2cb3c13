"""Remedies the tool has checked: a change applied to a copy of the design and re-evaluated.

A gate's "Fix:" sentence names only a change that this module has applied to
a copy of the design, whose gates it has evaluated again: the gate passes with
it, and the sentence says which other error gates the change moves across
their limits. Each remedy is data (:class:`Remedy`) and :func:`apply` is the
one way to make its change, so a test can apply the remedy as printed (its
rounded numbers) and check the gate.

Only the error gates are evaluated again (the verdict's). Static stability
(:mod:`ambdesign.gates.stiffness`) has three kinds:

- **added radial stiffness** dk at a plane z, as a stated passive bearing
  (radial stiffness dk, tilt stiffness dk z^2 about O, no tilt stiffness of
  its own, axial instability 2 dk by Earnshaw's k_p = 2 k_r for rigid
  magnets, no axial force, position z). About O a radial stiffness k at
  plane z adds k z^2 to the tilt stiffness and k z to the coupling, so for
  the free rotor (``K = [[k_r, c], [c, K_t]]``, ``K_t = k_t - m g L``)
  ``det K`` grows by ``dk (k_r z^2 - 2 c z + K_t)``, exactly linear in dk, and
  the least dk at z is ``|det K| / (k_r z^2 - 2 c z + K_t)`` where that is
  positive (:func:`least_added_stiffness`; the fixed-point model adds dk to
  k_r and dk z^2 to K_t alone). The plane is searched over the rotor's
  length (:func:`rotor_span`), not only at a few planes;
- **a bearing's plane moved** by d (:func:`ambdesign.rotor.stability.plane_move`,
  the free rotor only). With stated stiffnesses the spec's numbers about O
  move with the plane, consistently: the position becomes z + d and the
  stated tilt stiffness about O grows by ``k (2 z d + d^2) + F d`` (the
  identity above, plus the moment of the bearing's axial force F); with
  ring geometry every ring of the bearing moves by d and the ring model
  recomputes the rest;
- **a stated tilt stiffness raised** about O by x (a bearing whose stated
  values the analyses use): with ``k_r > 0`` the matrix is definite when
  ``x > c^2 / k_r - K_t``.

The printed numbers are rounded outwards (a stiffness up, a move away from
zero) and 1 % beyond the exact threshold, so the change as printed passes;
it is re-evaluated with exactly those numbers. Where several remedies pass,
they are listed smallest first by the relative change of one spec value: the
added stiffness over the design's total radial stiffness, a move over the
plane's height above O.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.model import Design, PassiveBearing, Ring, StatedBearingProperties

FloatArray = NDArray[np.float64]

#: beyond the exact threshold, so that the rounded remedy is not on the limit
MARGIN = 0.01
#: planes of the added-stiffness search over the rotor's length (the ends included)
SPAN_POINTS = 401
#: name of the bearing an added-stiffness remedy adds
ADDED = "added"


@dataclass(frozen=True)
class Remedy:
    """One change of a design, as printed.

    Attributes
    ----------
    kind : {"add-stiffness", "move-plane", "raise-tilt"}
    bearing : str
        The bearing moved (``"move-plane"``), added (``"add-stiffness"``) or
        whose stated tilt stiffness is raised (``"raise-tilt"``).
    stiffness : float
        Radial stiffness added [N/m] (``"add-stiffness"``), tilt stiffness
        added about O [N m/rad] (``"raise-tilt"``); 0 otherwise.
    z : float
        Plane of the added stiffness [m] (``"add-stiffness"``) or the move d [m].
    relative : float
        The measure remedies are ordered by: dk / k_r total, |d| / |z_i|, or
        the added tilt stiffness over the bearing's stated one.
    exact : float
        The exact threshold the printed number rounds beyond [N/m or m].
    """

    kind: Literal["add-stiffness", "move-plane", "raise-tilt"]
    bearing: str
    stiffness: float
    z: float
    relative: float
    exact: float

    def text(self, design: Design) -> str:
        """The change in the spec's words, with the numbers as :func:`apply` uses them."""
        if self.kind == "add-stiffness":
            return (
                f"add {self.stiffness:,.0f} N/m of radial stiffness at z = {self.z * 1e3:.4g} mm "
                f"(a stated passive bearing there: tilt stiffness k z^2 = "
                f"{self.stiffness * self.z**2:.4g} N m/rad about O, axial instability 2 k; the least over "
                f"the rotor's length is {self.exact:,.0f} N/m)"
            )
        b = _bearing(design, self.bearing)
        if self.kind == "raise-tilt":
            assert b.stated is not None
            return (
                f"raise bearing {b.name}'s stated tilt stiffness about O by {self.stiffness:.4g} N m/rad "
                f"to {b.stated.tilt_stiffness + self.stiffness:.6g} N m/rad (the least is "
                f"{self.exact:.4g} N m/rad)"
            )
        where = f"{self.z * 1e3:+.4g} mm"
        if _moves_rings(b):
            return f"move bearing {b.name}'s rings (rotor and stator) by {where}"
        st = _moved_stated(design, b, self.z)
        return (
            f"move bearing {b.name}'s plane by {where} to z = {st[0] * 1e3:.4g} mm with its stated tilt "
            f"stiffness about O moved with it to {st[1].tilt_stiffness:.6g} N m/rad (k (2 z d + d^2) + F d)"
        )


def _bearing(design: Design, name: str) -> PassiveBearing:
    return next(b for b in design.passive_bearings if b.name == name)


def _moves_rings(b: PassiveBearing) -> bool:
    """Whether the analyses read this bearing's rings (then a move moves the rings)."""
    return b.has_geometry and b.position is None and b.use in {"geometry", "auto"}


def _moved_stated(design: Design, b: PassiveBearing, d: float) -> tuple[float, StatedBearingProperties]:
    """The bearing's position and stated properties after a move by d (the identity of the module)."""
    from ambdesign.rotor.rigid import bearing_plane

    assert b.stated is not None
    z, _ = bearing_plane(b)
    assert z is not None
    k, f = b.stated.radial_stiffness, b.stated.axial_force
    tilt = b.stated.tilt_stiffness + k * (2.0 * z * d + d * d) + f * d
    return z + d, dataclasses.replace(b.stated, tilt_stiffness=tilt)


def apply(design: Design, remedy: Remedy) -> Design:
    """The design with the remedy's change made (the numbers as printed)."""
    if remedy.kind == "add-stiffness":
        k, z = remedy.stiffness, remedy.z
        added = PassiveBearing(
            name=ADDED,
            stated=StatedBearingProperties(k, k * z * z, 2.0 * k, 0.0),
            position=z,
            use="stated",
        )
        return dataclasses.replace(design, passive_bearings=(*design.passive_bearings, added))
    out = []
    for b in design.passive_bearings:
        if b.name != remedy.bearing:
            out.append(b)
        elif remedy.kind == "raise-tilt":
            assert b.stated is not None
            tilt = float(f"{b.stated.tilt_stiffness + remedy.stiffness:.6g}")  # as printed
            out.append(dataclasses.replace(b, stated=dataclasses.replace(b.stated, tilt_stiffness=tilt)))
        elif _moves_rings(b):
            out.append(
                dataclasses.replace(
                    b,
                    rotor_rings=_shifted(b.rotor_rings, remedy.z),
                    stator_rings=_shifted(b.stator_rings, remedy.z),
                )
            )
        else:
            z, stated = _moved_stated(design, b, remedy.z)
            tilt = float(f"{stated.tilt_stiffness:.6g}")  # as printed
            out.append(
                dataclasses.replace(
                    b,
                    position=float(f"{z * 1e3:.4g}") * 1e-3,
                    stated=dataclasses.replace(stated, tilt_stiffness=tilt),
                )
            )
    return dataclasses.replace(design, passive_bearings=tuple(out))


def _shifted(rings: Sequence[Ring], d: float) -> tuple[Ring, ...]:
    return tuple(dataclasses.replace(r, z=r.z + d) for r in rings)


def rotor_span(design: Design) -> tuple[float, float]:
    """The rotor's axial extent [m]: its rings, bearing planes, O, the CG and the clearance planes."""
    from ambdesign.rotor.clearance import clearances
    from ambdesign.rotor.rigid import bearing_plane

    zs = [0.0, design.rotor.cg_to_pivot]
    if design.active_bearing.position is not None:
        zs.append(design.active_bearing.position)
    for b in design.passive_bearings:
        zs.extend(r.z + s * r.height / 2 for r in b.rotor_rings for s in (-1.0, 1.0))
        if b.position is not None or not b.has_geometry:
            z, _ = bearing_plane(b)
            if z is not None:
                zs.append(z)
    zs.extend(c.z for c in clearances(design))
    return min(zs), max(zs)


def least_added_stiffness(stiffness: FloatArray, z: FloatArray, *, coupled: bool) -> FloatArray:
    """Least radial stiffness at each plane z making ``stiffness`` positive definite [N/m] (inf: none).

    Coupled (free rotor): the smallest dk >= 0 with ``k_r + dk > 0`` and
    ``det K + dk q(z) > 0``, ``q(z) = k_r z^2 - 2 c z + K_t`` (the module
    docstring): ``max(-k_r, -det K / q)`` where q > 0; where q <= 0 and det K
    <= 0 none. Decoupled (fixed-point): ``max(-k_r, -K_t / z^2)``.

    Parameters
    ----------
    stiffness : ndarray, shape (2, 2)
        Kc about O [N/m, N, N m].
    z : ndarray, shape (n,)
        Planes [m].
    """
    kr, c, kt = float(stiffness[0, 0]), float(stiffness[0, 1]), float(stiffness[1, 1])
    z = np.asarray(z, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if coupled:
            det = kr * kt - c * c
            q = kr * z * z - 2.0 * c * z + kt
            need = np.where(q > 0, -det / q, np.where(det > 0, 0.0, np.inf))
        else:
            need = np.where(kt > 0, 0.0, np.where(z != 0, -kt / (z * z), np.inf))
        out: FloatArray = np.maximum(np.maximum(need, -kr), 0.0)
    return out


def _round_up(x: float) -> float:
    """x rounded up at its third significant digit."""
    if x <= 0 or not math.isfinite(x):
        return x
    step = 10.0 ** (math.floor(math.log10(x)) - 2)
    return math.ceil(x / step) * step


def _round_out(x: float) -> float:
    """A length rounded away from zero to 0.1 mm."""
    return math.copysign(math.ceil(abs(x) * 1e4 - 1e-9) / 1e4, x)


def stability_candidates(design: Design, results: Any) -> list[Remedy]:
    """The static-stability remedies to check, least first (not yet evaluated)."""
    s = results["static_stability"]
    model = results["rotor_model"]
    k = s.stiffness_matrix
    lo, hi = rotor_span(design)
    z = np.unique(np.concatenate([np.linspace(lo, hi, SPAN_POINTS), [lo, hi, 0.0]]))
    z = z[(z >= lo) & (z <= hi)]
    need = least_added_stiffness(k, z, coupled=model.assembly == "free")
    out: list[Remedy] = []
    total = max(abs(s.radial_stiffness), 1.0)
    if np.isfinite(need).any():
        i = int(np.argmin(np.where(np.isfinite(need), need, np.inf)))
        exact = float(need[i])
        if exact > 0:
            dk = _round_up(exact * (1.0 + MARGIN))
            out.append(Remedy("add-stiffness", ADDED, dk, float(round(z[i], 4)), dk / total, exact))
    if s.move_bearing and math.isfinite(s.move):
        b = _bearing(design, s.move_bearing)
        if b.stated is not None or _moves_rings(b):
            d = _round_out(s.move * (1.0 + MARGIN))
            station = next(st for st in model.stations or () if st.name == b.name)
            rel = abs(d) / max(abs(station.position), 1e-3)
            out.append(Remedy("move-plane", b.name, 0.0, d, rel, float(s.move)))
    tilt = _raise_tilt(design, results)
    if tilt is not None:
        out.append(tilt)
    return sorted(out, key=lambda r: r.relative)


def _raise_tilt(design: Design, results: Any) -> Remedy | None:
    """More stated tilt stiffness about O on the stiffest-in-tilt stated bearing the analyses use.

    ``K_t + x`` with ``k_r > 0``: positive definite when ``x > c^2 / k_r - K_t = -det K / k_r``
    (fixed-point: c = 0, ``x > -K_t``).
    """
    s = results["static_stability"]
    if s.radial_stiffness <= 0:
        return None
    used = [p.name for p in results["bearings"].passive if p.source == "stated"]
    stated = [b for b in design.passive_bearings if b.name in used and b.stated is not None]
    if not stated:
        return None
    b = max(stated, key=lambda x: abs(x.stated.tilt_stiffness) if x.stated else 0.0)
    assert b.stated is not None
    det = s.radial_stiffness * s.tilt_stiffness - s.coupling**2
    exact = -det / s.radial_stiffness
    if not exact > 0:
        return None
    x = _round_up(exact * (1.0 + MARGIN))
    return Remedy("raise-tilt", b.name, x, 0.0, x / max(abs(b.stated.tilt_stiffness), 1e-3), exact)


@dataclass(frozen=True)
class Checked:
    """A remedy and what the re-evaluation of the changed copy found.

    Attributes
    ----------
    remedy : Remedy
    passes : bool
        The gate passes on the changed copy.
    moved : tuple of (str, str)
        Other error gates whose status the change moves: (gate id, new status).
    """

    remedy: Remedy
    passes: bool
    moved: tuple[tuple[str, str], ...]

    def text(self, design: Design) -> str:
        """The remedy's sentence with what else it moves."""
        head = self.remedy.text(design)
        if not self.moved:
            return head + "; no other error gate moves across its limit"
        parts = []
        for status in ("pass", "fail"):
            ids = [g for g, st in self.moved if st == status]
            if ids:
                parts.append(f"{', '.join(ids)} {status}")
        return f"{head}; it also makes {' and '.join(parts)}"


def check(design: Design, results: Any, gate_id: str, candidates: Sequence[Remedy]) -> list[Checked]:
    """Apply each remedy to a copy of the design and evaluate every gate of the copies (one batch group).

    Returns the remedies whose copy passes ``gate_id``, in the order given.
    The other error gates are compared with the design's own: a gate that
    changes status is named (``passes``/``fails``); gates that did not run on
    either side are not.
    """
    if not candidates:
        return []
    from ambdesign.analyses import batch_group
    from ambdesign.errors import CALCULATION
    from ambdesign.gates import definitions, evaluate

    def status(gates: Sequence[Any]) -> dict[str, str]:
        return {g.id: g.status for g in gates}

    errors = {
        gid
        for gid, defn in definitions().items()
        if ((design.gates.get(gid) and design.gates[gid].severity) or defn.severity) == "error"
    }
    before = status(evaluate(design, results, only=errors, explain=False))
    copies = [apply(design, r) for r in candidates]
    out = []
    for remedy, copy, res in zip(candidates, copies, batch_group(copies), strict=True):
        try:
            # a changed copy may be a design no analysis was tried on: its floating-point warnings
            # (nan where a quantity does not exist) become failing gates, not a crash of the sentence
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                after = status(evaluate(copy, res, only=errors, explain=False))
        except CALCULATION:
            continue  # not checked: not printed
        passes = after.get(gate_id) == "pass"
        moved = tuple(
            (g, "pass" if st == "pass" else "fail")
            for g, st in after.items()
            if g != gate_id and g in before and st != before[g] and "not-run" not in (st, before[g])
        )
        if passes:
            out.append(Checked(remedy, passes, moved))
    return out
