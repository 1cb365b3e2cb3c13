"""The study file: YAML -> validated pydantic model -> frozen :class:`Study`.

Validated like the spec: every problem at once, one located line each
(``study.yaml:7:11 parameters[1].path: expected ..., instead received ...``).
Parameter paths are resolved against the spec's data, and their values are
read in the unit kind of the spec field they address (so ``std: 10 um`` on a
length, ``low: 1.19 T`` on a remanence); ``%`` is relative to the spec's
nominal value: a spread (``std``) is that fraction of the nominal, a location
(``mean``, ``low``, ``high``, ``mode``, ``levels``, ``range``) is the nominal
shifted by that fraction of its magnitude (``low: -3 %`` lies below the
nominal, also for a negative one such as an axial force).
"""

from __future__ import annotations

import math
import re
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictInt, ValidationError, WithJsonSchema, model_validator

from ambdesign import limits
from ambdesign.errors import Problem, SpecError
from ambdesign.spec.yamlload import Loc, Located, load_yaml_file

Distribution = Literal["normal", "uniform", "triangular", "lognormal"]
Sampler = Literal["random", "sobol", "lhs"]

#: gate modules whose gates simulate in the time domain: a study runs them only when listed.
TIME_DOMAIN_GATE_MODULES = ("ambdesign.gates.liftoff",)

Value = float | str


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class ParameterSpec(_Section):
    """A toleranced spec field (Monte Carlo)."""

    path: str = Field(description="Dotted spec path, e.g. 'rotor.mass' or 'passive_bearings[I].remanence'.")
    distribution: Distribution = Field(description="normal | uniform | triangular | lognormal.")
    mean: Value | None = Field(None, description="normal/lognormal: the mean (default the spec's value).")
    std: Value | None = Field(None, description="normal/lognormal: standard deviation; '2 %' of the nominal.")
    low: Value | None = Field(None, description="uniform/triangular: lower end.")
    high: Value | None = Field(None, description="uniform/triangular: upper end.")
    mode: Value | None = Field(None, description="triangular: the most likely value (default the nominal).")

    @model_validator(mode="after")
    def _complete(self) -> ParameterSpec:
        need = {
            "normal": ("std",),
            "lognormal": ("std",),
            "uniform": ("low", "high"),
            "triangular": ("low", "high"),
        }[self.distribution]
        missing = [k for k in need if getattr(self, k) is None]
        if missing:
            raise ValueError(
                f"expected {' and '.join(missing)} for a {self.distribution} distribution, "
                "instead received none"
            )
        return self


class GridSpec(_Section):
    """An explored spec field (grid)."""

    path: str = Field(description="Dotted spec path, as for parameters.")
    levels: list[Value] | None = Field(
        None, min_length=1, max_length=limits.MAX_GRID_LEVELS, description="Explicit levels."
    )
    range: list[Value] | None = Field(
        None, min_length=2, max_length=2, description="[low, high] with points."
    )
    points: StrictInt | None = Field(
        None, ge=2, le=limits.MAX_GRID_LEVELS, description="Evenly spaced levels over range."
    )

    @model_validator(mode="after")
    def _one(self) -> GridSpec:
        if (self.levels is None) == (self.range is None):
            raise ValueError(
                "expected exactly one of levels or range, instead received "
                + ("both" if self.levels is not None else "neither")
            )
        if self.range is not None and self.points is None:
            raise ValueError("expected points with range, instead received none")
        return self


class ObjectiveSpec(_Section):
    """One objective of an exploration's Pareto front: a gate's value or a parameter."""

    of: str = Field(description="A gate id (its value) or a grid parameter's path.")
    goal: Literal["min", "max"] = Field(description="Minimise or maximise.")


