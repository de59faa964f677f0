"""What a plugin registers through its hooks, checked and kept whole or not at all.

:class:`Registration` is a part of :class:`~granosc.plugin.registry.Registry`
(see there).  It registers a plugin object with pluggy, calls its hooks with a
``register`` that stages each item after checking its type and name and
running :mod:`.validation`'s checks, refuses a second provider of a layer
quantity or a second default scenario, and only then keeps what was staged.
A plugin that fails any of this is skipped whole (a :class:`PluginWarning`
naming it and its distribution) or, in strict mode, raises
:class:`~granosc.PluginError`; the messages are the ones plugin authors
and the docs' samples see, word for word.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Iterable
from typing import Any

import pluggy

from ..errors import GranoscError, PluginError
from .scenario_lookup import ScenarioLookup
from .status import KINDS, PluginInfo, PluginStatus, PluginWarning

__all__ = ["Registration"]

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


class Registration(ScenarioLookup):
    """Taking in what plugins register: a part of :class:`~granosc.plugin.registry.Registry`."""

    #: Raise on a broken plugin instead of skipping it (``Registry(strict=)``).
    strict: bool
    _pm: pluggy.PluginManager
    #: Time spent in granosc's checks of what plugins register, s (not the plugins' load time).
    _validation_seconds: float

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
