"""Pydantic field types for physical quantities.

``Quantity("length", gt=0)`` is a float field that accepts a number (SI) or a
string with units, checks the dimension with :func:`ambdesign.units.to_si`,
then the physical bounds, and documents itself in the JSON Schema.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Any

from pydantic import BeforeValidator, WithJsonSchema

from ambdesign.units import KINDS, UnitError, shown, to_si

_UNIT_PATTERN = r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*\S.*$"


def _fmt(x: float) -> str:
    return f"{x:g}"


def _bounds_text(
    si: str, gt: float | None, ge: float | None, lt: float | None, le: float | None
) -> str:
    parts = []
    unit = "" if si == "1" else f" {si}"
    if gt is not None:
        parts.append(f"> {_fmt(gt)}{unit}")
    if ge is not None:
        parts.append(f">= {_fmt(ge)}{unit}")
    if lt is not None:
        parts.append(f"< {_fmt(lt)}{unit}")
    if le is not None:
        parts.append(f"<= {_fmt(le)}{unit}")
    return " and ".join(parts)


def Quantity(
    kind: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> Any:
    """Annotated float type of the given physical kind with optional bounds."""
    k = KINDS[kind]
    # text already converted by this field type -> its value (a variant study validates the same
    # "4000 rpm" thousands of times); only values that passed every check are kept
    known: dict[str, float] = {}

    def convert(value: Any) -> float:
        if type(value) is str and value in known:
            return known[value]
        try:
            v = to_si(value, kind)
        except UnitError as exc:
            raise ValueError(str(exc)) from None
        bad = (
            (gt is not None and not v > gt)
            or (ge is not None and not v >= ge)
            or (lt is not None and not v < lt)
            or (le is not None and not v <= le)
        )
        if bad:
            si = "" if k.si == "1" else f" {k.si}"
            raise ValueError(
                f"expected a {k.name.replace('_', ' ')} {_bounds_text(k.si, gt, ge, lt, le)}, "
                f"instead received {shown(value)}"
                + (f" (= {v:g}{si})" if isinstance(value, str) else "")
            )
        if type(value) is str:
            if len(known) >= 1024:
                known.clear()
            known[value] = v
        return v

    desc = (
        f"{k.name.replace('_', ' ')}: a number in {k.si} or a string with units, e.g. {k.example!r}"
    )
    bounds = _bounds_text(k.si, gt, ge, lt, le)
    if bounds:
        desc += f"; must be {bounds}"
    schema = {
        "anyOf": [{"type": "number"}, {"type": "string", "pattern": _UNIT_PATTERN}],
        "description": desc,
        "examples": [k.example],
        "x-unit": k.si,
    }
    return Annotated[float, BeforeValidator(convert), WithJsonSchema(schema)]


def Number(
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    description: str = "",
) -> Any:
    """Annotated dimensionless finite float with bounds (rejects NaN and infinities)."""

    def convert(value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            raise ValueError(f"expected a number, instead received {shown(value)}")
        try:
            v = float(value)
        except (ValueError, OverflowError):
            raise ValueError(f"expected a number, instead received {shown(value)}") from None
        if not math.isfinite(v):
            raise ValueError(f"expected a finite number, instead received {shown(value)}")
        bad = (
            (gt is not None and not v > gt)
            or (ge is not None and not v >= ge)
            or (lt is not None and not v < lt)
            or (le is not None and not v <= le)
        )
        if bad:
            raise ValueError(
                f"expected a number {_bounds_text('1', gt, ge, lt, le)}, instead received {shown(value)}"
            )
        return v

    schema: dict[str, Any] = {"type": "number"}
    if description:
        schema["description"] = description
    limits = (("exclusiveMinimum", gt), ("minimum", ge), ("exclusiveMaximum", lt), ("maximum", le))
    schema.update({name: val for name, val in limits if val is not None})
    return Annotated[float, BeforeValidator(convert), WithJsonSchema(schema)]


#: the schema's field types (``ambdesign.spec.schema``), one per quantity and bounds
if TYPE_CHECKING:  # mypy sees plain floats; pydantic sees unit-aware validators
    AngularAccelerationGt0 = float
    AreaGt0 = float
    Current = float
    CurrentGt0 = float
    DampingGe0 = float
    DensityGt0 = float
    FluxDensityGt0 = float
    Force = float
    FrequencyGe0 = float
    FrequencyGt0 = float
    InductanceGe0 = float
    InertiaGe0 = float
    InertiaGt0 = float
    Length = float
    LengthGe0 = float
    LengthGt0 = float
    MassGt0 = float
    ModulusGt0 = float
    NumAny = float
    NumGe0Le1 = float
    NumGe0Lt1 = float
    NumGe1 = float
    NumGe1Le100 = float
    NumGt0 = float
    NumGt0Le100 = float
    NumGt0Le2 = float
    NumGt0Lt1 = float
    Receptance = float
    ResistanceGt0 = float
    SpeedGe0 = float
    SpeedGt0 = float
    Stiffness = float
    TiltStiffness = float
    TimeGe0 = float
    TimeGt0 = float
    TimeGt0Le60 = float
    TorqueGt0 = float
    VelocityGe0 = float
    VoltageGt0 = float
else:
    AngularAccelerationGt0 = Quantity("angular_acceleration", gt=0)
    AreaGt0 = Quantity("area", gt=0)
    Current = Quantity("current")
    CurrentGt0 = Quantity("current", gt=0)
    DampingGe0 = Quantity("damping", ge=0)
    DensityGt0 = Quantity("density", gt=0)
    FluxDensityGt0 = Quantity("flux_density", gt=0)
    Force = Quantity("force")
    FrequencyGe0 = Quantity("frequency", ge=0)
    FrequencyGt0 = Quantity("frequency", gt=0)
    InductanceGe0 = Quantity("inductance", ge=0)
    InertiaGe0 = Quantity("inertia", ge=0)
    InertiaGt0 = Quantity("inertia", gt=0)
    Length = Quantity("length")
    LengthGe0 = Quantity("length", ge=0)
    LengthGt0 = Quantity("length", gt=0)
    MassGt0 = Quantity("mass", gt=0)
    ModulusGt0 = Quantity("modulus", gt=0)
    NumAny = Number()
    NumGe0Le1 = Number(ge=0, le=1)
    NumGe0Lt1 = Number(ge=0, lt=1)
    NumGe1 = Number(ge=1)
    NumGe1Le100 = Number(ge=1, le=100)
    NumGt0 = Number(gt=0)
    NumGt0Le100 = Number(gt=0, le=100)
    NumGt0Le2 = Number(gt=0, le=2)
    NumGt0Lt1 = Number(gt=0, lt=1)
    Receptance = Quantity("receptance")
    ResistanceGt0 = Quantity("resistance", gt=0)
    SpeedGe0 = Quantity("speed", ge=0)
    SpeedGt0 = Quantity("speed", gt=0)
    Stiffness = Quantity("stiffness")
    TiltStiffness = Quantity("tilt_stiffness")
    TimeGe0 = Quantity("time", ge=0)
    TimeGt0 = Quantity("time", gt=0)
    TimeGt0Le60 = Quantity("time", gt=0, le=60)
    TorqueGt0 = Quantity("torque", gt=0)
    VelocityGe0 = Quantity("velocity", ge=0)
    VoltageGt0 = Quantity("voltage", gt=0)