class StudySpec(_Section):
    """The study file."""

    spec: str | None = Field(None, description="The design spec, relative to the study file (or --spec).")
    overrides: dict[str, Any] = Field(
        default_factory=dict,
        max_length=limits.MAX_OVERRIDES,
        description="Fixed edits of the spec for every variant: dotted path -> value as in the spec "
        "(e.g. 'rotor.model: fixed-point').",
    )
    samples: StrictInt | None = Field(
        None, ge=1, le=limits.MAX_SAMPLES_CEILING,
        description=f"Monte Carlo sample count (above {limits.MAX_SAMPLES:,} only with study --max-samples).",
    )
    seed: StrictInt = Field(0, ge=0, le=2**63 - 1, description="Seed of the sampler.")
    sampler: Sampler = Field("sobol", description="random | sobol | lhs (scipy.stats.qmc).")
    parameters: list[ParameterSpec] = Field(default_factory=list, max_length=limits.MAX_PARAMETERS)
    grid: list[GridSpec] = Field(default_factory=list, max_length=limits.MAX_GRID_PARAMETERS)
    gates: Literal["all"] | Annotated[list[str], Field(max_length=limits.MAX_STUDY_GATES)] = Field(
        "all", description="'all' (time-domain gates excluded) or a list of gate ids."
    )
    confidence: float = Field(0.95, gt=0.5, lt=1.0, description="Confidence level of the yield intervals.")
    chunk_size: StrictInt = Field(
        256, ge=1, le=limits.MAX_CHUNK_SIZE,
        description="Variants per evaluated chunk (their analyses must fit the memory budget, "
        "--max-memory).",
    )
    objectives: list[ObjectiveSpec] = Field(default_factory=list, max_length=2)

    @model_validator(mode="after")
    def _mode(self) -> StudySpec:
        if self.grid and (self.samples is not None or self.parameters):
            raise ValueError("expected either samples with parameters or a grid, instead received both")
        if not self.grid:
            if self.samples is None:
                raise ValueError(
                    "expected samples (Monte Carlo) or grid (exploration), instead received neither"
                )
            if not self.parameters:
                raise ValueError("expected at least one entry in parameters, instead received none")
        if self.objectives and len(self.objectives) != 2:
            raise ValueError(f"expected two objectives, instead received {len(self.objectives)}")
        return self


@dataclass(frozen=True)
class Parameter:
    """A varied spec field, resolved.

    Attributes
    ----------
    path : str
        As written in the study.
    loc : tuple
        Location in the spec data (list items by index).
    kind : str
        Unit kind of the field (:data:`ambdesign.units.KINDS`); values are SI.
    nominal : float
        The spec's value [SI].
    distribution : str
        normal | uniform | triangular | lognormal, or "grid".
    args : tuple of float
        normal/lognormal (mean, std); uniform (low, high); triangular (low, mode, high) [SI].
    levels : tuple of float
        Grid levels [SI] (empty for Monte Carlo).
    """

    path: str
    loc: Loc
    kind: str
    nominal: float
    distribution: str
    args: tuple[float, ...] = ()
    levels: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        out: dict[str, Any] = {
            "path": self.path,
            "kind": self.kind,
            "nominal": self.nominal,
            "distribution": self.distribution,
        }
        if self.distribution == "grid":
            out["levels"] = list(self.levels)
        else:
            names = {
                "normal": ("mean", "std"),
                "lognormal": ("mean", "std"),
                "uniform": ("low", "high"),
                "triangular": ("low", "mode", "high"),
            }
            out.update(dict(zip(names[self.distribution], self.args, strict=True)))
        return out


@dataclass(frozen=True)
class Objective:
    """Pareto objective: ``of`` is a gate id or a parameter path."""

    of: str
    goal: Literal["min", "max"]
    is_gate: bool


