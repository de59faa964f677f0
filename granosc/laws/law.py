"""Pressure laws: their constructions, instances and sums.

A *law* is one symbolic contribution to the pressure of the layer, in Pa: an
expression in the volume fraction ``nu`` (:data:`granosc.symbols.nu`), in its
own parameters and in the layer quantities of :mod:`granosc.symbols`
(``rho_s``, ``T0``, ``nu0``, ``d``, ...), active on an explicit domain of
``nu``.  Plugins describe laws with :class:`LawSpec`; users make instances
with values for the parameters (:meth:`LawSpec.make`, or
:func:`granosc.law`), and add instances to compose a model.

A law may be stated in several ways (a cubic by its three roots, or by its
outer roots and slopes): each way is a :class:`Construction` with its own
parameters, and all of them build the same kind of expression.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import sympy as sp

from .. import symbols
from ..display import WRAP_WIDTH, condition_latex, conditional_latex
from ..errors import ParameterError, clip, unknown_name
from .domain import Domain, _short
from .parameter import Parameter, Value, as_value, exact_number

__all__ = ["Builder", "Construction", "LawSpec", "Law", "LawSum"]


#: A builder receives the parameter values by keyword (sympy numbers or symbols).
Builder = Callable[..., Any]
"""A function of the parameter values by keyword: ``pressure(**values)``
gives the pressure in Pa, ``domain(**values)`` a :class:`Domain`,
``derived(**values)`` a dict of derived quantities.

