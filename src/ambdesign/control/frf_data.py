"""The measured frequency response of a design: the analysis ``frf``.

The readers (CSV with units in its header, UFF dataset 58, MATLAB files) are
in :mod:`ambdesign.measured.frf`, at the edge of the package; this module
reads ``design.measured.frf`` with the design's reading options
(``design.measured.frf_file``), so that calculators never touch files, and
re-exports the reader's names that the control package has always offered.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ambdesign.measured.frf import (
    HIDDEN,
    LAYOUTS,
    MAX_BYTES,
    MAX_LINE_CHARS,
    MAX_POINTS,
    FrfFormat,
    MeasuredFrf,
    empty,
    format_frf,
    parse_frf,
    read_frf,
)

__all__ = [
    "HIDDEN",
    "LAYOUTS",
    "MAX_BYTES",
    "MAX_LINE_CHARS",
    "MAX_POINTS",
    "FrfFormat",
    "MeasuredFrf",
    "analyse",
    "analyse_batch",
    "empty",
    "format_frf",
    "parse_frf",
    "read_frf",
]


def analyse(design: Any, results: Any) -> MeasuredFrf:
    """Analysis ``frf``: the measured response named by ``design.measured.frf`` (or none)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Any], results: Sequence[Any]) -> list[MeasuredFrf]:
    """Batch entry point ``frf``: each distinct file read and parsed once, shared by its variants.

    Variants share a result when they name the same path (as written, which the
    result and its messages carry), with the same quoting permission and reading
    options, and the file's status (device, inode, size, modification time) is
    the same when each is reached: a study's variants all name the spec's file. Anything else
    (no status, or a changed one) is read as alone, so every error is the
    scalar path's own.
    """
    out: list[MeasuredFrf] = []
    done: dict[tuple[Any, ...], MeasuredFrf] = {}
    none: MeasuredFrf | None = None
    for design in designs:
        path = design.measured.frf
        if path is None:
            none = empty() if none is None else none
            out.append(none)
            continue
        quote = design.measured.quote_content
        options = design.measured.frf_file
        key = _file_key(path, quote, options)
        hit = None if key is None else done.get(key)
        if hit is None:
            hit = read_frf(path, quote=quote, options=options)
            if key is not None:
                done[key] = hit
        out.append(hit)
    return out


def _file_key(path: str | Path, quote: bool, options: Any) -> tuple[Any, ...] | None:
    """What makes two reads of ``path`` the same read (None: not a regular file, read it alone)."""
    import os
    import stat

    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    if not stat.S_ISREG(st.st_mode):
        return None
    return (str(path), quote, options, st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
