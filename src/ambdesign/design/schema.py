"""The design problem file: YAML -> validated pydantic model -> frozen :class:`Problem`.

Validated like the spec and the study file: every problem at once, one
located line each (``fan.design.yaml:7:11 variables[1].low: expected ...,
instead received ...``). Variable paths are resolved against the spec's data
(``study.schema.resolve_path``) and their bounds read in the unit kind of the
field they address. The evaluation is a study (:class:`~ambdesign.study.schema.Study`)
whose parameters are the variables and the tied fields: a population is a
chunk of its variants (docs/design.md).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictInt, model_validator

from ambdesign.design.constraints import YieldSpec, extra_margin
from ambdesign.errors import SpecError
from ambdesign.spec.yamlload import Loc, Located

if TYPE_CHECKING:
    from ambdesign.design.constraints import YieldConstraint

Value = int | float | str
Algorithm = Literal["nsga2", "ga", "de"]

#: a gate objective reads one of these of the gate
GATE_READINGS = ("margin", "value")
#: the default density of sintered NdFeB [kg/m^3] for the magnet masses (manufacturers'
#: datasheets give 7.4-7.6 g/cm^3, e.g. Arnold Magnetic Technologies, "Sintered NdFeB")
NDFEB_DENSITY = 7500.0


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class VariableSpec(_Section):
    """A spec field the optimiser sets: a range, a list of choices, or a tie to another field."""

    path: str = Field(description="Dotted spec path, e.g. 'passive_bearings[II].stated.radial_stiffness'.")
    low: Value | None = Field(
        None, description="Lower end (in the field's units, or '-10 %' of the nominal)."
    )
    high: Value | None = Field(None, description="Upper end.")
    scale: Literal["linear", "log"] = Field("linear", description="linear | log (searched in log10).")
    choices: list[Value] | None = Field(
        None, min_length=2, max_length=1000, description="The values it may take (numbers or quantities)."
    )
    tie: str | None = Field(
        None,
        max_length=300,
        description="Set from another field: 'PATH', 'PATH + 0.5 mm', 'PATH - 1 mm' or '2 * PATH'.",
    )

    @model_validator(mode="after")
    def _one(self) -> VariableSpec:
        ranged = self.low is not None or self.high is not None
        given = [n for n, on in (("low/high", ranged), ("choices", self.choices), ("tie", self.tie)) if on]
        if len(given) != 1:
            raise ValueError(
                "expected exactly one of low/high, choices or tie, instead received "
                + (" and ".join(given) if given else "none")
            )
        if ranged and (self.low is None or self.high is None):
            raise ValueError("expected both low and high, instead received one")
        if self.scale == "log" and not ranged:
            raise ValueError("expected scale: log only with low/high, instead received it with " + given[0])
        return self


class ObjectiveSpec(_Section):
    """One objective: minimise or maximise a variable, a derived quantity or a gate's margin/value."""

    minimize: str | None = Field(None, description="A variable's path, a derived quantity, or margin/value.")
    maximize: str | None = Field(None, description="As minimize.")
    gate: str | None = Field(None, description="With margin or value: the gate read.")

    @model_validator(mode="after")
    def _one(self) -> ObjectiveSpec:
        if (self.minimize is None) == (self.maximize is None):
            raise ValueError(
                "expected exactly one of minimize or maximize, instead received "
                + ("both" if self.minimize is not None else "neither")
            )
        what = self.minimize if self.minimize is not None else self.maximize
        if (what in GATE_READINGS) != (self.gate is not None):
            raise ValueError(
                f"expected gate: with {' or '.join(GATE_READINGS)} (and only then), instead received "
                + (f"{what!r} without a gate" if self.gate is None else f"gate: with {what!r}")
            )
        return self

    @property
    def target(self) -> str:
        """What is optimised (``minimize`` or ``maximize``)."""
        return self.minimize if self.minimize is not None else str(self.maximize)


