"""Loading the plugins: the shipped ones, then the entry points of the group
``granosc``, each in isolation; disabled ones recorded, not imported.

:class:`PluginLoading` is the top part of
:class:`~granosc.plugin.registry.Registry` (see there): it makes the pluggy
manager, imports each plugin and hands it to
:class:`~granosc.plugin.registration.Registration`, times it (a slow
third-party plugin is warned about), and adds or removes plugins in process.
"""

from __future__ import annotations

import functools
import importlib
import os
import time
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import pluggy

from ..errors import PluginError, unknown_name
from .environment import granosc_version, plugin_entry_points
from .hookspecs import PROJECT, GranoscSpec
from .registration import Registration
from .status import KINDS, PluginInfo, PluginStatus, PluginWarning

if TYPE_CHECKING:
    from typing import Self

__all__ = [
    "DEFAULT_PLUGINS",
    "SHIPPED_DISTRIBUTION",
    "SHIPPED_PACKAGE",
    "SLOW_PLUGIN_SECONDS",
    "PluginLoading",
]

DEFAULT_PLUGINS: tuple[str, ...] = (
    "granosc_plugins.cubic",
    "granosc_plugins.contact",
    "granosc_plugins.kinetic",
    "granosc_plugins.hertz",
    "granosc_plugins.branches",
    "granosc_plugins.contraction",
    "granosc_plugins.scenarios",
)
"""The plugins granosc ships (module names), registered like any third-party
plugin, as distribution ``granosc``; the plugin's name is the last part.

Examples
--------
>>> from granosc.plugin.registry import DEFAULT_PLUGINS
>>> DEFAULT_PLUGINS[0]
'granosc_plugins.cubic'
"""


#: The distribution of the shipped plugins, as PluginInfo names it.
SHIPPED_DISTRIBUTION = "granosc"


SHIPPED_PACKAGE = "granosc_plugins"
"""The package the shipped plugins are installed as (``plugins/`` in a checkout).

Examples
--------
>>> from granosc.plugin.registry import DEFAULT_PLUGINS, SHIPPED_PACKAGE
>>> all(m.startswith(SHIPPED_PACKAGE + ".") for m in DEFAULT_PLUGINS)
True
"""


SLOW_PLUGIN_SECONDS = 1.0
"""A plugin from another distribution than granosc whose import and hooks
take longer than this (s) is named in a :class:`PluginWarning`: every command that reads laws waits for
it (``granosc plugins`` shows each plugin's time; ``Registry(slow_seconds=)``
changes the threshold).

Examples
--------
>>> from granosc.plugin.registry import SLOW_PLUGIN_SECONDS, Registry
>>> Registry(entry_points=False).slow_seconds == SLOW_PLUGIN_SECONDS
True
"""


def _shipped_installed() -> bool:
    try:
        importlib.import_module(SHIPPED_PACKAGE)  # its __init__ is a docstring: cheap
    except ModuleNotFoundError as exc:
        if exc.name == SHIPPED_PACKAGE:
            return False
        raise
    return True


