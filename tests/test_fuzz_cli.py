"""Fuzz ``ambdesign check`` with hostile variants of the bundled spec (issue 14, tests/fuzz_cli.py).

Numeric leaves are scaled by 10^k for k in [-30, 30], their signs flipped or replaced by
special values (0, NaN, infinities, 400-digit integers, ``9**9**9 g``...), optional sections
dropped and data paths swapped for hostile ones (outside the folder, devices, a FIFO, a
folder, a symlink out, a 50 MB file). Every case must end in exit 0, 1 or 2, with no
traceback, no leaked file content and within ``CASE_SECONDS``.

CI runs :data:`CI_CASES` cases. The long run (docs/security.md) is::

    python -m pytest -p no:cacheprovider tests/test_fuzz_cli.py --hypothesis-profile=fuzz-long

(profile registered in tests/conftest.py); set ``AMBDESIGN_FUZZ_REPORT=FILE`` to get the
counts (cases, exit codes, slowest case) written as JSON.
"""

from __future__ import annotations

import json
import os
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_cli import (
    CASE_SECONDS,
    HOSTILE_PATHS,
    LEAVES,
    OPTIONAL,
    SPECIAL,
    build_case,
    prepare_folder,
    run_cli,
)

#: cases in the default (CI) run: about 0.1 s each, most specs being invalid after the edits
CI_CASES = 200
CASES = max(CI_CASES, settings.default.max_examples)

STATS: dict[str, Any] = {"cases": 0, "codes": Counter(), "slowest": 0.0, "slowest_case": None}

decades = st.one_of(st.integers(-30, 30), st.integers(-2, 2))  # far, and near the design
edits = st.lists(
    st.tuples(st.integers(0, len(LEAVES) - 1), st.integers(0, 2), decades, st.integers(0, len(SPECIAL) - 1)),
    max_size=4,
)
drops = st.lists(st.integers(0, len(OPTIONAL) - 1), max_size=3)
paths = st.lists(st.tuples(st.integers(0, 1), st.integers(0, len(HOSTILE_PATHS) - 1)), max_size=2)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """The spec folder with the fan's data files and hostile neighbours; stats written after."""
    yield prepare_folder(tmp_path_factory.mktemp("fuzz"))
    report = os.environ.get("AMBDESIGN_FUZZ_REPORT")
    if report:
        doc = {**STATS, "codes": {str(k): v for k, v in sorted(STATS["codes"].items(), key=str)}}
        Path(report).write_text(json.dumps(doc, indent=2, default=str) + "\n")


@settings(
    max_examples=CASES,
    deadline=None,  # the time bound is CASE_SECONDS, enforced by run_cli
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(edits=edits, drops=drops, paths=paths, with_json=st.booleans())
def test_hostile_specs_end_cleanly(
    folder: Path, edits: list[Any], drops: list[int], paths: list[Any], with_json: bool
) -> None:
    case = build_case(edits, drops, paths)
    spec = folder / "case.yaml"
    spec.write_text(case.text(), encoding="utf-8")
    out_json = folder / "case.json"
    args = ["check", str(spec)] + (["--json", str(out_json), "--force"] if with_json else [])
    out = run_cli(args, seconds=CASE_SECONDS)
    STATS["cases"] += 1
    STATS["codes"][out.code] += 1
    if out.seconds > STATS["slowest"]:
        STATS["slowest"], STATS["slowest_case"] = out.seconds, (edits, drops, paths)
    if out.crash:  # also on stdout: hypothesis's own failure report can hide the message
        print("CRASH", out.crash[-2000:], case.text(), sep="\n")
    assert out.crash is None, f"{out.crash}\n--- spec ---\n{case.text()}"
    assert out.code in (0, 1, 2)
    text = out.out + out.err
    assert "hunter2" not in text  # the secret beside the folder, reached through link.csv
    assert "root:x:" not in text  # /etc/passwd
    assert "Traceback" not in text
    if out.code == 2:
        assert out.err.startswith("error: "), out.err[:500]
    if with_json:
        doc = json.loads(out_json.read_text())
        assert doc["spec"] == str(spec)
        assert doc["passed"] is (out.code == 0)
        # invalid input (2) is an error entry; so is a design no calculation can handle
        # (DesignError, 1: e.g. overlapping rings), while a failing gate (1) has a verdict
        assert "error" in doc or out.code != 2
        if "error" in doc:
            assert doc["error"]["exit_code"] == out.code
