"""The first part of :class:`granosc.Model`: its state and the lookup of its quantities.

:class:`Lookup` holds what ``Model.__init__`` sets (the laws, the layer, the
constants and where each came from) and finds things in it: a layer quantity
by name (:meth:`~Lookup.constant`, :meth:`~Lookup.number`), an expression
with the layer put in (:meth:`~Lookup.substitute`), a quantity or the symbol
of one left symbolic by the names sweeps and files use
(:meth:`~Lookup.quantity`, :meth:`~Lookup.symbol`), and the registry that
computes missing quantities.  The formulas (:mod:`.formulas`) build on it.
It is a part of :class:`~granosc.Model` (the one class users see), never
made alone; see :mod:`granosc.model.model` for why the class is cut into
parts.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any

import sympy as sp

from .. import symbols
from ..errors import ParameterError
from ..laws import Law, Value, as_value
from ..plugin import default_registry
from .layer import LAYER_PARAMETERS, Layer
from .quantity import Quantity, resolve_quantity

if TYPE_CHECKING:
    from ..plugin import Registry
    from .contraction import Contraction

__all__ = ["Lookup"]


class Lookup:
    """The state of a model and the lookup of its quantities (a part of
    :class:`granosc.Model`, which sets the state once, at construction).

    Examples
    --------
    >>> import granosc
    >>> isinstance(granosc.scenario_model("fig6").model, Lookup)
    True
    """

    # The state, set once by Model.__init__ (a model is immutable); declared
    # here, where it is read, so that each part of the class type-checks alone.
    laws: tuple[Law, ...]
    layer: Layer
    name: str
    contraction: Contraction | None
    constants: dict[str, Value]
    provenance: dict[str, str]
    _registry: Registry | None

    @property
    def registry(self) -> Registry:
        """Where the model finds the relations that compute missing quantities.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.registry is granosc.get_registry()
        True
        """
        return default_registry(self._registry)

    def constant(self, name: str) -> Value:
        """A layer quantity of the model (given or computed).

        Parameters
        ----------
        name : str
            A layer quantity (``"T0"``, ``"H0"``, ...); the value is SI.

        Raises
        ------
        ParameterError
            The model has no value for it.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> fig6.constant("T0")  # m^2/s^2, from the Jenkins-Berzi relation
        1.92308076939708e-5
        >>> fig6.constant("p9")
        Traceback (most recent call last):
        ...
        granosc.errors.ParameterError: the model has no value for p9; give it
        """
        try:
            return self.constants[name]
        except KeyError:
            p = LAYER_PARAMETERS.get(name)
            what = f" ({p.description}, {p.unit})" if p else ""
            raise ParameterError(f"the model has no value for {name}{what}; give it") from None

    def number(self, name: str) -> float | None:
        """A layer quantity as a float (SI), or ``None`` when missing or symbolic.

        Parameters
        ----------
        name : str
            A layer quantity (``"T0"``, ``"H0"``, ...).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.number("H0")  # m
        0.016
        """
        v = self.constants.get(name)
        return None if v is None else as_value(v)

    @functools.cached_property
    def _substitution(self) -> dict[sp.Symbol, sp.Expr]:
        return {symbols.LAYER_SYMBOLS[k]: v for k, v in self.constants.items()}

    def substitute(self, expr: Any) -> sp.Expr:
        """``expr`` with the model's layer quantities put in.

        Parameters
        ----------
        expr : sympy expression (or anything sympify takes)
            An expression in the layer symbols of :mod:`granosc.symbols`.

        Examples
        --------
        >>> import granosc
        >>> from granosc import symbols
        >>> granosc.scenario_model("fig6").model.substitute(symbols.rho_s * symbols.H0**2)  # kg/m
        0.640000000000000
        """
        return sp.sympify(expr).xreplace(self._substitution)

    @property
    def nu0(self) -> Value:
        """Steady-state volume fraction (dimensionless; a symbol when left symbolic).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.nu0
        0.600000000000000
        """
        return self.constants["nu0"]

    @property
    def inertia(self) -> sp.Expr:
        """``rho_s H0^2`` in kg/m: ``nu1'' = -p1/inertia``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.inertia  # 2500 kg/m^3 * (0.016 m)^2
        0.640000000000000
        """
        return self.constants["rho_s"] * self.constants["H0"] ** 2

    def quantity(self, name: str, role: str = "quantity") -> Quantity:
        """The quantity called ``name``: a layer quantity (``"nu0"``), a law
        parameter as ``"<law label>.<parameter>"``, or a parameter name that
        exactly one law has (``"K"``).  ``role`` names it in errors.

        Parameters
        ----------
        name : str
            ``"nu0"``, ``"linear_contact.K"`` or ``"K"``.
        role : str
            What the quantity is for, in messages (``"quantity to vary"``).

        Returns
        -------
        granosc.model.Quantity
            Its full name, law label and :class:`~granosc.Parameter` (SI unit, range).

        Raises
        ------
        UnknownNameError, ParameterError
            As :func:`granosc.model.quantity.resolve_quantity`.

        Examples
        --------
        >>> import granosc
        >>> K = granosc.scenario_model("fig6").model.quantity("K")
        >>> K.name, K.unit
        ('linear_contact.K', 'N/m')
        """
        return resolve_quantity(self, name, role)

    def symbol(self, name: str) -> sp.Symbol:
        """The sympy symbol of a quantity left symbolic, named as for
        :meth:`quantity` (``model.symbol("chains.K")``): where two laws leave a
        parameter of the same name symbolic, each has its own (``K_chains``,
        see :mod:`granosc.model.composition`), and this is how to find it for
        ``subs`` on a symbolic result.

        Parameters
        ----------
        name : str
            A quantity name, as for :meth:`quantity`.

        Raises
        ------
        ParameterError
            When the quantity has a value (a number or an expression) instead.

        Examples
        --------
        >>> import granosc
        >>> chains = granosc.law("linear_contact", symbolic=True, label="chains")
        >>> wall = granosc.law("linear_contact", symbolic=True, label="wall")
        >>> granosc.Model(chains + wall, granosc.Layer.symbolic()).symbol("chains.K")
        K_chains
        """
        q = self.quantity(name)
        value = q.value(self)
        if not isinstance(value, sp.Symbol):
            raise ParameterError(f"{q.name} is not left symbolic in this model: its value is {value}")
        return value
