"""The batch group of a study chunk: batched analyses run once for every member, each value as alone."""

from __future__ import annotations

import sys
import types
from typing import Any

import pytest

from ambdesign import analyses
from ambdesign.analyses import Results, batch_group
from ambdesign.errors import DesignError


@pytest.fixture
def probe(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """A registered analysis ``probe`` (value: the design's mass x 2) with a counting batch entry point.

    It depends on ``dep`` (batched, mass + 1); a design with mass 13 makes the batch call raise
    (a variant the batch cannot take) and its scalar call raise too.
    """
    calls: dict[str, Any] = {"probe": [], "dep": []}
    mod = types.ModuleType("ambdesign_probe_analyses")

    def dep_batch(designs: Any, results: Any) -> list[float]:
        calls["dep"].append(len(designs))
        return [d["mass"] + 1.0 for d in designs]

    def probe_batch(designs: Any, results: Any) -> list[float]:
        calls["probe"].append(len(designs))
        if any(d["mass"] == 13 for d in designs):
            raise DesignError("probe: expected a mass other than 13, instead received 13")
        return [2.0 * r["dep"] for r in results]

    mod.dep_batch = dep_batch  # type: ignore[attr-defined]
    mod.probe_batch = probe_batch  # type: ignore[attr-defined]
    mod.dep = lambda d, r: dep_batch([d], [r])[0]  # type: ignore[attr-defined]
    mod.probe = lambda d, r: probe_batch([d], [r])[0]  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    for name in ("dep", "probe"):
        monkeypatch.setitem(analyses.ANALYSES, name, f"{mod.__name__}:{name}")
        monkeypatch.setitem(analyses.BATCHED, name, f"{mod.__name__}:{name}_batch")
    return calls


def test_one_members_request_computes_the_analysis_for_the_whole_group(probe: dict[str, Any]) -> None:
    designs: list[Any] = [{"mass": m} for m in (1.0, 2.0, 3.0, 4.0)]
    group = batch_group(designs)
    assert group[2]["probe"] == 2.0 * (3.0 + 1.0)
    assert probe == {"probe": [4], "dep": [4]}  # one call each, for all four members
    assert [r["probe"] for r in group] == [Results(d)["probe"] for d in designs]  # type: ignore[arg-type]
    assert probe["probe"] == [4, 1, 1, 1, 1]  # the four alone, afterwards; the group asked no more


def test_a_member_the_batch_cannot_take_gets_its_own_error_and_the_rest_their_values(
    probe: dict[str, Any],
) -> None:
    designs: list[Any] = [{"mass": m} for m in (1.0, 13, 3.0)]
    group = batch_group(designs)
    assert group[0]["probe"] == 4.0  # the batch of three raised; member 0 is then computed alone
    with pytest.raises(DesignError, match="other than 13"):
        group[1]["probe"]
    assert group[2]["probe"] == 8.0
    assert probe["probe"] == [3, 1, 1, 1]
    assert probe["dep"] == [3]  # the dependency stays batched: its batch call did not fail


def test_a_lone_results_is_not_linked(probe: dict[str, Any]) -> None:
    one, two = Results({"mass": 1.0}), Results({"mass": 2.0})  # type: ignore[arg-type]
    assert one["probe"] == 4.0
    assert "probe" not in two.computed()
    assert probe["probe"] == [1]
