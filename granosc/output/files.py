"""Where granosc writes, and how: nothing outside the directory the user
chose, nothing over an input file, nothing half-written.

* :func:`slug`: a name taken from a model file or a scenario (``[model] name``,
  ``[experiment] figure``) as a safe file name: no directory part, no leading
  dot, no control characters.
* :func:`inside`: the resolved-path check that a name lands in its directory.
* :func:`check_target`: a file the user named (``--csv``, ``--plot``) is not an
  input, a directory or a device, and a figure's extension is a format.
* :func:`atomic_path`, :func:`atomic_open`, :func:`write_text`,
  :func:`save_figure`: every file is
  written under a temporary name in its own directory and renamed over the
  target only when complete; on an error or an interrupt the temporary file
  is removed and the target is untouched; a write error names the target.
* :class:`OutputDir`: a directory granosc writes several files into (``run
  --out``, ``reproduce --out``), with the manifest ``.granosc-manifest.json``
  of the files it wrote there.  Into a directory holding anything else granosc
  writes only with ``force``; files of an earlier run that the manifest lists
  and this run no longer makes are removed (``prune``).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import unicodedata
from collections.abc import Iterable
from pathlib import Path

from ..errors import ParameterError
from ..io.atomic import TEMP_SUFFIX, atomic_open, atomic_path, named_error, write_text

__all__ = [
    "MANIFEST",
    "SLUG_MAX",
    "TEMP_SUFFIX",
    "slug",
    "inside",
    "same_file",
    "check_target",
    "atomic_path",
    "atomic_open",
    "write_text",
    "save_figure",
    "figure_formats",
    "OutputDir",
]

#: The file in an output directory that lists the files granosc wrote there.
MANIFEST = ".granosc-manifest.json"
#: Longest slug, in characters: with a suffix and the temporary name's decoration
#: still well below the 255 bytes a file name may have.
SLUG_MAX = 100

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def slug(text: str, default: str = "model") -> str:
    """``text`` as a safe file name (letters, digits, ``._-``; ``default`` if nothing is left).

    ``"/elsewhere/x"`` -> ``"elsewhere_x"``, ``"../../x"`` -> ``"x"``,
    ``"fig 6\\n"`` -> ``"fig_6"``: no separator, no leading dot (neither hidden
    nor ``..``), no control character, at most :data:`SLUG_MAX` characters.
    """
    # accents dropped (é -> e); any other character outside [A-Za-z0-9._-] becomes "_"
    bare = "".join(c for c in unicodedata.normalize("NFKD", str(text)) if not unicodedata.combining(c))
    s = _UNSAFE.sub("_", bare).strip("._-")
    return s[:SLUG_MAX].rstrip("._-") or default


def inside(directory, name: str) -> Path:
    """The path of ``name`` in ``directory``, both resolved (a symbolic link in
    the directory's path followed), after checking that it lies in it.

    The last component is not followed: a link there is replaced, not written
    through.  Raises :class:`~granosc.errors.ParameterError` for a name with a
    directory part that leaves ``directory``."""
    root = Path(directory).resolve()
    target = root / name
    parent = target.parent.resolve()
    if name in ("", ".", "..") or (parent != root and root not in parent.parents):
        raise ParameterError(
            f"{name!r}: would be written outside the output directory {root}; expected a file name in it"
        )
    return parent / target.name


def same_file(a, b) -> bool:
    """Whether paths ``a`` and ``b`` are one file: the same inode (hard or
    symbolic links included), or, where one does not exist, the same resolved path."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return Path(a).resolve() == Path(b).resolve()


def figure_formats() -> dict[str, str]:
    """The figure formats matplotlib writes: extension -> description."""
    from matplotlib.backend_bases import FigureCanvasBase

    return FigureCanvasBase.get_supported_filetypes()


def _figure_format(path: Path) -> str:
    fmt = path.suffix[1:].lower() or "png"  # no extension: PNG, written to the very name given
    known = figure_formats()
    if fmt not in known:
        raise ParameterError(
            f"{path}: unknown figure format {fmt!r}; expected an extension among " + ", ".join(sorted(known))
        )
    return fmt


def check_target(path, inputs: Iterable = (), figure: bool = False) -> Path:
    """The file a user named for output, checked before any work is done.

    Refused (:class:`~granosc.errors.ParameterError`, naming the file): one of
    ``inputs`` (same resolved path or same inode), a directory, anything that
    exists and is not a regular file (a device, a pipe), and, with ``figure``,
    an extension that is no figure format.  A symbolic link is followed: the
    file it points to is the one replaced.  An existing regular file is
    replaced: the user named it."""
    given = Path(path)
    for source in inputs:
        if same_file(given, source):
            raise ParameterError(
                f"{path}: is the input file {source}; granosc never writes over an input, choose another output name"
            )
    target = given.resolve() if given.is_symlink() else given
    if target.is_dir():
        raise ParameterError(f"{path}: is a directory; expected a file name")
    # /dev/stdout, /proc/self/fd/1: a stream, which a rename cannot replace (it would replace
    # the file behind the stream, or fail on the pipe's name)
    streams = any(str(p.absolute()).startswith(("/dev/", "/proc/")) for p in (given, target))
    if streams or (target.exists() and not target.is_file()):
        raise ParameterError(f"{path}: is not a regular file (a device, a pipe or a stream); expected a file name")
    if figure:
        _figure_format(target)
    return target


def save_figure(fig, path, **savefig) -> Path:
    """Save the matplotlib figure ``fig`` to ``path`` through :func:`atomic_open`,
    in the format its extension names (PNG without one); returns the path."""
    path = Path(path)
    fmt = _figure_format(path)
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format=fmt, **savefig)
    return path


