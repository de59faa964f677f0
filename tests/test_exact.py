"""Exact arithmetic is kept (issue 8, item 5).

Integers and rationals given by the user (``sympy.Rational(6, 5)``, a
``Fraction``, ``"6/5"`` in a model file) stay exact through the law, the
model and the symbolic analysis; floats stay floats.  Results are compared
with ``sympy.simplify(a - b) == 0``, never by float equality.
"""

from __future__ import annotations

from fractions import Fraction

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.io.modelfile import loads
from granosc.symbols import nu
from granosc.testing import registered
from granosc.units import MAX_EXACT_DIGITS, parse_number

from .vdw import A, plugin, vdw_spec

VDW = vdw_spec("vdw_exact", capped=True)


def _plugin():
    return plugin(VDW, module="test_plugin_exact")


@pytest.fixture
def vdw():
    with registered(_plugin(), "exact_laws"):
        yield


def exact_layer(nu0=sp.Rational(3, 5)):
    return granosc.Layer(
        d=sp.Rational(4, 10000),
        rho_s=2500,
        g=sp.Rational(981, 100),
        phi=sp.Rational(3, 10),
        H0=sp.Rational(16, 1000),
        nu0=nu0,
        T0=sp.Rational(1, 50000),
    )


def floats_in(expr) -> set:
    return sp.sympify(expr).atoms(sp.Float)


# -- values -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "given_, expected",
    [
        (sp.Rational(6, 5), sp.Rational(6, 5)),
        (Fraction(6, 5), sp.Rational(6, 5)),
        ("6/5", sp.Rational(6, 5)),
        (" 6 / 5 ", sp.Rational(6, 5)),
        (2, sp.Integer(2)),
        ("2", sp.Integer(2)),
        (sp.Integer(2), sp.Integer(2)),
    ],
)
def test_integers_and_rationals_stay_exact(given_, expected):
    value = VDW.make(a=1, b=given_).values["b"]
    assert isinstance(value, sp.Rational) and value == expected


def test_floats_stay_floats():
    law = VDW.make(a=2.5, b=1.2)
    assert all(isinstance(v, sp.Float) for v in law.values.values())
    assert float(law.values["b"]) == 1.2


def test_exact_irrationals_are_range_checked_and_kept():
    law = VDW.make(a=sp.pi / 4, b=sp.sqrt(2))
    assert law.values["a"] == sp.pi / 4 and law.values["b"] == sp.sqrt(2)
    with pytest.raises(granosc.ParameterError, match=r"b = -1\.41421 is out of range; expected 0 < b"):
        VDW.make(a=1, b=-sp.sqrt(2))


def test_the_domain_edge_of_an_exact_law_is_exact():
    assert VDW.make(a=1, b="6/5").domain.upper == sp.Rational(5, 6)
    assert granosc.Domain(lower=1, upper=Fraction(5, 6)).upper == sp.Rational(5, 6)
    with pytest.raises(granosc.ParameterError, match="domain lower edge = 'abc'"):
        granosc.Domain(lower="abc")


@pytest.mark.parametrize(
    "text, unit, expected",
    [
        ("6/5", "1", Fraction(6, 5)),
        ("-7/2", "1", Fraction(-7, 2)),
        ("3", "1", 3),
        ("1/2 Pa", "Pa", Fraction(1, 2)),
        ("3 Pa", "Pa", 3),
        ("1.2", "1", 1.2),
        ("3 kPa", "Pa", 3000.0),
        ("2.5 Pa", "Pa", 2.5),
    ],
)
def test_parse_number_is_exact_where_the_text_is(text, unit, expected):
    got = parse_number(text, unit, name="x")
    assert got == expected and type(got) is type(expected)


@pytest.mark.parametrize(
    "text, unit, message",
    [
        ("1/0", "1", "x = '1/0': a ratio with denominator zero"),
        ("1/2 kPa", "Pa", "x = '1/2 kPa': a ratio is read in the SI unit of x only, as '1/2 Pa'"),
        ("1/2", "Pa", "x = '1/2': a ratio is read in the SI unit of x only, as '1/2 Pa'"),
        ("6/5 Pa", "1", "a ratio is read in the SI unit of x only, as '6/5'"),
    ],
)
def test_bad_ratios_are_one_clear_error(text, unit, message):
    with pytest.raises(granosc.ParameterError) as exc:
        parse_number(text, unit, name="x")
    assert message in str(exc.value)


