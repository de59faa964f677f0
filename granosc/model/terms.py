"""The pieces of a model: laws with the layer put in, their edges, and the smooth branches between them."""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

from .. import symbols
from ..errors import AnalysisError
from ..kinds import Kind
from ..laws import Domain, Law, Outside, Value, as_value
from .singularities import ContinuousSet, RegularPiece, Singularity, SingularityKind, Undecidable, continuous_set

__all__ = ["Branch", "EdgeSide", "LawEdge", "PhysicalRange", "Term"]


class EdgeSide(Kind):
    """Which end of a law's domain an edge is, or a kink of its own formula.

    Examples
    --------
    >>> import granosc
    >>> granosc.scenario_model("fig6").model.edges[0].side == EdgeSide.LOWER
    True
    """

    LOWER = "lower"
    UPPER = "upper"
    KINK = "kink"


@dataclass(frozen=True, order=True)
class LawEdge:
    """Where a law's domain ends, or its formula switches: ``nu``, the law's label, the side.

    ``singularity`` is set on an edge granosc derived from a singularity of
    a law that declares no domain (a pole, a branch point: see
    :mod:`granosc.model.singularities`), ``None`` on a declared edge or a kink.

    Edges sort by ``nu``.

    Parameters
    ----------
    nu : float
        Where the edge is, a volume fraction.
    law : str
        The label of the law.
    side : EdgeSide
        ``lower``, ``upper`` or ``kink``.
    singularity : SingularityKind, optional
        As above.
    expr : sympy expression, optional
        The edge in the free quantities of a parametric model (below).

    Examples
    --------
    >>> import granosc
    >>> granosc.scenario_model("fig6").model.edges
    (LawEdge(nu=0.600933520587, law='linear_contact', side='lower'),)
    """

    nu: float
    law: str
    side: EdgeSide
    singularity: SingularityKind | None = field(default=None, compare=False)
    #: The edge as an expression in the quantities a parametric model leaves
    #: free (``1/b``, ``nu_star``): its value ``nu`` is at the values the
    #: edges were evaluated at.  ``None`` for a kink (kinks never move).
    expr: sp.Expr | None = field(default=None, compare=False, repr=False)

    def __repr__(self) -> str:  # as before for declared edges and kinks
        extra = "" if self.singularity is None else f", singularity={self.singularity!r}"
        return f"LawEdge(nu={self.nu!r}, law={self.law!r}, side={self.side!r}{extra})"


