"""The collisional cubic: constructions, equilibria and linear stability."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import granosc
from granosc import symbols
from granosc.numeric.compile import compiled

from .conftest import C1, D, G, H0, PHI, RHO, ROOTS


def T0_of_fig6():
    return granosc.relation("jenkins_berzi_temperature").evaluate(phi=PHI, H0=H0, g=G)


def test_fig6_equilibria_and_closed_form_frequencies(fig6_cubic, layer):
    analysis = granosc.Model(fig6_cubic, layer).equilibria()
    kinds = [(round(e.nu, 12), e.kind) for e in analysis.equilibria]
    assert kinds == [(0.566, "centre"), (0.6, "saddle"), (0.667, "centre")]
    a, b, c = ROOTS
    T0 = T0_of_fig6()
    closed = {
        a: T0 * C1 * (a - b) * (a - c) / H0**2,
        b: T0 * C1 * (b - a) * (b - c) / H0**2,
        c: T0 * C1 * (c - a) * (c - b) / H0**2,
    }
    for e in analysis.equilibria:
        assert e.omega_squared == pytest.approx(closed[round(e.nu, 12)], rel=1e-10)
        if e.kind == "centre":
            assert e.omega == pytest.approx(math.sqrt(closed[round(e.nu, 12)]), rel=1e-10)
            assert e.frequency_hz == pytest.approx(e.omega / (2 * math.pi), rel=1e-14)
            assert e.frequency_reduced == pytest.approx(e.frequency_hz * math.sqrt(D / G), rel=1e-14)
            assert e.eigenvalues[0] == pytest.approx(1j * e.omega)
        else:
            rate = math.sqrt(-closed[b])
            assert sorted(x.real for x in e.eigenvalues) == pytest.approx([-rate, rate], rel=1e-10)
            assert e.growth_rate == pytest.approx(rate, rel=1e-10)
    # the steady state is the unstable root: nu1 = 0 there exactly
    assert analysis.nearest(0.6).nu1 == 0.0


def test_rho_s_cancels_from_the_oscillator(fig6_cubic, layer):
    w1 = granosc.Model(fig6_cubic, layer).equilibria().centres[0].omega
    w2 = granosc.Model(fig6_cubic, layer.replace(rho_s=7800.0)).equilibria().centres[0].omega
    assert w1 == pytest.approx(w2, rel=1e-12)


def test_slopes_construction_reproduces_the_roots(layer):
    a, b, c = ROOTS
    s_a, s_c = C1 * (b - a) * (c - a), C1 * (c - a) * (c - b)
    law = granosc.law("cubic", nu_a=a, nu_c=c, s_a=s_a, s_c=s_c)
    assert law.construction.name == "slopes"
    assert float(law.derived["nu_b"]) == pytest.approx(b, rel=1e-12)
    assert float(law.derived["C1"]) == pytest.approx(C1, rel=1e-12)
    roots = [e.nu for e in granosc.Model(law, layer).equilibria().equilibria]
    assert roots == pytest.approx([a, b, c], abs=1e-12)
    # and its slopes of p/(rho_s T0) at the outer roots are the ones given
    p = law.pressure / (symbols.rho_s * symbols.T0)
    assert float(sp.diff(p, symbols.nu).subs(symbols.nu, a)) == pytest.approx(s_a, rel=1e-12)
    assert float(sp.diff(p, symbols.nu).subs(symbols.nu, c)) == pytest.approx(s_c, rel=1e-12)


def test_slopes_formulas_are_the_physics_md_ones():
    law = granosc.law("cubic", symbolic=True, construction="slopes")
    nu_a, nu_c, s_a, s_c = (law.values[k] for k in ("nu_a", "nu_c", "s_a", "s_c"))
    nu_b = (s_a * nu_c + s_c * nu_a) / (s_a + s_c)
    assert sp.simplify(law.derived["nu_b"] - nu_b) == 0
    assert sp.simplify(law.derived["C1"] - s_a / ((nu_a - nu_b) * (nu_a - nu_c))) == 0


def test_spinodal_construction_levels_and_folds(layer):
    nu_max, nu_min = 0.598, 0.64
    law = granosc.law("cubic", construction="spinodals", nu_max=nu_max, nu_min=nu_min, C1=C1)
    slope = sp.diff(law.pressure, symbols.nu)
    for x in (nu_max, nu_min):
        assert abs(float(slope.subs({symbols.nu: x, symbols.rho_s: 1, symbols.T0: 1}))) < 1e-6 * C1
    # below the local maximum: nu0 is the random-branch centre, three equilibria
    low = granosc.Model(law, layer.replace(nu0=0.580)).equilibria()
    assert [e.kind for e in low.equilibria] == ["centre", "saddle", "centre"]
    assert low.equilibria[0].nu == pytest.approx(0.580, abs=1e-12)
    # past the local maximum the steady state is the unstable root
    high = granosc.Model(law, layer.replace(nu0=0.605)).equilibria()
    assert [e.kind for e in high.equilibria] == ["centre", "saddle", "centre"]
    assert high.equilibria[1].nu == pytest.approx(0.605, abs=1e-12)
    # beyond the level of the local maximum only one equilibrium remains
    beyond = granosc.Model(law, layer.replace(nu0=0.68)).equilibria()
    assert [e.kind for e in beyond.equilibria] == ["centre"]


def test_spinodal_fold_is_degenerate(layer):
    law = granosc.law("cubic", construction="spinodals", nu_max=0.5, nu_min=0.75, C1=64.0)
    # nu0 = 0.5 exactly at the local maximum: a double root there (fold)
    analysis = granosc.Model(law, layer.replace(nu0=0.5)).equilibria()
    kinds = {round(e.nu, 9): e.kind for e in analysis.equilibria}
    assert kinds[0.5] == "degenerate"
    fold = analysis.nearest(0.5)
    assert fold.multiplicity == 2 and fold.eigenvalues == (0.0, 0.0)
    # the third root of nu^3 - 1.875 nu^2 + 1.125 nu = 0.3125 - ... is at 0.875
    assert analysis.nearest(0.9).nu == pytest.approx(0.875, abs=1e-12)
    assert analysis.nearest(0.9).kind == "centre"


def test_symbolic_cubic_stability():
    law = granosc.law("cubic", symbolic=True)
    nu_a, nu_b, nu_c, c1 = (law.values[k] for k in ("nu_a", "nu_b", "nu_c", "C1"))
    model = granosc.Model(law, granosc.Layer.symbolic(nu0=nu_a))
    analysis = model.equilibria()
    assert analysis.mode == "symbolic"
    by_root = {e.nu: e for e in analysis.equilibria}
    assert set(by_root) == {nu_a, nu_b, nu_c}
    expected = symbols.T0 * c1 * (nu_a - nu_b) * (nu_a - nu_c) / symbols.H0**2
    assert sp.simplify(by_root[nu_a].omega_squared - expected) == 0
    assert by_root[nu_a].kind == "centre"
    assert by_root[nu_b].kind == "saddle"
    assert by_root[nu_c].kind == "centre"
    assert sp.simplify(by_root[nu_a].omega ** 2 - expected) == 0
    # LaTeX for notebooks
    assert "nu" in analysis._repr_latex_() and "<table>" in analysis._repr_html_()


def test_symbolic_jacobian_matches_paper_form():
    law = granosc.law("cubic", symbolic=True)
    model = granosc.Model(law, granosc.Layer.symbolic())
    J = model.jacobian
    assert J[0, 0] == 0 and J[0, 1] == 1 and J[1, 1] == 0
    p1_prime = sp.diff(model.p1, symbols.nu).xreplace({symbols.nu: symbols.nu0 + symbols.nu1})
    assert sp.simplify(J[1, 0] + p1_prime / (symbols.rho_s * symbols.H0**2)) == 0


def test_cubic_parameter_errors():
    with pytest.raises(granosc.ParameterError, match="nu_a < nu_b < nu_c"):
        granosc.law("cubic", nu_a=0.6, nu_b=0.566, nu_c=0.667, C1=1e7)
    with pytest.raises(granosc.ParameterError, match="C1"):
        granosc.law("cubic", nu_a=0.566, nu_b=0.6, nu_c=0.667, C1=-1.0)
    with pytest.raises(granosc.ParameterError, match="C1 is required"):
        granosc.law("cubic", nu_a=0.566, nu_b=0.6, nu_c=0.667)
    with pytest.raises(granosc.ParameterError, match="nu_c"):
        granosc.law("cubic", nu_a=0.566, nu_b=0.6, nu_c=1.2, C1=1e7)
    with pytest.raises(granosc.ParameterError, match="no construction takes"):
        granosc.law("cubic", nu_a=0.5, s_a=1.0, nu_max=0.6)
    with pytest.raises(granosc.UnknownNameError, match="construction"):
        granosc.law("cubic", construction="bogus", nu_a=0.5)
    with pytest.raises(granosc.UnknownNameError, match="did you mean 'cubic'"):
        granosc.law("cubik")


# -- property tests over random valid cubics ---------------------------------------------

roots_strategy = st.tuples(
    st.floats(0.05, 0.85),
    st.floats(0.01, 0.2),
    st.floats(0.01, 0.2),
    st.floats(1e5, 1e8),
    st.integers(0, 2),
)


def _cubic_model(params):
    a, gap1, gap2, c1, at = params
    b, c = a + gap1, a + gap1 + gap2
    assume(c < 0.99)
    law = granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=c1)
    layer = granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=(a, b, c)[at])
    return granosc.Model(law, layer), (a, b, c, c1)


@settings(max_examples=40, deadline=None)
@given(roots_strategy)
def test_random_cubics_classified(params):
    model, (a, b, c, _c1) = _cubic_model(params)
    analysis = model.equilibria()
    assert [e.kind for e in analysis.equilibria] == ["centre", "saddle", "centre"]
    assert [e.nu for e in analysis.equilibria] == pytest.approx([a, b, c], rel=1e-9, abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(roots_strategy, st.floats(-0.04, 0.04), st.floats(-5.0, 5.0))
def test_random_cubics_jacobian_matches_finite_differences(params, nu1, w):
    model, (_a, _b, _c, _c1) = _cubic_model(params)
    cm = compiled(model)
    y = np.array([nu1, w])
    J_sym = np.array(model.jacobian.subs({symbols.nu1: nu1, symbols.w: w}).evalf(), dtype=float)
    h = 1e-7
    J_fd = np.column_stack([(cm.rhs(0, y + h * e) - cm.rhs(0, y - h * e)) / (2 * h) for e in np.eye(2)])
    scale = max(1.0, np.max(np.abs(J_sym)))
    assert np.allclose(J_sym, J_fd, rtol=1e-6, atol=1e-6 * scale)
    assert np.allclose(cm.jacobian(0, y), J_sym, rtol=1e-9, atol=1e-9 * scale)


@settings(max_examples=15, deadline=None)
@given(roots_strategy)
def test_random_cubics_symbolic_equals_numeric(params):
    model, (_a, _b, _c, _c1) = _cubic_model(params)
    numeric = model.equilibria(symbolic=False)
    symbolic = model.equilibria(symbolic=True)
    assert symbolic.mode == "symbolic" and numeric.mode == "numeric"
    sym = sorted(symbolic.equilibria, key=lambda e: float(e.nu))
    assert len(sym) == len(numeric.equilibria) == 3
    for s_eq, n_eq in zip(sym, numeric.equilibria, strict=True):
        assert float(s_eq.nu) == pytest.approx(n_eq.nu, rel=1e-10)
        assert s_eq.kind == n_eq.kind
        assert float(s_eq.omega_squared) == pytest.approx(n_eq.omega_squared, rel=1e-8)


@settings(max_examples=15, deadline=None)
@given(roots_strategy)
def test_random_cubics_symbolic_parameters_substituted_equal_numeric(params):
    model, (a, b, c, c1) = _cubic_model(params)
    law = granosc.law("cubic", symbolic=True)
    sym_model = granosc.Model(law, granosc.Layer.symbolic(nu0=law.values["nu_b"]))
    values = {
        law.values["nu_a"]: a,
        law.values["nu_b"]: b,
        law.values["nu_c"]: c,
        law.values["C1"]: c1,
        symbols.T0: float(model.constant("T0")),
        symbols.H0: H0,
        symbols.rho_s: RHO,
    }
    numeric = {round(e.nu, 9): e for e in model.equilibria().equilibria}
    for e in sym_model.equilibria().equilibria:
        nu = float(e.nu.subs(values))
        match = numeric[round(nu, 9)]
        assert float(e.omega_squared.subs(values)) == pytest.approx(match.omega_squared, rel=1e-9)
        assert e.kind == match.kind