class TargetSpec(_Section):
    """A computed quantity to match within a tolerance (e.g. Table 1)."""

    quantity: str = Field(
        description="A derived quantity (docs/design.md), e.g. 'passive_bearings[I].radial_stiffness'."
    )
    value: Value = Field(description="The value to match, in the quantity's units.")
    tolerance: Value = Field(description="'3 %' of the value, or an absolute quantity.")


class ConstraintsSpec(_Section):
    """What a feasible candidate must meet."""

    gates: Literal["error", "all"] | list[str] = Field(
        "error",
        description="'error': every error-severity gate passes (time-domain gates excluded); 'all'; "
        "or a list of gate ids.",
    )
    margins: dict[str, Value] = Field(
        default_factory=dict,
        description="Extra margin beyond a gate's limit, in the gate's units ({phase-margin: 5 deg}) or "
        "a percentage of its limit ({robust-stability: 10 %}).",
    )
    targets: list[TargetSpec] = Field(default_factory=list, max_length=100)
    yield_: YieldSpec | None = Field(
        None,
        alias="yield",
        description="A tolerance study's yield each chosen candidate must reach (costly; docs/design.md).",
    )


class AlgorithmSpec(_Section):
    """The optimiser (pymoo) and its budget."""

    name: Algorithm | None = Field(
        None, description="nsga2 | ga | de (default: ga for one objective, nsga2 for several)."
    )
    population: StrictInt = Field(32, ge=4, le=10_000, description="Candidates per generation.")
    generations: StrictInt = Field(20, ge=1, le=10_000, description="Generations (the first is random).")


class ProblemSpec(_Section):
    """The design problem file."""

    spec: str | None = Field(None, description="The design spec, relative to this file (or --spec).")
    overrides: dict[str, Any] = Field(
        default_factory=dict,
        description="Fixed edits of the spec for every candidate: dotted path -> value as in the spec.",
    )
    variables: list[VariableSpec] = Field(min_length=1, max_length=50)
    objectives: list[ObjectiveSpec] = Field(min_length=1, max_length=3)
    constraints: ConstraintsSpec = Field(default_factory=ConstraintsSpec)
    algorithm: AlgorithmSpec = Field(default_factory=AlgorithmSpec)
    seed: StrictInt = Field(0, ge=0, le=2**32 - 1, description="Seed of the optimiser.")
    chunk_size: StrictInt = Field(64, ge=1, le=100_000, description="Candidates per evaluated chunk.")
    magnet_density: Value = Field("7500 kg/m^3", description="For magnet_mass (sintered NdFeB by default).")

    @model_validator(mode="after")
    def _algorithm(self) -> ProblemSpec:
        name = self.algorithm.name
        if name in ("ga", "de") and len(self.objectives) > 1:
            raise ValueError(
                f"expected nsga2 for {len(self.objectives)} objectives, instead received algorithm {name!r} "
                "(ga and de optimise one)"
            )
        return self


@dataclass(frozen=True)
class Variable:
    """A resolved variable.

    Attributes
    ----------
    path : str
        As written.
    loc : tuple
        Location in the spec data.
    kind : str
        Unit kind of the field (``"integer"`` for a whole-number field such as a ring count).
    nominal : float
        The spec's value [SI].
    low, high : float
        The range [SI] (choices: their smallest and largest).
    scale : {"linear", "log"}
    choices : tuple of float
        The allowed values [SI] (empty for a range).
    integer : bool
        Whole numbers only (an integer field's range).
    tie : tuple or None
        ``(index of the referenced field among the problem's fields, factor, offset [SI])``:
        value = factor x referenced + offset.
    """

    path: str
    loc: Loc
    kind: str
    nominal: float
    low: float
    high: float
    scale: Literal["linear", "log"] = "linear"
    choices: tuple[float, ...] = ()
    integer: bool = False
    tie: tuple[int, float, float] | None = None

    @property
    def unit(self) -> str:
        """SI unit of the value ('' for a number)."""
        from ambdesign.units import KINDS

        if self.kind in ("integer", "dimensionless"):
            return ""
        return KINDS[self.kind].si

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        out: dict[str, Any] = {"path": self.path, "unit": self.unit, "nominal": self.nominal}
        if self.tie is not None:
            out["tie"] = {"field": self.tie[0], "factor": self.tie[1], "offset": self.tie[2]}
        elif self.choices:
            out["choices"] = list(self.choices)
        else:
            out.update({"low": self.low, "high": self.high, "scale": self.scale, "integer": self.integer})
        return out


