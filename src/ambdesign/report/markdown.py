"""Render a :class:`~ambdesign.report.document.Report` as Markdown with PNG figures beside it.

The Markdown names its figures by relative path (``figures/<name>.png``);
:func:`render_markdown` returns the text and the figure files to write, and
the writer (:func:`ambdesign.report.build.write_report`) puts them in one folder
with the JSON of ``check``.
"""

from __future__ import annotations

from ambdesign.report.document import Block, Figure, Note, Paragraph, Report, Section, Table

FIGURE_FOLDER = "figures"
"""Folder of the PNG figures, relative to the Markdown file."""


def render_markdown(report: Report) -> tuple[str, dict[str, bytes]]:
    """Markdown text of the report and its figure files.

    Returns
    -------
    text : str
        The document (GitHub-flavoured Markdown: pipe tables).
    files : dict of str to bytes
        Relative path -> PNG bytes of every figure.
    """
    lines: list[str] = [
        f"# {_inline(report.title)}",
        "",
        f"- **Verdict: {'PASS' if report.passed else 'FAIL'}**",
        f"- Spec: {_code(report.spec)}",
        f"- ambdesign {report.version}, generated {report.generated}",
        "- The verdict as JSON: [check.json](check.json) (the document of `ambdesign check --json`).",
        "",
        "## Contents",
        "",
    ]
    for i, s in enumerate(report.sections, 1):
        summary = f" — {s.summary}" if s.summary else ""
        lines.append(f"{i}. [{_inline(s.title)}](#{_anchor(s.title)}){_inline(summary)}")
    lines.append("")
    if report.omitted:
        lines.append("Sections left out:")
        lines.append("")
        lines.extend(f"- **{_inline(o.title)}**: {_inline(o.reason)}" for o in report.omitted)
        lines.append("")
    files: dict[str, bytes] = {}
    for s in report.sections:
        lines.extend(_section(s, files))
    return "\n".join(lines).rstrip() + "\n", files


def _section(s: Section, files: dict[str, bytes]) -> list[str]:
    out = [f"## {_inline(s.title)}", ""]
    if s.summary:
        out += [f"*{_inline(s.summary)}*", ""]
    for b in s.blocks:
        out += _block(b, files)
    if s.assumptions:
        out += ["**Assumptions**", ""]
        out += [f"- {_inline(a)}" for a in s.assumptions]
        out.append("")
    if s.equations:
        out += ["**Equations and sources**", ""]
        out += [f"- {_inline(e)}" for e in s.equations]
        out.append("")
    return out


def _block(b: Block, files: dict[str, bytes]) -> list[str]:
    if isinstance(b, Paragraph):
        return [_inline(b.text), ""]
    if isinstance(b, Note):
        tag = "Warning" if b.level == "warning" else "Note"
        return [f"> **{tag}:** {_inline(b.text)}", ""]
    if isinstance(b, Table):
        return _table(b)
    if isinstance(b, Figure):
        path = f"{FIGURE_FOLDER}/{b.name}.png"
        files[path] = b.png
        return [f"![{_inline(b.caption)}]({path})", "", f"*Figure: {_inline(b.caption)}*", ""]
    raise TypeError(f"expected a report block, instead received {b!r}")


def _table(t: Table) -> list[str]:
    out = []
    if t.caption:
        out += [f"**{_inline(t.caption)}**", ""]
    out.append("| " + " | ".join(_cell(c) for c in t.columns) + " |")
    out.append("|" + "|".join("---:" if n else "---" for n in t.numeric) + "|")
    out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in t.rows]
    out.append("")
    return out


def _cell(text: str) -> str:
    return _inline(text).replace("|", "\\|").replace("\n", " ")


#: characters of spec text that Markdown would read as markup: ``<`` and ``&`` start raw HTML
#: (``<script>``) and entities, ``[`` ``]`` links (``[x](javascript:...)``), a backtick code
#: and a star emphasis (GFM leaves intraword underscores, k_r, alone)
_MARKUP = str.maketrans({"&": "&amp;", "<": "&lt;", ">": "&gt;", "[": "\\[", "]": "\\]",
                         "`": "\\`", "*": "\\*", "\\": "\\\\"})


def _inline(text: str) -> str:
    """Text as Markdown shows it literally: no raw HTML, link or emphasis from spec text."""
    return text.translate(_MARKUP)


def _code(text: str) -> str:
    """Text in a code span (HTML is not read there); its own backticks cannot close it."""
    return "`` " + text.replace("`", "'") + " ``"


def _anchor(title: str) -> str:
    """GitHub's heading anchor: lower case, punctuation dropped, spaces to dashes."""
    keep = "".join(c for c in title.lower() if c.isalnum() or c in " -_")
    return keep.replace(" ", "-")
