"""The registry's scenarios: one by name, all of them, and the default ones
(``granosc run`` without arguments, ``granosc booming``'s).

:class:`ScenarioLookup` is a part of
:class:`~granosc.plugin.registry.Registry` (see there), on top of its
:class:`~granosc.plugin.catalogue.Catalogue`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import PluginError
from .catalogue import Catalogue

if TYPE_CHECKING:  # annotations only: the law types (and sympy) load with the first plugin
    from ..laws import Scenario

__all__ = ["ScenarioLookup"]


class ScenarioLookup(Catalogue):
    """The scenario queries of :class:`~granosc.plugin.registry.Registry`."""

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
