"""What ``granosc laws`` lists, as plain data, kept in the on-disk cache.

A :class:`Listing` is every registered law, relation and scenario with the
plugin and distribution that gave it (each as ``granosc laws --json`` prints
it), and the warnings loading the plugins gave (a broken plugin skipped, a
slow one).  Making it imports every plugin, and so sympy: about a second.
:func:`laws_listing` keeps it in :mod:`granosc.cache` (namespace
``"listing"``) and gives it back without importing a plugin while nothing it
was made from has changed; a listing from the cache is the one the plugins
would give, to the byte.

What it was made from, all checked before a cached listing is used:

- the key (:func:`listing_key`): the listing's format, granosc's version,
  the Python (version, executable), ``sys.path`` with each directory's
  ``mtime_ns`` (a distribution installed or removed there changes it), the
  switches ``GRANOSC_STRICT_PLUGINS`` and ``GRANOSC_DISABLE_PLUGINS``, the
  shipped plugin modules, every entry point of the group ``granosc`` with
  its distribution and version, and the fingerprint (path, size,
  ``mtime_ns``, SHA-256 of the content) of every file of each plugin's
  package, found without importing it;
- the files of every module imported when it was made (sympy, pluggy,
  granosc's own, the plugins' dependencies: path, size, ``mtime_ns``; with
  the content hash for granosc's and the plugins' files).

The text of ``granosc laws`` needs no JSON records (each item's
``to_dict()``, with the LaTeX of every law: about 0.2 s of sympy), so its
listing is made and cached without them; ``granosc laws --json`` finds such an
entry wanting, makes the records and replaces it with a listing that serves
both.

A plugin whose registrations depend on anything else (an environment
variable of its own, the date) is listed as it was when the cache was
written; ``GRANOSC_NO_CACHE=1`` bypasses the cache.  When a plugin module
cannot be found without importing it, nothing is cached.

Examples
--------
>>> import os, tempfile
>>> from unittest import mock
>>> from granosc.plugin.listing import laws_listing
>>> with mock.patch.dict(os.environ, GRANOSC_CACHE_DIR=tempfile.mkdtemp()):
...     listing = laws_listing()
>>> [item.name for item in listing.items["law"]][:3]
['carnahan_starling', 'crystal_young_alder', 'cubic']
>>> listing.items["law"][2].plugin, listing.items["law"][2].record["distribution"], listing.warnings
('cubic', 'granosc', [])
"""

from __future__ import annotations

import importlib.util
import os
import sys
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .. import cache
from .environment import plugin_entry_points
from .registry import (
    DEFAULT_PLUGINS,
    KINDS,
    Registry,
    disabled_from_env,
    get_registry_and_warnings,
    granosc_version,
    process_registry,
    strict_from_env,
)

if TYPE_CHECKING:
    from importlib.machinery import ModuleSpec

__all__ = ["LISTING_FORMAT", "MAX_PLUGIN_FILES", "ListedItem", "Listing", "listing_of", "listing_key", "laws_listing"]

LISTING_FORMAT = 1
"""The layout of a :class:`Listing` in the cache: part of its key, so that a
granosc that lists differently never reads an older listing.

Examples
--------
>>> from granosc.plugin.listing import LISTING_FORMAT
>>> LISTING_FORMAT
1
"""

MAX_PLUGIN_FILES = 5000
"""The most files a plugin's package may hold for its listing to be cached:
each is fingerprinted on every ``granosc laws``; a plugin inside a larger
package is listed by importing it, every time.

Examples
--------
>>> from granosc.plugin.listing import MAX_PLUGIN_FILES
>>> MAX_PLUGIN_FILES
5000
"""

#: Directories of a package tree that are not its source (caches, version control).
_SKIPPED_DIRS = frozenset({"__pycache__", ".git", ".hg", ".svn", ".mypy_cache", ".pytest_cache", ".ruff_cache"})


_TEXT_FIELDS = ("name", "summary", "plugin", "distribution", "version")


