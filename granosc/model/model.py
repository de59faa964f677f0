"""The model: a sum of pressure laws about a steady state.

``Model(laws, layer)`` is the homogeneous oscillator of the paper (eq. 1)

    d^2 nu1/dt^2 = -p1(nu1) / (rho_s H0^2),

with ``p1(nu) = P(nu) - P(nu0)``, ``P`` the sum of the laws, each active on its
own domain.  Everything else is derived from ``p1`` symbolically, once:
the potential ``U``, the energy, the first-order system in ``(nu1, w)`` with
``w = nu1'``, its Jacobian, and the smooth branches between the laws' domain
edges on which equilibria are sought.  A model is immutable; compiled numeric
versions hang off it (:mod:`granosc.numeric`), so they can never outlive a
change of the model.

:class:`Model` is the one class users see; it is made of parts, one
responsibility each, each building on the one before:
:class:`~granosc.model.lookup.Lookup` (the state ``__init__`` sets, the
constants, quantities and symbols by name), :class:`~granosc.model.formulas.Formulas`
(the terms, ``P``, ``P(nu0)``, ``p1``, ``U``, the energy, the system and its
Jacobian), :class:`~granosc.model.pieces.Pieces` (the edges, the physical range,
the branches) and :class:`~granosc.model.variations.Variations` (``with_*``,
``describe``, the spec).  This module keeps the construction and its checks,
the notebook shortcut :meth:`Model.equilibria` and the faces (``repr``, LaTeX).
The parts are mixins, not collaborator objects: every method and property
stays on ``Model`` itself with its docstring and example (the API reference
and ``help(Model)`` are unchanged, a user reads ``model.p1`` as before), the
cached properties live in the one instance ``__dict__`` they always did (a
pickled model keeps them), and no method is written twice as a delegate.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import sympy as sp

from .. import display, symbols
from ..errors import ParameterError, clip
from ..laws import Law, LawSum, Value, as_value
from .composition import compose_laws
from .constants import resolve_constants
from .domains import check_steady_state, outside_edge
from .layer import Layer
from .pieces import Pieces
from .variations import Variations

if TYPE_CHECKING:
    from ..analysis.results import EquilibriumAnalysis
    from ..plugin import Registry
    from .contraction import Contraction

__all__ = ["Model"]


#: A law's pressure at ``nu0`` whose imaginary part exceeds this fraction of
#: its size (and of 1 Pa) is complex, not real up to the rounding of evalf.
IMAGINARY_RTOL = 1e-12


def _complex_at_steady_state(laws: tuple[Law, ...], nu0: Value, substitute) -> str | None:
    """The message naming the law, ``nu0`` and the value when a law with
    numbers for all its quantities is complex at ``nu0`` inside its domain
    (a principal cube root of a negative number, a plugin's ``I``), else
    ``None``: a complex pressure would otherwise lose its imaginary part in
    the compiled functions and give a wrong analysis, or none."""
    x0 = as_value(nu0)
    if x0 is None:
        return None
    for law in laws:
        dom = law.domain
        if any(outside_edge(side, as_value(substitute(e)), x0) for side, e in dom.edges):
            continue  # not active at nu0 (an undefined-outside law there was refused already)
        value = substitute(law.pressure).xreplace({symbols.nu: nu0})
        if value.free_symbols:
            continue
        try:
            z = complex(sp.N(value, 17))
        except (TypeError, ValueError):  # zoo, nan: a singularity, reported where the terms are derived
            continue
        if abs(z.imag) > IMAGINARY_RTOL * max(abs(z), 1.0):
            return (
                f"law {law.label} is complex at nu0 = {x0:.6g}: its pressure there is "
                f"{z.real:.6g} {'+' if z.imag >= 0 else '-'} {abs(z.imag):.6g}i Pa; a pressure must be real "
                f"(a root of a negative number is complex in sympy: use sympy.real_root, or a domain where "
                f"it is real)"
            )
    return None


class Model(Variations, Pieces):
    """A composition of pressure laws about the steady state of a layer.

    Parameters
    ----------
    laws : Law, LawSum or iterable of Law
        The pressure contributions; ``cubic + linear_contact``.
    layer : Layer
        Steady state and constants (required; ``None`` is refused with a
        ParameterError, as is anything else that is not a Layer); missing ``T0``/``p0`` are computed by the
        relations that provide them when a law needs them.
    registry : Registry, optional
        Where to find those relations (default: the process-wide one).
    name : str
        For reports.
    contraction : Contraction, optional
        The stiffness contraction that made this model from its base
        (:func:`granosc.contract` passes it; see :mod:`granosc.model.contraction`).

    Raises
    ------
    ParameterError
        When a quantity the laws need is neither given nor computable.

    Examples
    --------
    >>> import granosc
    >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
    >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
    >>> model = granosc.Model(cubic, layer)
    >>> model
    Model(cubic, nu0=0.600000000000000)
    >>> model.p1  # Pa
    559260.733952213*(nu - 0.667)*(nu - 0.6)*(nu - 0.566)
    """

    def __init__(
        self,
        laws: Law | LawSum | Iterable[Law],
        layer: Layer | None = None,
        *,
        registry: Registry | None = None,
        name: str = "",
        contraction: Contraction | None = None,
    ) -> None:
        if isinstance(laws, Law):
            laws = (laws,)
        if isinstance(laws, (str, bytes, dict)) or not isinstance(laws, Iterable):
            raise ParameterError(
                f"Model: laws = {clip(repr(laws))}: expected a Law, a sum of laws (cubic + chains) "
                f"or a list of laws, got {type(laws).__name__}"
            )
        laws = tuple(laws)
        if not isinstance(layer, Layer):
            hint = " (a dict of values: Layer(**values))" if isinstance(layer, Mapping) else ""
            raise ParameterError(
                f"Model: layer = {clip(repr(layer))}: expected a Layer{hint}, got {type(layer).__name__}"
            )
        if not isinstance(name, str):
            raise ParameterError(f"Model: name = {clip(repr(name))}: expected a string")
        if not laws:
            raise ParameterError("a model needs at least one law")
        for law in laws:
            if not isinstance(law, Law):
                raise ParameterError(f"a model is made of laws, got {type(law).__name__}: {clip(repr(law))}")
        self.laws: tuple[Law, ...] = compose_laws(laws)
        self.layer = layer
        self.name = name
        #: The stiffness contraction that made this model, if any.
        self.contraction = contraction
        self._registry = registry
        self.constants, self.provenance = resolve_constants(self.laws, layer, self.registry)
        # Checked here, at construction, not in physical_range: a sweep or a
        # bifurcation validates its extreme values by building the concrete
        # models (analysis.parametric.concrete), and a steady state outside a
        # law's domain must be refused there, before any work, not later as
        # "no equilibrium in the physical range" or a root on the edge.  Only
        # numbers can be checked; symbolic edges or nu0 wait for values.
        check_steady_state(self.laws, self.nu0, self.substitute)
        complex_law = _complex_at_steady_state(self.laws, self.nu0, self.substitute)
        if complex_law is not None:
            # a branch point that sympy sees explains it better ("not defined at nu0: a branch point at
            # nu = 0.4"): the terms raise that; only a complex value they miss (a principal cube root) is ours
            self.terms  # noqa: B018
            raise ParameterError(complex_law)

    # -- analysis (the one upward import, deferred: see the contract's ignore_imports) -----

    def equilibria(self, symbolic: bool | None = None, **budget: Any) -> EquilibriumAnalysis:
        """Every equilibrium in the physical range, classified.

        Parameters
        ----------
        symbolic : bool, optional
            Force symbolic (``True``) or numeric (``False``) root finding; by
            default symbolic when parameters are left as symbols.
        **budget
            ``timeout`` and ``progress`` of the symbolic analysis
            (:func:`granosc.analysis.equilibria.analyse`).

        Returns
        -------
        granosc.EquilibriumAnalysis
            Computed once per model and kind (a model is immutable).

        Examples
        --------
        >>> import granosc
        >>> analysis = granosc.scenario_model("fig6").model.equilibria()
        >>> [(round(float(e.nu), 6), str(e.kind)) for e in analysis.equilibria]
        [(0.566, 'centre'), (0.6, 'saddle'), (0.600935, 'centre')]
        """
        from ..analysis.equilibria import analyse

        if symbolic is None:
            symbolic = not self.is_numeric
        if symbolic not in self._analyses:  # a model is immutable: its analysis never changes
            result = analyse(self, symbolic=symbolic, **budget)
            if result.incomplete:  # cut short by its time budget: not the model's analysis
                return result
            self._analyses[symbolic] = result
        return self._analyses[symbolic]

    @functools.cached_property
    def _analyses(self) -> dict[bool, EquilibriumAnalysis]:
        return {}

    def _repr_latex_(self) -> str:
        """``p_1(\\nu) = ...`` as the laws write it (floats to 6 digits,
        broken over lines when long) and the steady state ``\\nu_0``."""
        p1 = display.latex(self.p1, None, lhs="p_1(\\nu)")
        if self.nu0 == symbols.nu0:  # a symbolic steady state: nothing to add
            return f"${p1}$"
        return f"${p1},\\quad \\nu_0 = {display.value_latex(self.nu0)}$"

    def __repr__(self) -> str:
        return f"Model({' + '.join(law.label for law in self.laws)}, nu0={self.nu0})"
