"""The chosen design written into the spec's own text: the changed values replaced where they stand.

``--out`` writes the original spec text with only the changed values
replaced in place, in a block mapping or inside a flow mapping
(``rotor_stack: {count: 4, ...}``), each changed line ending with
``# ambdesign design: <field> was <old>; <how>`` (an old comment on that line
described the old value and is replaced). A problem override the spec lacks
is added with the sections it needs: a line of its own before the first key
of a block mapping, ``, key: value`` before the closing brace of a flow
mapping, commented ``added``. Numbers are written in the unit the spec used
when that reads back to the very same float, else in SI with every digit
(``repr``), so ``check`` on the written spec evaluates exactly the design the
optimiser evaluated.

:func:`check_writable` runs the same edits on every variable when the
problem is loaded, so a spec the editor cannot write into is refused (exit
2, located in the problem file) before any candidate is evaluated.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

from ambdesign.errors import AmbDesignError
from ambdesign.spec.yamlload import Loc

if TYPE_CHECKING:
    from ambdesign.design.schema import Problem, Variable

#: (start, end, new text, note): the text ``[start, end)`` replaced (an insertion when start == end)
Edit = tuple[int, int, str, str]
#: (line index, lines): whole lines inserted before that line
Insert = tuple[int, str]

_PART = re.compile(r"^([^\[\]]+)((?:\[\d+\])*)$")  # spec.variants.set_path's reading of a path part


class UnwritableError(AmbDesignError):
    """A value ``--out`` cannot write into the spec's text.

    Attributes
    ----------
    override : str or None
        The problem override's path, when it is one.
    variable : str or None
        The variable's path, when it is one.
    """

    def __init__(self, message: str, *, override: str | None = None, variable: str | None = None) -> None:
        super().__init__(message)
        self.override = override
        self.variable = variable


def format_value(v: Variable, value: float, original: Any) -> str:
    """``value`` [SI] as spec text, in the original's unit when that reads back exactly."""
    from ambdesign.units import to_si

    if v.kind == "integer":
        return str(int(value))
    kind = v.kind
    unit = ""
    if isinstance(original, str):
        parts = original.strip().split(None, 1)
        unit = parts[1] if len(parts) == 2 else ""
    if unit:
        try:
            factor = to_si(f"1 {unit}", kind)
        except ValueError:
            factor = 0.0
        if factor > 0:
            for digits in range(6, 18):
                text = f"{value / factor:.{digits}g} {unit}"
                if to_si(text, kind) == value:
                    return text
    si = "" if v.unit == "" else f" {v.unit}"
    for digits in range(6, 18):
        text = f"{value:.{digits}g}{si}"
        if to_si(text, kind) == value:
            return text
    return f"{value!r}{si}"


def _compose(text: str) -> Any:
    import yaml

    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:  # the spec was read already: cannot happen for a valid one
        raise AmbDesignError(
            f"expected the spec's YAML to parse again, instead received {exc}"
        ) from None


def _child(node: Any, part: str | int) -> Any:
    import yaml

    if isinstance(node, yaml.MappingNode) and isinstance(part, str):
        return next((v for k, v in node.value if k.value == part), None)
    if isinstance(node, yaml.SequenceNode) and isinstance(part, int):
        return node.value[part] if 0 <= part < len(node.value) else None
    return None


def _node_at(root: Any, loc: Loc) -> Any:
    node = root
    for part in loc:
        node = _child(node, part)
        if node is None:
            return None
    return node


def override_loc(path: str, data: Any) -> Loc:
    """The location an override's dotted path sets (:func:`ambdesign.spec.variants.set_path`'s reading:
    a passive bearing's name first, ``name[i]`` list items by index)."""
    parts = path.split(".")
    loc: list[str | int] = []
    names = [b.get("name") for b in data.get("passive_bearings") or [] if isinstance(b, dict)]
    if parts[0] in names and parts[0] not in data:
        loc = ["passive_bearings", names.index(parts[0])]
        parts = parts[1:]
    for part in parts:
        m = _PART.match(part)
        if m is None:
            raise ValueError(f"expected a field name or name[i], instead received {part!r} in {path!r}")
        loc.append(m.group(1))
        loc.extend(int(k) for k in re.findall(r"\d+", m.group(2)))
    return tuple(loc)


