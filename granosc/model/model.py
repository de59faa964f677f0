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
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import sympy as sp

from .. import symbols
from ..errors import AnalysisError, ParameterError, unknown_name
from ..laws import Domain, Law, LawSum, Value, as_value
from .layer import LAYER_PARAMETERS, Layer
from .quantity import Quantity, resolve_quantity
from ..plugin import default_registry

if TYPE_CHECKING:
    from .contraction import Contraction
    from ..plugin.registry import Registry
    from ..analysis.results import EquilibriumAnalysis

__all__ = ["Model", "Branch", "Term"]


@dataclass(frozen=True)
class Term:
    """One law inside a model: its pressure and domain with the layer put in."""

    law: Law
    pressure: sp.Expr
    domain: Domain

    @property
    def lower(self) -> sp.Expr | None:
        return self.domain.lower

    @property
    def upper(self) -> sp.Expr | None:
        return self.domain.upper

    @property
    def outside(self) -> str:
        return self.domain.outside

    @property
    def switching(self) -> bool:
        """Whether the law switches off outside a finite domain (a kink or jump in ``p1``)."""
        return self.outside == "zero" and bool(self.domain.edges)

    def piecewise(self, x: sp.Expr = symbols.nu) -> sp.Expr:
        """The contribution everywhere (zero outside a switching domain)."""
        expr = self.pressure.xreplace({symbols.nu: x}) if x is not symbols.nu else self.pressure
        if not self.switching:
            return expr
        return sp.Piecewise((expr, self.domain.condition(x)), (0, True))

    @property
    def kinks(self) -> tuple[float, ...]:
        """Volume fractions where the law's own formula switches: where the
        relations in its ``Piecewise`` conditions (``nu < 0.49``,
        ``nu/nu_f < 1``, ...) change truth.  The model cuts its branches there.

        Raises :class:`AnalysisError` when a threshold cannot be found."""
        out = set()
        for pw in self.pressure.atoms(sp.Piecewise):
            for _, cond in pw.args:
                for rel in cond.atoms(sp.core.relational.Relational):
                    diff = rel.lhs - rel.rhs
                    if not diff.has(symbols.nu):
                        continue
                    if diff.free_symbols - {symbols.nu}:
                        raise AnalysisError(f"law {self.law.label}: its formula switches where {rel} and that "
                                            "depends on symbols; give them numbers")
                    try:
                        roots = sp.solve(sp.Eq(diff, 0), symbols.nu)
                    except NotImplementedError:
                        raise AnalysisError(f"law {self.law.label}: cannot find where {rel} switches") from None
                    for r in roots:
                        c = complex(sp.N(r))
                        if abs(c.imag) < 1e-12 and 0.0 < c.real < 1.0:
                            out.add(float(c.real))
        return tuple(sorted(out))

    def piece(self, x: float) -> sp.Expr:
        """The pressure with every ``Piecewise`` in ``nu`` replaced by its piece at ``x``."""
        if not self.pressure.has(sp.Piecewise):
            return self.pressure

        def choose(pw):
            for expr, cond in pw.args:
                if bool(cond.subs(symbols.nu, x)):
                    return expr
            raise AnalysisError(f"law {self.law.label}: no piece of its formula holds at nu = {x:g}")

        return self.pressure.replace(lambda e: isinstance(e, sp.Piecewise) and e.has(symbols.nu), choose)

    def active_at(self, x: float) -> bool:
        """Whether the law acts at the volume fraction ``x`` (numeric edges)."""
        lo = None if self.lower is None else as_value(self.lower)
        hi = None if self.upper is None else as_value(self.upper)
        return (lo is None or x >= lo) and (hi is None or x < hi)