@dataclass(frozen=True)
class PhysicalRange:
    """The volume fractions where every law is defined: ``(0, 1)`` cut by
    laws that are undefined outside their domain.

    Parameters
    ----------
    lower, upper : float
        The ends, volume fractions.
    lower_open, upper_open : bool
        Whether each end is excluded (a pole there, or 0 and 1).
    lower_expr, upper_expr : sympy expression, optional
        The ends in the free quantities of a parametric model (below).

    Examples
    --------
    >>> import granosc, sympy as sp
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> pole = granosc.LawSpec("pole", "diverges at 0.64", parameters=(granosc.Parameter("A", "Pa", "scale"),),
    ...                        pressure=lambda A: A / (sp.Rational(64, 100) - granosc.symbols.nu))
    >>> r = granosc.Model(pole.make(A=1.0), fig6.layer).physical_range
    >>> r.lower, r.upper, r.upper_open
    (0.0, 0.64, True)
    """

    lower: float
    upper: float
    lower_open: bool
    upper_open: bool
    #: The bounds as expressions in the free quantities of a parametric
    #: model (``1/b`` of an undefined-outside law), or the numbers themselves.
    lower_expr: sp.Expr | None = field(default=None, compare=False)
    upper_expr: sp.Expr | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Term:
    """One law inside a model: its pressure and domain with the layer put in.

    Made by the model (:attr:`granosc.Model.terms`).

    Parameters
    ----------
    law : Law
        The law.
    pressure : sympy expression
        Its pressure in Pa, in ``nu``, with the layer's values put in.
    domain : Domain
        Its domain with the layer put in (or derived, below).
    singular : tuple of (str, Singularity)
        Edges derived from singularities (below).
    lower_open : bool
        Whether a derived lower edge is open (below).

    Examples
    --------
    >>> import granosc
    >>> chains = granosc.scenario_model("fig6").model.terms[1]
    >>> chains.law.label, chains.lower, chains.switching
    ('linear_contact', 0.600933520587000, True)
    """

    law: Law
    pressure: sp.Expr
    domain: Domain
    #: The edges of ``domain`` that granosc derived from singularities of the
    #: pressure (the law declared none), as ``(side, Singularity)`` pairs.
    singular: tuple[tuple[str, Singularity], ...] = ()
    #: Whether a derived lower edge is open (a pole there: ``nu > edge``);
    #: declared lower edges are closed (``nu >= lower``).
    lower_open: bool = False

    def singularity(self, side: str) -> Singularity | None:
        """The singularity the ``side`` edge was derived from, if it was.

        Parameters
        ----------
        side : str
            ``"lower"`` or ``"upper"``.

        Examples
        --------
        >>> import granosc, sympy as sp
        >>> pole = granosc.LawSpec("pole", "diverges at 0.64", parameters=(granosc.Parameter("A", "Pa", "scale"),),
        ...                        pressure=lambda A: A / (sp.Rational(64, 100) - granosc.symbols.nu))
        >>> term = granosc.Model(pole.make(A=1.0), granosc.scenario_model("fig6").model.layer).terms[0]
        >>> term.singularity("upper"), term.singularity("lower"), term.domain.text()
        (Singularity(nu=0.64, kind='pole'), None, 'nu < 0.64 (undefined outside)')
        """
        return next((s for sd, s in self.singular if sd == side), None)

    @property
    def lower(self) -> sp.Expr | None:
        """The lower edge of the domain (a volume fraction), or ``None``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.terms[1].lower
        0.600933520587000
        """
        return self.domain.lower

    @property
    def upper(self) -> sp.Expr | None:
        """The upper edge of the domain (a volume fraction), or ``None``.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.terms[1].upper is None
        True
        """
        return self.domain.upper

    @property
    def outside(self) -> Outside:
        """What the law does outside its domain.

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.terms[1].outside
        'zero'
        """
        return self.domain.outside

    @property
    def switching(self) -> bool:
        """Whether the law switches off outside a finite domain (a kink or jump in ``p1``).

        Examples
        --------
        >>> import granosc
        >>> [t.switching for t in granosc.scenario_model("fig6").model.terms]
        [False, True]
        """
        return self.outside == Outside.ZERO and bool(self.domain.edges)

    def piecewise(self, x: sp.Expr = symbols.nu) -> sp.Expr:
        """The contribution everywhere (zero outside a switching domain), Pa.

        Parameters
        ----------
        x : sympy expression
            Where (default ``nu``).

        Examples
        --------
        >>> import granosc
        >>> granosc.scenario_model("fig6").model.terms[1].piecewise()
        Piecewise((1849141.43590295*sqrt(2)*(nu - 0.600933520587)/pi, nu >= 0.600933520587), (0, True))
        """
        expr = self.pressure.xreplace({symbols.nu: x}) if x is not symbols.nu else self.pressure
        if not self.switching:
            return expr
        return sp.Piecewise((expr, self.domain.condition(x)), (0, True))

    @property
    def kinks(self) -> tuple[float, ...]:
        """Volume fractions where the law's own formula switches: where the
        relations in its ``Piecewise`` conditions (``nu < 0.49``,
        ``nu/nu_f < 1``, ...) change truth.  The model cuts its branches there.

        Raises :class:`AnalysisError` when a threshold cannot be found.

        Examples
        --------
        >>> import granosc, sympy as sp
        >>> nu = granosc.symbols.nu
        >>> kink = granosc.LawSpec("kink", "a kink at 0.62", parameters=(granosc.Parameter("A", "Pa", "scale"),),
        ...                        pressure=lambda A: sp.Piecewise((A * (nu - 0.6), nu < 0.62), (A * 0.02, True)))
        >>> granosc.Model(kink.make(A=100.0), granosc.scenario_model("fig6").model.layer).terms[0].kinks
        (0.62,)
        """
        return formula_kinks(self.pressure, f"law {self.law.label}: ")

    def piece(self, x: float) -> sp.Expr:
        """The pressure with every ``Piecewise`` in ``nu`` replaced by its piece at ``x``.

        Parameters
        ----------
        x : float
            A volume fraction.

        Raises
        ------
        AnalysisError
            No piece holds at ``x``.

        Examples
        --------
        >>> import granosc, sympy as sp
        >>> nu = granosc.symbols.nu
        >>> kink = granosc.LawSpec("kink", "a kink at 0.62", parameters=(granosc.Parameter("A", "Pa", "scale"),),
        ...                        pressure=lambda A: sp.Piecewise((A * (nu - 0.6), nu < 0.62), (A * 0.02, True)))
        >>> term = granosc.Model(kink.make(A=100.0), granosc.scenario_model("fig6").model.layer).terms[0]
        >>> term.piece(0.61), term.piece(0.63)
        (100.0*nu - 60.0, 2.00000000000000)
        """
        return formula_piece(self.pressure, x, f"law {self.law.label}: ")

    def edge_value(self, side: str, at: Mapping[sp.Symbol, sp.Expr] | None = None) -> float | None:
        """The ``side`` edge as a number, with the values ``at`` put in for
        the quantities a parametric model leaves free; ``None`` where there
        is no edge on that side or it stays symbolic.

        Parameters
        ----------
        side : str
            ``"lower"`` or ``"upper"``.
        at : mapping of Symbol to expression, optional
            Values of the free quantities.

        Examples
        --------
        >>> import granosc, sympy as sp
        >>> fig6 = granosc.scenario_model("fig6").model
        >>> chains = granosc.Model(fig6.laws[0] + granosc.law("linear_contact", symbolic=True), fig6.layer).terms[1]
        >>> nu_star = chains.lower
        >>> chains.edge_value("lower"), chains.edge_value("lower", {nu_star: sp.Float(0.61)})
        (None, 0.61)
        """
        e = self.lower if side == "lower" else self.upper
        if e is None:
            return None
        return as_value(sp.sympify(e).xreplace(at) if at else e)

    def active_at(self, x: float, at: Mapping[sp.Symbol, sp.Expr] | None = None) -> bool:
        """Whether the law acts at the volume fraction ``x`` (numeric edges, or
        edges made numbers by the values ``at``).

        Parameters
        ----------
        x : float
            A volume fraction.
        at : mapping of Symbol to expression, optional
            Values of the free quantities.

        Examples
        --------
        >>> import granosc
        >>> chains = granosc.scenario_model("fig6").model.terms[1]
        >>> chains.active_at(0.6), chains.active_at(0.61)
        (False, True)
        """
        lo, hi = self.edge_value("lower", at), self.edge_value("upper", at)
        return (lo is None or x >= lo) and (hi is None or x < hi)


