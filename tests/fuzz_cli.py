"""The engine of the CLI fuzz test (tests/test_fuzz_cli.py): hostile variants of the bundled spec.

A case is the bundled fan spec with some numeric leaves perturbed (times 10^k for k in
[-30, 30], sign flips, special values), some optional sections dropped and some data
paths swapped for hostile ones (outside the folder, devices, a FIFO, a folder). It runs
``ambdesign check`` in-process through the real error boundary (:func:`ambdesign.cli.app.main`)
and must end in exit 0, 1 or 2, with no traceback and within :data:`CASE_SECONDS` of CPU time.
"""

from __future__ import annotations

import contextlib
import copy
import io
import os
import re
import signal
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"
FAN_DATA = yaml.safe_load(FAN.read_text(encoding="utf-8"))

#: per-case CPU-time bound [s] (run_cli): a bundled-fan check takes ~0.3 s in-process and the
#: slowest a spec may ask (five simulations at MAX_STEPS) a few seconds; 30 s on a shared
#: 2-core machine means a hang, not a slow case
CASE_SECONDS = 30.0
#: The wall-clock backstop of :func:`run_cli`, as a multiple of its CPU-time bound.
WALL_FACTOR = 10.0

#: sections the schema lets a spec leave out
OPTIONAL = (
    ("runup",),
    ("liftoff",),
    ("measured",),
    ("measured", "frf"),
    ("measured", "actuator_force"),
    ("gates",),
    ("analysis",),
    ("rotor", "vibration_limit"),
    ("rotor", "damping_ratio"),
    ("active_bearing", "coil_inductance"),
    ("passive_bearings", 0, "stated"),
    ("passive_bearings", 1, "rotor_stack"),
    ("controller", "sweep"),
)

SPECIAL = (0, -0.0, "0", "-0 kg", "nan", "inf", "-inf", ".nan", 10**400, "1e308", "5e-324",
           "9**9**9 g", "1 dB kg", True, None, "", "1e-320", "-1")

#: data paths a hostile spec may name (relative ones resolve against the spec's folder)
HOSTILE_PATHS = ("/etc/passwd", "../../../../../../etc/passwd", "/proc/self/environ", "/dev/zero",
                 "/dev/urandom", "/dev/null", "fifo.csv", "folder.csv", "link.csv", "big.csv",
                 "secret/../../secret.csv", "nul\0.csv", "")

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(.*)$")


