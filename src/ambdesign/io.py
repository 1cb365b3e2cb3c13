"""Writing outputs: atomic, never overwriting without ``force``.

The one writer of files (figures, JSON, JUnit, exports, reports). Writes go
to a temporary file in the target's folder and are renamed into place, so a
crash never leaves half a file.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ambdesign.errors import AmbDesignError, OutputExistsError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def _check_target(path: Path, force: bool) -> None:
    if path.exists() and not force:
        raise OutputExistsError(f"{path} exists: expected a new file, pass --force to overwrite it")
    if path.exists() and path.is_dir():
        raise AmbDesignError(f"{path} is a folder: expected a file path")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        raise AmbDesignError(f"{parent} does not exist: expected an existing folder for {path.name}")


def write_bytes(path: str | Path, data: bytes, *, force: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (refusing to overwrite unless ``force``)."""
    p = Path(path)
    _check_target(p, force)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent if str(p.parent) else ".")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        # mkstemp creates 0600; give the file the permissions a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return p


def write_text(path: str | Path, text: str, *, force: bool = False) -> Path:
    """Write UTF-8 text atomically."""
    return write_bytes(path, text.encode("utf-8"), force=force)


def _clean(obj: Any) -> Any:
    """Make floats JSON-safe (inf/nan become strings) and numpy values plain."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else ("inf" if obj > 0 else "-inf" if obj < 0 else "nan")
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _clean(obj.tolist())
    if isinstance(obj, complex):
        return {"real": _clean(obj.real), "imag": _clean(obj.imag)}
    return obj


def dumps_json(obj: Any) -> str:
    """Deterministic JSON text (sorted keys, fixed float repr, trailing newline)."""
    return json.dumps(_clean(obj), indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_json(path: str | Path, obj: Any, *, force: bool = False) -> Path | None:
    """Write JSON to a path, or to standard output when ``path == "-"``."""
    text = dumps_json(obj)
    if str(path) == "-":
        import sys

        sys.stdout.write(text)
        sys.stdout.flush()
        return None
    return write_text(path, text, force=force)


def save_figure(fig: Figure, path: str | Path, *, force: bool = False) -> Path:
    """Save a figure as PNG, SVG or PDF by suffix, atomically and deterministically."""
    import io as _io

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FIGURE_SUFFIXES:
        raise AmbDesignError(
            f"{p}: expected a figure file ending in .png, .svg or .pdf, instead received {p.suffix!r}"
        )
    buf = _io.BytesIO()
    metadata: dict[str, Any] = {"Software": None} if suffix == ".png" else {}
    if suffix == ".pdf":
        metadata = {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": "ambdesign"}
    if suffix == ".svg":
        metadata = {"Date": None, "Creator": "ambdesign"}
    fig.savefig(buf, format=suffix[1:], metadata=metadata, dpi=150)
    return write_bytes(p, buf.getvalue(), force=force)