@dataclass(frozen=True)
class Branch:
    """A smooth piece of ``p1``: the interval ``lower <= nu < upper`` and the
    laws active on it.

    Parameters
    ----------
    lower, upper : float
        The ends, volume fractions.
    labels : tuple of str
        The laws active on it.
    p1 : sympy expression
        ``p1`` on it, Pa, in ``nu``.
    lower_open, upper_open : bool
        Whether each end is excluded.
    p1_exact, p1_extended : sympy expression, optional
        ``p1`` from the exact values, and continued past the ends (below).
    lower_expr, upper_expr : sympy expression, optional
        The ends in the free quantities of a parametric model (below).

    Examples
    --------
    >>> import granosc
    >>> above = granosc.scenario_model("fig6").model.branches[1]
    >>> above.lower, above.upper, above.labels
    (0.600933520587, 1.0, ('cubic', 'linear_contact'))
    """

    lower: float
    upper: float
    labels: tuple[str, ...]
    p1: sp.Expr
    lower_open: bool = False  # True where a law diverges at the edge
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
    #: The bounds as expressions in the free quantities of a parametric model
    #: (the branch above ``nu_star`` starts at ``nu_star``), where they move.
    lower_expr: sp.Expr | None = None
    upper_expr: sp.Expr | None = None

    @property
    def name(self) -> str:
        """The labels joined by ``+`` (``"(no law)"`` where none acts).

        Examples
        --------
        >>> import granosc
        >>> [b.name for b in granosc.scenario_model("fig6").model.branches]
        ['cubic', 'cubic+linear_contact']
        """
        return "+".join(self.labels) if self.labels else "(no law)"


