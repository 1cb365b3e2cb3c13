"""Safe YAML reading with positions, for the spec layer.

PyYAML's ``safe_load`` keeps the last of duplicate keys silently and will
expand an alias bomb; neither is acceptable for a design gate. This module
composes the node graph with the safe loader, rejects duplicate keys,
bounds the expanded size, and returns plain Python data together with the
line and column of every value (and of every mapping key), so that pydantic
errors can be reported as ``FILE:LINE:COL field.path: ...``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ambdesign.errors import Problem, SpecError

#: Largest spec file read [bytes].
MAX_BYTES = 1_000_000
#: Largest number of nodes after alias expansion.
MAX_NODES = 100_000

Loc = tuple[str | int, ...]


@dataclass(frozen=True)
class Located:
    """Spec data with the position of every node.

    Attributes
    ----------
    data : Any
        Plain Python data (dicts, lists, str, int, float, bool, None).
    positions : dict
        ``path -> (line, column)`` of each value (1-based).
    key_positions : dict
        ``path -> (line, column)`` of each mapping key (1-based).
    file : str
        The file name used in messages.
    """

    data: Any
    positions: dict[Loc, tuple[int, int]]
    key_positions: dict[Loc, tuple[int, int]]
    file: str

    def where(self, loc: Loc, *, key: bool = False) -> tuple[int | None, int | None]:
        """Best known position of ``loc`` (falls back to the nearest parent)."""
        table = self.key_positions if key else self.positions
        probe = tuple(loc)
        while probe:
            if probe in table:
                return table[probe]
            if not key and probe in self.key_positions:
                return self.key_positions[probe]
            probe = probe[:-1]
        line, col = self.positions.get((), (1, 1))
        return line, col


class _Builder:
    def __init__(self, file: str) -> None:
        self.file = file
        self.count = 0
        self.positions: dict[Loc, tuple[int, int]] = {}
        self.key_positions: dict[Loc, tuple[int, int]] = {}
        self.problems: list[Problem] = []
        self.constructor = yaml.SafeLoader("")  # a constructor for scalars only

    def _pos(self, node: yaml.Node) -> tuple[int, int]:
        return node.start_mark.line + 1, node.start_mark.column + 1

    def _problem(self, node: yaml.Node, loc: Loc, msg: str) -> None:
        line, col = self._pos(node)
        self.problems.append(Problem(self.file, line, col, dotted(loc), msg))

    def build(self, node: yaml.Node, loc: Loc) -> Any:
        self.count += 1
        if self.count > MAX_NODES:
            raise SpecError(
                Problem(
                    self.file,
                    *self._pos(node),
                    dotted(loc),
                    f"expected at most {MAX_NODES:,} YAML nodes after alias expansion, "
                    "instead received more (an alias-expansion bomb?)",
                )
            )
        self.positions.setdefault(loc, self._pos(node))
        expected_tag = (
            "map"
            if isinstance(node, yaml.MappingNode)
            else "seq"
            if isinstance(node, yaml.SequenceNode)
            else None
        )
        if expected_tag and node.tag != f"tag:yaml.org,2002:{expected_tag}":
            self._problem(node, loc, f"expected plain YAML values, instead received the tag {node.tag!r}")
            return None
        if isinstance(node, yaml.MappingNode):
            self.constructor.flatten_mapping(node)  # merge keys (<<)
            out: dict[str, Any] = {}
            for knode, vnode in node.value:
                try:
                    key = self.constructor.construct_object(knode, deep=True)
                except ValueError:
                    key = None  # an unreadable key (a 5,000-digit integer) is not a text key
                if not isinstance(key, str):
                    self._problem(knode, loc, f"expected a text key, instead received {key!r}")
                    continue
                sub = (*loc, key)
                if key in out:
                    first = self.key_positions.get(sub)
                    at = f" (first at line {first[0]})" if first else ""
                    self._problem(knode, sub, f"expected each key once, instead received {key!r} again{at}")
                    continue
                self.key_positions[sub] = self._pos(knode)
                out[key] = self.build(vnode, sub)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.build(v, (*loc, i)) for i, v in enumerate(node.value)]
        try:
            return self.constructor.construct_object(node, deep=True)
        except ValueError as exc:  # e.g. an integer of more than 4,300 digits
            self._problem(
                node, loc, f"expected a plain YAML value, instead received one it cannot read ({exc})"
            )
            return None


def dotted(loc: Loc) -> str:
    """``("passive_bearings", 1, "stated")`` -> ``passive_bearings[1].stated``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def load_yaml_text(text: str, file: str) -> Located:
    """Parse YAML text into :class:`Located` data (raises :class:`SpecError`)."""
    if len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        raise SpecError(
            Problem(
                file,
                None,
                None,
                "",
                f"expected a spec of at most {MAX_BYTES:,} bytes, instead received {len(text):,} characters",
            )
        )
    try:
        # libyaml's composer when present (ten times faster); both give marked nodes
        root = yaml.compose(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        what = exc.problem or exc.context or "invalid YAML"
        raise SpecError(
            Problem(file, line, col, "", f"expected valid YAML, instead received: {what}")
        ) from None
    except yaml.YAMLError as exc:
        raise SpecError(
            Problem(file, None, None, "", f"expected valid YAML, instead received: {exc}")
        ) from None
    if root is None:
        raise SpecError(
            Problem(
                file,
                1,
                1,
                "",
                "expected a mapping of spec sections, instead received an empty file",
            )
        )
    builder = _Builder(file)
    try:
        data = builder.build(root, ())
    except yaml.constructor.ConstructorError as exc:
        mark = exc.problem_mark
        raise SpecError(
            Problem(
                file,
                mark.line + 1 if mark else None,
                mark.column + 1 if mark else None,
                "",
                f"expected plain YAML values, instead received: {exc.problem}",
            )
        ) from None
    except RecursionError:
        raise SpecError(
            Problem(
                file,
                None,
                None,
                "",
                "expected a spec of bounded depth, instead received a recursive or too deep document",
            )
        ) from None
    if builder.problems:
        raise SpecError(builder.problems)
    if not isinstance(data, dict):
        line, col = builder._pos(root)
        raise SpecError(
            Problem(
                file,
                line,
                col,
                "",
                f"expected a mapping of spec sections, instead received {type(data).__name__}",
            )
        )
    return Located(data, builder.positions, builder.key_positions, file)


def load_yaml_file(path: Path, *, display: str | None = None) -> Located:
    """Read and parse a spec file (a regular file of at most :data:`MAX_BYTES`, read bounded)."""
    from ambdesign.io import FileReadError, read_text_limited

    name = display or str(path)
    try:
        text = read_text_limited(path, limit=MAX_BYTES, what="spec file", name=name)
    except FileReadError as exc:
        raise SpecError(Problem(name, None, None, "", exc.reason)) from None
    return load_yaml_text(text, name)