Examples
--------
>>> from granosc import symbols
>>> pressure = lambda A, nu_star: A * (symbols.nu - nu_star)**2
>>> pressure(A=1000, nu_star=0.65)
1000*(nu - 0.65)**2
"""


@dataclass(frozen=True)
class Construction:
    """One way of stating a law.

    Parameters
    ----------
    name : str
        Short name (``"roots"``, ``"slopes"``); selected in a model file with
        ``construction = "slopes"``.
    parameters : tuple of Parameter
        What the user gives.
    pressure : callable
        ``pressure(**values) -> sympy.Expr``: the pressure in Pa, in ``nu``,
        the parameter values and layer symbols.
    domain : callable, optional
        ``domain(**values) -> Domain``; everywhere when omitted.
    derived : callable, optional
        ``derived(**values) -> {name: expr}``: quantities this construction
        derives (``nu_b``, ``C1`` from slopes), reported to the user.
    derived_units : mapping, optional
        SI unit of each derived quantity (dimensionless when not listed).
    ordered : tuple of str
        Parameter names whose values must strictly increase
        (``("nu_a", "nu_b", "nu_c")``).  Checked for numbers, and used as an
        assumption when signs are decided symbolically.
    check : callable, optional
        ``check(owner, **values)`` raises :class:`ParameterError` when the
        numbers violate any other constraint between parameters.  Called
        only when every value is a number.
    description : str
        One line on what this construction takes.

    Examples
    --------
    >>> roots = Construction("roots", (Parameter("a", "1", "lower root", lower=0.0, upper=1.0),
    ...                                Parameter("b", "1", "upper root", lower=0.0, upper=1.0)),
    ...                      lambda a, b: 1e5 * (symbols.nu - a) * (symbols.nu - b), ordered=("a", "b"))
    >>> roots.pressure(**roots.symbols())
    (-100000.0*a + 100000.0*nu)*(-b + nu)
    """

    name: str
    parameters: tuple[Parameter, ...]
    pressure: Builder
    domain: Builder | None = None
    derived: Builder | None = None
    derived_units: Mapping[str, str] = field(default_factory=dict)
    ordered: tuple[str, ...] = ()
    check: Callable[..., None] | None = None
    description: str = ""

    def check_values(self, owner: str, values: Mapping[str, float]) -> None:
        """Raise :class:`ParameterError` if numeric ``values`` break a constraint.

        Parameters
        ----------
        owner : str
            The law named in the message (``"cubic"``).
        values : mapping of str to float
            Every parameter's number, in its SI unit.

        Raises
        ------
        granosc.ParameterError
            The ``ordered`` parameters do not increase, or ``check`` fails.

        Examples
        --------
        >>> roots = Construction("roots", (Parameter("a", "1", "lower root"), Parameter("b", "1", "upper root")),
        ...                      lambda a, b: 1e5 * (symbols.nu - a) * (symbols.nu - b), ordered=("a", "b"))
        >>> roots.check_values("cubic", {"a": 0.6, "b": 0.7})
        >>> roots.check_values("cubic", {"a": 0.7, "b": 0.6})
        Traceback (most recent call last):
        ...
        granosc.errors.ParameterError: cubic: expected a < b; got a = 0.7, b = 0.6
        """
        names = list(self.ordered)
        for left, right in itertools.pairwise(names):
            if not values[left] < values[right]:
                got = ", ".join(f"{n} = {values[n]:.6g}" for n in names)
                raise ParameterError(f"{owner}: expected {' < '.join(names)}; got {got}")
        if self.check is not None:
            self.check(owner, **values)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """The names of the parameters, in order.

        Examples
        --------
        >>> Construction("c", (Parameter("A", "Pa", "scale"),), lambda A: A * symbols.nu).parameter_names
        ('A',)
        """
        return tuple(p.name for p in self.parameters)

    def parameter(self, name: str) -> Parameter:
        """The parameter called ``name``.

        Parameters
        ----------
        name : str
            A parameter name of this construction.

        Raises
        ------
        granosc.UnknownNameError
            No parameter has that name (the message suggests a close one).

        Examples
        --------
        >>> c = Construction("c", (Parameter("A", "Pa", "scale"),), lambda A: A * symbols.nu)
        >>> c.parameter("A").unit
        'Pa'
        >>> c.parameter("B")
        Traceback (most recent call last):
        ...
        granosc.errors.UnknownNameError: unknown parameter 'B'; known: A
        """
        for p in self.parameters:
            if p.name == name:
                return p
        raise unknown_name("parameter", name, self.parameter_names)

    def symbols(self) -> dict[str, sp.Symbol]:
        """Each parameter's sympy symbol by name.

        Examples
        --------
        >>> Construction("c", (Parameter("A", "Pa", "scale"),), lambda A: A * symbols.nu).symbols()
        {'A': A}
        """
        return {p.name: p.symbol for p in self.parameters}


@dataclass(frozen=True)
class LawSpec:
    """A kind of pressure law, as a plugin registers it.

    Give either ``parameters`` and ``pressure`` (and optionally ``domain``,
    ``derived``, ``check``) for a law with one way of stating it, or a tuple
    of :class:`Construction` for several.  The first construction is the
    default.

    Parameters
    ----------
    name : str
        Registry name (``"cubic"``), an identifier.
    summary : str
        One line: what the law models, with its source.
    parameters : tuple of Parameter
        What the user gives (one construction).
    pressure : callable
        ``pressure(**values) -> sympy.Expr``: the pressure in Pa, in ``nu``,
        the parameter values and layer symbols (one construction).
    domain, derived, derived_units, ordered, check
        As in :class:`Construction`, for one construction.
    constructions : tuple of Construction
        The ways of stating the law, instead of ``parameters`` and ``pressure``.
    role : str
        ``"collisional"`` or ``"contact"`` or another word the author picks;
        transforms that act on a class of laws (the stiffness contraction)
        select on it.
    reference : str
        Where the formula comes from (paper and equation).

    Raises
    ------
    granosc.ParameterError
        Both ``pressure`` and ``constructions`` given.

    Examples
    --------
    >>> chain = LawSpec("chain", "a force-chain pressure",
    ...                 parameters=(Parameter("A", "Pa", "pressure scale", lower=0.0),
    ...                             Parameter("nu_star", "1", "chain onset", lower=0.0, upper=1.0)),
    ...                 pressure=lambda A, nu_star: A * (symbols.nu - nu_star)**2,
    ...                 domain=lambda A, nu_star: Domain(lower=nu_star), role="contact")
    >>> chain.make(A=1000, nu_star=0.65)
    Law('chain': chain[default](A=1000, nu_star=0.65))
    """

    name: str
    summary: str
    parameters: tuple[Parameter, ...] = ()
    pressure: Builder | None = None
    domain: Builder | None = None
    derived: Builder | None = None
    derived_units: Mapping[str, str] = field(default_factory=dict)
    ordered: tuple[str, ...] = ()
    check: Callable[..., None] | None = None
    constructions: tuple[Construction, ...] = ()
    role: str = "collisional"
    reference: str = ""

    def __post_init__(self) -> None:
        if self.pressure is not None:
            if self.constructions:
                raise ParameterError(f"law {self.name}: give pressure= or constructions=, not both")
            single = Construction(
                name="default",
                parameters=tuple(self.parameters),
                pressure=self.pressure,
                domain=self.domain,
                derived=self.derived,
                derived_units=dict(self.derived_units),
                ordered=tuple(self.ordered),
                check=self.check,
                description="",
            )
            object.__setattr__(self, "constructions", (single,))
        object.__setattr__(self, "constructions", tuple(self.constructions))
        if self.constructions and not self.parameters:
            object.__setattr__(self, "parameters", self.constructions[0].parameters)

    @property
    def construction_names(self) -> tuple[str, ...]:
        """The names of the constructions, the default first.

        Examples
        --------
        >>> LawSpec("lin", "linear", parameters=(Parameter("A", "Pa", "scale"),),
        ...         pressure=lambda A: A * symbols.nu).construction_names
        ('default',)
        """
        return tuple(c.name for c in self.constructions)

    def construction(self, name: str | None = None, given: Iterable[str] = ()) -> Construction:
        """The construction called ``name`` or, without a name, the first one
        whose parameters include every name in ``given``.

        Parameters
        ----------
        name : str, optional
            A construction's name (``"slopes"``).
        given : iterable of str
            Parameter names the user gave, to pick a construction by.

        Raises
        ------
        granosc.UnknownNameError
            No construction called ``name``, or a parameter no construction has.
        granosc.ParameterError
            No one construction takes every name given.

        Examples
        --------
        >>> spec = LawSpec("lin", "linear", parameters=(Parameter("A", "Pa", "scale"),),
        ...                pressure=lambda A: A * symbols.nu)
        >>> spec.construction(given=["A"]).name
        'default'
        >>> spec.construction("slopes")
        Traceback (most recent call last):
        ...
        granosc.errors.UnknownNameError: unknown construction of law 'lin' 'slopes'; known: default
        """
        if name is not None:
            for c in self.constructions:
                if c.name == name:
                    return c
            raise unknown_name(f"construction of law {self.name!r}", name, self.construction_names)
        given = set(given)
        for c in self.constructions:
            if given <= set(c.parameter_names):
                return c
        c0 = self.constructions[0]
        stray = sorted(given - set(c0.parameter_names))
        if len(self.constructions) == 1:
            raise unknown_name(f"parameter of law {self.name!r}", stray[0], c0.parameter_names)
        ways = "; ".join(f"{c.name}({', '.join(c.parameter_names)})" for c in self.constructions)
        raise ParameterError(
            f"law {self.name}: no construction takes all of {', '.join(sorted(given))}; constructions: {ways}"
        )

    def make(
        self,
        construction: str | None = None,
        label: str | None = None,
        *,
        symbolic: bool = False,
        owner: str | None = None,
        subtract_steady: bool = True,
        **values: Any,
    ) -> Law:
        """An instance of this law with the given parameter values.

        Parameters left out take their defaults; with ``symbolic=True`` they
        stay as their sympy symbols instead (for symbolic analysis).
        Values may be numbers (SI), strings with a fixed unit (``"30 GPa"``),
        or sympy expressions.  ``owner`` names the law in error messages
        (default: its label and name).  ``subtract_steady=False`` keeps the
        law out of the steady level ``P(nu0)`` (see :attr:`Law.subtract_steady`).

        Parameters
        ----------
        construction : str, optional
            The construction's name; by default the first that takes every
            parameter given.
        label : str, optional
            The instance's label in a model (default: the law's name).
        symbolic : bool
            Leave the parameters not given as their symbols.
        owner : str, optional
            The name used in error messages.
        subtract_steady : bool
            Whether the model subtracts this law's steady value.
        **values : float, str or sympy expression
            Parameter values, SI (or strings with a unit).

        Returns
        -------
        Law

        Raises
        ------
        ParameterError, UnknownNameError
            For a missing, unknown or out-of-range parameter, or values that
            break a constraint between parameters.

        Examples
        --------
        >>> spec = LawSpec("lin", "linear", parameters=(Parameter("A", "Pa", "scale", lower=0.0),),
        ...                pressure=lambda A: A * symbols.nu)
        >>> spec.make(A="2 kPa").pressure
        2000.0*nu
        >>> spec.make(symbolic=True).pressure
        A*nu
        >>> spec.make()
        Traceback (most recent call last):
        ...
        granosc.errors.ParameterError: lin: parameter A is required (scale; 0 < A, Pa)
        """
        if label is not None and (not isinstance(label, str) or not label.isidentifier()):
            raise ParameterError(
                f"law {self.name}: label = {clip(repr(label))}: expected an identifier (letters, "
                "digits, _), since it names the law's quantities as <label>.<parameter>"
            )
        c = self.construction(construction, values)
        if owner is None:
            owner = self.name if label is None else f"{label} ({self.name})"
        resolved: dict[str, Value] = {}
        for p in c.parameters:
            if p.name in values:
                resolved[p.name] = p.validate(values[p.name], owner)
            elif symbolic:
                resolved[p.name] = p.symbol
            elif p.default is not None:
                resolved[p.name] = exact_number(p.default)
            else:
                raise ParameterError(
                    f"{owner}: parameter {p.name} is required ({p.description}; {p.range_text()}"
                    + (f", {p.unit}" if p.unit != "1" else "")
                    + ")"
                )
        if all(as_value(v) is not None for v in resolved.values()):
            c.check_values(owner, {k: float(v) for k, v in resolved.items()})
        return Law(
            spec=self,
            construction=c,
            values=MappingProxyType(resolved),
            label=label or self.name,
            subtract_steady=bool(subtract_steady),
            label_given=label is not None,
        )

    def symbolic_pressure(self, construction: str | None = None) -> sp.Expr:
        """The pressure with every parameter as its symbol, Pa.

        Parameters
        ----------
        construction : str, optional
            The construction's name (default: the first).

        Examples
        --------
        >>> LawSpec("lin", "linear", parameters=(Parameter("A", "Pa", "scale"),),
        ...         pressure=lambda A: A * symbols.nu).symbolic_pressure()
        A*nu
        """
        c = self.construction(construction)
        return sp.sympify(c.pressure(**c.symbols()))

    def latex(self, construction: str | None = None, width: int | None = None) -> str:
        """LaTeX of ``p = ...`` with symbolic parameters, and where it acts:
        ``p_{\\mathrm{linear\\_contact}} = ... \\quad \\text{for } \\nu \\ge \\nu_{star},\\ 0
        \\text{ otherwise}``.  One line unless a ``width`` (symbols shown
        per line) is given.

        Parameters
        ----------
        construction : str, optional
            The construction's name (default: the first).
        width : int, optional
            Symbols shown per line before a break; ``None`` for one line.

        Examples
        --------
        >>> chain = LawSpec("chain", "chains", parameters=(Parameter("A", "Pa", "scale"),
        ...                                                 Parameter("nu_star", "1", "onset")),
        ...                 pressure=lambda A, nu_star: A * (symbols.nu - nu_star)**2,
        ...                 domain=lambda A, nu_star: Domain(lower=nu_star))
        >>> print(chain.latex())
        p_{\\mathrm{chain}} = A \\left(\\nu - \\nu_{star}\\right)^{2} \\quad \\text{for } \\nu \\ge \\nu_{star},\\ 0 \\text{ otherwise}
        """  # noqa: E501 (doctest output is one line, as printed)
        c = self.construction(construction)
        return _law_latex(self.name, self.symbolic_pressure(c.name), _symbolic_domain(c), width)

    def _repr_latex_(self) -> str:
        return "$" + self.latex(width=WRAP_WIDTH) + "$"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (parameters of the default construction).

        Examples
        --------
        >>> d = LawSpec("lin", "linear", parameters=(Parameter("A", "Pa", "scale"),),
        ...             pressure=lambda A: A * symbols.nu).to_dict()
        >>> d["name"], d["role"], list(d["parameters"]), d["latex"]
        ('lin', 'collisional', ['A'], 'p_{\\\\mathrm{lin}} = A \\\\nu')
        """
        first = self.constructions[0]
        return {
            "name": self.name,
            "summary": self.summary,
            "role": self.role,
            "reference": self.reference,
            "parameters": {p.name: p.to_dict() for p in first.parameters},
            "latex": self.latex(),
            "domain": _symbolic_domain(first).to_dict(),
            "constructions": [
                {
                    "name": c.name,
                    "description": c.description,
                    "parameters": {p.name: p.to_dict() for p in c.parameters},
                    "latex": self.latex(c.name),
                }
                for c in self.constructions
            ],
        }


