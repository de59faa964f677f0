"""A model compiled for the array engine (:mod:`granosc.numeric.batch`): each
polynomial branch's Taylor coefficients of ``p1`` about a fixed centre, as
numpy functions of the swept values, derived once with sympy.

:func:`compile_batch` builds the :class:`~granosc.numeric.batch.BatchModel` of
a model with some of its symbols free; :func:`batch_model` keeps the one of a
numeric model (no free values) for as long as the model lives.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import AnalysisError
from .batch import BatchModel, PolynomialBranch

__all__ = ["compile_batch", "batch_model", "ShiftedPolynomial"]


def compile_batch(model, free, centre: float | None = None, around: Sequence[float] | None = None) -> BatchModel | None:
    """The :class:`BatchModel` of ``model`` with the sympy symbols ``free`` as its
    values, or ``None`` where a branch is not a polynomial in ``nu`` or an edge
    or the physical range moves with the values (the scalar path's work).

    ``centre`` is where each branch's Taylor coefficients are taken (clipped
    into the branch); by default the model's steady state where numeric.
    ``around`` are typical values of ``free`` (the model's own): a coefficient
    that is a polynomial in the values is expanded about them.
    """
    import sympy as sp

    from .. import symbols
    from .compile import compile_expression

    free = tuple(free)
    try:
        rng = model.physical_range
        branches = model.branches
    except AnalysisError:
        return None
    lower, upper = float(rng.lower), float(rng.upper)
    if centre is None:
        try:
            centre = float(model.nu0)
        except TypeError:
            centre = 0.5 * (lower + upper)
    out = []
    for b in branches:
        # the exact form where the model has one (its steady pressure exact, not a 15-digit float:
        # fig. 4's cubic at nu0 = 0.58 was 4e-11 Pa off zero at nu0), else the formula continued
        expr = b.p1_exact if b.p1_exact is not None else b.p1_extended
        if expr is None or not sp.sympify(expr).is_polynomial(symbols.nu):
            return None
        expr = sp.sympify(expr)
        expr = expr.xreplace({f: sp.Rational(f) for f in expr.atoms(sp.Float)})
        lo, hi = float(b.lower), float(b.upper)
        c = min(max(centre, lo), hi if math.isfinite(hi) else lo)
        coeffs = [_coefficient(expr, k, sp.Rational(c), free, around)
                  for k in range(sp.degree(expr, symbols.nu) + 1)]
        out.append(PolynomialBranch(lower=lo, upper=hi, centre=c, coefficients=tuple(coeffs),
                                    constant=all(isinstance(f, _Constant) for f in coeffs)))
    inertia = compile_expression(sp.sympify(model.inertia), variable=None, free=free) \
        if sp.sympify(model.inertia).free_symbols else _constant(float(model.inertia))
    nu0 = compile_expression(sp.sympify(model.nu0), variable=None, free=free) \
        if sp.sympify(model.nu0).free_symbols else _constant(float(model.nu0))
    return BatchModel(branches=tuple(out), lower=lower, upper=upper, inertia_of=inertia, nu0_of=nu0)


#: Batch models by the numeric model they belong to, as long as it lives (see
#: :func:`granosc.numeric.compile.compiled`); ``None`` where it has none.
_BATCH: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def batch_model(model) -> BatchModel | None:
    """The :class:`BatchModel` of a numeric model (no free values), built on first
    use and kept as long as ``model`` lives; ``None`` where the engine cannot take it."""
    if model not in _BATCH:
        _BATCH[model] = compile_batch(model, ())
    return _BATCH[model]


def _coefficient(expr, k: int, centre, free: tuple, around: Sequence[float] | None = None):
    """The Taylor coefficient ``(1/k!) d^k p1/dnu^k`` at ``centre`` of the branch
    formula ``expr`` (numbers exact), as a function of the values.

    The derivative is taken of the formula as the laws wrote it, never of its
    expansion in monomials: a cubic ``C1 (nu - a)(nu - b)(nu - c)`` minus its
    value at a free ``nu0`` keeps its factors, where in monomials of ``nu`` and
    ``nu0`` (terms of ~2e6 Pa for values of ~1e1 Pa) it would lose five digits.
    """
    import sympy as sp

    from .. import symbols
    from .compile import compile_expression

    coeff = sp.diff(expr, symbols.nu, k).xreplace({symbols.nu: centre}) / sp.factorial(k)
    if not coeff.free_symbols:
        return _constant(float(sp.N(coeff, 40)))
    if around is not None and coeff.is_polynomial(*free):
        # a polynomial in the values: exactly, about their typical values (a law
        # written in monomials, C1 (nu^3 - 1.857 nu^2 + ...), at a free nu0)
        shifts = [sp.Dummy() for _ in free]
        moved = sp.Poly(sp.expand(coeff.xreplace({f: d + sp.Rational(float(v))
                                                   for f, d, v in zip(free, shifts, around)})), *shifts)
        terms = tuple((float(sp.N(c, 40)), tuple(int(e) for e in monom)) for monom, c in moved.terms())
        return ShiftedPolynomial(terms=terms, centre=tuple(float(v) for v in around))
    return compile_expression(coeff, variable=None, free=free)


@dataclass(frozen=True)
class ShiftedPolynomial:
    """``sum_t c_t prod_i (v_i - centre_i)^(e_ti)``: a coefficient polynomial in the
    values, about typical values, so that it keeps its digits near them."""

    terms: tuple[tuple[float, tuple[int, ...]], ...]
    centre: tuple[float, ...]

    def __call__(self, *values):
        offsets = [np.asarray(v, dtype=float) - c for v, c in zip(values, self.centre)]
        total = 0.0
        for c, exponents in self.terms:
            term = c
            for d, e in zip(offsets, exponents):
                if e:
                    term = term * d**e
            total = total + term
        return total


@dataclass(frozen=True)
class _Constant:
    """A coefficient that does not depend on the values."""

    value: float

    def __call__(self, *values) -> float:
        return self.value


def _constant(value: float) -> _Constant:
    return _Constant(value)
