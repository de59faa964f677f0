"""Writing a file so that it is never half-written: under a temporary name in
its own directory, flushed, and renamed over the target only when complete.

On an error or an interrupt the temporary file is removed and the target is
untouched; a write error names the target, not the temporary file.  Every
file granosc writes goes through here: the command line's outputs
(:mod:`granosc.output.files`) and the results' own ``write_csv``.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["TEMP_SUFFIX", "NAME_MAX", "atomic_path", "atomic_open", "write_text", "named_error"]

#: The suffix of a file being written (``.<name>.<random>.granosc-tmp``); one left
#: by a killed run is removed by the next :class:`granosc.output.files.OutputDir` check.
TEMP_SUFFIX = ".granosc-tmp"
#: Characters of the target's name kept in the temporary name: with the
#: decoration, well below the 255 bytes a file name may have.
NAME_MAX = 100


def _umask() -> int:
    """The process's umask: from /proc where there is one (os.umask can only
    read it by setting it, which races with other threads)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def named_error(exc: OSError, path: Path) -> OSError:
    """``exc`` as an OSError that names ``path`` (not the temporary file)."""
    return OSError(exc.errno, exc.strerror or str(exc), str(path))


@contextlib.contextmanager
def atomic_path(path) -> Iterator[Path]:
    """A temporary path in ``path``'s directory (created if needed) to write
    ``path``'s content to, renamed over ``path`` when the ``with`` block ends.

    For writers that take a file name (``result.write_csv(tmp)``).  On any
    exception, an interrupt included, the temporary file is removed and
    ``path`` keeps what it had; an :class:`OSError` (a full disk, no
    permission) is raised again naming ``path``.  The data are flushed to disk
    before the rename, and the file gets the mode ``path`` had, or the one the
    umask gives a new file."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name[:NAME_MAX]}.", suffix=TEMP_SUFFIX)
        os.close(fd)
    except OSError as exc:
        raise named_error(exc, path) from None
    tmp = Path(name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:  # a rename is only atomic on disk after the data are
            os.fsync(fh.fileno())
        try:
            keep = path.stat().st_mode & 0o7777 if path.is_file() else 0o666 & ~_umask()
        except OSError:
            keep = 0o666 & ~_umask()
        os.chmod(tmp, keep)
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError):
            raise named_error(exc, path) from None
        raise


@contextlib.contextmanager
def atomic_open(path, mode: str = "w", *, encoding: str = "utf-8", newline: str | None = None) -> Iterator[IO]:
    """A file open for writing that becomes ``path`` when the ``with`` block
    ends complete, and leaves ``path`` as it was otherwise (:func:`atomic_path`).
    ``mode``: ``"w"`` (text) or ``"wb"``."""
    if mode not in ("w", "wb"):
        raise ValueError(f"mode = {mode!r}: expected 'w' or 'wb'")
    text: dict[str, Any] = {} if "b" in mode else dict(encoding=encoding, newline=newline)
    with atomic_path(path) as tmp:
        try:
            with open(tmp, mode, **text) as fh:
                yield fh
        except OSError as exc:
            raise named_error(exc, Path(path)) from None


def write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through :func:`atomic_open`; returns the path."""
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return Path(path)