@dataclass(frozen=True)
class ListedItem:
    """One registered law, relation or scenario, as ``granosc laws`` shows it.

    Parameters
    ----------
    name, summary : str
        Its registered name and one-line summary.
    plugin, distribution, version : str
        The plugin that registered it, and that plugin's distribution and version.
    parameters : tuple of str
        A law's parameter names (``LawSpec.parameters``); empty otherwise.
    constructions : tuple of str
        A law's construction names, the default first; empty otherwise.
    default : bool
        A scenario that is ``granosc run``'s default.
    record : dict or None
        What ``granosc laws --json`` prints for it: its ``to_dict()`` with
        ``plugin``, ``distribution`` and ``version``; None in a listing made
        without records (for the text, which needs none).

    Examples
    --------
    >>> from granosc.plugin.listing import ListedItem
    >>> item = ListedItem("wall", "a wall", "walls", "granosc-walls", "0.1", ("B", "nu_w"), ("default",))
    >>> ListedItem.from_dict(item.to_dict()) == item
    True
    """

    name: str
    summary: str
    plugin: str
    distribution: str
    version: str
    parameters: tuple[str, ...] = ()
    constructions: tuple[str, ...] = ()
    default: bool = False
    record: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the cache.

        Returns
        -------
        dict

        Examples
        --------
        >>> from granosc.plugin.listing import ListedItem
        >>> sorted(ListedItem("x", "an x", "p", "d", "1").to_dict())
        ['constructions', 'default', 'distribution', 'name', 'parameters', 'plugin', 'record', 'summary', 'version']
        """
        return {
            **{f: getattr(self, f) for f in _TEXT_FIELDS},
            "parameters": list(self.parameters),
            "constructions": list(self.constructions),
            "default": self.default,
            "record": self.record,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ListedItem:
        """The item of :meth:`to_dict`'s data.

        Parameters
        ----------
        data : dict
            As :meth:`to_dict` gives.

        Returns
        -------
        ListedItem

        Raises
        ------
        TypeError, KeyError
            ``data`` is not of that shape.

        Examples
        --------
        >>> from granosc.plugin.listing import ListedItem
        >>> ListedItem.from_dict({"name": "x", "summary": "", "plugin": "p", "distribution": "d", "version": "1",
        ...                       "parameters": ["A"], "constructions": [], "default": False,
        ...                       "record": None}).parameters
        ('A',)
        """
        text = [data[f] for f in _TEXT_FIELDS]
        name, summary, plugin, distribution, version = text
        parameters, constructions, default, record = (
            data["parameters"],
            data["constructions"],
            data["default"],
            data["record"],
        )
        if not (
            all(isinstance(x, str) for x in [*text, *parameters, *constructions])
            and isinstance(default, bool)
            and (record is None or isinstance(record, dict))
        ):
            raise TypeError("not a listed item")
        return cls(
            name, summary, plugin, distribution, version, tuple(parameters), tuple(constructions), default, record
        )


@dataclass(frozen=True)
class Listing:
    """Every registered law, relation and scenario, and the plugin warnings.

    Parameters
    ----------
    items : dict of str to list of ListedItem
        By kind (``"law"``, ``"relation"``, ``"scenario"``), each in name order.
    warnings : list of str
        The messages of the :class:`~granosc.plugin.registry.PluginWarning`
        warnings loading the plugins gave, in order (empty when the registry
        was loaded before).
    records : bool
        Whether every item holds its JSON record (see :func:`listing_of`).

    Examples
    --------
    >>> from granosc.plugin.listing import Listing
    >>> empty = Listing({"law": [], "relation": [], "scenario": []})
    >>> Listing.from_dict(empty.to_dict()) == empty
    True
    """

    items: dict[str, list[ListedItem]]
    warnings: list[str] = field(default_factory=list)
    records: bool = True

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the cache.

        Returns
        -------
        dict

        Examples
        --------
        >>> from granosc.plugin.listing import Listing
        >>> Listing({"law": [], "relation": [], "scenario": []}, ["a warning"]).to_dict()["warnings"]
        ['a warning']
        """
        return {
            "items": {kind: [i.to_dict() for i in self.items[kind]] for kind in KINDS},
            "warnings": list(self.warnings),
            "records": self.records,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Listing:
        """The listing of :meth:`to_dict`'s data.

        Parameters
        ----------
        data : dict
            As :meth:`to_dict` gives.

        Returns
        -------
        Listing

        Raises
        ------
        TypeError, KeyError
            ``data`` is not of that shape (a listing said to have records
            with an item without one included).

        Examples
        --------
        >>> from granosc.plugin.listing import Listing
        >>> Listing.from_dict({"items": {"law": [], "relation": [], "scenario": []}, "warnings": [],
        ...                    "records": True}).warnings
        []
        """
        found, records = data["warnings"], data["records"]
        items = {kind: [ListedItem.from_dict(i) for i in data["items"][kind]] for kind in KINDS}
        if not (all(isinstance(w, str) for w in found) and isinstance(records, bool)) or (
            records and any(i.record is None for kind in KINDS for i in items[kind])
        ):
            raise TypeError("not a listing")
        return cls(items, list(found), records)


def listing_of(registry: Registry, warnings: list[str] | None = None, records: bool = True) -> Listing:
    """The listing of a registry, made from its laws, relations and scenarios.

    Parameters
    ----------
    registry : Registry
        Loaded here if it was not.
    warnings : list of str, optional
        The plugin warnings its loading gave (see
        :func:`~granosc.plugin.registry.get_registry_and_warnings`).
    records : bool
        Also make each item's JSON record (``to_dict()``: the LaTeX of every
        law and relation, about 0.2 s of sympy for the shipped ones); the
        text needs none.

    Returns
    -------
    Listing

    Examples
    --------
    >>> from granosc.plugin.listing import listing_of
    >>> from granosc.plugin.registry import Registry
    >>> listing = listing_of(Registry(entry_points=False), records=False)
    >>> cubic = next(i for i in listing.items["law"] if i.name == "cubic")
    >>> cubic.parameters, cubic.distribution, cubic.record
    (('nu_a', 'nu_b', 'nu_c', 'C1'), 'granosc', None)
    """

    def listed(kind: str, item: Any, **text: Any) -> ListedItem:
        info = registry.origin(kind, item.name)
        origin = {"plugin": info.name, "distribution": info.distribution, "version": info.version}
        return ListedItem(
            item.name,
            item.summary,
            info.name,
            info.distribution,
            info.version,
            **text,
            record={**item.to_dict(), **origin} if records else None,
        )

    items = {
        "law": [
            listed(
                "law", spec, parameters=tuple(p.name for p in spec.parameters), constructions=spec.construction_names
            )
            for spec in registry.laws()
        ],
        "relation": [listed("relation", rel) for rel in registry.relations()],
        "scenario": [listed("scenario", sc, default=bool(sc.default)) for sc in registry.scenarios()],
    }
    return Listing(items, list(warnings or []), records)


def _find(module: str) -> ModuleSpec | None:
    """The spec of ``module``'s top-level package (or module), found without
    running any of its code; None when it cannot be found."""
    try:
        return importlib.util.find_spec(module.partition(".")[0])  # a top-level name: nothing is imported
    except Exception:  # not importable, a malformed name, a finder that refuses it: then nothing is cached
        return None


def _package_files(module: str) -> list[str] | None:
    """Every file of the package (or the module file) ``module`` belongs to,
    found without importing it; None when it cannot be found, or holds more
    than :data:`MAX_PLUGIN_FILES` files."""
    spec = _find(module)
    if spec is None:
        return None
    if spec.submodule_search_locations is None:  # a module of its own, one file
        return [spec.origin] if spec.origin and os.path.isfile(spec.origin) else None
    out: list[str] = []
    for root in spec.submodule_search_locations:
        for here, dirs, names in os.walk(root):
            dirs[:] = sorted(d for d in dirs if d not in _SKIPPED_DIRS and not d.startswith("."))
            out += (os.path.join(here, n) for n in sorted(names) if not n.endswith((".pyc", ".pyo")))
            if len(out) > MAX_PLUGIN_FILES:
                return None
    return out


def _entry_points() -> tuple[list[list[str]], list[str | None]]:
    """The entry points of the group ``granosc`` as the registry loads them
    (name, value, distribution, version), and their modules (None for a
    value that names none: the registry skips that plugin, with a warning)."""
    out: list[list[str]] = []
    modules: list[str | None] = []
    for found in plugin_entry_points():
        ep = found.entry_point
        out.append([ep.name, ep.value, found.distribution, found.version])
        try:
            modules.append(ep.module)
        except AttributeError:  # a malformed value: importlib's pattern does not match it
            modules.append(None)
    return out, modules


def listing_key() -> tuple[dict[str, Any], list[str]] | None:
    """The key material of the process-wide registry's listing, and the
    plugins' files (fingerprinted with their content in the key).

    Computed without importing a plugin: about 20 ms.

    Returns
    -------
    tuple of (dict, list of str) or None
        None when a plugin's module cannot be found without importing it
        (then the listing is not cached).

    Raises
    ------
    granosc.PluginError
        When ``GRANOSC_STRICT_PLUGINS`` is neither on nor off.

    Examples
    --------
    >>> from granosc.plugin.listing import listing_key
    >>> material, files = listing_key()
    >>> sorted(material)[:4]
    ['builtins', 'disabled', 'entry_points', 'format']
    >>> any(f.endswith("cubic.py") for f in files)
    True
    """
    strict, disabled = strict_from_env(), sorted(disabled_from_env())
    entry_points, modules = _entry_points()
    files: list[str] = []
    for module in [*DEFAULT_PLUGINS, *modules]:
        found = None if module is None else _package_files(module)
        if found is None:
            return None
        files += found
    files = sorted(set(files))
    plugin_prints = [cache.fingerprint(f, content=True) for f in files]
    if any(p is None for p in plugin_prints):
        return None
    path = []
    for entry in sys.path:
        try:
            path.append([entry, os.stat(entry or ".").st_mtime_ns])
        except OSError:
            path.append([entry, None])
    material = {
        "format": LISTING_FORMAT,
        "granosc": granosc_version(),
        "python": [sys.version, sys.executable],
        "path": path,
        "strict": strict,
        "disabled": disabled,
        "builtins": list(DEFAULT_PLUGINS),
        "entry_points": entry_points,
        "plugin_files": plugin_prints,
    }
    return material, files


def _imported_files() -> list[str]:
    """The files of every module imported in this process."""
    out = set()
    for module in list(sys.modules.values()):
        name = getattr(module, "__file__", None)
        if isinstance(name, str) and os.path.isfile(name):
            out.add(name)
    return sorted(out)


def laws_listing(records: bool = True) -> Listing:
    """The listing of the process-wide registry, from the cache when nothing
    it was made from has changed (see the module's docstring).

    When the process-wide registry exists already (a program that loaded it,
    a test that added an in-process plugin), it is listed as it is and the
    cache is not used.

    Parameters
    ----------
    records : bool
        Whether the items' JSON records are needed (``granosc laws --json``);
        a cached listing without them is then a miss, and the one made
        replaces it.  ``granosc laws`` needs none, and so does not pay for
        the LaTeX of every law.

    Returns
    -------
    Listing

    Raises
    ------
    granosc.PluginError
        When a plugin is broken under ``GRANOSC_STRICT_PLUGINS=1`` (such a
        listing is never cached), or a switch is neither on nor off.
    granosc.ConfigError
        When ``GRANOSC_NO_CACHE`` is neither on nor off.

    Examples
    --------
    >>> import os, tempfile
    >>> from unittest import mock
    >>> from granosc.plugin.listing import laws_listing
    >>> with mock.patch.dict(os.environ, GRANOSC_CACHE_DIR=tempfile.mkdtemp()):
    ...     listing = laws_listing(records=False)
    >>> "cubic" in [item.name for item in listing.items["law"]]
    True
    """
    if process_registry() is not None:
        return listing_of(*get_registry_and_warnings(), records=records)
    keyed = listing_key() if cache.enabled() else None
    if keyed is not None:
        data = cache.read("listing", keyed[0])
        if data is not None:
            try:
                found = Listing.from_dict(data)
            except (TypeError, KeyError, AttributeError, ValueError):  # a corrupt entry: computed again
                found = None
            if found is not None and (found.records or not records):
                return found
    began = time.time_ns()
    listing = listing_of(*get_registry_and_warnings(), records=records)
    if keyed is not None:
        # granosc's own files and the plugins' are hashed (edited here); the libraries' are known by size and mtime
        granosc_dir = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
        plugin_files = set(keyed[1])
        imported = [(f, f in plugin_files or f.startswith(granosc_dir)) for f in _imported_files()]
        cache.write("listing", keyed[0], listing.to_dict(), files=imported, since=began)
    return listing
