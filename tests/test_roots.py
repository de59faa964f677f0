"""The one compile layer, the one branch index and the one bracketing root finder
(granosc.numeric.compile, granosc.numeric.roots)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import symbols
from granosc.analysis.parametric import EquilibriumPoint, FoldPoint, ParametricModel
from granosc.numeric.compile import BranchIndex, compile_model, compiled
from granosc.numeric.roots import (
    MERGE_TOL,
    BranchSamples,
    Root,
    bracket_roots,
    model_roots,
    newton_polish,
    polynomial_roots,
    sample_points,
)

from .conftest import ROOTS

PACKAGE = Path(granosc.__file__).resolve().parent


def cubic(r1, r2, r3, scale=1.0):
    """``scale (nu - r1)(nu - r2)(nu - r3)`` in product form, and its derivative."""

    def f(x):
        return scale * (x - r1) * (x - r2) * (x - r3)

    def fp(x):
        return scale * ((x - r2) * (x - r3) + (x - r1) * (x - r3) + (x - r1) * (x - r2))

    return f, fp


# -- the finder -------------------------------------------------------------------------------

# Three roots at least 0.002 apart: at most two fall in one cell (the widest is
# 0.26 % of the branch), which the turning-point split resolves.
roots_strategy = (
    st.lists(st.floats(0.02, 0.98), min_size=3, max_size=3)
    .map(sorted)
    .filter(lambda r: r[1] - r[0] >= 2e-3 and r[2] - r[1] >= 2e-3)
)


@settings(max_examples=200, deadline=None)
@given(r=roots_strategy, scale=st.sampled_from([1.0, -1.0, 1e7, -3e-4]))
def test_random_cubics_agree_with_exact_and_numpy_roots(r, scale):
    f, fp = cubic(*r, scale)
    found = bracket_roots(f, fp, 0.0, 1.0)
    assert [x.multiplicity for x in found] == [1, 1, 1]
    assert [x.nu for x in found] == pytest.approx(r, abs=1e-13)
    # the monomial coefficients are rounded, so numpy.roots agrees to their conditioning only
    assert [x.nu for x in found] == pytest.approx(sorted(np.roots(scale * np.poly(r)).real), abs=1e-8)
    for x in found:
        assert x.slope == pytest.approx(fp(x.nu), rel=1e-12)
        assert np.sign(x.slope) == np.sign(fp(x.nu))


@settings(max_examples=100, deadline=None)
@given(a=st.floats(0.05, 0.9), gap=st.floats(1e-6, 1e-3))
def test_two_roots_in_one_cell_are_split_at_the_turning_point(a, gap):
    f, fp = cubic(a, a + gap, 5.0)  # the third root outside the branch
    found = bracket_roots(f, fp, 0.0, 1.0)
    assert [x.nu for x in found] == pytest.approx([a, a + gap], abs=1e-13)
    assert [x.slope > 0 for x in found] == [True, False]


def test_a_touching_root_is_double():
    f, fp = cubic(0.4, 0.4, 0.7)
    found = bracket_roots(f, fp, 0.0, 1.0)
    assert [(x.multiplicity, x.slope) for x in found] == [(2, 0.0), (1, fp(0.7))]
    assert found[0].nu == pytest.approx(0.4, abs=1e-12) and found[1].nu == pytest.approx(0.7, abs=1e-15)
    # p1 <= 0 near 0.4: a near miss (below the tolerance) is the same double root ...
    found = bracket_roots(lambda x: f(x) - 1e-16, fp, 0.0, 1.0)
    assert found[0].multiplicity == 2 and found[0].nu == pytest.approx(0.4, abs=1e-12)
    # ... a clear miss is no root at all ...
    assert [x.nu for x in bracket_roots(lambda x: f(x) - 1e-6, fp, 0.0, 1.0)] == pytest.approx([0.7], abs=1e-4)
    # ... and a crossing, however slight, two simple roots (here 3.7e-8 apart)
    found = bracket_roots(lambda x: f(x) + 1e-16, fp, 0.0, 1.0)
    assert [x.multiplicity for x in found] == [1, 1, 1]
    assert [x.nu for x in found[:2]] == pytest.approx(
        [0.4 - math.sqrt(1e-16 / 0.3), 0.4 + math.sqrt(1e-16 / 0.3)], abs=1e-12
    )


def test_roots_a_rounding_apart_merge_into_one_double_root():
    eps = 0.1 * MERGE_TOL
    f, fp = cubic(0.5 - eps, 0.5 + eps, 2.0)
    (root,) = bracket_roots(f, fp, 0.0, 1.0)
    assert root == Root(nu=pytest.approx(0.5, abs=1e-15), multiplicity=2, slope=0.0)


def test_exact_zero_at_a_sample():
    x = sample_points(0.0, 1.0)
    k = 217
    found = bracket_roots(lambda z: 2.0 * (z - x[k]), lambda z: np.full_like(np.asarray(z, float), 2.0), 0.0, 1.0)
    assert found == (Root(nu=float(x[k]), multiplicity=1, slope=2.0),)


def test_open_end_at_a_divergence():
    # 1/(1 - nu) - 3: infinite at the end, root at 2/3; a root nearer the end still found
    for target in (3.0, 1e9):

        def f(z, t=target):
            return 1.0 / (1.0 - z) - t

        def fp(z):
            return 1.0 / (1.0 - z) ** 2

        (root,) = bracket_roots(f, fp, 0.0, 1.0)
        assert root.nu == pytest.approx(1 - 1 / target, rel=1e-15, abs=1e-15) and root.slope > 0
    # the scales ignore the divergence
    s = BranchSamples.of(lambda z: 1.0 / (1.0 - z), lambda z: 1.0 / (1.0 - z) ** 2, 0.0, 1.0)
    assert s.p1[-1] > 1e11 and s.p1_scale < 300


def test_values_are_passed_through():
    f, fp = (lambda z, c, k: k * (z - c)), (lambda z, c, k: np.full_like(np.asarray(z, float), k))
    (root,) = bracket_roots(f, fp, 0.0, 1.0, values=(0.3, -2.0))
    assert root.nu == pytest.approx(0.3, abs=1e-15) and root.slope == -2.0


def test_sampling_is_shared_and_read_only():
    x = sample_points(0.2, 0.7)
    assert x is sample_points(0.2, 0.7) and not x.flags.writeable
    assert 0.2 < x[0] < 0.2 + 1e-11 and 0.7 - 1e-11 < x[-1] < 0.7 and np.all(np.diff(x) > 0)


def test_newton_polish_never_leaves_its_bounds():
    f, fp = cubic(0.2, 0.5, 0.8)
    assert newton_polish(f, fp, 0.49, steps=30) == pytest.approx(0.5, abs=1e-15)
    # a step that would jump past the bound is refused
    assert newton_polish(f, fp, 0.34, lower=0.3, upper=0.36) == 0.34


def test_polynomial_roots_are_exact_with_multiplicities():
    x = symbols.nu
    poly = sp.Poly((x - sp.Rational(1, 2)) ** 2 * (x - sp.Rational(3, 4)) * (x - 2), x, domain="QQ")
    found = polynomial_roots(poly, 0.0, 1.0)
    assert [(r.nu, r.multiplicity) for r in found] == [(0.5, 2), (0.75, 1)]
    assert found[0].slope == 0.0 and found[1].slope == pytest.approx(float((0.25**2) * (0.75 - 2)), rel=1e-15)
    with pytest.raises(granosc.AnalysisError, match="vanishes identically"):
        polynomial_roots(sp.Poly(0, x, domain="QQ"), 0.0, 1.0)


# -- one branch index, one compile layer ----------------------------------------------------------


def test_branch_index_edges_belong_to_the_branch_above():
    index = BranchIndex((0.3, 0.6))
    points = [-1.0, 0.0, 0.2999999, 0.3, 0.45, 0.6, 0.9, 2.0, math.nan]
    assert [index.of(p) for p in points] == [0, 0, 0, 1, 1, 2, 2, 2, 2]
    assert index.of_array(np.array(points)).tolist() == [index.of(p) for p in points]


def test_the_scalar_path_is_the_array_path_with_one_point():
    model = granosc.scenario_model("fig6").model
    cm = compiled(model)
    nu_star = cm.index.edges[0]
    for x in (0.55, 0.6, nu_star, nu_star + 1e-4, 0.7):
        assert cm.p1(x) == cm.p1_array(np.array([x]))[0]
        assert cm.dp1(x) == cm.dp1_array(np.array([x]))[0]
        assert cm.branch_index(x) == cm.index.of_array(np.array([x]))[0]
    assert cm.nu0 == float(model.nu0) and cm.inertia == float(model.inertia) and cm.free == ()


def test_free_values_are_the_last_arguments():
    model = granosc.scenario_model("fig6").model
    K = sp.Symbol("K_free", real=True)
    free = compile_model(model.with_parameter("linear_contact.K", K), free=(K,))
    for k in (300.0, 3000.0):
        fixed = compiled(model.with_parameter("linear_contact.K", k))
        xs = np.array([0.58, 0.6, 0.6007, 0.62])
        np.testing.assert_allclose(free.p1_array(xs, k), fixed.p1_array(xs), rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(free.dp1_array(xs, k), fixed.dp1_array(xs), rtol=1e-9)
        assert free.potential(0.62, k) == pytest.approx(fixed.potential(0.62), rel=1e-9)
        assert free.inertia_of(k) == fixed.inertia and free.nu0_of(k) == fixed.nu0
        # dp1/dK of the chain branch, compiled on first use, against a difference quotient
        b = free.branches[1]
        h = 1e-3 * k
        assert b.derivative(0, 1)(0.62, k) == pytest.approx((b.p1(0.62, k + h) - b.p1(0.62, k - h)) / (2 * h), rel=1e-8)


def test_lambdify_is_called_in_the_compile_layer_only():
    callers = sorted(
        str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py") if "lambdify(" in p.read_text(encoding="utf-8")
    )
    assert callers == ["numeric/compile.py"]


# -- both analyses share the finder ------------------------------------------------------------------


def test_model_and_parametric_equilibria_agree(layer, fig6_cubic):
    model = granosc.Model(fig6_cubic + granosc.law("kinetic_random"), layer)  # not a polynomial
    analysis = model.equilibria()
    pm = ParametricModel(model, ["nu0"])
    points = pm.equilibria((ROOTS[1],))
    assert all(isinstance(e, EquilibriumPoint) for e in points)
    assert [(e.nu, e.kind, e.slope) for e in points] == [(e.nu, e.kind, e.slope) for e in analysis.equilibria]
    nu, kind, slope = points[0]  # unpacks like the tuples it replaced
    assert (nu, kind, slope) == (points[0].nu, points[0].kind, points[0].slope)
    found = model_roots(compiled(model), physical=(0.0, 1.0))
    assert [r.nu for r in found.roots] == [e.nu for e in analysis.equilibria]


def test_a_spurious_minimum_near_a_divergence_is_no_equilibrium(layer, fig6_cubic):
    # Carnahan-Starling diverges at nu = 1: |p1| there once set the scale of the
    # touching-root test, so a local minimum of |p1| at 35 kPa passed for a fold
    model = granosc.Model(granosc.law("carnahan_starling") + fig6_cubic, layer.replace(nu0=0.3))
    cm = compiled(model)
    for e in model.equilibria().equilibria:
        assert abs(cm.p1(e.nu)) < 1e-6
    assert [e.kind for e in model.equilibria().equilibria] == ["centre"]


def test_fold_refinement_returns_a_named_pair():
    fig4 = granosc.scenario_model("fig4").model
    _nu_max, nu_min = (float(fig4.laws[0].values[k]) for k in ("nu_max", "nu_min"))
    pm = ParametricModel(fig4, ["nu0"])
    fold = pm.fold(nu_min + 1e-3, 0.578)
    assert isinstance(fold, FoldPoint) and fold.nu == pytest.approx(nu_min, abs=1e-10)
    nu, value = fold
    assert (nu, value) == (fold.nu, fold.value) and 0.57 < value < 0.58


def test_a_root_just_past_an_edge_where_p1_is_not_zero_is_kept():
    # stiff chains (K = 2e5 N/m) past nu_star = 0.6 on a vdW law: p1 at the onset
    # is -3.5e-3 Pa, the chain slope 3.7e8 Pa, so the centre is 9.4e-12 past the
    # onset: within EDGE_TOL of the edge, yet not the edge's (p1 is not zero there)
    import mpmath

    from granosc.testing import registered

    from .vdw import plugin, vdw_spec

    with registered(plugin(vdw_spec("vdw_edge"), module="test_plugin_root_edge"), "root_edge"):
        laws = granosc.law("vdw_edge", a=5.0, b=0.9) + granosc.law("linear_contact", K=2e5, nu_star=0.6)
        model = granosc.Model(
            laws,
            granosc.Layer(d=0.4e-3, rho_s=2500.0, g=9.81, phi=math.radians(17.5), H0=0.016, T0=1.92308e-5, nu0=0.55),
        )
        analysis = model.equilibria(symbolic=False)
    chain = model.branches[-1]
    f = sp.lambdify(granosc.symbols.nu, chain.p1_exact, modules="mpmath")
    mpmath.mp.dps = 40
    exact = mpmath.findroot(f, mpmath.mpf("0.6000000000094"))
    centre = [e for e in analysis.equilibria if e.kind == "centre"]
    assert len(centre) == 1 and centre[0].branch == "vdw_edge+linear_contact"
    assert 0 < centre[0].nu - 0.6 < 1e-10
    assert centre[0].nu == pytest.approx(float(exact), abs=1e-15)
    assert not analysis.of_kind("boundary")  # p1 does not vanish at the onset itself