ObjectiveSource = Literal["field", "quantity", "gate-margin", "gate-value"]


@dataclass(frozen=True)
class Objective:
    """A resolved objective.

    Attributes
    ----------
    label : str
        How it is named in tables and JSON (``"margin of robust-stability"``).
    sense : {"min", "max"}
    source : {"field", "quantity", "gate-margin", "gate-value"}
    ref : str
        The field's path, the quantity's name or the gate id.
    unit : str
        SI unit ('' for a margin, a fraction).
    """

    label: str
    sense: Literal["min", "max"]
    source: ObjectiveSource
    ref: str
    unit: str


@dataclass(frozen=True)
class Target:
    """A quantity to match: ``|q - value| <= tolerance`` [SI]."""

    quantity: str
    value: float
    tolerance: float
    unit: str


@dataclass(frozen=True)
class Problem:
    """A validated design problem.

    Attributes
    ----------
    file : str
        The problem file as named in messages.
    spec_text : str
        The spec file's text (``--out`` edits it in place).
    variables : tuple of Variable
        The searched fields first (in file order), then the tied ones.
    searched : int
        How many of ``variables`` the optimiser sets (the rest are ties).
    objectives : tuple of Objective
    constraint_gates : tuple of str
        The gates every feasible candidate passes.
    extra_margins : dict
        gate id -> extra margin beyond its limit [gate unit, SI] (``{phase-margin: 5 deg}``).
    targets : tuple of Target
    quantities : tuple of str
        The derived quantities read from each candidate (objectives and targets).
    algorithm : {"nsga2", "ga", "de"}
    population, generations, seed : int
    study : Study
        The evaluation: its parameters are ``variables`` (same order), its gates the
        constraint gates and those objectives read, its chunk size the problem's.
    overrides : tuple of (str, str)
        The problem's fixed spec edits (path, value as written).
    magnet_density : float
        [kg/m^3]
    relative_margins : dict
        gate id -> extra margin as a fraction of the gate's ``|limit|`` (``{robust-stability: 10 %}``);
        :meth:`extra_margin` adds both.
    yield_constraint : YieldConstraint or None
        ``constraints.yield`` resolved (:mod:`ambdesign.design.constraints`).
    """

    file: str
    spec_text: str
    variables: tuple[Variable, ...]
    searched: int
    objectives: tuple[Objective, ...]
    constraint_gates: tuple[str, ...]
    extra_margins: dict[str, float]
    targets: tuple[Target, ...]
    quantities: tuple[str, ...]
    algorithm: Algorithm
    population: int
    generations: int
    seed: int
    study: Any
    overrides: tuple[tuple[str, str], ...] = ()
    magnet_density: float = NDFEB_DENSITY
    relative_margins: dict[str, float] = field(default_factory=dict)
    yield_constraint: YieldConstraint | None = None

    def extra_margin(self, gate: str, limit: Any) -> Any:
        """The extra margin gate ``gate`` must clear beyond ``limit`` [gate unit]: the absolute one
        plus the percentage of ``|limit|`` (a float or an array of limits)."""
        return self.extra_margins.get(gate, 0.0) + self.relative_margins.get(gate, 0.0) * abs(limit)

    @property
    def spec_label(self) -> str:
        """How the spec is named in output."""
        return str(self.study.spec_label)

    @property
    def spec_path(self) -> Path:
        """The spec file."""
        return Path(self.study.spec_path)


