"""Physical quantities at the spec's edge: strings with units to SI floats.

A spec value is either a plain number, taken as SI, or a string with units
parsed by pint (``"4000 rpm"``, ``"85 um"``, ``"18.02 N*m/rad"``). Each field
has a *kind* that fixes its dimension; a value of another dimension is an
error, never a silent conversion.

Angles are where pint needs help: it treats the radian as dimensionless, so
``"50 Hz"`` and ``"50 rad/s"`` have the same dimension but differ by 2 pi as
rotation rates. The rule here: for an angular speed (kind ``speed``) a unit
without an angle (Hz, 1/s) counts revolutions per second; for a frequency
(kind ``frequency``, stored in Hz) a unit with an angle (rad/s, rpm) is
divided by 2 pi. Stiffness per radian and per degree convert exactly.

pint is imported on the first string that needs it. Because importing pint
and building its registry costs about 0.3 s, the SI value of every
(string, kind) pair pint has converted is kept in a small JSON cache in the
user's cache folder (``$XDG_CACHE_HOME/ambdesign``, keyed by the ambdesign and
pint versions; ``AMBDESIGN_NO_CACHE=1`` turns it off). A cached value is
exactly what pint returned; errors are never cached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any


@dataclass(frozen=True)
class Kind:
    """A physical kind of spec value.

    Attributes
    ----------
    name : str
        Kind name used in messages.
    dims : dict of str to float
        pint base dimensionality without angles, e.g. ``{"[length]": 1}``.
    si : str
        SI unit printed in messages and the JSON Schema.
    angle : int
        Exponent of the radian in the SI unit (1 for angular speed, -1 for
        stiffness per radian, 0 otherwise).
    example : str
        A valid example for error messages.
    """

    name: str
    dims: tuple[tuple[str, float], ...]
    si: str
    angle: int = 0
    example: str = ""


def _k(name: str, si: str, example: str, angle: int = 0, **dims: float) -> Kind:
    return Kind(name, tuple(sorted((f"[{k}]", v) for k, v in dims.items())), si, angle, example)


KINDS: dict[str, Kind] = {
    k.name: k
    for k in (
        _k("dimensionless", "1", "0.946"),
        _k("length", "m", "0.5 mm", length=1),
        _k("area", "m^2", "3.14 cm^2", length=2),
        _k("mass", "kg", "200 g", mass=1),
        _k("inertia", "kg*m^2", "3e-4 kg*m^2", mass=1, length=2),
        _k("force", "N", "49.44 N", mass=1, length=1, time=-2),
        _k("torque", "N*m", "5 mN*m", mass=1, length=2, time=-2),
        _k("stiffness", "N/m", "47000 N/m", mass=1, time=-2),
        _k("tilt_stiffness", "N*m/rad", "18.02 N*m/rad", angle=-1, mass=1, length=2, time=-2),
        _k("damping", "N*s/m", "5 N*s/m", mass=1, time=-1),
        _k("tilt_damping", "N*m*s/rad", "1e-3 N*m*s/rad", angle=-1, mass=1, length=2, time=-1),
        _k("speed", "rad/s", "4000 rpm", angle=1, time=-1),
        _k("angular_acceleration", "rad/s^2", "2000 rpm/s", angle=1, time=-2),
        _k("frequency", "Hz", "50 Hz", time=-1),
        _k("rate", "1/s", "-50 1/s", time=-1),
        _k("angle", "rad", "30 deg", angle=1),
        _k("time", "s", "0.05 s", time=1),
        _k("velocity", "m/s", "6.3 mm/s", length=1, time=-1),
        _k("current", "A", "2.5 A", current=1),
        _k("voltage", "V", "24 V", mass=1, length=2, time=-3, current=-1),
        _k("resistance", "ohm", "2.4 ohm", mass=1, length=2, time=-3, current=-2),
        _k("inductance", "H", "12 mH", mass=1, length=2, time=-2, current=-2),
        _k("flux_density", "T", "1.23 T", mass=1, time=-2, current=-1),
        _k("power", "W", "1.5 W", mass=1, length=2, time=-3),
        _k("compliance", "m/N", "1e-7 m/N", mass=-1, time=2),
        _k("current_gain", "N/A", "16 N/A", mass=1, length=1, time=-2, current=-1),
        _k("receptance", "m/A", "1e-4 m/A", mass=-1, time=2, current=1),
    )
}


class UnitError(ValueError):
    """A quantity string could not be read or has the wrong dimension.

    The message follows the project's form: what was expected, then what was
    received.
    """


@lru_cache(maxsize=1)
def registry() -> Any:
    """The shared pint UnitRegistry (created on first use)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _describe(kind: Kind) -> str:
    return (
        f"a {kind.name.replace('_', ' ')} in {kind.si} or a string with units like {kind.example!r}"
    )