@dataclass(frozen=True)
class Branch:
    """A smooth piece of ``p1``: the interval ``lower <= nu < upper`` and the
    laws active on it."""

    lower: float
    upper: float
    labels: tuple[str, ...]
    p1: sp.Expr
    lower_open: bool = False   # True where a law diverges at the edge
    upper_open: bool = True
    #: ``p1`` rebuilt from the exact (rational) values of the floats given, so
    #: that root finding sees the numbers the user gave, not their products
    #: rounded by sympy's automatic distribution of float coefficients.
    p1_exact: sp.Expr | None = None
    #: ``p1`` continued a little past the branch's ends, for integrators whose
    #: stages overshoot an edge before the crossing is located: the formulas
    #: themselves where they continue as real numbers, clamped at the edge
    #: where they do not (a 3/2 power below nu_star).
    p1_extended: sp.Expr | None = None

    @property
    def name(self) -> str:
        return "+".join(self.labels) if self.labels else "(no law)"


class Model:
    """A composition of pressure laws about the steady state of a layer.

    Parameters
    ----------
    laws : Law, LawSum or iterable of Law
        The pressure contributions; ``cubic + linear_contact``.
    layer : Layer
        Steady state and constants; missing ``T0``/``p0`` are computed by the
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
    """

    def __init__(self, laws: Law | LawSum | Iterable[Law], layer: Layer, *,
                 registry: Registry | None = None, name: str = "", contraction: Contraction | None = None) -> None:
        if isinstance(laws, Law):
            laws = (laws,)
        laws = tuple(laws)
        if not laws:
            raise ParameterError("a model needs at least one law")
        for law in laws:
            if not isinstance(law, Law):
                raise ParameterError(f"a model is made of laws, got {type(law).__name__}: {law!r}")
        self.laws: tuple[Law, ...] = _unique_labels(laws)
        self.layer = layer
        self.name = name
        #: The stiffness contraction that made this model, if any.
        self.contraction = contraction
        self._registry = registry
        self.constants, self.provenance = self._resolve()

    # -- the layer quantities ----------------------------------------------------

    @property
    def registry(self) -> Registry:
        """Where the model finds the relations that compute missing quantities."""
        return default_registry(self._registry)

    def _needed(self) -> set[str]:
        need = {"rho_s", "H0", "nu0"}
        layer_syms = set(symbols.LAYER_SYMBOLS.values())
        for law in self.laws:
            exprs = [law.pressure] + [e for _, e in law.domain.edges] + list(law.derived.values())
            for e in exprs:
                need |= {x.name for x in sp.sympify(e).free_symbols & layer_syms}
        return need

    def _resolve(self) -> tuple[dict[str, Value], dict[str, str]]:
        constants: dict[str, Value] = {}
        provenance: dict[str, str] = {}
        options = dict(self.layer.relation_parameters)
        used_options: set[str] = set()

        def get(name: str, why: str, stack: tuple[str, ...] = ()) -> Value:
            if name in constants:
                return constants[name]
            given = self.layer.get(name)
            if given is not None:
                constants[name], provenance[name] = given, "given"
                return given
            rel = self.registry.provider(name) if name not in stack else None
            p = LAYER_PARAMETERS[name]
            if rel is None:
                raise ParameterError(
                    f"the model needs {name} ({p.description}, {p.unit}) for {why}; give it"
                )
            inputs: dict[str, Any] = {}
            for q in rel.parameters:
                if q.name in LAYER_PARAMETERS:
                    inputs[q.name] = get(q.name, f"{name} from relation {rel.name}", stack + (name,))
                elif q.name in options:
                    inputs[q.name] = options[q.name]
                    used_options.add(q.name)
            value = rel.evaluate(**inputs)
            value = LAYER_PARAMETERS[name].validate(value, f"{name} from relation {rel.name}")
            constants[name], provenance[name] = value, rel.name
            return value

        for name in sorted(self._needed(), key=list(LAYER_PARAMETERS).index):
            users = [law.label for law in self.laws if _uses(law, name)]
            get(name, "law " + ", ".join(users) if users else "the oscillator")
        # quantities given but not needed are kept: they are still the layer
        for name, value in self.layer.values.items():
            if name not in constants:
                constants[name], provenance[name] = value, "given"
        known_options = {q.name for rel in self.registry.relations() if rel.provides
                         for q in rel.parameters} - set(LAYER_PARAMETERS)
        for key in options:
            if key not in known_options:
                raise unknown_name("layer or relation parameter", key, set(LAYER_PARAMETERS) | known_options)
        return constants, provenance

    def constant(self, name: str) -> Value:
        """A layer quantity of the model (given or computed)."""
        try:
            return self.constants[name]
        except KeyError:
            p = LAYER_PARAMETERS.get(name)
            what = f" ({p.description}, {p.unit})" if p else ""
            raise ParameterError(f"the model has no value for {name}{what}; give it") from None

    def number(self, name: str) -> float | None:
        v = self.constants.get(name)
        return None if v is None else as_value(v)

    @functools.cached_property
    def _substitution(self) -> dict[sp.Symbol, sp.Expr]:
        return {symbols.LAYER_SYMBOLS[k]: v for k, v in self.constants.items()}

    def substitute(self, expr: Any) -> sp.Expr:
        """``expr`` with the model's layer quantities put in."""
        return sp.sympify(expr).xreplace(self._substitution)

    # -- symbolic pieces -------------------------------------------------------------

    @functools.cached_property
    def terms(self) -> tuple[Term, ...]:
        """The laws with the layer put in."""
        out = []
        for law in self.laws:
            dom = law.domain
            out.append(Term(
                law=law,
                pressure=self.substitute(law.pressure),
                domain=Domain(
                    lower=None if dom.lower is None else self.substitute(dom.lower),
                    upper=None if dom.upper is None else self.substitute(dom.upper),
                    outside=dom.outside,
                ),
            ))
        return tuple(out)

    @property
    def nu0(self) -> Value:
        """Steady-state volume fraction."""
        return self.constants["nu0"]

    @property
    def inertia(self) -> sp.Expr:
        """``rho_s H0^2`` in kg/m: ``nu1'' = -p1/inertia``."""
        return self.constants["rho_s"] * self.constants["H0"] ** 2

    @functools.cached_property
    def pressure(self) -> sp.Expr:
        """Total pressure of the laws ``P(nu)`` in Pa (piecewise)."""
        return sp.Add(*[t.piecewise() for t in self.terms])

    @functools.cached_property
    def steady_pressure(self) -> sp.Expr:
        """``P(nu0)``, Pa: the level subtracted to make ``p1``."""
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
        """Pressure perturbation ``p1 = P(nu) - P(nu0)`` in Pa, in terms of ``nu``."""
        return self.pressure - self.steady_pressure

    @property
    def p1_of_nu1(self) -> sp.Expr:
        """``p1`` in terms of the perturbation ``nu1 = nu - nu0`` (the paper's variable)."""
        return self.p1.xreplace({symbols.nu: self.nu0 + symbols.nu1})

    @functools.cached_property
    def potential(self) -> sp.Expr:
        """``U(nu) = (1/(rho_s H0^2)) int_{nu0}^{nu} p1 ds`` in 1/s^2.

        A switching law contributes ``int_{c0}^{clip(nu)} p ds``, with ``clip``
        the clamp to its domain and ``c0 = clip(nu0)``: exact, continuous
        across the edges, and zero at ``nu0``.  Each integral is expanded
        about its lower limit, so that ``U`` near ``nu0`` is not the small
        difference of large antiderivatives.
        """
        n0 = self.nu0
        u = symbols.s
        total = -self.steady_pressure * (symbols.nu - n0)
        for t in self.terms:
            switching = t.switching

            def clip(x, t=t):
                if t.lower is not None:
                    x = sp.Max(x, t.lower)
                if t.upper is not None:
                    x = sp.Min(x, t.upper)
                return x

            c0 = clip(n0) if switching else n0
            G = _antiderivative(t.pressure.xreplace({symbols.nu: c0 + u}), u)
            upper = (clip(symbols.nu) if switching else symbols.nu) - c0
            total += G.xreplace({u: upper})
        return total / self.inertia

    def energy(self) -> sp.Expr:
        """``E = w^2/2 + U(nu0 + nu1)`` in 1/s^2, conserved along orbits."""
        return symbols.w**2 / 2 + self.potential.xreplace({symbols.nu: self.nu0 + symbols.nu1})

    @functools.cached_property
    def rhs(self) -> sp.Matrix:
        """The first-order system ``d/dt (nu1, w) = (w, -p1/(rho_s H0^2))``."""
        return sp.Matrix([symbols.w, -self.p1_of_nu1 / self.inertia])

    @functools.cached_property
    def jacobian(self) -> sp.Matrix:
        """``[[0, 1], [-p1'(nu)/(rho_s H0^2), 0]]`` of the first-order system."""
        return self.rhs.jacobian(sp.Matrix([symbols.nu1, symbols.w]))

    # -- branches ---------------------------------------------------------------

    @functools.cached_property
    def edges(self) -> tuple[tuple[float, str, str], ...]:
        """Numeric domain edges and formula kinks as ``(nu, law label, side)``,
        ``side`` one of ``lower``, ``upper``, ``kink``."""
        out = []
        for t in self.terms:
            for side, e in (("lower", t.lower), ("upper", t.upper)):
                if e is None:
                    continue
                v = as_value(e)
                if v is None:
                    raise AnalysisError(
                        f"the {side} edge of law {t.law.label} is symbolic ({e}); branch analysis "
                        f"needs it as a number"
                    )
                out.append((v, t.law.label, side))
            out.extend((v, t.law.label, "kink") for v in t.kinks)
        return tuple(sorted(out))

    @functools.cached_property
    def physical_range(self) -> tuple[float, float, bool, bool]:
        """``(lower, upper, lower_open, upper_open)`` of the volume fraction:
        ``(0, 1)`` cut by laws that are undefined outside their domain."""
        lo, hi, lo_open, hi_open = 0.0, 1.0, True, True
        for t in self.terms:
            if t.outside != "undefined":
                continue
            for side, e in (("lower", t.lower), ("upper", t.upper)):
                if e is None:
                    continue
                v = as_value(e)
                if v is None:
                    raise AnalysisError(f"the {side} edge of law {t.law.label} is symbolic ({e})")
                if side == "lower" and v >= lo:
                    lo, lo_open = v, False
                if side == "upper" and v <= hi:
                    hi, hi_open = v, True
        if not lo < hi:
            raise AnalysisError(f"the laws leave no volume fraction where all are defined ({lo:g} to {hi:g})")
        return lo, hi, lo_open, hi_open

    def _exact_pressure(self, law: Law) -> sp.Expr:
        sub = {symbols.LAYER_SYMBOLS[k]: _exact(v) for k, v in self.constants.items()}
        return law.exact_pressure.xreplace(sub)

    @functools.cached_property
    def branches(self) -> tuple[Branch, ...]:
        """The smooth pieces of ``p1`` between the domain edges."""
        lo, hi, lo_open, hi_open = self.physical_range
        cuts = sorted({lo, hi} | {v for v, _, _ in self.edges if lo < v < hi})
        steady = self.steady_pressure
        x0 = as_value(self.nu0)
        exact = {t.law.label: self._exact_pressure(t.law) for t in self.terms}
        piecewise = any(t.pressure.has(sp.Piecewise) for t in self.terms)
        steady_exact = None
        if x0 is not None:
            n0 = _exact(self.nu0)
            steady_exact = sp.Add(*[exact[t.law.label].xreplace({symbols.nu: n0}) for t in self.terms
                                    if t.law.subtract_steady and (not t.switching or t.active_at(x0))])
        out = []
        for a, b in zip(cuts, cuts[1:]):
            mid = 0.5 * (a + b)
            active = [t for t in self.terms if not t.switching or t.active_at(mid)]
            expr = sp.Add(*[t.piece(mid) for t in active]) - steady
            p1_exact = None
            if steady_exact is not None and not piecewise:
                p1_exact = sp.Add(*[exact[t.law.label] for t in active]) - steady_exact
            extended = sp.Add(*[_continued(t, mid) for t in active]) - steady
            out.append(Branch(lower=a, upper=b, labels=tuple(t.law.label for t in active), p1=expr,
                              lower_open=(a == lo and lo_open), upper_open=True, p1_exact=p1_exact,
                              p1_extended=extended))
        return tuple(out)

    @property
    def is_numeric(self) -> bool:
        """Whether ``p1`` has no symbol but ``nu`` (numeric analysis possible)."""
        return self.p1.free_symbols <= {symbols.nu}

    # -- analysis ----------------------------------------------------------------------

    def equilibria(self, symbolic: bool | None = None) -> EquilibriumAnalysis:
        """Every equilibrium in the physical range, classified.

        Parameters
        ----------
        symbolic : bool, optional
            Force symbolic (``True``) or numeric (``False``) root finding; by
            default symbolic when parameters are left as symbols.
        """
        from ..analysis.equilibria import analyse

        if symbolic is None:
            symbolic = not self.is_numeric
        if symbolic not in self._analyses:  # a model is immutable: its analysis never changes
            self._analyses[symbolic] = analyse(self, symbolic=symbolic)
        return self._analyses[symbolic]

    @functools.cached_property
    def _analyses(self) -> dict[bool, EquilibriumAnalysis]:
        return {}

    def quantity(self, name: str, role: str = "quantity") -> Quantity:
        """The quantity called ``name``: a layer quantity (``"nu0"``), a law
        parameter as ``"<law label>.<parameter>"``, or a parameter name that
        exactly one law has (``"K"``).  ``role`` names it in errors."""
        return resolve_quantity(self, name, role)

    def with_laws(self, laws: Law | LawSum | Iterable[Law]) -> Model:
        if self.contraction is not None:
            raise ParameterError("a contracted model's laws are derived; change its base model "
                                 "(model.contraction.base) instead")
        return Model(laws, self.layer, registry=self._registry, name=self.name)

    def with_parameter(self, name: str, value: Any) -> Model:
        """The model with one quantity changed: a layer quantity (``"nu0"``) or
        a law parameter as ``"<law label>.<parameter>"``.  A contracted model is
        changed on its base and contracted again (the rule sees the new value)."""
        if self.contraction is not None:
            return self.contraction.reapply(self.contraction.base.with_parameter(name, value))
        q = self.quantity(name)
        if q.law is None:
            return self.with_layer(**{q.name: value})
        return self.with_laws([law.with_values(**{q.key: value}) if law.label == q.law else law for law in self.laws])

    def with_layer(self, **changes: Any) -> Model:
        """The same laws on a layer with some quantities changed."""
        if self.contraction is not None:
            return self.contraction.reapply(self.contraction.base.with_layer(**changes))
        return Model(self.laws, self.layer.replace(**changes), registry=self._registry, name=self.name)

    def describe(self) -> dict[str, Any]:
        """JSON-ready summary of the laws and constants."""
        consts = {}
        for k, v in self.constants.items():
            f = as_value(v)
            consts[k] = {"value": f if f is not None else str(v), "unit": LAYER_PARAMETERS[k].unit,
                         "source": self.provenance.get(k, "given")}
        return {"name": self.name, "laws": [law.to_dict() for law in self.laws], "layer": consts}

    def to_spec(self) -> dict[str, Any]:
        """The model as plain data (law names and numbers), to rebuild it
        elsewhere with :meth:`from_spec`: in another process, say, where
        compiled functions cannot be sent."""
        if self.contraction is not None:
            raise ParameterError("a contracted model has no spec; use its base (model.contraction.base)")
        laws = []
        for law in self.laws:
            values = {}
            for k, v in law.values.items():
                f = as_value(v)
                if f is None:
                    raise ParameterError(f"law {law.label}: {k} = {v} is symbolic; only numeric models have a spec")
                values[k] = f
            laws.append({"law": law.name, "construction": law.construction.name, "label": law.label,
                         "subtract_steady": law.subtract_steady, "values": values})
        layer = {}
        for k, v in self.layer.values.items():
            f = as_value(v)
            if f is None:
                raise ParameterError(f"layer: {k} = {v} is symbolic; only numeric models have a spec")
            layer[k] = f
        return {"name": self.name, "laws": laws, "layer": layer,
                "relation_parameters": dict(self.layer.relation_parameters)}

    @classmethod
    def from_spec(cls, spec: dict[str, Any], registry: Registry | None = None) -> Model:
        """The model described by :meth:`to_spec` data."""
        registry = default_registry(registry)
        laws = [registry.law_spec(e["law"]).make(e["construction"], e["label"], subtract_steady=e["subtract_steady"],
                                                   **e["values"]) for e in spec["laws"]]
        layer = Layer(**spec["layer"], **spec["relation_parameters"])
        return cls(laws, layer, registry=registry, name=spec.get("name", ""))

    def _repr_latex_(self) -> str:
        return "$p_1(\\nu) = " + sp.latex(self.p1) + "$"

    def __repr__(self) -> str:
        return f"Model({' + '.join(law.label for law in self.laws)}, nu0={self.nu0})"


