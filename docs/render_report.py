"""Render the design report in headless Chromium and screenshot it: the rendering check.

Usage::

    python docs/render_report.py [REPORT_DIR] [--out SHOTS_DIR] [--spec SPEC]

Without REPORT_DIR the bundled fan's report is generated into a temporary
folder first (``ambdesign report -o ...``). The script writes, into SHOTS_DIR
(default: REPORT_DIR/screenshots):

- ``top.png``: the first screen (title, verdict, contents), 1280 x 1600;
- ``full.png``: the whole page, 1280 pixels wide and as tall as the document;
- ``report.pdf``: the print rendering (A4, the ``@media print`` rules).

It checks what a reader would: Chromium exits 0, each output exists and is
not blank, and the PDF has at least as many pages as the report has
sections. It runs offline (the HTML is self-contained; networking features
of Chromium are switched off). Requires Debian's ``chromium`` on PATH
(``apt-get install -y chromium``). Exit 0 when every check passes.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

WIDTH = 1280
TOP_HEIGHT = 1600
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
)


def chromium() -> str | None:
    """Path of a Chromium executable on PATH, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def run_chromium(exe: str, url: str, *extra: str, timeout: float = 120.0) -> None:
    """Run headless Chromium once on ``url`` with a throw-away profile."""
    with tempfile.TemporaryDirectory(prefix="ambdesign-chromium-") as profile:
        cmd = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *extra, url]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False, env=_env())
    if proc.returncode != 0:
        raise RuntimeError(f"chromium exited {proc.returncode}: expected 0\n{proc.stderr[-2000:]}")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("HOME", tempfile.gettempdir())
    return env


def page_height(html: Path) -> int:
    """A generous estimate of the rendered height [px] of the report at WIDTH.

    Headless Chromium screenshots a fixed window; the page's height is
    estimated from its figures (their pixel heights, scaled to the column)
    and its text and table rows.
    """
    text = html.read_text(encoding="utf-8")
    column = 956.0  # content width at 1280 px (max-width 1020 minus padding)
    height = 400.0
    for w, h in re.findall(r'<img [^>]*width="(\d+)" height="(\d+)"', text):
        height += float(h) * min(1.0, column / float(w)) + 60.0
    height += 30.0 * text.count("<tr>") + 26.0 * text.count("<li>") + 40.0 * text.count("<p>")
    height += 90.0 * text.count("<h2>") + 60.0 * text.count("<caption>")
    return int(height)


def not_blank(png: Path) -> bool:
    """True when the PNG has more than one colour (a real rendering, not a white sheet)."""
    import matplotlib.image as mpimg
    import numpy as np

    img = mpimg.imread(png)
    return bool(np.ptp(img[..., :3]) > 0.1)


def pdf_pages(pdf: Path) -> int:
    """Number of pages of a PDF (counting its page objects)."""
    return len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes()))


def render(report_dir: Path, out: Path) -> list[str]:
    """Screenshot and print the report in ``report_dir``; return the problems found."""
    exe = chromium()
    if exe is None:
        return ["chromium not found on PATH: expected Debian's chromium package"]
    html = (report_dir / "report.html").resolve()
    if not html.exists():
        return [f"{html} does not exist: expected a report folder"]
    out.mkdir(parents=True, exist_ok=True)
    url = html.as_uri()
    top, full, pdf = out / "top.png", out / "full.png", out / "report.pdf"
    run_chromium(exe, url, f"--screenshot={top}", f"--window-size={WIDTH},{TOP_HEIGHT}")
    run_chromium(exe, url, f"--screenshot={full}", f"--window-size={WIDTH},{page_height(html)}")
    run_chromium(exe, url, f"--print-to-pdf={pdf}", "--no-pdf-header-footer")
    problems = []
    for shot in (top, full):
        if not shot.exists():
            problems.append(f"{shot} was not written")
        elif not not_blank(shot):
            problems.append(f"{shot} is blank")
    if not pdf.exists():
        problems.append(f"{pdf} was not written")
    else:
        n_sections = html.read_text(encoding="utf-8").count('<section class="report')
        pages = pdf_pages(pdf)
        if pages < n_sections:
            problems.append(
                f"{pdf}: expected at least one page per section ({n_sections}), "
                f"instead received {pages} pages"
            )
    return problems


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report_dir", nargs="?", type=Path, help="Folder with report.html")
    ap.add_argument("--out", type=Path, help="Folder for the screenshots and the PDF")
    ap.add_argument("--spec", type=Path, help="Spec to report on when no REPORT_DIR is given")
    args = ap.parse_args(argv)
    tmp = None
    report_dir = args.report_dir
    if report_dir is None:
        tmp = tempfile.TemporaryDirectory(prefix="ambdesign-report-")
        report_dir = Path(tmp.name) / "report"
        cmd = [sys.executable, "-m", "ambdesign", "report", "-o", str(report_dir), "--quiet"]
        if args.spec is not None:
            cmd.insert(4, str(args.spec))
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode not in (0, 1):  # 1 = the verdict fails, the report is still written
            print(proc.stderr, file=sys.stderr)
            return 2
    if args.out is not None:
        out = args.out
    elif tmp is None:
        out = report_dir / "screenshots"
    else:  # the temporary report goes, the screenshots stay
        out = Path(tempfile.mkdtemp(prefix="ambdesign-render-"))
    try:
        problems = render(report_dir, out)
    finally:
        if tmp is not None:
            tmp.cleanup()
    for p in problems:
        print(f"render check: {p}", file=sys.stderr)
    if not problems:
        print(f"render check: ok ({out})")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
