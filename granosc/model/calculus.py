"""Exact calculus on a model's laws: antiderivatives and the potential.

sympy's integrator can take minutes on a law it cannot integrate; each
antiderivative runs under a time budget (:mod:`granosc.model.budget`,
``symbolic_timeout``), past which the integral is left unevaluated and
integrated numerically, with a :class:`SymbolicTimeoutWarning`.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import sympy as sp

from .. import symbols
from .budget import SYMBOLIC_TIMEOUT, Budget, BudgetExceeded, SymbolicTimeoutWarning

if TYPE_CHECKING:
    from ..laws import Value
    from .terms import Term

__all__ = ["antiderivative", "potential"]


def antiderivative(
    integrand: sp.Expr, u: sp.Symbol, timeout: float | None = SYMBOLIC_TIMEOUT, owner: str = ""
) -> sp.Expr:
    """``int_0^u integrand``, exactly where sympy can.

    Floats are made exact rationals first (sympy's integrator fails on
    rational functions with float coefficients) and the result turned back
    into floats.  Where no closed form is found, or sympy's integrator has
    not found one after ``timeout`` seconds (``None``: no limit; a
    :class:`SymbolicTimeoutWarning` naming ``owner`` then says so), the
    integral is left unevaluated; :mod:`granosc.numeric.compile` then
    integrates it by quadrature.
    """
    if integrand.is_polynomial(u):
        G = sp.integrate(sp.expand(integrand), u)
        return G - G.xreplace({u: 0})
    floats = integrand.atoms(sp.Float)
    exact = integrand.xreplace({f: sp.Rational(f) for f in floats})
    try:
        try:
            with Budget(timeout, progress=False, task="antiderivative").step(f"integrate {owner or integrand}"):
                G = sp.integrate(exact, u)
        except BudgetExceeded as exc:
            warnings.warn(
                SymbolicTimeoutWarning(
                    f"{owner or integrand}: no antiderivative found in time ({exc}); the potential integrates it "
                    "numerically"
                ),
                stacklevel=2,
            )
            return sp.Integral(integrand, (u, 0, u))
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


def potential(terms: Sequence[Term], nu0: Value, steady_pressure: sp.Expr, inertia: sp.Expr) -> sp.Expr:
    """The potential ``U(nu) = (1/inertia) int_{nu0}^{nu} p1 ds`` in 1/s^2 of
    ``terms`` about ``nu0``, with ``steady_pressure`` = ``P(nu0)`` (Pa) and
    ``inertia`` = ``rho_s H0^2`` (kg/m).

    A switching law contributes ``int_{c0}^{clip(nu)} p ds``, with ``clip``
    the clamp to its domain and ``c0 = clip(nu0)``: exact, continuous
    across the edges, and zero at ``nu0``.  Each integral is expanded
    about its lower limit, so that ``U`` near ``nu0`` is not the small
    difference of large antiderivatives.
    """
    n0 = nu0
    u = symbols.s
    total = -steady_pressure * (symbols.nu - n0)
    for t in terms:
        switching = t.switching

        def clip(x, t=t):
            if t.lower is not None:
                x = sp.Max(x, t.lower)
            if t.upper is not None:
                x = sp.Min(x, t.upper)
            return x

        c0 = clip(n0) if switching else n0
        G = antiderivative(t.pressure.xreplace({symbols.nu: c0 + u}), u, owner=f"law {t.law.label}")
        upper = (clip(symbols.nu) if switching else symbols.nu) - c0
        total += G.xreplace({u: upper})
    return total / inertia
