"""A gate sentence that needs more than the verdict (the run-up's acceleration search) is written when read.

``check`` writes every explanation during ``evaluate`` (as before); a design
study asks for values and verdicts only (``explain=False``), so the run-up's
minimum-acceleration search, which no gate's value reads, is not run for its
variants. Values, limits, margins and verdicts are the same either way; the
sentence, once read, is the same too.
"""

from __future__ import annotations

from ambdesign.analyses import Results, batch_group
from ambdesign.gates import evaluate
from ambdesign.model import Design


def _searched(results: Results) -> bool:
    return results["runup"].minimum._search._found is not None


def test_values_do_not_need_the_search_and_the_sentence_is_the_same(fan_fixed: Design) -> None:
    told = Results(fan_fixed)
    eager = evaluate(fan_fixed, told)
    assert _searched(told)  # check: the sentence was written, so the search ran
    quiet = Results(fan_fixed)
    lazy = evaluate(fan_fixed, quiet, explain=False)
    assert not _searched(quiet)
    for a, b in zip(eager, lazy, strict=True):
        assert (a.id, a.value, a.limit, a.margin, a.passed, a.status) == (b.id, b.value, b.limit, b.margin,
                                                                          b.passed, b.status)
    run_a = next(g for g in eager if g.id == "runup-amplitude")
    run_b = next(g for g in lazy if g.id == "runup-amplitude")
    assert "needs >=" in run_a.explanation
    assert not _searched(quiet)  # reading another gate's sentence does not search
    assert run_b.explanation == run_a.explanation
    assert _searched(quiet)
    assert quiet["runup"].minimum == told["runup"].minimum


def test_reading_one_variants_minimum_searches_its_whole_batch_once(fan_fixed: Design) -> None:
    import dataclasses

    designs = [
        dataclasses.replace(fan_fixed, rotor=dataclasses.replace(fan_fixed.rotor, mass=m))
        for m in (0.19, 0.20, 0.21)
    ]
    group = batch_group(designs)
    runs = [r["runup"] for r in group]
    shared = runs[0].minimum._search
    assert all(r.minimum._search is shared for r in runs)
    assert shared._found is None
    first = runs[1].minimum.acceleration
    assert shared._found is not None
    assert len(shared._found) == 3
    assert first == Results(designs[1])["runup"].minimum.acceleration
