"""The problem file's constraints beyond the gates: extra margins and the tolerance yield, read.

- An extra margin is a quantity in the gate's unit (``{phase-margin: 5 deg}``)
  or a percentage of the gate's limit (``{robust-stability: 10 %}``), each
  validated against the gate's unit.
- ``constraints.yield`` names a tolerance study (docs/studies.md) whose
  distributions perturb each candidate (not the original spec): its yield is
  the fraction of the study's samples on which every gate the study counts
  passes. The study is loaded against the problem's spec (with the problem's
  overrides; the study's own ``spec:`` is replaced by the candidate) and its
  samples are evaluated as chunks of study variants whose parameters are the
  problem's variables (at the candidate's values) followed by the study's
  toleranced fields (:mod:`ambdesign.design.yields`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictInt

from ambdesign import limits
from ambdesign.spec.yamlload import Loc

YieldWhen = Literal["front", "search"]


class YieldSpec(BaseModel):
    """``constraints.yield``: a tolerance study's yield that each chosen candidate must reach."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    study: str = Field(
        max_length=1000,
        description="A tolerance (Monte Carlo) study file, relative to this file and inside its folder; "
        "its distributions perturb each candidate.",
    )
    min: float = Field(gt=0.0, le=1.0, description="The least yield, a fraction in (0, 1].")
    when: YieldWhen = Field(
        "front",
        description="front: the yield of the final front (or the best candidates) only; search: a "
        "constraint on every candidate during the search (costly: samples per candidate).",
    )
    samples: StrictInt | None = Field(
        None,
        ge=1,
        le=limits.MAX_SAMPLES,
        description="Samples per candidate (default the study's; required with when: search, where "
        "every feasible candidate is sampled).",
    )
    candidates: StrictInt = Field(
        20,
        ge=1,
        le=1000,
        description="One objective, when: front: at most this many feasible candidates, best first, "
        "have their yield evaluated until one reaches min.",
    )


@dataclass(frozen=True)
class YieldConstraint:
    """A resolved ``constraints.yield``.

    Attributes
    ----------
    file : str
        The study file as written in the problem.
    study : Study
        The tolerance study loaded against the problem's spec, its sample count the per-candidate one.
    evaluated : Study
        The same study whose parameters are the problem's variables first, then the study's
        toleranced fields: a candidate's samples are chunks of its variants.
    entries : tuple
        The study's parameters as written (a percentage or a default mean moves with the candidate).
    moving : tuple of (int, int)
        ``(tolerance index, variable index)`` of each toleranced field that is a problem variable:
        its distribution is read again against each candidate's value.
    minimum : float
        The least yield.
    when : {"front", "search"}
    candidates : int
    """

    file: str
    study: Any
    evaluated: Any
    entries: tuple[Any, ...]
    moving: tuple[tuple[int, int], ...]
    minimum: float
    when: YieldWhen
    candidates: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        s = self.study
        return {
            "study": self.file,
            "min": self.minimum,
            "when": self.when,
            "samples": s.samples,
            "sampler": s.sampler,
            "seed": s.seed,
            "gates": list(s.gates),
            "severity": "error" if "error" in s.severity else "warning",
        }


def extra_margin(value: Any, unit: str) -> tuple[float, float]:
    """An extra margin as written: ``(absolute [gate unit, SI], fraction of |limit|)``, one of them 0.

    ``'10 %'`` is a percentage of the gate's limit (also for a dimensionless gate); anything else
    is a quantity in the gate's unit (``'5 deg'`` for a margin in rad; a number is in the unit).

    Raises
    ------
    ValueError
        Not a percentage, not of the gate's dimension, or negative; the message names the unit.
    """
    from ambdesign.units import KINDS, UnitError, registry, to_si

    shown = "a plain number" if unit == "1" else f"a quantity in {unit}"
    want = f"{shown} (the gate's unit) or a percentage of its limit such as '10 %'"
    if isinstance(value, str) and value.strip().endswith("%"):
        try:
            fraction = float(value.strip()[:-1]) / 100.0
        except ValueError:
            fraction = math.nan
        if not (math.isfinite(fraction) and fraction >= 0):
            raise ValueError(f"expected a percentage >= 0 such as '10 %', instead received {value!r}")
        return 0.0, fraction
    kind = next((k.name for k in KINDS.values() if k.si == unit), None)
    try:
        if kind is not None:
            absolute = to_si(value, kind)
        elif isinstance(value, int | float) and not isinstance(value, bool):
            absolute = float(value)
        else:  # a unit without a spec kind (static-stability's 1/s^2): pint converts
            absolute = float(registry()(str(value)).to(unit).magnitude)
    except (UnitError, ValueError, TypeError, AttributeError, ArithmeticError):
        raise ValueError(f"expected {want}, instead received {value!r}") from None
    except Exception as exc:  # pint's parse and dimensionality errors have no common base here
        raise ValueError(f"expected {want}, instead received {value!r} ({type(exc).__name__})") from None
    if not (math.isfinite(absolute) and absolute >= 0):
        raise ValueError(f"expected an extra margin >= 0 ({want}), instead received {value!r}")
    return absolute, 0.0


