"""Branch laws against hand-evaluated formulas, and cubics built from them."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import granosc
from granosc import symbols
from granosc.numeric.compile import compiled

from .conftest import D, G, H0, PHI, RHO

LAYER = dict(d=D, rho_s=RHO, g=G, phi=PHI, H0=H0)
RT = {symbols.rho_s: 1.0, symbols.T0: 1.0}  # p/(rho_s T0)


def reduced(law, x):
    return float(law.pressure.xreplace(RT).subs(symbols.nu, x))


def hand_g0(x, rcp=0.636):
    if x < 0.49:
        return (2 - x) / (2 * (1 - x) ** 3)
    return (2 - 0.49) / (2 * (1 - 0.49) ** 3) * (rcp - 0.49) / (rcp - x)


@pytest.mark.parametrize("x", [0.1, 0.3, 0.48, 0.5, 0.566, 0.6, 0.63])
def test_kinetic_random_by_hand(x):
    e = 0.6
    G_ = x * hand_g0(x)
    f1 = 4 * x * G_ * ((1 + e) / 2 + 1 / (4 * G_))
    assert reduced(granosc.law("kinetic_random"), x) == pytest.approx(f1, rel=1e-13)
    # elastic limit: f1 = nu (1 + 4 nu g0), the hard-sphere form
    assert reduced(granosc.law("kinetic_random", e=0.999999), x) == pytest.approx(
        x * (1 + 4 * x * hand_g0(x)), rel=1e-5
    )


def test_torquato_g0_continuous_at_switch_and_divergent_at_rcp():
    law = granosc.law("kinetic_random", nu_rcp=0.64)
    below, above = reduced(law, 0.49 - 1e-12), reduced(law, 0.49 + 1e-12)
    assert below == pytest.approx(above, rel=1e-9)
    assert reduced(law, 0.64 - 1e-9) > 1e8
    assert law.domain.upper == pytest.approx(0.64) and law.domain.outside == "undefined"


@pytest.mark.parametrize("x", [0.55, 0.6, 0.65, 0.7, 0.73])
def test_young_alder_by_hand(x):
    ncp = math.pi / (3 * math.sqrt(2))
    a = ncp / x - 1
    Z = 3 / a + 2.566 + 0.55 * a - 1.19 * a**2 + 5.95 * a**3
    assert reduced(granosc.law("crystal_young_alder"), x) == pytest.approx(x * Z, rel=1e-13)
    assert reduced(granosc.law("free_volume"), x) == pytest.approx(x / (1 - (x / ncp) ** (1 / 3)), rel=1e-13)
    assert reduced(granosc.law("free_volume_limit"), x) == pytest.approx(x * 3 / (1 - x / ncp), rel=1e-13)


def test_the_classical_free_volume_law_lies_below_young_alder_and_meets_it_at_close_packing():
    """Cell theory underestimates the crystal's pressure, by 8.5 % at melting (0.545) and
    less the closer the packing (0.3 % at 0.73); its close-packing limit ``3/(1 - nu/nu_cp)``
    lies above Young & Alder by at most 1.9 % (near 0.60). Physics notes, section 6."""
    ya, fv, lim = (granosc.law(n) for n in ("crystal_young_alder", "free_volume", "free_volume_limit"))
    deviations = [reduced(fv, x) / reduced(ya, x) - 1 for x in (0.545, 0.60, 0.667, 0.70, 0.73)]
    assert all(d < 0 for d in deviations) and deviations == sorted(deviations)
    assert deviations[0] == pytest.approx(-0.0847, abs=5e-4) and deviations[-1] == pytest.approx(-0.0027, abs=5e-4)
    above = [reduced(lim, x) / reduced(ya, x) - 1 for x in np.linspace(0.545, 0.74, 400)]
    assert 0 < min(above) and max(above) == pytest.approx(0.019, abs=5e-4)


@pytest.mark.parametrize("x", [0.05, 0.2, 0.45, 0.6])
def test_carnahan_starling_by_hand(x):
    Z = (1 + x + x**2 - x**3) / (1 - x) ** 3
    assert reduced(granosc.law("carnahan_starling"), x) == pytest.approx(x * Z, rel=1e-13)


@pytest.mark.parametrize("name", ["free_volume", "free_volume_limit"])
def test_young_alder_tends_to_free_volume_near_close_packing(name):
    ya, fv = granosc.law("crystal_young_alder"), granosc.law(name)
    ncp = float(ya.values["nu_cp"])
    ratios = [reduced(ya, ncp * (1 - eps)) / reduced(fv, ncp * (1 - eps)) for eps in (1e-2, 1e-3, 1e-4, 1e-5)]
    assert all(abs(r - 1) < 0.05 for r in ratios)
    assert abs(ratios[-1] - 1) < 1e-4
    assert [abs(r - 1) for r in ratios] == sorted([abs(r - 1) for r in ratios], reverse=True)


def test_branch_laws_bound_the_physical_range():
    layer = granosc.Layer(**LAYER, nu0=0.5)
    m = granosc.Model(granosc.law("kinetic_random"), layer)
    assert m.physical_range.upper == pytest.approx(0.636)
    assert [(e.nu, e.law, e.side) for e in m.edges if e.side == "kink"] == [(0.49, "kinetic_random", "kink")]
    analysis = m.equilibria()
    assert [e.kind for e in analysis.equilibria] == ["centre"]
    cm = compiled(m)
    for x in (0.3, 0.48, 0.5, 0.6, 0.63):
        h = 1e-7
        dU = (cm.potential(x + h) - cm.potential(x - h)) / (2 * h)
        assert dU == pytest.approx(cm.p1(x) / cm.inertia, rel=1e-5, abs=1e-9)


def test_calibrated_cubic_is_the_fig6_default():
    mf = granosc.scenario_model("fig6")
    cubic = mf.model.laws[0]
    assert cubic.construction.name == "calibrated"
    derived = {k: float(mf.model.substitute(v)) for k, v in cubic.derived.items()}
    assert derived["C1"] == pytest.approx(1.16326e7, rel=1e-5)
    # s_a is the calibrated kinetic slope: (p0/(rho_s T0)) d ln f1/d nu at nu_a
    p0 = float(mf.model.constant("p0"))
    T0 = float(mf.model.constant("T0"))

    def f1(x):
        return 4 * x * (x * hand_g0(x)) * (0.8 + 1 / (4 * x * hand_g0(x)))

    h = 1e-7
    dlnf1 = (math.log(f1(0.566 + h)) - math.log(f1(0.566 - h))) / (2 * h)
    assert derived["s_a"] == pytest.approx(p0 / (RHO * T0) * dlnf1, rel=1e-7)
    assert p0 / (RHO * T0) == pytest.approx(2335.24, rel=1e-5)


def test_branch_built_cubic():
    layer = granosc.Layer(**LAYER, nu0=0.6)
    law = granosc.law("cubic", construction="branches", nu_a=0.566, nu_c=0.667)
    model = granosc.Model(law, layer)
    derived = {k: float(model.substitute(v)) for k, v in law.derived.items()}
    # its outer roots are the ones asked for
    roots = [float(e.nu) for e in model.with_layer(nu0=0.566).equilibria().equilibria]
    assert roots[0] == pytest.approx(0.566, abs=1e-12) and roots[-1] == pytest.approx(0.667, abs=1e-12)
    assert roots[1] == pytest.approx(derived["nu_b"], abs=1e-12)
    assert 0.566 < derived["nu_b"] < 0.667 and derived["C1"] > 0
    # its slopes there are the calibrated branch slopes
    p = model.substitute(law.pressure) / (RHO * float(model.constant("T0")))
    slope = sp.lambdify(symbols.nu, sp.diff(p, symbols.nu))
    p0, T0 = float(model.constant("p0")), float(model.constant("T0"))
    ya = granosc.law("crystal_young_alder")
    g_ord = sp.lambdify(symbols.nu, sp.log(ya.pressure.xreplace(RT)))
    h = 1e-7
    s_c = p0 / (RHO * T0) * (g_ord(0.667 + h) - g_ord(0.667 - h)) / (2 * h)
    assert slope(0.566) == pytest.approx(derived["s_a"], rel=1e-9)
    assert slope(0.667) == pytest.approx(derived["s_c"], rel=1e-9)
    assert derived["s_c"] == pytest.approx(s_c, rel=1e-6)


def test_run_reports_the_derivation(run_cli, tmp_path):
    status, out, _ = run_cli("run", "--out", str(tmp_path))
    assert status == 0
    assert "C1       = 1.16326e+07   (derived)" in out and "s_a      = 39946.4   (derived)" in out


def test_orbit_across_torquato_kink():
    from granosc.analysis.oscillator import solve

    layer = granosc.Layer(**LAYER, nu0=0.5)
    m = granosc.Model(granosc.law("kinetic_random"), layer)
    tr = solve(m, nu=0.47, periods=4, rtol=1e-11)
    assert tr.crossings["kinetic_random kink edge"] == 8
    assert tr.energy_drift < 1e-8
    assert abs(tr.period_relative_difference) < 1e-6
    assert tr.exact.edges_inside == (0.49,)


def test_kinks_found_for_any_form_of_condition(layer):
    from granosc.testing import registered

    def make(name, cond):
        def g_cs(x):
            return (2 - x) / (2 * (1 - x) ** 3)

        def pressure(nu_f):
            g0 = sp.Piecewise(
                (g_cs(symbols.nu), cond(symbols.nu, nu_f)), (g_cs(nu_f) * (0.636 - nu_f) / (0.636 - symbols.nu), True)
            )
            return symbols.rho_s * symbols.T0 * symbols.nu * (1 + 4 * symbols.nu * g0)

        return granosc.LawSpec(
            name=name,
            summary="test",
            parameters=(granosc.Parameter("nu_f", "1", "switch", default=0.49, lower=0.3, upper=0.55),),
            pressure=pressure,
            domain=lambda nu_f: granosc.Domain(upper=0.636, outside="undefined"),
        )

    class Plugin:
        @granosc.hookimpl
        def granosc_register_laws(self, register):
            register(make("kink_plain", lambda x, f: x < f))
            register(make("kink_scaled", lambda x, f: x / f < 1))

    with registered(Plugin(), "kinks"):
        results = []
        for name in ("kink_plain", "kink_scaled"):
            m = granosc.Model(granosc.law(name), layer.replace(nu0=0.5))
            assert [(e.nu, e.law, e.side) for e in m.edges if e.side == "kink"] == [(0.49, name, "kink")]
            results.append((compiled(m).p1(0.6), m.equilibria().equilibria[0].frequency_hz))
        assert results[0] == pytest.approx(results[1], rel=1e-12)
