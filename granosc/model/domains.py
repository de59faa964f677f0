"""Where the laws act on the volume-fraction axis: their edges and kinks, the
physical range they leave, the steady state checked against it, and the
smooth branches of ``p1`` between the edges (volume fractions dimensionless,
pressures in Pa)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp

from .. import symbols
from ..errors import AnalysisError, ParameterError
from ..laws import Law, Outside, Value, as_value
from .terms import Branch, EdgeSide, LawEdge, PhysicalRange, Term, continued, exact_value

__all__ = [
    "ConditionalBranch",
    "check_steady_state",
    "conditional_branches",
    "edge_name",
    "law_edges",
    "outside_edge",
    "physical_range",
    "smooth_branches",
]

#: Laws with a switching domain at most in :func:`conditional_branches`: it
#: takes each law on or off, 2**n cases.
MAX_SWITCHING_LAWS = 8


#: Values for the quantities a parametric model leaves free (sympy symbols to numbers).
At = Mapping[sp.Symbol, sp.Expr] | None


def law_edges(terms: Sequence[Term], at: At = None) -> tuple[LawEdge, ...]:
    """Numeric domain edges and formula kinks of the laws, in order of ``nu``.

    ``at`` gives values to the free quantities of a parametric model, for
    edges that move with them (``nu_star`` varied); each edge keeps its
    expression in :attr:`LawEdge.expr`.
    """
    out = []
    for t in terms:
        for side, e in ((EdgeSide.LOWER, t.lower), (EdgeSide.UPPER, t.upper)):
            if e is None:
                continue
            v = t.edge_value(side, at)
            if v is None:
                raise AnalysisError(
                    f"the {side} edge of law {t.law.label} is symbolic ({e}); branch analysis needs it as a number"
                )
            found = t.singularity(side)
            out.append(LawEdge(v, t.law.label, side, None if found is None else found.kind, expr=sp.sympify(e)))
        out.extend(LawEdge(v, t.law.label, EdgeSide.KINK) for v in t.kinks)
    return tuple(sorted(out))


def physical_range(terms: Sequence[Term], at: At = None) -> PhysicalRange:
    """The volume fractions where every law is defined: ``(0, 1)`` cut by
    laws that are undefined outside their domain (edges made numbers by the
    values ``at``, if given: see :func:`law_edges`)."""
    lo, hi, lo_open, hi_open = 0.0, 1.0, True, True
    lo_expr, hi_expr = sp.Integer(0), sp.Integer(1)
    for t in terms:
        if t.outside != Outside.UNDEFINED:
            continue
        for side, e in (("lower", t.lower), ("upper", t.upper)):
            if e is None:
                continue
            v = t.edge_value(side, at)
            if v is None:
                raise AnalysisError(f"the {side} edge of law {t.law.label} is symbolic ({e})")
            if side == "lower" and v >= lo:
                lo, lo_open, lo_expr = v, t.lower_open, e  # closed, but open at a pole found by granosc
            if side == "upper" and v <= hi:
                hi, hi_open, hi_expr = v, True, e
    if not lo < hi:
        raise AnalysisError(f"the laws leave no volume fraction where all are defined ({lo:g} to {hi:g})")
    return PhysicalRange(lo, hi, lo_open, hi_open, lower_expr=sp.sympify(lo_expr), upper_expr=sp.sympify(hi_expr))


def smooth_branches(
    terms: Sequence[Term],
    rng: PhysicalRange,
    edges: Sequence[LawEdge],
    steady: sp.Expr,
    nu0: Value,
    exact: dict[str, sp.Expr],
    at: At = None,
) -> tuple[Branch, ...]:
    """The smooth pieces of ``p1`` between the edges inside ``rng``.

    ``steady`` is ``P(nu0)`` (Pa); ``exact`` is each law's pressure built from
    the exact rationals of its values (for root finding that sees the numbers
    as given), by law label.  With ``at`` (values of a parametric model's
    free quantities, which move some edges), which laws act on each branch is
    decided at those values, the formulas stay in the free quantities, the
    bounds' expressions are kept (:attr:`Branch.lower_expr`) and no exact
    form is made.
    """
    lo, hi, lo_open = rng.lower, rng.upper, rng.lower_open
    inside = [e for e in edges if lo < e.nu < hi]
    cuts = sorted({lo, hi} | {e.nu for e in inside})
    # the expression of each cut: the range's ends, then the edges (the first at a value)
    bound = {lo: rng.lower_expr, hi: rng.upper_expr}
    for e in inside:
        bound.setdefault(e.nu, e.expr if e.expr is not None else sp.Float(e.nu))
    x0 = as_value(nu0)
    piecewise = any(t.pressure.has(sp.Piecewise) for t in terms)
    steady_exact = None
    if x0 is not None and at is None:
        n0 = exact_value(nu0)
        steady_exact = sp.Add(
            *[
                exact[t.law.label].xreplace({symbols.nu: n0})
                for t in terms
                if t.law.subtract_steady and (not t.switching or t.active_at(x0))
            ]
        )
    out = []
    for a, b in itertools.pairwise(cuts):
        mid = 0.5 * (a + b)
        active = [t for t in terms if not t.switching or t.active_at(mid, at)]
        expr = sp.Add(*[t.piece(mid) for t in active]) - steady
        p1_exact = None
        if steady_exact is not None and not piecewise:
            p1_exact = sp.Add(*[exact[t.law.label] for t in active]) - steady_exact
        extended = sp.Add(*[continued(t, mid, at) for t in active]) - steady
        out.append(
            Branch(
                lower=a,
                upper=b,
                labels=tuple(t.law.label for t in active),
                p1=expr,
                lower_open=(a == lo and lo_open),
                upper_open=True,
                p1_exact=p1_exact,
                p1_extended=extended,
                lower_expr=bound[a] if at is not None else None,
                upper_expr=bound[b] if at is not None else None,
            )
        )
    return tuple(out)


@dataclass(frozen=True)
class ConditionalBranch:
    """A piece of ``p1`` where a given set of laws acts, for edges that are
    symbolic: the laws ``labels``, the formula ``p1`` (Pa, in ``nu``) and the
    ``condition`` on ``nu`` (a sympy boolean in the parameters) under which
    those laws, and only those, act and every law is defined.

    ``lower`` and ``upper`` are the ends of ``0 < nu < 1``: the condition,
    not an interval, says where the branch is.
    """

    labels: tuple[str, ...]
    p1: sp.Expr
    condition: sp.Basic
    lower: float = 0.0
    upper: float = 1.0

    @property
    def name(self) -> str:
        return "+".join(self.labels) if self.labels else "(no law)"

    def holds_at(self, x: sp.Expr) -> sp.Basic:
        """The condition at ``nu = x``: ``true``, ``false`` or what must hold of
        the parameters.  Relations with numbers decide themselves; no
        ``simplify`` is tried (on a root in closed form it runs for minutes)."""
        return self.condition.xreplace({symbols.nu: x})


def conditional_branches(terms: Sequence[Term], steady: sp.Expr) -> tuple[ConditionalBranch, ...]:
    """The pieces of ``p1`` of laws whose edges are symbolic (``nu_star`` or
    ``1/b`` left as symbols): one for each set of the switching laws that act
    together, with the condition of acting (``nu >= nu_star``) and of every
    law being defined (``nu < 1/b`` for a law undefined past it).

    The order of symbolic edges is not known, so no interval can be given;
    the root finder solves each piece's formula and keeps the roots where the
    condition can hold (see :meth:`ConditionalBranch.holds_at`).  ``steady``
    is ``P(nu0)``, Pa.

    Raises
    ------
    AnalysisError
        With more than :data:`MAX_SWITCHING_LAWS` switching laws.
    """
    x = symbols.nu
    switching = [t for t in terms if t.switching]
    if len(switching) > MAX_SWITCHING_LAWS:
        raise AnalysisError(
            f"{len(switching)} laws switch at symbolic edges; the symbolic analysis takes at most "
            f"{MAX_SWITCHING_LAWS} (give their edges numbers)"
        )
    # nu > 0 unevaluated: nu is a positive symbol, so sympy would drop it, and a
    # root in closed form put in later may still be negative
    defined = [sp.StrictGreaterThan(x, 0, evaluate=False), x < 1]
    defined += [t.domain.condition(x) for t in terms if t.outside == Outside.UNDEFINED]
    out = []
    for mask in itertools.product((True, False), repeat=len(switching)):
        on = {t.law.label for t, m in zip(switching, mask, strict=True) if m}
        cond = sp.And(
            *defined,
            *[t.domain.condition(x) if t.law.label in on else sp.Not(t.domain.condition(x)) for t in switching],
        )
        if cond is sp.false:
            continue
        active = [t for t in terms if not t.switching or t.law.label in on]
        out.append(
            ConditionalBranch(
                labels=tuple(t.law.label for t in active),
                p1=sp.Add(*[t.pressure for t in active]) - steady,
                condition=cond,
            )
        )
    return tuple(out)


def outside_edge(side: str, edge: float | None, nu: float) -> bool:
    """Whether the volume fraction ``nu`` lies outside a law's ``side`` edge at ``edge``:
    below a lower edge, at or past an upper one (a domain holds ``lower <= nu < upper``);
    False for an edge not known as a number.

    Examples
    --------
    >>> outside_edge("lower", 0.6, 0.599), outside_edge("upper", 0.6, 0.6), outside_edge("upper", None, 0.9)
    (True, True, False)
    """
    return edge is not None and (nu < edge if side == "lower" else nu >= edge)


def check_steady_state(laws: tuple[Law, ...], nu0: Value, substitute) -> None:
    """Raise :class:`ParameterError` when ``nu0`` lies outside the domain of a
    law that is undefined there (``outside = "undefined"``): the steady state
    itself would be a state the model cannot describe."""
    x0 = as_value(nu0)
    if x0 is None:
        return
    for law in laws:
        dom = law.domain
        if dom.outside != Outside.UNDEFINED:
            continue
        for side, edge in dom.edges:
            v = as_value(substitute(edge))
            if v is None:
                continue
            if outside_edge(side, v, x0):
                name = edge_name(law, side)
                where = f"{name} = {v:.6g}" if name else f"{v:.6g}"
                past = "below" if side == "lower" else "at or past"
                want = f">= {v:.6g}" if side == "lower" else f"< {v:.6g}"
                raise ParameterError(
                    f"law {law.label} is undefined at nu0 = {x0:.6g}: nu0 is {past} its {side} edge {where} "
                    f"(domain {dom.text()}); choose nu0 {want}, or a law defined there"
                )


def edge_name(law: Law, side: str) -> str | None:
    """The symbolic form of the law's ``side`` edge (``"nu_rcp"``, ``"1/b"``) when
    it is an expression in its parameters, else ``None``."""
    c = law.construction
    if c.domain is None or law.axis_scale != 1.0:
        return None
    try:
        edge = getattr(c.domain(**c.symbols()), side)
    except Exception:  # a domain builder that needs numbers: no name to show
        return None
    if edge is None or as_value(edge) is not None:
        return None
    return str(edge)
