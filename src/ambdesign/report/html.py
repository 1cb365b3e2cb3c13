"""Render a :class:`~ambdesign.report.document.Report` as one self-contained HTML file.

Figures are embedded as base64 PNG and the style sheet is inline, so the file
opens offline and can be mailed as is. ``@media print`` rules give one
section per printed page group, keep figures and tables whole and drop the
screen-only decoration.
"""

from __future__ import annotations

import base64
from html import escape

from ambdesign.report.document import Block, Figure, Note, Paragraph, Report, Section, Table

CSS = """
:root { --ink: #1b1f24; --muted: #57606a; --line: #d0d7de; --pass: #1a7f37; --fail: #cf222e;
        --warn: #9a6700; --bg-note: #f6f8fa; --bg-warn: #fff8c5; --accent: #0072B2; }
* { box-sizing: border-box; }
html { font-size: 15px; }
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: var(--ink);
       line-height: 1.45; margin: 0; background: #fff; }
main { max-width: 1020px; margin: 0 auto; padding: 24px 32px 64px; }
header.report { border-bottom: 3px solid var(--accent); padding-bottom: 12px; margin-bottom: 18px; }
h1 { font-size: 1.75rem; margin: 0 0 8px; }
h2 { font-size: 1.35rem; margin: 36px 0 8px; padding-top: 8px; border-top: 1px solid var(--line); }
h3 { font-size: 1.0rem; margin: 16px 0 6px; }
p.meta { color: var(--muted); margin: 2px 0; font-size: 0.9rem; }
.badge { display: inline-block; padding: 2px 12px; border-radius: 4px; color: #fff; font-weight: bold;
         letter-spacing: 0.05em; }
.badge.pass { background: var(--pass); } .badge.fail { background: var(--fail); }
p.summary { color: var(--muted); font-style: italic; margin-top: 0; }
nav.toc ol { padding-left: 22px; margin: 6px 0; }
nav.toc li { margin: 2px 0; }
span.gist { color: var(--muted); font-size: 0.88rem; }
nav.toc a { color: var(--accent); text-decoration: none; }
table { border-collapse: collapse; margin: 6px 0 14px; font-size: 0.86rem; width: 100%; }
table.kv { width: auto; min-width: 48%; max-width: 100%; display: inline-table; margin-right: 1.5%;
           vertical-align: top; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: 4px 0; font-size: 0.9rem; }
th, td { border: 1px solid var(--line); padding: 3px 7px; vertical-align: top; }
th { background: #f0f3f6; text-align: left; }
td.num, th.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
td.pass { color: var(--pass); font-weight: bold; } td.fail { color: var(--fail); font-weight: bold; }
td.warn { color: var(--warn); font-weight: bold; }
td.tok { white-space: nowrap; }
th.prose { width: 45%; }
figure { margin: 10px 0 18px; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); }
figcaption { font-size: 0.85rem; color: var(--muted); margin-top: 4px; text-align: left; }
div.note { background: var(--bg-note); border-left: 4px solid var(--accent); padding: 6px 10px;
           margin: 8px 0; font-size: 0.9rem; }
div.note.warning { background: var(--bg-warn); border-left-color: var(--warn); }
div.basis { display: grid; grid-template-columns: 1fr 1fr; gap: 18px; font-size: 0.86rem; }
div.basis ul { margin: 4px 0; padding-left: 18px; }
ul.omitted li { color: var(--muted); }
footer { margin-top: 40px; color: var(--muted); font-size: 0.8rem; border-top: 1px solid var(--line);
         padding-top: 8px; }
@page { size: A4; margin: 14mm 12mm; }
@media print {
  html { font-size: 10.5pt; }
  main { max-width: none; padding: 0; }
  nav.toc a { color: var(--ink); }
  section.report { break-before: page; }
  section.report.first { break-before: auto; }
  h2 { border-top: none; margin-top: 0; }
  h2, h3, caption { break-after: avoid; }
  figure, div.note, div.basis, tr { break-inside: avoid; }
  table.kv { break-inside: avoid; }
  thead { display: table-header-group; }
  table { font-size: 7.5pt; }
  td.tok { white-space: normal; }
  th, td { padding: 2px 4px; }
  figure img { border: none; max-height: 120mm; width: auto; }
  .badge { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  th { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
}
"""


