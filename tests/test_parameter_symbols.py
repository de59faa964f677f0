"""Parameters belong to their law (issue 8, item 6); labels name one law (issue 9, item 7).

Two laws with a parameter of the same name left symbolic (a ``K`` in Pa and
``linear_contact``'s ``K`` in N/m) must be distinct sympy symbols; a
parameter declared shared by every law that has it (the chain onset
``nu_star``) stays one symbol, and its units must agree.
"""

from __future__ import annotations

import math
import types

import pytest
import sympy as sp

import granosc
from granosc import hookimpl
from granosc.symbols import nu
from granosc.testing import registered

D, RHO, G, H0, T0 = 0.4e-3, 2500.0, 9.81, 0.016, 1.92308e-5

PRESSURE_K = granosc.Parameter("K", "Pa", "pressure scale of the quadratic contact", lower=0.0)
ONSET = granosc.Parameter("nu_q", "1", "onset of the quadratic contact", lower=0.0, upper=1.0)
QUADRATIC = granosc.LawSpec(
    name="quadratic_contact",
    summary="K (nu - nu_q)^2 past nu_q (test plugin)",
    role="contact",
    parameters=(PRESSURE_K, ONSET),
    pressure=lambda K, nu_q: K * (nu - nu_q) ** 2,
    domain=lambda K, nu_q: granosc.Domain(lower=nu_q),
)
# a law that declares nu_star shared but measures it in another unit than the chain laws
BAD_SHARED = granosc.LawSpec(
    name="bad_shared",
    summary="declares nu_star shared, in Pa (test plugin)",
    parameters=(granosc.Parameter("nu_star", "Pa", "not a volume fraction", lower=0.0, shared=True),),
    pressure=lambda nu_star: nu_star * nu,
)


def _plugin():
    mod = types.ModuleType("test_plugin_parameter_symbols")

    @hookimpl
    def granosc_register_laws(register):
        register(QUADRATIC)
        register(BAD_SHARED)

    mod.granosc_register_laws = granosc_register_laws
    return mod


@pytest.fixture(autouse=True)
def laws():
    with registered(_plugin(), "parameter_symbols"):
        yield


def layer(nu0=0.6):
    return granosc.Layer(d=D, rho_s=RHO, g=G, phi=math.radians(17.5), H0=H0, nu0=nu0, T0=T0)


def cubic():
    return granosc.law("cubic", "calibrated", nu_a=0.566, nu_b=0.6, nu_c=0.667)


def test_same_name_parameters_of_two_laws_are_distinct_symbols():
    model = granosc.Model(
        cubic()
        + granosc.law("quadratic_contact", nu_q=0.61, symbolic=True)
        + granosc.law("linear_contact", nu_star=0.6009, symbolic=True),
        layer(),
    )
    k_pa, k_nm = model.symbol("quadratic_contact.K"), model.symbol("linear_contact.K")
    assert k_pa != k_nm
    assert {k_pa.name, k_nm.name} == {"K_quadratic_contact", "K_linear_contact"}
    assert k_pa.is_positive and k_nm.is_positive  # the assumptions of the parameter's range
    assert {k_pa, k_nm} <= model.p1.free_symbols
    assert "K_{quadratic contact}" in sp.latex(model.p1)
    # the algebra is right: values put in the symbolic p1 equal the numeric model's
    numeric = granosc.Model(
        cubic()
        + granosc.law("quadratic_contact", nu_q=0.61, K=3e4)
        + granosc.law("linear_contact", nu_star=0.6009, K=400.0),
        layer(),
    )
    put = model.p1.subs({k_pa: 3e4, k_nm: 400.0})
    for x in (0.58, 0.6005, 0.605, 0.62, 0.65):
        assert float(put.subs(nu, x)) == pytest.approx(float(numeric.p1.subs(nu, x)), rel=1e-12, abs=1e-9)


