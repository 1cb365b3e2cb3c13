"""``ambdesign report`` (the design-review document) and ``ambdesign validate`` (the paper page)."""

from __future__ import annotations

from pathlib import Path

import typer

from ambdesign.cli.common import (
    SPEC_ARG,
    STATE,
    console,
    err_console,
    info,
    spec_label,
)


def register(app: typer.Typer) -> None:
    """Add ``report`` and ``validate`` to the app."""
    app.command("report")(report)
    app.command("validate")(validate)


def report(
    spec: Path = SPEC_ARG,
    *,
    output: Path = typer.Option(
        ..., "--output", "-o", metavar="DIR", help="Folder for report.html, report.md, figures/, check.json."
    ),
    frf: Path = typer.Option(None, "--frf", metavar="CSV", help="Measured plant FRF overriding the spec's."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing report in DIR."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress display (for CI)."),
    study: Path = typer.Option(
        None, "--study", metavar="STUDY.yaml",
        help="Add a design study's section (of SPEC when given, else of the study's own spec).",
    ),
) -> None:
    """Write the design report: self-contained HTML, Markdown with PNG figures, and check.json.

    Exit 0 when the verdict passes, 1 when an error gate fails, 2 on invalid input.
    """
    import datetime

    from ambdesign.cli.common import check_report_folder, load_design
    from ambdesign.report.build import build_report, write_report

    if quiet:
        STATE.quiet = True
    check_report_folder(output, force=force)
    design = load_design(spec, frf=frf)
    stamp = datetime.datetime.now(datetime.UTC).replace(microsecond=0).isoformat()
    stamp = stamp.replace("+00:00", "Z")
    label = spec_label(spec)
    study_result = None
    if study is not None:
        from ambdesign.cli.study import run_study

        study_result = run_study(study, spec=spec)
    if STATE.quiet:
        doc = build_report(design, spec_label=label, generated=stamp, study=study_result)
        written = write_report(doc, output, force=force)
    else:
        from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        with Progress(
            SpinnerColumn(),
            TextColumn("{task.description}"),
            TimeElapsedColumn(),
            console=err_console(),
            transient=True,
        ) as bar:
            task = bar.add_task("report", total=None)

            def step(label: str) -> None:
                bar.update(task, description=f"report: {label}")

            doc = build_report(design, spec_label=label, generated=stamp, progress=step, study=study_result)
            step("writing files")
            written = write_report(doc, output, force=force)
    for o in doc.omitted:
        info(f"left out: {o.title}: {o.reason}")
    info(
        f"wrote {written[0]} ({len(doc.sections)} sections, {len(doc.figures)} figures), "
        f"{written[1].name}, {written[2].name}"
    )
    verdict = "[bold green]PASS[/bold green]" if doc.passed else "[bold red]FAIL[/bold red]"
    if not STATE.quiet:
        from rich.markup import escape

        console().print(f"verdict: {verdict}  report: {escape(str(written[0]))}")
    raise typer.Exit(0 if doc.passed else 1)


def validate(
    output: str = typer.Option(
        None,
        "--output",
        "-o",
        metavar="FILE",
        help="Write the validation page as Markdown (e.g. docs/validation.md; '-' = stdout).",
    ),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing file."),
) -> None:
    """Compare every number of the paper ambdesign computes with the paper's.

    Prints the table; exit 1 when a row comes out otherwise than the page
    expects (a row that must agree differs, or a known difference vanished).
    """
    from rich.markup import escape
    from rich.table import Table

    from ambdesign.io import check_outputs, write_text
    from ambdesign.report.validation import render_markdown, validation_rows

    check_outputs(output, force=force)
    from ambdesign.cli.common import progress

    with progress("validate: every number of the paper"):
        rows = validation_rows()
    if output == "-":
        typer.echo(render_markdown(rows), nl=False)
    else:
        table = Table(title="ambdesign against Yeh (2015)", title_justify="left")
        for col, just in (
            ("#", "right"),
            ("quantity", "left"),
            ("paper", "right"),
            ("source", "left"),
            ("ambdesign", "right"),
            ("rel. diff.", "right"),
            ("status", "left"),
        ):
            table.add_column(col, justify=just, overflow="fold")  # type: ignore[arg-type]
        for i, r in enumerate(rows, 1):
            style = "green" if r.status == "agrees" else ("yellow" if r.status == "differs" else "dim")
            table.add_row(
                str(i),
                escape(r.quantity),
                escape(r.paper_text),
                escape(r.source),
                escape(r.value_text),
                escape(r.difference_text),
                f"[{style}]{r.status}[/{style}]" + ("" if r.as_expected else " [bold red]!"),
            )
        console().print(table)
        n_agree = sum(r.status == "agrees" for r in rows)
        n_differ = sum(r.status == "differs" for r in rows)
        console().print(f"{len(rows)} rows: {n_agree} agree, {n_differ} differ (each with its reason)")
        if output is not None:
            write_text(output, render_markdown(rows), force=force)
            info(f"wrote {output}")
    unexpected = [r for r in rows if not r.as_expected]
    for r in unexpected:
        err_console().print(
            f"[bold red]unexpected:[/bold red] {escape(r.quantity)}: {r.status}, expected {r.bounds_text}",
            soft_wrap=True,
        )
    raise typer.Exit(1 if unexpected else 0)
