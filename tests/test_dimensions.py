"""Dimensions are checked (issue 8, item 7).

Every parameter and layer quantity has an SI unit, so a law's pressure must
come out in Pa, its domain edges as volume fractions and its derived
quantities in their declared units.  A law written ``T0*nu`` (a granular
temperature) fails registration in strict mode and is skipped with a
warning otherwise, with the dimension found in the message.
"""

from __future__ import annotations

import types
from fractions import Fraction

import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

import granosc
from granosc import hookimpl
from granosc.dimensions import DIMENSIONLESS, Dimension, DimensionError, dimension_of, unit_dimension
from granosc.plugin import PluginWarning, Registry
from granosc.plugin.validation import _LAYER_UNITS
from granosc.symbols import H0, T0, d, nu, nu0, p0, rho_s
from granosc.units import QUANTITY_NAMES, SI_DIMENSIONS

A = granosc.Parameter("a", "1", "dimensionless amplitude", lower=0.0)
P_REF = granosc.Parameter("A", "Pa", "pressure scale", lower=0.0)
STIFF = granosc.Parameter("K", "N/m", "stiffness", lower=0.0)

WRONG = {
    # the example: a granular temperature, not a pressure
    "temperature": (
        granosc.LawSpec(name="t_times_nu", summary="T0 nu (wrong)", parameters=(A,), pressure=lambda a: a * T0 * nu),
        "pressure T0*a*nu has the dimension of a granular temperature (m^2/s^2), expected a pressure (Pa)",
    ),
    "stiffness": (
        granosc.LawSpec(name="k_times_nu", summary="K nu (wrong: N/m)", parameters=(STIFF,), pressure=lambda K: K * nu),
        "has the dimension of a stiffness (N/m), expected a pressure (Pa)",
    ),
    "sum": (
        granosc.LawSpec(
            name="hidden_unit",
            summary="A nu + 5 (a number added to Pa)",
            parameters=(P_REF,),
            pressure=lambda A: A * nu + 5,
        ),
        "pressure: adds 5 (a dimensionless number (1)) and A*nu (a pressure (Pa))",
    ),
    "exp": (
        granosc.LawSpec(
            name="exp_of_pa",
            summary="A exp(A) (exp of a pressure)",
            parameters=(P_REF,),
            pressure=lambda A: A * sp.exp(A * nu),
        ),
        "exp(A*nu) takes a pure number, but A*nu has the dimension of a pressure (Pa)",
    ),
    "edge": (
        granosc.LawSpec(
            name="edge_in_m",
            summary="A nu past d (edge is a length)",
            parameters=(P_REF,),
            pressure=lambda A: A * nu,
            domain=lambda A: granosc.Domain(lower=d),
        ),
        "domain lower edge d has the dimension of a length (m), expected a dimensionless number (1)",
    ),
    "derived": (
        granosc.LawSpec(
            name="derived_wrong",
            summary="A nu, derives A as a stiffness",
            parameters=(P_REF,),
            pressure=lambda A: A * nu,
            derived=lambda A: {"k": A * d**2},
            derived_units={"k": "N/m"},
        ),
        "derived k A*d**2 has the dimension of a force (N), expected a stiffness (N/m)",
    ),
}


def _plugin(spec):
    mod = types.ModuleType(f"test_plugin_dim_{spec.name}")

    @hookimpl
    def granosc_register_laws(register):
        register(spec)

    mod.granosc_register_laws = granosc_register_laws
    return mod


def test_every_shipped_law_has_the_dimension_of_a_pressure():
    reg = granosc.get_registry()
    assert len(reg.laws()) >= 8
    for spec in reg.laws():
        for c in spec.constructions:
            units = {**_LAYER_UNITS, **{p.symbol: p.unit for p in c.parameters}}
            assert dimension_of(spec.symbolic_pressure(c.name), units) == unit_dimension("Pa"), (spec.name, c.name)


@pytest.mark.parametrize("which", sorted(WRONG))
def test_a_dimensionally_wrong_law_fails_registration_in_strict_mode(which):
    spec, message = WRONG[which]
    reg = Registry(entry_points=False, strict=True, disabled=())
    reg.load()
    with pytest.raises(granosc.PluginError) as exc:
        reg.add_plugin(_plugin(spec), which, distribution="wrong-dist")
    text = str(exc.value)
    assert message in text
    assert spec.name in text and "wrong-dist" in text and "\n" not in text


