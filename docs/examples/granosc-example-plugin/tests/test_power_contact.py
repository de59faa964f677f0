"""Tests of the example plugin: the pattern to copy for your own law plugin.

``granosc.testing.check_law`` is the conformance check (compiled and symbolic
pressure agree, dp/dnu matches finite differences, zero outside the domain,
out-of-range parameters rejected).  ``granosc.testing.plugin_fixture`` is the
one line that registers the plugin for every test, strictly (a broken plugin
fails the test instead of being skipped with a warning), in a fresh registry
without the installed copy of this distribution, so the tests mean the same
installed or not; ``granosc.testing.registered`` registers any other plugin
object for the length of a ``with`` block.

Run from this folder with ``python -m pytest`` once ``granosc_example`` is
importable (installed, or on ``PYTHONPATH``).
"""

from __future__ import annotations

import math

import granosc_example
import pytest
import sympy as sp

import granosc
from granosc.symbols import nu
from granosc.testing import TEST_LAYER, check_law, plugin_fixture, registered

# fig6's adopted chain onset and the A that matches its linear chain at nu = 1.
NU_STAR = 0.600933520587
A = 3.32185e5  # Pa
K = 410.920319089545  # N/m, 2e5 mg/d for d = 0.4 mm, rho_s = 2500 kg/m^3


# Every test runs with this module registered (the value is its PluginInfo).
plugin = plugin_fixture(granosc_example)


@pytest.mark.parametrize("n", [1.0, 1.5, 2.0, 3.0])
def test_conformance(n):
    check_law(granosc_example.LAW, A=A, n=n, nu_star=NU_STAR)


def test_default_exponent_is_hertzian():
    law = granosc_example.LAW.make(A=A, nu_star=NU_STAR)
    assert float(law.values["n"]) == 1.5


@pytest.mark.parametrize("bad", [{"n": 0.99}, {"n": 3.01}, {"A": 0.0}, {"A": -1.0}, {"nu_star": 1.0}])
def test_out_of_range_values_are_rejected_with_the_range(bad):
    values = {"A": A, "nu_star": NU_STAR, **bad}
    (name,) = bad
    with pytest.raises(granosc.ParameterError, match=rf"power_contact: {name} = .* out of range"):
        granosc_example.LAW.make(**values)


def test_required_parameters():
    with pytest.raises(granosc.ParameterError, match="parameter A is required"):
        granosc_example.LAW.make(nu_star=NU_STAR)


def test_registration_records_the_plugin(plugin):
    reg = granosc.get_registry()
    assert reg.law_spec("power_contact") is granosc_example.LAW
    assert plugin.provides["law"] == ["power_contact"]
    assert plugin.provides["scenario"] == ["example_power_contact"]
    assert reg.origin("law", "power_contact").distribution == "(test)"
    # the installed copy, if any, is not loaded beside it
    assert [p.name for p in reg.plugins() if p.distribution == "granosc-example-plugin"] == []


def test_n_equal_1_is_the_linear_chain():
    # With A = 3 sqrt(2) nu0 K (1 - nu_star)/(pi d) the law is paper eq. 11.
    layer = {granosc.symbols.LAYER_SYMBOLS[k]: v for k, v in TEST_LAYER.values.items()}
    nu0, d = float(TEST_LAYER.values["nu0"]), float(TEST_LAYER.values["d"])
    a = 3 * math.sqrt(2) * nu0 * K * (1 - NU_STAR) / (math.pi * d)
    power = granosc.law("power_contact", A=a, n=1, nu_star=NU_STAR).pressure.xreplace(layer)
    linear = granosc.law("linear_contact", K=K, nu_star=NU_STAR).pressure.xreplace(layer)
    for x in (NU_STAR, 0.62, 0.7):
        assert float(power.subs(nu, x)) == pytest.approx(float(linear.subs(nu, x)), rel=1e-12, abs=1e-9)


def test_scenario_has_a_contact_centre_just_above_the_onset():
    mf = granosc.scenario_model("example_power_contact")
    analysis = mf.model.equilibria()
    kinds = [(e.kind, e.branch) for e in analysis.equilibria]
    assert kinds == [("centre", "cubic"), ("saddle", "cubic"), ("centre", "cubic+power_contact")]
    contact = analysis.equilibria[-1]
    assert NU_STAR < contact.nu < NU_STAR + 2e-4
    assert contact.frequency_hz > 0


def test_symbolic_exponent_stays_a_symbol():
    law = granosc_example.LAW.make(symbolic=True)
    A_, n_, nu_star_ = (law.values[k] for k in ("A", "n", "nu_star"))
    assert sp.simplify(law.pressure - A_ * ((nu - nu_star_) / (1 - nu_star_)) ** n_) == 0


def test_strict_registration_rejects_a_broken_law():
    class Broken:
        """A law whose pressure uses a symbol granosc does not know."""

        @granosc.hookimpl
        def granosc_register_laws(self, register):
            register(
                granosc.LawSpec(
                    name="broken_contact", summary="uses a stray symbol", pressure=lambda: sp.Symbol("chi") * nu
                )
            )

    with pytest.raises(granosc.PluginError, match="neither nu, its parameters nor layer quantities: chi"):
        with registered(Broken(), "broken"):
            pass
