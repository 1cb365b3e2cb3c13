"""Validated spec -> frozen SI :class:`~ambdesign.model.Design`.

Also the checks that need more than one section or the file system: data
paths (relative to the spec file), gate ids (against the gate registry, with
did-you-mean) and gate limits (parsed in each gate's unit).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from pathlib import Path
from typing import Any

from ambdesign import model as m
from ambdesign.errors import Problem
from ambdesign.spec import schema as s
from ambdesign.spec.yamlload import Loc, Located, dotted
from ambdesign.units import KINDS, UnitError, to_si


def _sign(magnetization: str) -> float:
    return 1.0 if magnetization == "up" else -1.0


def _polymul(factors: list[float] | list[list[float]]) -> tuple[float, ...]:
    """One coefficient list as it stands, or the product of a list of factor polynomials."""
    if not any(isinstance(f, list) for f in factors):
        return tuple(float(x) for x in factors)  # type: ignore[arg-type]
    out = [1.0]
    for f in factors:
        assert isinstance(f, list)
        new = [0.0] * (len(out) + len(f) - 1)
        for i, a in enumerate(out):
            for j, b in enumerate(f):
                new[i + j] += a * b
        out = new
    return tuple(out)


class _Ctx:
    def __init__(
        self,
        located: Located,
        base: Path,
        problems: list[Problem],
        *,
        allow_data_outside: bool = False,
        memo: dict[Any, Any] | None = None,
    ) -> None:
        self.located = located
        self.base = base
        self.problems = problems
        self.allow_data_outside = allow_data_outside
        self.outside_data = False
        self.memo = memo

    def problem(self, loc: Loc, msg: str, *, key: bool = False) -> None:
        line, col = self.located.where(loc, key=key)
        self.problems.append(Problem(self.located.file, line, col, dotted(loc), msg))

    def replay(self, problems: list[Problem]) -> None:
        """Problems found on another variant of this spec (same positions), in this one's file."""
        self.problems.extend(dataclasses.replace(p, file=self.located.file) for p in problems)


def _rings(
    rings: list[s.RingSpec],
    stack: s.StackSpec | None,
    default_br: float | None,
    loc: Loc,
    ctx: _Ctx,
) -> tuple[m.Ring, ...]:
    out: list[m.Ring] = []
    for i, r in enumerate(rings):
        br = r.remanence if r.remanence is not None else default_br
        if br is None:
            ctx.problem(
                (*loc, i), "expected a remanence on the ring or its bearing, instead received none"
            )
            continue
        out.append(
            m.Ring(
                r.inner_radius, r.outer_radius, r.height, r.z, _sign(r.magnetization) * br, r.mu_r
            )
        )
    if stack is not None:
        br = stack.remanence if stack.remanence is not None else default_br
        stack_loc = (
            (*loc[:-1], loc[-1].replace("rings", "stack")) if isinstance(loc[-1], str) else loc
        )
        if br is None:
            ctx.problem(
                stack_loc, "expected a remanence on the stack or its bearing, instead received none"
            )
            return tuple(out)
        pitch = stack.pitch if stack.pitch is not None else stack.height
        z0 = stack.z - pitch * (stack.count - 1) / 2.0
        sign = _sign(stack.first)
        for k in range(stack.count):
            pol = sign * (-1.0) ** k if stack.alternating else sign
            out.append(
                m.Ring(
                    stack.inner_radius,
                    stack.outer_radius,
                    stack.height,
                    z0 + k * pitch,
                    pol * br,
                    stack.mu_r,
                )
            )
    return tuple(out)


def _file_loc(section: Any, key: str) -> Loc:
    """Where a data file's name stands: the key itself when the spec gives a file name alone
    (or a mapping of ``file`` only), else the mapping's ``file``."""
    return ("measured", key) if section.model_fields_set == {"file"} else ("measured", key, "file")


