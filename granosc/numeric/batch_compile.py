"""A model compiled for the array engine (:mod:`granosc.numeric.batch`): each
polynomial branch's Taylor coefficients of ``p1`` about a fixed centre, as
numpy functions of the swept values, derived once with sympy.

:func:`compile_batch` builds the :class:`~granosc.numeric.batch.BatchModel` of
a model with some of its symbols free; :func:`batch_model` keeps the one of a
numeric model (no free values) for as long as the model lives.
"""

from __future__ import annotations

import contextlib
import math
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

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

    The compiled form is kept in the on-disk cache (:mod:`granosc.cache`,
    namespace :data:`CACHE_NAMESPACE`), keyed by the exact trees of every
    branch's formula, of ``rho_s H0^2`` and of ``nu0``, the edges, the free
    symbols, ``centre``, ``around``, granosc's and sympy's versions and the
    content of this module and of :mod:`granosc.numeric.batch`: a law whose
    formula changed (under the same name) is a miss, never a stale entry.  A
    second process compiling the same model takes no derivative.
    """
    import sympy as sp

    from .. import cache, symbols
    from ..plugin.registry import granosc_version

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
    formulas = []
    for b in branches:
        # the exact form where the model has one (its steady pressure exact, not a 15-digit float:
        # fig. 4's cubic at nu0 = 0.58 was 4e-11 Pa off zero at nu0), else the formula continued
        expr = b.p1_exact if b.p1_exact is not None else b.p1_extended
        if expr is None or not sp.sympify(expr).is_polynomial(symbols.nu):
            return None
        formulas.append((sp.sympify(expr), float(b.lower), float(b.upper)))
    inertia, nu0 = sp.sympify(model.inertia), sp.sympify(model.nu0)
    allowed = {symbols.nu, *free}
    if any(e.free_symbols - allowed for e, _, _ in formulas) or (inertia.free_symbols | nu0.free_symbols) - allowed:
        return None  # a quantity left symbolic: no numbers (the scalar path says which)
    material = {
        "granosc": granosc_version(),
        "sympy": sp.__version__,
        "range": [lower, upper],
        "centre": float(centre),
        "around": None if around is None else [float(v) for v in around],
        "free": [cache.expression_key(f) for f in free],
        "branches": [[cache.expression_key(e), lo, hi] for e, lo, hi in formulas],
        "inertia": cache.expression_key(inertia),
        "nu0": cache.expression_key(nu0),
    }
    found = cache.read(CACHE_NAMESPACE, material)
    if found is not None:
        with contextlib.suppress(ValueError, TypeError, KeyError, IndexError, AttributeError):
            return _from_data(found, free)  # an entry of another shape is a miss
    bm = _compile(formulas, lower, upper, centre, inertia, nu0, free, around)
    data = _to_data(bm)
    if data is not None:
        cache.write(CACHE_NAMESPACE, material, data, files=[(__file__, True), (_batch_source(), True)])
    return bm


#: The on-disk cache's namespace for compiled batch models (:func:`compile_batch`).
CACHE_NAMESPACE = "batch_model"


def _compile(
    formulas, lower: float, upper: float, centre: float, inertia, nu0, free: tuple, around: Sequence[float] | None
) -> BatchModel:
    """The compilation itself (see :func:`compile_batch`): each branch's Taylor
    coefficients as functions of the values, ``rho_s H0^2`` and ``nu0``."""
    import sympy as sp

    from .. import symbols

    out = []
    for expr, lo, hi in formulas:
        expr = expr.xreplace({f: sp.Rational(f) for f in expr.atoms(sp.Float)})
        c = min(max(centre, lo), hi if math.isfinite(hi) else lo)
        coeffs = [_coefficient(expr, k, sp.Rational(c), free, around) for k in range(sp.degree(expr, symbols.nu) + 1)]
        out.append(
            PolynomialBranch(
                lower=lo,
                upper=hi,
                centre=c,
                coefficients=tuple(coeffs),
                constant=all(isinstance(f, _Constant) for f in coeffs),
            )
        )
    return BatchModel(
        branches=tuple(out),
        lower=lower,
        upper=upper,
        inertia_of=_Formula.of(inertia, free) if inertia.free_symbols else _constant(float(inertia)),
        nu0_of=_Formula.of(nu0, free) if nu0.free_symbols else _constant(float(nu0)),
    )


def _plain(coefficient: Any) -> dict:
    """A coefficient's plain form: its ``to_data()`` (:class:`_Constant`,
    :class:`ShiftedPolynomial`, :class:`_Formula`); AttributeError for a callable without one."""
    return coefficient.to_data()


def _to_data(bm: BatchModel) -> dict | None:
    """``bm`` as plain data for the cache (None where a part has no plain form)."""
    try:
        return {
            "lower": bm.lower,
            "upper": bm.upper,
            "inertia": _plain(bm.inertia_of),
            "nu0": _plain(bm.nu0_of),
            "branches": [
                {
                    "lower": b.lower,
                    "upper": b.upper,
                    "centre": b.centre,
                    "constant": b.constant,
                    "coefficients": [_plain(c) for c in b.coefficients],
                }
                for b in bm.branches
            ],
        }
    except (AttributeError, TypeError):
        return None


def _from_data(data: dict, free: tuple) -> BatchModel:
    """The :class:`BatchModel` of :func:`_to_data`'s ``data``."""
    branches = tuple(
        PolynomialBranch(
            lower=float(b["lower"]),
            upper=float(b["upper"]),
            centre=float(b["centre"]),
            constant=bool(b["constant"]),
            coefficients=tuple(_coefficient_of(c, free) for c in b["coefficients"]),
        )
        for b in data["branches"]
    )
    return BatchModel(
        branches=branches,
        lower=float(data["lower"]),
        upper=float(data["upper"]),
        inertia_of=_coefficient_of(data["inertia"], free),
        nu0_of=_coefficient_of(data["nu0"], free),
    )


