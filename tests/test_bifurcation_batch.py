"""Bifurcation diagrams on the array engine (issue 10, item 4).

``granosc.bifurcation`` takes the equilibria of every value at once from
:func:`granosc.numeric.batch.batch_equilibria` where the model has an array
form, and the values the engine defers (folds, equilibria on edges), or every
value of a model without one, from the scalar root finder
(``ParametricModel.equilibria``) in their place.  The diagram must be the one
the scalar root finder gives value by value: the same counts, kinds and
order, and the same volume fractions to 1e-12, except where the scalar root
is itself conditioning-limited (next to a spinodal, where the fig. 4 cubic
compiled in monomials at a free ``nu0`` carries ~1e-11): there the diagram
must be the closer of the two to the exact root, and within 1e-12 of it.
Every fold must be a solution of ``p1 = 0`` and ``dp1/dnu = 0`` found
symbolically (sympy, exact coefficients), to 1e-12 in the value and in ``nu``.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.bifurcation import Bifurcation, bifurcation
from granosc.analysis.parametric import ParametricModel
from granosc.analysis.sweep import parse_range
from granosc.numeric.batch import Deferral, batch_equilibria
from granosc.symbols import nu as NU

#: Positions of equilibria and folds agree to this (absolute, in nu and in nu0).
NU_TOL = 1e-12
#: Slopes agree to this fraction of the diagram's largest |dp1/dnu| (the scalar
#: slope next to a spinodal is a difference of monomials ~1e6 Pa).
SLOPE_RTOL = 1e-9
#: The scalar root is conditioning-limited (worse than NU_TOL) within this of
#: a spinodal of fig. 4's cubic (measured: up to 2.6e-3 away, 2e-11 off).
SPINODAL_BAND = 5e-3
#: ``p1`` (Pa) as the scalar path compiles it with ``nu0`` free (the cubic in
#: monomials, terms of ~1e6 Pa) carries up to this much rounding (measured
#: 2.4e-10 on fig. 4 and the two-law model), so a root where ``|dp1/dnu|`` is
#: small (next to a spinodal) is only good to this over the slope.  The array
#: engine's own ``p1`` for the two-law model, whose steady pressure has the
#: chains' ``Piecewise`` in ``nu0`` (compiled as written, in monomials, not
#: expanded about the values), carries as much (measured 1.1e-10 Pa, 1.2e-11 in nu).
SCALAR_ROUNDING_PA = 1e-9
#: Digits of the reference roots and of the symbolic fold analysis.
DPS = 40


@pytest.fixture(scope="module")
def fig4():
    return granosc.scenario_model("fig4").model


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


@pytest.fixture(scope="module")
def two_laws(fig4):
    """fig. 4's global cubic (spinodals 0.598 and 0.64) with linear chains from
    nu* = 0.65: two polynomial branches, a fold on each."""
    return fig4.with_laws(fig4.laws + (granosc.law("linear_contact", K=410.92, nu_star=0.65),))


# -- the exact reference: the model's own symbolic p1(nu, nu0) -------------------------------


class Exact:
    """The branches of a model with ``nu0`` free, as the parametric model has
    them symbolically (``p1(nu, nu0)``, numbers exact: each 15-digit float as
    its binary value, ``sqrt(2)/pi`` to DPS digits; a ``Piecewise`` in ``nu0``,
    the chains' share of the steady pressure, by its arms).  The equilibria at
    ``nu0 = v`` are the real roots of each branch's polynomial in ``nu``; the
    folds the real solutions of ``p1 = 0``, ``dp1/dnu = 0`` in ``(nu, nu0)``,
    by the resultant in ``nu``."""

    def __init__(self, model):
        pm = ParametricModel(model, ["nu0"])
        self.lam = pm.symbols[0]
        self.branches = []
        for b in pm.model.branches:
            expr = sp.sympify(b.p1_extended)
            expr = expr.xreplace({f: sp.Rational(f) for f in expr.atoms(sp.Float)})
            (piecewise, *more) = list(expr.atoms(sp.Piecewise)) or [None]
            assert not more
            arms = (
                [(expr, sp.true)]
                if piecewise is None
                else [(expr.xreplace({piecewise: e}), c) for e, c in piecewise.args]
            )
            polys = [(self._exact(e), c) for e, c in arms]
            self.branches.append((polys, float(b.lower), float(b.upper)))

    def _exact(self, expr) -> sp.Poly:
        """``expr`` as a polynomial in ``(nu, nu0)`` with rational coefficients (DPS digits)."""
        e = sp.expand(expr).evalf(DPS + 10)
        e = e.xreplace({f: sp.Rational(f) for f in e.atoms(sp.Float)})
        return sp.Poly(e, NU, self.lam)

    def _arm(self, polys, v) -> sp.Poly:
        """The arm of a branch that holds at ``nu0 = v`` (the first whose condition is true)."""
        for poly, cond in polys:
            if cond is sp.true or bool(cond.subs(self.lam, v)):
                return poly
        raise AssertionError(v)

    def roots(self, v: float) -> list[float]:
        """The equilibria at ``nu0 = v`` (its binary value): real roots of ``p1`` on each branch, 0 < nu < 1."""
        out = []
        for polys, lo, hi in self.branches:
            poly = self._arm(polys, sp.Rational(v))
            for r in sp.Poly(poly.as_expr().subs(self.lam, sp.Rational(v)), NU).real_roots():
                x = float(sp.N(r, DPS))
                if lo <= x < hi and 0 < x < 1:
                    out.append(x)
        return sorted(out)

    def folds(self) -> list[tuple[float, float, str]]:
        """Every ``(nu0, nu, kind)`` where ``p1 = 0`` and ``dp1/dnu = 0``, ``nu`` inside its
        branch and ``nu0`` where the arm holds: an ``exchange`` where ``nu = nu0``
        (the steady state on a spinodal), a ``fold`` otherwise."""
        out = set()
        for polys, lo, hi in self.branches:
            for _k, (poly, _cond) in enumerate(polys):
                slope = poly.diff(NU)
                for lam_root in sp.Poly(sp.resultant(poly, slope, NU), self.lam).real_roots():
                    v = sp.Rational(str(sp.N(lam_root, DPS)))
                    if not 0 < v < 1 or self._arm(polys, v) is not poly:
                        continue
                    at = sp.Poly(slope.as_expr().subs(self.lam, v), NU)
                    level = sp.Poly(poly.as_expr().subs(self.lam, v), NU)
                    scale = max(abs(c) for c in level.all_coeffs())
                    for r in at.real_roots():
                        x = sp.N(r, DPS)
                        if lo < x < hi and abs(level.eval(x)) <= sp.Rational(1, 10**20) * scale:
                            kind = "exchange" if abs(x - v) < 1e-9 else "fold"
                            out.add((float(v), float(x), kind))
        return sorted(out)


def assert_same_as_scalar(
    diagram: Bifurcation, model, exact: Exact | None = None, rounding: float = 0.0
) -> list[float]:
    """The diagram equals ``ParametricModel.equilibria`` at every value: counts,
    kinds and order, slopes, and nu to NU_TOL; where the two differ by more, the
    scalar root is within its rounding (SCALAR_ROUNDING_PA / |slope|) of the
    exact one and the diagram's within ``rounding / |slope|`` (plus NU_TOL).
    Returns the roots that needed the exact one."""
    pm = ParametricModel(model, [diagram.name])
    rows = [pm.equilibria((v,)) for v in diagram.values]
    scale = max(abs(e.slope) for row in rows for e in row)
    conditioned = []
    for v, ours, theirs in zip(diagram.values, diagram.equilibria, rows, strict=True):
        assert [str(e.kind) for e in ours] == [str(e.kind) for e in theirs], v
        for e, s in zip(ours, theirs, strict=True):
            assert abs(e.slope - s.slope) <= SLOPE_RTOL * scale, (v, e, s)
            if abs(e.nu - s.nu) <= NU_TOL:
                continue
            assert exact is not None, (v, e, s)
            (ref,) = [x for x in exact.roots(v) if abs(x - e.nu) < 1e-6]
            assert abs(s.nu - ref) <= NU_TOL + SCALAR_ROUNDING_PA / abs(e.slope), (v, s.nu, ref)
            assert abs(e.nu - ref) <= NU_TOL + rounding / abs(e.slope), (v, e.nu, s.nu, ref)
            conditioned.append(e.nu)
    return conditioned


def assert_folds_symbolic(diagram: Bifurcation, exact: Exact, kinks=()) -> None:
    """Every fold of the diagram is a symbolic solution of the same kind, to
    NU_TOL, and every symbolic solution alone between two neighbouring values
    (or on a value, alone between its neighbours) is in the diagram: two in one
    interval may cancel in the count of equilibria or the sign of the slope.
    An exchange where the steady state passes a kink in ``kinks`` (its slope
    jumps across zero there: no fold equation holds) is not in the analysis."""
    want = exact.folds()
    for f in diagram.folds:
        if f.kind == "exchange" and any(abs(f.value - k) <= NU_TOL and abs(f.nu - k) <= NU_TOL for k in kinks):
            continue
        close = [w for w in want if abs(w[0] - f.value) <= NU_TOL and abs(w[1] - f.nu) <= NU_TOL]
        assert [w[2] for w in close] == [f.kind], (f, want)
    values = np.array(diagram.values)
    for w in want:
        if not values[0] + NU_TOL < w[0] < values[-1] - NU_TOL:
            continue
        j = int(np.argmin(np.abs(values - w[0])))
        if abs(values[j] - w[0]) <= NU_TOL:  # on a value: between its neighbours
            lo, hi = values[max(j - 1, 0)], values[min(j + 1, len(values) - 1)]
        else:
            k = int(np.searchsorted(values, w[0]))  # values[k - 1] < w < values[k]
            lo, hi = values[k - 1], values[k]
        if sum(lo <= x <= hi for x in [x[0] for x in want] + list(kinks)) > 1:
            continue  # (the steady state passing a kink is an event too)
        assert any(abs(f.value - w[0]) <= NU_TOL and abs(f.nu - w[1]) <= NU_TOL for f in diagram.folds), (
            w,
            diagram.folds,
        )


# -- the diagram equals the scalar one ------------------------------------------------------


def test_fig4_over_nu0_equals_the_scalar_diagram(fig4):
    values = np.linspace(0.55, 0.67, 2401)
    diagram = bifurcation(fig4, "nu0", values)
    exact = Exact(fig4)
    conditioned = assert_same_as_scalar(diagram, fig4, exact)
    # only next to the two spinodals is the scalar root worse than 1e-12 (80 of 5,600 roots)
    assert conditioned and all(min(abs(x - 0.598), abs(x - 0.64)) < SPINODAL_BAND for x in conditioned)
    # one or three; two (a double root) only at values on a fold or a spinodal, which this grid hits
    counts = diagram.count()
    assert set(counts.tolist()) == {1, 2, 3}
    assert all(min(abs(v - s) for s in (0.577, 0.598, 0.64, 0.661)) < 1e-12 for v in values[counts == 2])
    # every value the array engine took is exact to 1e-12 (measured 2.3e-15), next to the spinodals too
    deferred = batch_equilibria(ParametricModel(fig4, ["nu0"]).batch, [values]).deferred
    assert 0 < np.count_nonzero(deferred) < 20
    for i in list(range(0, len(values), 20)) + [i for i, x in enumerate(values) if abs(x - 0.598) < 3e-3]:
        if not deferred[i]:
            assert [e.nu for e in diagram.equilibria[i]] == pytest.approx(exact.roots(float(values[i])), abs=NU_TOL)


def test_fig6_over_K_equals_the_scalar_diagram(fig6):
    values = parse_range("1e4 mg/d:1e7 mg/d:1500", log=True, si_unit="N/m", reduced=fig6.units)
    diagram = bifurcation(fig6.model, "K", values)
    assert assert_same_as_scalar(diagram, fig6.model) == []
    assert set(diagram.count().tolist()) == {3} and diagram.folds == ()
    assert {tuple(str(e.kind) for e in row) for row in diagram.equilibria} == {("centre", "saddle", "centre")}
    # every value on the array engine: nothing deferred on fig. 6 over K
    pm = ParametricModel(fig6.model, ["linear_contact.K"])
    assert not np.any(batch_equilibria(pm.batch, [values]).deferred)


def test_two_laws_over_nu0_equal_the_scalar_diagram(two_laws):
    values = np.linspace(0.55, 0.67, 1801)
    diagram = bifurcation(two_laws, "nu0", values)
    conditioned = assert_same_as_scalar(diagram, two_laws, Exact(two_laws), rounding=SCALAR_ROUNDING_PA)
    assert all(min(abs(x - 0.598), abs(x - 0.64)) < SPINODAL_BAND for x in conditioned)
    assert len(ParametricModel(two_laws, ["nu0"]).batch.branches) == 2


def test_fig6_over_nu0_with_its_kink_equals_the_scalar_diagram(fig6):
    model = fig6.model
    nu_star = float(model.laws[1].values["nu_star"])
    values = np.sort(np.append(np.linspace(0.55, 0.66, 1101), nu_star))
    diagram = bifurcation(model, "nu0", values)
    assert assert_same_as_scalar(diagram, model) == []
    # the steady state passes the cubic's lower spinodal (a root of its slope) and
    # the kink; just past the kink the chains lift P(nu0) to the level of that
    # spinodal, where the random-side centre and saddle meet (within 2e-5 of the
    # kink's exchange, in one interval of the grid: a fold the diagram missed before)
    a, b, c = (float(model.laws[0].values[k]) for k in ("nu_a", "nu_b", "nu_c"))
    spinodal = min(np.roots(np.polyder(np.poly([a, b, c]))))
    assert [(f.kind, f.value, f.nu) for f in diagram.folds] == [
        ("exchange", pytest.approx(spinodal, abs=NU_TOL), pytest.approx(spinodal, abs=NU_TOL)),
        ("exchange", pytest.approx(nu_star, abs=NU_TOL), pytest.approx(nu_star, abs=NU_TOL)),
        ("fold", pytest.approx(0.6009514701344268, abs=1e-12), pytest.approx(spinodal, abs=NU_TOL)),
    ]
    assert_folds_symbolic(diagram, Exact(model), kinks=(nu_star,))


# -- folds against the symbolic analysis --------------------------------------------------------


def test_fig4_folds_at_the_symbolic_spinodals(fig4):
    nu_max, nu_min = (float(fig4.laws[0].values[k]) for k in ("nu_max", "nu_min"))
    values = np.linspace(0.55, 0.67, 1201)
    diagram = bifurcation(fig4, "nu0", values)
    exact = Exact(fig4)
    assert_folds_symbolic(diagram, exact)
    assert len(diagram.folds) == 4
    # the fig. 4 spinodals: exchanges at nu0 = nu = 0.598 and 0.64; the folds
    # where P(nu0) reaches their levels, nu0 = 3/2 (nu_max + nu_min) - 2 nu_s
    assert [(f.kind, f.nu) for f in diagram.folds if f.kind == "exchange"] == [
        ("exchange", pytest.approx(nu_max, abs=NU_TOL)),
        ("exchange", pytest.approx(nu_min, abs=NU_TOL)),
    ]
    folds = sorted((f.nu, f.value) for f in diagram.folds if f.kind == "fold")
    assert folds == [
        (pytest.approx(s, abs=NU_TOL), pytest.approx(1.5 * (nu_max + nu_min) - 2 * s, abs=NU_TOL))
        for s in (nu_max, nu_min)
    ]


def test_two_laws_folds_agree_with_the_symbolic_analysis(two_laws):
    values = np.linspace(0.55, 0.67, 601)
    diagram = bifurcation(two_laws, "nu0", values)
    assert_folds_symbolic(diagram, Exact(two_laws))
    assert len(diagram.folds) == 4
    # the fold of the random-side spinodal lies past the chain onset, on the second branch
    (upper,) = [f for f in diagram.folds if f.kind == "fold" and f.nu < 0.6]
    assert 0.65 < upper.value < 0.651


_CASES: dict = {}


def _case(name: str):
    """The model, its symbolic analysis and its kinks, built once per session."""
    if name not in _CASES:
        fig4 = granosc.scenario_model("fig4").model
        model, kinks = {
            "fig4": (fig4, ()),
            "two_laws": (fig4.with_laws(fig4.laws + (granosc.law("linear_contact", K=410.92, nu_star=0.65),)), ()),
            "fig6": (granosc.scenario_model("fig6").model, (0.600933520587,)),
        }[name]
        _CASES[name] = (model, Exact(model), kinks)
    return _CASES[name]


@pytest.mark.parametrize("case", ["fig4", "two_laws", "fig6"])
@settings(max_examples=15, deadline=None)
@given(
    grid=st.lists(st.floats(0.55, 0.66), min_size=2, max_size=40, unique=True),
    on_events=st.sets(st.integers(0, 5), max_size=3),
)
def test_any_grid_finds_the_symbolic_folds_only(case, grid, on_events):
    # values exactly on a fold, a spinodal or a kink included: a double root there
    # (degenerate) is no fold of its own, and the count dips at a value where
    # the steady state sits on a spinodal without any fold
    model, exact, kinks = _case(case)
    events = sorted([w[0] for w in exact.folds()] + list(kinks))
    values = np.array(sorted(set(grid) | {events[i % len(events)] for i in on_events}))
    diagram = bifurcation(model, "nu0", values)
    assert_folds_symbolic(diagram, exact, kinks)
    pm = ParametricModel(model, ["nu0"])
    for v, row in zip(values, diagram.equilibria, strict=True):
        assert [str(e.kind) for e in row] == [str(e.kind) for e in pm.equilibria((float(v),))]


@pytest.mark.parametrize(
    "case, grid",
    [
        # two exchanges (0.598 and 0.64) in one interval cancel in the slopes' signs, and Newton crept
        # toward the one at 0.64, stopping 1.0e-6 short of it: it was reported as a fold
        ("fig4", [0.5749528510503313, 0.6476131701407347]),
        # the root finder loses the vanishing pair 3.5e-9 before the fold at 0.577, so the bisection's last
        # half ended just short of it and the fold Newton reached was refused: no fold at all
        ("two_laws", [0.5625, 0.597203140888447]),
    ],
)
def test_grids_that_once_found_a_wrong_fold_or_none(case, grid):
    model, exact, kinks = _case(case)
    diagram = bifurcation(model, "nu0", np.array(grid))
    assert_folds_symbolic(diagram, exact, kinks)
    assert [f.kind for f in diagram.folds if abs(f.value - 0.577) < NU_TOL] == ["fold"]


# -- the scalar path, in place ---------------------------------------------------------------------


def test_deferred_values_keep_their_place(fig4, two_laws):
    nu_max, nu_min = (float(fig4.laws[0].values[k]) for k in ("nu_max", "nu_min"))
    near = [nu_max - 1e-7, nu_max, nu_max + 1e-7, nu_min - 1e-7, nu_min, nu_min + 1e-7]
    values = np.sort(np.concatenate([np.linspace(0.56, 0.66, 41), near]))
    pm = ParametricModel(fig4, ["nu0"])
    deferred = batch_equilibria(pm.batch, [values]).deferred
    assert set(np.nonzero(deferred)[0].tolist()) == {i for i, v in enumerate(values) if v in near}
    assert set(deferred[deferred != 0].tolist()) == {Deferral.FOLD}
    diagram = bifurcation(fig4, "nu0", values)
    for i, v in enumerate(values):
        if deferred[i]:  # the scalar root finder's own row, at its own place
            assert diagram.equilibria[i] == tuple(pm.equilibria((float(v),)))
    # on each spinodal the steady state is a double root, which only the scalar path names
    for v in (nu_max, nu_min):
        row = diagram.equilibria[int(np.nonzero(values == v)[0][0])]
        assert [(str(e.kind), e.nu) for e in row if e.kind == "degenerate"] == [("degenerate", pytest.approx(v))]
    # a steady state on the chain onset: an equilibrium on the edge, the scalar path's boundary
    values = np.array([0.645, 0.6499, 0.65, 0.6501])
    pm = ParametricModel(two_laws, ["nu0"])
    deferred = batch_equilibria(pm.batch, [values]).deferred
    assert deferred.tolist() == [0, 0, Deferral.EDGE, 0]
    diagram = bifurcation(two_laws, "nu0", values)
    assert diagram.equilibria[2] == tuple(pm.equilibria((0.65,)))
    assert [(str(e.kind), e.nu) for e in diagram.equilibria[2]][-1] == ("boundary", pytest.approx(0.65, abs=1e-15))
    assert [str(e.kind) for e in diagram.equilibria[1]] == ["centre", "saddle", "centre"]


def test_a_root_flat_within_the_fold_tolerance_is_the_scalar_paths(fig6):
    # chains on the cubic's inflection with K such that dp1/dnu there is 1e-6 Pa
    # (of a scale of 1e3-1e5 Pa): p1 is monotone, so the array engine finds a
    # plain root and defers nothing, but the scalar root finder calls a slope
    # below FOLD_RTOL of the scale degenerate; the diagram must too
    a, b, c = 0.566, 0.6, 0.667
    inflection = (a + b + c) / 3

    def model(K):
        return fig6.model.with_laws(
            (granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=1.16326e7), granosc.law("linear_contact", K=K, nu_star=b))
        ).with_layer(nu0=inflection)

    def slope(K):
        return float(sp.diff(model(K).pressure, NU).subs(NU, inflection))

    K = 1.0 + (1e-6 - slope(1.0)) / (slope(2.0) - slope(1.0))  # the chain is linear in K
    flat = model(K)
    pm = ParametricModel(flat, ["linear_contact.K"])
    values = np.array([K, 2 * K])
    found = batch_equilibria(pm.batch, [values])
    assert found.deferred.tolist() == [0, 0] and found.slope[0, 2] == pytest.approx(1e-6, rel=1e-3)
    diagram = bifurcation(flat, "K", values)
    assert [str(e.kind) for e in diagram.equilibria[0]] == ["centre", "saddle", "degenerate"]
    assert diagram.equilibria[0] == tuple(pm.equilibria((K,)))  # the scalar row itself


def test_a_moving_edge_goes_through_the_scalar_path(fig6):
    values = np.linspace(0.5990, 0.6030, 81)
    pm = ParametricModel(fig6.model, ["linear_contact.nu_star"])
    assert pm.batch is None
    diagram = bifurcation(fig6.model, "nu_star", values)
    assert diagram.equilibria == tuple(tuple(pm.equilibria((float(v),))) for v in values)
    # the onset passes the saddle 0.6: the chain centre and the saddle swap there; just
    # below, the chains lift P(nu0) to the level of the cubic's lower spinodal, where
    # its centre and saddle meet (p1 = 0 and dp1/dnu = 0 there)
    fold, exchange = diagram.folds
    assert (exchange.kind, exchange.value) == ("exchange", pytest.approx(0.6, abs=NU_TOL))
    assert fold.kind == "fold" and 0.5999 < fold.value < 0.6
    assert abs(pm.p1(fold.nu, (fold.value,))) < 1e-9 and abs(pm.dp1(fold.nu, (fold.value,))) < 1e-9


def test_a_branch_not_polynomial_goes_through_the_scalar_path(fig6):
    model = fig6.model.with_laws((granosc.law("kinetic_random", e=0.6, nu_rcp=0.636), fig6.model.laws[1]))
    values = np.linspace(0.55, 0.62, 15)
    pm = ParametricModel(model, ["nu0"])
    assert pm.batch is None
    diagram = bifurcation(model, "nu0", values)
    assert diagram.equilibria == tuple(tuple(pm.equilibria((float(v),))) for v in values)
    assert [e.nu for row in diagram.equilibria for e in row] == pytest.approx(values.tolist(), abs=1e-12)


# -- columns -------------------------------------------------------------------------------------------


def test_columns_are_the_rows(fig4, fig6):
    values = np.array([0.56, 0.598, 0.61, 0.64, 0.66])
    diagram = bifurcation(fig4, "nu0", values)
    counts = diagram.count()
    assert diagram.nu.shape == diagram.slope.shape == diagram.kind.shape == (5, int(counts.max()))
    for i, row in enumerate(diagram.equilibria):
        assert diagram.nu[i, : counts[i]].tolist() == [e.nu for e in row]
        assert diagram.slope[i, : counts[i]].tolist() == [e.slope for e in row]
        assert diagram.kind[i, : counts[i]].tolist() == [str(e.kind) for e in row]
        assert np.all(np.isnan(diagram.nu[i, counts[i] :])) and np.all(np.isnan(diagram.slope[i, counts[i] :]))
        assert set(diagram.kind[i, counts[i] :].tolist()) <= {""}
    assert "degenerate" in diagram.kind[1].tolist()
    # centres where the slope is positive
    centre = diagram.kind == "centre"
    assert np.all(diagram.slope[centre] > 0) and np.all(diagram.slope[diagram.kind == "saddle"] < 0)
    # the columns are no part of the value: equal diagrams compare equal
    assert diagram == bifurcation(fig4, "nu0", values)
    assert math.isnan(bifurcation(fig6.model, "K", [41.0]).nu[0, 0]) is False


def test_the_reference_is_the_closed_form(fig4):
    # fig. 4's p1 = k (P(nu) - P(nu0)), P(x) - P(v) = (x - v)(x^2 - (3/2 s - v) x + v^2 - 3/2 s v + 3 ab)
    # with s = a + b: the reference roots are those of the quadratic, to 1e-15
    a, b = (float(fig4.laws[0].values[k]) for k in ("nu_max", "nu_min"))
    exact = Exact(fig4)
    for v in (0.56, 0.59, 0.61, 0.639, 0.65):
        with mpmath.workdps(DPS):
            s, mv = mpmath.mpf(a) + mpmath.mpf(b), mpmath.mpf(v)
            pair = mpmath.polyroots([1, -(1.5 * s - mv), mv**2 - 1.5 * s * mv + 3 * mpmath.mpf(a) * b])
            want = sorted([v] + [float(mpmath.re(r)) for r in pair if abs(mpmath.im(r)) < 1e-30 and 0 < r < 1])
        assert exact.roots(v) == pytest.approx(want, abs=1e-15)
    folds = exact.folds()
    assert [f[2] for f in folds] == ["fold", "exchange", "exchange", "fold"]
    assert [x for f in folds for x in f[:2]] == pytest.approx(
        [1.5 * (a + b) - 2 * b, b, a, a, b, b, 1.5 * (a + b) - 2 * a, a], abs=1e-15
    )