def render_html(report: Report) -> str:
    """The report as one self-contained HTML document (UTF-8 text)."""
    verdict = "PASS" if report.passed else "FAIL"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f'<meta name="generator" content="ambdesign {escape(report.version)}">',
        f"<title>{escape(report.title)}</title>",
        f"<style>{CSS}</style>",
        "</head>",
        "<body>",
        "<main>",
        '<header class="report">',
        f"<h1>{escape(report.title)}</h1>",
        f'<p class="meta"><span class="badge {verdict.lower()}">{verdict}</span> '
        f"&nbsp;spec <code>{escape(report.spec)}</code></p>",
        f'<p class="meta">ambdesign {escape(report.version)} &middot; generated '
        f"{escape(report.generated)} &middot; the verdict as JSON: check.json beside this file</p>",
        "</header>",
        '<nav class="toc"><h3>Contents</h3><ol>',
    ]
    parts += [
        f'<li><a href="#{escape(s.id)}">{escape(s.title)}</a>'
        + (f' <span class="gist">— {escape(s.summary)}</span>' if s.summary else "")
        + "</li>"
        for s in report.sections
    ]
    parts.append("</ol>")
    if report.omitted:
        parts.append('<h3>Sections left out</h3><ul class="omitted">')
        parts += [f"<li><b>{escape(o.title)}</b>: {escape(o.reason)}</li>" for o in report.omitted]
        parts.append("</ul>")
    parts.append("</nav>")
    for i, s in enumerate(report.sections):
        parts.append(_section(s, first=i == 0))
    parts += [
        "<footer>Generated by ambdesign. Numbers are SI inside and shown in display units; "
        "every formula is cited in its section and in the code's docstrings.</footer>",
        "</main>",
        "</body>",
        "</html>",
    ]
    return "\n".join(parts) + "\n"


def _section(s: Section, *, first: bool) -> str:
    cls = "report first" if first else "report"
    out = [f'<section class="{cls}" id="{escape(s.id)}">', f"<h2>{escape(s.title)}</h2>"]
    if s.summary:
        out.append(f'<p class="summary">{escape(s.summary)}</p>')
    out += [_block(b) for b in s.blocks]
    if s.assumptions or s.equations:
        out.append('<div class="basis">')
        if s.assumptions:
            out.append("<div><h3>Assumptions</h3><ul>")
            out += [f"<li>{escape(a)}</li>" for a in s.assumptions]
            out.append("</ul></div>")
        if s.equations:
            out.append("<div><h3>Equations and sources</h3><ul>")
            out += [f"<li>{escape(e)}</li>" for e in s.equations]
            out.append("</ul></div>")
        out.append("</div>")
    out.append("</section>")
    return "\n".join(out)


def _block(b: Block) -> str:
    if isinstance(b, Paragraph):
        return f"<p>{escape(b.text)}</p>"
    if isinstance(b, Note):
        label = "Warning" if b.level == "warning" else "Note"
        return f'<div class="note {b.level}"><b>{label}:</b> {escape(b.text)}</div>'
    if isinstance(b, Table):
        return _table(b)
    if isinstance(b, Figure):
        data = base64.b64encode(b.png).decode("ascii")
        size = f' width="{b.width}" height="{b.height}"' if b.width and b.height else ""
        return (
            f'<figure id="fig-{escape(b.name)}"><img alt="{escape(b.caption)}"{size} '
            f'src="data:image/png;base64,{data}">'
            f"<figcaption>{escape(b.caption)}</figcaption></figure>"
        )
    raise TypeError(f"expected a report block, instead received {b!r}")


_STATUS_CLASS = {"pass": "pass", "FAIL": "fail", "warn": "warn"}


def _is_token(cell: str) -> bool:
    """An identifier-like cell (a gate id) that must not wrap."""
    return 0 < len(cell) <= 40 and " " not in cell


def _table(t: Table) -> str:
    # two-column (quantity, value) tables sit side by side instead of spanning the page
    out = ['<table class="kv">' if len(t.columns) == 2 else "<table>"]
    if t.caption:
        out.append(f"<caption>{escape(t.caption)}</caption>")
    # prose columns (explanations, reasons) get the room; numbers and ids stay on one line
    prose = [not n and max((len(row[k]) for row in t.rows), default=0) > 60 for k, n in enumerate(t.numeric)]
    head = "".join(
        f'<th class="num">{escape(c)}</th>'
        if n
        else (f'<th class="prose">{escape(c)}</th>' if w else f"<th>{escape(c)}</th>")
        for c, n, w in zip(t.columns, t.numeric, prose, strict=True)
    )
    out.append(f"<thead><tr>{head}</tr></thead><tbody>")
    for row in t.rows:
        cells = []
        for c, n in zip(row, t.numeric, strict=True):
            cls = "num" if n else _STATUS_CLASS.get(c, "tok" if _is_token(c) else "")
            attr = f' class="{cls}"' if cls else ""
            cells.append(f"<td{attr}>{escape(c)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)
