"""The one compile layer: where sympy becomes numpy.

:func:`compile_expression` is the only caller of ``sympy.lambdify`` in
granosc.  :func:`compile_model` turns a model into a :class:`CompiledModel`:
``p1`` and ``dp1/dnu`` per smooth branch, the potential ``U``, ``rho_s H0^2``
and ``nu0``, all as numpy functions of ``(nu, *values)``, where ``values``
are numbers for the quantities the model leaves free as sympy symbols (a
:class:`~granosc.analysis.parametric.ParametricModel`'s).  A model with every
quantity given is the same object with no free values: the scalar path is the
array path with one point.

:func:`compiled` keeps the compiled form of a numeric model as long as the
model lives, so a compiled function can never belong to another model (a
stale cache gives silently wrong numbers).  Solvers receive these callables
and never touch sympy.
"""

from __future__ import annotations

import bisect
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp

from .. import symbols
from ..errors import AnalysisError
from ..laws import as_value

__all__ = [
    "compile_expression",
    "compile_layer",
    "compile_model",
    "compiled",
    "exact_poly",
    "about",
    "BranchIndex",
    "CompiledBranch",
    "CompiledModel",
]

#: ``f(nu, *values)``: a number for a number, an array for an array.
Function = Callable[..., np.ndarray | float]


def with_about(f: Function, at: Callable[..., np.ndarray | float]) -> Function:
    """``f`` with its offset form ``f.about(base, y)`` (``f`` at ``base + y``, the
    offset's digits kept) attached, as :func:`about` reads it."""
    # a plain attribute of the function: the callers keep calling f as they always have
    f.about = at  # type: ignore[attr-defined]  # functions take attributes; typing has no way to say so
    return f


def compile_expression(
    expr: sp.Expr, variable: sp.Symbol | None = symbols.nu, free: Sequence[sp.Symbol] = (), offsets: bool = False
) -> Function:
    """A numpy function of ``(variable, *free)`` for ``expr`` (which may hold nothing else).

    With ``variable=None`` the function takes the free values only.  ``zoo``
    (complex infinity, from a division by zero at a divergence) is replaced by
    ``oo`` first, so the function returns ``inf`` there, not ``nan``.  An
    ``expr`` without ``variable`` still gives an array of the shape of its
    argument.  With ``offsets``, each sum ``a x + b`` in the variable is
    evaluated as ``a (x - r)`` (:func:`_offset_form`): a branch's exact
    formula keeps its digits next to an edge.
    """
    expr = sp.sympify(expr).xreplace({sp.zoo: sp.oo})
    args = ((variable,) if variable is not None else ()) + tuple(free)
    stray = expr.free_symbols - set(args)
    if stray:
        raise AnalysisError(
            "cannot compute numbers: the model still has symbolic parameters "
            + ", ".join(sorted(map(str, stray)))
            + "; give them values"
        )
    if offsets and variable is not None and expr.has(variable):
        expr, found = _offset_form(expr, variable)
        if found:
            return _with_offsets(
                sp.lambdify((variable, *(d for d, _ in found), *free), expr, modules="numpy", cse=True),
                tuple(r for _, r in found),
            )
    f = sp.lambdify(args, expr, modules="numpy", cse=True)
    if variable is None or expr.has(variable):
        return f
    if not free:
        const = float(expr)
        return lambda x: np.full_like(np.asarray(x, dtype=float), const) if np.ndim(x) else const

    def constant_in_nu(x, *values):
        value = f(x, *values)
        return np.full_like(np.asarray(x, dtype=float), value) if np.ndim(x) else value

    return constant_in_nu