def _antiderivative(integrand: sp.Expr, u: sp.Symbol) -> sp.Expr:
    """``int_0^u integrand``, exactly where sympy can.

    Floats are made exact rationals first (sympy's integrator fails on
    rational functions with float coefficients) and the result turned back
    into floats.  Where no closed form is found the integral is left
    unevaluated; :mod:`granosc.numeric` then integrates it by quadrature.
    """
    if integrand.is_polynomial(u):
        G = sp.integrate(sp.expand(integrand), u)
        return G - G.xreplace({u: 0})
    floats = integrand.atoms(sp.Float)
    exact = integrand.xreplace({f: sp.Rational(f) for f in floats})
    try:
        G = sp.integrate(exact, u)
        if G.has(sp.Integral):
            raise NotImplementedError
        # log(f) of a rational integrand stands for log|f| (same derivative);
        # sympy's choice leaves constant imaginary parts numpy cannot evaluate
        G = G.replace(sp.log, lambda a: sp.log(sp.Abs(a)))
        G = G - G.xreplace({u: 0})
        if G.has(sp.I):
            G = sp.re(sp.expand_complex(G))
        return G.evalf() if floats else G
    except Exception:  # sympy's integrator: no closed form, or it gave up
        return sp.Integral(integrand, (u, 0, u))