def _package_dir() -> str:
    # this file is granosc/plugin/loading.py: three levels up is the directory that holds granosc
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class PluginLoading(Registration):
    """Loading plugins, and adding or removing one: the top part of
    :class:`~granosc.plugin.registry.Registry`."""

    #: Plugin or distribution names not to load (``Registry(disabled=)``).
    disabled: set[str]
    #: A plugin that takes longer than this to import and register (s) gets a PluginWarning.
    slow_seconds: float
    _builtins: tuple[str, ...]
    _entry_points: bool
    _loaded: bool

    def load(self) -> Self:
        """Load every plugin, once (later calls do nothing).

        The built-ins first, then the entry points of the group ``granosc``
        in name order; each in isolation (a broken one is skipped with a
        :class:`PluginWarning`).  The queries call it.

        Returns
        -------
        Registry
            This registry.

        Raises
        ------
        granosc.PluginError
            When a plugin is broken and the registry is strict (nothing is
            kept: the next call tries again), or granosc runs from a checkout
            that was never installed.

        Examples
        --------
        >>> from granosc.plugin.registry import Registry
        >>> reg = Registry(entry_points=False)
        >>> reg.load() is reg
        True
        """
        if self._loaded:
            return self
        self._loaded = True  # set first: add_plugin() calls load()
        try:
            self._load_all()
        except BaseException:
            # a strict failure must not leave a half-loaded registry behind
            self._reset()
            raise
        return self

    def _reset(self) -> None:
        self._pm = pluggy.PluginManager(PROJECT)
        self._pm.add_hookspecs(GranoscSpec)
        self._items = {k: {} for k in KINDS}
        self._origin = {}
        self._plugins = {}
        self._loaded = False
        self._validation_seconds = 0.0  # time spent in granosc's checks of what plugins register (s)

    def _load_all(self) -> None:
        version = granosc_version()
        if any(m.startswith(SHIPPED_PACKAGE + ".") for m in self._builtins) and not _shipped_installed():
            # a source checkout on sys.path that was never installed: one clear
            # message instead of a warning per shipped plugin and "known: none" later
            raise PluginError(
                f"the shipped laws and scenarios ({SHIPPED_PACKAGE}) are not installed: granosc is "
                f"imported from {_package_dir()}, a source checkout that was not installed; "
                "run 'pip install -e .' in it"
            )
        for module_name in self._builtins:
            short = module_name.rsplit(".", 1)[-1]
            self._load_one(
                short,
                SHIPPED_DISTRIBUTION,
                version,
                module_name,
                functools.partial(importlib.import_module, module_name),
            )
        if self._entry_points:
            for found in plugin_entry_points():
                ep = found.entry_point
                self._load_one(ep.name, found.distribution, found.version, ep.value, ep.load)

    def _load_one(self, name: str, dist: str, version: str, module: str, loader: Callable[[], Any]) -> PluginInfo:
        info = PluginInfo(name=name, distribution=dist, version=version, module=module)
        if name in self._plugins:
            info.status, info.error = PluginStatus.SKIPPED, f"a plugin called {name!r} is loaded already"
            self._fail(info)
            return info
        self._plugins[name] = info
        if name in self.disabled or dist in self.disabled:
            info.status = PluginStatus.DISABLED
            return info
        began, checked_before = time.perf_counter(), self._validation_seconds
        try:
            obj = loader()
        except Exception as exc:  # a broken plugin must not take the host down
            info.load_seconds = time.perf_counter() - began
            info.status, info.error = PluginStatus.SKIPPED, f"import failed: {type(exc).__name__}: {exc}"
            self._fail(info)
            return info
        self._register_object(obj, info)
        info.load_seconds = time.perf_counter() - began - (self._validation_seconds - checked_before)
        if info.distribution != SHIPPED_DISTRIBUTION and info.load_seconds > self.slow_seconds:
            # (the shipped plugins' time is granosc's own start-up: the scenarios import the analysis layer)
            # every command that needs the registry waits for it: name it, and say how to go without it
            warnings.warn(
                f"granosc plugin {info.name!r} from distribution {info.distribution} took "
                f"{info.load_seconds:.2g} s to load (more than {self.slow_seconds:g} s); every command "
                f"that reads laws waits for it: GRANOSC_DISABLE_PLUGINS={info.name} turns it off",
                PluginWarning,
                stacklevel=3,
            )
        return info

    def add_plugin(
        self, obj: Any, name: str | None = None, *, distribution: str = "(in process)", version: str = ""
    ) -> PluginInfo:
        """Register a plugin object directly, as the test helpers do.

        Parameters
        ----------
        obj : module or object
            A module, class or instance with hook implementations.
        name : str, optional
            Its plugin name; default the module's ``__name__`` (or the class
            name).
        distribution : str
            The origin recorded for what it registers (default ``"(in
            process)"``).
        version : str
            That distribution's version (default empty).

        Returns
        -------
        PluginInfo
            Its status and what it registered; a rejected plugin leaves no
            trace in the registry.

        Raises
        ------
        granosc.PluginError
            When ``name`` is taken, or the plugin is broken and the registry
            is strict (otherwise a :class:`PluginWarning`).

        Examples
        --------
        >>> import types
        >>> import granosc
        >>> from granosc.plugin.registry import Registry
        >>> plugin = types.ModuleType("deeper")
        >>> @granosc.hookimpl
        ... def granosc_register_scenarios(register):
        ...     register(granosc.Scenario(name="deeper", summary="fig6, 50 d deep", text='extends = "fig6"'))
        >>> plugin.granosc_register_scenarios = granosc_register_scenarios
        >>> reg = Registry(entry_points=False)
        >>> reg.add_plugin(plugin, distribution="mine").provides["scenario"]
        ['deeper']
        >>> reg.origin("scenario", "deeper").distribution
        'mine'
        """
        self.load()
        name = name or getattr(obj, "__name__", None) or type(obj).__name__
        if name in self._plugins:
            raise PluginError(f"plugin {name!r} is registered already (from {self._plugins[name].distribution})")
        info = PluginInfo(
            name=name, distribution=distribution, version=version, module=getattr(obj, "__name__", type(obj).__name__)
        )
        self._plugins[name] = info
        try:
            self._register_object(obj, info)
        finally:
            if info.status != PluginStatus.LOADED:  # a rejected in-process plugin leaves no trace
                del self._plugins[name]
        return info

    def remove_plugin(self, name: str) -> None:
        """Forget a plugin and everything it registered.

        Parameters
        ----------
        name : str
            The plugin's name (:attr:`PluginInfo.name`).

        Raises
        ------
        granosc.UnknownNameError
            When no plugin has that name (the message lists those known).

        Examples
        --------
        >>> from granosc.plugin.registry import Registry
        >>> reg = Registry(entry_points=False).load()     # it does not load by itself
        >>> reg.remove_plugin("contact")
        >>> "linear_contact" in reg.names("law")
        False
        """
        info = self._plugins.pop(name, None)
        if info is None:
            raise unknown_name("plugin", name, self._plugins)
        for kind in KINDS:
            for item in info.provides[kind]:
                self._items[kind].pop(item, None)
                self._origin.pop((kind, item), None)
        plugin = self._pm.get_plugin(name)
        if plugin is not None:
            self._pm.unregister(plugin, name=name)