@pytest.mark.parametrize("which", sorted(WRONG))
def test_a_dimensionally_wrong_law_is_skipped_with_a_warning_otherwise(which):
    spec, _ = WRONG[which]
    reg = Registry(entry_points=False, strict=False, disabled=())
    reg.load()
    with pytest.warns(PluginWarning, match="dimension|takes a pure number|adds"):
        info = reg.add_plugin(_plugin(spec), which, distribution="wrong-dist")
    assert info.status == "skipped"
    assert spec.name not in reg.names("law")
    assert "cubic" in reg.names("law")  # the host keeps working


def test_a_right_law_with_every_kind_of_term_registers():
    def pressure(A, K):
        # Pa from: A, K/d, rho_s T0, p0 (nu/nu0)^(3/2), a dimensionless log and exp, a Piecewise and Abs
        return (
            A * sp.exp(-nu / nu0)
            + K / d * (nu - nu0)
            + rho_s * T0 * sp.log(1 + nu) * nu ** sp.Rational(3, 2)
            + p0 * (nu / nu0) ** 1.5
            + sp.Abs(A * (nu - 0.6))
            + sp.Piecewise((A, nu > 0.6), (0, True))
        )

    spec = granosc.LawSpec(
        name="all_terms",
        summary="every kind of term",
        parameters=(P_REF, STIFF),
        pressure=pressure,
        domain=lambda A, K: granosc.Domain(lower=H0 / H0 * 0.5),
    )
    reg = Registry(entry_points=False, strict=True, disabled=())
    reg.load()
    info = reg.add_plugin(_plugin(spec), "all_terms", distribution="right-dist")
    assert info.status == "loaded" and "all_terms" in reg.names("law")


def test_dimension_algebra():
    pa = unit_dimension("Pa")
    assert pa == Dimension(Fraction(1), Fraction(-1), Fraction(-2))
    assert unit_dimension("N/m") * Dimension(length=Fraction(-1)) == pa
    assert unit_dimension("m^2/s^2") ** Fraction(1, 2) == unit_dimension("m") * Dimension(time=Fraction(-1))
    assert unit_dimension("rad") == DIMENSIONLESS and DIMENSIONLESS.text() == "a dimensionless number (1)"
    assert Dimension(Fraction(1), Fraction(1, 2)).text() == "kg m^1/2"
    assert set(SI_DIMENSIONS) == set(QUANTITY_NAMES)


def test_dimension_errors_name_the_symbol_or_the_exponent():
    x = sp.Symbol("x")
    with pytest.raises(DimensionError, match="the symbol x has no unit"):
        dimension_of(x * nu, {nu: "1"})
    k = sp.Symbol("k")
    with pytest.raises(DimensionError, match="the exponent k has the dimension of a length"):
        dimension_of(nu**k, {nu: "1", k: "m"})
    with pytest.raises(DimensionError, match="the exponent k is not a number"):
        dimension_of(d**k, {d: "m", k: "1"})
    assert dimension_of(nu**k, {nu: "1", k: "1"}) == DIMENSIONLESS  # a pure number to any power


@given(
    st.sampled_from(sorted(SI_DIMENSIONS)),
    st.sampled_from(sorted(SI_DIMENSIONS)),
    st.fractions(min_value=-3, max_value=3, max_denominator=6),
)
def test_products_and_powers_of_units(u, v, k):
    a, b = sp.Symbol("a", positive=True), sp.Symbol("b", positive=True)
    units = {a: u, b: v}
    assert dimension_of(a * b, units) == unit_dimension(u) * unit_dimension(v)
    assert dimension_of(a ** sp.Rational(k.numerator, k.denominator), units) == unit_dimension(u) ** k
    if unit_dimension(u) != unit_dimension(v):
        with pytest.raises(DimensionError, match="adds"):
            dimension_of(a + b, units)
    else:
        assert dimension_of(a + b, units) == unit_dimension(u)


def test_check_law_fails_a_dimensionally_wrong_law():
    from granosc.testing import check_law

    spec, message = WRONG["temperature"]
    with pytest.raises(AssertionError) as exc:
        check_law(spec, a=1.0)
    assert message in str(exc.value)
    # and a right law passes (the shipped chain law, K in N/m)
    check_law(granosc.get_registry().law_spec("linear_contact"), K=410.92, nu_star=0.6009)


def test_dimension_errors_lists_each_wrong_construction():
    from granosc.plugin.validation import dimension_errors

    assert dimension_errors(granosc.get_registry().law_spec("cubic")) == []
    errors = dimension_errors(WRONG["stiffness"][0])
    assert len(errors) == 1 and "stiffness (N/m), expected a pressure (Pa)" in errors[0]
