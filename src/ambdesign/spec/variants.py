"""Spec variants for parameter studies: edit the spec's data at dotted paths, validate, convert.

``ambdesign passive --study PARAM=VALUES`` and the validation page's
ring-count study both build their variants here, so a variant is validated
exactly like a spec the user wrote.
"""

from __future__ import annotations

import copy
import itertools
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml
from pydantic import BaseModel

if TYPE_CHECKING:
    from ambdesign.model import Design, PassiveBearing
    from ambdesign.spec.yamlload import Located

_SPLIT_PLUS = re.compile(r"(?<![eE])\+")


def parse_study(text: str) -> tuple[list[str], list[list[str]]]:
    """``"A+B=1+2,3+4"`` -> (["A", "B"], [["1", "2"], ["3", "4"]]).

    Raises
    ------
    SpecError
        Malformed option (no ``=``, empty values, mismatched ``+`` counts).
    """
    from ambdesign.errors import SpecError

    if "=" not in text:
        raise SpecError(
            f"--study: expected PARAM=VALUES such as 'II.rotor_stack.count=3,4', instead received {text!r}"
        )
    lhs, rhs = text.split("=", 1)
    params = [p.strip() for p in _SPLIT_PLUS.split(lhs)]
    if not all(params):
        raise SpecError(f"--study: expected parameter paths joined by '+', instead received {lhs!r}")
    points = []
    for item in rhs.split(","):
        if not item.strip():
            continue
        values = [v.strip() for v in _SPLIT_PLUS.split(item.strip())]
        if len(values) != len(params) or not all(values):
            raise SpecError(
                f"--study: expected {len(params)} value{'s' if len(params) > 1 else ''} joined by "
                f"'+' per point for {'+'.join(params)}, instead received {item.strip()!r}"
            )
        points.append(values)
    if not points:
        raise SpecError(f"--study: expected at least one value, instead received {rhs!r}")
    return params, points


def study_variants(
    path: Path, studies: list[str], *, label: str | None = None, allow_data_outside: bool = False
) -> tuple[list[str], list[tuple[str, dict[str, str], tuple[PassiveBearing, ...]]]]:
    """The spec at ``path`` edited for every point of the ``--study`` options.

    Parameters
    ----------
    path : Path
        The spec file (its data files resolve against its folder).
    studies : list of str
        ``PARAM=VALUES`` options (module docstring of ``ambdesign.cli.passive``);
        several options span the grid of their combinations.
    label : str, optional
        How the spec is named in messages (default: the path).

    Returns
    -------
    params : list of str
        Every varied parameter path.
    variants : list of (label, values, passive bearings)
        One per point, each validated and converted like the spec itself.
    """
    from ambdesign.spec import load_spec_text
    from ambdesign.spec.yamlload import load_yaml_file

    spec_name = label or str(path)
    data = load_yaml_file(path, display=spec_name, allow_outside=allow_data_outside).data
    parsed = [parse_study(s) for s in studies]
    params = [p for ps, _ in parsed for p in ps]
    out = []
    for combo in itertools.product(*(pts for _, pts in parsed)):
        variant = copy.deepcopy(data)
        values: dict[str, str] = {}
        for (ps, _), vals in zip(parsed, combo, strict=True):
            for p, v in zip(ps, vals, strict=True):
                set_path(variant, p, _value(v))
                values[p] = v
        point = " / ".join("+".join(vals) for vals in combo)
        design = load_spec_text(
            yaml.safe_dump(variant, sort_keys=False), file=f"{spec_name} [{point}]",
            base=path.resolve().parent, allow_data_outside=allow_data_outside,
        )
        out.append((point, values, design.passive_bearings))
    return params, out


def _value(text: str) -> Any:
    """A study value as YAML would read it: int, float, or the string (a quantity)."""
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            continue
    return text


_INDEX = re.compile(r"^([^\[\]]+)((?:\[\d+\])*)$")


def set_path(data: dict[str, Any], path: str, value: Any) -> None:
    """Set ``value`` at a dotted path; the first part may be a passive bearing's name.

    Raises
    ------
    SpecError
        Unknown bearing, missing list item, or a path through a non-mapping.
    """
    from ambdesign.errors import SpecError

    parts = path.split(".")
    node: Any = data
    bearings = data.get("passive_bearings") or []
    names = [b.get("name") for b in bearings if isinstance(b, dict)]
    if parts[0] in names and parts[0] not in data:
        node = bearings[names.index(parts[0])]
        parts = parts[1:]
    if not parts:
        raise SpecError(f"--study: expected a field after the bearing name, instead received {path!r}")
    for i, part in enumerate(parts):
        m = _INDEX.match(part)
        if m is None:
            raise SpecError(
                f"--study: expected a field name or name[i], instead received {part!r} in {path!r}"
            )
        key, idx = m.group(1), [int(k) for k in re.findall(r"\d+", m.group(2))]
        last = i == len(parts) - 1 and not idx
        if not isinstance(node, dict):
            raise SpecError(f"--study: expected a mapping at {key!r} in {path!r}, instead received {node!r}")
        if last:
            node[key] = value
            return
        if key not in node:
            if i == 0 and node is data:
                raise SpecError(
                    f"--study: expected a passive bearing name ({', '.join(map(str, names))}) or a "
                    f"spec section, instead received {key!r} in {path!r}"
                )
            node[key] = {}
        node = node[key]
        for j, k in enumerate(idx):
            if not isinstance(node, list) or k >= len(node):
                raise SpecError(f"--study: expected item [{k}] of a list at {key!r} in {path!r}")
            if i == len(parts) - 1 and j == len(idx) - 1:
                node[k] = value
                return
            node = node[k]