def json_schema() -> dict[str, Any]:
    """The JSON Schema of the design problem file."""
    schema = ProblemSpec.model_json_schema(by_alias=True)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "ambdesign design problem"
    return schema


_TIE = re.compile(
    r"^\s*(?:(?P<factor>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*\*\s*)?(?P<path>[^\s+*]+)"
    r"\s*(?:(?P<op>[+-])\s*(?P<offset>.+?))?\s*$"
)


def load_problem(
    path: str | Path,
    *,
    spec: str | Path | None = None,
    display: str | None = None,
    allow_data_outside: bool = False,
) -> Problem:
    """Load and validate a design problem file, resolving its fields against the spec.

    Parameters
    ----------
    path : str or Path
        The problem YAML.
    spec : str or Path, optional
        The design spec (overrides the file's ``spec``, relative to the problem file and
        inside its folder unless ``allow_data_outside``).
    display : str, optional
        Name of the problem file in messages.
    allow_data_outside : bool
        ``--allow-data-outside``.

    Raises
    ------
    SpecError
        Every problem found, each located in the problem (or the spec) file.
    """
    from ambdesign.spec import _build
    from ambdesign.study.schema import load_with_spec
    from ambdesign.units import UnitError, flush_cache, to_si

    loaded = load_with_spec(
        path, ProblemSpec, what="problem", spec=spec, display=display, allow_data_outside=allow_data_outside
    )
    model, located, problem, problems = loaded.model, loaded.located, loaded.problem, loaded.problems
    spec_path, label, spec_data = loaded.spec_path, loaded.label, loaded.spec_data
    design = _build(spec_data, base=spec_path.resolve().parent, allow_data_outside=allow_data_outside)
    try:
        density = _density(model.magnet_density)
    except ValueError as exc:
        problem(("magnet_density",), str(exc))
        density = NDFEB_DENSITY

    variables, searched = _variables(model, spec_data, problem)
    bearings = [b.name for b in design.passive_bearings]

    from ambdesign.gates import definitions
    from ambdesign.study.schema import TIME_DOMAIN_GATE_MODULES

    defs = definitions()

    def gate_id(loc: Loc, g: str) -> bool:
        if g in defs:
            return True
        import difflib

        guess = difflib.get_close_matches(g, list(defs), n=1)
        hint = f"; did you mean {guess[0]!r}?" if guess else ""
        problem(loc, f"expected a gate id, instead received {g!r}{hint}")
        return False

    def severity(g: str) -> str:
        cfg = design.gates.get(g)
        return (cfg.severity if cfg is not None else None) or defs[g].severity

    enabled = [g for g in defs if not (g in design.gates and not design.gates[g].enabled)]
    c = model.constraints
    if c.gates == "error":
        gates = [
            g
            for g in enabled
            if severity(g) == "error" and defs[g].fn.__module__ not in TIME_DOMAIN_GATE_MODULES
        ]
    elif c.gates == "all":
        gates = [g for g in enabled if defs[g].fn.__module__ not in TIME_DOMAIN_GATE_MODULES]
    else:
        listed = [g for i, g in enumerate(c.gates) if gate_id(("constraints", "gates", i), g)]
        for i, g in enumerate(c.gates):
            if g in listed and g not in enabled:
                problem(
                    ("constraints", "gates", i),
                    f"expected an enabled gate, instead received {g!r} (disabled in the spec)",
                )
        gates = [g for g in defs if g in listed and g in enabled]

    extra: dict[str, float] = {}
    relative: dict[str, float] = {}
    for g, v in c.margins.items():
        if not gate_id(("constraints", "margins", g), g):
            continue
        if g not in gates:
            problem(("constraints", "margins", g), f"expected a constrained gate, instead received {g!r}")
            continue
        try:
            absolute, fraction = extra_margin(v, defs[g].unit)
        except ValueError as exc:
            problem(("constraints", "margins", g), str(exc))
            continue
        if absolute:
            extra[g] = absolute
        if fraction:
            relative[g] = fraction

    targets: list[Target] = []
    quantities: list[str] = []
    for i, t in enumerate(c.targets):
        try:
            unit, qkind = _describe(t.quantity, bearings)
        except ValueError as exc:
            problem(("constraints", "targets", i, "quantity"), str(exc))
            continue
        try:
            value = to_si(t.value, qkind) if qkind is not None else float(t.value)
        except (UnitError, ValueError) as exc:
            problem(("constraints", "targets", i, "value"), str(exc))
            continue
        try:
            tol = t.tolerance
            if isinstance(tol, str) and tol.strip().endswith("%"):
                tolerance = abs(value) * float(tol.strip()[:-1]) / 100.0
            else:
                tolerance = to_si(tol, qkind) if qkind is not None else float(tol)
        except (UnitError, ValueError) as exc:
            problem(("constraints", "targets", i, "tolerance"), str(exc))
            continue
        if not tolerance > 0:
            problem(
                ("constraints", "targets", i, "tolerance"),
                f"expected a tolerance > 0, instead received {t.tolerance!r}",
            )
            continue
        targets.append(Target(t.quantity, value, tolerance, unit))
        if t.quantity not in quantities:
            quantities.append(t.quantity)

    objectives: list[Objective] = []
    read_gates: list[str] = []
    paths = [v.path for v in variables]
    locs = [v.loc for v in variables]
    for i, o in enumerate(model.objectives):
        sense: Literal["min", "max"] = "min" if o.minimize is not None else "max"
        what = o.target
        key = "minimize" if o.minimize is not None else "maximize"
        if o.gate is not None:
            if not gate_id(("objectives", i, "gate"), o.gate):
                continue
            if o.gate not in enabled:
                problem(("objectives", i, "gate"), f"expected an enabled gate, instead received {o.gate!r}")
                continue
            read_gates.append(o.gate)
            src: ObjectiveSource = "gate-margin" if what == "margin" else "gate-value"
            objectives.append(
                Objective(
                    f"{what} of {o.gate}", sense, src, o.gate, "" if what == "margin" else defs[o.gate].unit
                )
            )
            continue
        loc = _loc_of(what, spec_data.data)
        if what in paths or (loc is not None and loc in locs):
            j = paths.index(what) if what in paths else locs.index(loc)  # type: ignore[arg-type]
            objectives.append(
                Objective(variables[j].path, sense, "field", variables[j].path, variables[j].unit)
            )
            continue
        try:
            unit, _ = _describe(what, bearings)
        except ValueError as exc:
            problem(
                ("objectives", i, key),
                f"expected a variable's path, margin/value with gate:, or a derived quantity: {exc}",
            )
            continue
        objectives.append(Objective(what, sense, "quantity", what, unit))
        if what not in quantities:
            quantities.append(what)
        if what in _gate_values():
            read_gates.append(_gate_values()[what])
    flush_cache()
    if problems:
        raise SpecError(sorted(problems, key=lambda x: (x.line or 0, x.column or 0)))
    name = model.algorithm.name or ("ga" if len(objectives) == 1 else "nsga2")

    from ambdesign.study.schema import Parameter, Study

    evaluated = [g for g in defs if g in gates or g in read_gates]
    study = Study(
        file=located.file,
        spec_path=spec_path,
        spec_label=label,
        spec_data=spec_data,
        mode="montecarlo",
        samples=model.algorithm.population,
        seed=model.seed,
        sampler="random",
        parameters=tuple(
            Parameter(
                v.path,
                v.loc,
                "dimensionless" if v.kind == "integer" else v.kind,
                v.nominal,
                "uniform",
                (v.low, v.high) if v.high > v.low else (v.low, v.low + 1.0),
            )
            for v in variables
        ),
        gates=tuple(evaluated),
        severity=tuple(severity(g) for g in evaluated),
        confidence=0.95,
        chunk_size=model.chunk_size,
        overrides=tuple((k, str(v)) for k, v in model.overrides.items()),
        allow_data_outside=allow_data_outside,
    )
    resolved = None
    if c.yield_ is not None:
        from ambdesign.design.constraints import resolve_yield

        resolved = resolve_yield(
            c.yield_,
            problem_file=Path(path),
            study=study,
            population=model.algorithm.population,
            generations=model.algorithm.generations,
            allow_data_outside=allow_data_outside,
            problem=problem,
        )
        if problems:
            raise SpecError(problems)
    result = Problem(
        file=located.file,
        spec_text=spec_path.read_text(encoding="utf-8"),
        variables=tuple(variables),
        searched=searched,
        objectives=tuple(objectives),
        constraint_gates=tuple(gates),
        extra_margins=extra,
        targets=tuple(targets),
        quantities=tuple(quantities),
        algorithm=name,
        population=model.algorithm.population,
        generations=model.algorithm.generations,
        seed=model.seed,
        study=study,
        overrides=tuple((k, str(v)) for k, v in model.overrides.items()),
        magnet_density=density,
        relative_margins=relative,
        yield_constraint=resolved,
    )
    from ambdesign.design.specedit import writable_problems  # --out refused now, not after the search

    for loc, msg in writable_problems(result, [v.path for v in model.variables]):
        problem(loc, msg)
    if problems:
        raise SpecError(problems)
    return result


