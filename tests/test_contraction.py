"""The stiffness contraction of the volume-fraction axis."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis.orbits import orbit
from granosc.analysis.oscillator import solve
from granosc.io.modelfile import loads
from granosc.model.contraction import contract


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6")


@settings(max_examples=10, deadline=None)
@given(s=st.floats(0.5, 1.5))
def test_contraction_scales_amplitude_and_frequency(fig6, s):
    base, start = fig6.model, fig6.initial.nu
    c = contract(base, s)
    assert c.contraction.origin == pytest.approx(0.566, abs=1e-12)  # the leftmost equilibrium
    o0, o1 = orbit(base, start), orbit(c, c.contraction.map(start))
    assert o1.amplitude == pytest.approx(s * o0.amplitude, rel=1e-9)
    assert o1.frequency_hz == pytest.approx(o0.frequency_hz / math.sqrt(s), rel=1e-9)
    # equilibria move with the axis, the kinds stay
    e0, e1 = base.equilibria().equilibria, c.equilibria().equilibria
    assert [e.kind for e in e1] == [e.kind for e in e0]
    assert [e.nu for e in e1] == pytest.approx([c.contraction.map(e.nu) for e in e0], abs=1e-10)


def test_contraction_acts_on_collisional_and_contact_laws_alike(fig6):
    c = contract(fig6.model, 0.9)
    assert [law.axis_scale for law in c.laws] == [0.9, 0.9]
    nu_star = float(fig6.model.laws[1].values["nu_star"])
    edge = c.equilibria().edges[0].nu
    assert edge == pytest.approx(0.566 + 0.9 * (nu_star - 0.566), abs=1e-12)
    only_contact = contract(fig6.model, 0.9, roles=("contact",))
    assert [law.axis_scale for law in only_contact.laws] == [1.0, 0.9]
    with pytest.raises(granosc.ParameterError, match="contracted already"):
        contract(c, 0.9)
    with pytest.raises(granosc.ParameterError, match="scale"):
        contract(fig6.model, -1.0)


def test_contraction_integrated(fig6):
    c = contract(fig6.model, 0.7)
    tr = solve(c, nu=c.contraction.map(fig6.initial.nu), periods=4, rtol=1e-11)
    base = solve(fig6.model, nu=fig6.initial.nu, periods=4, rtol=1e-11)
    assert tr.period == pytest.approx(base.period * math.sqrt(0.7), rel=1e-8)
    assert abs(tr.period_relative_difference) < 1e-8


def test_rule_from_a_model_file_follows_the_stiffness():
    mf = granosc.scenario_model("fig6_contracted")
    assert mf.model.contraction.scale == pytest.approx(1.0)
    softer = mf.model.with_parameter("linear_contact.K", float(mf.model.contraction.base.laws[1].values["K"]) / 10)
    assert softer.contraction.scale == pytest.approx(10**0.3, rel=1e-12)
    start, _ = mf.start(softer)
    assert start == pytest.approx(0.566 + 10**0.3 * (mf.initial.nu - 0.566), rel=1e-12)


def test_literal_reading_with_contraction_meets_both_trends():
    reg = granosc.get_registry()
    from granosc.analysis.experiment import run_experiment

    res = run_experiment(
        granosc.scenario_model("fig6_literal_contracted"), reg.scenario("fig6_literal_contracted").claims, samples=50
    )
    verdicts = {cl.statement: cl.passed for cl in res.claims}
    assert verdicts["Increasing the particle stiffness gives a higher oscillation frequency."] is True
    assert verdicts["Increasing the particle stiffness gives a smaller oscillation amplitude."] is True
    plain = run_experiment(granosc.scenario_model("fig6_literal"), None, samples=50)
    for c_plain, c_contr in zip(plain.curves, res.curves, strict=True):
        s = c_contr.model.contraction.scale
        assert c_contr.trajectory.amplitude == pytest.approx(s * c_plain.trajectory.amplitude, rel=1e-6)


@pytest.mark.parametrize(
    "table, fragment",
    [
        ('[contraction]\nscale = 0.9\nrule = "contraction_power_rule"\n', "not both"),
        ("[contraction]\nabout = 0.5\n", "scale (a number) or rule"),
        ("[contraction]\nscale = -0.5\n", "scale = -0.5"),
        ('[contraction]\nrule = "nope"\n', "unknown relation 'nope'"),
        ('[contraction]\nrule = "contraction_power_rule"\nK = "linear_contact.K"\nbeta = 0.3\n', "needs K_ref"),
        (
            '[contraction]\nrule = "contraction_power_rule"\nK = "chain.K"\nK_ref = 400\nbeta = 0.3\n',
            "names no quantity",
        ),
        ("[contraction]\nscale = 0.9\nbeta = 1\n", "unknown key 'beta'"),
    ],
)
def test_bad_contraction_tables(table, fragment):
    from .conftest import FIG6_TOML

    with pytest.raises(granosc.ConfigError) as exc:
        loads(FIG6_TOML + "\n" + table, source="c.toml")
    assert fragment in str(exc.value) and "[contraction]" in str(exc.value)


def test_contracted_models_refuse_sweeps(fig6):
    from granosc.analysis.sweep import sweep

    c = contract(fig6.model, 0.9)
    with pytest.raises(granosc.ParameterError, match="contracted"):
        sweep(c, {"K": [300.0, 400.0]}, nu=0.6)
