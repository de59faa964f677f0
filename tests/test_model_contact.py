"""Model composition, potential and energy, layer quantities, and the chain laws."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import symbols
from granosc.numeric.compile import compiled

from .conftest import D, G, H0, PHI, RHO, ROOTS


def mg_over_d():
    m = RHO * math.pi * D**3 / 6
    return m * G / D


def chain_slope(K, nu0=0.6):
    return 3 * math.sqrt(2) * nu0 * K / (math.pi * D)


@pytest.fixture
def fig6_model(fig6_cubic, layer):
    _a, b, _c = ROOTS
    nu_max = 0.5813295882513686
    chain = granosc.law("linear_contact", K=2e5 * mg_over_d(), nu_star=b + 0.05 * (b - nu_max))
    return granosc.Model(fig6_cubic + chain, layer)


def test_p1_is_sum_minus_steady_value(fig6_model):
    m = fig6_model
    cm = compiled(m)
    for x in (0.55, 0.5995, 0.6005, 0.62, 0.7):
        total = sum(float(t.piecewise().subs(symbols.nu, x)) for t in m.terms)
        steady = sum(float(t.piecewise().subs(symbols.nu, 0.6)) for t in m.terms)
        assert cm.p1(x) == pytest.approx(total - steady, rel=1e-10, abs=1e-9)
    assert cm.p1(0.6) == 0.0


def test_contact_branch_centre_and_edge(fig6_model):
    m = fig6_model
    nu_star = float(m.laws[1].values["nu_star"])
    analysis = m.equilibria()
    # the edge is reported, continuous (the chain starts at zero force)
    assert len(analysis.edges) == 1
    edge = analysis.edges[0]
    assert edge.nu == pytest.approx(nu_star) and edge.law == "linear_contact" and edge.side == "lower"
    assert edge.continuous
    # the new centre sits just past nu_star on the contact branch
    contact = [e for e in analysis.equilibria if e.branch == "cubic+linear_contact"]
    assert len(contact) == 1 and contact[0].kind == "centre"
    nu_c = contact[0].nu
    assert nu_star < nu_c < nu_star + 1e-3
    cm = compiled(m)
    assert abs(cm.p1(nu_c)) < 1e-9 * chain_slope(2e5 * mg_over_d()) * 1e-3
    slope = cm.dp1(nu_c)
    assert contact[0].omega == pytest.approx(math.sqrt(slope / (RHO * H0**2)), rel=1e-9)
    # nu_c = 0.667 of the cubic is off its branch (chains are active there): not reported
    assert all(e.nu < nu_star or e.branch == "cubic+linear_contact" for e in analysis.equilibria)
    assert not any(abs(e.nu - 0.667) < 1e-3 for e in analysis.equilibria)
    # every equilibrium lies on the branch it names
    for e in analysis.equilibria:
        br = next(b for b in analysis.branches if "+".join(b["laws"]) == e.branch)
        assert br["lower"] <= e.nu < br["upper"]


def test_chain_root_reported_only_inside_its_domain(fig6_cubic, layer):
    # with chains past nu_c, the cubic's nu_c stays, and the contact branch adds nothing below nu_star
    chain = granosc.law("linear_contact", K=2e5 * mg_over_d(), nu_star=0.7)
    analysis = granosc.Model(fig6_cubic + chain, layer).equilibria()
    assert [round(e.nu, 9) for e in analysis.equilibria] == [0.566, 0.6, 0.667]
    assert all(e.branch == "cubic" for e in analysis.equilibria)


def test_boundary_equilibrium_at_kink(fig6_cubic, layer):
    # chains starting exactly at the unstable root: p1 = 0 on the edge, slopes differ
    chain = granosc.law("linear_contact", K=2e5 * mg_over_d(), nu_star=0.600)
    analysis = granosc.Model(fig6_cubic + chain, layer).equilibria()
    at = analysis.nearest(0.6)
    assert at.kind == "boundary" and at.nu == 0.6
    assert "linear_contact lower edge" in at.edge
    below, above = at.one_sided["below"]["slope"], at.one_sided["above"]["slope"]
    assert below < 0 < above  # saddle-like below, stiff chain above
    assert above - below == pytest.approx(chain_slope(2e5 * mg_over_d()), rel=1e-9)
    assert at.stable is False
    assert at.to_dict()["kind"] == "boundary"


def test_jump_at_an_edge_is_a_boundary_equilibrium(layer):
    # a law that switches on with a finite pressure: p1 jumps through zero at the edge
    spec = granosc.LawSpec(
        name="step_test",
        summary="constant pressure past nu_s (test only)",
        parameters=(
            granosc.Parameter("P", "Pa", "step", lower=0.0),
            granosc.Parameter("nu_s", "1", "edge", lower=0, upper=1),
        ),
        pressure=lambda P, nu_s: P + 0 * symbols.nu,
        domain=lambda P, nu_s: granosc.Domain(lower=nu_s),
    )
    slope = granosc.LawSpec(
        name="slope_test",
        summary="linear (test only)",
        parameters=(granosc.Parameter("k", "Pa", "slope", lower=0.0),),
        pressure=lambda k: -k * (symbols.nu - 0.7),
    )
    model = granosc.Model([slope.make(k=1.0), spec.make(P=1.0, nu_s=0.65)], layer.replace(nu0=0.9))
    analysis = model.equilibria()
    # p1 = -(nu - 0.7) + [nu >= 0.65] - 0.8: -0.75 just below 0.65, +0.25 just above
    kinds = [(round(e.nu, 9), e.kind) for e in analysis.equilibria]
    assert (0.65, "boundary") in kinds
    edge = analysis.edges[0]
    assert not edge.continuous
    assert edge.p1_below == pytest.approx(-0.75) and edge.p1_above == pytest.approx(0.25)
    assert analysis.nearest(0.9).kind == "saddle"


def test_potential_derivative_is_p1(fig6_model):
    m = fig6_model
    cm = compiled(m)
    assert cm.potential(0.6) == pytest.approx(0.0, abs=1e-12)
    for x in (0.57, 0.5999, 0.6009, 0.60095, 0.61, 0.66):
        h = 1e-7
        dU = (cm.potential(x + h) - cm.potential(x - h)) / (2 * h)
        assert dU == pytest.approx(cm.p1(x) / cm.inertia, rel=1e-5, abs=1e-6)


def test_potential_continuous_across_chain_edge(fig6_model):
    cm = compiled(fig6_model)
    nu_star = float(fig6_model.laws[1].values["nu_star"])
    eps = 1e-12
    assert cm.potential(nu_star - eps) == pytest.approx(cm.potential(nu_star + eps), abs=1e-9)


def test_energy_expression(fig6_cubic, layer):
    m = granosc.Model(fig6_cubic, layer)
    E = m.energy()
    assert sp.simplify(sp.diff(E, symbols.w) - symbols.w) == 0
    # dE/dnu1 = -nu1'' = p1/(rho_s H0^2): energy is conserved along orbits
    dEdnu1 = sp.lambdify(symbols.nu1, sp.diff(E, symbols.nu1))
    force = sp.lambdify(symbols.nu1, -m.rhs[1])
    for x in np.linspace(-0.05, 0.08, 14):
        assert dEdnu1(x) == pytest.approx(force(x), rel=1e-9, abs=1e-9 * abs(force(0.05)))


def test_symbolic_potential_of_cubic():
    law = granosc.law("cubic", symbolic=True)
    nu_a = law.values["nu_a"]
    m = granosc.Model(law, granosc.Layer.symbolic(nu0=nu_a))
    assert sp.simplify(sp.diff(m.potential, symbols.nu) - m.p1 / (symbols.rho_s * symbols.H0**2)) == 0
    assert sp.simplify(m.potential.subs(symbols.nu, nu_a)) == 0


def test_hertz_chain_stiffness_from_relations(fig6_cubic, layer):
    law = granosc.law("hertz_chain", G=30e9, psi=0.2, k=4.0, nu_star=0.6009)
    m = granosc.Model(fig6_cubic + law, layer)
    assert m.provenance["p0"] == "hydrostatic_pressure"
    p0 = 0.5 * H0 * RHO * 0.6 * G * math.cos(PHI)
    assert float(m.constant("p0")) == pytest.approx(p0, rel=1e-12)
    K = granosc.relation("hertz_stiffness").evaluate(G=30e9, psi=0.2, d=D, p0=p0, k=4.0, nu0=0.6)
    assert float(m.substitute(law.derived["K"])) == pytest.approx(K, rel=1e-12)
    term = m.terms[1]
    assert float(sp.diff(term.pressure, symbols.nu)) == pytest.approx(chain_slope(K), rel=1e-12)
    # p0 given overrides the relation
    m2 = granosc.Model(fig6_cubic + law, layer.replace(p0=50.0))
    assert m2.provenance["p0"] == "given" and float(m2.constant("p0")) == 50.0


@settings(max_examples=30, deadline=None)
@given(delta=st.floats(1e-5, 1e-2), Gm=st.floats(1e8, 1e11), psi=st.floats(0.0, 0.45))
def test_hertz_nonlinear_tangent_is_hertz_stiffness(delta, Gm, psi):
    # d(sigma)/d(nu) of the 3/2-power chain equals the linear chain with the
    # Hertz tangent stiffness K = (9M/d)(6 delta/d)^(1/2) at the same deflection
    law = granosc.law("hertz_nonlinear", G=Gm, psi=psi, nu_star=0.6)
    expr = law.pressure.xreplace({symbols.nu0: 0.6, symbols.d: D})
    slope = float(sp.diff(expr, symbols.nu).subs(symbols.nu, 0.6 + delta))
    M = 2 / (9 * math.sqrt(3)) * Gm * D**2 / (1 - psi)
    K = 9 * M / D * math.sqrt(6 * delta)
    assert slope == pytest.approx(chain_slope(K), rel=1e-10)


def test_T0_from_relation_or_given(fig6_cubic, layer):
    m = granosc.Model(fig6_cubic, layer)
    assert m.provenance["T0"] == "jenkins_berzi_temperature"
    assert float(m.constant("T0")) == pytest.approx(1.92308e-5, rel=5e-6)
    m2 = granosc.Model(fig6_cubic, layer.replace(T0=2e-5))
    assert m2.provenance["T0"] == "given" and float(m2.constant("T0")) == 2e-5
    # e changes T0 through the relation
    m3 = granosc.Model(fig6_cubic, layer.replace(e=0.7))
    assert float(m3.constant("T0")) != float(m.constant("T0"))


def test_missing_quantities_named(fig6_cubic):
    no_phi = granosc.Layer(d=D, rho_s=RHO, g=G, H0=H0, nu0=0.6)
    with pytest.raises(granosc.ParameterError, match="phi"):
        granosc.Model(fig6_cubic, no_phi)
    # giving T0 makes phi unnecessary
    assert granosc.Model(fig6_cubic, no_phi.replace(T0=2e-5)).equilibria().centres
    no_d = granosc.Layer(rho_s=RHO, g=G, H0=H0, nu0=0.6, T0=2e-5)
    chain = granosc.law("linear_contact", K=400.0, nu_star=0.601)
    with pytest.raises(granosc.ParameterError, match="grain diameter"):
        granosc.Model(fig6_cubic + chain, no_d)
    with pytest.raises(granosc.UnknownNameError, match="restitution"):
        granosc.Model(fig6_cubic, granosc.Layer(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0, nu0=0.6, restitution=0.5))


def test_layer_validation():
    with pytest.raises(granosc.ParameterError, match="nu0"):
        granosc.Layer(nu0=1.5)
    with pytest.raises(granosc.ParameterError, match="phi"):
        granosc.Layer(phi="95 deg")
    assert float(granosc.Layer(phi="90 deg" if False else "17.5 deg").get("phi")) == pytest.approx(PHI)


def test_model_needs_laws(layer):
    with pytest.raises(granosc.ParameterError, match="at least one law"):
        granosc.Model([], layer)
    with pytest.raises(granosc.ParameterError, match="made of laws"):
        granosc.Model(["cubic"], layer)


def test_duplicate_labels_are_numbered(layer, fig6_cubic):
    c1 = granosc.law("linear_contact", K=400.0, nu_star=0.61)
    c2 = granosc.law("linear_contact", K=800.0, nu_star=0.62)
    m = granosc.Model(fig6_cubic + c1 + c2, layer)
    assert [law.label for law in m.laws] == ["cubic", "linear_contact", "linear_contact_2"]
    assert [b["laws"] for b in m.equilibria().branches][-1] == ["cubic", "linear_contact", "linear_contact_2"]


def test_symbolic_edges_need_the_symbolic_analysis(fig6_cubic, layer):
    chain = granosc.law("linear_contact", K=400.0, nu_star=sp.Symbol("nu_star", positive=True))
    m = granosc.Model(fig6_cubic + chain, layer)
    with pytest.raises(granosc.AnalysisError, match="nu_star"):
        m.equilibria(symbolic=False)  # numbers need every edge as a number
    # the symbolic analysis states where each root holds (tests/test_moving_edges.py)
    assert all(e.holds is not None for e in m.equilibria().equilibria)


def test_results_are_json_ready(fig6_model):
    import json

    data = fig6_model.equilibria().to_dict()
    text = json.dumps(data, allow_nan=False)
    back = json.loads(text)
    assert {"nu", "kind", "eigenvalues", "omega", "frequency_hz"} <= set(back["equilibria"][0])
    assert back["model"]["layer"]["T0"]["source"] == "jenkins_berzi_temperature"


def test_numeric_cache_is_tied_to_the_model(fig6_cubic, layer):
    m1 = granosc.Model(fig6_cubic, layer)
    m2 = m1.with_layer(nu0=0.566)
    assert compiled(m1) is compiled(m1)
    assert compiled(m1) is not compiled(m2)
    assert compiled(m1).p1(0.6) == 0.0 and compiled(m2).p1(0.566) == 0.0


def test_law_taken_as_written_is_not_subtracted(fig6_cubic, layer):
    # paper eq. 11 read literally with chains already active at nu0: nu0 is no longer an equilibrium
    nu_star = 0.599066
    as_written = granosc.law("linear_contact", K=2e5 * mg_over_d(), nu_star=nu_star, subtract_steady=False)
    measured = granosc.law("linear_contact", K=2e5 * mg_over_d(), nu_star=nu_star)
    m_written = granosc.Model(fig6_cubic + as_written, layer)
    m_measured = granosc.Model(fig6_cubic + measured, layer)
    cw, cm_ = compiled(m_written), compiled(m_measured)
    offset = chain_slope(2e5 * mg_over_d()) * (0.6 - nu_star)
    assert cw.p1(0.6) == pytest.approx(offset, rel=1e-9)
    assert cm_.p1(0.6) == pytest.approx(0.0, abs=1e-9 * offset)
    for x in (0.57, 0.5995, 0.61):
        assert cw.p1(x) - cm_.p1(x) == pytest.approx(offset, rel=1e-9)
    assert all(abs(e.nu - 0.6) > 1e-6 for e in m_written.equilibria().equilibria)
    # the potential still vanishes at nu0 and has p1/(rho_s H0^2) as its slope
    assert cw.potential(0.6) == pytest.approx(0.0, abs=1e-12)
    h = 1e-7
    assert (cw.potential(0.605 + h) - cw.potential(0.605 - h)) / (2 * h) == pytest.approx(
        cw.p1(0.605) / cw.inertia, rel=1e-6
    )