@dataclass(frozen=True)
class Study:
    """A validated study.

    Attributes
    ----------
    file : str
        The study file as named in messages.
    spec_path : Path
        The design spec.
    spec_label : str
        How the spec is named in output (relative to the study file when it is there).
    spec_data : Located
        The spec's YAML data (validated once; variants edit copies).
    mode : {"montecarlo", "grid"}
    samples : int
        Variant count (the grid's size for an exploration).
    seed : int
    sampler : str
    parameters : tuple of Parameter
    gates : tuple of str
        Gate ids evaluated (time-domain gates only when listed).
    severity : tuple of str
        Each gate's severity in the spec ("error" gates make the overall yield).
    confidence : float
    chunk_size : int
    objectives : tuple of Objective
    overrides : tuple of (str, str)
        The study's fixed spec edits (path, value as written).
    allow_data_outside : bool
        Whether the spec's data files may lie outside its folder (``--allow-data-outside``).
    """

    file: str
    spec_path: Path
    spec_label: str
    spec_data: Located
    mode: Literal["montecarlo", "grid"]
    samples: int
    seed: int
    sampler: str
    parameters: tuple[Parameter, ...]
    gates: tuple[str, ...]
    severity: tuple[str, ...]
    confidence: float
    chunk_size: int
    objectives: tuple[Objective, ...] = ()
    overrides: tuple[tuple[str, str], ...] = ()
    allow_data_outside: bool = False

    @property
    def chunks(self) -> int:
        """Number of chunks (fixed by the study, not by the backend)."""
        return -(-self.samples // self.chunk_size)


def json_schema() -> dict[str, Any]:
    """The JSON Schema of the study file."""
    schema = StudySpec.model_json_schema(by_alias=True)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "ambdesign design study"
    return schema


def load_study(
    path: str | Path,
    *,
    spec: str | Path | None = None,
    display: str | None = None,
    allow_data_outside: bool = False,
    max_samples: int | None = None,
    spec_data: Located | None = None,
) -> Study:
    """Load and validate a study file, resolving its parameters against the spec.

    Parameters
    ----------
    path : str or Path
        The study YAML.
    spec : str or Path, optional
        The design spec (overrides the file's ``spec``, which is relative to the study file
        and must lie inside the study file's folder unless ``allow_data_outside``: a study
        file from someone else must not make ambdesign read, and quote, another file).
    display : str, optional
        Name of the study file in messages.
    allow_data_outside : bool
        ``--allow-data-outside``: the study's spec and the spec's data files may lie outside
        their folders.
    max_samples : int, optional
        The most samples (or grid points) accepted (default
        :data:`ambdesign.limits.MAX_SAMPLES`; ``study --max-samples``).
    spec_data : Located, optional
        The spec's data, already read (a design problem's yield study: the problem's spec with
        its overrides), instead of reading the spec file.

    Raises
    ------
    SpecError
        Every problem found, each located in the study (or the spec) file.
    """
    from ambdesign.units import flush_cache

    loaded = load_with_spec(
        path, StudySpec, what="study", spec=spec, display=display, allow_data_outside=allow_data_outside,
        spec_data=spec_data,
    )
    model, located, problem, problems = loaded.model, loaded.located, loaded.problem, loaded.problems
    spec_path, label, spec_data = loaded.spec_path, loaded.label, loaded.spec_data
    from ambdesign.spec import _build

    # the nominal design (with the overrides) must be valid itself
    try:
        design = _build(spec_data, base=spec_path.resolve().parent, allow_data_outside=allow_data_outside)
    except SpecError as exc:
        raise SpecError(_overrides_located(exc, model.overrides, spec_data, located)) from None

    from ambdesign.gates import definitions

    defs = definitions()
    if model.gates == "all":
        gates = tuple(g for g, d in defs.items() if d.fn.__module__ not in TIME_DOMAIN_GATE_MODULES)
    else:
        for i, g in enumerate(model.gates):
            if g not in defs:
                import difflib

                guess = difflib.get_close_matches(g, list(defs), n=1)
                hint = f"; did you mean {guess[0]!r}?" if guess else ""
                problem(("gates", i), f"expected a gate id, instead received {g!r}{hint}")
        gates = tuple(g for g in defs if g in model.gates)
    disabled = [g for g in gates if g in design.gates and not design.gates[g].enabled]
    gates = tuple(g for g in gates if g not in disabled)
    if not gates and not problems:
        why = f" (the spec disables {', '.join(disabled)})" if disabled else ""
        problem(("gates",), f"expected at least one gate to judge, instead received none{why}: a yield "
                "over no gate would be a vacuous 100 %")

    params: list[Parameter] = []
    section = "grid" if model.grid else "parameters"
    entries: list[ParameterSpec | GridSpec] = [*model.grid] or [*model.parameters]
    for i, entry in enumerate(entries):
        try:
            params.append(resolve_parameter(entry, spec_data))
        except ValueError as exc:
            problem((section, i, "path") if isinstance(exc, _PathError) else (section, i), str(exc))
    paths = [x.path for x in params]
    for i, path_i in enumerate(paths):
        if path_i in paths[:i]:
            problem((section, i, "path"), f"expected each path once, instead received {path_i!r} again")
    objectives = []
    for i, o in enumerate(model.objectives):
        if o.of not in defs and o.of not in paths:
            problem(
                ("objectives", i, "of"),
                f"expected a gate id or a parameter path of this study, instead received {o.of!r}",
            )
        objectives.append(Objective(o.of, o.goal, o.of in defs))
    flush_cache()
    if problems:
        raise SpecError(problems)
    samples = model.samples or 0
    what = "samples"
    if model.grid:
        what = "grid points"
        samples = 1
        for par in params:
            samples *= len(par.levels)
    cap = limits.MAX_SAMPLES if max_samples is None else max_samples
    if samples > cap:
        key = "grid" if model.grid else "samples"
        raise SpecError(
            Problem(
                located.file,
                *located.where((key,)),
                key,
                f"expected at most {cap:,} {what}, instead received {samples:,} (a study that large "
                f"takes hours: pass study --max-samples N, up to {limits.MAX_SAMPLES_CEILING:,}, "
                "if you mean it)",
            )
        )
    from ambdesign.spec import check_memory

    line, col = located.where(("chunk_size",))
    check_memory(
        design, spec_data, variants=max(1, min(model.chunk_size, samples)),
        where=Problem(located.file, line, col, "chunk_size", ""),
    )
    return Study(
        file=located.file,
        spec_path=spec_path,
        spec_label=label,
        spec_data=spec_data,
        mode="grid" if model.grid else "montecarlo",
        samples=samples,
        seed=model.seed,
        sampler=model.sampler,
        parameters=tuple(params),
        gates=gates,
        severity=tuple(
            (design.gates[g].severity if g in design.gates else None) or defs[g].severity for g in gates
        ),
        confidence=model.confidence,
        chunk_size=model.chunk_size,
        objectives=tuple(objectives),
        allow_data_outside=allow_data_outside,
        overrides=tuple((k, str(v)) for k, v in model.overrides.items()),
    )


M = typing.TypeVar("M", bound=BaseModel)


@dataclass(frozen=True)
class Loaded(typing.Generic[M]):
    """A study (or design problem) file read and validated, with its spec located and read.

    Attributes
    ----------
    model : pydantic model
        The file validated by its schema.
    located : Located
        The file's YAML with positions.
    problems : list of Problem
        The problems found so far (:meth:`problem` adds one, located in the file).
    spec_path : Path
    label : str
        How the spec is named in output.
    spec_data : Located
        The spec's data with the file's ``overrides`` applied.
    """

    model: M
    located: Located
    problems: list[Problem]
    spec_path: Path
    label: str
    spec_data: Located

    def problem(self, loc: Loc, msg: str) -> None:
        """Add a problem located at ``loc`` in the file."""
        _add(self.problems, self.located, loc, msg)


def load_with_spec(
    path: str | Path,
    schema: type[M],
    *,
    what: str,
    spec: str | Path | None,
    display: str | None,
    allow_data_outside: bool,
    spec_data: Located | None = None,
) -> Loaded[M]:
    """Read a study or design problem file: validate it, locate and read its spec, apply its overrides.

    The preamble both loaders share: the file's schema problems at once (exit 2), then the
    spec (:func:`locate_spec`) and its data with the file's ``overrides``
    (:func:`with_overrides`), each problem located in the file.

    Parameters
    ----------
    path : str or Path
    schema : pydantic model class
        :class:`StudySpec` or the design problem's schema (with ``spec`` and ``overrides``).
    what : str
        ``"study"`` or ``"problem"`` (in messages).
    spec, display, allow_data_outside
        As for :func:`load_study`.
    spec_data : Located, optional
        The spec's data already read (a design's yield study reads the problem's spec, its
        overrides applied): used instead of reading ``spec_path``.

    Raises
    ------
    SpecError
        The file's problems, or those of its spec's location and overrides.
    """
    from ambdesign.spec import _problems

    p = Path(path)
    located = load_yaml_file(p, display=display, allow_outside=allow_data_outside, what=f"{what} file")
    try:
        model = schema.model_validate(located.data)
    except ValidationError as exc:
        raise SpecError(_problems(exc, located, model=schema)) from None
    problems: list[Problem] = []

    def problem(loc: Loc, msg: str) -> None:
        _add(problems, located, loc, msg)

    spec_path, label = locate_spec(
        p, getattr(model, "spec", None), spec=spec, allow_data_outside=allow_data_outside,
        problem=problem, what=what,
    )
    if problems:
        raise SpecError(problems)
    if spec_data is None:
        spec_data = load_yaml_file(spec_path, display=label, allow_outside=allow_data_outside)
    data = with_overrides(spec_data, getattr(model, "overrides", {}), problem)
    if problems:
        raise SpecError(problems)
    return Loaded(model, located, problems, spec_path, label, data)


def _add(problems: list[Problem], located: Located, loc: Loc, msg: str) -> None:
    from ambdesign.spec.yamlload import dotted

    line, col = located.where(loc)
    problems.append(Problem(located.file, line, col, dotted(loc), msg))


def locate_spec(
    file: Path,
    named: str | None,
    *,
    spec: str | Path | None,
    allow_data_outside: bool,
    problem: Callable[[Loc, str], None],
    what: str = "study",
) -> tuple[Path, str]:
    """The design spec of a study (or design problem) file and how it is named in output.

    ``spec`` (the command line) wins; else ``named`` (the file's ``spec:``, relative to
    the file, which must lie inside the file's folder unless ``allow_data_outside``: a
    file from someone else must not make ambdesign read, and quote, another file; the
    refusal is reported through ``problem``); else the bundled fan.
    """
    if spec is not None:
        return Path(spec), str(spec)
    if named is not None:
        from ambdesign.io import excerpt, inside

        spec_path = (file.parent / named) if not Path(named).is_absolute() else Path(named)
        try:
            outside = not inside(spec_path.resolve(), file.resolve().parent)
        except (OSError, RuntimeError):
            outside = True
        if outside and not allow_data_outside:
            problem(
                ("spec",),
                f"expected a spec inside the {what} file's folder, instead "
                f"received {excerpt(named)}, which resolves outside it (pass --allow-data-outside, "
                "or --spec on the command line)",
            )
        return spec_path, named
    from ambdesign.spec import bundled_spec_path

    return bundled_spec_path(), "fan.yaml (bundled)"


def with_overrides(
    spec_data: Located, overrides: dict[str, Any], problem: Callable[[Loc, str], None]
) -> Located:
    """The spec's data with a file's fixed ``overrides`` (dotted path -> value as in the spec)."""
    if not overrides:
        return spec_data
    import copy

    from ambdesign.spec.variants import set_path

    data = copy.deepcopy(spec_data.data)
    for key, value in overrides.items():
        try:
            set_path(data, key, value)
        except SpecError as exc:
            problem(("overrides", key), exc.problems[0].message.replace("--study: ", ""))
    return Located(data, spec_data.positions, spec_data.key_positions, spec_data.file)


def _overrides_located(
    exc: SpecError, overrides: dict[str, Any], spec_data: Located, located: Located
) -> list[Problem]:
    """The nominal design's problems, those about a value the study's ``overrides`` set located
    in the study file (where the value was written), the others left in the spec."""
    from ambdesign.spec.yamlload import dotted

    where: dict[str, str] = {}
    for key in overrides:
        try:
            where[dotted(resolve_path(key, spec_data.data))] = key
        except ValueError:
            where[key] = key  # a new key the override adds: its own dotted form
    out = []
    for p in exc.problems:
        hit = next((k for f, k in where.items() if p.field == f or p.field.startswith((f"{f}.", f"{f}["))),
                   None)
        if hit is None:
            out.append(p)
            continue
        line, col = located.where(("overrides", hit))
        out.append(Problem(located.file, line, col, f"overrides.{hit}", p.message))
    return out


class _PathError(ValueError):
    """A parameter path that does not name a numeric spec field."""


_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[[^\[\]]+\])*)$")


