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
back as expressions (``symbolic`` mode), branch by branch: polynomial and
rational branches are solved as polynomials (the numerator of the branch in
lowest terms, factored, each factor by :func:`sympy.roots`), a steady
pressure that depends on where a symbolic ``nu0`` lies is taken case by
case, and the work runs under a time budget with progress reports
(:mod:`granosc.model.budget`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

from .. import symbols
from ..display import affordable
from ..errors import AnalysisError
from ..model.budget import SYMBOLIC_TIMEOUT, Budget, BudgetExceeded, ProgressStep, SymbolicTimeoutWarning
from ..model.domains import ConditionalBranch
from ..numeric.compile import compiled, exact_poly
from ..numeric.roots import model_roots
from .results import DomainEdge, Equilibrium, EquilibriumAnalysis, EquilibriumKind

__all__ = ["analyse", "classify"]


def analyse(
    model,
    symbolic: bool | None = None,
    *,
    timeout: float | None = SYMBOLIC_TIMEOUT,
    progress: Callable[[ProgressStep], None] | bool | None = None,
) -> EquilibriumAnalysis:
    """All equilibria of ``model`` in its physical range; see :meth:`Model.equilibria`.

    Parameters
    ----------
    model : Model
    symbolic : bool, optional
        Symbolic (closed forms in the parameters left as symbols) or numeric
        root finding; by default symbolic when parameters are symbols.
    timeout : float or None
        The symbolic analysis's time budget, s (``symbolic_timeout``;
        :data:`~granosc.model.budget.SYMBOLIC_TIMEOUT` = 30 s by default,
        ``None`` for no limit).  Past it the analysis stops: with numbers for
        every parameter the numeric analysis is returned, else the equilibria
        derived so far, with the branches not solved in
        :attr:`EquilibriumAnalysis.incomplete`; a
        :class:`~granosc.model.budget.SymbolicTimeoutWarning` says which.
        See :mod:`granosc.model.budget` for how a sympy call is interrupted.
    progress : callable, bool or None
        Where the symbolic analysis reports each step (a branch's roots, the
        classification of a root) as a :class:`~granosc.model.budget.ProgressStep`:
        a callable; ``False`` for silence; by default a line rewritten in
        place in a notebook, or on stderr when it is a terminal.

    Raises
    ------
    ParameterError
        When ``timeout`` is not a positive number of seconds or ``None``.
    AnalysisError
        Numeric analysis asked for with symbols left; a polynomial branch
        whose roots sympy cannot write in closed form.

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> [str(e.kind) for e in analyse(fig6).equilibria]
    ['centre', 'saddle', 'centre']
    >>> c1 = fig6.with_laws(granosc.law("cubic", nu_a=0.566, nu_b=0.6, nu_c=0.667, symbolic=True))  # C1 symbolic
    >>> analyse(c1, progress=False).mode
    'symbolic'
    """
    if symbolic is None:
        symbolic = not model.is_numeric
    if symbolic:
        budget = Budget(timeout, progress=progress, task="symbolic equilibria")
        return _analyse_symbolic(model, budget)
    if not model.is_numeric:
        stray = ", ".join(sorted(str(x) for x in model.p1.free_symbols - {symbols.nu}))
        raise AnalysisError(f"numeric analysis needs numbers for every parameter; symbolic: {stray}")
    return _analyse_numeric(model)


# -- helpers shared by both modes ------------------------------------------------------


def _frequencies(model, omega: float) -> tuple[float, float | None]:
    f = omega / (2 * math.pi)
    d, g = model.number("d"), model.number("g")
    return f, (f * math.sqrt(d / g) if d and g else None)


def classify(model, nu: float, slope: float, branch: str, multiplicity: int = 1, fold: bool = False) -> Equilibrium:
    """The equilibrium at ``nu`` with ``dp1/dnu = slope`` (Pa), numerically.

    Parameters
    ----------
    model : granosc.Model
        The model (its inertia ``rho_s H0^2``, ``nu0``, ``d`` and ``g``).
    nu : float
        The root of ``p1``, a volume fraction.
    slope : float
        ``dp1/dnu`` there, Pa.
    branch : str
        The laws active there, joined by ``+``.
    multiplicity : int
        The root's multiplicity.
    fold : bool
        A double root (``degenerate``), whatever the slope's rounding.

    Returns
    -------
    granosc.Equilibrium
        ``centre`` for a positive slope (frequency in Hz), ``saddle`` for a
        negative one (growth rate in 1/s).

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> centre = classify(fig6, 0.566, 1920.5025795849351, "cubic")
    >>> str(centre.kind), round(centre.frequency_hz, 4)  # Hz
    ('centre', 8.7184)
    >>> str(classify(fig6, 0.6, -1274.0, "cubic").kind)
    'saddle'
    """
    inertia = float(model.inertia)
    w2 = slope / inertia
    nu1 = nu - float(model.nu0)
    if fold or multiplicity > 1:
        return Equilibrium(
            nu=nu,
            nu1=nu1,
            kind=EquilibriumKind.DEGENERATE,
            branch=branch,
            slope=slope,
            omega_squared=w2,
            eigenvalues=(0.0, 0.0),
            multiplicity=max(multiplicity, 2),
        )
    if w2 > 0:
        omega = math.sqrt(w2)
        f, fr = _frequencies(model, omega)
        return Equilibrium(
            nu=nu,
            nu1=nu1,
            kind=EquilibriumKind.CENTRE,
            branch=branch,
            slope=slope,
            omega_squared=w2,
            eigenvalues=(complex(0, omega), complex(0, -omega)),
            omega=omega,
            frequency_hz=f,
            frequency_reduced=fr,
            multiplicity=multiplicity,
        )
    rate = math.sqrt(-w2)
    return Equilibrium(
        nu=nu,
        nu1=nu1,
        kind=EquilibriumKind.SADDLE,
        branch=branch,
        slope=slope,
        omega_squared=w2,
        eigenvalues=(rate, -rate),
        growth_rate=rate,
        multiplicity=multiplicity,
    )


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
    found = [classify(model, r.nu, r.slope, branches[r.branch].name, r.multiplicity, r.fold) for r in found_roots.roots]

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
            found.append(
                Equilibrium(
                    nu=e,
                    nu1=e - float(model.nu0),
                    kind=EquilibriumKind.BOUNDARY,
                    branch=f"{branches[ev.branch - 1].name} | {branches[ev.branch].name}",
                    slope=sa,
                    omega_squared=sa / inertia,
                    eigenvalues=(),
                    edge=names,
                    one_sided={
                        "below": {"slope": sb, "p1": pb, "eigenvalues": _eigs(sb / inertia)},
                        "above": {"slope": sa, "p1": pa, "eigenvalues": _eigs(sa / inertia)},
                    },
                )
            )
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


def _sign_kind(w2: sp.Expr, ordering: dict[sp.Symbol, sp.Expr] | None = None) -> EquilibriumKind:
    if ordering:
        w2 = sp.factor(w2.xreplace(ordering))
    if w2.is_positive:
        return EquilibriumKind.CENTRE
    if w2.is_negative:
        return EquilibriumKind.SADDLE
    if w2.is_zero:
        return EquilibriumKind.DEGENERATE
    return EquilibriumKind.UNDETERMINED


def _tidy(expr: sp.Expr) -> sp.Expr:
    """``expr`` simplified, where that is affordable (:func:`granosc.display.affordable`)."""
    return sp.simplify(expr) if affordable(expr) else expr


def _tidy_factor(expr: sp.Expr) -> sp.Expr:
    """``factor(simplify(expr))``, where that is affordable (:func:`granosc.display.affordable`)."""
    return sp.factor(sp.simplify(expr)) if affordable(expr) else expr


def _cases(expr: sp.Expr) -> list[tuple[sp.Expr, sp.Basic]]:
    """``expr`` with each ``Piecewise`` that does not depend on ``nu`` replaced
    by each of its pieces in turn, with the condition on the parameters under
    which that piece holds: ``[(expr_1, nu0 >= 3/5), (expr_2, nu0 < 3/5)]``.

    With ``nu0`` symbolic, the steady pressure of a switching law is such a
    ``Piecewise`` (the law acts at ``nu0`` or not); taken case by case, each
    branch is a rational function that sympy can factor, and the root
    ``nu = nu0`` of the branch that holds ``nu0`` appears as a factor instead
    of being buried in a cubic's Cardano formula."""
    pieces = sorted((p for p in expr.atoms(sp.Piecewise) if not p.has(symbols.nu)), key=sp.default_sort_key)
    if not pieces:
        return [(expr, sp.true)]
    first = pieces[0]
    out = []
    earlier: list[sp.Basic] = []
    for value, cond in first.args:
        here = sp.And(cond, *[sp.Not(c) for c in earlier])
        earlier.append(cond)
        if here == sp.false:
            continue
        for sub, sub_cond in _cases(expr.xreplace({first: value})):
            both = sp.And(here, sub_cond)
            if both != sp.false:
                out.append((sub, both))
    return out


def _exact(expr: sp.Expr) -> sp.Expr:
    """``expr`` with each float as the decimal it prints as (``0.9`` -> ``9/10``),
    so that ``cancel`` and ``factor`` work over the rationals: over floats their
    gcds are unreliable and common factors of a rational branch stay."""
    return expr.xreplace({f: sp.Rational(repr(float(f))) for f in expr.atoms(sp.Float)})


@dataclass(frozen=True)
class _Roots:
    """The roots of one branch (one case of it) in ``nu``, with their
    multiplicities, and the slope ``dp1/dnu`` at a root (Pa)."""

    roots: dict[sp.Expr, int]
    slope_at: Callable[[sp.Expr], sp.Expr]
    #: the denominator of a rational branch: a numeric root where it vanishes is a pole, not a root
    denominator: sp.Expr | None = None


def _branch_roots(expr: sp.Expr, name: str) -> _Roots:
    """The roots in ``nu`` of one branch's ``p1`` (a case of it, see :func:`_cases`).

    * A polynomial in ``nu`` is factored and solved by :func:`sympy.roots`, as always.
    * A rational function of ``nu`` is solved as its numerator: ``together``
      and ``cancel`` (over the rationals, floats made exact) give
      ``N(nu)/D(nu)`` in lowest terms, the numerator is factored
      (``factor_list``) and each factor solved by :func:`sympy.roots`; the slope
      at a root is ``N'(r)/D(r)`` (``N(r) = 0``), small where the quotient
      rule on the full expression is not.  No ``solve`` is called: its check
      of each root (``checksol``: ``simplify`` of Cardano's formulas) is what
      took minutes, and a root of a factor of ``N`` coprime to ``D`` needs no check.
    * Anything else goes to :func:`sympy.solve`.

    Raises :class:`AnalysisError` when a polynomial's roots are not all found
    in closed form (degree 5 and up, say).
    """
    nu = symbols.nu
    if expr.is_polynomial(nu):
        expr = sp.factor(expr, nu)
        poly = sp.Poly(expr, nu)
        closed = sp.roots(poly, multiple=False)
        if sum(closed.values()) < poly.degree():
            raise AnalysisError(f"sympy could not find every root of p1 on branch {name} in closed form")
        dp = sp.diff(expr, nu)
        return _Roots(closed, lambda r: dp.xreplace({nu: r}))
    exact = _exact(expr)
    if exact.is_rational_function(nu):
        num, den = sp.fraction(sp.cancel(sp.together(exact), nu))
        try:
            _, factors = sp.factor_list(num)
        except sp.PolynomialError:  # generators sympy will not factor over: the numerator whole
            factors = [(num, 1)]
        roots: dict[sp.Expr, int] = {}
        degree = 0
        for factor, times in factors:
            if not factor.has(nu):
                continue
            poly = sp.Poly(factor, nu)
            degree += poly.degree() * times
            for r, k in sp.roots(poly, multiple=False).items():
                roots[r] = roots.get(r, 0) + k * times
        if sum(roots.values()) < degree:
            raise AnalysisError(f"sympy could not find every root of p1 on branch {name} in closed form")
        dnum = sp.diff(num, nu)
        return _Roots(roots, lambda r: dnum.xreplace({nu: r}) / den.xreplace({nu: r}), den)
    dp = sp.diff(expr, nu)
    return _Roots(dict.fromkeys(sp.solve(expr, nu, dict=False), 1), lambda r: dp.xreplace({nu: r}))


def _symbolic_equilibrium(
    model, r: sp.Expr, mult: int, found: _Roots, branch, where: sp.Basic, last: float, several: bool, ordering
) -> Equilibrium | None:
    """The equilibrium at the root ``r`` of ``branch`` (in the case ``where``),
    or ``None`` when the root is not real or not on the branch."""
    lo, hi, name = branch.lower, branch.upper, branch.name
    inertia = model.inertia
    d, g = model.constants.get("d"), model.constants.get("g")
    case = None if where == sp.true else str(where)
    # where the root is an equilibrium, in nu (this root) and the parameters
    conditional = isinstance(branch, ConditionalBranch)
    nu = symbols.nu
    holds = (
        sp.And(branch.condition, where)
        if conditional
        else sp.And(sp.GreaterThan(nu, lo, evaluate=False), nu < hi, where)
    )  # unevaluated: nu is positive
    if not r.free_symbols:
        # a number, though perhaps written with I (Cardano's formula for three
        # real roots): its value decides, before any simplification is paid for
        value = complex(sp.N(r))
        if abs(value.imag) > 1e-12:
            return None
        value = value.real
        if not (lo <= value and (value < hi or (hi == last and value <= hi))):
            return None  # off the branch (the last one holds its upper end)
        r = _tidy(r)
        if found.denominator is not None and found.denominator.xreplace({symbols.nu: r}).is_zero:
            return None
        condition = case
        if conditional:  # a symbolic edge: the root is on the branch where its condition holds
            on = branch.holds_at(r)
            if on is sp.false:
                return None
            condition = None if on is sp.true and case is None else str(sp.And(on, where))
    else:
        r = _tidy(r)
        if r.is_real is False or (affordable(r) and r.is_nonpositive):
            # no volume fraction (solve, before, dropped these by nu's
            # positive=True); the sign of a Cardano root is not asked for
            return None
        if conditional:
            on = branch.holds_at(r)
            if on is sp.false:
                return None
            condition = str(sp.And(on, where))
        else:
            condition = f"{lo:g} <= {r} < {hi:g}" if several or (lo, hi) != (0.0, 1.0) else f"0 < {r} < 1"
            if case is not None:
                condition += f" and {case}"
    slope = _tidy_factor(found.slope_at(r))
    w2 = _tidy_factor(slope / inertia)
    if mult > 1:
        kind = EquilibriumKind.DEGENERATE
    elif affordable(w2):
        kind = _sign_kind(w2, ordering)
    else:
        # signs of closed forms that large are not decided (values decide them)
        kind = EquilibriumKind.UNDETERMINED
    omega = sp.sqrt(w2) if kind in ("centre", "undetermined") else None
    if kind == "centre":
        eig = (sp.I * omega, -sp.I * omega)
    else:
        eig = (sp.sqrt(-w2), -sp.sqrt(-w2))
    f = omega / (2 * sp.pi) if omega is not None else None
    fr = f * sp.sqrt(d / g) if f is not None and d is not None and g is not None else None
    return Equilibrium(
        nu=r,
        nu1=_tidy(r - model.nu0),
        kind=kind,
        branch=name,
        slope=slope,
        omega_squared=w2,
        eigenvalues=eig,
        omega=omega,
        frequency_hz=f,
        frequency_reduced=fr,
        growth_rate=sp.sqrt(-w2) if kind == "saddle" else None,
        multiplicity=mult,
        condition=condition,
        holds=None if condition is None else holds,
    )


def _analyse_symbolic(model, budget: Budget) -> EquilibriumAnalysis:
    """The equilibria with parameters left symbolic, step by step under
    ``budget``: each branch (and each case of the steady state, see
    :func:`_cases`) is one step of root finding, each root one step of
    classification.  When the budget runs out, what was derived is returned
    with the steps not done listed (:attr:`EquilibriumAnalysis.incomplete`)
    and a :class:`SymbolicTimeoutWarning`, or, when every parameter has a
    number, the numeric analysis."""
    found: list[Equilibrium] = []
    try:
        with budget.step("branches of p1"):
            # symbolic edges (nu_star left a symbol) cannot be ordered: the
            # pieces of p1 come with the condition on nu of each instead
            branches = model.conditional_branches if model.has_symbolic_edges else model.branches
    except BudgetExceeded as exc:
        return _out_of_time(model, budget, exc, found, (), ["the branches of p1 (every equilibrium)"])
    ordering = _ordering_substitution(model)
    last = branches[-1].upper if branches else 1.0
    several = len(branches) > 1
    for k, branch in enumerate(branches):
        step = f"branch {branch.name}"
        try:
            for expr, where in _cases(branch.p1):
                step = f"branch {branch.name}" + ("" if where == sp.true else f" where {where}")
                with budget.step(f"{step}: roots"):
                    roots = _branch_roots(expr, branch.name)
                for i, (r, mult) in enumerate(roots.roots.items(), start=1):
                    with budget.step(f"{step}: root {i}/{len(roots.roots)}"):
                        eq = _symbolic_equilibrium(model, r, mult, roots, branch, where, last, several, ordering)
                    if eq is not None:
                        found.append(eq)
        except BudgetExceeded as exc:
            pending = [f"{step} (cut short)"] + [f"branch {b.name} (not reached)" for b in branches[k + 1 :]]
            return _out_of_time(model, budget, exc, found, branches, pending)
    budget.done()
    return _symbolic_result(model, found, branches)


def _symbolic_result(
    model, found: list[Equilibrium], branches, incomplete: tuple[str, ...] = (), described: bool = True
) -> EquilibriumAnalysis:
    """The symbolic analysis; without ``described``, no model description
    (describing a model needs its terms, whose singularities may be the
    step that ran out of time)."""
    return EquilibriumAnalysis(
        equilibria=tuple(found),
        edges=(),
        branches=tuple({"lower": b.lower, "upper": b.upper, "laws": b.name.split("+")} for b in branches),
        mode="symbolic",
        model=model.describe() if described else {},
        incomplete=incomplete,
    )


def _out_of_time(
    model, budget: Budget, exc: BudgetExceeded, found: list[Equilibrium], branches, pending: list[str]
) -> EquilibriumAnalysis:
    """What the user gets when the symbolic analysis runs out of time: the
    numeric analysis when every parameter has a number, else the equilibria
    derived so far with the steps not done; a warning says which."""
    budget.done()
    head = f"symbolic equilibria of {model!r}: out of time ({exc})"
    # asked of the laws with the layer put in, not of model.p1: the step cut
    # short may be the one that builds p1 (the laws' singularities), and
    # p1 would build it again, with no budget
    if all(model.substitute(law.pressure).free_symbols <= {symbols.nu} for law in model.laws):
        warnings.warn(
            SymbolicTimeoutWarning(
                f"{head}; every parameter has a number, so the equilibria are the numeric analysis's"
            ),
            stacklevel=4,
        )
        return _analyse_numeric(model)
    message = (
        f"{head}; {len(found)} equilibria derived, not solved: {'; '.join(pending)}; give a larger "
        "timeout (analyse(model, symbolic=True, timeout=...), None for no limit) or numbers for "
        "some parameters"
    )
    warnings.warn(SymbolicTimeoutWarning(message), stacklevel=4)
    return _symbolic_result(model, found, branches, incomplete=tuple(pending), described=bool(branches))
