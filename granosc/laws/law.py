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
import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import sympy as sp

from .. import symbols
from ..display import WRAP_WIDTH, condition_latex, conditional_latex
from ..errors import ParameterError, unknown_name
from .domain import Domain, _short
from .parameter import Parameter, Value, as_value, exact_number

__all__ = ["Builder", "Construction", "LawSpec", "Law", "LawSum"]


#: A builder receives the parameter values by keyword (sympy numbers or symbols).
Builder = Callable[..., Any]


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
        """Raise :class:`ParameterError` if numeric ``values`` break a constraint."""
        names = list(self.ordered)
        for left, right in zip(names, names[1:]):
            if not values[left] < values[right]:
                got = ", ".join(f"{n} = {values[n]:.6g}" for n in names)
                raise ParameterError(f"{owner}: expected {' < '.join(names)}; got {got}")
        if self.check is not None:
            self.check(owner, **values)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise unknown_name("parameter", name, self.parameter_names)

    def symbols(self) -> dict[str, sp.Symbol]:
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
    role : str
        ``"collisional"`` or ``"contact"`` or another word the author picks;
        transforms that act on a class of laws (the stiffness contraction)
        select on it.
    reference : str
        Where the formula comes from (paper and equation).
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
        return tuple(c.name for c in self.constructions)

    def construction(self, name: str | None = None, given: Iterable[str] = ()) -> Construction:
        """The construction called ``name`` or, without a name, the first one
        whose parameters include every name in ``given``."""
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
            f"law {self.name}: no construction takes all of {', '.join(sorted(given))}; "
            f"constructions: {ways}"
        )

    def make(self, construction: str | None = None, label: str | None = None, *,
             symbolic: bool = False, owner: str | None = None, subtract_steady: bool = True,
             **values: Any) -> Law:
        """An instance of this law with the given parameter values.

        Parameters left out take their defaults; with ``symbolic=True`` they
        stay as their sympy symbols instead (for symbolic analysis).
        Values may be numbers (SI), strings with a fixed unit (``"30 GPa"``),
        or sympy expressions.  ``owner`` names the law in error messages
        (default: its label and name).  ``subtract_steady=False`` keeps the
        law out of the steady level ``P(nu0)`` (see :attr:`Law.subtract_steady`).

        Raises
        ------
        ParameterError, UnknownNameError
            For a missing, unknown or out-of-range parameter, or values that
            break a constraint between parameters.
        """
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
                    + (f", {p.unit}" if p.unit != "1" else "") + ")"
                )
        if all(as_value(v) is not None for v in resolved.values()):
            c.check_values(owner, {k: float(v) for k, v in resolved.items()})
        return Law(spec=self, construction=c, values=MappingProxyType(resolved), label=label or self.name,
                   subtract_steady=bool(subtract_steady), label_given=label is not None)

    def symbolic_pressure(self, construction: str | None = None) -> sp.Expr:
        """The pressure with every parameter as its symbol."""
        c = self.construction(construction)
        return sp.sympify(c.pressure(**c.symbols()))

    def latex(self, construction: str | None = None, width: int | None = None) -> str:
        """LaTeX of ``p = ...`` with symbolic parameters, and where it acts:
        ``p_{\\mathrm{linear\\_contact}} = ... \\quad \\text{for } \\nu \\ge \\nu_{star},\\ 0
        \\text{ otherwise}``.  One line unless a ``width`` (symbols shown
        per line) is given."""
        c = self.construction(construction)
        return _law_latex(self.name, self.symbolic_pressure(c.name), _symbolic_domain(c), width)

    def _repr_latex_(self) -> str:
        return "$" + self.latex(width=WRAP_WIDTH) + "$"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (parameters of the default construction)."""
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
    return conditional_latex(f"p_{{{_latex_name(label)}}}", pressure, condition_latex(domain.lower, domain.upper),
                             outside, width=width)


def _symbolic_domain(c: Construction) -> Domain:
    return c.domain(**c.symbols()) if c.domain is not None else Domain()


@dataclass(frozen=True, eq=False)
class Law:
    """An instance of a law with its parameter values (numbers or symbols).

    Add instances with ``+`` to compose the pressure of a model.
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
        """The registry name of the law."""
        return self.spec.name

    # built once per instance: constructions can be costly (derivatives of
    # piecewise branch laws) and an instance never changes
    @functools.cached_property
    def pressure(self) -> sp.Expr:
        """The pressure contribution in Pa, inside the domain (sympy, in ``nu``)."""
        return self._mapped(sp.sympify(self.construction.pressure(**self.values)))

    @functools.cached_property
    def exact_pressure(self) -> sp.Expr:
        """The pressure built from the exact rationals of the float values
        (for root finding that sees the numbers as given)."""
        values = {k: sp.Rational(v) if isinstance(v, sp.Float) else v for k, v in self.values.items()}
        return self._mapped(sp.sympify(self.construction.pressure(**values)), exact=True)

    @functools.cached_property
    def domain(self) -> Domain:
        """The domain with the parameter values put in."""
        c = self.construction
        dom = c.domain(**self.values) if c.domain is not None else Domain()
        if self.axis_scale == 1.0 and not self.frozen:
            return dom
        o, s_ = self.axis_origin, self.axis_scale
        fix = {symbols.LAYER_SYMBOLS[k]: sp.Float(v) for k, v in self.frozen}
        move = lambda e: None if e is None else o + s_ * (sp.sympify(e).xreplace(fix) - o)
        return Domain(lower=move(dom.lower), upper=move(dom.upper), outside=dom.outside)

    @functools.cached_property
    def _derived(self) -> dict[str, sp.Expr]:
        c = self.construction
        derived = dict(c.derived(**self.values)) if c.derived is not None else {}
        fix = {symbols.LAYER_SYMBOLS[k]: sp.Float(v) for k, v in self.frozen}
        return {k: sp.sympify(v).xreplace(fix) for k, v in derived.items()} if fix else derived

    @property
    def derived(self) -> dict[str, sp.Expr]:
        """Quantities derived by the construction (may contain layer symbols)."""
        return dict(self._derived)

    @property
    def is_numeric(self) -> bool:
        """Whether every parameter value is a number."""
        return all(as_value(v) is not None for v in self.values.values())

    def with_values(self, **changes: Any) -> Law:
        """The same law with some parameter values changed (validated again)."""
        values = {k: v for k, v in self.values.items()}
        values.update(changes)
        law = self.spec.make(self.construction.name, self.label, subtract_steady=self.subtract_steady, **values)
        return replace(self, values=law.values)

    def with_label(self, label: str) -> Law:
        """The same law under another label (a model numbers duplicate default labels)."""
        return replace(self, label=label)

    def with_axis(self, scale: float, origin: float, frozen: dict[str, float] | None = None) -> Law:
        """The law on a volume-fraction axis contracted by ``scale`` about
        ``origin``, with the layer quantities ``frozen`` fixed."""
        if not (scale > 0 and math.isfinite(scale)):
            raise ParameterError(f"{self.label}: contraction scale = {scale!r}: expected a finite scale > 0")
        return replace(self, axis_scale=float(scale), axis_origin=float(origin),
                       frozen=tuple(sorted((frozen or {}).items())))

    def __add__(self, other: Law | LawSum) -> LawSum:
        return LawSum((self,)) + other

    def __radd__(self, other: Any) -> LawSum:
        if other == 0:  # lets sum() work
            return LawSum((self,))
        return NotImplemented

    def to_dict(self) -> dict[str, Any]:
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
        lines past ``width`` symbols (``None``: one line)."""
        return _law_latex(self.label, self.pressure, self.domain, width)

    def _repr_latex_(self) -> str:
        return "$" + self.latex() + "$"

    def __repr__(self) -> str:
        vals = ", ".join(f"{k}={_short(v)}" for k, v in self.values.items())
        return f"Law({self.label!r}: {self.name}[{self.construction.name}]({vals}))"


@dataclass(frozen=True)
class LawSum:
    """A sum of laws: the total pressure of a model, before the steady state
    is subtracted."""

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