def resolve_path(path: str, data: Any) -> Loc:
    """The location in the spec data of a dotted path (list items by ``name`` or index).

    ``passive_bearings[I].remanence``, ``passive_bearings[0].stated.radial_stiffness``
    and the ``--study`` form ``I.remanence`` (a passive bearing's name first) all work.

    Raises
    ------
    ValueError
        The path does not reach a value present in the spec.
    """
    parts = path.split(".")
    node: Any = data
    loc: list[str | int] = []
    if isinstance(data, dict) and parts[0] not in data:
        names = [b.get("name") for b in data.get("passive_bearings") or [] if isinstance(b, dict)]
        if parts[0] in names:
            parts = [f"passive_bearings[{parts[0]}]", *parts[1:]]
    for part in parts:
        m = _PART.match(part.strip())
        if m is None:
            raise _PathError(f"expected a field name or name[item], instead received {part!r} in {path!r}")
        key, sel = m.group(1), re.findall(r"\[([^\[\]]+)\]", m.group(2))
        if not isinstance(node, dict) or key not in node:
            have = ", ".join(map(str, node)) if isinstance(node, dict) else type(node).__name__
            raise _PathError(
                f"expected a field present in the spec ({have}), instead received {key!r} in {path!r}"
            )
        node = node[key]
        loc.append(key)
        for raw in sel:
            s = raw.strip()
            if not isinstance(node, list):
                raise _PathError(
                    f"expected a list at {key!r} in {path!r}, instead received {type(node).__name__}"
                )
            if s.lstrip("-").isdigit():
                idx = int(s)
                if not -len(node) <= idx < len(node):
                    raise _PathError(
                        f"expected an item index below {len(node)}, instead received {s} in {path!r}"
                    )
                idx %= len(node)
            else:
                names = [it.get("name") if isinstance(it, dict) else None for it in node]
                if s not in names:
                    known = ", ".join(str(n) for n in names if n is not None) or "no named items"
                    raise _PathError(f"expected an item name ({known}), instead received {s!r} in {path!r}")
                idx = names.index(s)
            node = node[idx]
            loc.append(idx)
    if isinstance(node, dict | list) or node is None or isinstance(node, bool):
        raise _PathError(
            f"expected a path to a numeric field, instead received {path!r} (a "
            f"{'section' if isinstance(node, dict) else type(node).__name__})"
        )
    return tuple(loc)


