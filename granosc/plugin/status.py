"""What granosc knows of each plugin: the kinds of item a plugin registers,
what became of the plugin (:class:`PluginStatus`, :class:`PluginInfo`) and
the warning a skipped one gives (:class:`PluginWarning`).

Plain data, importable without pluggy or sympy; re-exported by
:mod:`granosc.plugin.registry`, where users import them from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..kinds import Kind

__all__ = ["KINDS", "PluginInfo", "PluginStatus", "PluginWarning"]

KINDS = ("law", "relation", "scenario")
"""The kinds of item a plugin registers, one hook each.

Examples
--------
>>> from granosc.plugin.registry import KINDS
>>> KINDS
('law', 'relation', 'scenario')
"""


class PluginWarning(UserWarning):
    """A plugin was skipped: it failed to load or registered garbage.

    The host goes on without it (the CLI prints ``granosc: warning: ...``);
    with ``GRANOSC_STRICT_PLUGINS=1`` the failure is a
    :class:`granosc.PluginError` instead.

    Parameters
    ----------
    message : str
        Names the plugin, its distribution and version, and the reason.

    Examples
    --------
    >>> import types, warnings
    >>> import granosc
    >>> from granosc.plugin.registry import PluginWarning, Registry
    >>> broken = types.ModuleType("broken_hooks")
    >>> @granosc.hookimpl
    ... def granosc_register_laws(register):
    ...     register("not a LawSpec")
    >>> broken.granosc_register_laws = granosc_register_laws
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     info = Registry(builtins=(), entry_points=False, strict=False).add_plugin(broken, "broken")
    >>> caught[0].category is PluginWarning, info.status
    (True, 'skipped')
    """


class PluginStatus(Kind):
    """What became of a plugin (``PluginInfo.status``; a ``str``).

    Examples
    --------
    >>> from granosc.plugin.registry import PluginStatus
    >>> [str(s) for s in PluginStatus]
    ['loaded', 'skipped', 'disabled']
    """

    #: It registered everything it gave.
    LOADED = "loaded"
    #: It failed to import, raised in a hook or registered something malformed.
    SKIPPED = "skipped"
    #: ``GRANOSC_DISABLE_PLUGINS`` names it or its distribution.
    DISABLED = "disabled"


@dataclass
class PluginInfo:
    """What granosc knows of one plugin (``granosc plugins`` prints these).

    Parameters
    ----------
    name : str
        The plugin's name: its entry-point name, the last part of a shipped
        module's name, or the name given to :meth:`Registry.add_plugin`.
    distribution : str
        The distribution it came from (``granosc`` for the shipped ones).
    version : str
        That distribution's version.
    module : str
        The module (entry-point value) holding its hooks.
    status : PluginStatus
        Loaded, skipped or disabled.
    error : str
        Why it was skipped (empty otherwise).
    provides : dict of str to list of str
        The names it registered, by kind (``"law"``, ``"relation"``,
        ``"scenario"``).
    load_seconds : float
        How long its import and its hooks took, s, without granosc's own
        checks of what it registered (0 for a disabled one); past
        :data:`SLOW_PLUGIN_SECONDS` it is warned about.

    Examples
    --------
    >>> import granosc
    >>> info = granosc.get_registry().origin("law", "cubic")
    >>> info.name, info.distribution, info.status, "cubic" in info.provides["law"]
    ('cubic', 'granosc', 'loaded', True)
    """

    name: str
    distribution: str
    version: str
    module: str
    status: PluginStatus = PluginStatus.LOADED
    error: str = ""
    provides: dict[str, list[str]] = field(default_factory=lambda: {k: [] for k in KINDS})
    load_seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON (``granosc plugins --json``).

        Returns
        -------
        dict
            Every field; ``provides`` copied.

        Examples
        --------
        >>> import granosc
        >>> sorted(granosc.get_registry().origin("law", "cubic").to_dict())
        ['distribution', 'error', 'load_seconds', 'module', 'name', 'provides', 'status', 'version']
        """
        return {
            "name": self.name,
            "distribution": self.distribution,
            "version": self.version,
            "module": self.module,
            "status": self.status,
            "error": self.error,
            "provides": {k: list(v) for k, v in self.provides.items()},
            "load_seconds": self.load_seconds,
        }
