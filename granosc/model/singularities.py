"""Where a law's pressure is singular: poles, branch points, where it is not real.

A law written without a domain may still be defined only on part of the
physical range: a van der Waals pressure ``nu/(1 - b nu)`` has a pole at
``1/b``, ``sqrt(nu - c)`` is not real below ``c``, ``log(nu_m - nu)`` not past
``nu_m``.  Root finding and orbits across such a point give nonsense (a
"centre" at the pole with f ~ 1e12 Hz), so the model finds these points
symbolically, with the layer and the parameter values put in, and treats
them as domain edges of the law (:func:`continuous_set`, used by
:mod:`granosc.model.model`).

The tool is sympy's :func:`~sympy.calculus.util.continuous_domain`: the set
where an expression is finite, real and continuous.  Around it:

* a pressure with no ``nu``, or polynomial in ``nu``, is regular everywhere
  (no sympy call: the shipped cubic and contact laws);
* a factor that does not depend on ``nu`` (``rho_s T0``, a stiffness left
  symbolic in a sweep) is set aside, and a sum is taken term by term, so
  only the terms that can be singular must be numeric (``a`` may stay
  symbolic in ``nu/(1 - b nu) - a nu^2``, ``b`` may not);
* a ``Piecewise`` formula is taken piece by piece, each on the interval
  between its thresholds (the kinks of :class:`~granosc.model.terms.Term`),
  because sympy cannot take the domain of a ``Piecewise`` and a piece's
  singularity outside its own interval (Torquato's dilute ``g0`` at
  ``nu = 1``) does not matter.

Where sympy cannot decide (symbols left in the ``nu`` dependence, a function
it has no domain for) :class:`Undecidable` is raised and the model decides
what to do (refuse, or trust a declared domain).  Results are cached per
expression: a model term's singularities are found once, however many
models share that term.  Volume fractions are dimensionless.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.calculus.util import continuous_domain

from .. import symbols
from ..kinds import Kind

__all__ = ["SingularityKind", "Singularity", "RegularPiece", "ContinuousSet", "Undecidable", "continuous_set"]


class SingularityKind(Kind):
    """What happens to a pressure at one of its singular points."""

    #: Regular on both sides of the point, not at it (``nu/(1 - b nu)`` at ``1/b``, ``tan``).
    POLE = "pole"
    #: Not real, or not defined, on one side of the point (``sqrt(nu - c)`` at
    #: ``c``, ``log(nu_m - nu)`` at ``nu_m``, ``(nu - nu_star)**1.5`` at ``nu_star``).
    BRANCH_POINT = "branch point"


@dataclass(frozen=True, order=True)
class Singularity:
    """A point ``nu`` where a pressure stops being finite, real and continuous."""

    nu: float
    kind: SingularityKind

    def text(self) -> str:
        """``a pole at nu = 0.833333``."""
        return f"a {self.kind} at nu = {self.nu:.6g}"


@dataclass(frozen=True)
class RegularPiece:
    """A connected interval on which a pressure is finite, real and continuous."""

    lower: float
    upper: float
    lower_open: bool
    upper_open: bool

    def contains(self, x: float) -> bool:
        above = x > self.lower if self.lower_open else x >= self.lower
        below = x < self.upper if self.upper_open else x <= self.upper
        return above and below

    def text(self) -> str:
        """``0 < nu < 0.833333``."""
        lo = "<" if self.lower_open else "<="
        hi = "<" if self.upper_open else "<="
        return f"{self.lower:.6g} {lo} nu {hi} {self.upper:.6g}"


@dataclass(frozen=True)
class ContinuousSet:
    """Where a pressure is regular inside ``lower < nu < upper``: its connected
    ``pieces`` (increasing), and the ``singularities`` that bound them strictly
    inside the interval."""

    lower: float
    upper: float
    pieces: tuple[RegularPiece, ...]
    singularities: tuple[Singularity, ...]

    @property
    def regular(self) -> bool:
        """Whether the pressure is regular on the whole open interval."""
        return (
            not self.singularities
            and len(self.pieces) == 1
            and (self.pieces[0].lower, self.pieces[0].upper) == (self.lower, self.upper)
        )

    def piece_at(self, x: float) -> RegularPiece | None:
        """The piece holding ``x``, or ``None`` where the pressure is singular or not real."""
        return next((p for p in self.pieces if p.contains(x)), None)


class Undecidable(Exception):
    """sympy cannot tell where the expression is singular; ``reason`` says why."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def continuous_set(pieces: Sequence[tuple[float, float, sp.Expr]], lower: float, upper: float) -> ContinuousSet:
    """Where a pressure is finite, real and continuous in ``lower < nu < upper``.

    Parameters
    ----------
    pieces : sequence of (a, b, expression)
        The smooth formulas of the pressure (Pa) in ``nu``, each on ``a <= nu
        <= b``: one piece ``(lower, upper, p)`` for a formula without
        ``Piecewise``, one per interval between its thresholds otherwise.
        The pieces must cover ``lower`` to ``upper``.
    lower, upper : float
        The open interval looked at (the physical range ``0 < nu < 1``, or a
        declared domain).

    Raises
    ------
    Undecidable
        When sympy cannot decide (symbols other than ``nu`` in the
        ``nu``-dependence, or no domain known for a function).
    """
    return _continuous_set(tuple((float(a), float(b), sp.sympify(e)) for a, b, e in pieces), float(lower), float(upper))


