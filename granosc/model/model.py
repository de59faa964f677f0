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
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import sympy as sp

from .. import display, symbols
from ..errors import ParameterError, clip
from ..laws import Domain, Law, LawSum, Value, as_value
from ..plugin import default_registry
from . import spec
from .calculus import potential
from .composition import compose_laws
from .constants import resolve_constants
from .domains import (
    ConditionalBranch,
    check_steady_state,
    conditional_branches,
    law_edges,
    physical_range,
    smooth_branches,
)
from .layer import LAYER_PARAMETERS, Layer
from .quantity import Quantity, resolve_quantity
from .terms import Branch, LawEdge, PhysicalRange, Term, exact_value, with_singular_edges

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
        edges = [(side, as_value(substitute(e))) for side, e in dom.edges]
        if any(
            (side == "lower" and v is not None and x0 < v) or (side == "upper" and v is not None and x0 >= v)
            for side, v in edges
        ):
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


class Model:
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

    # -- the layer quantities ----------------------------------------------------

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

    # -- symbolic pieces -------------------------------------------------------------

    @functools.cached_property
    def terms(self) -> tuple[Term, ...]:
        """The laws with the layer put in; a law singular inside ``0 < nu < 1``
        with no declared domain gets the edges of the regular piece that holds
        ``nu0`` (:func:`~granosc.model.terms.with_singular_edges`).

        Raises :class:`AnalysisError` naming the law and the point where that
        cannot be decided or a singularity lies inside a declared domain.

        Examples
        --------
        >>> import granosc
        >>> [term.law.label for term in granosc.scenario_model("fig6").model.terms]
        ['cubic', 'linear_contact']
        """
        out = []
        for law in self.laws:
            dom = law.domain
            # the singularities are found here, lazily, and not at construction
            # (where the declared edges are checked against nu0): they need
            # sympy's set machinery, worth paying only when the model is
            # analysed, and the piece chosen holds nu0 by construction
            out.append(
                with_singular_edges(
                    Term(
                        law=law,
                        pressure=self.substitute(law.pressure),
                        domain=Domain(
                            lower=None if dom.lower is None else self.substitute(dom.lower),
                            upper=None if dom.upper is None else self.substitute(dom.upper),
                            outside=dom.outside,
                        ),
                    ),
                    self.nu0,
                )
            )
        return tuple(out)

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

    @functools.cached_property
    def pressure(self) -> sp.Expr:
        """Total pressure of the laws ``P(nu)`` in Pa (piecewise).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.pressure  # doctest: +NORMALIZE_WHITESPACE
        559261.088988044*(nu - 0.667)*(nu - 0.6)*(nu - 0.566)
        + Piecewise((1849141.43590295*sqrt(2)*(nu - 0.600933520587)/pi, nu >= 0.600933520587), (0, True))
        """
        return sp.Add(*[t.piecewise() for t in self.terms])

    @functools.cached_property
    def steady_pressure(self) -> sp.Expr:
        """``P(nu0)``, Pa: the level subtracted to make ``p1``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.steady_pressure  # nu0 = nu_b, a root of the cubic
        0
        """
        n0 = self.nu0
        total = sp.Integer(0)
        for t in self.terms:
            x0 = as_value(n0)
            if not t.law.subtract_steady:
                continue
            if not t.switching:
                total += t.pressure.xreplace({symbols.nu: n0})
            elif x0 is not None and all(as_value(e) is not None for e in (t.lower, t.upper) if e is not None):
                if t.active_at(x0):
                    total += t.pressure.xreplace({symbols.nu: n0})
            else:
                total += t.piecewise(n0)
        return total

    @functools.cached_property
    def p1(self) -> sp.Expr:
        """Pressure perturbation ``p1 = P(nu) - P(nu0)`` in Pa, in terms of ``nu``.

        Examples
        --------
        >>> import granosc
        >>> model = granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic())
        >>> model.p1
        C1*T0*rho_s*(nu - nu_a)*(nu - nu_b)*(nu - nu_c) - C1*T0*rho_s*(nu0 - nu_a)*(nu0 - nu_b)*(nu0 - nu_c)
        """
        return self.pressure - self.steady_pressure

    @property
    def p1_of_nu1(self) -> sp.Expr:
        """``p1`` in terms of the perturbation ``nu1 = nu - nu0`` (the paper's variable), Pa.

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).p1_of_nu1
        559260.733952213*nu1*(nu1 - 0.0670000000000001)*(nu1 + 0.034)
        """
        return self.p1.xreplace({symbols.nu: self.nu0 + symbols.nu1})

    @functools.cached_property
    def potential(self) -> sp.Expr:
        """``U(nu) = (1/(rho_s H0^2)) int_{nu0}^{nu} p1 ds`` in 1/s^2, exact and
        continuous across the law edges (:func:`granosc.model.calculus.potential`).

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).potential
        218461.224200083*(nu - 0.6)**4 - 9612.29386480366*(nu - 0.6)**3 - 995.30933745558*(nu - 0.6)**2
        """
        return potential(self.terms, self.nu0, self.steady_pressure, self.inertia)

    def energy(self) -> sp.Expr:
        """``E = w^2/2 + U(nu0 + nu1)`` in 1/s^2, conserved along orbits.

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).energy()
        218461.224200083*nu1**4 - 9612.29386480366*nu1**3 - 995.30933745558*nu1**2 + w**2/2
        """
        return symbols.w**2 / 2 + self.potential.xreplace({symbols.nu: self.nu0 + symbols.nu1})

    @functools.cached_property
    def rhs(self) -> sp.Matrix:
        """The first-order system ``d/dt (nu1, w) = (w, -p1/(rho_s H0^2))``, in 1/s and 1/s^2.

        Examples
        --------
        >>> import granosc
        >>> cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16326e7)
        >>> layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
        >>> granosc.Model(cubic, layer).rhs  # doctest: +NORMALIZE_WHITESPACE
        Matrix([
        [                                                      w],
        [-873844.896800332*nu1*(nu1 - 0.0670000000000001)*(nu1 + 0.034)]])
        """
        return sp.Matrix([symbols.w, -self.p1_of_nu1 / self.inertia])

    @functools.cached_property
    def jacobian(self) -> sp.Matrix:
        """``[[0, 1], [-p1'(nu)/(rho_s H0^2), 0]]`` of the first-order system, 1/s^2.

        Examples
        --------
        >>> import granosc
        >>> model = granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic())
        >>> nu_a = model.symbol("nu_a")
        >>> (-model.jacobian[1, 0]).subs({granosc.symbols.nu1: 0, granosc.symbols.nu0: nu_a}).factor()  # omega^2
        C1*T0*(nu_a - nu_b)*(nu_a - nu_c)/H0**2
        """
        return self.rhs.jacobian(sp.Matrix([symbols.nu1, symbols.w]))

    # -- branches ---------------------------------------------------------------

    @functools.cached_property
    def edges(self) -> tuple[LawEdge, ...]:
        """Numeric domain edges and formula kinks of the laws, in order of ``nu``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.edges
        (LawEdge(nu=0.600933520587, law='linear_contact', side='lower'),)
        """
        return law_edges(self.terms)

    @functools.cached_property
    def physical_range(self) -> PhysicalRange:
        """The volume fractions where every law is defined: ``(0, 1)`` cut by
        laws that are undefined outside their domain.

        Examples
        --------
        >>> import granosc
        >>> r = granosc.scenario_model("fig6").model.physical_range
        >>> r.lower, r.upper, r.lower_open, r.upper_open
        (0.0, 1.0, True, True)
        """
        return physical_range(self.terms)

    @functools.cached_property
    def branches(self) -> tuple[Branch, ...]:
        """The smooth pieces of ``p1`` between the domain edges.

        Examples
        --------
        >>> import granosc
        >>> [(b.lower, b.upper, b.labels) for b in granosc.scenario_model("fig6").model.branches]
        [(0.0, 0.600933520587, ('cubic',)), (0.600933520587, 1.0, ('cubic', 'linear_contact'))]
        """
        sub = {symbols.LAYER_SYMBOLS[k]: exact_value(v) for k, v in self.constants.items()}
        exact = {t.law.label: t.law.exact_pressure.xreplace(sub) for t in self.terms}
        return smooth_branches(self.terms, self.physical_range, self.edges, self.steady_pressure, self.nu0, exact)

    @property
    def has_symbolic_edges(self) -> bool:
        """Whether a law's domain edge is a symbol or an expression in symbols
        (``nu_star`` left symbolic): then :attr:`branches` cannot order the
        edges and :attr:`conditional_branches` gives the pieces of ``p1``.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> fig6.has_symbolic_edges
        False
        >>> chains = granosc.law("linear_contact", symbolic=True)
        >>> granosc.Model(fig6.laws[0] + chains, fig6.layer).has_symbolic_edges
        True
        """
        return any(as_value(e) is None for t in self.terms for _, e in t.domain.edges)

    @functools.cached_property
    def conditional_branches(self) -> tuple[ConditionalBranch, ...]:
        """The pieces of ``p1`` with symbolic edges, each with the condition on
        ``nu`` under which it holds (:func:`granosc.model.domains.conditional_branches`).

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> model = granosc.Model(fig6.laws[0] + granosc.law("linear_contact", symbolic=True), fig6.layer)
        >>> [b.condition for b in model.conditional_branches]
        [(nu >= nu_star) & (nu > 0) & (nu < 1), (nu > 0) & (nu < 1) & (nu < nu_star)]
        """
        return conditional_branches(self.terms, self.steady_pressure)

    @property
    def is_numeric(self) -> bool:
        """Whether ``p1`` has no symbol but ``nu`` (numeric analysis possible).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.is_numeric
        True
        >>> granosc.Model(granosc.law("cubic", symbolic=True), granosc.Layer.symbolic()).is_numeric
        False
        """
        return self.p1.free_symbols <= {symbols.nu}

    # -- analysis ----------------------------------------------------------------------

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

    def with_laws(self, laws: Law | LawSum | Iterable[Law]) -> Model:
        """Other laws on the same layer.

        Parameters
        ----------
        laws : Law, LawSum or iterable of Law
            The new laws, as for :class:`Model`.

        Raises
        ------
        ParameterError
            On a contracted model (change its base instead), or bad laws.

        Examples
        --------
        >>> import granosc
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> fig6.with_laws(fig6.laws[:1])
        Model(cubic, nu0=0.600000000000000)
        """
        if self.contraction is not None:
            raise ParameterError(
                "a contracted model's laws are derived; change its base model (model.contraction.base) instead"
            )
        return Model(laws, self.layer, registry=self._registry, name=self.name)

    def with_parameter(self, name: str, value: Any) -> Model:
        """The model with one quantity changed: a layer quantity (``"nu0"``) or
        a law parameter as ``"<law label>.<parameter>"``.  A contracted model is
        changed on its base and contracted again (the rule sees the new value).

        Parameters
        ----------
        name : str
            A quantity name, as for :meth:`quantity`.
        value : float, str or sympy expression
            The new value, SI (or a string with a unit).

        Raises
        ------
        UnknownNameError, ParameterError
            An unknown name, or a value out of range.

        Examples
        --------
        >>> import granosc
        >>> stiffer = granosc.scenario_model("fig6").model.with_parameter("linear_contact.K", 821.84)
        >>> stiffer.laws[1].values["K"]  # N/m
        821.840000000000
        """
        if not isinstance(name, str):
            raise ParameterError(
                f"with_parameter: name = {clip(repr(name))}: expected a quantity name (a string "
                f"such as 'nu0' or 'linear_contact.K')"
            )
        if self.contraction is not None:
            return self.contraction.reapply(self.contraction.base.with_parameter(name, value))
        q = self.quantity(name)
        if q.law is None:
            return self.with_layer(**{q.name: value})
        return self.with_laws([law.with_values(**{q.key: value}) if law.label == q.law else law for law in self.laws])

    def with_layer(self, **changes: Any) -> Model:
        """The same laws on a layer with some quantities changed.

        Parameters
        ----------
        **changes : float, str, sympy expression or None
            As :meth:`Layer.replace`: layer quantities (SI) or relation
            parameters by name.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.with_layer(nu0=0.61).nu0
        0.610000000000000
        """
        if self.contraction is not None:
            return self.contraction.reapply(self.contraction.base.with_layer(**changes))
        return Model(self.laws, self.layer.replace(**changes), registry=self._registry, name=self.name)

    def describe(self) -> dict[str, Any]:
        """JSON-ready summary of the laws and constants (each with its SI
        unit and where it came from: given, or the relation that computed it).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.describe()["layer"]["T0"]
        {'value': 1.923080769397083e-05, 'unit': 'm^2/s^2', 'source': 'jenkins_berzi_temperature'}
        """
        consts = {}
        for k, v in self.constants.items():
            f = as_value(v)
            consts[k] = {
                "value": f if f is not None else str(v),
                "unit": LAYER_PARAMETERS[k].unit,
                "source": self.provenance.get(k, "given"),
            }
        laws = []
        for law, t in zip(self.laws, self.terms, strict=True):  # the analyses that describe a model have its terms
            d = law.to_dict()
            if t.singular:  # only where granosc derived edges: other laws as before
                d["domain_from_singularities"] = {
                    **t.domain.to_dict(),
                    "singularities": [{"side": side, "nu": x.nu, "kind": x.kind} for side, x in t.singular],
                }
            laws.append(d)
        return {"name": self.name, "laws": laws, "layer": consts}

    def to_spec(self) -> dict[str, Any]:
        """The model as plain data (law names and numbers), to rebuild it
        elsewhere with :meth:`from_spec`: in another process, say, where
        compiled functions cannot be sent.

        Examples
        --------
        >>> import granosc
        >>> list(granosc.scenario_model("fig6").model.to_spec())
        ['name', 'laws', 'layer', 'relation_parameters']
        """
        return spec.to_spec(self)

    @classmethod
    def from_spec(cls, data: dict[str, Any], registry: Registry | None = None) -> Model:
        """The model described by :meth:`to_spec` data.

        Parameters
        ----------
        data : dict
            What :meth:`to_spec` gave (plain data, JSON-safe).
        registry : Registry, optional
            Where the laws are looked up (default: the process-wide one).

        Examples
        --------
        >>> import granosc
        >>> spec = granosc.scenario_model("fig6").model.to_spec()
        >>> granosc.Model.from_spec(spec)
        Model(cubic + linear_contact, nu0=0.600000000000000)
        """
        laws, layer, name = spec.parts_from_spec(data, default_registry(registry))
        return cls(laws, layer, registry=registry, name=name)

    def _repr_latex_(self) -> str:
        """``p_1(\\nu) = ...`` as the laws write it (floats to 6 digits,
        broken over lines when long) and the steady state ``\\nu_0``."""
        p1 = display.latex(self.p1, None, lhs="p_1(\\nu)")
        if self.nu0 == symbols.nu0:  # a symbolic steady state: nothing to add
            return f"${p1}$"
        return f"${p1},\\quad \\nu_0 = {display.value_latex(self.nu0)}$"

    def __repr__(self) -> str:
        return f"Model({' + '.join(law.label for law in self.laws)}, nu0={self.nu0})"
