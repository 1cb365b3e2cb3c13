"""The mutation check's matching step on the working tree: every planted bug still has its snippet.

``benchmarks/mutation_check.py`` replaces one exact snippet per mutant. When the code
moves on and a snippet no longer occurs exactly once, the mutant tests nothing; the
script refuses to run then (exit 2). This test runs that matching step
(:func:`snippet_problems`) on the tree under test, so a change that makes a mutant
stale fails here, in the suite, and not months later in a mutation run.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("mutation_check", ROOT / "benchmarks" / "mutation_check.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["mutation_check"] = module  # dataclasses resolve their module by name
    try:
        spec.loader.exec_module(module)
    finally:
        del sys.modules["mutation_check"]
    return module


def test_every_snippet_occurs_exactly_once(script: ModuleType) -> None:
    assert script.snippet_problems(script.MUTANTS, ROOT) == []


def test_a_stale_or_ambiguous_snippet_is_an_error_and_nothing_runs(
    script: ModuleType, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    real = script.MUTANTS[0]
    gone = script.Mutant("gone", real.path, real.old + " and no more", real.new, real.tests, "stale")
    twice = script.Mutant("twice", "src/ambdesign/units.py", "import", "imp0rt", real.tests, "ambiguous")
    nofile = script.Mutant("nofile", real.path, real.old, real.new, ("tests/test_not_there.py",), "no test")
    problems = script.snippet_problems([gone, twice, nofile], ROOT)
    assert problems[0] == f"gone: snippet found 0 times in {real.path} (expected exactly once)"
    assert problems[1].startswith("twice: snippet found ")
    assert "times in src/ambdesign/units.py" in problems[1]
    assert problems[2] == "nofile: test file tests/test_not_there.py missing"

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("a mutation run started despite a stale snippet")

    monkeypatch.setattr(script, "MUTANTS", (real, gone))
    monkeypatch.setattr(script, "_copy_tree", never)
    monkeypatch.setattr(script, "_run_tests", never)
    assert script.main(["gone"]) == 2
    assert script.main([]) == 2  # every mutant by default: the stale one stops them all
    err = capsys.readouterr().err
    assert "error: gone: snippet found 0 times" in err
    assert "nothing was run" in err


def test_mutant_ids_are_unique_and_every_module_of_the_last_wave_is_mutated(script: ModuleType) -> None:
    ids = [m.id for m in script.MUTANTS]
    assert len(ids) == len(set(ids))
    paths = {m.path.removeprefix("src/ambdesign/") for m in script.MUTANTS}
    wave = ("control/sampled_loop.py", "control/margins.py", "control/evidence.py", "control/dsp.py",
            "control/digital.py", "control/given.py", "rotor/stability.py", "rotor/modes.py",
            "rotor/ramp.py", "rotor/runup_search.py", "study/sampling.py", "study/aggregate.py")
    assert [w for w in wave if w not in paths] == []
    assert any(p.startswith("gates/") for p in paths)
