"""Hostile and extreme input (issue 14): no leak, no hang, no traceback, no half-written output.

Each test is one case of the issue, run through the real error boundary (``main``), in-process
where that is enough (tests/fuzz_cli.py: time-bounded, tracebacks reported) and as a
subprocess where signals are involved. Expected exit codes are the documented ones
(0 pass, 1 a gate fails, 2 invalid input, 130 Ctrl-C, 143 SIGTERM).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import pytest

from fuzz_cli import Outcome, run_cli

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"
FAN_TEXT = FAN.read_text(encoding="utf-8")
SECRET = "hunter2-secret-value"


def cli(*args: str, seconds: float = 60.0) -> Outcome:
    """``ambdesign ARGS`` in-process; fails the test on a traceback, hang or odd exit code."""
    out = run_cli(list(args), seconds=seconds)
    assert out.crash is None, out.crash
    return out


def spec_with(folder: Path, old: str, new: str, name: str = "spec.yaml") -> Path:
    """The fan spec with one text replaced, beside copies of its data files."""
    import shutil

    assert old in FAN_TEXT, old
    for csv in FAN.parent.glob("*.csv"):
        shutil.copy(csv, folder / csv.name)
    p = folder / name
    p.write_text(FAN_TEXT.replace(old, new), encoding="utf-8")
    return p


def line_of(path: Path, text: str) -> int:
    return next(i for i, t in enumerate(path.read_text().splitlines(), 1) if text in t)


# --- leaks: data files stay inside the spec's folder ------------------------------------------


@pytest.mark.parametrize(
    "target", ["/etc/passwd", "../../../../../../../../etc/passwd", "/proc/self/environ"]
)
def test_data_path_outside_the_folder_is_refused(tmp_path: Path, target: str) -> None:
    os.environ["AMBDESIGN_TEST_SECRET"] = SECRET  # would show if /proc/self/environ were echoed
    try:
        spec = spec_with(tmp_path, "frf: fan-frf.csv", f"frf: {target}")
        out = cli("check", str(spec), "--json", str(tmp_path / "v.json"))
    finally:
        del os.environ["AMBDESIGN_TEST_SECRET"]
    assert out.code == 2
    line = line_of(spec, "frf:")
    assert f"{spec}:{line}:" in out.err
    assert "measured.frf" in out.err
    assert "inside the spec's folder" in out.err
    assert "--allow-data-outside" in out.err
    for leaked in ("root:", SECRET, "PATH="):
        assert leaked not in out.err + out.out
    doc = json.loads((tmp_path / "v.json").read_text())
    assert doc["passed"] is False
    assert doc["error"]["exit_code"] == 2


@pytest.mark.parametrize("target", ["/etc/passwd", "../../../../../../../../proc/self/environ"])
def test_study_spec_outside_the_study_folder_is_refused(tmp_path: Path, target: str) -> None:
    """A study file is input from strangers too: its ``spec:`` may not read (and quote) another file."""
    os.environ["AMBDESIGN_TEST_SECRET"] = SECRET
    try:
        study = tmp_path / "study.yaml"
        study.write_text(
            f"spec: {target}\nsamples: 4\n"
            "parameters:\n  - {path: rotor.mass, distribution: normal, std: 1 %}\n",
            encoding="utf-8",
        )
        out = cli("study", str(study))
    finally:
        del os.environ["AMBDESIGN_TEST_SECRET"]
    assert out.code == 2
    assert f"{study}:1:" in out.err
    assert "inside the study file's folder" in out.err
    assert "--allow-data-outside" in out.err
    for leaked in ("root:", SECRET, "PATH="):
        assert leaked not in out.err + out.out


def test_symlink_out_of_the_folder_is_followed_and_refused(tmp_path: Path) -> None:
    secret = tmp_path / "secret.csv"
    secret.write_text(f"TOKEN={SECRET}\n")
    folder = tmp_path / "specs"
    folder.mkdir()
    (folder / "link.csv").symlink_to(secret)
    spec = spec_with(folder, "frf: fan-frf.csv", "frf: link.csv")
    out = cli("check", str(spec))
    assert out.code == 2
    assert "resolves outside" in out.err
    assert SECRET not in out.err + out.out


def test_allow_data_outside_reads_but_never_quotes(tmp_path: Path) -> None:
    secret = tmp_path / "secret.csv"
    secret.write_text(f"TOKEN={SECRET}\n1,2,3\n")
    folder = tmp_path / "specs"
    folder.mkdir()
    spec = spec_with(folder, "frf: fan-frf.csv", f"frf: {secret}")
    out = cli("--allow-data-outside", "check", str(spec))
    assert out.code == 2
    assert f"{secret}:1:" in out.err  # located: the file and line are the user's business
    assert "content not shown" in out.err
    assert SECRET not in out.err + out.out


def test_inside_the_folder_a_short_escaped_excerpt_only(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "frf: fan-frf.csv", "frf: bad.csv")
    cell = "\x1b[31m" + "A" * 200  # an escape sequence, then far more than an excerpt
    (tmp_path / "bad.csv").write_text(f"frequency_hz,magnitude,phase_deg\n1,{cell},0\n2,1,0\n")
    out = cli("check", str(spec))
    assert out.code == 2
    (msg,) = [x for x in out.err.splitlines() if "bad.csv:2" in x]
    assert "\\x1b" in msg
    assert "\x1b" not in msg
    assert "A" * 41 not in msg  # at most 40 characters of the line (ambdesign.io.EXCERPT_CHARS)
    assert f"{len(cell)} characters" in msg


def test_command_line_data_paths_must_be_regular_files(tmp_path: Path) -> None:
    out = cli("check", "--frf", str(tmp_path))
    assert out.code == 2
    assert "--frf: expected a regular CSV file" in out.err
    assert "a folder" in out.err
    out = cli("actuator", "--fit", str(tmp_path))
    assert out.code == 2
    assert "--fit: expected a regular CSV file" in out.err


# --- hangs and memory --------------------------------------------------------------------------


def test_power_tower_unit_string_is_refused_at_once(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "mass: 0.2 kg", 'mass: "9**9**9 g"')
    t0 = time.process_time()  # CPU time: what the command did, not the machine's load
    out = cli("check", str(spec), seconds=10)
    assert time.process_time() - t0 < 5  # a grammar check, not a computation
    assert out.code == 2
    assert f"{spec}:{line_of(spec, '9**9**9')}:" in out.err
    assert "rotor.mass" in out.err


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("coil_inductance: 2.12 mH", "coil_inductance: 1 nH", "active_bearing.coil_inductance"),
        ("coil_resistance: 2.0 ohm", "coil_resistance: 20000 ohm", "active_bearing.coil_inductance"),
        ("duration: 0.5 s", "duration: 20 s", "liftoff.duration"),
        ("sample_rate: 10 kHz", "sample_rate: 1 MHz", "liftoff.duration"),
    ],
)
def test_simulation_work_is_capped_with_a_located_error(
    tmp_path: Path, old: str, new: str, field: str
) -> None:
    from ambdesign.timedomain.integrator import MAX_STEPS, MAX_SUBSTEPS

    spec = spec_with(tmp_path, old, new)
    t0 = time.process_time()  # CPU time: what the command did, not the machine's load
    out = cli("check", str(spec), seconds=30)
    assert time.process_time() - t0 < 15
    assert out.code == 2
    assert f"{spec}:{line_of(spec, field.split('.')[1] + ':')}:" in out.err
    assert field in out.err
    assert f"{MAX_SUBSTEPS:,}" in out.err or f"{MAX_STEPS:,}" in out.err
    assert "docs/security.md" in out.err


def test_tiny_mass_is_outside_the_documented_window(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "mass: 0.2 kg", "mass: 1e-30 kg")
    out = cli("check", str(spec))
    assert out.code == 2
    assert f"{spec}:{line_of(spec, 'mass: 1e-30')}:" in out.err
    assert "rotor.mass" in out.err
    assert "magnitude 1e-09 to 1e+06 kg" in out.err


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_spec_path_to_a_device_is_refused_without_reading(device: str) -> None:
    out = cli("check", device, seconds=10)
    assert out.code == 2
    assert f"{device}: expected a regular spec file, instead received a device" in out.err


def test_device_named_as_data_file(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "frf: fan-frf.csv", "frf: /dev/zero")
    out = cli("--allow-data-outside", "check", str(spec), seconds=10)
    assert out.code == 2
    assert "expected a regular data file" in out.err
    assert "a device" in out.err


def test_fifo_never_blocks(tmp_path: Path) -> None:
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)
    out = cli("check", str(fifo), seconds=10)
    assert out.code == 2
    assert "a FIFO" in out.err
    data_fifo = tmp_path / "frf.csv"
    os.mkfifo(data_fifo)
    spec = spec_with(tmp_path, "frf: fan-frf.csv", "frf: frf.csv", name="other.yaml")
    out = cli("check", str(spec), seconds=10)
    assert out.code == 2
    assert "expected a regular data file" in out.err
    assert "a FIFO" in out.err


def test_read_limited_checks_the_open_file_and_stops_at_the_limit(tmp_path: Path) -> None:
    from ambdesign.io import FileReadError, read_limited

    # /proc files report st_size 0 but have content: the bound must hold while reading
    assert os.stat("/proc/self/status").st_size == 0
    with pytest.raises(FileReadError, match="at most 10 bytes, instead received more"):
        read_limited("/proc/self/status", limit=10)
    big = tmp_path / "big.csv"
    with open(big, "wb") as fh:
        fh.truncate(20_000_000)  # sparse
    with pytest.raises(FileReadError, match="at most 10,000,000 bytes, instead received 20,000,000"):
        read_limited(big, limit=10_000_000)
    with pytest.raises(FileReadError, match="a device"):
        read_limited("/dev/zero", limit=10)
    assert read_limited(FAN, limit=1_000_000) == FAN.read_bytes()


def test_frf_row_count_is_bounded(tmp_path: Path) -> None:
    from ambdesign.control.frf_data import MAX_POINTS

    spec = spec_with(tmp_path, "frf: fan-frf.csv", "frf: long.csv")
    rows = "\n".join(f"{i + 1},1,0" for i in range(MAX_POINTS + 1))
    (tmp_path / "long.csv").write_text("frequency_hz,magnitude,phase_deg\n" + rows + "\n")
    out = cli("check", str(spec))
    assert out.code == 2
    assert f"expected at most {MAX_POINTS:,} data rows" in out.err
    # the case: a 1e6-row FRF (650 MB once parsed) is refused by its size, unread
    (tmp_path / "long.csv").write_text(
        "frequency_hz,magnitude,phase_deg\n" + "".join(f"{i + 1},1,0\n" for i in range(1_000_000))
    )
    t0 = time.process_time()  # CPU time: what the command did, not the machine's load
    out = cli("check", str(spec))
    assert time.process_time() - t0 < 5
    assert out.code == 2
    assert "expected a frequency-response CSV file of at most 10,000,000 bytes" in out.err


# --- tracebacks that were exit 1 ---------------------------------------------------------------


def test_unwritable_output_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import errno
    import tempfile

    out = cli("check", "--json", "/proc/self/x.json")  # a kernel file system: no files can be made
    assert out.code == 2
    assert "/proc/self/x.json" in out.err
    assert "verdict" not in out.out  # checked before any work

    def read_only(*args: Any, **kwargs: Any) -> Any:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    out = cli("check", "--json", str(tmp_path / "v.json"))
    assert out.code == 2
    assert f"{tmp_path / 'v.json'}: expected a writable folder" in out.err
    assert "Read-only file system" in out.err


def test_output_under_a_file(tmp_path: Path) -> None:
    afile = tmp_path / "afile"
    afile.write_text("x")
    out = cli("check", "--json", str(afile / "x.json"))
    assert out.code == 2
    assert "expected an existing folder for x.json, instead received a file" in out.err
    assert "verdict" not in out.out


def test_report_into_a_file(tmp_path: Path) -> None:
    target = tmp_path / "report"
    target.write_text("mine")
    t0 = time.process_time()  # CPU time: what the command did, not the machine's load
    out = cli("report", "-o", str(target), "-q")
    assert time.process_time() - t0 < 3  # refused before the report is built (about 9 s)
    assert out.code == 2
    assert f"{target}: expected a folder for the outputs" in out.err
    assert target.read_text() == "mine"


@pytest.mark.parametrize("digits", [400, 5000])
def test_huge_integers(tmp_path: Path, digits: int) -> None:
    spec = spec_with(tmp_path, "rated_speed: 4000 rpm", "rated_speed: " + "9" * digits)
    out = cli("check", str(spec))
    assert out.code == 2
    assert f"{spec}:{line_of(spec, 'rated_speed:')}:" in out.err
    assert "9" * 50 not in out.err  # described, not printed


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("rated_speed: 4000 rpm", "rated_speed: 1.7e308 rpm", "rotor.rated_speed"),
        ("bandwidth: 50 Hz", "bandwidth: 1e-300 Hz", "controller.bandwidth"),
        ("pole_area_inner: 3.14e-4 m^2", "pole_area_inner: 5e-324 m^2", "active_bearing.pole_area_inner"),
        ("sample_rate: 10 kHz", "sample_rate: 2e26 kHz", "controller.sample_rate"),
    ],
)
def test_extreme_values_are_located_errors(tmp_path: Path, old: str, new: str, field: str) -> None:
    spec = spec_with(tmp_path, old, new)
    out = cli("check", str(spec))
    assert out.code == 2
    assert f"{spec}:{line_of(spec, new)}:" in out.err
    assert field in out.err
    assert "documented limits" in out.err


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("num: [[10], [1.98926e-4, 1]]", "num: [[10, 0], [1.98926e-4, 1]]", "plant.identified.num"),
        ("den: [[0.21, 0, -1.0e5], [1.061571e-3, 1]]", "den: [[0.21, 0, 0], [1.061571e-3, 1]]",
         "plant.identified.den"),
    ],
)
def test_identified_plant_with_zero_static_gain(tmp_path: Path, old: str, new: str, field: str) -> None:
    spec = spec_with(tmp_path, old, new)
    out = cli("check", str(spec), "--json", str(tmp_path / "v.json"))
    assert out.code == 2
    assert f"{spec}:{line_of(spec, new.split(':', maxsplit=1)[0] + ':')}:" in out.err
    assert field in out.err
    doc = json.loads((tmp_path / "v.json").read_text())
    assert doc["error"]["exit_code"] == 2
    assert field in doc["error"]["messages"][0]


def test_numpy_warnings_become_messages(monkeypatch: pytest.MonkeyPatch) -> None:
    import numpy as np

    from ambdesign.rotor import bounds

    real = bounds.analyse

    def overflowing(design: Any, results: Any) -> Any:
        np.exp(np.array([1000.0]))  # RuntimeWarning: overflow encountered in exp
        return real(design, results)

    with pytest.warns(RuntimeWarning):  # outside the CLI numpy does warn
        np.exp(np.array([1000.0]))
    monkeypatch.setattr(bounds, "analyse", overflowing)
    out = cli("check")
    assert out.code == 2
    (line,) = out.err.splitlines()
    assert line.startswith("error: fan.yaml (bundled): expected a design whose numbers stay finite")
    assert "overflow encountered in exp" in line
    assert "RuntimeWarning:" in line
    assert "warnings.warn" not in out.err


# --- output integrity --------------------------------------------------------------------------


PAUSED_CLI = ROOT / "tests" / "paused_cli.py"


def _interrupt(args: list[str], sig: int, folder: Path, point: str) -> subprocess.CompletedProcess[str]:
    """``ambdesign ARGS`` in ``folder``/work, sent ``sig`` once it has reached ``point``.

    The CLI runs under ``tests/paused_cli.py``, which stops it at ``point`` and touches a
    marker; the signal is sent only then, so it lands where the test says whatever the
    machine's speed or load (a fixed delay once came after an idle machine's report
    had finished). ``folder`` holds the marker; the CLI's working folder is ``folder/work``.
    """
    work = folder / "work"
    work.mkdir(exist_ok=True)
    marker = folder / "paused"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "AMBDESIGN_NO_CACHE": "1"}
    proc = subprocess.Popen(
        [sys.executable, str(PAUSED_CLI), str(marker), point, *args], cwd=work, env=env,
        # a signal can cut the table mid-character: decode leniently, the test reads stderr's last line
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, encoding="utf-8", errors="replace",
    )
    try:
        deadline = time.monotonic() + 300.0  # start-up and the work before the point, on a loaded machine
        while not marker.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        if not marker.exists():
            proc.kill()
            out, err = proc.communicate(timeout=60)
            pytest.fail(f"the CLI never reached {point} (exit {proc.returncode}): {err[-500:]}")
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.mark.parametrize(("sig", "code", "word", "point"), [
    (signal.SIGINT, 130, "aborted", "report-building"),
    (signal.SIGTERM, 143, "aborted (terminated)", "report-building"),
    (signal.SIGTERM, 143, "aborted (terminated)", "report-staging"),
])
def test_interrupted_report_leaves_nothing(tmp_path: Path, sig: int, code: int, word: str,
                                           point: str) -> None:
    # the signal arrives while the report is built, or once its first file is staged (both
    # signals take the same path through the CLI's handler: the staging case once)
    done = _interrupt(["report", "-o", "out", "-q"], sig, tmp_path, point)
    assert done.returncode == code, done.stderr
    assert done.stderr.strip().splitlines()[-1] == word
    assert "Traceback" not in done.stderr
    assert list((tmp_path / "work").iterdir()) == []  # no report, no half report, no temporary folder


@pytest.mark.parametrize("point", ["report-building", "report-staging"])
def test_interrupted_report_into_an_existing_report_keeps_it(tmp_path: Path, point: str) -> None:
    # staged inside the existing folder: the half-written set must go, the earlier report stay
    out = tmp_path / "work" / "out"
    (out / "figures").mkdir(parents=True)
    for name in ("report.html", "report.md", "check.json", "figures/campbell.png"):
        (out / name).write_text(f"an earlier report's {name}")
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    done = _interrupt(["report", "-o", "out", "-q", "--force"], signal.SIGTERM, tmp_path, point)
    assert done.returncode == 143, done.stderr
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    if point == "report-staging":  # the staging folder sits inside the existing report folder
        assert sorted(p.name for p in out.iterdir()) == ["check.json", "figures", "report.html", "report.md"]
    assert [p.name for p in (tmp_path / "work").iterdir()] == ["out"]


def test_ctrl_c_during_check_prints_aborted(tmp_path: Path) -> None:
    # the first of the twelve specs is checked, the second about to be read when Ctrl-C comes
    spec_with(tmp_path, "name: Yeh", "name: Yeh")
    done = _interrupt(["check", *[str(tmp_path / "spec.yaml")] * 12, "--json", "v.json"], signal.SIGINT,
                      tmp_path, "check-second-spec")
    assert done.returncode == 130, done.stderr
    assert done.stderr.strip().splitlines()[-1] == "aborted"
    assert not (tmp_path / "work" / "v.json").exists()


def test_init_is_all_or_nothing(tmp_path: Path) -> None:
    (tmp_path / "fan-frf.csv").write_text("mine")
    out = cli("init", str(tmp_path / "fan.yaml"))
    assert out.code == 2
    assert "fan-frf.csv exists" in out.err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fan-frf.csv"]  # the spec was not written
    assert (tmp_path / "fan-frf.csv").read_text() == "mine"
    out = cli("init", str(tmp_path / "fan.yaml"), "--force")
    assert out.code == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["actuator-force.csv", "fan-frf.csv", "fan.yaml"]
    assert cli("check", str(tmp_path / "fan.yaml")).code in (0, 1)  # a valid spec: a verdict


def test_force_never_replaces_a_symlink_or_fifo(tmp_path: Path) -> None:
    mine = tmp_path / "mine.json"
    mine.write_text("keep")
    link = tmp_path / "link.json"
    link.symlink_to(mine)
    out = cli("check", "--json", str(link), "--force")
    assert out.code == 2
    assert "a symbolic link" in out.err
    assert "not replaced, even with --force" in out.err
    assert link.is_symlink()
    assert mine.read_text() == "keep"
    fifo = tmp_path / "pipe.xml"
    os.mkfifo(fifo)
    out = cli("check", "--junit", str(fifo), "--force", seconds=10)
    assert out.code == 2
    assert "a FIFO" in out.err


def test_several_specs_each_have_an_entry(tmp_path: Path) -> None:
    bad = spec_with(tmp_path, "mass: 0.2 kg", "mass: 0.2 rpm", name="bad.yaml")
    missing = tmp_path / "missing.yaml"
    js, junit = tmp_path / "all.json", tmp_path / "all.xml"
    out = cli("check", str(FAN), str(bad), str(missing), "--json", str(js), "--junit", str(junit))
    assert out.code == 2
    docs = json.loads(js.read_text())
    assert [d["spec"] for d in docs] == [str(FAN), str(bad), str(missing)]
    fan_passes = cli("check", str(FAN)).code == 0
    assert [d["passed"] for d in docs] == [fan_passes, False, False]
    assert "error" not in docs[0]
    assert "rotor.mass" in docs[1]["error"]["messages"][0]
    assert "missing file" in docs[2]["error"]["messages"][0]
    root = ET.parse(junit).getroot()
    assert root.get("errors") == "2"
    suites = root.findall("testsuite")
    assert len(suites) == 3
    for suite, spec in zip(suites[1:], (bad, missing), strict=True):
        (case,) = suite.findall("testcase")
        err = case.find("error")
        assert err is not None
        assert str(spec) in (err.get("message") or "")


# --- terminal text is text ---------------------------------------------------------------------


def test_messages_are_not_markup_or_emoji(tmp_path: Path) -> None:
    # an unknown key on line 100: rich would print "spec.yaml:100:1" as "spec.yaml💯1"
    spec = spec_with(tmp_path, "name: Yeh", "name: Yeh")
    spec.write_text("#\n" * 99 + "':x: [red]k': 1\n" + FAN_TEXT)
    out = cli("check", str(spec))
    assert out.code == 2
    (line,) = out.err.splitlines()
    assert line.startswith(f"error: {spec}:100:1 ")
    assert "':x: [red]k'" in line  # the key as written: no emoji, no markup swallowed
    assert "\U0001f4af" not in out.err
    assert "\u274c" not in out.err


def test_design_name_is_printed_literally(tmp_path: Path) -> None:
    name = "[bold red]:x: fan[/bold red] :100:"
    spec = spec_with(tmp_path, "name: Yeh (2015) 127 mm semi-active magnetically levitated axial fan",
                     f"name: '{name}'")
    out = cli("check", str(spec))
    assert out.code in (0, 1)  # a valid spec: a verdict
    assert name in out.out
    assert "\u274c" not in out.out
    assert "\U0001f4af" not in out.out
