"""Domains that depend on parameters, swept and bifurcated (issue 8, item 3).

A law whose edge moves with a quantity (the chain onset ``nu_star`` of
``linear_contact``, the excluded-volume edge ``1/b`` of a van der Waals law
undefined past it) can be varied in sweeps and bifurcation diagrams: the
compiled model evaluates the edges from the values at each point.  Every
result must equal the analysis of the concrete model at the same values.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.bifurcation import bifurcation
from granosc.analysis.orbits import orbit
from granosc.analysis.parametric import ParametricModel
from granosc.analysis.sweep import sweep
from granosc.symbols import nu
from granosc.testing import registered

from .vdw import plugin, vdw_spec

D, RHO, G, H0, T0_VALUE = 0.4e-3, 2500.0, 9.81, 0.016, 1.92308e-5
VDW_CAPPED = vdw_spec("vdw_moving", capped=True)


def _plugin():
    return plugin(VDW_CAPPED, module="test_plugin_moving_edges")


@pytest.fixture(scope="module")
def vdw():
    with registered(_plugin(), "moving_edges"):
        yield granosc.Model(
            granosc.law("vdw_moving", a=5.0, b=1.2),
            granosc.Layer(d=D, rho_s=RHO, g=G, phi=math.radians(17.5), H0=H0, nu0=0.6, T0=T0_VALUE),
        )


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6").model


def concrete_equilibria(model, name, value):
    return [(float(e.nu), str(e.kind)) for e in model.with_parameter(name, value).equilibria(symbolic=False).equilibria]


def test_the_compiled_model_knows_the_edge_moves(fig6, vdw):
    assert ParametricModel(fig6, ["linear_contact.nu_star"]).moving_edges
    assert ParametricModel(vdw, ["vdw_moving.b"]).moving_edges
    assert not ParametricModel(fig6, ["linear_contact.K"]).moving_edges


def test_bifurcation_in_the_chain_onset_equals_the_concrete_models(fig6):
    values = np.linspace(0.5990, 0.6030, 41)
    result = bifurcation(fig6, "nu_star", values)
    for v, eqs in list(zip(values, result.equilibria, strict=True))[::4]:
        want = concrete_equilibria(fig6, "linear_contact.nu_star", float(v))
        got = [(e.nu, str(e.kind)) for e in eqs]
        assert [k for _, k in got] == [k for _, k in want], v
        assert [x for x, _ in got] == pytest.approx([x for x, _ in want], abs=1e-10), v
    # the chain-supported centre sits just past nu_star and follows it
    above = [eqs[-1].nu - v for v, eqs in zip(values, result.equilibria, strict=True) if v > 0.6005]
    assert all(0 < gap < 5e-6 for gap in above)


def test_bifurcation_in_the_edge_of_an_undefined_outside_law(vdw):
    values = np.linspace(1.0, 1.6, 61)  # the edge 1/b from 1.0 down to 0.625
    result = bifurcation(vdw, "b", values)
    for v, eqs in zip(values[::6], result.equilibria[::6], strict=True):
        want = concrete_equilibria(vdw, "vdw_moving.b", float(v))
        assert [str(e.kind) for e in eqs] == [k for _, k in want]
        assert [e.nu for e in eqs] == pytest.approx([x for x, _ in want], abs=1e-10)
        assert all(e.nu < 1 / v for e in eqs)  # nothing at or past the moving edge
    # at b = 1 the attraction makes a saddle below nu0; it is gone by b = 1.15
    assert [str(e.kind) for e in result.equilibria[0]] == ["saddle", "centre"]
    assert [str(e.kind) for e in result.equilibria[-1]] == ["centre"]


@settings(max_examples=12, deadline=None)
@given(b=st.floats(1.0, 1.6))
def test_any_edge_value_gives_the_concrete_equilibria(vdw, b):
    pm = ParametricModel(vdw, ["vdw_moving.b"])
    got = [(e.nu, str(e.kind)) for e in pm.equilibria((b,))]
    want = concrete_equilibria(vdw, "vdw_moving.b", b)
    assert [k for _, k in got] == [k for _, k in want]
    assert [x for x, _ in got] == pytest.approx([x for x, _ in want], abs=1e-10)
    assert pm.at((b,)).upper == pytest.approx(1 / b, rel=1e-15)


def test_sweep_in_the_chain_onset_equals_the_concrete_orbits(fig6):
    values = np.linspace(0.6002, 0.6015, 6)
    result = sweep(fig6, {"linear_contact.nu_star": values}, nu=0.6007)
    assert len(result.points) == 6
    for p in result.points:
        v = p.values["linear_contact.nu_star"]
        exact = orbit(fig6.with_parameter("linear_contact.nu_star", v), 0.6007, 0.0)
        assert p.kind == "periodic"
        assert p.frequency_hz == pytest.approx(exact.frequency_hz, rel=1e-9)
        assert p.amplitude == pytest.approx(exact.amplitude, rel=1e-9)
    # a start past nu_star has the chain's energy: it goes over the saddle nu_b = 0.6
    # into the cubic's well (slow, wide); a start short of nu_star stays above nu_b
    for p in result.points:
        if p.values["linear_contact.nu_star"] < 0.6007:
            assert p.nu_min < 0.6 and p.amplitude > 0.02 and p.frequency_hz < 10
        else:
            assert 0.6 < p.nu_min and p.amplitude < 1e-3 and p.frequency_hz > 10


def test_layouts_are_compiled_once_per_order_of_the_edges(fig6):
    pm = ParametricModel(fig6, ["linear_contact.nu_star"])
    for v in np.linspace(0.6005, 0.602, 30):
        pm.equilibria((float(v),))
    assert len(pm._layouts._cache) == 1  # nu_star stays between nu_b = 0.6 and 1
    pm.equilibria((0.595,))  # below nu_b = nu0: the chain acts at the steady state
    assert len(pm._layouts._cache) == 1  # the order of the edges is the same: nu0 is not an edge


def test_a_moving_pole_of_an_undeclared_law_is_refused_naming_the_quantity():
    # the pole 1/b of a law with no declared domain cannot follow b: one line,
    # naming b and the way out, with no internal symbol in it
    with registered(plugin(vdw_spec("vdw_free"), module="test_plugin_moving_pole"), "moving_pole"):
        model = granosc.Model(
            granosc.law("vdw_free", a=5.0, b=1.2),
            granosc.Layer(d=D, rho_s=RHO, g=G, phi=0.3, H0=H0, nu0=0.6, T0=T0_VALUE),
        )
        with pytest.raises(granosc.ParameterError) as exc:
            bifurcation(model, "b", np.linspace(1.0, 1.3, 5))
    msg = str(exc.value)
    assert "cannot vary vdw_free.b" in msg and "declare a domain" in msg
    assert "_lambda" not in msg and "\n" not in msg


# -- symbolic edges ------------------------------------------------------------------------


def test_conditional_branches_of_a_symbolic_chain_onset(fig6):
    model = granosc.Model(
        (fig6.laws[0], granosc.law("linear_contact", K=fig6.laws[1].values["K"], symbolic=True)), fig6.layer
    )
    assert model.has_symbolic_edges and not fig6.has_symbolic_edges
    nu_star = model.symbol("linear_contact.nu_star")
    pieces = {b.name: b for b in model.conditional_branches}
    assert set(pieces) == {"cubic", "cubic+linear_contact"}
    chain = pieces["cubic+linear_contact"]
    for onset, below in ((0.65, False), (0.75, True)):  # at nu = 0.7
        assert chain.holds_at(sp.Float(0.7)).subs(nu_star, onset) is sp.sympify(not below)
        assert pieces["cubic"].holds_at(sp.Float(0.7)).subs(nu_star, onset) is sp.sympify(below)
    assert chain.holds_at(sp.Float(1.2)) is sp.false  # outside 0 < nu < 1
    # each piece's formula, with nu_star put in, is the concrete model's branch
    concrete = fig6.with_parameter("linear_contact.nu_star", 0.6012)
    for b in concrete.branches:
        piece = pieces[b.name].p1.subs(nu_star, 0.6012)
        for x in (b.lower + 1e-4, 0.5 * (b.lower + b.upper)):
            assert float(piece.subs(nu, x)) == pytest.approx(float(b.p1.subs(nu, x)), rel=1e-12, abs=1e-9)


def test_conditional_branches_of_an_undefined_outside_law(vdw):
    model = granosc.Model(granosc.law("vdw_moving", a=5.0, symbolic=True), vdw.layer)
    (piece,) = model.conditional_branches
    b = model.symbol("vdw_moving.b")
    # nu = 1/2 is in the domain nu < 1/b for b < 2 only
    assert piece.holds_at(sp.Rational(1, 2)).subs(b, sp.Rational(6, 5)) is sp.true
    assert piece.holds_at(sp.Rational(1, 2)).subs(b, sp.Rational(5, 2)) is sp.false


def exact_layer():
    return granosc.Layer(
        d=sp.Rational(4, 10000),
        rho_s=2500,
        g=sp.Rational(981, 100),
        phi=sp.Rational(3, 10),
        H0=sp.Rational(16, 1000),
        nu0=sp.Rational(3, 5),
        T0=sp.Rational(1, 50000),
    )


def test_symbolic_stability_with_the_edge_parameter_symbolic(vdw):
    model = granosc.Model(granosc.law("vdw_moving", a=5, symbolic=True), exact_layer())
    b = model.symbol("vdw_moving.b")
    analysis = model.equilibria(symbolic=True, timeout=60)
    assert analysis.mode == "symbolic" and analysis.incomplete == ()
    at_nu0 = next(e for e in analysis.equilibria if e.nu == sp.Rational(3, 5))
    # the steady state is an equilibrium where the law is defined there: nu0 < 1/b
    assert at_nu0.condition == "3/5 < 1/b"
    # omega^2 = p'(nu0)/(rho_s H0^2), by hand
    p = 2500 * sp.Rational(1, 50000) * (nu / (1 - b * nu) - 5 * nu**2)
    by_hand = sp.diff(p, nu).subs(nu, sp.Rational(3, 5)) / (2500 * sp.Rational(16, 1000) ** 2)
    assert sp.simplify(at_nu0.omega_squared - by_hand) == 0
    # its sign changes with b (a centre for 54 b^2 - 180 b + 125 < 0): not decided, but stated
    assert at_nu0.kind == "undetermined"
    assert sp.solve(sp.numer(sp.together(at_nu0.omega_squared)), b) == [
        sp.Rational(5, 3) - sp.sqrt(6) * 5 / 18,
        sp.Rational(5, 3) + sp.sqrt(6) * 5 / 18,
    ]
    # every root, put b in, is the numeric analysis' at that b where its condition holds
    for value in (sp.Rational(11, 10), sp.Rational(6, 5), sp.Rational(3, 2)):
        want = [
            (float(e.nu), str(e.kind))
            for e in model.with_parameter("vdw_moving.b", value).equilibria(symbolic=False).equilibria
        ]
        got = []
        for e in analysis.equilibria:
            r = complex(sp.N(e.nu.subs(b, value)))
            if abs(r.imag) < 1e-12 and e.holds.subs({b: value, nu: r.real}) is sp.true:
                w2 = float(e.omega_squared.subs(b, value))
                got.append((r.real, "centre" if w2 > 0 else "saddle"))
        got.sort()
        assert [k for _, k in got] == [k for _, k in want], value
        assert [x for x, _ in got] == pytest.approx([x for x, _ in want], abs=1e-10)


def test_symbolic_chain_onset_equilibria_hold_where_their_conditions_say(fig6):
    model = granosc.Model(
        (fig6.laws[0], granosc.law("linear_contact", K=fig6.laws[1].values["K"], symbolic=True)), fig6.layer
    )
    nu_star = model.symbol("linear_contact.nu_star")
    analysis = model.equilibria(symbolic=True, timeout=120)
    assert analysis.incomplete == ()
    assert {e.branch for e in analysis.equilibria} == {"cubic", "cubic+linear_contact"}
    for value in (0.5995, 0.6005, 0.6012, 0.603):
        want = sorted(float(e.nu) for e in fig6.with_parameter("linear_contact.nu_star", value).equilibria().equilibria)
        got = []
        for e in analysis.equilibria:
            r = complex(sp.N(e.nu.subs(nu_star, value)))
            if abs(r.imag) < 1e-9 and e.holds.subs({nu_star: value, nu: r.real}) is sp.true:
                got.append(r.real)
        assert sorted(got) == pytest.approx(want, abs=1e-10), value
    html = analysis._repr_html_()
    assert "**" not in html and "\\nu_{star}" in html
