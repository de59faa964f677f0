"""An on-disk cache of plain data: answers that are slow to compute and cheap to check.

``granosc laws`` keeps its listing here (:mod:`granosc.plugin.listing`), so
that listing the registered laws does not import every plugin (and sympy)
when nothing changed; a compiled model can be kept the same way, keyed by its
spec, granosc's version and sympy's version.

What is stored
    One JSON file per entry, ``<cache dir>/<namespace>/<key hash>.json``,
    holding the format (:data:`CACHE_FORMAT`), the key material itself, the
    fingerprints of the files the value was computed from, and the value.
    Only JSON is ever read back (``json.loads``): nothing read from the
    cache is evaluated as code, no pickle, no ``eval``.
Where
    :func:`cache_dir`: ``$GRANOSC_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/granosc``, else ``~/.cache/granosc``.
    ``GRANOSC_NO_CACHE=1`` turns the cache off: nothing is read or written.
When an entry is used
    Its key material (plain data: versions, names, paths) hashes to the file
    name (:func:`key_hash`) and is compared whole on reading, so that a hash
    collision is a miss; and every file fingerprint it records
    (:func:`fingerprint`: path, size, ``mtime_ns``, and a SHA-256 of the
    content where asked) must still match the file on disk.  Anything else
    (no entry, an unreadable or corrupt one, another format, a file changed
    or gone) is a miss, and the caller computes the answer again.
Writing
    Under a temporary name in the entry's directory, renamed into place
    (``os.replace``), mode 0600, so that a reader never sees half an entry.
    A value computed from a file that changed while it was computed is not
    stored (:func:`write`, ``since``).  A cache that cannot be written (no
    permission, a full disk, a value that is not plain JSON) is skipped in
    silence: a cache can make granosc faster, never make it fail.  At most
    :data:`MAX_ENTRIES` entries are kept per namespace, the oldest removed.

Sympy expressions
    :func:`expression_key` digests an expression's exact tree for key
    material (a formula, the point a derivative is taken at);
    :func:`expression_text` writes one as a value (JSON: each distinct node
    once, atoms as ``srepr`` writes them; checked to rebuild to the same
    tree), and :func:`expression_from_text` rebuilds it by parsing that
    text, never by evaluating it.  The registry keeps each law's validation
    (namespace ``law_validation``) and the shipped cubic its calibrated slopes
    and what its ``branches`` construction derives from them
    (``cubic_slopes``) so.

A later user (a compiled-model cache) calls :func:`read` with its key
material, and on a miss computes, then :func:`write` with the same
material, the value as plain data, and the files it depends on (for a
compiled model: none beyond what its key names; for the listing: every
plugin's files).

This module is a foundation module: it imports nothing of granosc but the
errors, so every layer may use it.

Examples
--------
>>> import os, tempfile
>>> from unittest import mock
>>> from granosc import cache
>>> material = {"what": "a doubling table", "version": 1}
>>> with mock.patch.dict(os.environ, GRANOSC_CACHE_DIR=tempfile.mkdtemp()):
...     missed = cache.read("demo", material)                  # a miss
...     written = cache.write("demo", material, {"2": 4, "3": 6})
...     found = cache.read("demo", material)
...     other = cache.read("demo", {**material, "version": 2})  # other key material: a miss
>>> missed, written, found, other
(None, True, {'2': 4, '3': 6}, None)
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from .errors import ConfigError, GranoscError, clip

__all__ = [
    "CACHE_FORMAT",
    "MAX_ENTRIES",
    "CONTENT_HASH_MAX_BYTES",
    "TIMESTAMP_SLACK_NS",
    "env_switch",
    "enabled",
    "cache_dir",
    "key_hash",
    "fingerprint",
    "read",
    "write",
    "expression_key",
    "expression_text",
    "expression_from_text",
]

CACHE_FORMAT = 1
"""The layout of an entry; an entry of another format is a miss (and is
overwritten by the next write).

Examples
--------
>>> from granosc.cache import CACHE_FORMAT
>>> CACHE_FORMAT
1
"""

MAX_ENTRIES = 32
"""Entries kept per namespace: a write beyond this removes the oldest (by
modification time), so that a cache keyed by files being edited stays small.

