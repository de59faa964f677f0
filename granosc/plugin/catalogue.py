"""The registry's catalogue: what the plugins registered, by kind and name,
and which plugin registered it; the lookups of laws and relations.

:class:`Catalogue` is the lowest of :class:`~granosc.plugin.registry.Registry`'s
parts (see there): it holds the registered items and their origins, and
answers by name; an unknown name raises :func:`granosc.errors.unknown_name`'s
error, which lists the known names and suggests a close one.  Every query
loads the plugins first (:meth:`~granosc.plugin.loading.PluginLoading.load`,
defined in a part above this one).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..errors import unknown_name
from .status import PluginInfo

if TYPE_CHECKING:  # annotations only: the law types (and sympy) load with the first plugin
    from typing import Self

    from ..laws import Law, LawSpec, Relation

__all__ = ["Catalogue"]


class Catalogue:
    """The items the plugins registered and who registered each: the queries
    of :class:`~granosc.plugin.registry.Registry` by name (its lowest part)."""

    #: What is registered: kind -> name -> the LawSpec, Relation or Scenario.
    _items: dict[str, dict[str, Any]]
    #: (kind, name) -> the plugin that registered it.
    _origin: dict[tuple[str, str], PluginInfo]
    #: Every plugin seen (loaded, skipped or disabled), by name, in load order.
    _plugins: dict[str, PluginInfo]

    if TYPE_CHECKING:  # defined by PluginLoading, a part above this one

        def load(self) -> Self: ...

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