def _geometry(r: s.RotorSpec, ctx: _Ctx) -> m.RotorGeometry | None:
    """``rotor.shaft`` and ``rotor.disks`` in SI; a disk off the shaft is a problem at its z."""
    from ambdesign.spec.materials import MATERIALS

    if r.shaft is None:
        return None
    sections = []
    for x in r.shaft:
        mat = x.material
        values = (mat.density, mat.youngs_modulus, mat.shear_modulus)
        name = next(
            (k for k, v in MATERIALS.items() if (v.density, v.youngs_modulus, v.shear_modulus) == values),
            "custom",
        )
        material = m.Material(name, *values)
        sections.append(m.ShaftSection(x.length, x.outer_diameter, x.inner_diameter, material))
    geometry = m.RotorGeometry(tuple(sections), r.shaft_bottom)
    lo, hi = geometry.bottom, geometry.top
    disks = []
    for i, d in enumerate(r.disks):
        if not lo <= d.z <= hi:
            ctx.problem(
                ("rotor", "disks", i, "z"),
                f"expected a disk on the shaft (z from {lo * 1e3:g} to {hi * 1e3:g} mm), "
                f"instead received z = {d.z * 1e3:g} mm",
            )
            continue
        disks.append(m.Disk(d.z, d.mass, d.inertia_polar, d.inertia_transverse))
    return dataclasses.replace(geometry, disks=tuple(disks))


def _data_path(value: str | None, loc: Loc, ctx: _Ctx) -> str | None:
    """A data file named by the spec: inside the spec's folder (symlinks resolved), regular.

    Outside the folder only with ``allow_data_outside`` (``--allow-data-outside``);
    the spec's own text is quoted in messages, never the file's (docs/security.md).
    With ``ctx.memo`` (variants of one spec: same folder, same option) the file
    system is asked once per path and the outcome, problems included, replayed.
    """
    if ctx.memo is None:
        return _check_data_path(value, loc, ctx)
    key = ("data_path", value, loc)
    if key not in ctx.memo:
        before, outside = len(ctx.problems), ctx.outside_data
        ctx.outside_data = False
        result = _check_data_path(value, loc, ctx)
        ctx.memo[key] = (result, ctx.problems[before:], ctx.outside_data)
        ctx.outside_data = outside or ctx.outside_data
        return result
    result, problems, was_outside = ctx.memo[key]
    ctx.replay(problems)
    ctx.outside_data = ctx.outside_data or was_outside
    return result


def _check_data_path(value: str | None, loc: Loc, ctx: _Ctx) -> str | None:
    import os
    import stat

    from ambdesign.io import excerpt, inside

    if value is None:
        return None
    shown = excerpt(value)
    if not value or "\0" in value:
        ctx.problem(loc, f"expected the path of a data file, instead received {shown}")
        return None
    p = Path(value)
    if not p.is_absolute():
        p = ctx.base / p
    try:
        resolved = p.resolve()
    except (OSError, RuntimeError):
        ctx.problem(loc, f"expected a resolvable data file path, instead received {shown} (a symlink loop?)")
        return None
    outside = not inside(resolved, ctx.base)
    if outside and not ctx.allow_data_outside:
        ctx.problem(
            loc,
            f"expected a data file inside the spec's folder, instead received {shown}, which "
            "resolves outside it (pass --allow-data-outside to read it)",
        )
        return None
    try:
        st = os.stat(resolved)
    except OSError:
        ctx.problem(
            loc,
            f"expected an existing data file (relative to the spec's folder), instead received {shown}",
        )
        return None
    if not stat.S_ISREG(st.st_mode):
        from ambdesign.io import _kind_of

        ctx.problem(loc, f"expected a regular data file, instead received {shown}, {_kind_of(st.st_mode)}")
        return None
    if outside:
        ctx.outside_data = True
    return str(resolved)


def _gates(spec: s.Spec, ctx: _Ctx) -> dict[str, m.GateConfig]:
    """Gate settings; with ``ctx.memo`` converted once for equal ``spec.gates`` (problems replayed)."""
    if ctx.memo is None:
        return _convert_gates(spec, ctx)
    known = ctx.memo.get("gates")
    if known is not None and known[0] == spec.gates:
        ctx.replay(known[2])
        return dict(known[1])
    before = len(ctx.problems)
    out = _convert_gates(spec, ctx)
    ctx.memo["gates"] = (spec.gates, dict(out), ctx.problems[before:])
    return out


def _convert_gates(spec: s.Spec, ctx: _Ctx) -> dict[str, m.GateConfig]:
    from ambdesign.gates import definitions

    defs = definitions()
    out: dict[str, m.GateConfig] = {}
    for gid, g in spec.gates.items():
        loc: Loc = ("gates", gid)
        if gid not in defs:
            guess = difflib.get_close_matches(gid, list(defs), n=1, cutoff=0.5)
            hint = f"; did you mean {guess[0]!r}?" if guess else ""
            ctx.problem(loc, f"expected a known gate id, instead received {gid!r}{hint}", key=True)
            continue
        limit = None
        if g.limit is not None:
            unit = defs[gid].unit
            kind = next((k.name for k in KINDS.values() if k.si == unit), None)
            try:
                limit = to_si(g.limit, kind) if kind else float(g.limit)
            except (UnitError, ValueError) as exc:
                ctx.problem((*loc, "limit"), str(exc))
                continue
        out[gid] = m.GateConfig(
            enabled=g.enabled, severity=g.severity, limit=limit, reason=g.reason
        )
    return out


