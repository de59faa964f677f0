"""Equilibria of a model and their linear stability.

Roots of ``p1`` are sought branch by branch (between the laws' domain edges),
so no root is reported where the law that makes it is inactive:

* polynomial branches with numeric coefficients are solved exactly: the
  floating-point coefficients are made rational (exactly, bit for bit) and
  the real roots isolated with their multiplicities, then evaluated to 30
  digits; a double root is a fold (``degenerate``);
* other branches are sampled and bracketed by the root finder every
  analysis shares (:func:`granosc.numeric.roots.bracket_roots`: sign changes,
  turning points that dip past or touch zero, exact zeros, Brent's method);
* domain edges where ``p1`` vanishes or changes sign are ``boundary``
  equilibria, with the one-sided slopes.

The tolerances (which root is on an edge, which slope is a fold) are the
root finder's, :mod:`granosc.numeric.roots`.

With parameters left as sympy symbols the roots, slopes and eigenvalues come
back as expressions (``symbolic`` mode).
"""

from __future__ import annotations

import math

import sympy as sp

from .. import symbols
from ..errors import AnalysisError
from ..laws import as_value
from ..numeric.compile import compiled, exact_poly
from ..numeric.roots import model_roots
from .results import DomainEdge, Equilibrium, EquilibriumAnalysis

__all__ = ["analyse", "classify"]


def analyse(model, symbolic: bool | None = None) -> EquilibriumAnalysis:
    """All equilibria of ``model`` in its physical range; see :meth:`Model.equilibria`."""
    if symbolic is None:
        symbolic = not model.is_numeric
    if symbolic:
        return _analyse_symbolic(model)
    if not model.is_numeric:
        stray = ", ".join(sorted(str(x) for x in model.p1.free_symbols - {symbols.nu}))
        raise AnalysisError(f"numeric analysis needs numbers for every parameter; symbolic: {stray}")
    return _analyse_numeric(model)


# -- helpers shared by both modes ------------------------------------------------------


def _frequencies(model, omega: float) -> tuple[float, float | None]:
    f = omega / (2 * math.pi)
    d, g = model.number("d"), model.number("g")
    return f, (f * math.sqrt(d / g) if d and g else None)


def classify(model, nu: float, slope: float, branch: str, multiplicity: int = 1,
             fold: bool = False) -> Equilibrium:
    """The equilibrium at ``nu`` with ``dp1/dnu = slope`` (Pa), numerically."""
    inertia = float(model.inertia)
    w2 = slope / inertia
    nu1 = nu - float(model.nu0)
    if fold or multiplicity > 1:
        return Equilibrium(nu=nu, nu1=nu1, kind="degenerate", branch=branch, slope=slope, omega_squared=w2,
                           eigenvalues=(0.0, 0.0), multiplicity=max(multiplicity, 2))
    if w2 > 0:
        omega = math.sqrt(w2)
        f, fr = _frequencies(model, omega)
        return Equilibrium(nu=nu, nu1=nu1, kind="centre", branch=branch, slope=slope, omega_squared=w2,
                           eigenvalues=(complex(0, omega), complex(0, -omega)), omega=omega,
                           frequency_hz=f, frequency_reduced=fr, multiplicity=multiplicity)
    rate = math.sqrt(-w2)
    return Equilibrium(nu=nu, nu1=nu1, kind="saddle", branch=branch, slope=slope, omega_squared=w2,
                       eigenvalues=(rate, -rate), growth_rate=rate, multiplicity=multiplicity)


def _eigs(w2: float) -> list:
    if w2 > 0:
        return [complex(0, math.sqrt(w2)), complex(0, -math.sqrt(w2))]
    return [math.sqrt(-w2), -math.sqrt(-w2)]


# -- numeric mode -------------------------------------------------------------------------


def _analyse_numeric(model) -> EquilibriumAnalysis:
    branches = model.branches
    rng = model.physical_range
    # exact roots where a branch is a polynomial with numeric coefficients
    polynomials = [exact_poly(b.p1_exact if b.p1_exact is not None else b.p1) for b in branches]
    found_roots = model_roots(compiled(model), polynomials=polynomials, physical=(rng.lower, rng.upper))
    found = [classify(model, r.nu, r.slope, branches[r.branch].name, r.multiplicity, r.fold)
             for r in found_roots.roots]

    edges = []
    edge_laws: dict[float, list[tuple[str, str]]] = {}
    for edge in model.edges:
        edge_laws.setdefault(edge.nu, []).append((edge.law, edge.side))
    inertia = float(model.inertia)
    for ev in found_roots.edges:
        e, pb, pa, sb, sa = ev.nu, ev.p1_below, ev.p1_above, ev.slope_below, ev.slope_above
        for label, side in edge_laws.get(e, [("?", "?")]):
            edges.append(DomainEdge(nu=e, law=label, side=side, p1_below=pb, p1_above=pa))
        if ev.is_root:
            names = ", ".join(f"{lab} {sd} edge" for lab, sd in edge_laws.get(e, []))
            found.append(Equilibrium(
                nu=e, nu1=e - float(model.nu0), kind="boundary",
                branch=f"{branches[ev.branch - 1].name} | {branches[ev.branch].name}",
                slope=sa, omega_squared=sa / inertia, eigenvalues=(), edge=names,
                one_sided={
                    "below": {"slope": sb, "p1": pb, "eigenvalues": _eigs(sb / inertia)},
                    "above": {"slope": sa, "p1": pa, "eigenvalues": _eigs(sa / inertia)},
                },
            ))
    found.sort(key=lambda e: e.nu)
    return EquilibriumAnalysis(
        equilibria=tuple(found),
        edges=tuple(edges),
        branches=tuple({"lower": b.lower, "upper": b.upper, "laws": list(b.labels)} for b in branches),
        mode="numeric",
        model=model.describe(),
    )