def numeric_leaves(obj: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Paths of every leaf that is a number or a string starting with one."""
    out: list[tuple[Any, ...]] = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += numeric_leaves(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += numeric_leaves(v, (*prefix, i))
    elif (isinstance(obj, int | float) and not isinstance(obj, bool)) or (
        isinstance(obj, str) and _NUMBER.match(obj)
    ):
        out.append(prefix)
    return out


LEAVES = numeric_leaves(FAN_DATA)


def perturb(value: Any, decades: int, sign: int) -> Any:
    """``value`` times ``sign * 10**decades``, keeping its unit (a non-number, e.g. a special
    value put there by an earlier edit, stays as it is)."""
    if isinstance(value, str):
        m = _NUMBER.match(value)
        if m is None:
            return value
        return f"{sign * float(m.group(1)) * 10.0**decades:g}{m.group(2)}"
    if isinstance(value, bool) or not isinstance(value, int | float) or abs(value) > 1e300:
        return value
    return sign * float(value) * 10.0**decades


def _get_parent(data: Any, path: tuple[Any, ...]) -> Any:
    for part in path[:-1]:
        data = data[part]
    return data


@dataclass(frozen=True)
class Case:
    """One fuzz case: the spec text and the files around it."""

    data: dict[str, Any]

    def text(self) -> str:
        return yaml.safe_dump(self.data, allow_unicode=True, sort_keys=False)


def build_case(
    edits: list[tuple[int, int, int, int]], drops: list[int], paths: list[tuple[int, int]]
) -> Case:
    """A case from drawn integers (kept simple so hypothesis can shrink it).

    edits : (leaf index, kind, decades, special index) - kind 0 scales, 1 flips the sign too,
        2 replaces with a special value
    drops : indices into OPTIONAL
    paths : (which data path 0 frf / 1 actuator_force, index into HOSTILE_PATHS)
    """
    data = copy.deepcopy(FAN_DATA)
    for leaf, kind, decades, special in edits:
        path = LEAVES[leaf % len(LEAVES)]
        parent = _get_parent(data, path)
        if kind == 2:
            parent[path[-1]] = SPECIAL[special % len(SPECIAL)]
        else:
            parent[path[-1]] = perturb(parent[path[-1]], decades, -1 if kind == 1 else 1)
    for d in drops:
        path = OPTIONAL[d % len(OPTIONAL)]
        with contextlib.suppress(KeyError, IndexError, TypeError):
            del _get_parent(data, path)[path[-1]]
    for which, idx in paths:
        measured = data.setdefault("measured", {})
        if isinstance(measured, dict):
            measured[("frf", "actuator_force")[which % 2]] = HOSTILE_PATHS[idx % len(HOSTILE_PATHS)]
    return Case(data)


def prepare_folder(folder: Path) -> Path:
    """A spec folder beside copies of the fan's data and hostile neighbours; returns its secret."""
    import shutil

    spec_dir = folder / "specs"
    spec_dir.mkdir(exist_ok=True)
    for csv in FAN.parent.glob("*.csv"):
        shutil.copy(csv, spec_dir / csv.name)
    secret = folder / "secret.csv"
    secret.write_text("TOKEN=hunter2-secret-value\n", encoding="utf-8")
    if not (spec_dir / "fifo.csv").exists():
        os.mkfifo(spec_dir / "fifo.csv")
    (spec_dir / "folder.csv").mkdir(exist_ok=True)
    link = spec_dir / "link.csv"
    if not link.is_symlink():
        link.symlink_to(secret)
    with open(spec_dir / "big.csv", "wb") as fh:
        fh.truncate(50_000_000)  # sparse: a 50 MB file of zeros costs no disk
    return spec_dir


class Hang(Exception):
    """A case ran past its time bound."""


@dataclass(frozen=True)
class Outcome:
    code: Any
    out: str
    err: str
    seconds: float
    crash: str | None


def run_cli(args: list[str], *, seconds: float = CASE_SECONDS) -> Outcome:
    """Run ``ambdesign ARGS`` in-process with a time bound; report escapes and tracebacks."""
    from ambdesign.cli import common
    from ambdesign.cli.app import main

    out, err = io.StringIO(), io.StringIO()
    common.reset_consoles()

    # The bound is on CPU time (ITIMER_PROF: this process's own work), so a loaded machine
    # cannot turn a slow case into a "hang"; a blocking hang (a FIFO opened for reading)
    # uses no CPU and is caught by the wall-clock backstop at WALL_FACTOR times the bound.
    def alarm(signum: int, frame: Any) -> None:
        if signum == signal.SIGPROF:
            raise Hang(f"more than {seconds:g} s of CPU time")
        raise Hang(f"more than {WALL_FACTOR * seconds:g} s of wall time (blocked)")

    old = signal.signal(signal.SIGALRM, alarm)
    old_prof = signal.signal(signal.SIGPROF, alarm)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    signal.setitimer(signal.ITIMER_REAL, WALL_FACTOR * seconds)
    crash = None
    code: Any = None
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                main(args)
            except SystemExit as exc:
                code = exc.code
    except Hang as exc:
        crash = f"hang: {exc}"
    except BaseException as exc:
        import traceback

        crash = "".join(traceback.format_exception(exc))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGALRM, old)
        signal.signal(signal.SIGPROF, old_prof)
        common.reset_consoles()
    dt = time.perf_counter() - t0
    if crash is None and code not in (0, 1, 2):
        crash = f"exit code {code!r}"
    if crash is None and "Traceback" in out.getvalue() + err.getvalue():
        crash = "traceback printed"
    return Outcome(code, out.getvalue(), err.getvalue(), dt, crash)


# --- round 2 (issue 22): structure, list and study generators ------------------------------------------

#: hostile YAML structures, each ``size`` steering how large it grows (text made by :func:`structure`)
STRUCTURES = ("alias", "complex_key", "merge", "long_key", "escape_key", "escape_value", "deep", "tag",
              "many_keys", "bidi")