def _coefficient_of(data: dict, free: tuple):
    """A coefficient from its plain form (``to_data`` of :class:`_Constant`,
    :class:`ShiftedPolynomial` or :class:`_Formula`)."""
    if "constant" in data:
        return _constant(float(data["constant"]))
    if "terms" in data:
        return ShiftedPolynomial(
            terms=tuple((float(c), tuple(int(e) for e in exps)) for c, exps in data["terms"]),
            centre=tuple(float(v) for v in data["centre"]),
        )
    from .. import cache

    return _Formula.of(cache.expression_from_text(data["formula"]), free)


def _batch_source() -> str:
    from . import batch

    return batch.__file__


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

    coeff = sp.diff(expr, symbols.nu, k).xreplace({symbols.nu: centre}) / sp.factorial(k)
    if not coeff.free_symbols:
        return _constant(float(sp.N(coeff, 40)))
    if around is not None and coeff.is_polynomial(*free):
        # a polynomial in the values: exactly, about their typical values (a law
        # written in monomials, C1 (nu^3 - 1.857 nu^2 + ...), at a free nu0)
        shifts = [sp.Dummy() for _ in free]
        about = {f: d + sp.Rational(float(v)) for f, d, v in zip(free, shifts, around, strict=True)}
        moved = sp.Poly(sp.expand(coeff.xreplace(about)), *shifts)
        terms = tuple((float(sp.N(c, 40)), tuple(int(e) for e in monom)) for monom, c in moved.terms())
        return ShiftedPolynomial(terms=terms, centre=tuple(float(v) for v in around))
    return _Formula.of(coeff, free)


@dataclass(frozen=True)
class ShiftedPolynomial:
    """``sum_t c_t prod_i (v_i - centre_i)^(e_ti)``: a coefficient polynomial in the
    values, about typical values, so that it keeps its digits near them."""

    terms: tuple[tuple[float, tuple[int, ...]], ...]
    centre: tuple[float, ...]

    def to_data(self) -> dict:
        return {"terms": [[c, list(e)] for c, e in self.terms], "centre": list(self.centre)}

    def magnitude(self, *values):
        """The sum of the terms' absolute values (the scale of its rounding), Pa."""
        return self._sum(values, absolute=True)

    def __call__(self, *values):
        return self._sum(values, absolute=False)

    def _sum(self, values, absolute: bool):
        offsets = [np.asarray(v, dtype=float) - c for v, c in zip(values, self.centre, strict=False)]
        if absolute:
            offsets = [np.abs(d) for d in offsets]
        total: np.ndarray | float = 0.0
        for c, exponents in self.terms:
            term: np.ndarray | float = abs(c) if absolute else c
            for d, e in zip(offsets, exponents, strict=False):
                if e:
                    term = term * d**e
            total = total + term
        return total


@dataclass(frozen=True)
class _Constant:
    """A coefficient that does not depend on the values."""

    value: float

    def to_data(self) -> dict:
        return {"constant": self.value}

    def magnitude(self, *values) -> float:
        return abs(self.value)

    def __call__(self, *values) -> float:
        return self.value


@dataclass(frozen=True)
class _Formula:
    """A coefficient given by a formula of the values, compiled (and kept as
    its exact tree, for the cache)."""

    expr: object
    function: Callable[..., np.ndarray | float]

    @classmethod
    def of(cls, expr, free: tuple) -> _Formula:
        from .compile import compile_expression

        return cls(expr=expr, function=compile_expression(expr, variable=None, free=free))

    def to_data(self) -> dict:
        from .. import cache

        return {"formula": cache.expression_text(self.expr)}

    def magnitude(self, *values):
        return np.abs(self.function(*values))

    def __call__(self, *values):
        return self.function(*values)


def _constant(value: float) -> _Constant:
    return _Constant(value)