def _continued(t: Term, mid: float) -> sp.Expr:
    """The law's pressure on the branch through ``mid``, continued past its
    switching edges (see Branch.p1_extended)."""
    pressure = t.piece(mid)
    if not t.switching:
        return pressure
    x = symbols.nu
    for side, edge in t.domain.edges:
        e = as_value(edge)
        if e is None:
            continue
        probe = e - 1e-6 if side == "lower" else e + 1e-6
        value = pressure.xreplace({symbols.nu: sp.Float(probe)}).evalf()
        if value.free_symbols:
            continue  # symbolic parameters: keep the formula
        try:
            c = complex(value)
            real = abs(c.imag) <= 1e-12 * max(1.0, abs(c.real)) and c.real == c.real
        except (TypeError, ValueError):
            real = False
        if not real:
            x = sp.Max(x, edge) if side == "lower" else sp.Min(x, edge)
    return pressure if x is symbols.nu else pressure.xreplace({symbols.nu: x})


def _exact(v: Value) -> sp.Expr:
    """A float as the exact rational it stores; anything else unchanged."""
    return sp.Rational(v) if isinstance(v, sp.Float) else v


def _uses(law: Law, name: str) -> bool:
    sym = symbols.LAYER_SYMBOLS[name]
    exprs = [law.pressure] + [e for _, e in law.domain.edges] + list(law.derived.values())
    return any(sym in sp.sympify(e).free_symbols for e in exprs)


def _unique_labels(laws: tuple[Law, ...]) -> tuple[Law, ...]:
    seen: dict[str, int] = {}
    out = []
    for law in laws:
        label = law.label
        if label in seen:
            seen[label] += 1
            label = f"{label}_{seen[law.label]}"
        else:
            seen[label] = 1
        out.append(law if label == law.label else law.with_label(label))
    return tuple(out)