def formula_kinks(pressure: sp.Expr, owner: str = "") -> tuple[float, ...]:
    """Where the ``Piecewise`` conditions in ``nu`` of ``pressure`` change truth,
    inside ``0 < nu < 1`` (see :attr:`Term.kinks`); ``owner`` starts error messages."""
    out = set()
    for pw in pressure.atoms(sp.Piecewise):
        for _, cond in pw.args:
            for rel in cond.atoms(sp.core.relational.Relational):
                diff = rel.lhs - rel.rhs
                if not diff.has(symbols.nu):
                    continue
                if diff.free_symbols - {symbols.nu}:
                    raise AnalysisError(
                        f"{owner}its formula switches where {rel} and that depends on symbols; give them numbers"
                    )
                try:
                    roots = sp.solve(sp.Eq(diff, 0), symbols.nu)
                except NotImplementedError:
                    raise AnalysisError(f"{owner}cannot find where {rel} switches") from None
                for r in roots:
                    c = complex(sp.N(r))
                    if abs(c.imag) < 1e-12 and 0.0 < c.real < 1.0:
                        out.add(float(c.real))
    return tuple(sorted(out))


def formula_piece(pressure: sp.Expr, x: float, owner: str = "") -> sp.Expr:
    """``pressure`` with every ``Piecewise`` in ``nu`` replaced by its piece at ``x``."""
    if not pressure.has(sp.Piecewise):
        return pressure

    def choose(pw):
        for expr, cond in pw.args:
            if bool(cond.subs(symbols.nu, x)):
                return expr
        raise AnalysisError(f"{owner}no piece of its formula holds at nu = {x:g}")

    return pressure.replace(lambda e: isinstance(e, sp.Piecewise) and e.has(symbols.nu), choose)


def continued(t: Term, mid: float, at: Mapping[sp.Symbol, sp.Expr] | None = None) -> sp.Expr:
    """The law's pressure on the branch through ``mid``, continued past its
    switching edges (see Branch.p1_extended).  Where an edge moves with the
    free quantities of a parametric model, whether to clamp is decided at the
    values ``at`` and the clamp is to the edge's expression."""
    pressure = t.piece(mid)
    if not t.switching:
        return pressure
    x = symbols.nu
    for side, edge in t.domain.edges:
        e = t.edge_value(side, at)
        if e is None:
            continue
        probe = e - 1e-6 if side == "lower" else e + 1e-6
        value = pressure.xreplace({symbols.nu: sp.Float(probe), **(at or {})}).evalf()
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


def exact_value(v: Value) -> sp.Expr:
    """A float as the exact rational it stores; anything else unchanged."""
    return sp.Rational(v) if isinstance(v, sp.Float) else v


