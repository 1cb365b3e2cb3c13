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
from ambdesign.io import excerpt
from ambdesign.limits import MAX_FILE_BYTES as MAX_BYTES
from ambdesign.limits import MAX_KEY_CHARS, MAX_NODES, unsafe_character

__all__ = ["MAX_BYTES", "MAX_KEY_CHARS", "MAX_NODES", "Loc", "Located", "dotted", "load_yaml_file",
           "load_yaml_text"]

_MERGE = "tag:yaml.org,2002:merge"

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

    def _tick(self, node: yaml.Node, loc: Loc) -> None:
        """Count one node (a key, a value, an alias re-visit or a merged key) against the limit."""
        self.count += 1
        if self.count > MAX_NODES:
            raise SpecError(
                Problem(
                    self.file,
                    *self._pos(node),
                    dotted(loc),
                    f"expected at most {MAX_NODES:,} YAML nodes (keys, values, aliases and merged keys "
                    "counted), instead received more (an alias or merge-key expansion bomb?)",
                )
            )

    def _pairs(self, node: yaml.MappingNode, loc: Loc) -> list[tuple[yaml.Node, yaml.Node, bool]]:
        """The key-value nodes of a mapping with its merge keys (``<<``) expanded, each counted.

        ``(key, value, merged)``: the mapping's own pairs first, then those of its merge sources
        in order (a mapping, or a list of mappings of which the first wins). PyYAML's own
        ``flatten_mapping`` is not used: before 6.0.4 it copies a repeated source every time
        (an exponential merge-key bomb), and here every merged key counts toward the node limit.
        """
        own: list[tuple[yaml.Node, yaml.Node, bool]] = []
        merged: list[tuple[yaml.Node, yaml.Node, bool]] = []
        for knode, vnode in node.value:
            self._tick(knode, loc)
            if knode.tag != _MERGE:
                own.append((knode, vnode, False))
                continue
            sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
            for src in sources:
                if not isinstance(src, yaml.MappingNode):
                    self._problem(src, loc, "expected a mapping (or a list of mappings) to merge with <<, "
                                  f"instead received {_node_kind(src)}")
                    continue
                merged.extend((k, v, True) for k, v, _ in self._pairs(src, loc))
        return own + merged

    def _text(self, node: yaml.Node, loc: Loc, value: str) -> bool:
        """Whether a string is printable text (no control character, no bidirectional override)."""
        bad = unsafe_character(value)
        if bad is None:
            return True
        self._problem(
            node, loc, f"expected text without control characters, instead received {excerpt(value)} "
            f"(with {bad!r})"
        )
        return False

    def build(self, node: yaml.Node, loc: Loc) -> Any:
        self._tick(node, loc)
        self.positions.setdefault(loc, self._pos(node))
        expected_tag = (
            "map"
            if isinstance(node, yaml.MappingNode)
            else "seq"
            if isinstance(node, yaml.SequenceNode)
            else None
        )
        if expected_tag and node.tag != f"tag:yaml.org,2002:{expected_tag}":
            self._problem(
                node, loc, f"expected plain YAML values, instead received the tag {excerpt(node.tag)}"
            )
            return None
        if isinstance(node, yaml.MappingNode):
            out: dict[str, Any] = {}
            for knode, vnode, merged in self._pairs(node, loc):
                if not isinstance(knode, yaml.ScalarNode):
                    # never constructed: a complex key can hold a whole bomb (``? &a [...]``)
                    self._problem(knode, loc, f"expected a text key, instead received {_node_kind(knode)}")
                    continue
                try:
                    key = self.constructor.construct_object(knode, deep=True)
                except ValueError:
                    key = None  # an unreadable key (a 5,000-digit integer) is not a text key
                if not isinstance(key, str):
                    self._problem(knode, loc, f"expected a text key, instead received {_shown(key)}")
                    continue
                if len(key) > MAX_KEY_CHARS:
                    self._problem(
                        knode, loc, f"expected a key of at most {MAX_KEY_CHARS} characters, instead "
                        f"received {excerpt(key)}"
                    )
                    continue
                if not self._text(knode, loc, key):
                    continue
                sub = (*loc, key)
                if key in out:
                    if merged:
                        continue  # a merged key never overrides the mapping's own (or an earlier source's)
                    first = self.key_positions.get(sub)
                    at = f" (first at line {first[0]})" if first else ""
                    self._problem(
                        knode, sub, f"expected each key once, instead received {excerpt(key)} again{at}"
                    )
                    continue
                self.key_positions[sub] = self._pos(knode)
                out[key] = self.build(vnode, sub)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.build(v, (*loc, i)) for i, v in enumerate(node.value)]
        try:
            value = self.constructor.construct_object(node, deep=True)
        except ValueError as exc:  # e.g. an integer of more than 4,300 digits
            self._problem(
                node, loc, f"expected a plain YAML value, instead received one it cannot read ({exc})"
            )
            return None
        if isinstance(value, str) and not self._text(node, loc, value):
            return None
        return value