def test_a_huge_exact_integer_is_refused_without_echoing_it():
    with pytest.raises(granosc.ParameterError) as exc:
        VDW.make(a=10**400, b=1)
    msg = str(exc.value)
    assert f"expected at most {MAX_EXACT_DIGITS} digits" in msg and "about 401 digits" in msg and len(msg) < 200
    with pytest.raises(granosc.ParameterError, match="digits"):
        VDW.make(a=10**5000, b=1)  # str() of this int is itself refused by Python


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 10**6), st.integers(1, 10**6))
def test_any_ratio_in_range_round_trips_exactly(p, q):
    law = VDW.make(a=1, b=f"{p}/{q}")
    assert law.values["b"] == sp.Rational(p, q)
    assert law.domain.upper == sp.Rational(q, p)


# -- through the model and the symbolic analysis ---------------------------------------------


def test_rational_b_gives_exact_symbolic_equilibria(vdw):
    a = A.symbol
    law = VDW.make(b=sp.Rational(6, 5), symbolic=True)
    assert law.values["a"] == a
    model = granosc.Model(law, exact_layer())
    assert not floats_in(model.p1)
    analysis = model.equilibria(symbolic=True)
    roots = [e.nu for e in analysis.equilibria]
    assert roots, "the vdW law has equilibria"
    for e in analysis.equilibria:
        for field in (e.nu, e.nu1, e.slope, e.omega_squared):
            assert not floats_in(field), f"a Float in {field}"
            # no a**0.5 or a**1.0: every power of a is a rational
            assert all(isinstance(p.exp, sp.Rational) for p in sp.sympify(field).atoms(sp.Pow))
    # independent: the roots of p1 = rho_s T0 (nu/(1 - b nu) - a nu^2) - P(nu0), by hand
    b, nu0 = sp.Rational(6, 5), sp.Rational(3, 5)
    level = nu0 / (1 - b * nu0) - a * nu0**2
    numerator = sp.numer(sp.together(nu / (1 - b * nu) - a * nu**2 - level))
    expected = sp.solve(numerator, nu)
    assert len(roots) == len(expected)
    for r in roots:
        assert any(sp.simplify(r - x) == 0 for x in expected), r
    # and the slope at nu0 is the derivative by hand
    at_nu0 = next(e for e in analysis.equilibria if sp.simplify(e.nu - nu0) == 0)
    slope = sp.diff(2500 * sp.Rational(1, 50000) * (nu / (1 - b * nu) - a * nu**2), nu).subs(nu, nu0)
    assert sp.simplify(at_nu0.slope - slope) == 0


def test_float_b_gives_the_same_equilibria_numerically(vdw):
    exact = granosc.Model(VDW.make(a=6, b=sp.Rational(6, 5)), exact_layer()).equilibria(symbolic=True)
    floats = granosc.Model(VDW.make(a=6.0, b=1.2), exact_layer(0.6)).equilibria(symbolic=False)
    got = sorted(float(e.nu) for e in exact.equilibria)
    want = sorted(float(e.nu) for e in floats.equilibria)
    assert got == pytest.approx(want, rel=1e-12)


def test_ratio_in_a_model_file_stays_exact(vdw):
    text = """
[model]
name = "exact"
[grains]
d = 0.0004
rho_s = 2500
g = 9.81
[flow]
phi = "17.5 deg"
H0 = "40 d"
T0 = 2e-5
nu0 = "3/5"
[[laws]]
law = "vdw_exact"
a = 6
b = "6/5"
"""
    mf = loads(text)
    law = mf.model.laws[0]
    assert law.values["b"] == sp.Rational(6, 5) and law.values["a"] == sp.Integer(6)
    assert mf.model.nu0 == sp.Rational(3, 5)
    assert law.domain.upper == sp.Rational(5, 6)
    with pytest.raises(granosc.ConfigError, match="b = '6/0': a ratio with denominator zero"):
        loads(text.replace('"6/5"', '"6/0"'))