def field_kind(loc: Loc) -> str | None:
    """Unit kind of the spec field at ``loc`` (None: not a real-valued quantity)."""
    from ambdesign.spec import _descend, _models_in
    from ambdesign.spec.schema import Spec

    tp: Any = Spec
    parent: Any = None
    for part in loc:
        parent, tp = tp, _descend(tp, part)
        if tp is None:
            return None
    last = loc[-1]
    if isinstance(last, str):  # pydantic keeps a field's Annotated metadata on its FieldInfo
        for model in _models_in(parent):
            for name, f in model.model_fields.items():
                if last in (name, f.alias):
                    kind = _kind_of(
                        typing.Annotated[(f.annotation, *f.metadata)] if f.metadata else f.annotation
                    )
                    if kind is not None:
                        return kind
    return _kind_of(tp)


def _kind_of(tp: Any) -> str | None:
    from ambdesign.units import KINDS

    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *meta = typing.get_args(tp)
        for m in meta:
            if isinstance(m, WithJsonSchema) and isinstance(m.json_schema, dict):
                unit = m.json_schema.get("x-unit")
                if unit is not None:
                    return next(k.name for k in KINDS.values() if k.si == unit)
                if m.json_schema.get("type") == "number":
                    return "dimensionless"
        return _kind_of(base)
    if origin in (typing.Union, types.UnionType):
        for a in typing.get_args(tp):
            k = _kind_of(a)
            if k is not None:
                return k
        return None
    if tp is float:
        return "dimensionless"
    return None


