"""The plugin registry: which laws, relations and scenarios exist, and who
provided them.

Built-in plugins (the modules of ``granosc_plugins``) go through the same path
as third-party ones; third-party plugins come from the entry-point group
``granosc``.  Nothing is discovered at import time: the first call to
:func:`get_registry` loads the plugins, once.

Each plugin is loaded and asked to register in isolation.  A plugin that
fails to import, raises in a hook, or registers something malformed or a
duplicate name is skipped whole, with a :class:`PluginWarning` naming it and
its distribution; the host goes on with the rest.  With
``GRANOSC_STRICT_PLUGINS=1`` such a failure raises :class:`PluginError`
instead (for plugin authors).  ``GRANOSC_DISABLE_PLUGINS=name,other`` blocks
plugins by entry-point or distribution name.

The rest of granosc never calls ``pm.hook`` itself: it asks the registry.

:class:`Registry` is the one class users see.  It is made of parts, one
module each, each built on the one before it here: :mod:`.catalogue` (the
registered items and who gave them; laws and relations by name),
:mod:`.scenario_lookup` (scenarios, the default ones), :mod:`.registration`
(a plugin's hook results checked, kept whole or the plugin skipped; strict
mode) and :mod:`.loading` (the shipped plugins and the entry points, disabled
ones, timing).  What a plugin is and became of lives in :mod:`.status`, the
environment's switches and granosc's version in :mod:`.environment`; this
module re-exports every name it held before the split, and holds the
process-wide registry.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable

from .environment import disabled_from_env, granosc_version, strict_from_env
from .loading import DEFAULT_PLUGINS, SLOW_PLUGIN_SECONDS, PluginLoading
from .loading import SHIPPED_DISTRIBUTION as SHIPPED_DISTRIBUTION  # re-exported: importable from here as before
from .loading import SHIPPED_PACKAGE as SHIPPED_PACKAGE  # re-exported
from .status import KINDS as KINDS  # re-exported
from .status import PluginInfo, PluginStatus, PluginWarning

__all__ = [
    "DEFAULT_PLUGINS",
    "SLOW_PLUGIN_SECONDS",
    "PluginInfo",
    "PluginWarning",
    "PluginStatus",
    "Registry",
    "default_registry",
    "disabled_from_env",
    "get_registry",
    "get_registry_and_warnings",
    "granosc_version",
    "process_registry",
    "reset_registry",
    "strict_from_env",
]


class Registry(PluginLoading):
    """Laws, relations and scenarios from all plugins.

    Parameters
    ----------
    builtins : iterable of str
        Module names of the built-in plugins (default :data:`DEFAULT_PLUGINS`).
    entry_points : bool
        Whether to load third-party plugins from the entry-point group.
    strict : bool, optional
        Raise on a broken plugin instead of skipping it; default from
        ``GRANOSC_STRICT_PLUGINS``.
    disabled : iterable of str, optional
        Plugin or distribution names not to load; default from
        ``GRANOSC_DISABLE_PLUGINS``.
    slow_seconds : float
        A plugin that takes longer than this to load (s) is named in a
        :class:`PluginWarning` (default :data:`SLOW_PLUGIN_SECONDS`).

    Raises
    ------
    granosc.PluginError
        When ``GRANOSC_STRICT_PLUGINS`` is neither on nor off.

    Examples
    --------
    Most code asks for the process-wide registry (:func:`get_registry`); a
    registry of one's own is for tests and tools:

    >>> from granosc.plugin.registry import Registry
    >>> reg = Registry(entry_points=False)        # the shipped plugins only
    >>> "cubic" in reg.names("law"), reg.origin("law", "cubic").distribution
    (True, 'granosc')
    """

    def __init__(
        self,
        builtins: Iterable[str] = DEFAULT_PLUGINS,
        *,
        entry_points: bool = True,
        strict: bool | None = None,
        disabled: Iterable[str] | None = None,
        slow_seconds: float = SLOW_PLUGIN_SECONDS,
    ) -> None:
        self._builtins = tuple(builtins)
        self.slow_seconds = slow_seconds
        self._entry_points = entry_points
        self.strict = strict_from_env() if strict is None else strict
        if disabled is None:
            disabled = disabled_from_env()
        self.disabled = {x for x in disabled if x}
        self._reset()


_REGISTRY: Registry | None = None


def get_registry() -> Registry:
    """The process-wide registry, loaded on first use (also ``granosc.get_registry``).

    Returns
    -------
    Registry
        The same object until :func:`reset_registry`.

    Raises
    ------
    granosc.PluginError
        When a plugin is broken under ``GRANOSC_STRICT_PLUGINS=1``.

    Examples
    --------
    >>> from granosc.plugin.registry import get_registry
    >>> get_registry() is get_registry()
    True
    """
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = Registry()
    return _REGISTRY.load()


def get_registry_and_warnings() -> tuple[Registry, list[str]]:
    """The process-wide registry (:func:`get_registry`) and the messages of the
    :class:`PluginWarning` warnings that loading it gave, for a caller that prints
    them itself (the CLI: ``granosc: warning: ...`` on stderr).

    Every warning raised while loading is caught; those of other categories
    (a plugin's own ``DeprecationWarning``) are dropped, as a command's
    output is the listing and the plugin warnings only.  A registry loaded
    before gives no messages: they were given when it loaded.

    Returns
    -------
    tuple of (Registry, list of str)

    Raises
    ------
    granosc.PluginError
        When a plugin is broken under ``GRANOSC_STRICT_PLUGINS=1``.

    Examples
    --------
    >>> from granosc.plugin.registry import get_registry, get_registry_and_warnings
    >>> registry, messages = get_registry_and_warnings()
    >>> registry is get_registry(), messages
    (True, [])
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PluginWarning)
        registry = get_registry()
    return registry, [str(w.message) for w in caught if issubclass(w.category, PluginWarning)]


def process_registry() -> Registry | None:
    """The process-wide registry if one was made in this process, loaded or
    not, without making or loading one (None otherwise).

    Returns
    -------
    Registry or None

    Examples
    --------
    >>> from granosc.plugin.registry import get_registry, process_registry
    >>> process_registry() is get_registry()
    True
    """
    return _REGISTRY


def default_registry(registry: Registry | None = None) -> Registry:
    """``registry`` if given, else the process-wide one: every API function
    that takes an optional registry resolves it here.

    Parameters
    ----------
    registry : Registry, optional
        A registry of the caller's own.

    Returns
    -------
    Registry

    Examples
    --------
    >>> from granosc.plugin.registry import Registry, default_registry, get_registry
    >>> default_registry() is get_registry()
    True
    >>> mine = Registry(entry_points=False)
    >>> default_registry(mine) is mine
    True
    """
    return get_registry() if registry is None else registry


def reset_registry() -> None:
    """Forget the process-wide registry; the next :func:`get_registry` reloads
    (after changing ``GRANOSC_*`` environment variables, for instance).

    Tests use :func:`granosc.testing.isolated_registry`, which resets around
    a block and restores the environment.

    Returns
    -------
    None

    Examples
    --------
    >>> from granosc.plugin.registry import get_registry, reset_registry
    >>> before = get_registry()
    >>> reset_registry()
    >>> get_registry() is before
    False
    """
    global _REGISTRY
    _REGISTRY = None
