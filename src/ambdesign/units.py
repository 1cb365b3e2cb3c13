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

Strings are untrusted input (a spec from someone else's pull request), so
they pass a bounded grammar before pint sees them (:func:`check_grammar`): a
number, then a unit expression of at most :data:`MAX_FACTORS` known,
multiplicative units (no ``dB``, no offset temperatures) with integer
exponents of at most :data:`MAX_EXPONENT`, in at most :data:`MAX_CHARS`
characters; nothing pint could evaluate into a huge computation
(``"9**9**9 g"``). pint's parse is time-bounded as a last resort
(:data:`PARSE_SECONDS`). Every value, number or string, must have a magnitude
(when not zero) inside its kind's documented window (:attr:`Kind.lo`,
:attr:`Kind.hi`; docs/security.md), which keeps the calculators' arithmetic
finite.

pint is imported on the first string that needs it. Because importing pint
and building its registry costs about 0.3 s, the SI value of every
(string, kind) pair pint has converted is kept in a small JSON cache in the
user's cache folder (``$XDG_CACHE_HOME/ambdesign``; ``AMBDESIGN_NO_CACHE=1``
turns it off). The cache proves itself: its file name holds a hash of this
module's source and of the ambdesign and pint versions, so an edited parser
never reads old parses; each entry carries a checksum and is validated
(a float, finite, inside its kind's window, its text passing the grammar);
any doubt discards the entry and pint recomputes it. Writes merge with what
is on disk and replace the file atomically, so parallel runs cannot corrupt
it, and the temporary file is removed on every failure path. A cached value
is exactly what pint returned; errors are never cached.
"""

from __future__ import annotations

import contextlib
import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

#: longest unit string [characters]
MAX_CHARS = 100
#: most unit factors in a string (``N*m*s/rad`` has 4)
MAX_FACTORS = 8
#: largest |exponent| of a unit (``m^2``, ``s^-2``)
MAX_EXPONENT = 4
#: most digits in a number's mantissa
MAX_DIGITS = 40
#: time bound of one pint parse [s] (a grammar-checked string takes microseconds)
PARSE_SECONDS = 2.0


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
    lo, hi : float
        Window of the magnitude of a non-zero value [SI]: wide enough for any
        machine the tool is meant for (from a micro-rotor to a turbine), narrow
        enough that products and powers of several values stay finite in
        double precision (docs/security.md).
    """

    name: str
    dims: tuple[tuple[str, float], ...]
    si: str
    angle: int = 0
    example: str = ""
    lo: float = 1e-12
    hi: float = 1e12


def _k(
    name: str, si: str, example: str, window: tuple[float, float], angle: int = 0, **dims: float
) -> Kind:
    lo, hi = window
    return Kind(name, tuple(sorted((f"[{k}]", v) for k, v in dims.items())), si, angle, example, lo, hi)


KINDS: dict[str, Kind] = {
    k.name: k
    for k in (
        _k("dimensionless", "1", "0.946", (1e-12, 1e9)),
        _k("length", "m", "0.5 mm", (1e-12, 1e3), length=1),
        _k("area", "m^2", "3.14 cm^2", (1e-18, 1e4), length=2),
        _k("mass", "kg", "200 g", (1e-9, 1e6), mass=1),
        _k("inertia", "kg*m^2", "3e-4 kg*m^2", (1e-18, 1e6), mass=1, length=2),
        _k("force", "N", "49.44 N", (1e-12, 1e9), mass=1, length=1, time=-2),
        _k("torque", "N*m", "5 mN*m", (1e-15, 1e8), mass=1, length=2, time=-2),
        _k("stiffness", "N/m", "47000 N/m", (1e-9, 1e12), mass=1, time=-2),
        _k("tilt_stiffness", "N*m/rad", "18.02 N*m/rad", (1e-12, 1e10), angle=-1, mass=1, length=2, time=-2),
        _k("damping", "N*s/m", "5 N*s/m", (1e-12, 1e9), mass=1, time=-1),
        _k("tilt_damping", "N*m*s/rad", "1e-3 N*m*s/rad", (1e-15, 1e8), angle=-1, mass=1, length=2, time=-1),
        _k("speed", "rad/s", "4000 rpm", (1e-9, 1e6), angle=1, time=-1),
        _k("angular_acceleration", "rad/s^2", "2000 rpm/s", (1e-9, 1e9), angle=1, time=-2),
        _k("frequency", "Hz", "50 Hz", (1e-9, 1e9), time=-1),
        _k("rate", "1/s", "-50 1/s", (1e-9, 1e12), time=-1),
        _k("angle", "rad", "30 deg", (1e-12, 1e3), angle=1),
        _k("time", "s", "0.05 s", (1e-12, 1e7), time=1),
        _k("velocity", "m/s", "6.3 mm/s", (1e-12, 1e5), length=1, time=-1),
        _k("current", "A", "2.5 A", (1e-12, 1e5), current=1),
        _k("voltage", "V", "24 V", (1e-12, 1e7), mass=1, length=2, time=-3, current=-1),
        _k("resistance", "ohm", "2.4 ohm", (1e-12, 1e9), mass=1, length=2, time=-3, current=-2),
        _k("inductance", "H", "12 mH", (1e-15, 1e3), mass=1, length=2, time=-2, current=-2),
        _k("flux_density", "T", "1.23 T", (1e-12, 1e2), mass=1, time=-2, current=-1),
        _k("power", "W", "1.5 W", (1e-15, 1e9), mass=1, length=2, time=-3),
        _k("compliance", "m/N", "1e-7 m/N", (1e-15, 1e3), mass=-1, time=2),
        _k("current_gain", "N/A", "16 N/A", (1e-12, 1e9), mass=1, length=1, time=-2, current=-1),
        _k("receptance", "m/A", "1e-4 m/A", (1e-15, 1e3), length=1, current=-1),
        _k("density", "kg/m^3", "7850 kg/m^3", (1e-6, 1e6), mass=1, length=-3),
        _k("modulus", "Pa", "210 GPa", (1e-3, 5e12), mass=1, length=-1, time=-2),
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


def _a(name: str) -> str:
    words = name.replace("_", " ")
    return f"{'an' if words[0] in 'aeiou' else 'a'} {words}"


def _describe(kind: Kind) -> str:
    return f"{_a(kind.name)} in {kind.si} or a string with units like {kind.example!r}"


def shown(value: object) -> str:
    """How a received value appears in a message: a short escaped excerpt."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        digits = len(str(abs(value))) if value.bit_length() < 14000 else "thousands of"
        return f"an integer of {digits} digits"
    text = value if isinstance(value, str) else repr(value)
    r = repr(text[:40]) if isinstance(value, str) else text[:40]
    return r + (f"... ({len(text):,} characters)" if len(text) > 40 else "")


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d{1,3})?"
_IDENT = r"[A-Za-z\u00b5\u03bc\u03a9\u00b0%][A-Za-z_\u00b5\u03bc\u03a9\u00b0]*"
_FACTOR = rf"(?:{_IDENT}|1)(?:\s*(?:\^|\*\*)\s*[-+]?\d+)?"
_SEP = r"(?:\s*[*/\u00b7]\s*|\s+)"
_UNIT_RE = re.compile(rf"^\s*({_NUMBER})\s*({_FACTOR}(?:{_SEP}{_FACTOR})*)\s*$")
_FACTOR_RE = re.compile(rf"({_IDENT}|1)(?:\s*(?:\^|\*\*)\s*([-+]?\d+))?")


def check_grammar(text: str) -> list[str]:
    """Check a quantity string against the bounded grammar; returns its unit names.

    ``NUMBER UNIT ([*/ ] UNIT)*`` with ``UNIT = NAME [^ or ** INTEGER]``, at most
    :data:`MAX_CHARS` characters, :data:`MAX_FACTORS` units, |exponent| <=
    :data:`MAX_EXPONENT` and :data:`MAX_DIGITS` mantissa digits. Parentheses,
    nested powers and anything else pint would evaluate are refused.

    Raises
    ------
    ValueError
        With the reason (the caller adds what was expected and received).
    """
    if len(text) > MAX_CHARS:
        raise ValueError(f"longer than {MAX_CHARS} characters")
    m = _UNIT_RE.match(text)
    if m is None:
        raise ValueError("expected a number followed by units such as 'N*m/rad' or 'kg*m^2'")
    mantissa = re.sub(r"[eE].*$", "", m.group(1))
    if sum(c.isdigit() for c in mantissa) > MAX_DIGITS:
        raise ValueError(f"a number of more than {MAX_DIGITS} digits")
    names: list[str] = []
    for f in _FACTOR_RE.finditer(m.group(2)):
        name, exp = f.group(1), f.group(2)
        if exp is not None and abs(int(exp)) > MAX_EXPONENT:
            raise ValueError(f"the exponent {exp} of {name!r}: expected at most {MAX_EXPONENT}")
        names.append(name)
    if len(names) > MAX_FACTORS:
        raise ValueError(f"more than {MAX_FACTORS} units")
    return names


def _bounded_time(fn: Any, seconds: float) -> Any:
    """Run ``fn()`` with a wall-clock bound (SIGALRM; unbounded off the main thread or platform).

    An outer timer (a test's time bound) keeps running: its remaining time is restored.
    """
    import signal
    import threading
    import time

    if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        return fn()

    class _TimeoutError(Exception):
        pass

    def _alarm(signum: int, frame: Any) -> None:
        raise _TimeoutError

    old_remaining, old_interval = signal.getitimer(signal.ITIMER_REAL)
    if old_remaining and old_remaining < seconds:
        return fn()  # the outer bound fires first
    old_handler = signal.signal(signal.SIGALRM, _alarm)
    t0 = time.monotonic()
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        return fn()
    except _TimeoutError:
        raise ValueError(f"took more than {seconds:g} s to read") from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old_handler)
        if old_remaining:
            left = max(old_remaining - (time.monotonic() - t0), 1e-3)
            signal.setitimer(signal.ITIMER_REAL, left, old_interval)


@lru_cache(maxsize=512)
def _parse_string(text: str, kind_name: str) -> float:
    kind = KINDS[kind_name]
    try:
        names = check_grammar(text)
    except ValueError as exc:
        raise UnitError(f"expected {_describe(kind)}, instead received {shown(text)} ({exc})") from None
    ureg = registry()
    import pint

    for name in names:
        if name == "1":
            continue
        try:
            unit = ureg._units[ureg.get_name(name)]
        except (pint.errors.PintError, KeyError, ValueError, AttributeError):
            raise UnitError(
                f"expected {_describe(kind)}, instead received {shown(text)} (unknown unit {name!r})"
            ) from None
        if not unit.is_multiplicative or getattr(unit, "is_logarithmic", False):
            raise UnitError(
                f"expected {_describe(kind)}, instead received {shown(text)} ({name!r} is a "
                "logarithmic or offset unit, which cannot multiply a physical quantity)"
            )

    try:
        q = _bounded_time(lambda: ureg.Quantity(text), PARSE_SECONDS)
    except Exception as exc:  # pint's parser can raise odd types on junk input
        raise UnitError(f"expected {_describe(kind)}, instead received {shown(text)} ({exc})") from None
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
        raise UnitError(f"expected {_describe(kind)}, instead received {shown(text)} (dimension {got})")
    value = float(base.magnitude)
    # Reconcile the angle exponent (pint drops radians from dimensions).
    if kind.angle == 1 and angle == 0 and kind.name != "angle":
        value *= 2.0 * math.pi  # "Hz" as a rotation rate means revolutions per second
    elif kind.angle == 0 and angle == 1 and kind.name == "frequency":
        value /= 2.0 * math.pi  # "rad/s" as a frequency in Hz
    elif kind.angle == 0 and angle not in (0,) and kind.name != "dimensionless":
        raise UnitError(f"expected {_describe(kind)}, instead received {shown(text)} (has an angle)")
    # Stiffness per radian: per-degree values convert through the radian exponent already.
    if not math.isfinite(value):
        raise UnitError(f"expected a finite value, {_describe(kind)}, instead received {shown(text)}")
    return value


_CACHE: dict[str, float] | None = None
_CACHE_DIRTY = False


@lru_cache(maxsize=1)
def _cache_key() -> str:
    """Hash of this module's source (the parsing code), ambdesign's and pint's versions."""
    import hashlib
    from importlib.metadata import version
    from pathlib import Path

    from ambdesign import __version__

    h = hashlib.sha256()
    h.update(Path(__file__).read_bytes())
    h.update(f"|{__version__}|pint {version('pint')}".encode())
    return h.hexdigest()[:16]


def _cache_path() -> Any:
    import os
    from importlib.metadata import PackageNotFoundError
    from pathlib import Path

    if os.environ.get("AMBDESIGN_NO_CACHE"):
        return None
    try:
        key = _cache_key()
    except (PackageNotFoundError, OSError):  # pragma: no cover - pint is a dependency
        return None
    root = os.environ.get("XDG_CACHE_HOME")
    if not root:
        try:
            root = str(Path.home() / ".cache")
        except (RuntimeError, KeyError, OSError):  # no HOME and no passwd entry (a container's uid)
            _note("no home folder to keep the unit cache in (set XDG_CACHE_HOME): running without it")
            return None
    return Path(root) / "ambdesign" / f"units-{key}.json"


#: why the unit cache is not used, told once (:func:`cache_note`)
_NOTES: list[str] = []
_NOTED: set[str] = set()


def _note(text: str) -> None:
    if text not in _NOTED:
        _NOTED.add(text)
        _NOTES.append(text)


def cache_note() -> str | None:
    """Why the unit cache could not be used, once per reason (the CLI prints it as an info line)."""
    return _NOTES.pop(0) if _NOTES else None


def _checksum(key: str, value: float) -> str:
    import hashlib

    return hashlib.sha256(f"{_cache_key()}|{key}|{value!r}".encode()).hexdigest()[:16]


def _valid_entry(key: str, entry: object) -> float | None:
    """The cached value of ``key`` when the entry proves itself, else None."""
    if not (isinstance(entry, list) and len(entry) == 2):
        return None
    value, check = entry
    if isinstance(value, bool) or not isinstance(value, float | int) or not isinstance(check, str):
        return None
    value = float(value)
    kind_name, sep, text = key.partition("|")
    kind = KINDS.get(kind_name)
    if not sep or kind is None or not math.isfinite(value) or check != _checksum(key, value):
        return None
    if value != 0 and not kind.lo <= abs(value) <= kind.hi:
        return None
    try:
        check_grammar(text)
    except ValueError:
        return None
    return value


def _read_cache_file(path: Any) -> dict[str, float]:
    import json
    import os

    from ambdesign.io import FileReadError, read_text_limited

    if not os.path.lexists(path):
        return {}
    try:  # a regular file only, read bounded: a FIFO or device as the cache file is ignored
        data = json.loads(read_text_limited(path, limit=4_000_000, what="unit cache"))
    except FileReadError as exc:
        if "regular" in exc.reason or "folder" in exc.reason:
            _note(f"the unit cache {path} is not a regular file: ignored")
        return {}
    except (OSError, ValueError, RecursionError):
        return {}  # a damaged or missing cache is rebuilt, never trusted
    if not isinstance(data, dict):
        return {}
    out: dict[str, float] = {}
    for key, entry in data.items():
        value = _valid_entry(key, entry) if isinstance(key, str) else None
        if value is not None:
            out[key] = value
    return out


def _cache() -> dict[str, float]:
    global _CACHE
    if _CACHE is None:
        path = _cache_path()
        _CACHE = _read_cache_file(path) if path is not None else {}
    return _CACHE


#: most entries kept (the oldest beyond are dropped on write)
CACHE_ENTRIES = 5_000


def flush_cache() -> None:
    """Write new cache entries: merged with the file's, atomically; never an error.

    A read-only cache folder, a cache path that is a folder or a full disk
    only cost time (pint parses every run); the temporary file is removed on
    every failure path.
    """
    global _CACHE_DIRTY
    if not _CACHE_DIRTY or _CACHE is None:
        return
    path = _cache_path()
    _CACHE_DIRTY = False
    if path is None:
        return
    import json
    import os
    import stat
    import tempfile

    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return  # a FIFO, device, folder or link where the cache file should be: left alone
    except OSError:
        pass  # missing: written below
    merged = _read_cache_file(path)  # entries written meanwhile by parallel runs
    merged.update(_CACHE)
    if len(merged) > CACHE_ENTRIES:
        merged = dict(list(merged.items())[-CACHE_ENTRIES:])
    doc = {k: [v, _checksum(k, v)] for k, v in merged.items()}
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".units.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(doc, fh, sort_keys=True)
        os.replace(tmp, path)
        tmp = None
    except (OSError, ValueError):
        return  # the cache only saves time; without it pint parses every run
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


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
        if isinstance(value, int) and abs(value) > 10**300:
            raise UnitError(f"expected {_describe(k)}, instead received {shown(value)}")
        v = float(value)
    elif isinstance(value, str):
        text = value.strip()
        if not text:
            raise UnitError(f"expected {_describe(k)}, instead received an empty string")
        if len(text) > MAX_CHARS:
            raise UnitError(f"expected {_describe(k)}, instead received {shown(text)}")
        try:
            v = float(text)  # "0.2" is SI; also catches "nan" and "inf" below
        except ValueError:
            v = _cached_parse(text, kind)
    else:
        raise UnitError(f"expected {_describe(k)}, instead received {shown(value)}")
    if not math.isfinite(v):
        raise UnitError(f"expected a finite value, {_describe(k)}, instead received {shown(value)}")
    if v != 0 and not k.lo <= abs(v) <= k.hi:
        si = "" if k.si == "1" else f" {k.si}"
        raise UnitError(
            f"expected {_a(k.name)} of magnitude {k.lo:g} to {k.hi:g}{si} or 0 "
            f"(the documented limits, docs/security.md), instead received {shown(value)}"
            + (f" (= {v:g}{si})" if isinstance(value, str) else "")
        )
    return v
