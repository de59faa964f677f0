"""Relations: named formulas for derived quantities.

A *relation* (:class:`Relation`) is a named formula for a derived quantity:
the granular temperature ``T0``, the steady pressure ``p0``, a contact
stiffness.  Relations that provide a layer quantity are used by the model
when the user does not give that quantity.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp

from .. import symbols
from ..errors import ParameterError, unknown_name
from .law import Builder
from .parameter import Parameter, Value, as_value

__all__ = ["Relation"]


@dataclass(frozen=True)
class Relation:
    """A named formula for a derived quantity.

    Parameters
    ----------
    name : str
        Registry name (``"jenkins_berzi_temperature"``).
    quantity : str
        The symbol of what it computes (``"T0"``, ``"J"``, ``"K"``).
    unit : str
        SI unit of the result.
    summary : str
        One line with the source.
    parameters : tuple of Parameter
        Inputs.  Inputs named like layer quantities (``phi``, ``H0``, ``g``,
        ``nu0``, ...) are taken from the layer when the model uses the
        relation; the others (``e``, ``c_hat``) from the layer's relation
        parameters or their defaults.
    formula : callable
        ``formula(**inputs) -> sympy.Expr``.
    provides : bool
        Whether this is the default way to compute the layer quantity
        ``quantity`` when the user does not give it.
    reference : str
        Where the formula comes from (a paper and equation), for listings.

    Examples
    --------
    >>> import sympy as sp
    >>> mass = Relation("grain_mass", "m", "kg", "mass of one sphere",
    ...                 (Parameter("rho_s", "kg/m^3", "grain density", lower=0.0),
    ...                  Parameter("d", "m", "grain diameter", lower=0.0)),
    ...                 lambda rho_s, d: sp.pi * rho_s * d**3 / 6)
    >>> mass.expression()
    pi*d**3*rho_s/6
    >>> mass.evaluate(rho_s=2500, d=4e-4)  # kg
    8.377580409572784e-08
    """

    name: str
    quantity: str
    unit: str
    summary: str
    parameters: tuple[Parameter, ...]
    formula: Builder
    provides: bool = False
    reference: str = ""

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The names of the inputs, in order.

        Examples
        --------
        >>> Relation("m", "m", "kg", "mass", (Parameter("d", "m", "diameter", lower=0.0),),
        ...          lambda d: 2500 * d**3).parameter_names
        ('d',)
        """
        return tuple(p.name for p in self.parameters)

    def expression(self) -> sp.Expr:
        """The formula in symbols (each input its parameter's symbol).

        Examples
        --------
        >>> Relation("m", "m", "kg", "mass", (Parameter("d", "m", "diameter", lower=0.0),),
        ...          lambda d: 2500 * d**3).expression()
        2500*d**3
        """
        return sp.sympify(self.formula(**{p.name: p.symbol for p in self.parameters}))

    def evaluate(self, **values: Any) -> Value:
        """The relation at the given inputs (defaults fill the rest).

        Returns a float when every input is a number, else a sympy expression.

        Parameters
        ----------
        **values : float, str or sympy expression
            Inputs by name, each in its parameter's SI unit (or a string
            with a unit), range-checked.

        Returns
        -------
        float or sympy expression
            In the relation's ``unit``.

        Raises
        ------
        granosc.UnknownNameError
            An input the relation does not have.
        granosc.ParameterError
            A required input missing, or a value out of range.

        Examples
        --------
        >>> m = Relation("m", "m", "kg", "mass", (Parameter("d", "m", "diameter", lower=0.0),),
        ...              lambda d: 2500 * d**3)
        >>> m.evaluate(d=0.001)
        2.5e-06
        >>> m.evaluate()
        Traceback (most recent call last):
        ...
        granosc.errors.ParameterError: relation m: input d is required (diameter; 0 < d)
        """
        args: dict[str, Value] = {}
        names = set(self.parameter_names)
        for key in values:
            if key not in names:
                raise unknown_name(f"input of relation {self.name!r}", key, names)
        for p in self.parameters:
            if p.name in values:
                args[p.name] = p.validate(values[p.name], f"relation {self.name}")
            elif p.default is not None:
                args[p.name] = sp.Float(p.default)
            else:
                raise ParameterError(
                    f"relation {self.name}: input {p.name} is required ({p.description}; {p.range_text()})"
                )
        result = sp.sympify(self.formula(**args))
        f = as_value(result)
        return f if f is not None else result

    def latex(self) -> str:
        """The relation as a LaTeX equation, ``quantity = formula``.

        Examples
        --------
        >>> Relation("m", "m", "kg", "mass", (Parameter("d", "m", "diameter", lower=0.0),),
        ...          lambda d: 2500 * d**3).latex()
        'm = 2500 d^{3}'
        """
        return f"{sp.latex(symbols.symbol_for(self.quantity, False))} = {sp.latex(self.expression())}"

    def to_dict(self) -> dict[str, Any]:
        """The relation as plain data for JSON (``granosc laws --json``).

        Examples
        --------
        >>> d = Relation("m", "m", "kg", "mass", (Parameter("d", "m", "diameter", lower=0.0),),
        ...              lambda d: 2500 * d**3).to_dict()
        >>> d["quantity"], d["unit"], d["latex"], list(d["parameters"])
        ('m', 'kg', 'm = 2500 d^{3}', ['d'])
        """
        return {
            "name": self.name,
            "quantity": self.quantity,
            "unit": self.unit,
            "summary": self.summary,
            "reference": self.reference,
            "provides_layer_quantity": self.provides,
            "parameters": {p.name: p.to_dict() for p in self.parameters},
            "latex": self.latex(),
        }
