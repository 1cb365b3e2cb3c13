"""The terminal (issue 16): 80-column gate table, COLUMNS when piped, completion, -q, closed stdout."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from ambdesign.gates import gate_ids

HEAVY = Path(__file__).resolve().parent / "data" / "heavy_rings.yaml"


def _run(*args: str, columns: int | None = None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env.pop("COLUMNS", None)
    if columns is not None:
        env["COLUMNS"] = str(columns)
    return subprocess.run(
        [sys.executable, "-m", "ambdesign", *args], capture_output=True, text=True, env=env, check=False
    )


@pytest.mark.parametrize("columns", [80, 60, 40])
@pytest.mark.parametrize("spec", [None, HEAVY], ids=["fan", "heavy"])
def test_gate_table_fits_the_width_and_keeps_every_id_whole(columns: int, spec: Path | None) -> None:
    """Must show: `COLUMNS=80 ambdesign check` prints no line over 80 characters and every gate id whole."""
    proc = _run("check", *([str(spec)] if spec else []), columns=columns)
    assert proc.returncode in (0, 1), proc.stderr
    lines = proc.stdout.splitlines()
    assert max(len(line) for line in lines) <= columns
    tokens = {tok for line in lines for tok in line.split()}
    missing = [g for g in gate_ids() if g not in tokens]
    assert not missing, f"gate ids cut or missing at {columns} columns: {missing}"
    assert "…" not in proc.stdout  # rich's ellipsis: nothing truncated


def test_numbers_are_whole_at_80_columns() -> None:
    """Every value, limit and margin the wide table shows is on the gate's one line of the 80-column table.

    At 80 columns the units stand in a column of their own (issue 21: the table fits 80 columns
    instead of stacking), so each cell's number, sense and unit are found whole on that line.
    """
    wide = _run("check", columns=200).stdout
    narrow = _run("check", columns=80).stdout
    lines = {line.split()[1]: line.split() for line in narrow.splitlines()
             if line.split()[:1] in (["pass"], ["FAIL"], ["warn"], ["n/a"])}
    assert len(lines) == len(gate_ids())  # one line per gate: not stacked
    rows = [line for line in wide.splitlines() if line.startswith("│") and "│" in line[1:]]
    n = 0
    for row in rows:
        cells = [c.strip() for c in row.strip("│").split("│")]
        gid = cells[1]
        if gid not in lines:  # the stiffness-bounds table below the gates
            continue
        shown = " ".join(lines[gid])
        for cell in cells[2:5]:
            for token in cell.split():
                assert token in shown.split() or token in shown, f"{gid}: {token!r} is cut at 80 columns"
                n += 1
    assert n >= 3 * 20


def test_piped_output_follows_columns() -> None:
    assert max(len(x) for x in _run("check", columns=100).stdout.splitlines()) == 100
    assert max(len(x) for x in _run("check").stdout.splitlines()) <= 120  # piped without COLUMNS: 120


def test_show_completion_prints_a_bash_script() -> None:
    proc = _run("--show-completion", "bash")
    assert proc.returncode == 0, proc.stderr
    assert "complete" in proc.stdout
    assert "_AMBDESIGN_COMPLETE" in proc.stdout
    assert "--install-completion" in _run("--help").stdout


def test_every_command_takes_quiet() -> None:
    import typer

    from ambdesign.cli.app import app

    root = typer.main.get_command(app)

    def commands(cmd: object, path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], object]]:
        subs = getattr(cmd, "commands", None)
        if not subs:
            return [(path, cmd)]
        return [c for name, sub in subs.items() for c in commands(sub, (*path, name))]

    found = commands(root)
    assert len(found) >= 15
    for path, cmd in found:
        opts = {o for p in cmd.params for o in getattr(p, "opts", [])}  # type: ignore[attr-defined]
        assert {"-q", "--quiet"} <= opts, f"ambdesign {' '.join(path)} has no -q/--quiet"


def test_quiet_check_prints_only_the_verdict(tmp_path: Path) -> None:
    import json

    doc = json.loads(_run("check", "--json", "-").stdout)
    proc = _run("check", "-q")
    assert proc.returncode == (0 if doc["passed"] else 1)
    # one line, the verdict, then what the spec relaxes (the bundled fan: three warnings, with reasons)
    line, *rest = proc.stdout.splitlines()
    relaxed = [g["id"] for g in doc["gates"] if g["relaxation"] is not None]
    assert relaxed
    assert rest[0] == "relaxed by the spec:"
    assert [r.split(":")[0].strip() for r in rest if r.startswith("  ")] == relaxed
    assert line.startswith(f"fan.yaml (bundled): {'PASS' if doc['passed'] else 'FAIL'}")
    assert f"{len(doc['gates'])} gates" in line
    for g in doc["gates"]:  # the failing error gates are named, no other
        blocking = g["status"] == "fail" and g["severity"] == "error"
        assert (g["id"] in line) == blocking, g["id"]
    assert proc.stderr == ""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    loud = _run("init", str(tmp_path / "a" / "fan.yaml"))
    assert "wrote" in loud.stderr
    quiet = _run("init", str(tmp_path / "b" / "fan.yaml"), "-q")
    assert quiet.returncode == 0
    assert quiet.stderr == ""
    assert quiet.stdout == ""


def test_closed_stdout_is_not_an_error() -> None:
    """`ambdesign check | head -1`: the reader closes the pipe early; the exit code stays the verdict's.

    Twelve failing specs (the failing example, whose explanations are long) print ~150 kB, more
    than a pipe buffers (64 kB on Linux), so the writer does meet the closed pipe.
    """
    fan = str(Path(__file__).resolve().parents[1] / "configs" / "fan-unstable.yaml")
    with subprocess.Popen(
        [sys.executable, "-m", "ambdesign", "check", *[fan] * 12],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    ) as proc:
        assert proc.stdout is not None
        assert proc.stderr is not None
        first = proc.stdout.readline()
        proc.stdout.close()  # like head after one line
        err = proc.stderr.read()
        code = proc.wait(timeout=120)
    assert first.startswith("verdict: FAIL")  # the verdict opens the output (and ends it)
    full = _run("check", *[fan] * 12)  # the same command with a reader that reads everything
    assert len(full.stdout) > 65536
    assert code == full.returncode, err
    assert "Traceback" not in err
    assert "BrokenPipe" not in err


def test_progress_draws_on_a_terminal_only(monkeypatch: pytest.MonkeyPatch) -> None:
    """The shared progress line: drawn on a terminal (stderr), silent when piped or with --quiet."""
    import io

    from rich.console import Console

    from ambdesign.cli import common

    buf = io.StringIO()
    monkeypatch.setattr(common, "_err_console", Console(file=buf, force_terminal=True, width=80))
    monkeypatch.setattr(common.STATE, "quiet", False)
    with common.progress("magpylib reference", total=2) as step:
        step("bearing I", advance=0)
        step()
        step()
    assert "magpylib reference" in buf.getvalue()
    buf.truncate(0)
    monkeypatch.setattr(common.STATE, "quiet", True)
    with common.progress("magpylib reference", total=2) as step:
        step()
    assert buf.getvalue() == ""
    monkeypatch.setattr(common, "_err_console", Console(file=buf, force_terminal=False))
    monkeypatch.setattr(common.STATE, "quiet", False)
    with common.progress("fit") as step:
        step()
    assert buf.getvalue() == ""


@pytest.mark.parametrize(
    ("module", "needle"),
    [
        ("passive", 'progress(f"passive bearings ({method})"'),
        ("simulate", 'progress("lift-off"'),
        ("simulate", 'progress("disturbance"'),
        ("report", 'progress("validate'),
        ("control", 'progress("fit")'),
    ],
)
def test_slow_commands_report_progress(module: str, needle: str) -> None:
    """The commands of issue 16's list (over a second) draw the shared progress line."""
    src = Path(__file__).resolve().parents[1] / "src" / "ambdesign" / "cli" / f"{module}.py"
    assert needle in src.read_text(encoding="utf-8")
