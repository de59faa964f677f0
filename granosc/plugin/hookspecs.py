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

#: The pluggy project name and the entry-point group.
PROJECT = "granosc"

hookspec = pluggy.HookspecMarker(PROJECT)
#: Mark a plugin's hook implementations with this.
hookimpl = pluggy.HookimplMarker(PROJECT)


class GranoscSpec:
    """Hook specifications."""

    @hookspec
    def granosc_register_laws(self, register: Callable[[LawSpec], None]) -> None:
        """Register pressure laws.

        Parameters
        ----------
        register : callable
            ``register(spec)`` with a :class:`granosc.LawSpec`.  Raises
            :class:`granosc.PluginError` for a malformed spec or a name that
            another plugin registered already.
        """

    @hookspec
    def granosc_register_relations(self, register: Callable[[Relation], None]) -> None:
        """Register relations (formulas for derived quantities such as ``T0``).

        Parameters
        ----------
        register : callable
            ``register(relation)`` with a :class:`granosc.Relation`.  At most one
            relation may provide (``provides=True``) each layer quantity.
        """

    @hookspec
    def granosc_register_scenarios(self, register: Callable[[Scenario], None]) -> None:
        """Register scenarios: named model files shipped with a plugin.

        Parameters
        ----------
        register : callable
            ``register(scenario)`` with a :class:`granosc.Scenario`.  At most
            one scenario may be the ``default`` (the model of ``granosc run``).
        """