def test_a_parameter_only_one_law_leaves_symbolic_keeps_its_plain_name():
    model = granosc.Model(
        cubic()
        + granosc.law("quadratic_contact", nu_q=0.61, symbolic=True)
        + granosc.law("linear_contact", nu_star=0.6009, K=400.0),
        layer(),
    )
    assert model.symbol("quadratic_contact.K") == PRESSURE_K.symbol
    assert str(model.p1.free_symbols - {nu}) == "{K}"
    with pytest.raises(granosc.ParameterError, match=r"linear_contact.K is not left symbolic.*400"):
        model.symbol("linear_contact.K")


def test_two_instances_of_one_law_get_their_own_symbols():
    model = granosc.Model(
        cubic()
        + granosc.law("linear_contact", label="chains", symbolic=True)
        + granosc.law("linear_contact", label="wall", symbolic=True),
        layer(),
    )
    names = {model.symbol(f"{label}.K").name for label in ("chains", "wall")}
    assert names == {"K_chains", "K_wall"}
    # nu_star is declared shared by the chain laws: one symbol for both
    assert model.symbol("chains.nu_star") == model.symbol("wall.nu_star") == sp.Symbol("nu_star", positive=True)


def test_the_chain_onset_is_shared_by_the_linear_and_hertzian_chain_laws():
    model = granosc.Model(
        cubic() + granosc.law("linear_contact", symbolic=True) + granosc.law("hertz_chain", symbolic=True), layer()
    )
    assert model.symbol("linear_contact.nu_star") is model.symbol("hertz_chain.nu_star")
    assert model.symbol("linear_contact.nu_star").name == "nu_star"


def test_a_shared_parameter_with_another_unit_is_an_error():
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.Model(
            cubic() + granosc.law("linear_contact", symbolic=True) + granosc.law("bad_shared", symbolic=True), layer()
        )
    msg = str(exc.value)
    assert "nu_star is declared shared" in msg and "linear_contact (linear_contact): 1" in msg
    assert "bad_shared (bad_shared): Pa" in msg and "\n" not in msg


def test_a_symbol_the_user_wrote_is_the_users_algebra_and_is_kept():
    k = sp.Symbol("k", positive=True)
    model = granosc.Model(
        cubic()
        + granosc.law("quadratic_contact", nu_q=0.61, K=1000 * k)
        + granosc.law("linear_contact", nu_star=0.6009, K=k),
        layer(),
    )
    assert model.laws[1].values["K"] == 1000 * k and model.laws[2].values["K"] == k
    assert model.p1.free_symbols == {nu, k}


def test_explicit_duplicate_labels_are_refused_and_default_ones_numbered():
    with pytest.raises(granosc.ParameterError) as exc:
        granosc.Model(
            cubic()
            + granosc.law("linear_contact", label="chains", nu_star=0.6, K=100.0)
            + granosc.law("quadratic_contact", label="chains", nu_q=0.61, K=1.0),
            layer(),
        )
    assert "two laws are labelled 'chains' (linear_contact and quadratic_contact)" in str(exc.value)
    model = granosc.Model(
        cubic()
        + granosc.law("linear_contact", nu_star=0.6, K=100.0)
        + granosc.law("linear_contact", nu_star=0.61, K=200.0)
        + granosc.law("quadratic_contact", label="linear_contact_2", nu_q=0.62, K=1.0),
        layer(),
    )
    # the second default label skips the one given to another law
    assert [law.label for law in model.laws] == ["cubic", "linear_contact", "linear_contact_3", "linear_contact_2"]


def test_a_model_file_with_a_duplicate_label_is_one_clear_error():
    from granosc.io.modelfile import loads

    text = """
[model]
name = "dup"
[grains]
d = "0.4 mm"
rho_s = "2500 kg/m^3"
g = "9.81 m/s^2"
[flow]
phi = "17.5 deg"
H0 = "40 d"
nu0 = 0.6
[[laws]]
law = "cubic"
construction = "calibrated"
nu_a = 0.566
nu_b = 0.6
nu_c = 0.667
[[laws]]
law = "linear_contact"
label = "chains"
K = "2e5 mg/d"
nu_star = 0.6009
[[laws]]
law = "linear_contact"
label = "chains"
K = "2e4 mg/d"
nu_star = 0.601
"""
    with pytest.raises(granosc.GranoscError, match="two laws are labelled 'chains'"):
        loads(text)
