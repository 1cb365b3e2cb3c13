"""The spec layer: YAML -> validated pydantic spec -> frozen SI :class:`~ambdesign.model.Design`.

The only place that knows about files, YAML and units. Every problem found is
reported at once, one line each, as ``FILE:LINE:COL field.path: expected ...,
instead received ...`` (a :class:`~ambdesign.errors.SpecError`).
"""

from __future__ import annotations

import difflib
import types
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from ambdesign.errors import Problem, SpecError
from ambdesign.model import Design
from ambdesign.spec.yamlload import Loc, Located, dotted, load_yaml_file, load_yaml_text

__all__ = ["bundled_spec_path", "json_schema", "load_spec", "load_spec_text", "locate"]

#: positions of the specs loaded in this process, by file name (for errors found later)
_LOCATED: dict[str, Located] = {}
_LOCATED_MAX = 64


def bundled_spec_path() -> Path:
    """The bundled fan spec (package data, beside its data files)."""
    from importlib.resources import files

    return Path(str(files("ambdesign") / "data" / "fan.yaml"))


def load_spec(
    path: str | Path, *, display: str | None = None, allow_data_outside: bool = False
) -> Design:
    """Load a spec file into a :class:`Design`.

    Parameters
    ----------
    path : str or Path
        The YAML spec. Data files it names are resolved against its folder.
    display : str, optional
        Name of the file in messages (default: the path as given).
    allow_data_outside : bool
        Let data files lie outside the spec's folder (symlinks resolved); by
        default such a path is a located error (docs/security.md).

    Raises
    ------
    SpecError
        With every problem found, each located.
    """
    p = Path(path)
    located = load_yaml_file(p, display=display, allow_outside=allow_data_outside)
    return _build(located, base=p.resolve().parent, allow_data_outside=allow_data_outside)


def load_spec_text(
    text: str,
    *,
    file: str = "<spec>",
    base: str | Path | None = None,
    allow_data_outside: bool = False,
) -> Design:
    """Load a spec from YAML text (data paths resolved against, and kept inside, ``base``,
    default the cwd)."""
    located = load_yaml_text(text, file)
    return _build(
        located,
        base=Path(base).resolve() if base is not None else Path.cwd(),
        allow_data_outside=allow_data_outside,
    )


def json_schema() -> dict[str, Any]:
    """The JSON Schema of the spec (for editors' YAML language server)."""
    from ambdesign.spec.schema import Spec

    schema = Spec.model_json_schema(by_alias=True)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "ambdesign design spec"
    gates = schema.get("properties", {}).get("gates")
    if isinstance(gates, dict):
        from ambdesign.gates import gate_ids

        gates["propertyNames"] = {"enum": gate_ids()}
    return schema


def locate(file: str, field: str) -> tuple[int | None, int | None]:
    """Line and column of a dotted ``field`` in a spec loaded earlier (None, None if unknown).

    Lets an error found by a calculator (a :class:`~ambdesign.errors.LimitError`
    naming ``active_bearing.coil_inductance``) point at the spec's line.
    """
    located = _LOCATED.get(file)
    if located is None or not field:
        return None, None
    loc: list[str | int] = []
    for part in field.replace("]", "").split("."):
        name, _, index = part.partition("[")
        loc.append(name)
        if index.isdigit():
            loc.append(int(index))
    return located.where(tuple(loc), key=True)


def _build(
    located: Located,
    *,
    base: Path,
    allow_data_outside: bool = False,
    prepared: Any = None,
    memo: dict[Any, Any] | None = None,
) -> Design:
    """Validate and convert a spec (every problem found raises one :class:`SpecError`).

    ``prepared`` is ``located.data`` with unchanged parts already validated
    (:class:`ambdesign.spec.variants.VariantBuilder`); ``memo`` keeps the
    conversion's file-system checks between variants of one spec.
    """
    from ambdesign.spec.schema import Spec
    from ambdesign.units import flush_cache

    if len(_LOCATED) >= _LOCATED_MAX:
        _LOCATED.pop(next(iter(_LOCATED)))
    _LOCATED[located.file] = located
    try:
        spec = Spec.model_validate(located.data if prepared is None else prepared)
    except ValidationError as exc:
        raise SpecError(_problems(exc, located)) from None
    finally:
        flush_cache()
    from ambdesign.spec.convert import to_design

    problems: list[Problem] = []
    design = to_design(
        spec, located, base=base, problems=problems, allow_data_outside=allow_data_outside, memo=memo
    )
    if problems:
        raise SpecError(problems)
    check_memory(design, located, variants=1)
    return design


