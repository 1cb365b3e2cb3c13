"""Reading inputs and writing outputs at the edge of the package, both bounded and atomic.

The one writer of files (figures, JSON, JUnit, exports, reports). Writes go
to a temporary file in the target's folder and are renamed into place, so a
crash never leaves half a file; outputs of several files (the report, ``init``)
are staged in a temporary folder beside the target and renamed into place
together (:class:`Staging`). :func:`check_output` is the check every command
runs on its output paths before any work. Existing targets are replaced only
with ``force`` and only when they are regular files (never a symlink, FIFO or
device).

The one reader of data files: :func:`read_limited` opens only regular files
(never blocking on a FIFO), checks the size on the open file and stops
reading at the limit, so ``/dev/zero`` or a growing file cannot exhaust
memory. :func:`excerpt` is how messages quote file content: a short, escaped
excerpt, never a whole line. See docs/security.md.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import signal
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ambdesign.errors import AmbDesignError, DataError, OutputExistsError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


#: most characters of file or spec content quoted in a message
EXCERPT_CHARS = 40


def excerpt(text: str, limit: int = EXCERPT_CHARS) -> str:
    """``repr`` of at most ``limit`` characters of ``text`` (control characters escaped).

    >>> excerpt("a" * 50)
    "'aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa'... (50 characters)"
    """
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text):,} characters)"


def printable(text: str) -> str:
    """``text`` with every character a terminal would act on written as an escape (``\\x1b``).

    Control characters but tab and line feed, lone surrogates and bidirectional overrides
    (:func:`ambdesign.limits.unsafe_character`); anything else is left as it is. The CLI passes
    file names and messages through it: spec text is refused at loading, but a file name comes
    from the shell (``check specs/*.yaml`` in a pull request's checkout).
    """
    from ambdesign.limits import unsafe_character

    if unsafe_character(text) is None:
        return text
    out = []
    for ch in text:
        if ch in "\t\n" or unsafe_character(ch) is None:
            out.append(ch)
        else:
            out.append(f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}")
    return "".join(out)


class FileReadError(DataError):
    """An input file is missing, not a regular file, unreadable or too large.

    ``reason`` is the message without the file name (callers that locate
    problems themselves, like the spec loader, use it).
    """

    def __init__(self, name: str, reason: str) -> None:
        self.reason = reason
        super().__init__(f"{name}: {reason}")


def _kind_of(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    return "not a regular file"


def read_limited(path: str | Path, *, limit: int, what: str = "file", name: str | None = None) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes.

    The file is opened without blocking (a FIFO cannot hang the read), its
    type and size are checked on the open descriptor (not on the path, which
    may change in between; ``/proc`` files report size 0), and reading stops
    after ``limit + 1`` bytes.

    Raises
    ------
    FileReadError
        Missing, a folder, FIFO, device or socket, unreadable, or larger than ``limit``.
    """
    label = name if name is not None else str(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise FileReadError(
            label, f"expected an existing {what}, instead received a missing file (the path does not exist)"
        ) from None
    except IsADirectoryError:
        raise FileReadError(label, f"expected a {what}, instead received a folder") from None
    except (OSError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise FileReadError(label, f"expected a readable {what}, instead received: {reason}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise FileReadError(label, f"expected a regular {what}, instead received {_kind_of(st.st_mode)}")
        if st.st_size > limit:
            raise FileReadError(
                label, f"expected a {what} of at most {limit:,} bytes, instead received {st.st_size:,} bytes"
            )
        chunks: list[bytes] = []
        total = 0
        while total <= limit:
            try:
                chunk = os.read(fd, min(1 << 20, limit + 1 - total))
            except BlockingIOError:  # pragma: no cover - regular files do not block
                break
            except OSError as exc:
                raise FileReadError(
                    label, f"expected a readable {what}, instead received: {exc.strerror}"
                ) from None
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > limit:
            raise FileReadError(label, f"expected a {what} of at most {limit:,} bytes, instead received more")
        return b"".join(chunks)
    finally:
        os.close(fd)


def read_text_limited(path: str | Path, *, limit: int, what: str = "file", name: str | None = None) -> str:
    """:func:`read_limited`, decoded as UTF-8 (a located error on undecodable bytes)."""
    data = read_limited(path, limit=limit, what=what, name=name)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        label = name if name is not None else str(path)
        raise FileReadError(
            label, f"expected UTF-8 text, instead received undecodable bytes at offset {exc.start}"
        ) from None


def csv_records(
    text: str, name: str, *, max_records: int, max_line_chars: int
) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """The comment lines and the comma-separated records of a small data file, bounded.

    Blank lines are skipped; a line starting with ``#`` is a comment (returned
    without the ``#``). Each record is ``(line number, stripped cells)``; the
    first one is usually the header row.

    Raises
    ------
    DataError
        ``name:line:`` a line longer than ``max_line_chars``, more than
        ``max_records`` records, or a line that is not comma-separated values.
    """
    import csv

    comments: list[str] = []
    records: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if len(stripped) > max_line_chars:
            raise DataError(
                f"{name}:{lineno}: expected a line of at most {max_line_chars:,} characters, "
                f"instead received {len(stripped):,}"
            )
        if stripped.startswith("#"):
            comments.append(stripped[1:].strip())
            continue
        if len(records) >= max_records:
            raise DataError(
                f"{name}:{lineno}: expected at most {max_records - 1:,} data rows, instead received more"
            )
        try:
            records.append((lineno, [c.strip() for c in next(csv.reader([stripped]))]))
        except csv.Error as exc:
            raise DataError(
                f"{name}:{lineno}: expected comma-separated values, instead received: {exc}"
            ) from None
    return comments, records


def inside(path: Path, folder: Path) -> bool:
    """Whether ``path``, symlinks resolved, lies inside ``folder`` (also resolved)."""
    try:
        path.resolve().relative_to(folder.resolve())
    except (ValueError, OSError, RuntimeError):
        return False
    return True


def _folder_of(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def _probe_writable(folder: Path, target: Path) -> None:
    try:
        fd, tmp = tempfile.mkstemp(prefix=".ambdesign-probe.", dir=folder)
    except OSError as exc:
        raise AmbDesignError(
            f"{target}: expected a writable folder {str(folder)!r}, instead received: {exc.strerror}"
        ) from None
    os.close(fd)
    os.unlink(tmp)


def check_output(path: str | Path, *, force: bool = False, folder: bool = False) -> Path:
    """Check an output path before any work; returns it as a Path.

    A file target (``folder=False``) must not be a folder and, when it exists,
    may be replaced only with ``force`` and only when it is a regular file. A
    folder target (``folder=True``, the report) may exist as a folder. Either
    way its parent must be an existing, writable folder (probed by creating
    and removing a temporary file, which also catches read-only file systems).

    Raises
    ------
    OutputExistsError
        The file exists and ``force`` is false.
    AmbDesignError
        Any other unusable path (exit 2, naming the path).
    """
    p = Path(path)
    if "\0" in str(p):
        raise AmbDesignError(f"{str(p)!r}: expected a path, instead received a NUL character")
    try:
        st = os.lstat(p)
    except (FileNotFoundError, NotADirectoryError):
        st = None  # a missing parent, or a file where its folder should be: checked below
    except OSError as exc:
        raise AmbDesignError(
            f"{p}: expected a usable output path, instead received: {exc.strerror}"
        ) from None
    if st is not None:
        if folder:
            if not stat.S_ISDIR(st.st_mode):
                raise AmbDesignError(
                    f"{p}: expected a folder for the outputs, instead received {_kind_of(st.st_mode)}"
                )
            _probe_writable(p, p)
            return p
        if stat.S_ISDIR(st.st_mode):
            raise AmbDesignError(f"{p} is a folder: expected a file path")
        if not stat.S_ISREG(st.st_mode):
            raise AmbDesignError(
                f"{p}: expected a regular file to replace, instead received {_kind_of(st.st_mode)} "
                "(not replaced, even with --force; remove it first)"
            )
        if not force:
            raise OutputExistsError(f"{p} exists: expected a new file, pass --force to overwrite it")
    parent = _folder_of(p)
    try:
        pst = os.stat(parent)
    except OSError:
        raise AmbDesignError(f"{parent} does not exist: expected an existing folder for {p.name}") from None
    if not stat.S_ISDIR(pst.st_mode):
        raise AmbDesignError(f"{parent}: expected an existing folder for {p.name}, instead received a file")
    _probe_writable(parent, p)
    return p


def check_outputs(*paths: str | Path | None, force: bool = False) -> None:
    """:func:`check_output` on every given file path (None and ``-`` = stdout are skipped)."""
    for path in paths:
        if path is not None and str(path) != "-":
            check_output(path, force=force)


def _check_target(path: Path, force: bool) -> None:
    check_output(path, force=force)


def check_distinct(**paths: str | Path | None) -> None:
    """Refuse two outputs of one command that name the same file (``--json x --junit x``).

    ``paths`` are by option name (``json="v.json"``); None and ``-`` (stdout) are skipped.
    """
    seen: dict[str, str] = {}
    for option, path in paths.items():
        if path is None or str(path) == "-":
            continue
        key = os.path.realpath(os.path.abspath(path))
        if key in seen:
            this, other = option.replace("_", "-"), seen[key].replace("_", "-")
            raise AmbDesignError(
                f"--{this}: expected a file other than --{other}'s, "
                f"instead received the same path {excerpt(str(path))}"
            )
        seen[key] = option


def check_suffix(path: str | Path | None, suffixes: tuple[str, ...], *, option: str) -> None:
    """Refuse an output whose suffix the writer does not support, before any work."""
    if path is None or str(path) == "-":
        return
    suffix = Path(path).suffix.lower()
    if suffix not in suffixes:
        raise AmbDesignError(
            f"{option}: expected a file ending in {', '.join(suffixes)}, instead received "
            f"{excerpt(str(path))}"
        )


#: temporary files of :func:`write_bytes` and folders of :class:`Staging`: ``.NAME.PID.RANDOM.tmp``
#: beside the target
def _temp_prefix(name: str) -> str:
    return f".{name}.{os.getpid()}."


def remove_stale(folder: Path, name: str) -> None:
    """Remove the temporary files and staging folders a killed run (SIGKILL, power loss) left for ``name``.

    A temporary file or folder names the process that made it; one whose process no longer
    exists is stale. Those of live processes (a parallel run), links, and anything the tool
    did not name are left alone.
    """
    import re

    pattern = re.compile(rf"^\.{re.escape(name)}\.(\d+)\.[A-Za-z0-9_]+\.tmp$")
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        m = pattern.match(entry.name)
        if m is None or int(m.group(1)) == os.getpid():
            continue
        try:
            os.kill(int(m.group(1)), 0)
        except ProcessLookupError:
            with contextlib.suppress(OSError):
                if entry.is_file(follow_symlinks=False):
                    os.unlink(entry.path)
                elif entry.is_dir(follow_symlinks=False):
                    shutil.rmtree(entry.path, ignore_errors=True)
        except (PermissionError, OverflowError, OSError):
            continue  # another user's live process, or no such pid at all: not ours to remove


def _stage(p: Path, data: bytes) -> str:
    """Write ``data`` to a new temporary file beside ``p``; returns its path."""
    folder = _folder_of(p)
    remove_stale(folder, p.name)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(p.name), suffix=".tmp", dir=folder)
    except OSError as exc:
        raise AmbDesignError(f"{p}: expected a writable folder, instead received: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        # mkstemp creates 0600; give the file the permissions a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise AmbDesignError(f"{p}: could not be written: {exc.strerror or exc}") from None
        raise
    return tmp


def write_bytes(path: str | Path, data: bytes, *, force: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (refusing to overwrite unless ``force``)."""
    return write_all([(path, data)], force=force)[0]


def write_all(items: list[tuple[str | Path, bytes]], *, force: bool = False) -> list[Path]:
    """Write several files all or nothing: each staged beside its target, then all renamed.

    Every target is checked and every temporary file written first; the renames follow with
    Ctrl-C and SIGTERM held. Any failure before them removes every temporary file and writes
    nothing (``--json ok.json --table /nonexistent/t.csv`` leaves no ``ok.json``).
    """
    paths = [Path(p) for p, _ in items]
    for p in paths:
        _check_target(p, force)
    staged: list[str] = []
    try:
        for p, (_, data) in zip(paths, items, strict=True):
            staged.append(_stage(p, data))
        with _signals_held():
            for p, tmp in zip(paths, staged, strict=True):
                try:
                    os.replace(tmp, p)
                except OSError as exc:
                    raise AmbDesignError(f"{p}: could not be written: {exc.strerror or exc}") from None
    finally:
        for tmp in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return paths


def write_text(path: str | Path, text: str, *, force: bool = False) -> Path:
    """Write UTF-8 text atomically."""
    return write_bytes(path, text.encode("utf-8"), force=force)


def _clean(obj: Any) -> Any:
    """Make floats JSON-safe and numpy values plain: a NaN or an infinity is null (docs/json.md).

    A result field that is not finite is a quantity that does not exist (the
    resonance of a divergent rotor) or is unbounded (the gain margin of a loop
    without phase crossover); JSON has no number for either, and a reader
    parsing strictly must not meet ``NaN``, ``Infinity`` or a string in a
    number's place. The gates say which (``missing``, ``because``).
    """
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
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
    return write_bytes(path, figure_bytes(fig, path), force=force)


def figure_bytes(fig: Figure, path: str | Path) -> bytes:
    """The bytes of a figure as PNG, SVG or PDF by the suffix of ``path``, deterministically."""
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
    return buf.getvalue()


@contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM while files are renamed into place (delivered afterwards)."""
    sigs = {signal.SIGINT, signal.SIGTERM}
    can = hasattr(signal, "pthread_sigmask")
    old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs) if can else None
    try:
        yield
    finally:
        if can and old is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


class Staging:
    """Several output files written all or nothing.

    Files are written into a temporary folder beside ``target`` (same file
    system, so renames are atomic); :meth:`commit` renames them into place
    with Ctrl-C and SIGTERM held, and leaving the ``with`` block without a
    commit (an error, Ctrl-C, SIGTERM turned into an exception by the CLI)
    removes the temporary folder: nothing is half-written. The folder names
    the process (``.NAME.PID.RANDOM.tmp``), so one a killed run (SIGKILL)
    left is removed by the next staging of that target (:func:`remove_stale`).

    Parameters
    ----------
    target : Path
        The folder the files belong in (created on commit when missing).
    names : sequence of str
        Relative paths of the files (``figures/x.png``), all checked before any work.
    force : bool
        Replace existing regular files.
    """

    def __init__(self, target: str | Path, names: list[str], *, force: bool = False) -> None:
        self.target = Path(target)
        self.names = list(names)
        self.force = force
        self.folder: Path | None = None

    def check(self) -> None:
        """Check every target (existing ones need ``force`` and must be regular files)."""
        existing = []
        for name in self.names:
            p = self.target / name
            try:
                st = os.lstat(p)
            except FileNotFoundError:
                continue
            except OSError as exc:
                raise AmbDesignError(
                    f"{p}: expected a usable output path, instead received: {exc.strerror}"
                ) from None
            if not stat.S_ISREG(st.st_mode):
                raise AmbDesignError(
                    f"{p}: expected a regular file to replace, instead received {_kind_of(st.st_mode)} "
                    "(not replaced, even with --force; remove it first)"
                )
            existing.append(str(p))
        if existing and not self.force:
            raise OutputExistsError(
                f"{', '.join(existing)} exist{'s' if len(existing) == 1 else ''}: "
                "expected new files, pass --force to overwrite"
            )

    def __enter__(self) -> Staging:
        self.check()
        base = self.target if self.target.is_dir() else _folder_of(self.target)
        name = self.target.name or "out"
        remove_stale(base, name)  # a killed run's staging folder (it names its process)
        try:
            self.folder = Path(tempfile.mkdtemp(prefix=_temp_prefix(name), suffix=".tmp", dir=base))
        except OSError as exc:
            raise AmbDesignError(
                f"{base}: expected a writable folder, instead received: {exc.strerror}"
            ) from None
        return self

    def path(self, name: str) -> Path:
        """Where to write ``name`` inside the staging folder."""
        assert self.folder is not None, "use Staging in a with block"
        p = self.folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def write_bytes(self, name: str, data: bytes) -> None:
        """Stage one file."""
        write_bytes(self.path(name), data)

    def commit(self) -> list[Path]:
        """Rename every staged file into place; returns the final paths in ``names`` order."""
        assert self.folder is not None
        missing = [n for n in self.names if not (self.folder / n).is_file()]
        assert not missing, f"not staged: {missing}"
        out = [self.target / n for n in self.names]
        with _signals_held():
            self.check()  # again: something may have appeared meanwhile
            try:
                if not self.target.exists():
                    os.replace(self.folder, self.target)  # one rename: atomic
                    self.folder = None
                else:
                    for name in self.names:
                        (self.target / name).parent.mkdir(parents=True, exist_ok=True)
                        os.replace(self.folder / name, self.target / name)
            except OSError as exc:
                raise AmbDesignError(f"{self.target}: could not be written: {exc.strerror or exc}") from None
        return out

    def __exit__(self, *exc: object) -> None:
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)
            self.folder = None