def with_singular_edges(t: Term, nu0: Value) -> Term:
    """``t`` checked for singularities of its pressure inside ``0 < nu < 1``
    (:mod:`granosc.model.singularities`), with the layer and values put in.

    * A law that declares no edge and is singular inside ``(0, 1)`` acts on
      the connected piece of its continuous domain that holds ``nu0``, as if
      it had declared that piece with ``outside = "undefined"``: the physical
      range is cut at the singularity (open at a pole) and no root is sought
      at or past it.  The term comes back with that domain and the
      singularities it came from (:attr:`Term.singular`).
    * A law with numeric declared edges is refused if its pressure is
      singular strictly inside its declared domain; where sympy cannot tell,
      the declared domain is trusted (it is the author's statement, and the
      way out this module's errors point to).

    Raises
    ------
    AnalysisError
        Naming the law and the point, where the singularity lies inside a
        declared domain, ``nu0`` is not in a regular piece, or the piece
        cannot be chosen (``nu0`` symbolic) or sympy cannot find the
        singularities of a law with no declared domain.
    """
    if not t.pressure.has(symbols.nu) or t.pressure.is_polynomial(symbols.nu):
        return t  # regular everywhere: the usual case, decided without sympy's set machinery
    label = t.law.label
    declared = bool(t.domain.edges)
    lo, hi = 0.0, 1.0
    if declared:
        lower = as_value(t.lower) if t.lower is not None else lo
        upper = as_value(t.upper) if t.upper is not None else hi
        if lower is None or upper is None:
            return t  # symbolic edges: nothing to compare with
        lo, hi = max(lo, lower), min(hi, upper)
        if not lo < hi:
            return t
    found = continuous_set_of(t.pressure, lo, hi)
    if isinstance(found, str):
        if declared:
            return t
        symbolic = [k for k, v in t.law.values.items() if as_value(v) is None]
        why = f"with {', '.join(symbolic)} symbolic" if symbolic else f"({found})"
        raise AnalysisError(
            f"law {label}: cannot find where its pressure is singular or not real in 0 < nu < 1 {why}; "
            + (f"give {', '.join(symbolic)} a number, or " if symbolic else "")
            + "declare a domain where it is defined (granosc.Domain)"
        )
    if found.regular:
        return t
    if declared:
        where = (
            f"has {', '.join(s.text() for s in found.singularities)}"
            if found.singularities
            else "is nowhere finite and real"
        )
        raise AnalysisError(
            f"law {label}: its pressure {where}, strictly inside its declared domain {t.domain.text()}; "
            "declare a domain that ends there"
        )
    points = ", ".join(s.text() for s in found.singularities)
    x0 = as_value(nu0)
    piece: RegularPiece | None
    if x0 is None:
        if len(found.pieces) != 1:
            raise AnalysisError(
                f"law {label}: its pressure has {points}, and with nu0 symbolic the side it acts on is not "
                f"known; give nu0 a number, or declare a domain that ends there"
            )
        piece = found.pieces[0]
    else:
        piece = found.piece_at(x0)
        if piece is None and not found.pieces:
            raise AnalysisError(
                f"law {label}: its pressure is nowhere finite and real in 0 < nu < 1; check its formula and parameters"
            )
        if piece is None:
            where = " or ".join(p.text() for p in found.pieces)
            has = f"has {points} and " if points else ""
            raise AnalysisError(
                f"law {label} is not defined at nu0 = {x0:.6g}: its pressure {has}is finite and "
                f"real only for {where}; choose nu0 there, or declare a domain that ends there"
            )
    by_nu = {s.nu: s for s in found.singularities}
    singular = []
    lower = upper = None
    if piece.lower > lo:
        lower = sp.Float(piece.lower)
        singular.append(("lower", by_nu[piece.lower]))
    if piece.upper < hi:
        upper = sp.Float(piece.upper)
        singular.append(("upper", by_nu[piece.upper]))
    return Term(
        law=t.law,
        pressure=t.pressure,
        domain=Domain(lower=lower, upper=upper, outside=Outside.UNDEFINED),
        singular=tuple(singular),
        lower_open=piece.lower_open and lower is not None,
    )


@lru_cache(maxsize=1024)
def continuous_set_of(pressure: sp.Expr, lo: float, hi: float) -> ContinuousSet | str:
    """Where ``pressure`` is regular in ``lo < nu < hi``, or why that cannot be
    decided: once per pressure and interval, thresholds included."""
    try:
        cuts = [lo, *(k for k in formula_kinks(pressure) if lo < k < hi), hi]
        return continuous_set(
            [(a, b, formula_piece(pressure, 0.5 * (a + b))) for a, b in itertools.pairwise(cuts)], lo, hi
        )
    except Undecidable as exc:
        return exc.reason
    except AnalysisError as exc:  # a threshold that cannot be found
        return str(exc)
