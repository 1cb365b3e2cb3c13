"""The repository stays ruff- and mypy-clean (part of the one test command).

Both run in a child process from the repository root; the session starts them as soon as it
has collected these tests (tests/tooling_runs.py), so mypy's cold run overlaps the rest of the
suite on a second core. The verdict is the command's exit code, as before.
"""

from __future__ import annotations

from tooling_runs import finished


def test_ruff_clean() -> None:
    proc = finished("ruff")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_mypy_clean() -> None:
    proc = finished("mypy")
    assert proc.returncode == 0, proc.stdout[-5000:] + proc.stderr[-2000:]
