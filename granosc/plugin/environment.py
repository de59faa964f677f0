"""What the process's environment says about plugins: the switches
``GRANOSC_STRICT_PLUGINS`` and ``GRANOSC_DISABLE_PLUGINS`` (the defaults of
:class:`~granosc.plugin.registry.Registry`'s ``strict`` and ``disabled``) and
granosc's installed version, and the installed entry points of the group
``granosc`` (:func:`plugin_entry_points`).

Kept apart from the registry so that the modules which key a cache on
granosc's version (:mod:`.validation`, the array engine, the sweep stores)
and the listing's key read them without the registry's loading code (the
registry and the listing's key see the same entry points); the switches and
the version are re-exported by :mod:`granosc.plugin.registry`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import metadata

from ..cache import env_switch
from ..errors import PluginError
from .hookspecs import PROJECT

__all__ = ["PluginEntryPoint", "disabled_from_env", "granosc_version", "plugin_entry_points", "strict_from_env"]


def strict_from_env() -> bool:
    """Whether ``GRANOSC_STRICT_PLUGINS`` asks for strict loading (a broken
    plugin is an error): the default of :class:`Registry`'s ``strict``.

    Returns
    -------
    bool

    Raises
    ------
    granosc.PluginError
        When the variable is neither on nor off.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.plugin.registry import strict_from_env
    >>> with mock.patch.dict(os.environ, GRANOSC_STRICT_PLUGINS="1"):
    ...     strict_from_env()
    True
    >>> with mock.patch.dict(os.environ, GRANOSC_STRICT_PLUGINS="no"):
    ...     strict_from_env()
    False
    """
    return env_switch("GRANOSC_STRICT_PLUGINS", PluginError)


def disabled_from_env() -> set[str]:
    """The plugin and distribution names ``GRANOSC_DISABLE_PLUGINS`` blocks
    (comma-separated): the default of :class:`Registry`'s ``disabled``.

    Returns
    -------
    set of str

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from granosc.plugin.registry import disabled_from_env
    >>> with mock.patch.dict(os.environ, GRANOSC_DISABLE_PLUGINS="contact, granosc-example-plugin,"):
    ...     sorted(disabled_from_env())
    ['contact', 'granosc-example-plugin']
    """
    return {x.strip() for x in os.environ.get("GRANOSC_DISABLE_PLUGINS", "").split(",") if x.strip()}


def granosc_version() -> str:
    """The installed granosc distribution's version, as the shipped plugins' origin shows it.

    Returns
    -------
    str
        ``"unknown"`` when granosc runs without its distribution's metadata.

    Examples
    --------
    >>> import granosc
    >>> from granosc.plugin.registry import granosc_version
    >>> granosc_version() == granosc.__version__
    True
    """
    try:
        return metadata.version("granosc")
    except metadata.PackageNotFoundError:
        return "unknown"


@dataclass(frozen=True)
class PluginEntryPoint:
    """An installed entry point of the group ``granosc`` and the distribution that declares it.

    Parameters
    ----------
    entry_point : importlib.metadata.EntryPoint
        Its name is the plugin's; its value names the object holding the hooks.
    distribution : str
        The declaring distribution's name (``"unknown"`` for an entry point without one).
    version : str
        That distribution's version (``"unknown"`` likewise).

    Examples
    --------
    >>> from granosc.plugin.environment import plugin_entry_points
    >>> all(found.entry_point.group == "granosc" for found in plugin_entry_points())
    True
    """

    entry_point: metadata.EntryPoint
    distribution: str
    version: str


def plugin_entry_points() -> list[PluginEntryPoint]:
    """The entry points of the group ``granosc``, in the order the registry
    loads them (by name): read by the registry, which loads them, and by the
    key of the ``granosc laws`` listing, which must see the same ones.

    Returns
    -------
    list of PluginEntryPoint

    Examples
    --------
    >>> from granosc.plugin.environment import plugin_entry_points
    >>> names = [found.entry_point.name for found in plugin_entry_points()]
    >>> names == sorted(names)
    True
    """
    out = []
    for ep in sorted(metadata.entry_points(group=PROJECT), key=lambda e: e.name):
        dist = ep.dist.metadata["Name"] if ep.dist is not None else "unknown"
        ver = ep.dist.version if ep.dist is not None else "unknown"
        out.append(PluginEntryPoint(ep, dist, ver))
    return out