# -- symbolic mode ----------------------------------------------------------------------------


def _ordering_substitution(model) -> dict[sp.Symbol, sp.Expr]:
    """Write ordered symbolic parameters as the first plus positive gaps, so
    that sympy can decide signs such as ``(nu_a - nu_b)(nu_a - nu_c) > 0``."""
    sub: dict[sp.Symbol, sp.Expr] = {}
    for law in model.laws:
        chain = [law.values[n] for n in law.construction.ordered]
        if len(chain) < 2 or not all(isinstance(v, sp.Symbol) for v in chain):
            continue
        base = chain[0]
        for k, v in enumerate(chain[1:], start=1):
            gap = sp.Symbol(f"_gap_{law.label}_{k}", positive=True)
            base = base + gap
            sub[v] = base
    return sub


def _sign_kind(w2: sp.Expr, ordering: dict[sp.Symbol, sp.Expr] | None = None) -> str:
    if ordering:
        w2 = sp.factor(w2.xreplace(ordering))
    if w2.is_positive:
        return "centre"
    if w2.is_negative:
        return "saddle"
    if w2.is_zero:
        return "degenerate"
    return "undetermined"


def _analyse_symbolic(model) -> EquilibriumAnalysis:
    pieces = [(b.lower, b.upper, b.name, b.p1) for b in model.branches]
    inertia = model.inertia
    d, g = model.constants.get("d"), model.constants.get("g")
    ordering = _ordering_substitution(model)
    found = []
    for lo, hi, name, expr in pieces:
        expr = sp.factor(expr, symbols.nu) if expr.is_polynomial(symbols.nu) else expr
        if expr.is_polynomial(symbols.nu):
            poly = sp.Poly(expr, symbols.nu)
            roots = sp.roots(poly, multiple=False)
            if sum(roots.values()) < poly.degree():
                raise AnalysisError(f"sympy could not find every root of p1 on branch {name} in closed form")
        else:
            sols = sp.solve(expr, symbols.nu, dict=False)
            roots = {r: 1 for r in sols}
        dp = sp.diff(expr, symbols.nu)
        for r, mult in roots.items():
            r = sp.simplify(r)
            value = as_value(r)
            if value is not None:
                if abs(complex(sp.N(r)).imag) > 1e-12:
                    continue
                value = float(sp.re(sp.N(r)))
                if not (lo <= value < hi or (hi == pieces[-1][1] and value <= hi)):
                    continue
                condition = None
            else:
                if r.is_real is False:
                    continue
                condition = f"{lo:g} <= {r} < {hi:g}" if len(pieces) > 1 or (lo, hi) != (0.0, 1.0) else f"0 < {r} < 1"
            slope = sp.factor(sp.simplify(dp.xreplace({symbols.nu: r})))
            w2 = sp.factor(sp.simplify(slope / inertia))
            kind = "degenerate" if mult > 1 else _sign_kind(w2, ordering)
            omega = sp.sqrt(w2) if kind in ("centre", "undetermined") else None
            if kind == "centre":
                eig = (sp.I * omega, -sp.I * omega)
            else:
                eig = (sp.sqrt(-w2), -sp.sqrt(-w2))
            f = omega / (2 * sp.pi) if omega is not None else None
            fr = f * sp.sqrt(d / g) if f is not None and d is not None and g is not None else None
            found.append(Equilibrium(
                nu=r, nu1=sp.simplify(r - model.nu0), kind=kind, branch=name, slope=slope,
                omega_squared=w2, eigenvalues=eig, omega=omega, frequency_hz=f, frequency_reduced=fr,
                growth_rate=sp.sqrt(-w2) if kind == "saddle" else None, multiplicity=mult, condition=condition,
            ))
    return EquilibriumAnalysis(
        equilibria=tuple(found),
        edges=(),
        branches=tuple({"lower": lo, "upper": hi, "laws": name.split("+")} for lo, hi, name, _ in pieces),
        mode="symbolic",
        model=model.describe(),
    )