def resolve_yield(
    spec: YieldSpec,
    *,
    problem_file: Path,
    study: Any,
    population: int,
    generations: int,
    allow_data_outside: bool,
    problem: Any,
) -> YieldConstraint | None:
    """The yield constraint, its study loaded against the problem's spec (``study``: the problem's).

    Problems of the problem file (the study's path, its mode, overrides that would undo a
    variable, the search's size) go through ``problem`` located at ``constraints.yield``; those
    of the study file itself are raised located in it (:class:`~ambdesign.errors.SpecError`).
    Returns None when a problem was reported.
    """
    import dataclasses

    from ambdesign.io import excerpt, inside
    from ambdesign.spec.yamlload import load_yaml_file
    from ambdesign.study.schema import StudySpec, load_study, resolve_path

    at: Loc = ("constraints", "yield")
    named = Path(spec.study)
    path = named if named.is_absolute() else problem_file.parent / named
    if not allow_data_outside and not inside(path, problem_file.resolve().parent):
        problem(
            (*at, "study"),
            "expected a study file inside the problem file's folder, instead received "
            f"{excerpt(spec.study)}, which resolves outside it (pass --allow-data-outside)",
        )
        return None
    if not path.is_file():
        problem(
            (*at, "study"), f"expected a study file, instead received {excerpt(spec.study)} (no such file)"
        )
        return None
    if spec.when == "search" and spec.samples is None:
        problem(
            (*at, "samples"),
            "expected samples: with when: search (every feasible candidate of every generation is sampled), "
            "instead received none",
        )
        return None
    tolerance = load_study(
        path,
        spec=study.spec_path,
        display=str(spec.study),
        allow_data_outside=allow_data_outside,
        spec_data=study.spec_data,
    )
    if tolerance.mode != "montecarlo":
        problem(
            (*at, "study"), "expected a Monte Carlo study (samples and parameters), instead received a grid"
        )
        return None
    samples = spec.samples if spec.samples is not None else tolerance.samples
    if spec.when == "search" and population * generations * samples > limits.MAX_SAMPLES_CEILING:
        problem(
            (*at, "samples"),
            f"expected population x generations x samples at most {limits.MAX_SAMPLES_CEILING:,}, "
            f"instead received {population} x {generations} x {samples:,}",
        )
        return None
    locs = [p.loc for p in study.parameters]
    for key, _ in tolerance.overrides:
        try:
            loc = resolve_path(key, study.spec_data.data)
        except ValueError:
            continue  # a key the override adds: no variable sits there
        if loc in locs:
            problem(
                (*at, "study"),
                f"expected a study whose overrides leave the problem's variables alone, instead received "
                f"an override of {key!r} in {excerpt(spec.study)}",
            )
            return None
    raw = load_yaml_file(path, display=str(spec.study), allow_outside=allow_data_outside, what="study file")
    entries = tuple(StudySpec.model_validate(raw.data).parameters)
    moving = tuple((j, locs.index(p.loc)) for j, p in enumerate(tolerance.parameters) if p.loc in locs)
    tolerance = dataclasses.replace(tolerance, samples=samples)
    evaluated = dataclasses.replace(tolerance, parameters=(*study.parameters, *tolerance.parameters))
    return YieldConstraint(
        spec.study, tolerance, evaluated, entries, moving, spec.min, spec.when, spec.candidates
    )