def _offset_form(expr: sp.Expr, variable: sp.Symbol) -> tuple[sp.Expr, list[tuple[sp.Dummy, float]]]:
    """``expr`` with each sum ``a x + b`` (``x`` the variable, ``a``, ``b``
    numbers) written ``a D``, ``D = x - r`` an offset the compiled function
    computes first, ``r = -b/a`` exactly, then rounded once.

    sympy distributes a number over a sum: a law's ``(6 (nu - nu*))^(3/2)``
    with ``nu*`` given becomes ``(6 nu - 3.6054)^(3/2)``, whose double
    evaluation loses ``~1e-15 / (nu - nu*)`` of its relative accuracy (fig.
    6's cubic with quartz Hertz chains at ``nu* = 0.6009``: ``p1`` 5.6e-12
    off 1e-5 past ``nu*``, 1.1e-9 off 1e-7 past it; 4e-16 with the offsets).
    ``nu - r`` is exact near ``r`` (Sterbenz), and ``r`` is the
    edge itself where the law wrote one (``6 nu*`` is exact in the law's
    exact form, ``Branch.p1_exact``).  Returns the rewritten expression and
    the offsets ``(D, r)``.
    """
    replacements: dict[sp.Expr, sp.Expr] = {}
    offsets: list[tuple[sp.Dummy, float]] = []
    # in sympy's canonical order, not the set's: the offsets' order (and the Dummies' creation
    # order, by which sympy orders the terms that hold them) decides the compiled code's order of
    # summation, and so its last bits; in set order they changed with PYTHONHASHSEED
    for node in sorted(expr.atoms(sp.Add), key=sp.default_sort_key):
        a = node.diff(variable)
        if not (a.is_Number and a != 0):
            continue
        b = sp.expand(node - a * variable)
        if not (b.is_Number and b != 0):
            continue
        exact_a, exact_b = (sp.Rational(c) if isinstance(c, sp.Float) else c for c in (a, b))
        r = float(-exact_b / exact_a)
        if not np.isfinite(r):
            continue
        dummy = sp.Dummy("offset")
        replacements[node] = a * dummy
        offsets.append((dummy, r))
    return (expr.xreplace(replacements) if replacements else expr), offsets


def _with_offsets(f: Function, at: tuple[float, ...]) -> Function:
    """``f(x, x - r_1, ..., x - r_k, *values)`` as a function of ``(x, *values)`` (see
    :func:`_offset_form`); its ``about(base, y)`` takes ``x = base + y`` with the offsets
    ``(base - r_i) + y``, which keep the digits of a short ``y`` from an edge ``base``."""

    def function(x, *values):
        if np.ndim(x):
            x = np.asarray(x, dtype=float)
        return f(x, *(x - r for r in at), *values)

    def about(base, y):
        y = np.asarray(y, dtype=float)
        return f(base + y, *((base - r) + y for r in at))

    return with_about(function, about)


def about(f: Function, base, y: np.ndarray) -> np.ndarray | float:
    """``f`` at the volume fractions ``base + y`` (``base`` a number or an array like ``y``),
    through ``f.about`` where ``f`` has one: then the digits of a short offset ``y`` from
    a ``base`` on an edge or a turning point are kept, not rounded into ``base + y`` near
    0.6 (1e-16, 1e-9 of a stretch of 1e-7 on which a stiff chain law varies)."""
    y = np.asarray(y, dtype=float)
    at = getattr(f, "about", None)
    return at(base, y) if at is not None else f(base + y)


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

        return with_about(f, lambda base, y: np.polyval(cs, (base - c0) + np.asarray(y, dtype=float)))

    return horner(coeffs), horner(dcoeffs)