def structure(kind: str, size: int) -> str:
    """A YAML text of the hostile ``kind`` (a few hundred bytes that would expand to ``10**size``)."""
    size = max(1, min(size, 12))
    if kind == "alias":
        lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
        lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, size)]
        return "\n".join(lines) + "\n"
    if kind == "complex_key":
        lines = ["? &k0 [a, a, a, a, a, a, a, a, a, a]", ": 0"]
        for i in range(1, size):
            lines += [f"? &k{i} [{', '.join([f'*k{i - 1}'] * 10)}]", f": {i}"]
        return "\n".join(lines) + "\n"
    if kind == "merge":
        lines = ["m0: &m0 {k0: 0, k1: 1}"]
        lines += [f"m{i}: &m{i} {{<<: [*m{i - 1}, *m{i - 1}, *m{i - 1}, *m{i - 1}]}}" for i in range(1, size)]
        return "\n".join(lines) + "\n"
    if kind == "long_key":
        return f'? "{"k" * (10 * 4**size)}"\n: 1\n'
    if kind == "escape_key":
        return f'"\\e[2J\\e[31mFAKE PASS{"!" * size}": 1\n'
    if kind == "escape_value":
        return f'name: "\\e[2J\\e[31mFAKE PASS\\a\\r{"!" * size}"\n'
    if kind == "deep":
        return "x: " + "[" * (50 * size) + "]" * (50 * size) + "\n"
    if kind == "tag":
        return f"x: !!python/object/apply:os.system ['echo {'h' * size}']\n"
    if kind == "many_keys":
        return "".join(f"k{i}: {i}\n" for i in range(min(10**size, 200_000)))
    return f'name: "abc\\u202edesrever{"!" * size}"\n'  # bidirectional override


#: list fields of the fan spec and the YAML item each repeats
LISTS: tuple[tuple[tuple[Any, ...], Any], ...] = (
    (("analysis", "harmonics"), 1),
    (("analysis", "disturbance_speeds"), "100 rpm"),
    (("plant", "structural_modes"), {"frequency": "2 kHz", "damping_ratio": 0.02, "gain": "1e-6 m/A"}),
    (("passive_bearings", 0, "rotor_rings"),
     {"inner_radius": "5 mm", "outer_radius": "10 mm", "height": "2 mm", "z": "0 mm", "magnetization": "up"}),
    (("passive_bearings",), None),  # copies of the first bearing, renamed
    (("gates",), None),  # many gate entries
)
#: point counts a spec may ask for
COUNTS = ((("analysis", "speed_points"), (2, 400, 20_000, 100_000, 100_001, 10**9)),
          (("analysis", "frequency_points"), (10, 2000, 100_000, 100_001, 10**9)))


def list_case(which: int, length: int, count: int, count_value: int) -> Case:
    """The fan with one list grown to ``length`` items and one point count set (hypothesis shrinks both)."""
    data = copy.deepcopy(FAN_DATA)
    path, item = LISTS[which % len(LISTS)]
    parent = data
    for part in path[:-1]:
        parent = parent[part]
    if path == ("passive_bearings",):
        first = data["passive_bearings"][0]
        data["passive_bearings"] = [{**copy.deepcopy(first), "name": f"b{i}"} for i in range(length)]
    elif path == ("gates",):
        data["gates"] = {f"gate-{i}": {"enabled": True} for i in range(length)}
    else:
        parent[path[-1]] = [copy.deepcopy(item) for _ in range(length)]
    cpath, values = COUNTS[count % len(COUNTS)]
    data[cpath[0]][cpath[1]] = values[count_value % len(values)]
    return Case(data)


#: study-file values a stranger may write
STUDY_SAMPLES = (4, 0, -1, 10**7, 10**12, "nan", 3.5, True)
STUDY_CHUNKS = (1, 4, 0, 10**5, 10**9, "x")
STUDY_OVERRIDES = ({}, {"analysis.speed_points": 100_000}, {"analysis.frequency_points": 100_000},
                   {"rotor.mass": "-1 kg"}, {"nosuch.path": 1}, {"rotor.inertia_polar": "1e6 kg*m^2"},
                   {"analysis.harmonics": [1] * 50})
STUDY_SPREADS = ("1 %", "nan %", "inf %", "-5 %", "1e308 %", "abc", "10 um", "0 %")
STUDY_GATES: tuple[Any, ...] = ("all", [], ["steady-current"], ["no-such-gate"], ["steady-current"] * 200)


