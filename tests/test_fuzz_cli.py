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
    FAN,
    HOSTILE_PATHS,
    LEAVES,
    LISTS,
    MEASURED_BYTES,
    MEASURED_FORMS,
    MEASURED_MUTATIONS,
    OPTIONAL,
    SPECIAL,
    STRUCTURES,
    build_case,
    list_case,
    measured_args,
    measured_case,
    prepare_folder,
    run_cli,
    structure,
    study_case,
)

#: cases in the default (CI) run: about 0.1 s each, most specs being invalid after the edits
CI_CASES = 200
CASES = max(CI_CASES, settings.default.max_examples)

STATS: dict[str, Any] = {"cases": 0, "codes": Counter(), "slowest": 0.0, "slowest_case": None,
                         "by_generator": Counter(), "crashes": 0, "hangs": 0, "max_rss_mb": 0.0}
#: round 2 (issue 22): cases of each new generator, in CI and in the long run (fuzz-long)
LONG = settings.default.max_examples >= 1000
STRUCTURE_CASES = 400 if LONG else 40
LIST_CASES = 200 if LONG else 20
STUDY_CASES = 100 if LONG else 10
#: per-case bound of the list generator [s]: it asks for the largest accepted grids on purpose
#: (100,000 speed points take about 12 s idle, several times that on a loaded 2-core machine)
LIST_SECONDS = 4 * CASE_SECONDS


def record(generator: str, out: Any, case: Any) -> None:
    """Count a case (the long run's figures: cases, crashes, hangs, slowest case, largest RSS)."""
    import resource

    STATS["cases"] += 1
    STATS["by_generator"][generator] += 1
    STATS["codes"][out.code] += 1
    if out.crash:
        STATS["hangs" if out.crash.startswith("hang") else "crashes"] += 1
    if out.seconds > STATS["slowest"]:
        STATS["slowest"], STATS["slowest_case"] = out.seconds, (generator, case)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KB on Linux
    STATS["max_rss_mb"] = max(STATS["max_rss_mb"], rss)


def clean(out: Any) -> None:
    """What every case must show: a documented exit, no traceback, leak or terminal escape."""
    assert out.crash is None, out.crash
    assert out.code in (0, 1, 2)
    text = out.out + out.err
    assert "hunter2" not in text
    assert "root:x:" not in text
    assert "Traceback" not in text
    assert "\x1b" not in text
    assert "\x07" not in text
    if out.code == 2:
        assert out.err.startswith("error: "), out.err[:500]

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
        doc = {**STATS, "codes": {str(k): v for k, v in sorted(STATS["codes"].items(), key=str)},
               "by_generator": dict(STATS["by_generator"])}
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
    record("leaves", out, (edits, drops, paths))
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


SLOW = [HealthCheck.too_slow, HealthCheck.function_scoped_fixture, HealthCheck.data_too_large]


@settings(max_examples=STRUCTURE_CASES, deadline=None, suppress_health_check=SLOW)
@given(kind=st.sampled_from(STRUCTURES), size=st.integers(1, 12), inside=st.booleans(),
       with_junit=st.booleans())
def test_hostile_structures_end_cleanly(
    folder: Path, kind: str, size: int, inside: bool, with_junit: bool
) -> None:
    """Alias, complex-key and merge-key bombs, long and escaped keys, deep nesting, tags (issue 22)."""
    from xml.etree import ElementTree as ET

    text = structure(kind, size)
    if inside:  # the same beside a valid spec's sections
        text = FAN.read_text(encoding="utf-8") + "\n" + text
    spec = folder / "structure.yaml"
    spec.write_text(text, encoding="utf-8")
    junit = folder / "structure.xml"
    out = run_cli(["check", str(spec), *(["--junit", str(junit), "--force"] if with_junit else [])],
                  seconds=CASE_SECONDS)
    record("structures", out, (kind, size, inside))
    clean(out)
    from ambdesign.errors import MAX_PROBLEMS

    # one line per problem, counted past the cap (``--junit`` adds its "wrote" line)
    assert sum(line.startswith("error:") for line in out.err.splitlines()) <= MAX_PROBLEMS + 1
    assert len(out.err) < (MAX_PROBLEMS + 1) * 600  # never the expansion
    if with_junit:
        ET.parse(junit)


@settings(max_examples=LIST_CASES, deadline=None, suppress_health_check=SLOW)
@given(which=st.integers(0, len(LISTS) - 1), length=st.sampled_from([0, 1, 19, 20, 21, 50, 51, 1000]),
       count=st.integers(0, 1), count_value=st.integers(0, 5))
def test_hostile_lists_end_cleanly(
    folder: Path, which: int, length: int, count: int, count_value: int
) -> None:
    """Every list and point count past its maximum is a located exit 2; at it, the budget holds."""
    case = list_case(which, length, count, count_value)
    spec = folder / "lists.yaml"
    spec.write_text(case.text(), encoding="utf-8")
    out = run_cli(["--max-memory", "300", "check", str(spec), "-q"], seconds=LIST_SECONDS)
    record("lists", out, (which, length, count, count_value))
    clean(out)


@settings(max_examples=STUDY_CASES, deadline=None, suppress_health_check=SLOW)
@given(draw=st.tuples(st.integers(0, 7), st.integers(0, 5), st.integers(0, 6), st.integers(0, 7),
                     st.integers(0, 4)), min_yield=st.booleans())
def test_hostile_studies_end_cleanly(
    folder: Path, draw: tuple[int, int, int, int, int], min_yield: bool
) -> None:
    """Study files with hostile sizes, overrides, spreads and gate lists (the budget at 50 MB keeps
    an accepted chunk small, so a case takes seconds)."""
    import shutil

    if not (folder / "fan.yaml").exists():
        shutil.copy(FAN, folder / "fan.yaml")
    study = folder / "study.yaml"
    study.write_text(study_case(*draw), encoding="utf-8")
    args = ["--max-memory", "50", "study", str(study), *(["--min-yield", "0.9"] if min_yield else [])]
    out = run_cli(args, seconds=CASE_SECONDS)
    record("studies", out, draw)
    clean(out)


#: round 3 (issue 25): measured-data cases; a readable file costs a fit (~0.7 s), a refused one ~0.05 s
MEASURED_CASES = 200 if LONG else 8


@settings(max_examples=MEASURED_CASES, deadline=None, suppress_health_check=SLOW)
@given(form=st.integers(0, len(MEASURED_FORMS) - 1), mutation=st.integers(0, MEASURED_MUTATIONS - 1),
       where=st.integers(0, 10**6), value=st.integers(0, len(MEASURED_BYTES) - 1))
def test_hostile_measured_files_end_cleanly(folder: Path, form: int, mutation: int, where: int,
                                            value: int) -> None:
    """FRF files (CSV with units in its header, UFF 58, MATLAB) and force curves (CSV, MATLAB), each
    mutated once: read or refused in one located line (exit 2), never a traceback or a raw escape."""
    name, data, command = measured_case(form, mutation, where, value)
    (folder / name).write_bytes(data)
    out = run_cli(["-q", *measured_args(name, command, folder)], seconds=CASE_SECONDS)
    record("measured", out, (form, mutation, where, value))
    clean(out)
    if out.code == 2:
        assert name in out.err.splitlines()[0], out.err[:500]  # the file is named in its one line