def resolve_parameter(entry: ParameterSpec | GridSpec, spec_data: Located) -> Parameter:
    """A study parameter (or grid entry) as written, resolved against the spec data (units, nominal)."""
    from ambdesign.units import UnitError, to_si

    loc = resolve_path(entry.path, spec_data.data)
    kind = field_kind(loc)
    if kind is None:
        raise _PathError(f"expected a path to a real-valued quantity, instead received {entry.path!r}")
    raw: Any = spec_data.data
    for part in loc:
        raw = raw[part]
    nominal = to_si(raw, kind)

    def read(name: str, value: Value, *, spread: bool = False) -> float:
        if isinstance(value, str) and value.strip().endswith("%"):
            try:
                frac = float(value.strip()[:-1]) / 100.0
            except ValueError:
                frac = math.nan
            if not math.isfinite(frac):  # float() reads 'nan' and 'inf' too
                raise ValueError(
                    f"{name}: expected a finite percentage such as '2 %', instead received {value!r}"
                ) from None
            # a location moves by the fraction of the nominal's size, so `low: -5 %` lies below the
            # nominal (and `high: +5 %` above) whatever the nominal's sign (an axial force is negative)
            return abs(nominal) * frac if spread else nominal + abs(nominal) * frac
        try:
            return to_si(value, kind)
        except UnitError as exc:
            raise ValueError(f"{name}: {exc}") from None

    if isinstance(entry, GridSpec):
        if entry.levels is not None:
            levels = tuple(read("levels", v) for v in entry.levels)
        else:
            import numpy as np

            assert entry.range is not None
            assert entry.points is not None
            lo, hi = read("range", entry.range[0]), read("range", entry.range[1])
            levels = tuple(float(x) for x in np.linspace(lo, hi, entry.points))
        return Parameter(entry.path, loc, kind, nominal, "grid", levels=levels)
    d = entry.distribution
    if d in ("normal", "lognormal"):
        mean = nominal if entry.mean is None else read("mean", entry.mean)
        assert entry.std is not None
        std = read("std", entry.std, spread=True)
        if not std > 0:
            raise ValueError(f"std: expected a standard deviation > 0, instead received {entry.std!r}")
        if d == "lognormal" and not mean > 0:
            raise ValueError(f"mean: expected a lognormal mean > 0, instead received {mean:g}")
        return Parameter(entry.path, loc, kind, nominal, d, (mean, std))
    assert entry.low is not None
    assert entry.high is not None
    low, high = read("low", entry.low), read("high", entry.high)
    if not high > low:
        raise ValueError(f"high: expected a value above low ({low:g}), instead received {high:g}")
    if d == "uniform":
        return Parameter(entry.path, loc, kind, nominal, d, (low, high))
    mode = nominal if entry.mode is None else read("mode", entry.mode)
    if not low <= mode <= high:
        raise ValueError(f"mode: expected a value within [{low:g}, {high:g}], instead received {mode:g}")
    return Parameter(entry.path, loc, kind, nominal, d, (low, mode, high))
