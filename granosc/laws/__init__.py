"""The vocabulary of laws: what a plugin describes and a model is built from.

Owns :class:`Parameter` (name, SI unit, range), :class:`Domain` (where a law
acts), :class:`Construction` and :class:`LawSpec` (a kind of law and the ways
of stating it), :class:`Law` and :class:`LawSum` (instances with values),
:class:`Relation` (a named formula for a derived quantity) and
:class:`Scenario` (a named model file), and the table of the layer
quantities (:data:`LAYER_PARAMETERS`).  These are plain symbolic
descriptions: they know nothing of models, registries or numbers beyond
parameter validation.

May import: :mod:`granosc.symbols`, :mod:`granosc.units`,
:mod:`granosc.errors`, sympy.  Everything else in granosc sits above it.
"""

from .domain import Domain, Outside
from .law import Builder, Construction, Law, LawSpec, LawSum
from .parameter import Parameter, Value, as_value
from .quantities import LAYER_PARAMETERS
from .relation import Relation
from .scenario import Scenario

__all__ = [
    "Builder",
    "Construction",
    "Domain",
    "LAYER_PARAMETERS",
    "Law",
    "LawSpec",
    "LawSum",
    "Outside",
    "Parameter",
    "Relation",
    "Scenario",
    "Value",
    "as_value",
]