def check_memory(design: Design, located: Located, *, variants: int, where: Problem | None = None) -> None:
    """Refuse a design whose analyses (``variants`` at once) plan for more than the memory budget.

    The error is located at ``analysis.speed_points`` of the spec, or at ``where`` (a study's
    ``chunk_size``), and names ``--max-memory`` (:func:`ambdesign.limits.check_memory`).
    """
    from ambdesign.errors import LimitError
    from ambdesign.limits import check_memory as check

    an = design.analysis
    try:
        check(
            speed_points=an.speed_points,
            harmonics=len(an.harmonics),
            frequency_points=an.frequency_points,
            variants=variants,
        )
    except LimitError as exc:
        if where is not None:
            raise SpecError(Problem(where.file, where.line, where.column, where.field, str(exc))) from None
        line, col = located.where(("analysis", "speed_points"))
        raise SpecError(Problem(located.file, line, col, "analysis.speed_points", str(exc))) from None


def _problems(
    exc: ValidationError, located: Located, *, model: type[BaseModel] | None = None
) -> list[Problem]:
    """One located problem per pydantic error (``model``: the validated class, default the spec)."""
    from ambdesign.spec.schema import Spec

    root = Spec if model is None else model
    out: list[Problem] = []
    seen: set[tuple[Loc, str]] = set()
    for err in exc.errors(include_url=False):
        loc = tuple(err["loc"])
        etype = err["type"]
        if etype == "extra_forbidden":
            key = str(loc[-1])
            allowed = _fields_at(root, loc[:-1])
            guess = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
            hint = f"; did you mean {guess[0]!r}?" if guess else ""
            from ambdesign.io import excerpt

            msg = (
                f"expected one of {', '.join(allowed)}, instead received unknown key {excerpt(key)}{hint}"
            )
            line, col = located.where(loc, key=True)
        elif etype == "missing":
            msg = f"expected a value for required field {str(loc[-1])!r}, instead received none"
            line, col = located.where(loc[:-1])
        else:
            msg = _message(err)
            line, col = located.where(loc)
        k = (loc, msg)
        if k in seen:
            continue
        seen.add(k)
        out.append(Problem(located.file, line, col, dotted(loc), msg))
    out.sort(key=lambda p: (p.line or 0, p.column or 0))
    return out


def _message(err: Any) -> str:
    msg = str(err["msg"])
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            return msg[len(prefix) :]
    received = err.get("input")
    text = msg[0].lower() + msg[1:] if msg else msg
    text = text.replace("input should be", "expected")
    for words, sign in (
        ("greater than or equal to", ">="),
        ("less than or equal to", "<="),
        ("greater than", ">"),
        ("less than", "<"),
    ):
        text = text.replace(f"expected {words} ", f"expected a value {sign} ")
    if not text.startswith("expected"):
        text = "expected a valid value: " + text
    from ambdesign.units import shown

    return f"{text}, instead received {shown(received)}"


def _fields_at(cls: type[BaseModel], loc: Loc) -> list[str]:
    """Field names (by alias) of the model reached by ``loc`` from ``cls``."""
    current: Any = cls
    for part in loc:
        current = _descend(current, part)
        if current is None:
            return []
    models = _models_in(current)
    names: list[str] = []
    for m in models:
        for name, f in m.model_fields.items():
            alias = f.alias or name
            if alias not in names:
                names.append(alias)
    return names


def _models_in(tp: Any) -> list[type[BaseModel]]:
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _models_in(typing.get_args(tp)[0])
    if origin in (typing.Union, types.UnionType):
        out: list[type[BaseModel]] = []
        for a in typing.get_args(tp):
            out.extend(_models_in(a))
        return out
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    return []


def _descend(tp: Any, part: str | int) -> Any:
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _descend(typing.get_args(tp)[0], part)
    if origin in (typing.Union, types.UnionType):
        for a in typing.get_args(tp):
            r = _descend(a, part)
            if r is not None:
                return r
        return None
    if origin is list and isinstance(part, int):
        return typing.get_args(tp)[0]
    if origin is dict and isinstance(part, str):
        return typing.get_args(tp)[1]
    if isinstance(tp, type) and issubclass(tp, BaseModel) and isinstance(part, str):
        for name, f in tp.model_fields.items():
            if part in (name, f.alias):
                return f.annotation
    return None