def _node_kind(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    return f"the value {excerpt(str(node.value))}"


def _shown(value: Any) -> str:
    """A constructed scalar in a message: short and escaped (a key may be a 4,000-digit integer)."""
    text = value if isinstance(value, str) else repr(value)
    return excerpt(text) if isinstance(value, str) else text[:40] + ("..." if len(text) > 40 else "")


def printable_cut(text: str, limit: int = 120) -> str:
    """A parser's own message, cut and with control characters escaped (it may quote the file)."""
    cut = text[:limit] + ("..." if len(text) > limit else "")
    return cut.encode("unicode_escape").decode("ascii") if unsafe_character(cut) else cut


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
        what = printable_cut(exc.problem or exc.context or "invalid YAML")
        raise SpecError(
            Problem(file, line, col, "", f"expected valid YAML, instead received: {what}")
        ) from None
    except yaml.YAMLError as exc:
        raise SpecError(
            Problem(file, None, None, "", f"expected valid YAML, instead received: {printable_cut(str(exc))}")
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
                f"expected plain YAML values, instead received: {printable_cut(str(exc.problem))}",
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


def load_yaml_file(
    path: Path, *, display: str | None = None, allow_outside: bool = False, what: str = "spec file"
) -> Located:
    """Read and parse a spec or study file: a regular file of at most :data:`MAX_BYTES`, read bounded.

    A symbolic link is followed only when its target lies inside the folder the path names
    (``specs/fan.yaml`` -> ``specs/``), unless ``allow_outside`` (``--allow-data-outside``): a
    committed ``spec.yaml`` linking to ``/etc/shadow`` or a secrets file is refused unread.
    """
    from ambdesign.io import FileReadError, read_text_limited

    name = display or str(path)
    reason = confinement(Path(path), what=what, allow_outside=allow_outside)
    if reason is not None:
        raise SpecError(Problem(name, None, None, "", reason))
    try:
        text = read_text_limited(path, limit=MAX_BYTES, what=what, name=name)
    except FileReadError as exc:
        raise SpecError(Problem(name, None, None, "", exc.reason)) from None
    return load_yaml_text(text, name)


def confinement(path: Path, *, what: str, allow_outside: bool) -> str | None:
    """Why ``path`` may not be read as an input file (None: it may).

    A symbolic link whose target (every link resolved) lies outside the folder holding the link
    is refused unless ``allow_outside``; the type of what it reaches is checked on reading.
    """
    import os
    import stat

    try:
        st = os.lstat(path)
    except (OSError, ValueError):
        return None  # missing or unusable: the reader says so
    if not stat.S_ISLNK(st.st_mode) or allow_outside:
        return None
    from ambdesign.io import inside

    folder = Path(os.path.abspath(path)).parent
    if inside(path, folder):
        return None
    return (
        f"expected a {what} inside its folder, instead received a symbolic link that resolves outside "
        "it (not read; pass --allow-data-outside to follow it)"
    )
