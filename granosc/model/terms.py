"""The pieces of a model: laws with the layer put in, their edges, and the smooth branches between them."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..kinds import Kind
from .. import symbols
from ..errors import AnalysisError
from ..laws import Domain, Law, Outside, Value, as_value

__all__ = ["Branch", "EdgeSide", "LawEdge", "PhysicalRange", "Term"]


class EdgeSide(Kind):
    """Which end of a law's domain an edge is, or a kink of its own formula."""

    LOWER = "lower"
    UPPER = "upper"
    KINK = "kink"


@dataclass(frozen=True, order=True)
class LawEdge:
    """Where a law's domain ends, or its formula switches: ``nu``, the law's label, the side."""

    nu: float
    law: str
    side: EdgeSide


@dataclass(frozen=True)
class PhysicalRange:
    """The volume fractions where every law is defined: ``(0, 1)`` cut by
    laws that are undefined outside their domain."""

    lower: float
    upper: float
    lower_open: bool
    upper_open: bool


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
    def outside(self) -> Outside:
        return self.domain.outside

    @property
    def switching(self) -> bool:
        """Whether the law switches off outside a finite domain (a kink or jump in ``p1``)."""
        return self.outside == Outside.ZERO and bool(self.domain.edges)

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


def continued(t: Term, mid: float) -> sp.Expr:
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


def exact_value(v: Value) -> sp.Expr:
    """A float as the exact rational it stores; anything else unchanged."""
    return sp.Rational(v) if isinstance(v, sp.Float) else v
