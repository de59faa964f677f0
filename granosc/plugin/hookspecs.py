"""The hooks a granosc plugin may implement.

A plugin is a module (or any object) with functions marked by
:data:`hookimpl`; it is found through the entry-point group ``granosc`` of its
distribution::

    [project.entry-points.granosc]
    my_laws = "my_package.laws"

Each hook receives one ``register`` callable owned by granosc.  ``register``
validates what it is given, rejects duplicate names (naming both plugins) and
records which plugin gave what.  Hooks are called with keyword arguments only;
new arguments may be added in later versions, so implementations should
accept only the ones they use (pluggy passes just those).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:  # for the annotations only: the hooks pass these through untouched
    from ..laws import LawSpec, Relation, Scenario

__all__ = ["PROJECT", "hookspec", "hookimpl", "GranoscSpec"]

PROJECT = "granosc"
"""The pluggy project name, and the entry-point group granosc loads plugins from.

Examples
--------
In a plugin distribution's ``pyproject.toml``::

    [project.entry-points.granosc]
    my_laws = "my_package.laws"

>>> from granosc.plugin.hookspecs import PROJECT
>>> PROJECT
'granosc'
"""

hookspec = pluggy.HookspecMarker(PROJECT)
"""Marks the hook specifications of :class:`GranoscSpec` (granosc's own use).

Examples
--------
>>> from granosc.plugin.hookspecs import GranoscSpec, hookspec
>>> hookspec.project_name, hasattr(GranoscSpec.granosc_register_laws, "granosc_spec")
('granosc', True)
"""

hookimpl = pluggy.HookimplMarker(PROJECT)
"""Mark a plugin's hook implementations with this (also ``granosc.hookimpl``).

Examples
--------
>>> import granosc
>>> @granosc.hookimpl
... def granosc_register_laws(register):
...     pass
>>> hasattr(granosc_register_laws, "granosc_impl")
True
"""


class GranoscSpec:
    """The hook specifications: the three hooks a granosc plugin may implement.

    Each is called once per plugin, when the registry loads (or
    ``Registry.add_plugin`` adds it), with one keyword argument,
    ``register``.  Implement them as plain functions of a module (the module
    your entry point names) or as methods of a class, marked with
    :data:`hookimpl`; declare only the arguments you use.

    Examples
    --------
    >>> from granosc.plugin.hookspecs import GranoscSpec
    >>> sorted(n for n in dir(GranoscSpec) if n.startswith("granosc_"))
    ['granosc_register_laws', 'granosc_register_relations', 'granosc_register_scenarios']
    """

    @hookspec
    def granosc_register_laws(self, register: Callable[[LawSpec], None]) -> None:
        """Register pressure laws.

        Parameters
        ----------
        register : callable
            ``register(spec)`` with one :class:`granosc.LawSpec`: a pressure
            law, ``pressure(**values)`` a sympy expression in Pa of the
            volume fraction ``nu`` (dimensionless), the law's parameters
            (each with its SI unit and range) and layer quantities.  Call it
            once per law.  Raises :class:`granosc.PluginError` for a
            malformed spec or a name that another plugin registered already
            (let it propagate: the plugin is then skipped whole, or, strict,
            the error is raised).

        Returns
        -------
        None
            What the hook returns is ignored.

        Examples
        --------
        >>> import types
        >>> import granosc
        >>> from granosc.plugin.registry import Registry
        >>> from granosc.symbols import nu
        >>> WALL = granosc.LawSpec(
        ...     name="hook_wall", summary="a quadratic wall past nu_w, p = k_w (nu - nu_w)^2 Pa",
        ...     parameters=(granosc.Parameter("k_w", "Pa", "wall stiffness", default=1e5, lower=0.0),
        ...                 granosc.Parameter("nu_w", "1", "onset", default=0.62, lower=0.0, upper=1.0)),
        ...     pressure=lambda k_w, nu_w: k_w * (nu - nu_w) ** 2,
        ...     domain=lambda k_w, nu_w: granosc.Domain(lower=nu_w))
        >>> plugin = types.ModuleType("hook_walls")
        >>> @granosc.hookimpl
        ... def granosc_register_laws(register):
        ...     register(WALL)
        >>> plugin.granosc_register_laws = granosc_register_laws
        >>> reg = Registry(builtins=(), entry_points=False, strict=True)
        >>> reg.add_plugin(plugin, "walls").provides["law"]
        ['hook_wall']
        """

    @hookspec
    def granosc_register_relations(self, register: Callable[[Relation], None]) -> None:
        """Register relations: formulas for derived quantities such as ``T0``.

        Parameters
        ----------
        register : callable
            ``register(relation)`` with one :class:`granosc.Relation`: a
            named formula (a sympy expression of its inputs) for a quantity
            in the SI unit it states (``T0`` in m^2/s^2, ``K`` in N/m).  At
            most one relation may provide (``provides=True``) each layer
            quantity: the way granosc computes it when a model does not give
            it.  Raises :class:`granosc.PluginError` for a malformed
            relation, a taken name or a quantity provided already.

        Returns
        -------
        None
            What the hook returns is ignored.

        Examples
        --------
        >>> import types
        >>> import sympy as sp
        >>> import granosc
        >>> from granosc.plugin.registry import Registry
        >>> MASS = granosc.Relation(
        ...     name="hook_grain_mass", quantity="m", unit="kg", summary="mass of one sphere, rho_s pi d^3/6",
        ...     parameters=(granosc.Parameter("rho_s", "kg/m^3", "grain density", lower=0.0),
        ...                 granosc.Parameter("d", "m", "grain diameter", lower=0.0)),
        ...     formula=lambda rho_s, d: rho_s * sp.pi * d**3 / 6)
        >>> plugin = types.ModuleType("hook_relations")
        >>> @granosc.hookimpl
        ... def granosc_register_relations(register):
        ...     register(MASS)
        >>> plugin.granosc_register_relations = granosc_register_relations
        >>> reg = Registry(builtins=(), entry_points=False, strict=True)
        >>> reg.add_plugin(plugin, "masses").provides["relation"]
        ['hook_grain_mass']
        """

    @hookspec
    def granosc_register_scenarios(self, register: Callable[[Scenario], None]) -> None:
        r"""Register scenarios: named model files shipped with a plugin.

        Parameters
        ----------
        register : callable
            ``register(scenario)`` with one :class:`granosc.Scenario`: the
            TOML text of a model file (quantities with units, as in any
            model file), usually read with ``Scenario.from_resource`` from
            the plugin's package data.  At most one scenario may be the
            ``default`` (the model of ``granosc run``), and one the default
            of each other command (``default_for``); a scenario with an
            ``[experiment]`` is run by ``granosc reproduce``.  Raises
            :class:`granosc.PluginError` for text that is not TOML, a taken
            name or a second default.

        Returns
        -------
        None
            What the hook returns is ignored.

        Examples
        --------
        >>> import types
        >>> import granosc
        >>> from granosc.plugin.registry import Registry
        >>> DEEPER = granosc.Scenario(name="hook_fig6_deeper", summary="fig6, 50 grains deep",
        ...                           text='extends = "fig6"\n\n[flow]\nH0 = "50 d"\n')
        >>> plugin = types.ModuleType("hook_scenarios")
        >>> @granosc.hookimpl
        ... def granosc_register_scenarios(register):
        ...     register(DEEPER)
        >>> plugin.granosc_register_scenarios = granosc_register_scenarios
        >>> reg = Registry(builtins=(), entry_points=False, strict=True)
        >>> reg.add_plugin(plugin, "scenarios").provides["scenario"]
        ['hook_fig6_deeper']
        """