def to_design(
    spec: s.Spec,
    located: Located,
    *,
    base: Path,
    problems: list[Problem],
    allow_data_outside: bool = False,
    memo: dict[Any, Any] | None = None,
) -> m.Design:
    """Build the model from a validated spec; cross-section problems go to ``problems``.

    Data files must lie inside ``base`` (the spec's folder) unless ``allow_data_outside``.
    ``memo`` (one dict per spec whose variants are built) keeps the file-system
    checks of data paths and the converted gate settings between variants.
    """
    ctx = _Ctx(located, base, problems, allow_data_outside=allow_data_outside, memo=memo)
    r = spec.rotor
    ecc = r.unbalance.eccentricity
    grade = r.unbalance.balance_grade
    if ecc is None:
        assert grade is not None
        ecc = grade / r.rated_speed  # ISO 21940-11: e_per = G / Omega
    if r.inertia_transverse <= r.mass * r.cg_to_pivot**2:
        ctx.problem(
            ("rotor", "inertia_transverse"),
            "expected a transverse inertia about the pivot above m L^2 = "
            f"{r.mass * r.cg_to_pivot**2:.4g} kg*m^2 (parallel-axis theorem: the inertia about the "
            f"CG, I_t - m L^2, is positive), instead received {r.inertia_transverse:.4g} kg*m^2",
        )
    rotor = m.Rotor(
        geometry=_geometry(r, ctx),
        mass=r.mass,
        inertia_transverse=r.inertia_transverse,
        inertia_polar=r.inertia_polar,
        cg_to_pivot=r.cg_to_pivot,
        eccentricity=ecc,
        balance_grade=grade,
        rated_speed=r.rated_speed,
        bearing_gap=r.bearing_gap,
        vibration_limit=r.vibration_limit if r.vibration_limit is not None else r.bearing_gap / 2.0,
        damping_ratio=r.damping_ratio,
        model=r.model or "auto",
        clearances=None
        if r.clearances is None
        else tuple(m.Clearance(c.name, c.z, c.radial, c.limit) for c in r.clearances),
    )
    passive = []
    for i, b in enumerate(spec.passive_bearings):
        loc: Loc = ("passive_bearings", i)
        stated = None
        if b.stated is not None:
            st = b.stated
            stated = m.StatedBearingProperties(
                st.radial_stiffness, st.tilt_stiffness, st.axial_instability, st.axial_force
            )
        passive.append(
            m.PassiveBearing(
                name=b.name,
                stated=stated,
                rotor_rings=_rings(
                    b.rotor_rings, b.rotor_stack, b.remanence, (*loc, "rotor_rings"), ctx
                ),
                stator_rings=_rings(
                    b.stator_rings, b.stator_stack, b.remanence, (*loc, "stator_rings"), ctx
                ),
                position=b.position,
                radial_damping=b.radial_damping,
                use=b.use or "auto",
            )
        )
    if r.model == "free":
        missing = [b.name for b in passive if b.position is None and not b.has_geometry]
        if missing:
            ctx.problem(
                ("rotor", "model"),
                "expected a position or ring geometry for every passive bearing with model: free, "
                f"instead received neither for {', '.join(missing)}",
            )
    a = spec.active_bearing
    active = m.ActiveBearing(
        pole_area_inner=a.pole_area_inner,
        pole_area_outer=a.pole_area_outer,
        turns=a.turns,
        remanence=a.remanence,
        magnet_thickness=a.magnet_thickness,
        magnet_mu_r=a.magnet_mu_r,
        leakage_factor=a.leakage_factor,
        current_factor=a.current_factor,
        current_loop_bandwidth=a.current_loop_bandwidth,
        nominal_gap=a.nominal_gap,
        coil_resistance=a.coil_resistance,
        current_limit=a.current_limit,
        radial_stiffness=a.radial_stiffness,
        tilt_stiffness=a.tilt_stiffness,
        coil_inductance=a.coil_inductance,
        supply_voltage=a.supply_voltage,
        position=a.position,
    )
    identified = None
    if spec.plant.identified is not None:
        num = _polymul(spec.plant.identified.num)
        den = _polymul(spec.plant.identified.den)
        if len(num) > len(den):
            ctx.problem(
                ("plant", "identified", "num"),
                f"expected a proper transfer function (numerator order <= {len(den) - 1}), "
                f"instead received order {len(num) - 1}",
            )
        for part, coeffs in (("num", num), ("den", den)):
            if coeffs and coeffs[-1] == 0 and any(coeffs):
                ctx.problem(
                    ("plant", "identified", part),
                    f"expected a {'numerator' if part == 'num' else 'denominator'} with a non-zero "
                    "constant term (the plant's static gain must be finite and non-zero: the "
                    "controller design scales by it), instead received a zero constant term",
                )
        identified = m.TransferFunction(num, den)
    plant = m.Plant(
        source=spec.plant.source,
        identified=identified,
        structural_modes=tuple(
            m.StructuralMode(x.frequency, x.damping_ratio, x.gain)
            for x in spec.plant.structural_modes
        ),
    )
    frf, force = spec.measured.frf, spec.measured.actuator_force
    measured = m.MeasuredData(
        frf=None if frf is None else _data_path(frf.file, _file_loc(frf, "frf"), ctx),
        actuator_force=None if force is None else _data_path(
            force.file, _file_loc(force, "actuator_force"), ctx
        ),
        frf_file=m.FrfFile() if frf is None else m.FrfFile(**frf.model_dump(exclude={"file"})),
        actuator_force_file=m.ForceFile() if force is None else m.ForceFile(
            **force.model_dump(exclude={"file"})
        ),
    )
    if ctx.outside_data:
        measured = dataclasses.replace(measured, quote_content=False)
    c = spec.controller
    given = None
    if c.type != "ltr":

        def rows(v: list[list[float]] | None) -> tuple[tuple[float, ...], ...]:
            return tuple(tuple(float(x) for x in r) for r in (v or []))

        given = m.GivenController(
            form=c.type, domain=c.domain, kp=c.kp, ki=c.ki, kd=c.kd, tf=c.tf,
            num=_polymul(c.num) if c.num is not None else (),
            den=_polymul(c.den) if c.den is not None else (),
            A=rows(c.A), B=rows(c.B), C=rows(c.C), D=rows(c.D),
        )
    controller = m.Controller(
        type=c.type,
        given=given,
        bandwidth=c.bandwidth if c.bandwidth is not None else math.nan,
        sample_rate=c.sample_rate,
        recovery=c.recovery,
        recovery_error=c.recovery_error,
        prewarp=c.prewarp,
        safety_factor=c.safety_factor,
        sweep_from=c.sweep.from_,
        sweep_to=c.sweep.to,
        delay=c.delay,
        sensitivity_zones=(
            c.sensitivity_zones[0],
            c.sensitivity_zones[1],
            c.sensitivity_zones[2],
        ),
    )
    if c.bandwidth is not None and c.bandwidth >= c.sample_rate / 2:
        ctx.problem(
            ("controller", "bandwidth"),
            f"expected a bandwidth below the Nyquist frequency ({c.sample_rate / 2:g} Hz), "
            f"instead received {c.bandwidth:g} Hz",
        )
    liftoff = None
    if spec.liftoff is not None:
        lo = spec.liftoff
        liftoff = m.LiftOff(
            lo.touchdown_gap, lo.time_constant, lo.duration, lo.sensor_noise, lo.settling_band
        )
    runup = None
    if spec.runup is not None:
        runup = m.RunUp(spec.runup.acceleration, spec.runup.motor_torque)
    an = spec.analysis
    speed_range = an.speed_range or [0.0, 1.25 * rotor.rated_speed]
    operating = an.operating_range or [0.0, rotor.rated_speed]
    analysis = m.Analysis(
        speed_min=speed_range[0],
        speed_max=speed_range[1],
        speed_points=an.speed_points,
        operating_min=operating[0],
        operating_max=operating[1],
        harmonics=tuple(an.harmonics),
        frequency_min=an.frequency_range[0],
        frequency_max=an.frequency_range[1],
        frequency_points=an.frequency_points,
        disturbance_speeds=tuple(an.disturbance_speeds),
    )
    return m.Design(
        name=spec.name,
        rotor=rotor,
        passive_bearings=tuple(passive),
        active_bearing=active,
        controller=controller,
        analysis=analysis,
        plant=plant,
        measured=measured,
        liftoff=liftoff,
        runup=runup,
        gates=_gates(spec, ctx),
        source=located.file,
    )
