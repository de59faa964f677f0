"""The model: laws composed about the steady state of a layer.

Owns :class:`Layer` and :data:`LAYER_PARAMETERS` (the grains and the steady
flow), :class:`Model` (the sum of laws, ``p1``, the exact potential, the
first-order system and its Jacobian; one class made of the parts
:mod:`.lookup`, :mod:`.formulas`, :mod:`.pieces` and :mod:`.variations`),
the pieces a model is cut into
(:mod:`.terms`: laws with the layer put in; :mod:`.domains`: their edges and
kinks, the physical range, the steady state checked against it, the smooth
branches; :mod:`.singularities`: poles and branch points of laws written
without a domain), the layer quantities resolved through relations
(:mod:`.constants`), exact antiderivatives (:mod:`.calculus`), the plain-data
spec (:mod:`.spec`), quantities by name (:mod:`.quantity`) and the stiffness
contraction (:mod:`.contraction`, which imports the model, never the
reverse).  Everything here is symbolic (sympy); numbers are made in
:mod:`granosc.numeric`.

May import: :mod:`granosc.plugin` (relation lookup), :mod:`granosc.laws`,
the foundation modules.  One deferred import goes up: ``Model.equilibria()``,
the notebook shortcut, calls :func:`granosc.analysis.equilibria.analyse`.
"""

from .contraction import Contraction, ContractionRule, contract
from .layer import LAYER_PARAMETERS, Layer
from .model import Model
from .quantity import Quantity
from .terms import Branch, EdgeSide, LawEdge, PhysicalRange, Term

__all__ = [
    "LAYER_PARAMETERS",
    "Branch",
    "Contraction",
    "ContractionRule",
    "EdgeSide",
    "Layer",
    "LawEdge",
    "Model",
    "PhysicalRange",
    "Quantity",
    "Term",
    "contract",
]
