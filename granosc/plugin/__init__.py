"""The plugin layer: hook specifications, the registry and its validation.

Owns the pluggy project ``granosc`` (:data:`hookimpl`, the hook specs in
:mod:`.hookspecs`), the :class:`Registry` that loads the shipped plugins
(``granosc_plugins``) and third-party ones (entry-point group ``granosc``)
in isolation, records who registered what and answers the rest of granosc's
questions about laws, relations and scenarios (:mod:`.registry`; its parts
in :mod:`.loading`, :mod:`.registration`, :mod:`.scenario_lookup`,
:mod:`.catalogue`, :mod:`.status` and :mod:`.environment`), the
checks run on everything a plugin registers (:mod:`.validation`), and what
``granosc laws`` lists, kept in the on-disk cache so that listing imports no
plugin while none changed (:mod:`.listing`).  No other part of granosc calls
``pm.hook``.  Importing this package imports pluggy only: the law types (and
sympy) load with the first plugin.

May import: :mod:`granosc.laws` (the types plugins register), the
foundation modules (:mod:`granosc.symbols`, :mod:`granosc.units`,
:mod:`granosc.cache`, :mod:`granosc.errors`), pluggy.  The test helpers for plugin authors use the
whole stack and so live above it, in :mod:`granosc.testing`.
"""

from .hookspecs import PROJECT, GranoscSpec, hookimpl, hookspec
from .registry import (
    DEFAULT_PLUGINS,
    PluginInfo,
    PluginStatus,
    PluginWarning,
    Registry,
    default_registry,
    get_registry,
    reset_registry,
)

__all__ = [
    "DEFAULT_PLUGINS",
    "PROJECT",
    "GranoscSpec",
    "PluginInfo",
    "PluginStatus",
    "PluginWarning",
    "Registry",
    "default_registry",
    "get_registry",
    "hookimpl",
    "hookspec",
    "reset_registry",
]
