"""Exact calculus on a model's laws: antiderivatives for the potential."""

from __future__ import annotations

import sympy as sp

__all__ = ["antiderivative"]


def antiderivative(integrand: sp.Expr, u: sp.Symbol) -> sp.Expr:
    """``int_0^u integrand``, exactly where sympy can.

    Floats are made exact rationals first (sympy's integrator fails on
    rational functions with float coefficients) and the result turned back
    into floats.  Where no closed form is found the integral is left
    unevaluated; :mod:`granosc.numeric.compile` then integrates it by quadrature.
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