@dataclass(frozen=True)
class BranchIndex:
    """Which smooth branch holds a volume fraction: the one branch lookup.

    ``edges`` are the interior edges, increasing.  An edge belongs to the
    branch above it (branches are ``lower <= nu < upper``); volume fractions
    below the first edge go to the first branch and above the last to the
    last, whose extended formulas continue there.
    """

    edges: tuple[float, ...]

    @cached_property
    def _array(self) -> np.ndarray:
        return np.array(self.edges, dtype=float)

    def of(self, nu: float) -> int:
        """Index of the branch holding ``nu`` (a number)."""
        # bisect on a tuple of floats: the integrator's scalar calls, faster than numpy
        return bisect.bisect_right(self.edges, nu)

    def of_array(self, nu: np.ndarray) -> np.ndarray:
        """Indices of the branches holding each of the volume fractions ``nu``."""
        return np.searchsorted(self._array, nu, side="right")

    def evaluate_about(self, functions: Sequence[Function], base, y: np.ndarray) -> np.ndarray:
        """``functions[i]`` at ``base + y`` where branch ``i`` holds it, through :func:`about`."""
        y = np.asarray(y, dtype=float)
        base = np.broadcast_to(np.asarray(base, dtype=float), y.shape)
        return self._by_branch(functions, base + y, lambda f, mask: about(f, base[mask], y[mask]))

    def evaluate(self, functions: Sequence[Function], nu: np.ndarray, values: Sequence[float] = ()) -> np.ndarray:
        """``functions[i](nu, *values)`` at the volume fractions ``nu`` that branch ``i`` holds."""
        nu = np.asarray(nu, dtype=float)
        return self._by_branch(functions, nu, lambda f, mask: f(nu[mask], *values))

    def _by_branch(self, functions: Sequence[Function], nu: np.ndarray, call) -> np.ndarray:
        """``call(functions[i], mask)`` on the volume fractions ``nu`` that branch ``i`` holds (``mask``)."""
        out = np.empty_like(nu)
        index = self.of_array(nu)
        for i, f in enumerate(functions):
            mask = index == i
            if np.any(mask):
                out[mask] = call(f, mask)
        return out


@dataclass(frozen=True)
class CompiledBranch:
    """``p1`` and ``dp1/dnu`` (Pa) of one smooth branch, as numpy functions of ``(nu, *values)``.

    ``expression`` (the branch's ``p1``, sympy) and ``free`` are kept for
    the derivatives a fold needs, compiled on first use by :meth:`derivative`.
    """

    lower: float
    upper: float
    labels: tuple[str, ...]
    p1: Function
    dp1: Function
    expression: sp.Expr | None = field(default=None, repr=False, compare=False)
    free: tuple[sp.Symbol, ...] = ()
    _derived: dict = field(default_factory=dict, repr=False, compare=False)

    def derivative(self, nu_order: int, value_order: int = 0) -> Function:
        """``d^(i+j) p1 / dnu^i dv^j`` (``v`` the first free value) as a function of
        ``(nu, *values)``, in Pa per unit of ``nu^i v^j``; compiled once."""
        key = (nu_order, value_order)
        if key not in self._derived:
            if self.expression is None:
                raise AnalysisError("this branch was compiled without its expression; no derivatives")
            wrt = [symbols.nu] * nu_order
            if value_order:
                wrt += [self.free[0]] * value_order
            expr = sp.diff(self.expression, *wrt) if wrt else self.expression
            self._derived[key] = compile_expression(expr, free=self.free)
        return self._derived[key]