@lru_cache(maxsize=512)
def _parse_string(text: str, kind_name: str) -> float:
    kind = KINDS[kind_name]
    ureg = registry()
    import pint

    try:
        q = ureg.Quantity(text)
    except (
        pint.errors.PintError,
        ValueError,
        TypeError,
        AttributeError,
        SyntaxError,
        KeyError,
    ) as exc:
        raise UnitError(f"expected {_describe(kind)}, instead received {text!r} ({exc})") from None
    except Exception as exc:  # pint's parser can raise odd types on junk input
        raise UnitError(f"expected {_describe(kind)}, instead received {text!r} ({exc})") from None
    if not isinstance(q, ureg.Quantity):
        # A bare number written as a string, e.g. "0.2": SI by convention.
        q = ureg.Quantity(float(q))
    base = q.to_base_units()
    units = dict(base.units._units)
    angle = units.pop("radian", 0)
    dims: dict[str, float] = {}
    for name, exp in units.items():
        for d, e in ureg.get_dimensionality(name).items():
            dims[d] = dims.get(d, 0) + e * exp
    dims = {d: e for d, e in dims.items() if abs(e) > 1e-12}
    want = dict(kind.dims)
    if dims != want:
        got = str(q.dimensionality) if dims else "dimensionless"
        raise UnitError(f"expected {_describe(kind)}, instead received {text!r} (dimension {got})")
    value = float(base.magnitude)
    # Reconcile the angle exponent (pint drops radians from dimensions).
    if kind.angle == 1 and angle == 0 and kind.name != "angle":
        value *= 2.0 * math.pi  # "Hz" as a rotation rate means revolutions per second
    elif kind.angle == 0 and angle == 1 and kind.name == "frequency":
        value /= 2.0 * math.pi  # "rad/s" as a frequency in Hz
    elif kind.angle == 0 and angle not in (0,) and kind.name != "dimensionless":
        raise UnitError(f"expected {_describe(kind)}, instead received {text!r} (has an angle)")
    # Stiffness per radian: per-degree values convert through the radian exponent already.
    if not math.isfinite(value):
        raise UnitError(f"expected a finite {_describe(kind)}, instead received {text!r}")
    return value


_CACHE: dict[str, float] | None = None
_CACHE_DIRTY = False


def _cache_path() -> Any:
    import os
    from importlib.metadata import PackageNotFoundError, version
    from pathlib import Path

    from ambdesign import __version__

    if os.environ.get("AMBDESIGN_NO_CACHE"):
        return None
    try:
        pint_version = version("pint")
    except PackageNotFoundError:  # pragma: no cover - pint is a dependency
        return None
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "ambdesign" / f"units-{__version__}-pint{pint_version}.json"


def _cache() -> dict[str, float]:
    global _CACHE
    if _CACHE is None:
        _CACHE = {}
        path = _cache_path()
        if path is not None and path.is_file():
            import json

            try:
                data = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                data = {}  # a damaged cache is rebuilt, never trusted
            if isinstance(data, dict):
                _CACHE = {k: float(v) for k, v in data.items() if isinstance(v, int | float)}
    return _CACHE


def flush_cache() -> None:
    """Write new cache entries (atomically; a read-only cache folder is not an error)."""
    global _CACHE_DIRTY
    if not _CACHE_DIRTY or _CACHE is None:
        return
    path = _cache_path()
    _CACHE_DIRTY = False
    if path is None:
        return
    import json
    import os
    import tempfile

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".units.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(_CACHE, fh, sort_keys=True)
        os.replace(tmp, path)
    except OSError:
        return  # the cache only saves time; without it pint parses every run


def _cached_parse(text: str, kind: str) -> float:
    global _CACHE_DIRTY
    key = f"{kind}|{text}"
    cache = _cache()
    if key in cache:
        return cache[key]
    v = _parse_string(text, kind)
    cache[key] = v
    _CACHE_DIRTY = True
    return v


def to_si(value: object, kind: str) -> float:
    """Convert a spec value to an SI float of the given kind.

    Parameters
    ----------
    value : float, int or str
        A number (taken as SI) or a string with units.
    kind : str
        One of :data:`KINDS`.

    Returns
    -------
    float
        The value in the kind's SI unit (angular speed in rad/s, frequency in Hz).

    Raises
    ------
    UnitError
        On junk, a wrong dimension, NaN or infinity.
    """
    k = KINDS[kind]
    if isinstance(value, bool):
        raise UnitError(f"expected {_describe(k)}, instead received {value!r}")
    if isinstance(value, int | float):
        v = float(value)
    elif isinstance(value, str):
        text = value.strip()
        if not text:
            raise UnitError(f"expected {_describe(k)}, instead received an empty string")
        try:
            v = float(text)  # "0.2" is SI; also catches "nan" and "inf" below
        except ValueError:
            v = _cached_parse(text, kind)
    else:
        raise UnitError(f"expected {_describe(k)}, instead received {value!r}")
    if not math.isfinite(v):
        raise UnitError(f"expected a finite {_describe(k)}, instead received {value!r}")
    return v