def study_case(samples: int, chunk: int, overrides: int, spread: int, gates: int) -> str:
    """A study file's text from drawn indices (spec: fan.yaml beside it)."""
    doc: dict[str, Any] = {
        "spec": "fan.yaml",
        "samples": STUDY_SAMPLES[samples % len(STUDY_SAMPLES)],
        "chunk_size": STUDY_CHUNKS[chunk % len(STUDY_CHUNKS)],
        "overrides": STUDY_OVERRIDES[overrides % len(STUDY_OVERRIDES)],
        "gates": STUDY_GATES[gates % len(STUDY_GATES)],
        "parameters": [{"path": "rotor.mass", "distribution": "normal",
                        "std": STUDY_SPREADS[spread % len(STUDY_SPREADS)]}],
    }
    return yaml.safe_dump(doc, sort_keys=False)


# --- round 3 (issue 25): measured-data files as an instrument or a stranger hands them over -----------

#: where tests/measured_files.py's committed sample of every form lives
MEASURED_DATA = ROOT / "tests" / "data" / "measured"
#: (sample file, what reads it): ``fit`` reads a response, ``actuator`` a spec's force curve;
#: a .mat file needs its variables named (the fit's options, the spec's mapping)
MEASURED_FORMS: tuple[tuple[str, str], ...] = (
    ("real-imag-si.csv", "fit"), ("db-um.csv", "fit"), ("rad-per-s.csv", "fit"), ("frf.uff", "fit"),
    ("rig.mat", "fit"), ("force-units.csv", "actuator"), ("force-legacy.csv", "actuator"),
    ("force.mat", "actuator"),
)
#: what a mutation writes into a file: numbers out of range, non-numbers, control and escape bytes,
#: a hostile unit cell, a bidirectional override, invalid UTF-8
MEASURED_BYTES = (b"nan", b"inf", b"-1e308", b"1e-320", b"0", b"x", b"", b"9**9**9", b"\x00",
                  b"\x1b[2J\x1b[31m",
                  b"[dB re 1e999 m/A]", b"\xe2\x80\xae", b"\xff\xfe", b",,,,", b"\n\n", b"1" * 400)
#: mutations: 0 a cell replaced, 1 a header cell replaced, 2 cut at a byte, 3 a line dropped,
#: 4 a line repeated (frequencies no longer increasing), 5 bytes inserted, 6 a byte flipped
MEASURED_MUTATIONS = 7


def measured_case(form: int, mutation: int, where: int, value: int) -> tuple[str, bytes, str]:
    """A sample file mutated once; returns (file name, its bytes, the command that reads it)."""
    name, command = MEASURED_FORMS[form % len(MEASURED_FORMS)]
    data = (MEASURED_DATA / name).read_bytes()
    put = MEASURED_BYTES[value % len(MEASURED_BYTES)]
    kind = mutation % MEASURED_MUTATIONS
    lines = data.split(b"\n")
    at = where % max(len(data), 1)
    if kind in (0, 1) and len(lines) > 1:
        row = 0 if kind == 1 else 1 + where % (len(lines) - 1)
        cells = lines[row].split(b",")
        cells[where % len(cells)] = put
        lines[row] = b",".join(cells)
        data = b"\n".join(lines)
    elif kind == 2:
        data = data[:at]
    elif kind in (3, 4) and lines:
        row = where % len(lines)
        lines[row : row + 1] = [] if kind == 3 else [lines[row], lines[row]]
        data = b"\n".join(lines)
    elif kind == 5:
        data = data[:at] + put + data[at:]
    elif data:
        data = data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1 :]
    return name, data, command


def measured_args(name: str, command: str, folder: Path) -> list[str]:
    """The command line reading ``folder/name`` (for ``actuator``, a spec naming it is written)."""
    path = folder / name
    if command == "fit":
        mat = ["--frequency", "f", "--frequency-unit", "Hz", "--response", "H", "--response-unit", "m/A"]
        return ["fit", str(path), *(mat if name.endswith(".mat") else [])]
    data = copy.deepcopy(FAN_DATA)
    force: Any = name
    if name.endswith(".mat"):
        force = {"file": name, "gap": "g", "gap_unit": "mm", "force": "F", "force_unit": "N",
                 "current": "I", "current_unit": "A"}
    data["measured"]["actuator_force"] = force
    spec = folder / "measured.yaml"
    spec.write_text(yaml.safe_dump(data, allow_unicode=True, sort_keys=False), encoding="utf-8")
    return ["actuator", str(spec)]
