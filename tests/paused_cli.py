"""Run ``ambdesign`` stopped at a named point until a signal comes (tests only).

A test that interrupts the CLI must know where the signal lands: sending it a
fixed time after start assumes how long the work takes, and on an idle fast
machine the work finished first (seen: the report exited 1 before the SIGTERM).
This wrapper installs one pause, runs the CLI's own entry point, and at the
pause touches ``MARKER`` and sleeps; the test waits for the marker, then sends
the signal, which the CLI's handler turns into its interruption as it would
anywhere else (a Python signal handler runs in the main thread, ending the
sleep)::

    python tests/paused_cli.py MARKER POINT ambdesign-arguments...

Points: ``report-building`` (``build_report`` has been called: nothing written
yet), ``report-staging`` (the first report file is in the staging folder, the
others are not; the report is built of :data:`STAGING_SECTIONS` only),
``check-second-spec`` (the first of several specs has been checked, the second
is about to be read).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

#: Longest pause [s]: a test that never signals still ends (the CLI then goes on).
PAUSE = 120.0
#: the report sections built when the pause is at ``report-staging`` (a figure among them)
STAGING_SECTIONS = ("verdict", "unbalance")


def _pause(marker: Path) -> None:
    marker.touch()
    deadline = time.monotonic() + PAUSE
    while time.monotonic() < deadline:
        time.sleep(0.05)


def _install(point: str, marker: Path) -> None:
    if point == "report-building":
        from ambdesign.report import build

        build_report = build.build_report

        def paused_build(*args: Any, **kwargs: Any) -> Any:
            _pause(marker)
            return build_report(*args, **kwargs)

        build.build_report = paused_build  # type: ignore[assignment]
    elif point == "report-staging":
        from ambdesign import io
        from ambdesign.report import build

        # what is tested is the staging of the files, not their content: a report of two
        # sections (the verdict, one figure) stages the same four kinds of file (report.html,
        # report.md, check.json, a figure) through the same code as the full report, which
        # took about 10 s to build before the pause
        build_report = build.build_report

        def small_build(*args: Any, **kwargs: Any) -> Any:
            kwargs.setdefault("only", STAGING_SECTIONS)
            return build_report(*args, **kwargs)

        build.build_report = small_build  # type: ignore[assignment]
        write_bytes = io.Staging.write_bytes

        def paused_write(self: io.Staging, name: str, data: bytes) -> None:
            write_bytes(self, name, data)
            if not marker.exists():
                _pause(marker)

        io.Staging.write_bytes = paused_write  # type: ignore[method-assign]
    elif point == "check-second-spec":
        from ambdesign.cli import common

        load_design = common.load_design
        calls = []

        def paused_load(*args: Any, **kwargs: Any) -> Any:
            calls.append(1)
            if len(calls) == 2:
                _pause(marker)
            return load_design(*args, **kwargs)

        common.load_design = paused_load
    else:
        raise SystemExit(f"paused_cli: unknown point {point!r}")


def main() -> None:
    """``paused_cli.py MARKER POINT args...``: the CLI on ``args`` with the pause at ``POINT``."""
    marker, point, *args = sys.argv[1:]
    _install(point, Path(marker))
    from ambdesign.cli.app import main as cli_main

    cli_main(args)


if __name__ == "__main__":
    main()
