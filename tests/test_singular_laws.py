"""Laws with singularities (poles, branch points, where the pressure is not
real) and steady states outside a law's domain (issue 8, items 1 and 2).

The test plugin is a van der Waals equation of state in volume fraction,
``p = rho_s T0 (nu/(1 - b nu) - a nu^2)``, with a pole at ``1/b``: as
``vdw`` with no domain (granosc must find the pole), as ``vdw_capped`` with
the domain ``nu < 1/b`` declared undefined outside, and as ``vdw_declared``
with a declared upper edge ``nu_top`` anywhere (to put the pole inside or
outside the declared domain).
"""

from __future__ import annotations

import math
import types

import pytest
import sympy as sp

import granosc
from granosc import hookimpl, symbols
from granosc.analysis.bifurcation import bifurcation
from granosc.symbols import T0, nu, rho_s
from granosc.testing import registered

D, RHO, G, H0 = 0.4e-3, 2500.0, 9.81, 0.016
T0_VALUE = 1.92308e-5

A = granosc.Parameter("a", "1", "attraction, in units of rho_s T0", lower=0.0)
B = granosc.Parameter("b", "1", "excluded volume per unit volume fraction", lower=0.0)
NU_TOP = granosc.Parameter("nu_top", "1", "declared upper edge", lower=0.0, upper=1.0)


def vdw_pressure(a, b, **_):
    return rho_s * T0 * (nu / (1 - b * nu) - a * nu**2)


VDW = granosc.LawSpec(name="vdw", summary="van der Waals in volume fraction, no domain (test plugin)",
                      parameters=(A, B), pressure=vdw_pressure)
VDW_CAPPED = granosc.LawSpec(
    name="vdw_capped", summary="van der Waals in volume fraction, undefined past 1/b (test plugin)",
    parameters=(A, B), pressure=vdw_pressure,
    domain=lambda a, b: granosc.Domain(upper=1 / b, outside="undefined"))
VDW_DECLARED = granosc.LawSpec(
    name="vdw_declared", summary="van der Waals in volume fraction, declared nu < nu_top (test plugin)",
    parameters=(A, B, NU_TOP), pressure=vdw_pressure,
    domain=lambda a, b, nu_top: granosc.Domain(upper=nu_top, outside="undefined"))


def plugin(*specs):
    mod = types.ModuleType("test_plugin_singular")

    @hookimpl
    def granosc_register_laws(register):
        for spec in specs:
            register(spec)

    mod.granosc_register_laws = granosc_register_laws
    return mod


@pytest.fixture
def vdw_laws():
    with registered(plugin(VDW, VDW_CAPPED, VDW_DECLARED), "singular_laws"):
        yield


def layer(nu0):
    return granosc.Layer(d=D, rho_s=RHO, g=G, phi=math.radians(17.5), H0=H0, nu0=nu0, T0=T0_VALUE)


VDW_FILE = """
[model]
name = "vdw test"
[grains]
d = "0.4 mm"
rho_s = "2500 kg/m^3"
g = "9.81 m/s^2"
[flow]
phi = "17.5 deg"
H0 = "40 d"
T0 = {T0}
nu0 = {nu0}
[[laws]]
law = "{law}"
a = {a}
b = {b}
"""


# -- item 2: the steady state against every law's domain ----------------------------------------


def test_nu0_past_declared_undefined_edge_is_one_clear_error(vdw_laws):
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.Model(granosc.law("vdw_capped", a=5.0, b=1.2), layer(0.9))
    msg = str(exc.value)
    assert "vdw_capped" in msg and "nu0 = 0.9" in msg and "1/b = 0.833333" in msg and "upper edge" in msg
    assert "\n" not in msg


def test_nu0_past_nu_rcp_of_kinetic_random_is_one_clear_error():
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.Model(granosc.law("kinetic_random"), layer(0.65))
    msg = str(exc.value)
    assert "kinetic_random" in msg and "nu0 = 0.65" in msg and "nu_rcp = 0.636" in msg
    # inside the domain, the same law is accepted
    assert granosc.Model(granosc.law("kinetic_random"), layer(0.6)).physical_range.upper == 0.636


def test_nu0_on_the_upper_edge_is_outside():
    with pytest.raises(granosc.ParameterError, match="nu0 = 0.636"):
        granosc.Model(granosc.law("kinetic_random"), layer(0.636))


@pytest.mark.parametrize("law, values, nu0, words", [
    ("vdw_capped", {"a": 5.0, "b": 1.2}, 0.9, ("vdw_capped", "1/b = 0.833333", "nu0 = 0.9")),
    ("kinetic_random", {}, 0.65, ("kinetic_random", "nu_rcp = 0.636", "nu0 = 0.65")),
])
def test_nu0_past_edge_through_the_cli(vdw_laws, run_cli, write_model, law, values, nu0, words):
    if law == "kinetic_random":
        text = VDW_FILE.replace('a = {a}\nb = {b}\n', "").format(T0=T0_VALUE, nu0=nu0, law=law)
    else:
        text = VDW_FILE.format(T0=T0_VALUE, nu0=nu0, law=law, **values)
    status, out, err = run_cli("analyze", write_model(text))
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert all(w in lines[0] for w in words), lines[0]


@pytest.mark.parametrize("law, values, past", [
    ("vdw_capped", {"a": 5.0, "b": 1.2}, [0.5, 0.9]),
    ("kinetic_random", {}, [0.55, 0.65]),
])
def test_bifurcation_past_the_edge_refused_before_any_work(vdw_laws, law, values, past):
    model = granosc.Model(granosc.law(law, **values), layer(0.5))
    with pytest.raises(granosc.ParameterError, match=f"law {law} is undefined at nu0 = {past[-1]:g}"):
        bifurcation(model, "nu0", past)