def _flow_text(written: str) -> str:
    """``written`` as a flow-context scalar: double-quoted when it holds a flow indicator."""
    import json

    if any(c in written for c in ",[]{}#") or ": " in written or written != written.strip():
        return json.dumps(written)
    return written


def _place(
    root: Any, loc: Loc, written: str, note: str, *, path: str, label: str
) -> tuple[list[Edit], list[Insert]]:
    """The edit that puts ``written`` at ``loc``: in place, or added with the sections it needs.

    Raises
    ------
    UnwritableError
        Where no edit can put it (a list item missing, a section that is a list or a value).
    """
    import yaml

    node = _node_at(root, loc)
    if isinstance(node, yaml.ScalarNode):
        if node.value == written:
            return [], []
        return [
            (node.start_mark.index, node.end_mark.index, written, f"{loc[-1]} was {node.value}; {note}")
        ], []
    if node is not None:
        raise UnwritableError(
            f"expected a value to replace at {path} in {label}, instead received a "
            f"{'list' if isinstance(node, yaml.SequenceNode) else 'section'} "
            "(write the value in the spec itself)",
            override=path,
        )
    parent, depth = root, 0
    while depth < len(loc) - 1 and _child(parent, loc[depth]) is not None:
        parent, depth = _child(parent, loc[depth]), depth + 1
    missing = loc[depth:]
    keys = [k for k in missing if isinstance(k, str)]
    if not isinstance(parent, yaml.MappingNode) or len(keys) != len(missing):
        raise UnwritableError(
            f"expected the section of {path} as a mapping in {label}, instead received "
            f"{'a missing list item' if len(keys) != len(missing) else 'a value'} "
            "(write it in the spec itself)",
            override=path,
        )
    added = f"added {'.'.join(keys)}; {note}"
    if parent.flow_style:
        value = _flow_text(written)
        for key in reversed(keys[1:]):
            value = f"{{{key}: {value}}}"
        entry = f"{keys[0]}: {value}"
        if parent.value:
            at = parent.value[-1][1].end_mark.index
            return [(at, at, f", {entry}", added)], []
        at = parent.start_mark.index + 1  # just inside the empty {}
        return [(at, at, entry, added)], []
    first_key, first_value = parent.value[0]
    col = first_key.start_mark.column
    line = first_key.start_mark.line
    if _dash_before(root, first_key):
        # the first key shares its line with a list item's dash: add after it (a one-line value only)
        if not isinstance(first_value, yaml.ScalarNode) or first_value.end_mark.line != line:
            raise UnwritableError(
                f"expected a spec line to add {path} after in {label}, instead received a list item "
                "whose first value spans lines (write it in the spec itself)",
                override=path,
            )
        line += 1
    lines = [f"{' ' * (col + 2 * d)}{key}:" for d, key in enumerate(keys[:-1])]
    lines.append(f"{' ' * (col + 2 * (len(keys) - 1))}{keys[-1]}: {written}  # ambdesign design: {added}")
    return [], [(line, "\n".join(lines))]


def _dash_before(root: Any, key: Any) -> bool:
    """Whether a block sequence's dash stands before ``key`` on its line."""
    buf = key.start_mark.buffer
    if buf is None:
        return False
    start = buf.rfind("\n", 0, key.start_mark.pointer) + 1
    return "-" in buf[start : key.start_mark.pointer]