Examples
--------
>>> from granosc.cache import MAX_ENTRIES
>>> MAX_ENTRIES >= 2
True
"""

CONTENT_HASH_MAX_BYTES = 1 << 20
"""A file asked to be fingerprinted with its content (:func:`fingerprint`)
is hashed only up to this size (bytes, 1 MiB); a larger one is known by its
size and ``mtime_ns`` alone (hashing it would cost more than the cache saves).

Examples
--------
>>> from granosc.cache import CONTENT_HASH_MAX_BYTES
>>> CONTENT_HASH_MAX_BYTES
1048576
"""

TIMESTAMP_SLACK_NS = 20_000_000
"""How far behind the clock a file's ``mtime_ns`` may lag (ns, 20 ms): the
kernel stamps files from a coarse clock (one tick, up to 4 ms at 250 Hz), so a
file modified just after a computation began can carry an earlier time;
:func:`write` treats a file modified up to this long before ``since`` as
modified during the computation.

Examples
--------
>>> from granosc.cache import TIMESTAMP_SLACK_NS
>>> TIMESTAMP_SLACK_NS / 1e9  # s
0.02
"""

_ON, _OFF = ("1", "true", "yes", "on"), ("", "0", "false", "no", "off")


def env_switch(name: str, error: type[GranoscError] = ConfigError) -> bool:
    """The on/off switch ``name`` in the environment (granosc's one reader of
    them: ``GRANOSC_NO_CACHE``, ``GRANOSC_STRICT_PLUGINS``).

    Parameters
    ----------
    name : str
        The environment variable.
    error : type of GranoscError
        What a value that is neither on nor off raises (default
        :class:`granosc.ConfigError`).

    Returns
    -------
    bool
        True for ``1``, ``true``, ``yes``, ``on`` (any case); False for
        ``0``, ``false``, ``no``, ``off``, empty or unset.

    Raises
    ------
    GranoscError
        ``error``, for any other value: a typo is not silently off.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.cache import env_switch
    >>> with mock.patch.dict(os.environ, GRANOSC_DEMO_SWITCH="Yes"):
    ...     env_switch("GRANOSC_DEMO_SWITCH")
    True
    >>> with mock.patch.dict(os.environ, GRANOSC_DEMO_SWITCH="maybe"):
    ...     env_switch("GRANOSC_DEMO_SWITCH")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: GRANOSC_DEMO_SWITCH = 'maybe': expected one of 1, true, yes, on (on) or 0, false, no, off or empty (off)
    """  # noqa: E501 (doctest output is one line, as printed)
    value = os.environ.get(name, "").strip().lower()
    if value not in _ON + _OFF:
        raise error(
            f"{name} = {clip(repr(os.environ[name]))}: expected one of {', '.join(_ON)} (on) "
            f"or {', '.join(v for v in _OFF if v)} or empty (off)"
        )
    return value in _ON


def enabled() -> bool:
    """Whether the cache is used: not when ``GRANOSC_NO_CACHE`` is on.

    Returns
    -------
    bool

    Raises
    ------
    granosc.ConfigError
        When ``GRANOSC_NO_CACHE`` is neither on nor off.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.cache import enabled
    >>> with mock.patch.dict(os.environ, GRANOSC_NO_CACHE="1"):
    ...     enabled()
    False
    >>> with mock.patch.dict(os.environ, GRANOSC_NO_CACHE="off"):
    ...     enabled()
    True
    """
    return not env_switch("GRANOSC_NO_CACHE")


def cache_dir() -> Path:
    """The cache directory (which may not exist yet).

    Returns
    -------
    pathlib.Path
        ``$GRANOSC_CACHE_DIR``, else ``$XDG_CACHE_HOME/granosc``, else
        ``~/.cache/granosc`` (an empty variable counts as unset).

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.cache import cache_dir
    >>> with mock.patch.dict(os.environ, GRANOSC_CACHE_DIR="/tmp/granosc-demo-cache"):
    ...     str(cache_dir())
    '/tmp/granosc-demo-cache'
    """
    own = os.environ.get("GRANOSC_CACHE_DIR")
    if own:
        return Path(own)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg if xdg else Path.home() / ".cache") / "granosc"


def _canonical(material: Any) -> str:
    """``material`` as one JSON text: keys sorted, no spaces, so that equal data give equal text."""
    return json.dumps(material, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def key_hash(material: Any) -> str:
    """The name of the entry for ``material``: SHA-256 of its canonical JSON.

    Parameters
    ----------
    material : JSON-ready data
        Everything the answer depends on besides files (versions, names,
        switches); dicts in any key order hash the same.

    Returns
    -------
    str
        64 hexadecimal digits.

    Raises
    ------
    TypeError, ValueError
        ``material`` is not plain JSON data (or holds NaN).

    Examples
    --------
    >>> from granosc.cache import key_hash
    >>> key_hash({"a": 1, "b": [2, 3]}) == key_hash({"b": [2, 3], "a": 1})
    True
    >>> len(key_hash("x"))
    64
    """
    return hashlib.sha256(_canonical(material).encode("ascii")).hexdigest()


def fingerprint(path: str | os.PathLike[str], content: bool = False) -> list[Any] | None:
    """What identifies a file's state: ``[path, size, mtime_ns, sha256 or None]``.

    Parameters
    ----------
    path : str or path-like
        The file.
    content : bool
        Also hash its bytes (files up to :data:`CONTENT_HASH_MAX_BYTES`):
        catches an edit that keeps the size within the file system's
        timestamp resolution.

    Returns
    -------
    list or None
        None when the file cannot be read (gone, no permission).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from granosc.cache import fingerprint
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "law.py"
    >>> _ = f.write_text("A = 1\\n")
    >>> before = fingerprint(f, content=True)
    >>> before[1], len(before[3])
    (6, 64)
    >>> _ = f.write_text("A = 2\\n")                 # same size
    >>> fingerprint(f, content=True)[3] == before[3]
    False
    """
    name = os.fspath(path)
    try:
        st = os.stat(name)
        digest = None
        if content and st.st_size <= CONTENT_HASH_MAX_BYTES:
            with open(name, "rb") as fh:
                digest = hashlib.sha256(fh.read()).hexdigest()
    except OSError:
        return None
    return [name, st.st_size, st.st_mtime_ns, digest]


def _entry_path(namespace: str, material: Any) -> Path:
    if not namespace.isidentifier():
        raise ValueError(f"cache namespace {namespace!r}: expected an identifier")
    return cache_dir() / namespace / f"{key_hash(material)}.json"


def _still(recorded: Any) -> bool:
    """Whether the file a recorded fingerprint names is as it was."""
    if not isinstance(recorded, list) or len(recorded) != 4 or not isinstance(recorded[0], str):
        return False
    return fingerprint(recorded[0], content=recorded[3] is not None) == recorded


def read(namespace: str, material: Any) -> Any | None:
    """The value stored for ``material``, or None on a miss.

    Parameters
    ----------
    namespace : str
        Which cache (``"listing"``): a subdirectory of :func:`cache_dir`.
    material : JSON-ready data
        The key material, as given to :func:`write`.

    Returns
    -------
    JSON data or None
        None when the cache is off, there is no entry, the entry cannot be
        read or parsed, is of another format or key, or a file it depends
        on changed.  Never raises for the cache's own state.

    Raises
    ------
    granosc.ConfigError
        When ``GRANOSC_NO_CACHE`` is neither on nor off.

    Examples
    --------
    >>> import os, tempfile
    >>> from unittest import mock
    >>> from granosc import cache
    >>> with mock.patch.dict(os.environ, GRANOSC_CACHE_DIR=tempfile.mkdtemp()):
    ...     cache.read("demo", {"anything": 1}) is None
    True
    """
    if not enabled():
        return None
    try:
        path = _entry_path(namespace, material)
        entry = json.loads(path.read_bytes())
        if (
            not isinstance(entry, dict)
            or entry.get("format") != CACHE_FORMAT
            or _canonical(entry.get("key")) != _canonical(material)
        ):
            return None
        files = entry.get("files")
        if not isinstance(files, list) or not all(_still(f) for f in files):
            return None
        return entry.get("value")
    except (OSError, ValueError, TypeError, RecursionError):  # absent, unreadable or corrupt: a miss
        return None


def write(
    namespace: str, material: Any, value: Any, files: Iterable[tuple[str, bool]] = (), since: int | None = None
) -> bool:
    """Store ``value`` for ``material``; False (in silence) when it cannot be stored.

    Parameters
    ----------
    namespace : str
        Which cache: a subdirectory of :func:`cache_dir`.
    material : JSON-ready data
        The key material (see :func:`key_hash`).
    value : JSON-ready data
        The answer; it must survive ``json.dumps`` (no NaN) or nothing is
        stored.
    files : iterable of (str, bool)
        The files the value was computed from, each with whether to hash its
        content (:func:`fingerprint`); the entry is a miss once one changes.
    since : int, optional
        When the computation began (``time.time_ns()``): a file modified
        since then (less :data:`TIMESTAMP_SLACK_NS`) may have changed under
        it, and the value is not stored.

    Returns
    -------
    bool
        Whether the entry was written.

    Raises
    ------
    granosc.ConfigError
        When ``GRANOSC_NO_CACHE`` is neither on nor off.

    Examples
    --------
    >>> import os, pathlib, tempfile
    >>> from unittest import mock
    >>> from granosc import cache
    >>> source = pathlib.Path(tempfile.mkdtemp()) / "source.txt"
    >>> _ = source.write_text("one")
    >>> with mock.patch.dict(os.environ, GRANOSC_CACHE_DIR=tempfile.mkdtemp()):
    ...     written = cache.write("demo", "key", {"n": 1}, files=[(str(source), True)])
    ...     found = cache.read("demo", "key")
    ...     _ = source.write_text("two")                # the file it came from changed: a miss
    ...     changed = cache.read("demo", "key")
    ...     nan = cache.write("demo", "key", float("nan"))  # not plain JSON: not stored, no error
    >>> written, found, changed, nan
    (True, {'n': 1}, None, False)
    """
    if not enabled():
        return False
    try:
        prints = []
        for name, content in files:
            fp = fingerprint(name, content)
            if fp is None or (since is not None and fp[2] >= since - TIMESTAMP_SLACK_NS):
                return False
            prints.append(fp)
        text = json.dumps(
            {"format": CACHE_FORMAT, "key": material, "files": prints, "value": value},
            allow_nan=False,
            separators=(",", ":"),
        )
        path = _entry_path(namespace, material)
        path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        # not granosc.io.atomic (a layer above): a cache entry needs no fsync and stays private (mkstemp's 0600)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem[:16]}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
        _prune(path.parent)
        return True
    except (OSError, ValueError, TypeError, RecursionError):  # unwritable, full, or not plain data: skip
        return False


def _prune(directory: Path) -> None:
    """Keep the newest :data:`MAX_ENTRIES` entries of a namespace."""
    entries = []
    for item in os.scandir(directory):
        if item.name.endswith(".json") and not item.name.startswith("."):
            with contextlib.suppress(OSError):
                entries.append((item.stat().st_mtime_ns, item.path))
    for _, old in sorted(entries, reverse=True)[MAX_ENTRIES:]:
        with contextlib.suppress(OSError):
            os.unlink(old)


# -- sympy expressions as key material and as values ------------------------------------------
#
# sympy is imported inside these functions, not with the module: ``granosc --help`` and a cached
# ``granosc laws`` import this module without sympy.

#: Where the classes of an expression :func:`expression_key` and :func:`expression_from_text` accept
#: are defined: sympy's core, its elementary and special functions, its logic (Piecewise conditions).
_SYMPY_MODULES = ("sympy.core.", "sympy.functions.", "sympy.logic.")

#: The atoms ``srepr`` writes as bare names.
_SYMPY_NAMES = (
    "oo",
    "zoo",
    "nan",
    "pi",
    "E",
    "I",
    "true",
    "false",
    "EulerGamma",
    "Catalan",
    "GoldenRatio",
    "TribonacciConstant",
)

#: A number as ``srepr`` writes a ``Float``'s digits.
_FLOAT_TEXT = re.compile(r"-?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?", re.I)


def _refused(cls: type) -> str | None:
    """Why an expression of class ``cls`` cannot be named exactly across
    processes (a key) or rebuilt from text (a value), or None when it can."""
    import sympy as sp
    from sympy.core.function import AppliedUndef

    if (issubclass(cls, (sp.Symbol, AppliedUndef)) and cls is not sp.Symbol) or cls in (sp.Function, sp.WildFunction):
        return f"a {cls.__name__} (its identity is the process's)"
    if not (cls.__module__ or "").startswith(_SYMPY_MODULES):
        return f"a {cls.__name__} from {cls.__module__}"
    return None


def expression_key(expr: Any) -> str:
    """A digest of a sympy expression's exact tree, as key material.

    Two expressions have the same digest when they are the same tree: the
    same classes, in the same order of arguments, the same symbols (names
    and assumptions) and the same numbers (a ``Float`` with its precision,
    to the bit): what ``sympy.srepr`` writes, for a fraction of its time
    (a shared subtree is read once: the cubic's ``branches`` pressure,
    2671 nodes, takes 0.4 ms against 26 ms for ``srepr``).

    Parameters
    ----------
    expr : sympy.Basic or number
        A Python number is taken as sympy takes it (``sympify``).

    Returns
    -------
    str
        64 hexadecimal digits (SHA-256).

    Raises
    ------
    TypeError
        ``expr`` holds what has no identity beyond this process (a
        ``Dummy``, a ``Wild``, an undefined function) or a class from
        outside sympy's core, functions and logic: such an expression is no
        key, and its caller computes without the cache.

    Examples
    --------
    >>> import sympy as sp
    >>> from granosc.cache import expression_key
    >>> x = sp.Symbol("x", positive=True)
    >>> expression_key(2 * x + 1) == expression_key(1 + x * 2)        # one tree
    True
    >>> expression_key(x) == expression_key(sp.Symbol("x"))           # other assumptions
    False
    >>> expression_key(sp.Float(0.1)) == expression_key(sp.Float("0.1", 30))  # other precision
    False
    >>> expression_key(sp.Dummy("x"))
    Traceback (most recent call last):
    ...
    TypeError: no key for a Dummy (its identity is the process's)
    """
    import sympy as sp

    memo: dict[int, str] = {}

    def walk(e: Any) -> str:
        done = memo.get(id(e))  # the tree holds every node alive while it is walked: ids are not reused
        if done is not None:
            return done
        why = _refused(type(e))
        if why is not None:
            raise TypeError(f"no key for {why}")
        if e.args:
            cls = type(e)
            text = f"{cls.__module__}.{cls.__qualname__}(" + ",".join(walk(a) for a in e.args) + ")"
            done = hashlib.sha256(text.encode("utf-8")).hexdigest()
        else:  # an atom: its srepr names it exactly (a Symbol with its assumptions, a Float to the bit)
            done = sp.srepr(e)
        memo[id(e)] = done
        return done

    try:
        root = sp.sympify(expr, strict=True)  # strict: a string is refused, not parsed
    except sp.SympifyError:
        raise TypeError(f"no key for a {type(expr).__name__}: not a sympy expression") from None
    return hashlib.sha256(walk(root).encode("utf-8")).hexdigest()


#: The first item of :func:`expression_text`'s JSON: its layout.
_TEXT_FORMAT = "granosc-expression-1"


def _atom_from_srepr(text: str) -> Any:
    """The atom (a Symbol, a number, a named constant) ``sympy.srepr`` wrote,
    rebuilt by parsing ``text``, never by evaluating it."""
    import ast

    import sympy as sp

    def refuse(node: ast.AST) -> ValueError:
        return ValueError(f"not a sympy atom as srepr writes it: {type(node).__name__}")

    def constant(node: ast.AST, kinds: tuple[type, ...]) -> Any:
        if isinstance(node, ast.Constant) and type(node.value) in kinds:
            return node.value
        if (
            isinstance(node, ast.UnaryOp)
            and isinstance(node.op, ast.USub)
            and isinstance(node.operand, ast.Constant)
            and type(node.operand.value) is int
            and int in kinds
        ):
            return -node.operand.value
        raise refuse(node)

    node = ast.parse(text, mode="eval").body
    negative = False
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and isinstance(node.operand, ast.Name):
        negative, node = True, node.operand  # -oo
    if isinstance(node, ast.Name):
        if node.id not in _SYMPY_NAMES:
            raise ValueError(f"not a sympy atom as srepr writes it: the name {clip(node.id)}")
        atom = getattr(
            sp.S,
            {
                "oo": "Infinity",
                "zoo": "ComplexInfinity",
                "nan": "NaN",
                "pi": "Pi",
                "E": "Exp1",
                "I": "ImaginaryUnit",
            }.get(node.id, node.id),
        )
        return -atom if negative else atom
    if not isinstance(node, ast.Call):
        raise refuse(node)
    if not isinstance(node.func, ast.Name):
        raise ValueError(f"not a sympy atom as srepr writes it: a call of {type(node.func).__name__}")
    name = node.func.id
    atoms = {"Symbol": sp.Symbol, "Float": sp.Float, "Integer": sp.Integer, "Rational": sp.Rational}
    cls = atoms.get(name)
    if cls is None:
        raise ValueError(f"not a sympy atom as srepr writes it: the call {clip(name)}")
    if cls in (sp.Symbol, sp.Float):
        if len(node.args) != 1:
            raise refuse(node)
        args = [constant(node.args[0], (str,))]
        if cls is sp.Float and not _FLOAT_TEXT.fullmatch(args[0]):
            raise ValueError(f"not a sympy atom as srepr writes it: Float({clip(repr(args[0]))})")
    else:
        args = [constant(a, (int,)) for a in node.args]
    keywords = {}
    for kw in node.keywords:  # srepr writes a Symbol's assumptions and a Float's precision, no other
        if kw.arg is None or cls not in (sp.Symbol, sp.Float) or (cls is sp.Float and kw.arg != "precision"):
            raise ValueError(f"not a sympy atom as srepr writes it: the keyword {kw.arg} of {name}")
        keywords[kw.arg] = constant(kw.value, (bool,) if cls is sp.Symbol else (int,))
    return cls(*args, **keywords)


def expression_from_text(text: str) -> Any:
    """The sympy expression :func:`expression_text` wrote, rebuilt without evaluating code.

    The text is JSON: each distinct node of the tree once, children before
    parents, a composite node as its class's name and its children's
    places, an atom as ``sympy.srepr`` writes it (a ``Symbol`` with its
    assumptions, a ``Float`` with its precision), parsed (``ast``), never
    evaluated.  Only sympy's classes (its core, functions and logic) are
    called, with ``evaluate=False`` where they take it (the tree is in
    sympy's canonical form already: evaluating it again would cost what
    computing it did).

    Parameters
    ----------
    text : str
        As :func:`expression_text` gives.

    Returns
    -------
    sympy.Basic

    Raises
    ------
    ValueError
        For anything else (another class, a call in an atom, a child that is
        not an earlier node, malformed JSON): an entry that does not rebuild
        is a miss.

    Examples
    --------
    >>> import json
    >>> from granosc.cache import expression_from_text
    >>> nodes = [["a", "Integer(2)"], ["a", "Symbol('x', positive=True)"], ["Mul", [0, 1]]]
    >>> expression_from_text(json.dumps(["granosc-expression-1", nodes]))
    2*x
    >>> expression_from_text(json.dumps(["granosc-expression-1", [["a", "__import__('os').getcwd()"]]]))
    Traceback (most recent call last):
    ...
    ValueError: not a sympy atom as srepr writes it: a call of Attribute
    """
    import sympy as sp
    from sympy.functions.elementary.piecewise import ExprCondPair

    try:
        try:
            data = json.loads(text)
        except ValueError:
            raise ValueError("not an expression of granosc's cache: not JSON") from None
        if not (
            isinstance(data, list)
            and len(data) == 2
            and data[0] == _TEXT_FORMAT
            and isinstance(data[1], list)
            and data[1]
        ):
            raise ValueError(f"not an expression of granosc's cache (expected [{_TEXT_FORMAT!r}, nodes])")
        built: list[Any] = []
        for node in data[1]:
            if not (isinstance(node, list) and len(node) == 2 and isinstance(node[0], str)):
                raise ValueError("not an expression of granosc's cache: a node is not [name, content]")
            name, content = node
            if name == "a":
                if not isinstance(content, str):
                    raise ValueError("not an expression of granosc's cache: an atom is not text")
                built.append(_atom_from_srepr(content))
                continue
            cls = ExprCondPair if name == "ExprCondPair" else getattr(sp, name, None)
            if not (isinstance(cls, type) and issubclass(cls, sp.Basic)) or _refused(cls) is not None:
                raise ValueError(f"not an expression of granosc's cache: the class {clip(name)}")
            if not (isinstance(content, list) and all(type(i) is int and 0 <= i < len(built) for i in content)):
                raise ValueError(f"not an expression of granosc's cache: {clip(name)}'s children are not earlier nodes")
            args = [built[i] for i in content]
            try:
                built.append(cls(*args, evaluate=False))
            except TypeError:  # a class without the option (ExprCondPair)
                built.append(cls(*args))
        return built[-1]
    except ValueError:
        raise
    except RecursionError:
        raise ValueError("not an expression of granosc's cache: nested too deep") from None
    except Exception as exc:  # a class refusing its arguments, a syntax error in an atom
        raise ValueError(f"not an expression of granosc's cache: {type(exc).__name__}: {clip(str(exc))}") from None


def expression_text(expr: Any) -> str:
    """A sympy expression as text a cache entry can hold (JSON), checked to
    rebuild (:func:`expression_from_text`) to the same tree.

    Each distinct node (a subexpression shared by several parents, as a
    slope in the cubic's derived roots, is one node) is written once: the
    cubic's symbolic ``nu_b``, 2.2e4 characters of ``srepr``, rebuilds in a
    few milliseconds.

    Parameters
    ----------
    expr : sympy.Basic

    Returns
    -------
    str

    Raises
    ------
    TypeError
        When it would not rebuild to the same tree (a ``Dummy``, an
        undefined function, a class the reader refuses, a tree sympy would
        write otherwise if built again): such a value is not stored.

    Examples
    --------
    >>> import sympy as sp
    >>> from granosc.cache import expression_from_text, expression_text
    >>> x = sp.Symbol("x", positive=True)
    >>> p = sp.Piecewise((x**2 / 3, x < sp.Rational(1, 2)), (sp.Float("0.25"), True))
    >>> expression_from_text(expression_text(p)) == p
    True
    >>> expression_text(sp.Dummy("y") + 1)
    Traceback (most recent call last):
    ...
    TypeError: _y + 1 does not rebuild: no key for a Dummy (its identity is the process's)
    """
    import sympy as sp

    places: dict[int, int] = {}
    nodes: list[list[Any]] = []

    def walk(e: Any) -> int:
        place = places.get(id(e))  # the tree holds every node alive: ids are not reused
        if place is not None:
            return place
        why = _refused(type(e))
        if why is not None:
            raise TypeError(f"no key for {why}")
        if e.args:
            cls = type(e)
            if getattr(sp, cls.__name__, None) is not cls and cls.__name__ != "ExprCondPair":
                raise TypeError(f"no text for a {cls.__name__}: not a class of sympy's namespace")
            nodes.append([cls.__name__, [walk(a) for a in e.args]])
        else:
            nodes.append(["a", sp.srepr(e)])
        places[id(e)] = len(nodes) - 1
        return places[id(e)]

    try:
        walk(expr)
        text = json.dumps([_TEXT_FORMAT, nodes], separators=(",", ":"))
        rebuilt = expression_from_text(text)
        same = type(rebuilt) is type(expr) and expression_key(rebuilt) == expression_key(expr)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{clip(expr)} does not rebuild: {exc}") from None
    if not same:
        raise TypeError(f"{clip(expr)} does not rebuild to the same tree")
    return text
