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
        return tuple(p.name for p in self.parameters)

    def expression(self) -> sp.Expr:
        """The formula in symbols."""
        return sp.sympify(self.formula(**{p.name: p.symbol for p in self.parameters}))

    def evaluate(self, **values: Any) -> Value:
        """The relation at the given inputs (defaults fill the rest).

        Returns a float when every input is a number, else a sympy expression.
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
        return f"{sp.latex(symbols.symbol_for(self.quantity, False))} = {sp.latex(self.expression())}"

    def to_dict(self) -> dict[str, Any]:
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