@dataclass(frozen=True)
class CompiledModel:
    """The numeric face of a model: its branches, potential, inertia and steady state.

    Every function takes ``(nu, *values)`` with ``values`` the numbers of the
    ``free`` quantities, none for a numeric model.

    Attributes
    ----------
    branches : tuple of CompiledBranch
        In order of volume fraction.
    potential : callable
        ``U(nu, *values)``, 1/s^2.
    inertia_of, nu0_of : callable
        ``rho_s H0^2`` (kg/m) and the steady state ``nu0`` as functions of ``*values``.
    free : tuple of sympy.Symbol
        The quantities left free, in the order of ``values``.
    """

    branches: tuple[CompiledBranch, ...]
    potential: Function = field(repr=False)
    inertia_of: Callable[..., float] = field(repr=False)
    nu0_of: Callable[..., float] = field(repr=False)
    free: tuple[sp.Symbol, ...] = ()

    @cached_property
    def index(self) -> BranchIndex:
        """The branch lookup (edges belong to the branch above)."""
        return BranchIndex(tuple(b.upper for b in self.branches[:-1]))

    @cached_property
    def inertia(self) -> float:
        """``rho_s H0^2``, kg/m (a model with no free values)."""
        return self.inertia_of()

    @cached_property
    def nu0(self) -> float:
        """Steady-state volume fraction (a model with no free values)."""
        return self.nu0_of()

    def branch_index(self, nu: float) -> int:
        """Index of the branch holding ``nu`` (edges belong to the branch above)."""
        return self.index.of(nu)

    def p1(self, nu: float, *values: float) -> float:
        """Pressure perturbation at ``nu``, Pa."""
        return float(self.branches[self.index.of(nu)].p1(nu, *values))

    def dp1(self, nu: float, *values: float) -> float:
        """``dp1/dnu`` at ``nu`` (from the branch above at an edge), Pa."""
        return float(self.branches[self.index.of(nu)].dp1(nu, *values))

    def p1_array(self, nu: np.ndarray, *values: float) -> np.ndarray:
        """``p1`` at an array of volume fractions, Pa."""
        return self.index.evaluate([b.p1 for b in self.branches], nu, values)

    def dp1_array(self, nu: np.ndarray, *values: float) -> np.ndarray:
        """``dp1/dnu`` at an array of volume fractions, Pa."""
        return self.index.evaluate([b.dp1 for b in self.branches], nu, values)

    @cached_property
    def p1_field(self) -> Function:
        """``p1`` at an array of volume fractions (Pa), as :meth:`p1_array`, with an
        ``about(base, y)`` that takes ``base + y`` keeping the digits of ``y``
        (:func:`about`; a model with no free values)."""
        functions = [b.p1 for b in self.branches]
        index = self.index

        def p1(nu):
            return index.evaluate(functions, nu)

        return with_about(p1, lambda base, y: index.evaluate_about(functions, base, y))

    def rhs(self, t: float, y) -> np.ndarray:
        """``d/dt (nu1, w) = (w, -p1/(rho_s H0^2))`` at the state ``y = (nu1, w)``."""
        nu1, w = y
        return np.array([w, -self.p1(self.nu0 + nu1) / self.inertia])

    def jacobian(self, t: float, y) -> np.ndarray:
        """Jacobian of :meth:`rhs` at ``y`` (from the branch above at an edge)."""
        return np.array([[0.0, 1.0], [-self.dp1(self.nu0 + y[0]) / self.inertia, 0.0]])


class _Deferred:
    """A function compiled on its first call: the potential needs the model's
    exact integral (tens of ms), which a bifurcation diagram never uses."""

    def __init__(self, make: Callable[[], Function]) -> None:
        self._make: Callable[[], Function] | None = make
        self._f: Function | None = None

    def __call__(self, *args):
        if self._f is None:
            self._f, self._make = self._make(), None  # drop the model once compiled
        return self._f(*args)


def _scalar(expr, free: tuple[sp.Symbol, ...], what: str) -> Callable[..., float]:
    if not free:
        try:
            value = float(expr)
        except TypeError:
            raise AnalysisError(f"cannot compute numbers: {what} is symbolic") from None
        return lambda: value
    f = compile_expression(expr, variable=None, free=free)
    return lambda *values: float(f(*values))