@lru_cache(maxsize=1024)
def _continuous_set(pieces: tuple[tuple[float, float, sp.Expr], ...], lower: float, upper: float) -> ContinuousSet:
    sets = [_regular_set(expr, sp.Interval(sp.Float(a), sp.Float(b), a <= lower, b >= upper)) for a, b, expr in pieces]
    found = sp.Union(*sets).intersect(sp.Interval.open(sp.Float(lower), sp.Float(upper)))
    regular = tuple(_intervals(found))
    # a boundary strictly inside the interval is a singular point: a pole where
    # a piece continues on the other side, a branch point where nothing does
    bounds: dict[float, int] = {}
    for p in regular:
        for x in (p.lower, p.upper):
            if lower < x < upper:
                bounds[x] = bounds.get(x, 0) + 1
    found_points = tuple(
        Singularity(x, SingularityKind.POLE if n == 2 else SingularityKind.BRANCH_POINT)
        for x, n in sorted(bounds.items())
    )
    return ContinuousSet(lower=lower, upper=upper, pieces=regular, singularities=found_points)


def _regular_set(expr: sp.Expr, interval: sp.Interval) -> sp.Set:
    """Where one smooth formula is finite, real and continuous on ``interval``."""
    nu = symbols.nu
    if not expr.has(nu):
        return interval if expr.is_finite is not False else sp.EmptySet
    if expr.is_polynomial(nu):
        return interval
    _, dependent = expr.as_independent(nu, as_Add=False)  # rho_s T0 (...): only the (...) can be singular
    if isinstance(dependent, sp.Add):
        # a sum is regular where each of its terms is (barring an exact
        # cancellation of singularities, which no physical law relies on), so a
        # symbol in a regular term (the vdW attraction -a nu^2) does not hide
        # the others' singularities
        return sp.Intersection(*[_regular_set(term, interval) for term in dependent.args])
    stray = dependent.free_symbols - {nu}
    if stray:
        raise Undecidable(f"its nu-dependence has symbols ({', '.join(sorted(map(str, stray)))})")
    try:
        return continuous_domain(dependent, nu, interval)
    except (NotImplementedError, ValueError, TypeError, AttributeError) as exc:
        raise Undecidable(f"sympy finds no domain for {dependent} ({type(exc).__name__})") from None


def _intervals(found: sp.Set) -> list[RegularPiece]:
    """The connected pieces of a set of the real line, as floats; isolated
    regular points are no use to an analysis and are dropped."""
    parts = found.args if isinstance(found, sp.Union) else (found,)
    out = []
    for part in parts:
        if part is sp.EmptySet or isinstance(part, sp.FiniteSet):
            continue
        if not isinstance(part, sp.Interval):
            raise Undecidable(f"sympy gives its domain as {found}")
        try:
            lo, hi = float(part.start), float(part.end)
        except TypeError:
            raise Undecidable(f"sympy gives its domain as {found}") from None
        if lo < hi:
            out.append(RegularPiece(lo, hi, bool(part.left_open), bool(part.right_open)))
    return sorted(out, key=lambda p: p.lower)