def _density(value: Any) -> float:
    """Magnet density [kg/m^3] from a number (SI) or 'N kg/m^3' / 'N g/cm^3'."""
    from ambdesign.units import registry

    if isinstance(value, int | float) and not isinstance(value, bool):
        out = float(value)
    else:
        try:
            q = registry()(str(value))
            out = float(q.to("kg/m^3").magnitude)
        except Exception as exc:
            raise ValueError(
                f"expected a density such as '7500 kg/m^3', instead received {value!r} ({type(exc).__name__})"
            ) from None
    if not (out > 0 and out < 1e6):
        raise ValueError(f"expected a density > 0 and below 1e6 kg/m^3, instead received {value!r}")
    return out


def _gate_values() -> dict[str, str]:
    from ambdesign.design.quantities import GATE_VALUES

    return GATE_VALUES


def _describe(name: str, bearings: list[str]) -> tuple[str, str | None]:
    from ambdesign.design.quantities import describe

    return describe(name, bearings)


def _loc_of(path: str, data: Any) -> Loc | None:
    from ambdesign.study.schema import resolve_path

    try:
        return resolve_path(path, data)
    except ValueError:
        return None


def _variables(model: ProblemSpec, spec_data: Located, problem: Any) -> tuple[list[Variable], int]:
    """The searched variables (file order) and then the tied ones; how many are searched."""
    from ambdesign.study.schema import field_kind, resolve_path
    from ambdesign.units import KINDS, UnitError, to_si

    searched: list[Variable] = []
    tied: list[tuple[int, VariableSpec, Loc, str, float]] = []
    seen: dict[Loc, int] = {}
    for i, v in enumerate(model.variables):
        try:
            loc = resolve_path(v.path, spec_data.data)
        except ValueError as exc:
            problem(("variables", i, "path"), str(exc))
            continue
        if loc in seen:
            problem(("variables", i, "path"), f"expected each field once, instead received {v.path!r} again")
            continue
        seen[loc] = i
        node: Any = spec_data.data
        for part in loc:
            node = node[part]
        kind = field_kind(loc)
        if kind is None and isinstance(node, int) and not isinstance(node, bool):
            kind = "integer"
        if kind is None:
            problem(
                ("variables", i, "path"),
                f"expected a path to a numeric quantity, instead received {v.path!r}",
            )
            continue
        nominal = float(node) if kind == "integer" else to_si(node, kind)

        def read(name: str, value: Any, kind: str = kind, nominal: float = nominal) -> float:
            if isinstance(value, str) and value.strip().endswith("%"):
                try:
                    return nominal + abs(nominal) * float(value.strip()[:-1]) / 100.0
                except ValueError:
                    raise ValueError(
                        f"{name}: expected a percentage such as '-10 %', instead received {value!r}"
                    ) from None
            if kind == "integer":
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ValueError(f"{name}: expected a whole number, instead received {value!r}")
                return float(value)
            try:
                return to_si(value, kind)
            except UnitError as exc:
                raise ValueError(f"{name}: {exc}") from None

        try:
            if v.tie is not None:
                tied.append((i, v, loc, kind, nominal))
                continue
            if v.choices is not None:
                values = tuple(read("choices", c) for c in v.choices)
                if len(set(values)) != len(values):
                    raise ValueError(f"choices: expected distinct values, instead received {v.choices!r}")
                searched.append(
                    Variable(
                        v.path,
                        loc,
                        kind,
                        nominal,
                        min(values),
                        max(values),
                        choices=values,
                        integer=kind == "integer",
                    )
                )
                continue
            low, high = read("low", v.low), read("high", v.high)
            if not high > low:
                si = "" if kind in ("integer", "dimensionless") else f" {KINDS[kind].si}"
                raise ValueError(
                    f"high: expected a value above low ({low:g}{si}), instead received {v.high!r}"
                )
            if v.scale == "log" and not low > 0:
                raise ValueError(f"low: expected a value > 0 for scale: log, instead received {v.low!r}")
            searched.append(
                Variable(v.path, loc, kind, nominal, low, high, v.scale, integer=kind == "integer")
            )
        except ValueError as exc:
            msg = str(exc)
            field = msg.split(":", 1)[0] if msg.split(":", 1)[0] in ("low", "high", "choices") else None
            problem(
                ("variables", i, field) if field else ("variables", i),
                msg.split(": ", 1)[1] if field else msg,
            )
    out = list(searched)
    for i, v, loc, kind, nominal in tied:
        assert v.tie is not None
        m = _TIE.match(v.tie)
        if m is None:
            problem(
                ("variables", i, "tie"),
                f"expected 'PATH', 'PATH + QUANTITY' or 'FACTOR * PATH', instead received {v.tie!r}",
            )
            continue
        try:
            ref = resolve_path(m.group("path"), spec_data.data)
        except ValueError as exc:
            problem(("variables", i, "tie"), str(exc))
            continue
        if ref == loc:
            problem(
                ("variables", i, "tie"),
                f"expected another field, instead received the field itself ({v.tie!r})",
            )
            continue
        if any(ref == t[2] for t in tied):
            problem(
                ("variables", i, "tie"),
                f"expected a searched or fixed field, instead received a tied one ({v.tie!r})",
            )
            continue
        if ref not in [x.loc for x in out]:
            # a fixed field of the spec: a parameter at its nominal value
            ref_kind = field_kind(ref)
            node = spec_data.data
            for part in ref:
                node = node[part]
            if ref_kind is None:
                problem(
                    ("variables", i, "tie"), f"expected a numeric field, instead received {m.group('path')!r}"
                )
                continue
            ref_nominal = to_si(node, ref_kind)
            out.append(
                Variable(
                    m.group("path"),
                    ref,
                    ref_kind,
                    ref_nominal,
                    ref_nominal,
                    ref_nominal,
                    tie=None,
                    choices=(ref_nominal,),
                )
            )
        index = [x.loc for x in out].index(ref)
        try:
            factor = float(m.group("factor")) if m.group("factor") else 1.0
            offset = 0.0
            if m.group("op"):
                offset = to_si(m.group("offset"), kind if kind != "integer" else "dimensionless")
                offset = -offset if m.group("op") == "-" else offset
        except UnitError as exc:
            problem(("variables", i, "tie"), str(exc))
            continue
        out.append(Variable(v.path, loc, kind, nominal, nominal, nominal, tie=(index, factor, offset)))
    # searched first; a fixed field a tie references follows them as a single choice
    return out, len(searched)
