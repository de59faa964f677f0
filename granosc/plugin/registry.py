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
"""

from __future__ import annotations

import functools
import importlib
import os
import time
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from importlib import metadata
from typing import TYPE_CHECKING, Any

import pluggy

from ..cache import env_switch
from ..errors import GranoscError, PluginError, unknown_name
from ..kinds import Kind
from .hookspecs import PROJECT, GranoscSpec

if TYPE_CHECKING:  # annotations only: the law types (and sympy) load with the first plugin (_item_types)
    from ..laws import Law, LawSpec, Relation, Scenario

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

KINDS = ("law", "relation", "scenario")
"""The kinds of item a plugin registers, one hook each.

Examples
--------
>>> from granosc.plugin.registry import KINDS
>>> KINDS
('law', 'relation', 'scenario')
"""
_HOOKS = {
    "law": "granosc_register_laws",
    "relation": "granosc_register_relations",
    "scenario": "granosc_register_scenarios",
}


def _item_types() -> dict[str, type[Any]]:
    """The type each hook registers, by kind.  Imported when plugins load, not
    with this module: ``granosc --help`` and a cached ``granosc laws``
    import the registry without sympy."""
    from ..laws import LawSpec, Relation, Scenario

    return {"law": LawSpec, "relation": Relation, "scenario": Scenario}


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


def _shipped_installed() -> bool:
    try:
        importlib.import_module(SHIPPED_PACKAGE)  # its __init__ is a docstring: cheap
    except ModuleNotFoundError as exc:
        if exc.name == SHIPPED_PACKAGE:
            return False
        raise
    return True


def _package_dir() -> str:
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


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


class Registry:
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
        #: A plugin that takes longer than this to import and register (s) gets a PluginWarning.
        self.slow_seconds = slow_seconds
        self._entry_points = entry_points
        self.strict = strict_from_env() if strict is None else strict
        if disabled is None:
            disabled = disabled_from_env()
        self.disabled = {x for x in disabled if x}
        self._pm: pluggy.PluginManager
        self._items: dict[str, dict[str, Any]]
        self._origin: dict[tuple[str, str], PluginInfo]
        self._plugins: dict[str, PluginInfo]
        self._loaded: bool
        self._reset()

    # -- loading ---------------------------------------------------------------

    def load(self) -> Registry:
        """Load every plugin, once (later calls do nothing).

        The built-ins first, then the entry points of the group ``granosc``
        in name order; each in isolation (a broken one is skipped with a
        :class:`PluginWarning`).  The queries below call it.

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
                short, "granosc", version, module_name, functools.partial(importlib.import_module, module_name)
            )
        if self._entry_points:
            for ep in sorted(metadata.entry_points(group=PROJECT), key=lambda e: e.name):
                dist = ep.dist.metadata["Name"] if ep.dist is not None else "unknown"
                ver = ep.dist.version if ep.dist is not None else "unknown"
                self._load_one(ep.name, dist, ver, ep.value, ep.load)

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

    def _register_object(self, obj: Any, info: PluginInfo) -> None:
        try:
            self._pm.register(obj, name=info.name)
            self._pm.check_pending()
        except Exception as exc:
            if self._pm.get_plugin(info.name) is not None:
                self._pm.unregister(name=info.name)
            info.status, info.error = PluginStatus.SKIPPED, f"not a valid plugin: {exc}"
            self._fail(info)
            return
        staged: dict[str, dict[str, Any]] = {k: {} for k in KINDS}
        try:
            for kind in KINDS:
                caller = getattr(self._pm.hook, _HOOKS[kind])
                for impl in caller.get_hookimpls():
                    if impl.plugin_name != info.name:
                        continue
                    register = self._registrar(kind, info, staged[kind])
                    kwargs = {"register": register}
                    impl.function(**{k: v for k, v in kwargs.items() if k in impl.argnames})
            self._check_defaults(staged, info)
        except Exception as exc:
            self._pm.unregister(name=info.name)
            why = str(exc) if isinstance(exc, GranoscError) else f"{type(exc).__name__}: {exc}"
            info.status, info.error = PluginStatus.SKIPPED, why
            self._fail(info)
            return
        for kind in KINDS:
            for item_name, item in staged[kind].items():
                self._items[kind][item_name] = item
                self._origin[(kind, item_name)] = info
                info.provides[kind].append(item_name)

    def _registrar(self, kind: str, info: PluginInfo, staged: dict[str, Any]) -> Callable[[Any], None]:
        def register(item: Any) -> None:
            expected = _item_types()[kind]
            if not isinstance(item, expected):
                raise PluginError(
                    f"plugin {info.name!r} ({info.distribution}) registered {item!r} as a {kind}; "
                    f"expected a granosc.{expected.__name__}"
                )
            name = item.name
            if not isinstance(name, str) or not name.isidentifier():
                raise PluginError(
                    f"plugin {info.name!r} ({info.distribution}): {kind} name {name!r} is not an identifier"
                )
            if name in staged:
                raise PluginError(f"plugin {info.name!r} ({info.distribution}) registered the {kind} {name!r} twice")
            if name in self._items[kind]:
                other = self._origin[(kind, name)]
                raise PluginError(
                    f"duplicate {kind} {name!r}: plugin {info.name!r} ({info.distribution}) "
                    f"and plugin {other.name!r} ({other.distribution}) both register it"
                )
            checking = time.perf_counter()
            from .validation import VALIDATORS  # with the law types (sympy): see _item_types

            try:
                VALIDATORS[kind](item, f"plugin {info.name!r} ({info.distribution})")
            finally:  # granosc's own checks are not the plugin's load time
                self._validation_seconds += time.perf_counter() - checking
            staged[name] = item

        return register

    def _check_defaults(self, staged: dict[str, dict[str, Any]], info: PluginInfo) -> None:
        # Only one provider per layer quantity, one default scenario and one
        # default per command, or which one wins would depend on load order.
        plugin = f"plugin {info.name!r} ({info.distribution})"
        self._claim_once(
            "relation",
            staged["relation"],
            info,
            claims=lambda rel: (rel.quantity,) if rel.provides else (),
            holder=self._provider_of,
            message=lambda rel, quantity, rival, who: (
                f"relation {rel.name!r} of {plugin} provides {quantity}, which relation {rival.name!r} "
                f"of plugin {who.name!r} provides already"
            ),
        )
        self._claim_once(
            "scenario",
            staged["scenario"],
            info,
            claims=lambda sc: ("default",) if sc.default else (),
            holder=lambda _: self._default_scenario(),
            message=lambda sc, _, rival, who: (
                f"scenario {sc.name!r} of {plugin} is marked default, but scenario {rival.name!r} "
                "is the default already"
            ),
        )
        for sc in staged["scenario"].values():  # checked before any is compared: a str would match by substring
            commands = sc.default_for
            if not isinstance(commands, tuple) or not all(isinstance(c, str) and c.isidentifier() for c in commands):
                raise PluginError(
                    f"{plugin}: scenario {sc.name!r} has default_for = {commands!r}; expected a tuple "
                    "of command names, ('booming',)"
                )
        self._claim_once(
            "scenario",
            staged["scenario"],
            info,
            claims=lambda sc: sc.default_for,
            holder=self._default_scenario,
            message=lambda sc, command, rival, who: (
                f"scenario {sc.name!r} of {plugin} is marked the default of granosc {command}, but "
                f"scenario {rival.name!r} of plugin {who.name!r} ({who.distribution}) is its default "
                "already"
            ),
        )

    def _claim_once(
        self,
        kind: str,
        staged: dict[str, Any],
        info: PluginInfo,
        *,
        claims: Callable[[Any], Iterable[str]],
        holder: Callable[[str], Any],
        message: Callable[[Any, str, Any, PluginInfo], str],
    ) -> None:
        """Raise :class:`PluginError` where a staged ``kind`` makes a claim (a
        quantity it provides, a default it is) that a registered item or
        another staged one holds already; ``message(item, claim, rival,
        rival's plugin)`` says so."""
        for item in staged.values():
            for claim in claims(item):
                registered = holder(claim)
                clash = [x for x in staged.values() if x is not item and claim in claims(x)]
                if registered is not None or clash:
                    rival = registered if registered is not None else clash[0]
                    who = self._origin[(kind, rival.name)] if registered is not None else info
                    raise PluginError(message(item, claim, rival, who))

    def _fail(self, info: PluginInfo) -> None:
        where = " ".join(filter(None, (info.distribution, info.version)))
        who = f"granosc plugin {info.name!r} from distribution {where}"
        if self.strict:
            raise PluginError(f"{who} failed (strict mode): {info.error}")
        warnings.warn(f"{who} was skipped: {info.error}", PluginWarning, stacklevel=3)

    # -- queries ---------------------------------------------------------------

    def _get(self, kind: str, name: str) -> Any:
        self.load()
        try:
            return self._items[kind][name]
        except KeyError:
            raise unknown_name(kind, name, self._items[kind]) from None

    def law_spec(self, name: str) -> LawSpec:
        """The law called ``name``.

        Parameters
        ----------
        name : str
            Its registered name (the ``law =`` key of model files).

        Returns
        -------
        LawSpec

        Raises
        ------
        granosc.UnknownNameError
            Listing the known laws and, where one is close, suggesting it.

        Examples
        --------
        >>> import granosc
        >>> granosc.get_registry().law_spec("linear_contact").role
        'contact'
        """
        return self._get("law", name)

    def relation(self, name: str) -> Relation:
        """The relation called ``name``.

        Parameters
        ----------
        name : str
            Its registered name.

        Returns
        -------
        Relation

        Raises
        ------
        granosc.UnknownNameError
            Listing the known relations.

        Examples
        --------
        >>> import granosc
        >>> reg = granosc.get_registry()
        >>> reg.relation(reg.provider("T0").name).unit
        'm^2/s^2'
        """
        return self._get("relation", name)

    def scenario(self, name: str) -> Scenario:
        """The scenario called ``name``.

        Parameters
        ----------
        name : str
            Its registered name (``granosc run --scenario NAME``).

        Returns
        -------
        Scenario

        Raises
        ------
        granosc.UnknownNameError
            Listing the known scenarios.

        Examples
        --------
        >>> import granosc
        >>> granosc.get_registry().scenario("fig6").name
        'fig6'
        """
        return self._get("scenario", name)

    def law(
        self,
        name: str,
        construction: str | None = None,
        label: str | None = None,
        *,
        symbolic: bool = False,
        **values: Any,
    ) -> Law:
        """An instance of the law ``name``; see :meth:`LawSpec.make`.

        Parameters
        ----------
        name : str
            The law's registered name.
        construction : str, optional
            Which way of stating it (default: chosen from ``values``).
        label : str, optional
            Its label in a model (default ``name``).
        symbolic : bool
            Leave parameters without a value as sympy symbols.
        **values
            Parameter values: SI numbers (Pa, N/m, 1, ...) or strings with a
            unit (``"2e5 mg/d"``).

        Returns
        -------
        Law

        Raises
        ------
        granosc.UnknownNameError
            For an unknown law or construction.
        granosc.ParameterError
            For a missing or out-of-range value.

        Examples
        --------
        >>> import granosc
        >>> chain = granosc.get_registry().law("linear_contact", K=410.92, nu_star=0.6009)   # K in N/m
        >>> float(chain.values["K"])
        410.92
        """
        return self.law_spec(name).make(construction, label, symbolic=symbolic, **values)

    def names(self, kind: str) -> list[str]:
        """Sorted names of every registered ``kind``.

        Parameters
        ----------
        kind : {"law", "relation", "scenario"}
            Which kind (:data:`KINDS`).

        Returns
        -------
        list of str

        Examples
        --------
        >>> import granosc
        >>> "cubic" in granosc.get_registry().names("law")
        True
        """
        self.load()
        return sorted(self._items[kind])

    def laws(self) -> list[LawSpec]:
        """Every registered law, in name order.

        Returns
        -------
        list of LawSpec

        Examples
        --------
        >>> import granosc
        >>> "cubic" in [spec.name for spec in granosc.get_registry().laws()]
        True
        """
        return [self._items["law"][n] for n in self.names("law")]

    def relations(self) -> list[Relation]:
        """Every registered relation, in name order.

        Returns
        -------
        list of Relation

        Examples
        --------
        >>> import granosc
        >>> any(rel.quantity == "T0" for rel in granosc.get_registry().relations())
        True
        """
        return [self._items["relation"][n] for n in self.names("relation")]

    def scenarios(self) -> list[Scenario]:
        """Every registered scenario, in name order.

        Returns
        -------
        list of Scenario

        Examples
        --------
        >>> import granosc
        >>> "fig6" in [sc.name for sc in granosc.get_registry().scenarios()]
        True
        """
        return [self._items["scenario"][n] for n in self.names("scenario")]

    def origin(self, kind: str, name: str) -> PluginInfo:
        """The plugin that registered ``name``.

        Parameters
        ----------
        kind : {"law", "relation", "scenario"}
            The kind of ``name``.
        name : str
            A registered name.

        Returns
        -------
        PluginInfo

        Raises
        ------
        granosc.UnknownNameError
            When nothing of that kind has that name.

        Examples
        --------
        >>> import granosc
        >>> granosc.get_registry().origin("law", "linear_contact").name
        'contact'
        """
        self._get(kind, name)
        return self._origin[(kind, name)]

    def plugins(self) -> list[PluginInfo]:
        """Every plugin seen (loaded, skipped or disabled), in load order.

        Returns
        -------
        list of PluginInfo

        Examples
        --------
        >>> import granosc
        >>> [p.name for p in granosc.get_registry().plugins()][:2]
        ['cubic', 'contact']
        """
        self.load()
        return list(self._plugins.values())

    def _provider_of(self, quantity: str) -> Relation | None:
        for rel in self._items["relation"].values():
            if rel.provides and rel.quantity == quantity:
                return rel
        return None

    def provider(self, quantity: str) -> Relation | None:
        """The relation that computes the layer quantity ``quantity``, if any.

        Parameters
        ----------
        quantity : str
            A layer quantity (``"T0"``, ``"p0"``).

        Returns
        -------
        Relation or None
            The one relation registered with ``provides=True`` for it.

        Examples
        --------
        >>> import granosc
        >>> granosc.get_registry().provider("T0").quantity
        'T0'
        >>> granosc.get_registry().provider("nu0") is None
        True
        """
        self.load()
        return self._provider_of(quantity)

    def _default_scenario(self, command: str | None = None) -> Scenario | None:
        for sc in self._items["scenario"].values():
            if sc.default if command is None else command in sc.default_for:
                return sc
        return None

    def default_scenario(self, command: str | None = None) -> Scenario:
        """The scenario ``granosc run`` uses without arguments, or the one of
        another command.

        Parameters
        ----------
        command : str, optional
            A command name (``"booming"``); default ``granosc run``'s
            scenario (marked ``default=True``), else the one its plugin marks
            ``default_for=(command,)``.

        Returns
        -------
        Scenario

        Raises
        ------
        granosc.PluginError
            When no plugin provides one.

        Examples
        --------
        >>> import granosc
        >>> granosc.get_registry().default_scenario().name
        'fig6'
        """
        self.load()
        sc = self._default_scenario(command)
        if sc is None:
            if command is None:
                raise PluginError("no plugin provides a default scenario; give a model file")
            raise PluginError(
                f"no plugin provides a default scenario for granosc {command}; give a model file or --scenario NAME"
            )
        return sc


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
