"""Equilibria of a model and their linear stability.

Roots of ``p1`` are sought branch by branch (between the laws' domain edges),
so no root is reported where the law that makes it is inactive:

* polynomial branches with numeric coefficients are solved exactly: the
  floating-point coefficients are made rational (exactly, bit for bit) and
  the real roots isolated with their multiplicities, then evaluated to 30
  digits; a double root is a fold (``degenerate``);
* other branches are scanned for sign changes and near-zero minima of
  ``|p1|``, bracketed with Brent's method and polished by Newton steps;
* domain edges where ``p1`` vanishes or changes sign are ``boundary``
  equilibria, with the one-sided slopes.

With parameters left as sympy symbols the roots, slopes and eigenvalues come
back as expressions (``symbolic`` mode).
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import sympy as sp
from scipy import optimize

from .. import symbols
from ..errors import AnalysisError
from ..laws import as_value
from ..numeric.compile import compiled, exact_poly as _exact_poly
from .results import DomainEdge, Equilibrium, EquilibriumAnalysis

__all__ = ["analyse", "classify"]

#: Roots closer than this (in volume fraction) are one root.
ROOT_TOL = 1e-11
#: A slope below this fraction of the branch's typical slope is a fold.
FOLD_RTOL = 1e-9
_SAMPLES = 4097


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


def _polynomial_roots(expr: sp.Expr, lo: float, hi: float) -> list[tuple[float, int, float]] | None:
    """Exact real roots in ``[lo, hi]`` as ``(nu, multiplicity, slope)``; ``None`` if
    ``expr`` is not a polynomial in ``nu``."""
    poly = _exact_poly(expr)
    if poly is None:
        return None
    if poly.is_zero:
        raise AnalysisError(f"p1 vanishes identically on {lo:g} <= nu < {hi:g}: every state there is an equilibrium")
    if poly.degree() < 1:
        return []
    # the slope at the 30-digit root, in 40-digit arithmetic (sympy's own
    # evaluation at an algebraic root is exact but needlessly slow)
    dcoeffs = [mpmath.mpf(c.p) / c.q for c in poly.diff(symbols.nu).all_coeffs()]
    out = []
    for root, mult in poly.real_roots(multiple=False):
        x = sp.N(root, 30)
        value = float(x)
        if lo - ROOT_TOL <= value <= hi + ROOT_TOL:
            with mpmath.workdps(40):
                slope = float(mpmath.polyval(dcoeffs, mpmath.mpf(str(x)))) if mult == 1 else 0.0
            out.append((value, mult, slope))
    return out


def _scan_roots(f, fp, lo: float, hi: float, lo_open: bool, hi_open: bool) -> list[tuple[float, int, float]]:
    """Roots of a smooth non-polynomial branch by bracketing and polishing."""
    width = hi - lo
    a = lo + (1e-12 * width if lo_open else 0.0)
    b = hi - (1e-12 * width if hi_open else 0.0)
    x = np.linspace(a, b, _SAMPLES)
    with np.errstate(all="ignore"):
        y = np.asarray(f(x), dtype=float) * np.ones_like(x)
    good = np.isfinite(y)
    roots: list[float] = []
    for i in range(len(x) - 1):
        if not (good[i] and good[i + 1]):
            continue
        if y[i] == 0.0:
            roots.append(float(x[i]))
        elif y[i] * y[i + 1] < 0:
            roots.append(optimize.brentq(f, x[i], x[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps))
    if good[-1] and y[-1] == 0.0:
        roots.append(float(x[-1]))
    # touching roots (folds): local minima of |p1| without a sign change
    absy = np.where(good, np.abs(y), np.inf)
    scale = np.max(absy[np.isfinite(absy)]) if np.any(np.isfinite(absy)) else 1.0
    for i in range(1, len(x) - 1):
        if absy[i] <= absy[i - 1] and absy[i] <= absy[i + 1] and y[i - 1] * y[i + 1] > 0:
            res = optimize.minimize_scalar(lambda z: abs(float(f(z))), bounds=(x[i - 1], x[i + 1]),
                                           method="bounded", options={"xatol": 1e-14})
            if abs(float(f(res.x))) <= 1e-10 * scale:
                roots.append(float(res.x))
    out = []
    for r in sorted(roots):
        r = _newton_polish(f, fp, r, lo, hi)
        if out and abs(r - out[-1][0]) < 1e-9:
            continue
        out.append((r, 1, float(fp(r))))
    return out


def _newton_polish(f, fp, r: float, lo: float, hi: float) -> float:
    for _ in range(4):
        d = float(fp(r))
        if d == 0 or not math.isfinite(d):
            break
        step = float(f(r)) / d
        if not math.isfinite(step) or not lo <= r - step <= hi:
            break
        r -= step
        if abs(step) < 1e-16:
            break
    return r


def _analyse_numeric(model) -> EquilibriumAnalysis:
    branches = model.branches
    lo_phys, hi_phys = model.physical_range.lower, model.physical_range.upper
    funcs = []
    slope_scale = []
    p_scale = 0.0
    for b, cb in zip(branches, compiled(model).branches):
        f, fp = cb.p1, cb.dp1
        funcs.append((f, fp))
        xs = np.linspace(b.lower, b.upper, 257)[1:-1]
        with np.errstate(all="ignore"):
            ys = np.abs(np.asarray(fp(xs), dtype=float) * np.ones_like(xs))
            ps = np.abs(np.asarray(f(xs), dtype=float) * np.ones_like(xs))
        slope_scale.append(float(np.max(ys[np.isfinite(ys)])) if np.any(np.isfinite(ys)) else 1.0)
        if np.any(np.isfinite(ps)):
            p_scale = max(p_scale, float(np.max(ps[np.isfinite(ps)])))
    p_scale = p_scale or 1.0

    found: list[Equilibrium] = []
    interior_edges = [b.lower for b in branches[1:]]

    for i, b in enumerate(branches):
        f, fp = funcs[i]
        roots = _polynomial_roots(b.p1_exact if b.p1_exact is not None else b.p1, b.lower, b.upper)
        if roots is None:
            roots = _scan_roots(f, fp, b.lower, b.upper, b.lower_open, b.upper_open)
        for nu, mult, slope in roots:
            if not b.lower - ROOT_TOL <= nu < b.upper - ROOT_TOL and not (i == len(branches) - 1 and nu <= b.upper):
                continue
            if any(abs(nu - e) <= 1e-9 for e in interior_edges):
                continue  # reported as a boundary equilibrium below
            if nu <= lo_phys or nu >= hi_phys:
                continue  # outside the physical range (0 < nu < 1, or a divergence)
            fold = mult > 1 or abs(slope) <= FOLD_RTOL * slope_scale[i]
            found.append(classify(model, nu, slope, b.name, mult, fold))

    edges = []
    edge_laws: dict[float, list[tuple[str, str]]] = {}
    for edge in model.edges:
        edge_laws.setdefault(edge.nu, []).append((edge.law, edge.side))
    for i in range(1, len(branches)):
        e = branches[i].lower
        below, above = funcs[i - 1], funcs[i]
        pb, pa = float(below[0](e)), float(above[0](e))
        sb, sa = float(below[1](e)), float(above[1](e))
        for label, side in edge_laws.get(e, [("?", "?")]):
            edges.append(DomainEdge(nu=e, law=label, side=side, p1_below=pb, p1_above=pa))
        tol = 1e-12 * p_scale
        if abs(pb) <= tol or abs(pa) <= tol or pb * pa < 0:
            inertia = float(model.inertia)
            names = ", ".join(f"{lab} {sd} edge" for lab, sd in edge_laws.get(e, []))
            found.append(Equilibrium(
                nu=e, nu1=e - float(model.nu0), kind="boundary",
                branch=f"{branches[i - 1].name} | {branches[i].name}",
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
    try:
        pieces = [(b.lower, b.upper, b.name, b.p1) for b in model.branches]
    except AnalysisError:
        raise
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
