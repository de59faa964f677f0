"""Compilation of a model's symbolic pieces to numpy callables.

Compilation (``sympy.lambdify`` with common-subexpression elimination) is done
once per model and kept on the model object itself, so a compiled function
can never belong to another model (a stale cache gives silently wrong numbers).
Solvers receive these callables and never touch sympy.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .. import symbols
from ..errors import AnalysisError
from ..laws import as_value

__all__ = ["compile_expression", "CompiledBranch", "CompiledModel", "compiled", "exact_poly"]

Function = Callable[[np.ndarray | float], np.ndarray | float]


def compile_expression(expr: sp.Expr, variable: sp.Symbol = symbols.nu) -> Function:
    """A numpy function of ``variable`` for ``expr`` (which may hold nothing else).

    ``zoo`` (complex infinity, from a division by zero at a divergence) is
    replaced by ``oo`` first, so the function returns ``inf`` there, not ``nan``.
    """
    expr = sp.sympify(expr).xreplace({sp.zoo: sp.oo})
    stray = expr.free_symbols - {variable}
    if stray:
        raise AnalysisError(
            "cannot compute numbers: the model still has symbolic parameters "
            + ", ".join(sorted(map(str, stray))) + "; give them values"
        )
    f = sp.lambdify(variable, expr, modules="numpy", cse=True)
    if not expr.has(variable):
        const = float(expr)
        return lambda x: np.full_like(np.asarray(x, dtype=float), const) if np.ndim(x) else const
    return f


def exact_poly(expr: sp.Expr) -> sp.Poly | None:
    """``expr`` as a polynomial in ``nu`` over the rationals, or ``None``.

    Rational coefficients stay exact; irrational ones (``sqrt(2)/pi`` of the
    chain laws) are rounded to 40 digits, far below float resolution.
    """
    if expr is None or not expr.is_polynomial(symbols.nu) or expr.free_symbols - {symbols.nu}:
        return None
    poly = sp.Poly(sp.expand(expr), symbols.nu)
    coeffs = []
    for c in poly.all_coeffs():
        if not c.is_Rational:
            c = sp.Rational(c) if isinstance(c, sp.Float) else sp.Rational(sp.Float(c.evalf(40), 40))
        coeffs.append(c)
    return sp.Poly(coeffs, symbols.nu, domain="QQ")


def _taylor(poly: sp.Poly, center: float) -> tuple[Function, Function]:
    """``p`` and ``p'`` as Horner polynomials in ``nu - center``.

    A cubic in monomials, ``C1 (nu^3 - ...)`` with ``C1 ~ 1e7``, loses five
    digits to cancellation near ``nu ~ 0.6``; its Taylor coefficients at a
    point of the branch, computed exactly, are of the size of the result.
    """
    shifted = poly.shift(sp.Rational(center))
    coeffs = np.array([float(c) for c in shifted.all_coeffs()])
    dcoeffs = np.polyder(coeffs) if len(coeffs) > 1 else np.zeros(1)
    c0 = float(center)

    def horner(cs):
        as_list = [float(c) for c in cs]

        def f(x):
            if np.ndim(x):
                return np.polyval(cs, np.asarray(x, dtype=float) - c0)
            u, acc = float(x) - c0, 0.0
            for c in as_list:  # scalar calls (the integrator's): plain floats are fastest
                acc = acc * u + c
            return acc

        return f

    return horner(coeffs), horner(dcoeffs)


@dataclass(frozen=True)
class CompiledBranch:
    """``p1`` and ``dp1/dnu`` (Pa) of one smooth branch, as numpy functions."""

    lower: float
    upper: float
    labels: tuple[str, ...]
    p1: Function
    dp1: Function


@dataclass(frozen=True)
class CompiledModel:
    """The numeric face of a model.

    Attributes
    ----------
    branches : tuple of CompiledBranch
        In order of volume fraction.
    inertia : float
        ``rho_s H0^2``, kg/m.
    potential : callable
        ``U(nu)``, 1/s^2.
    """

    branches: tuple[CompiledBranch, ...]
    inertia: float
    potential: Function
    nu0: float

    def branch_index(self, nu: float) -> int:
        """Index of the branch holding ``nu`` (edges belong to the branch above)."""
        for i, b in enumerate(self.branches):
            if nu < b.upper:
                return i
        return len(self.branches) - 1

    def p1(self, nu: float) -> float:
        """Pressure perturbation at ``nu``, Pa."""
        return float(self.branches[self.branch_index(nu)].p1(nu))

    def dp1(self, nu: float) -> float:
        """``dp1/dnu`` at ``nu`` (from the branch above at an edge), Pa."""
        return float(self.branches[self.branch_index(nu)].dp1(nu))

    def p1_array(self, nu: np.ndarray) -> np.ndarray:
        """``p1`` at an array of volume fractions, Pa."""
        nu = np.asarray(nu, dtype=float)
        out = np.empty_like(nu)
        uppers = np.array([b.upper for b in self.branches[:-1]])
        index = np.searchsorted(uppers, nu, side="right")
        for i, b in enumerate(self.branches):
            mask = index == i
            if np.any(mask):
                out[mask] = b.p1(nu[mask])
        return out

    def rhs(self, t: float, y) -> np.ndarray:
        """``d/dt (nu1, w) = (w, -p1/(rho_s H0^2))`` at the state ``y = (nu1, w)``."""
        nu1, w = y
        return np.array([w, -self.p1(self.nu0 + nu1) / self.inertia])

    def jacobian(self, t: float, y) -> np.ndarray:
        """Jacobian of :meth:`rhs` at ``y`` (from the branch above at an edge)."""
        return np.array([[0.0, 1.0], [-self.dp1(self.nu0 + y[0]) / self.inertia, 0.0]])


#: Compiled models by the model object they belong to: an entry lives exactly
#: as long as its model (models are immutable), so a compiled function can
#: never outlive or be shared with another model.
_COMPILED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def compiled(model) -> CompiledModel:
    """The compiled model, built on first use and kept as long as ``model`` lives."""
    cache = _COMPILED.get(model)
    if cache is None:
        nu0_value = as_value(model.nu0)
        branches = []
        for b in model.branches:
            poly = exact_poly(b.p1_exact)
            if poly is not None:
                # polynomial branches: Taylor form about nu0 (or the branch middle)
                center = nu0_value if nu0_value is not None and b.lower <= nu0_value <= b.upper \
                    else 0.5 * (b.lower + b.upper)
                p, dp = _taylor(poly, center)
            else:
                p, dp = compile_expression(b.p1_extended), compile_expression(sp.diff(b.p1_extended, symbols.nu))
            branches.append(CompiledBranch(lower=b.lower, upper=b.upper, labels=b.labels, p1=p, dp1=dp))
        branches = tuple(branches)
        try:
            inertia, nu0 = float(model.inertia), float(model.nu0)
        except TypeError:
            raise AnalysisError("cannot compute numbers: rho_s, H0 or nu0 is symbolic") from None
        cache = CompiledModel(branches=branches, inertia=inertia,
                              potential=compile_expression(model.potential), nu0=nu0)
        _COMPILED[model] = cache
    return cache
