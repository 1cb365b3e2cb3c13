"""Building the design report from a design, and writing it to a folder.

:func:`build_report` runs the check and every registered section
(:mod:`ambdesign.report.sections`) into a :class:`~ambdesign.report.document.Report`;
:func:`write_report` renders it (:mod:`ambdesign.report.html`,
:mod:`ambdesign.report.markdown`) and writes the files.

The report is deterministic for a given design and ambdesign version apart
from its ``generated`` timestamp, which the caller passes in.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from ambdesign.errors import DesignError
from ambdesign.report.document import Omit, Omitted, Report, Section
from ambdesign.report.sections import Context, SectionDef, missing_analysis, sections

if TYPE_CHECKING:

    from ambdesign.model import Design
    from ambdesign.study.aggregate import StudyResult


def build_report(
    design: Design,
    *,
    spec_label: str,
    generated: str,
    only: Iterable[str] | None = None,
    progress: Callable[[str], None] | None = None,
    study: StudyResult | None = None,
) -> Report:
    """Build the report of a design.

    Parameters
    ----------
    design : Design
    spec_label : str
        How the spec is named (as in ``ambdesign check``).
    generated : str
        Timestamp to print (the caller's clock; tests pass a fixed one).
    only : iterable of str, optional
        Build only these section ids (the rest are not mentioned).
    progress : callable, optional
        Called with a short label before each step (the CLI shows it).
    study : StudyResult, optional
        A finished design study (``ambdesign report --study``): adds its section last.

    Returns
    -------
    Report
    """
    from ambdesign import __version__
    from ambdesign.analyses import Results

    step = progress or (lambda _label: None)
    step("gates")
    results = Results(design)
    from ambdesign.gates.verdict import run_check

    outcome = run_check(design, spec_label=spec_label, results=results)  # check's verdict, shared results
    ctx = Context(design=design, results=results, outcome=outcome)
    wanted = None if only is None else set(only)
    built: list[Section] = []
    omitted: list[Omitted] = []
    for sid, sdef in sections().items():
        if wanted is not None and sid not in wanted:
            continue
        step(sdef.title)
        one = build_section(sdef, ctx)
        if isinstance(one, Section):
            built.append(one)
        else:
            omitted.append(one)
    if study is not None and (wanted is None or "study" in wanted):
        from ambdesign.report.study import study_section

        step("study")
        built.append(study_section(study))
    return Report(
        title=f"Design report: {design.name}",
        design_name=design.name,
        spec=spec_label,
        version=__version__,
        generated=generated,
        passed=outcome.passed,
        sections=tuple(built),
        omitted=tuple(omitted),
        check=outcome.to_dict(),
    )


def build_section(sdef: SectionDef, ctx: Context) -> Section | Omitted:
    """Build one section, or say why it is left out."""
    for name in sdef.analyses:
        why = missing_analysis(name)
        if why is not None:
            return Omitted(sdef.id, sdef.title, why + ".")
    ctx.section_id = sdef.id
    try:
        out = sdef.fn(ctx)
    except DesignError as exc:
        return Omitted(sdef.id, sdef.title, f"does not apply to this design: {exc}")
    finally:
        ctx.section_id = ""
    if isinstance(out, Omit):
        return Omitted(sdef.id, sdef.title, out.reason)
    return Section(
        id=sdef.id,
        title=sdef.title,
        blocks=tuple(b for b in out.blocks if b is not None),
        assumptions=out.assumptions,
        equations=out.equations,
        summary=out.summary,
    )


REPORT_FILES = ("report.html", "report.md", "check.json")


def write_report(report: Report, directory: str | Path, *, force: bool = False) -> list[Path]:
    """Write the HTML, the Markdown with its PNG figures and ``check.json`` into ``directory``.

    All or nothing (:class:`ambdesign.io.Staging`): the files are written into
    a temporary folder beside ``directory`` and renamed into place together,
    so an error, Ctrl-C or SIGTERM leaves no half report. The folder is
    created when missing. Nothing is written when a target exists and
    ``force`` is false (the whole set is checked first).

    Returns
    -------
    list of Path
        The files written, HTML first.
    """
    from ambdesign.io import Staging, dumps_json
    from ambdesign.report.html import render_html
    from ambdesign.report.markdown import render_markdown

    out = Path(directory)
    markdown, figures = render_markdown(report)
    names = [*REPORT_FILES, *figures]
    with Staging(out, names, force=force) as stage:
        stage.write_bytes("report.html", render_html(report).encode("utf-8"))
        stage.write_bytes("report.md", markdown.encode("utf-8"))
        stage.write_bytes("check.json", dumps_json(report.check).encode("utf-8"))
        for rel, png in figures.items():
            stage.write_bytes(rel, png)
        return stage.commit()