def compile_model(model, free: Sequence[sp.Symbol] = (), defer_potential: bool = False) -> CompiledModel:
    """``p1`` and ``dp1/dnu`` per branch, ``U``, ``rho_s H0^2`` and ``nu0`` of
    ``model`` as numpy functions of ``(nu, *free values)``.

    With no ``free`` symbols, polynomial branches are evaluated in Taylor
    form about ``nu0`` clipped into the branch, which keeps the digits a
    monomial cubic loses to cancellation (see :func:`_taylor`); the others
    from their exact form on the branch (with exact offsets from the edges,
    :func:`_offset_form`) and ``p1_extended`` past its ends; every branch
    of a model with free values from ``p1_extended``.  ``defer_potential`` compiles ``U`` on its first call.
    """
    free = tuple(free)
    nu0_value = None if free else as_value(model.nu0)
    branches = []
    for b in model.branches:
        poly = None if free else exact_poly(b.p1_exact)
        if poly is not None:
            # polynomial branches: Taylor form about nu0 clipped into the branch (the array engine's
            # centre): a branch past nu0 is about its edge nearest nu0, where its orbits turn (about
            # the middle of nu* .. 1, fig. 6's chain branch lost 3 of its digits to terms of 3500 Pa
            # at 0.6009, a turning point 1 ulp off)
            center = 0.5 * (b.lower + b.upper) if nu0_value is None else min(max(nu0_value, b.lower), b.upper)
            p, dp = _taylor(poly, center)
        else:
            p = compile_expression(b.p1_extended, free=free)
            dp = compile_expression(sp.diff(b.p1_extended, symbols.nu), free=free)
            if not free and b.p1_exact is not None:
                # on the branch itself, the exact form: its numbers as given, the edges' offsets exact
                p = _on_branch(compile_expression(b.p1_exact, offsets=True), p, b.lower, b.upper)
                dp = _on_branch(compile_expression(sp.diff(b.p1_exact, symbols.nu), offsets=True), dp, b.lower, b.upper)
        branches.append(
            CompiledBranch(
                lower=b.lower, upper=b.upper, labels=b.labels, p1=p, dp1=dp, expression=b.p1_extended, free=free
            )
        )
    potential, inertia, nu0 = compile_layer(model, free, defer_potential)
    return CompiledModel(branches=tuple(branches), potential=potential, inertia_of=inertia, nu0_of=nu0, free=free)


def _on_branch(exact: Function, extended: Function, lower: float, upper: float) -> Function:
    """``exact`` on ``lower <= nu <= upper`` and ``extended`` beyond (a
    numeric branch: the formula from the exact values, and its continuation
    past the ends that an integrator's stages may overshoot to)."""

    def function(x):
        if not np.ndim(x):
            return exact(x) if lower <= x <= upper else extended(x)
        x = np.asarray(x, dtype=float)
        inside = (x >= lower) & (x <= upper)
        if np.all(inside):
            return exact(x)
        out = np.asarray(extended(x), dtype=float).copy()
        if np.any(inside):
            out[inside] = exact(x[inside])
        return out

    def at(base, y):
        y = np.asarray(y, dtype=float)
        base = np.broadcast_to(np.asarray(base, dtype=float), y.shape)
        x = base + y
        inside = (x >= lower) & (x <= upper)
        out = np.asarray(extended(x), dtype=float).copy() if not np.all(inside) else np.empty_like(x)
        if np.any(inside):
            out[inside] = about(exact, base[inside], y[inside])
        return out

    return with_about(function, at)


def compile_layer(
    model, free: Sequence[sp.Symbol] = (), defer_potential: bool = False
) -> tuple[Function, Callable[..., float], Callable[..., float]]:
    """``U(nu, *values)`` (1/s^2), ``rho_s H0^2(*values)`` (kg/m) and
    ``nu0(*values)`` of ``model``: the parts of a :class:`CompiledModel` that
    do not depend on the branch layout (a parametric model whose edges move
    lays out its branches per point and shares these)."""
    free = tuple(free)
    inertia = _scalar(model.inertia, free, "rho_s, H0 or nu0")
    nu0 = _scalar(model.nu0, free, "rho_s, H0 or nu0")
    potential = (
        _Deferred(lambda: compile_expression(model.potential, free=free))
        if defer_potential
        else compile_expression(model.potential, free=free)
    )
    return potential, inertia, nu0


#: Compiled models by the model object they belong to: an entry lives exactly
#: as long as its model (models are immutable), so a compiled function can
#: never outlive or be shared with another model.  Nothing in an entry may
#: refer to its model, or the entry would keep it alive.
_COMPILED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def compiled(model) -> CompiledModel:
    """The compiled model (no free values), built on first use and kept as long as ``model`` lives."""
    cache = _COMPILED.get(model)
    if cache is None:
        cache = compile_model(model)
        _COMPILED[model] = cache
    return cache