def _latex_name(name: str) -> str:
    """``\\mathrm{linear\\_contact}`` for a law name used as a subscript."""
    escaped = name.replace("_", "\\_")
    return "\\mathrm{" + escaped + "}"


def _law_latex(label: str, pressure: sp.Expr, domain: Domain, width: int | None) -> str:
    """``p_{label} = pressure`` as its plugin writes it, with the domain as a
    condition and what the law does outside it (zero, or undefined)."""
    outside = ",\\ 0 \\text{ otherwise}" if domain.outside == "zero" else "\\text{ (undefined outside)}"
    return conditional_latex(
        f"p_{{{_latex_name(label)}}}", pressure, condition_latex(domain.lower, domain.upper), outside, width=width
    )


def _symbolic_domain(c: Construction) -> Domain:
    return c.domain(**c.symbols()) if c.domain is not None else Domain()


@dataclass(frozen=True, eq=False)
class Law:
    """An instance of a law with its parameter values (numbers or symbols).

    Add instances with ``+`` to compose the pressure of a model.  Made by
    :meth:`LawSpec.make` or :func:`granosc.law`, not by hand.

    Parameters
    ----------
    spec : LawSpec
        The kind of law.
    construction : Construction
        The way it was stated.
    values : mapping of str to sympy expression
        The validated parameter values (SI numbers or symbols).
    label : str
        Its name in a model (``"cubic"``, ``"chains"``).
    subtract_steady : bool
        Whether the model subtracts its value at the steady state (below).
    axis_scale, axis_origin : float
        The contraction of the volume-fraction axis (below); 1 and 0: none.
    frozen : tuple of (str, float)
        Layer quantities fixed for this law (below).
    label_given : bool
        Whether the label was given rather than defaulted (below).

    Examples
    --------
    >>> import granosc
    >>> chain = granosc.law("linear_contact", K=410.92, nu_star=0.6009335)
    >>> chain
    Law('linear_contact': linear_contact[default](K=410.92, nu_star=0.600934))
    >>> chain.domain.text()
    'nu >= 0.600934 (zero outside)'
    """

    spec: LawSpec
    construction: Construction
    values: Mapping[str, Value]
    label: str
    #: Whether the model subtracts this law's value at the steady state
    #: (``p1 = P(nu) - P(nu0)``, the default).  ``False`` takes the law as a
    #: pressure perturbation as written, like the chain term of the paper's
    #: eq. 11 read literally; ``nu0`` then need not be an equilibrium.
    subtract_steady: bool = True
    #: Contraction of the volume-fraction axis about ``axis_origin`` by
    #: ``axis_scale`` (1: none): the law acts as ``p(origin + (nu - origin)/scale)``
    #: and its edges move to ``origin + scale (edge - origin)``.  Set by
    #: :func:`granosc.transform.contract`.
    axis_scale: float = 1.0
    axis_origin: float = 0.0
    #: Layer quantities fixed for this law (``(("nu0", 0.6), ...)``): a
    #: contracted law keeps the steady state of the uncontracted model, so that
    #: the contraction is exactly a change of the volume-fraction variable.
    frozen: tuple[tuple[str, float], ...] = ()
    #: Whether the label was given (a model refuses two laws given the same
    #: label; a default label, the law's name, is numbered instead: ``cubic_2``).
    label_given: bool = False

    def _mapped(self, expr: sp.Expr, exact: bool = False) -> sp.Expr:
        if self.frozen:
            num = (lambda v: sp.Rational(v)) if exact else sp.Float
            expr = expr.xreplace({symbols.LAYER_SYMBOLS[k]: num(v) for k, v in self.frozen})
        if self.axis_scale == 1.0:
            return expr
        o, s_ = sp.Rational(self.axis_origin), sp.Rational(self.axis_scale)
        return expr.xreplace({symbols.nu: o + (symbols.nu - o) / s_})

    @property
    def name(self) -> str:
        """The registry name of the law.

        Examples
        --------
        >>> import granosc
        >>> granosc.law("linear_contact", "default", "chains", K=410.92, nu_star=0.6).name
        'linear_contact'
        """
        return self.spec.name

    # built once per instance: constructions can be costly (derivatives of
    # piecewise branch laws) and an instance never changes
    @functools.cached_property
    def pressure(self) -> sp.Expr:
        """The pressure contribution in Pa, inside the domain (sympy, in ``nu``).

        Examples
        --------
        >>> import granosc
        >>> granosc.law("linear_contact", K=410.92, nu_star=0.6009335).pressure
        1232.76*sqrt(2)*nu0*(nu - 0.6009335)/(pi*d)
        """
        return self._mapped(sp.sympify(self.construction.pressure(**self.values)))

    @functools.cached_property
    def exact_pressure(self) -> sp.Expr:
        """The pressure built from the exact rationals of the float values
        (for root finding that sees the numbers as given), Pa.

        Examples
        --------
        >>> import granosc
        >>> chain = granosc.law("linear_contact", K=400.0, nu_star=0.625)
        >>> chain.pressure
        1200.0*sqrt(2)*nu0*(nu - 0.625)/(pi*d)
        >>> chain.exact_pressure
        1200*sqrt(2)*nu0*(nu - 5/8)/(pi*d)
        """
        values = {k: sp.Rational(v) if isinstance(v, sp.Float) else v for k, v in self.values.items()}
        return self._mapped(sp.sympify(self.construction.pressure(**values)), exact=True)

    @functools.cached_property
    def domain(self) -> Domain:
        """The domain with the parameter values put in (edges in volume fraction).

        Examples
        --------
        >>> import granosc
        >>> granosc.law("linear_contact", K=410.92, nu_star=0.6009335).domain
        Domain(lower=0.600933500000000, upper=None, outside='zero')
        """
        c = self.construction
        dom = c.domain(**self.values) if c.domain is not None else Domain()
        if self.axis_scale == 1.0 and not self.frozen:
            return dom
        o, s_ = self.axis_origin, self.axis_scale
        fix = {symbols.LAYER_SYMBOLS[k]: sp.Float(v) for k, v in self.frozen}

        def move(e):
            return None if e is None else o + s_ * (sp.sympify(e).xreplace(fix) - o)

        return Domain(lower=move(dom.lower), upper=move(dom.upper), outside=dom.outside)

    @functools.cached_property
    def _derived(self) -> dict[str, sp.Expr]:
        c = self.construction
        derived = dict(c.derived(**self.values)) if c.derived is not None else {}
        fix = {symbols.LAYER_SYMBOLS[k]: sp.Float(v) for k, v in self.frozen}
        return {k: sp.sympify(v).xreplace(fix) for k, v in derived.items()} if fix else derived

    @property
    def derived(self) -> dict[str, sp.Expr]:
        """Quantities derived by the construction (may contain layer symbols),
        each in its ``derived_units`` unit.

        Examples
        --------
        >>> import granosc
        >>> granosc.law("cubic", construction="slopes", nu_a=0.566, nu_c=0.667, s_a=4e4, s_c=6e4).derived
        {'nu_b': 0.606400000000000, 'C1': 9802960.49406917}
        """
        return dict(self._derived)

    @property
    def is_numeric(self) -> bool:
        """Whether every parameter value is a number.

        Examples
        --------
        >>> import granosc
        >>> granosc.law("linear_contact", K=410.92, nu_star=0.6).is_numeric
        True
        >>> granosc.law("linear_contact", symbolic=True).is_numeric
        False
        """
        return all(as_value(v) is not None for v in self.values.values())

    def with_values(self, **changes: Any) -> Law:
        """The same law with some parameter values changed (validated again).

        Parameters
        ----------
        **changes : float, str or sympy expression
            New values by parameter name, SI (or strings with a unit).

        Raises
        ------
        granosc.ParameterError, granosc.UnknownNameError
            As :meth:`LawSpec.make`.

        Examples
        --------
        >>> import granosc
        >>> granosc.law("linear_contact", K=410.92, nu_star=0.6).with_values(K=821.84)
        Law('linear_contact': linear_contact[default](K=821.84, nu_star=0.6))
        """
        values: dict[str, Any] = dict(self.values)  # the parameters, passed to make() by name
        values.update(changes)
        law = self.spec.make(self.construction.name, self.label, subtract_steady=self.subtract_steady, **values)
        return replace(self, values=law.values)

    def with_label(self, label: str) -> Law:
        """The same law under another label (a model numbers duplicate default labels).

        Parameters
        ----------
        label : str
            The new label.

        Examples
        --------
        >>> import granosc
        >>> granosc.law("linear_contact", K=410.92, nu_star=0.6).with_label("chains").label
        'chains'
        """
        return replace(self, label=label)

    def with_axis(self, scale: float, origin: float, frozen: dict[str, float] | None = None) -> Law:
        """The law on a volume-fraction axis contracted by ``scale`` about
        ``origin``, with the layer quantities ``frozen`` fixed.

        Parameters
        ----------
        scale : float
            The contraction factor, finite and > 0 (dimensionless).
        origin : float
            The volume fraction that stays in place.
        frozen : dict of str to float, optional
            Layer quantities fixed for this law (``{"nu0": 0.6}``), SI.

        Raises
        ------
        granosc.ParameterError
            ``scale`` not finite and positive.

        Examples
        --------
        >>> import granosc
        >>> chain = granosc.law("linear_contact", K=410.92, nu_star=0.65)
        >>> chain.with_axis(0.5, 0.6).domain.text()
        'nu >= 0.625 (zero outside)'
        """
        if not (scale > 0 and math.isfinite(scale)):
            raise ParameterError(f"{self.label}: contraction scale = {scale!r}: expected a finite scale > 0")
        return replace(
            self, axis_scale=float(scale), axis_origin=float(origin), frozen=tuple(sorted((frozen or {}).items()))
        )

    def __add__(self, other: Law | LawSum) -> LawSum:
        return LawSum((self,)) + other

    def __radd__(self, other: Any) -> LawSum:
        if other == 0:  # lets sum() work
            return LawSum((self,))
        return NotImplemented

    def to_dict(self) -> dict[str, Any]:
        """The instance as plain data for JSON: label, law, construction,
        parameter values (SI floats, or expressions as text) with their
        units, domain and derived quantities.

        Examples
        --------
        >>> import granosc
        >>> d = granosc.law("linear_contact", K=410.92, nu_star=0.6).to_dict()
        >>> d["parameters"], d["units"]
        ({'K': 410.92, 'nu_star': 0.6}, {'K': 'N/m', 'nu_star': '1'})
        """
        values = {}
        for k, v in self.values.items():
            f = as_value(v)
            values[k] = f if f is not None else str(v)
        return {
            "label": self.label,
            "law": self.name,
            "construction": self.construction.name,
            "subtract_steady": self.subtract_steady,
            "axis": {"scale": self.axis_scale, "origin": self.axis_origin} if self.axis_scale != 1.0 else None,
            "parameters": values,
            "units": {p.name: p.unit for p in self.construction.parameters},
            "domain": self.domain.to_dict(),
            "derived": {k: (as_value(v) if as_value(v) is not None else str(v)) for k, v in self.derived.items()},
        }

    def latex(self, width: int | None = WRAP_WIDTH) -> str:
        """LaTeX of ``p = ...`` with the values put in (floats to 6 digits)
        and the domain: ``p_{\\mathrm{chain}} = 1000 \\left(\\nu - 0.65\\right)^{2}
        \\quad \\text{for } \\nu \\ge 0.65,\\ 0 \\text{ otherwise}``; broken over
        lines past ``width`` symbols (``None``: one line).

        Parameters
        ----------
        width : int, optional
            Symbols shown per line (default :data:`granosc.display.WRAP_WIDTH`).

        Examples
        --------
        >>> import granosc
        >>> print(granosc.law("linear_contact", K=410.92, nu_star=0.6).latex(width=None))
        p_{\\mathrm{linear\\_contact}} = \\frac{1232.76 \\sqrt{2} \\nu_{0} \\left(\\nu - 0.6\\right)}{\\pi d} \\quad \\text{for } \\nu \\ge 0.6,\\ 0 \\text{ otherwise}
        """  # noqa: E501 (doctest output is one line, as printed)
        return _law_latex(self.label, self.pressure, self.domain, width)

    def _repr_latex_(self) -> str:
        return "$" + self.latex() + "$"

    def __repr__(self) -> str:
        vals = ", ".join(f"{k}={_short(v)}" for k, v in self.values.items())
        return f"Law({self.label!r}: {self.name}[{self.construction.name}]({vals}))"


@dataclass(frozen=True)
class LawSum:
    """A sum of laws: the total pressure of a model, before the steady state
    is subtracted.

    Parameters
    ----------
    laws : tuple of Law
        The terms, in order.

    Examples
    --------
    >>> import granosc
    >>> chains = granosc.law("linear_contact", K=410.92, nu_star=0.6)
    >>> total = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16e7) + chains
    >>> len(total), [law.label for law in total]
    (2, ['cubic', 'linear_contact'])
    """

    laws: tuple[Law, ...] = field(default_factory=tuple)

    def __add__(self, other: Law | LawSum) -> LawSum:
        if isinstance(other, Law):
            return LawSum(self.laws + (other,))
        if isinstance(other, LawSum):
            return LawSum(self.laws + other.laws)
        return NotImplemented

    def __radd__(self, other: Any) -> LawSum:
        if other == 0:
            return self
        return NotImplemented

    def __iter__(self) -> Iterator[Law]:
        return iter(self.laws)

    def __len__(self) -> int:
        return len(self.laws)