class OutputDir:
    """A directory granosc writes files into, with the manifest of what it wrote.

    ``OutputDir(path, force=False, inputs=())``; :meth:`check` (done by the
    first :meth:`file` if not before) creates the directory if needed and
    refuses, unless ``force``, a directory holding a file that the manifest
    does not list; :meth:`file` gives the path of a new file in it, recorded in
    the manifest before anything is written; :meth:`finish` writes the final
    manifest and, with ``prune``, removes the files an earlier run wrote that
    this one did not.  ``inputs`` are never written over, even with ``force``.
    """

    def __init__(self, path, *, force: bool = False, inputs: Iterable = ()):
        self.path = Path(path)
        self.force = force
        self.inputs = tuple(inputs)
        self._root: Path | None = None
        self._before: set[str] = set()
        self._written: list[str] = []

    def check(self) -> None:
        """Create the directory if needed; refuse one with files granosc did not write there."""
        if self._root is not None:
            return
        if self.path.exists() and not self.path.is_dir():
            raise ParameterError(f"{self.path}: exists and is not a directory; expected an output directory")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise named_error(exc, self.path) from None
        root = self.path.resolve()
        before = self._manifest(root)
        for entry in sorted(os.listdir(root)):
            if entry == MANIFEST or entry in before:
                continue
            if entry.startswith(".") and entry.endswith(TEMP_SUFFIX):  # left by a run that was killed
                with contextlib.suppress(OSError):
                    os.unlink(root / entry)
                continue
            if not self.force:
                raise ParameterError(
                    f"{self.path}: {entry!r} is not a file granosc wrote here (not in {MANIFEST}); "
                    "choose another directory, or give --force to write into this one anyway"
                )
        self._root, self._before = root, before

    def _manifest(self, root: Path) -> set[str]:
        """The names the manifest lists; only plain names in the directory count."""
        path = root / MANIFEST
        if not path.exists():
            return set()
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            names = data["files"]
            if not isinstance(names, list):
                raise TypeError("files is not a list")
        except (OSError, ValueError, KeyError, TypeError) as exc:
            if self.force:
                return set()
            raise ParameterError(f"{path}: not a granosc manifest ({exc}); remove it, or give --force") from None
        return {
            n
            for n in names
            if isinstance(n, str) and n == Path(n).name and n not in ("", ".", "..") and not n.startswith(".")
        }

    def file(self, name: str) -> Path:
        """The path for the file ``name`` (a plain file name, see :func:`slug`) in
        the directory, recorded in the manifest; refuses an input file and a
        name given twice in one run."""
        self.check()
        target = inside(self._root, name)
        shown = self.path / target.name  # as the user gave the directory
        for source in self.inputs:
            if same_file(target, source):
                raise ParameterError(
                    f"{shown}: is the input file {source}; granosc never writes over an input, "
                    "choose another output directory"
                )
        if target.name in self._written:  # two outputs of one run under one name: the first would be lost
            raise ParameterError(f"{shown}: two outputs of this run have the same file name {target.name!r}")
        self._written.append(target.name)
        self._write_manifest(self._before | set(self._written))
        return shown

    def finish(self, prune: bool = False) -> tuple[Path, ...]:
        """Write the manifest; with ``prune``, first remove the files an earlier
        run wrote here that this one did not (they would be stale).  Returns the
        paths removed."""
        self.check()
        removed = []
        if prune:
            for name in sorted(self._before - set(self._written)):
                path = inside(self._root, name)
                if path.is_symlink() or path.is_file():
                    try:
                        path.unlink()
                    except FileNotFoundError:
                        continue
                    except OSError as exc:
                        raise named_error(exc, path) from None
                    removed.append(path)
            self._before = set()
        self._write_manifest(self._before | set(self._written))
        return tuple(removed)

    def _write_manifest(self, names: set[str]) -> None:
        root = self._root
        assert root is not None  # written by finish(), after check() found the directory
        write_text(
            root / MANIFEST,
            json.dumps(
                {
                    "about": "files granosc wrote in this directory: it replaces or removes these and no others",
                    "files": sorted(names),
                },
                indent=2,
            )
            + "\n",
        )