class VariantBuilder:
    """Designs of many variants of one valid spec, each validated like a spec the user wrote.

    A variant is the spec's data with a few values changed (a new dict on the
    path to each change, every other branch the very object of the spec's
    data, as ``study.evaluate._with_values`` builds it). The whole variant goes
    through ``Spec.model_validate`` and the conversion, as in ``check``, except
    that each branch that *is* the spec's own (identity, not equality) and
    validated to a spec section is handed to pydantic as that validated
    section: pydantic takes an instance of a field's model as it is (models
    do not revalidate instances), and the section's validators ran on the
    same data when the spec was validated. Every section on the path to a
    change is validated from its data again, with its validators, so an
    invalid value gives the spec's located message. The conversion's
    file-system checks of data paths, which no numeric value changes, are
    made once (:func:`ambdesign.spec.convert.to_design` ``memo``).
    tests/test_spec_variants.py compares designs and messages with the full
    build on random variants.

    Parameters
    ----------
    located : Located
        The spec's data and positions (shared by every variant).
    base : Path
        The spec's folder (data paths resolve against it).
    allow_data_outside : bool
        As for :func:`ambdesign.spec.load_spec`.
    """

    def __init__(self, located: Located, *, base: Path, allow_data_outside: bool = False) -> None:
        from pydantic import ValidationError

        from ambdesign.spec.schema import Spec

        self.located = located
        self.base = base
        self.allow_data_outside = allow_data_outside
        self._memo: dict[Any, Any] = {}
        try:
            self._spec: Any = Spec.model_validate(located.data)
        except ValidationError:
            self._spec = None  # an invalid spec: every variant takes the full path (and its messages)

    def design(self, data: Any, *, label: str) -> Design:
        """The design of the variant with spec data ``data``, named ``label`` in messages.

        Raises
        ------
        SpecError
            The variant is invalid (the messages of the full build).
        """
        from ambdesign.spec import _build
        from ambdesign.spec.yamlload import Located

        located = Located(data, self.located.positions, self.located.key_positions, label)
        prepared = None if self._spec is None else _shared(data, self.located.data, self._spec)
        return _build(
            located, base=self.base, allow_data_outside=self.allow_data_outside,
            prepared=prepared, memo=self._memo,
        )


def _shared(raw: Any, nominal: Any, valid: Any) -> Any:
    """``raw`` with every branch that is ``nominal``'s own replaced by its validated section.

    ``valid`` is what ``nominal`` validated to. A branch is replaced only when
    it is the nominal's very object and validated to a model (or a list or
    mapping of models); on the path to a change the data is kept and walked.
    """
    if raw is nominal:
        return _validated(raw, valid)
    if isinstance(raw, dict) and isinstance(nominal, dict):
        if isinstance(valid, BaseModel):
            attrs = _attributes(type(valid), raw)
            return {
                k: _shared(v, nominal[k], getattr(valid, attrs[k])) if k in attrs and k in nominal else v
                for k, v in raw.items()
            }
        if isinstance(valid, dict) and valid.keys() == nominal.keys():
            return {k: _shared(v, nominal[k], valid[k]) if k in nominal else v for k, v in raw.items()}
        return raw
    if (
        isinstance(raw, list)
        and isinstance(nominal, list)
        and isinstance(valid, list)
        and len(raw) == len(nominal) == len(valid)
    ):
        return [_shared(v, n, w) for v, n, w in zip(raw, nominal, valid, strict=True)]
    return raw


def _validated(raw: Any, valid: Any) -> Any:
    """The validated form of an unchanged branch when it is a model (or models), else the data."""
    if isinstance(valid, BaseModel):
        return valid
    if (
        isinstance(raw, list)
        and isinstance(valid, list)
        and len(raw) == len(valid)
        and valid
        and all(isinstance(x, BaseModel) for x in valid)
    ):
        return list(valid)
    if (
        isinstance(raw, dict)
        and isinstance(valid, dict)
        and raw.keys() == valid.keys()
        and valid
        and all(isinstance(x, BaseModel) for x in valid.values())
    ):
        return dict(valid)
    return raw


def _attributes(cls: Any, raw: dict[str, Any]) -> dict[str, str]:
    """Data key -> attribute of the model's fields, for keys naming exactly one field once."""
    key = (cls, tuple(raw))
    out = _ATTRIBUTES.get(key)
    if out is None:
        out = {}
        for name, f in cls.model_fields.items():
            keys = [k for k in {name, f.alias or name} if k in raw]
            if len(keys) == 1:
                out[keys[0]] = name
        if len(_ATTRIBUTES) > 256:
            _ATTRIBUTES.clear()
        _ATTRIBUTES[key] = out
    return out


#: (model class, data keys) -> data key -> attribute (for :func:`_attributes`)
_ATTRIBUTES: dict[tuple[Any, tuple[str, ...]], dict[str, str]] = {}
