"""ruff and mypy, started in the background when the session collects tests/test_tooling.py.

mypy on a fresh clone (no ``.mypy_cache``) is the suite's longest single check, about 40 s of
one core idle, spent in a child process while pytest waits. Started as soon as collection ends
(tests/conftest.py), it runs on the machine's second core beside the other tests, and
``tests/test_tooling.py`` reads its exit code and output when it gets there: the same command,
the same verdict, on a 2-core machine about 40 s less wall time. Run alone (or with the hook
not called), :func:`finished` starts the command itself and waits, as before.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import IO

ROOT = Path(__file__).resolve().parents[1]


def _ruff() -> list[str]:
    ruff = shutil.which("ruff")
    return [ruff] if ruff else [sys.executable, "-m", "ruff"]


#: the commands, run from the repository root
COMMANDS: dict[str, list[str]] = {
    "ruff": [*_ruff(), "check", "src", "tests", "benchmarks", "docs"],
    "mypy": [sys.executable, "-m", "mypy"],
}

_RUNNING: dict[str, tuple[subprocess.Popen[bytes], IO[bytes], IO[bytes]]] = {}


def start(name: str) -> None:
    """Start ``name`` in the background (once), its output into temporary files (no pipe to fill)."""
    if name in _RUNNING:
        return
    out = tempfile.TemporaryFile()  # noqa: SIM115 (closed by finished or stop_all, after the run)
    err = tempfile.TemporaryFile()  # noqa: SIM115
    proc = subprocess.Popen(COMMANDS[name], cwd=ROOT, stdout=out, stderr=err)
    _RUNNING[name] = (proc, out, err)


def finished(name: str, timeout: float = 900.0) -> subprocess.CompletedProcess[str]:
    """Wait for ``name`` (starting it first if it was not) and return its exit code and output."""
    start(name)
    proc, out, err = _RUNNING.pop(name)
    try:
        proc.wait(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    texts = []
    for fh in (out, err):
        fh.seek(0)
        texts.append(fh.read().decode("utf-8", errors="replace"))
        fh.close()
    return subprocess.CompletedProcess(COMMANDS[name], proc.returncode, texts[0], texts[1])


def stop_all() -> None:
    """End the commands no test waited for (a run stopped early, or the tests deselected)."""
    for name in list(_RUNNING):
        proc, out, err = _RUNNING.pop(name)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        out.close()
        err.close()
