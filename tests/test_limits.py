"""The memory budget holds (issue 22): the worst accepted spec and study chunk run under ``resource`` limits.

``ambdesign.limits`` plans the memory of one evaluation as variants x (speeds x (a + b harmonics)
+ frequencies x c) and refuses what exceeds the budget. These tests run the largest spec the list
limits accept, and the largest study chunk a budget accepts, in a child process whose address
space is capped at the interpreter's own (measured on the bundled fan) plus the budget: they must
finish (no MemoryError), and the resident memory they add over the bundled fan must stay within
what the estimate planned (so the estimate is an upper bound, not a guess).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from ambdesign import limits

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"

#: the child: cap the address space, run the CLI, report its peak virtual and resident memory
CHILD = """
import resource, runpy, sys
cap = int(sys.argv[1])
if cap:
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
sys.argv = ["ambdesign", *sys.argv[2:]]
try:
    runpy.run_module("ambdesign", run_name="__main__")
finally:
    peak = next(l for l in open("/proc/self/status") if l.startswith("VmPeak")).split()[1]
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    sys.stderr.write(f"\\nMEMORY vmpeak_kb={peak} maxrss_kb={rss}\\n")
"""


def run(
    args: list[str], *, cap_bytes: int = 0, cwd: Path, seconds: float = 600
) -> tuple[int, str, int, int]:
    """Exit code, stderr, peak virtual memory [KB] and peak resident memory [KB] of ``ambdesign ARGS``."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "AMBDESIGN_NO_CACHE": "1"}
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = "1"  # one BLAS thread: per-thread buffers would make the cap machine-dependent
    proc = subprocess.run([sys.executable, "-c", CHILD, str(cap_bytes), *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=seconds, check=False)
    m = re.search(r"MEMORY vmpeak_kb=(\d+) maxrss_kb=(\d+)", proc.stderr)
    assert m, proc.stderr[-2000:]
    return proc.returncode, proc.stderr, int(m.group(1)), int(m.group(2))


def spec_text(speed_points: int, harmonics: int, frequency_points: int) -> str:
    text = FAN.read_text(encoding="utf-8")
    text = text.replace("speed_points: 400", f"speed_points: {speed_points}")
    orders = ", ".join(str(1 + i / 2) for i in range(harmonics))
    text = text.replace("harmonics: [1]", f"harmonics: [{orders}]")
    return text.replace("frequency_points: 2000", f"frequency_points: {frequency_points}")


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import shutil

    d = tmp_path_factory.mktemp("limits")
    for csv in FAN.parent.glob("*.csv"):
        shutil.copy(csv, d / csv.name)
    (d / "fan.yaml").write_text(FAN.read_text(encoding="utf-8"), encoding="utf-8")
    return d


@pytest.fixture(scope="module")
def baseline(folder: Path) -> tuple[int, int]:
    """Peak virtual and resident memory [KB] of checking the bundled fan (400 speeds, 2,000 frequencies)."""
    code, err, vm, rss = run(["check", "fan.yaml", "-q"], cwd=folder)
    assert code in (0, 1), err
    return vm, rss


@pytest.mark.slow
def test_the_worst_accepted_spec_stays_within_the_budget(folder: Path, baseline: tuple[int, int]) -> None:
    sp, h, fp = limits.MAX_SPEED_POINTS, limits.MAX_HARMONICS, limits.MAX_FREQUENCY_POINTS
    planned = limits.analysis_mb(speed_points=sp, harmonics=h, frequency_points=fp)
    assert planned <= limits.MEMORY_BUDGET_MB  # every spec the list limits accept fits the default budget
    (folder / "worst.yaml").write_text(spec_text(sp, h, fp), encoding="utf-8")
    vm0, rss0 = baseline
    cap = (vm0 * 1024) + int(limits.MEMORY_BUDGET_MB * 1e6)
    code, err, _vm, rss = run(["check", "worst.yaml", "-q"], cap_bytes=cap, cwd=folder)
    assert code in (0, 1), err[-2000:]
    assert "Traceback" not in err
    assert "ran out of" not in err
    extra_mb = (rss - rss0) * 1024 / 1e6
    assert extra_mb <= planned, (extra_mb, planned)


@pytest.mark.slow
def test_the_worst_accepted_study_chunk_stays_within_the_budget(
    folder: Path, baseline: tuple[int, int]
) -> None:
    """A chunk as large as a 300 MB budget accepts, every variant with its own controller."""
    budget = 300.0
    per_variant = limits.analysis_mb(speed_points=400, harmonics=1, frequency_points=2000)
    chunk = int(budget // per_variant)
    study = folder / "chunk.yaml"
    study.write_text(
        f"spec: fan.yaml\nsamples: {chunk}\nchunk_size: {chunk}\ngates: all\nparameters:\n"
        "  - {path: active_bearing.nominal_gap, distribution: normal, std: 10 um}\n"
        "  - {path: rotor.mass, distribution: normal, std: 1 %}\n",
        encoding="utf-8",
    )
    vm0, rss0 = baseline
    cap = (vm0 * 1024) + int(budget * 1e6)
    code, err, _vm, rss = run(["--max-memory", f"{budget:g}", "study", "chunk.yaml", "-q"], cap_bytes=cap,
                              cwd=folder)
    assert code == 0, err[-2000:]
    assert "ran out of" not in err
    extra_mb = (rss - rss0) * 1024 / 1e6
    assert extra_mb <= chunk * per_variant, (extra_mb, chunk * per_variant)
    # one more variant per chunk is refused before any work, naming the budget and the flag
    study.write_text(study.read_text().replace(f"chunk_size: {chunk}", f"chunk_size: {chunk + 1}")
                     .replace(f"samples: {chunk}", f"samples: {chunk + 1}"), encoding="utf-8")
    code, err, _vm, _rss = run(["--max-memory", f"{budget:g}", "study", "chunk.yaml"], cwd=folder)
    assert code == 2
    assert f"memory budget of {budget:,.0f} MB" in err
    assert "--max-memory" in err