def edited_spec(problem: Problem, values: np.ndarray, how: str) -> str:
    """The spec's text with the candidate's ``values`` (shape (v,), SI) and the overrides in place.

    A value equal to the spec's is left as it is (module docstring for the rest).

    Raises
    ------
    UnwritableError
        A value no edit can put in the spec's text (:func:`check_writable` finds it first).
    """
    import yaml

    from ambdesign.spec.yamlload import load_yaml_text
    from ambdesign.units import to_si

    text = problem.spec_text
    root = _compose(text)
    original = load_yaml_text(text, problem.spec_label).data
    data = problem.study.spec_data.data
    edits: list[Edit] = []
    inserts: list[Insert] = []
    variables = {v.loc for v in problem.variables}
    for path, written in problem.overrides:
        try:
            loc = override_loc(path, data)
        except ValueError as exc:
            raise UnwritableError(str(exc), override=path) from None
        if loc in variables:
            continue  # a variable: written below
        e, i = _place(root, loc, written, f"override in {problem.file}", path=path, label=problem.spec_label)
        edits += e
        inserts += i
    for j, v in enumerate(problem.variables):
        node = _node_at(root, v.loc)
        if isinstance(node, yaml.ScalarNode):
            old = _value_at(original, v.loc)
            same = float(old) == values[j] if v.kind == "integer" else to_si(old, v.kind) == values[j]
            if same:
                continue
            new = format_value(v, float(values[j]), old)
            edits.append(
                (node.start_mark.index, node.end_mark.index, new, f"{v.loc[-1]} was {node.value}; {how}")
            )
            continue
        # a field an override adds: written with the override's unit, where the override would go
        new = format_value(v, float(values[j]), _value_at(data, v.loc))
        try:
            e, i = _place(root, v.loc, new, how, path=v.path, label=problem.spec_label)
        except UnwritableError as exc:
            raise UnwritableError(str(exc), variable=v.path) from None
        edits += e
        inserts += i
    return _apply(text, edits, inserts)


def check_writable(problem: Problem) -> None:
    """Write every variable (each moved off the spec's value) and override once, as ``--out`` would.

    Raises
    ------
    UnwritableError
        The first value that cannot be written, naming the override or the variable.
    """
    moved = np.array(
        [
            v.nominal + 1.0 if v.kind == "integer" else (v.high if v.high != v.nominal else v.low)
            for v in problem.variables
        ]
    )
    for j, v in enumerate(problem.variables):
        if moved[j] == v.nominal:  # a fixed field (a tie's reference) or a range ending on the nominal
            moved[j] = v.nominal * 2.0 + 1.0
    edited_spec(problem, moved, "checked")


def writable_problems(problem: Problem, paths: list[str]) -> list[tuple[Loc, str]]:
    """:func:`check_writable` as located problems of the problem file (``paths``: its variables' paths)."""
    try:
        check_writable(problem)
    except UnwritableError as exc:
        # the chosen design is always written (check verifies it), with or without --out
        msg = f"{exc} (the chosen design is written into the spec's text)"
        if exc.variable is not None and exc.variable in paths:
            return [(("variables", paths.index(exc.variable), "path"), msg)]
        return [(("overrides", exc.override) if exc.override is not None else ("spec",), msg)]
    except (AmbDesignError, ValueError) as exc:  # a value format_value cannot write back
        return [(("spec",), f"expected a spec the chosen design can be written into, instead received {exc}")]
    return []


def _value_at(data: Any, loc: Loc) -> Any:
    node = data
    for part in loc:
        node = node[part]
    return node


def _apply(text: str, edits: list[Edit], inserts: list[Insert]) -> str:
    lines = text.splitlines(keepends=True)
    starts = np.cumsum([0, *[len(x) for x in lines]])
    by_line: dict[int, list[Edit]] = {}
    for e in edits:
        line = int(np.searchsorted(starts, e[0], side="right") - 1)
        by_line.setdefault(line, []).append(e)
    for line, es in by_line.items():
        body = lines[line]
        end = "\n" if body.endswith("\n") else ""
        body = body[: len(body) - len(end)]
        base = int(starts[line])
        last = max(e[1] for e in es) - base
        head = body
        for s, t, new, _ in sorted(es, reverse=True):
            head = head[: s - base] + new + head[t - base :]
            last += len(new) - (t - s) if s - base < last else 0
        # the old comment (after the last edited value) described the old value: replaced
        rest_at = _comment_at(head, last)
        code = head if rest_at is None else head[:rest_at].rstrip()
        notes = "; ".join(n for *_, n in sorted(es))
        lines[line] = f"{code}  # ambdesign design: {notes}{end}"
    for line, new in sorted(inserts, reverse=True):
        lines.insert(line, new + "\n")
    return "".join(lines)


def _comment_at(line: str, after: int) -> int | None:
    """Index of a ``#`` comment on ``line`` after column ``after`` (outside quotes), else None."""
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
            continue
        if i >= after and ch in "'\"":
            quote = ch
        elif ch == "#" and i >= after and (i == 0 or line[i - 1] in " \t"):
            return i
    return None
