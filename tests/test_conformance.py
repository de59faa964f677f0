"""Every shipped law passes granosc.testing.check_law, and the check can fail."""

from __future__ import annotations

import math

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc import symbols
from granosc.numeric.compile import compiled
from granosc.testing import check_law

from .conftest import C1, D, G, RHO, ROOTS

SHIPPED = [
    ("cubic", "roots", dict(nu_a=0.566, nu_b=0.6, nu_c=0.667, C1=C1)),
    ("cubic", "slopes", dict(nu_a=0.566, nu_c=0.667, s_a=4e4, s_c=8e4)),
    ("cubic", "spinodals", dict(nu_max=0.598, nu_min=0.64, C1=C1)),
    ("cubic", "calibrated", dict(nu_a=0.566, nu_b=0.6, nu_c=0.667)),
    ("cubic", "branches", dict(nu_a=0.566, nu_c=0.667)),
    ("kinetic_random", None, dict()),
    ("crystal_young_alder", None, dict()),
    ("free_volume", None, dict()),
    ("free_volume_limit", None, dict()),
    ("carnahan_starling", None, dict()),
    ("linear_contact", None, dict(K=410.9, nu_star=0.6009)),
    ("hertz_chain", None, dict(G=44e9, psi=0.08, k=4.0, nu_star=0.6009)),
    ("hertz_nonlinear", None, dict(G=44e9, psi=0.08, nu_star=0.6009)),
]


@pytest.mark.parametrize("name, construction, values", SHIPPED, ids=[f"{n}-{c}" for n, c, _ in SHIPPED])
def test_shipped_laws_conform(name, construction, values):
    check_law(granosc.get_registry().law_spec(name), construction, **values)


def test_every_shipped_law_is_checked():
    shipped = {
        spec.name
        for spec in granosc.get_registry().laws()
        if granosc.get_registry().origin("law", spec.name).distribution == "granosc"
    }
    assert shipped == {name for name, _, _ in SHIPPED}
    cubic = granosc.get_registry().law_spec("cubic")
    assert set(cubic.construction_names) == {c for n, c, _ in SHIPPED if n == "cubic"}


def test_check_law_catches_a_complex_pressure():
    bad = granosc.LawSpec(
        name="sqrt_bad",
        summary="complex above 0.5",
        parameters=(),
        pressure=lambda: sp.sqrt(sp.Rational(1, 2) - symbols.nu),
    )
    with pytest.raises(AssertionError, match="not a finite real number"):
        check_law(bad)


def test_check_law_catches_missing_bounds():
    loose = granosc.LawSpec(
        name="loose",
        summary="stiffness with no lower bound",
        parameters=(granosc.Parameter("K", "N/m", "stiffness", lower=0.0),),
        pressure=lambda K: K / symbols.d * symbols.nu,
        check=None,
    )
    check_law(loose, K=1.0)  # fine: K <= 0 is rejected by its range
    unbounded = granosc.LawSpec(
        name="unbounded",
        summary="fraction with an empty domain",
        parameters=(granosc.Parameter("nu_w", "1", "edge", lower=0.0, upper=2.0),),
        pressure=lambda nu_w: symbols.p0 * symbols.nu,
        domain=lambda nu_w: granosc.Domain(lower=nu_w),
    )
    with pytest.raises(AssertionError, match="empty"):
        check_law(unbounded, nu_w=1.5)


@settings(max_examples=30, deadline=None)
@given(K_red=st.floats(1e3, 1e7), frac=st.floats(0.001, 0.5))
def test_contact_centre_for_any_stiffness(
    K_red,
    frac,
):
    # chains past nu_b always make a centre just past nu_star, on the contact branch
    a, b, c = ROOTS
    nu_star = b + frac * (c - b)
    K = K_red * RHO * math.pi * D**3 / 6 * G / D
    layer = granosc.Layer(d=D, rho_s=RHO, g=G, phi=math.radians(17.5), H0=40 * D, nu0=b)
    cubic = granosc.law("cubic", nu_a=a, nu_b=b, nu_c=c, C1=C1)
    model = granosc.Model(cubic + granosc.law("linear_contact", K=K, nu_star=nu_star), layer)
    analysis = model.equilibria()
    contact = [e for e in analysis.equilibria if e.branch == "cubic+linear_contact"]
    assert contact and contact[0].kind == "centre" and contact[0].nu > nu_star
    cm = compiled(model)
    for e in analysis.equilibria:
        assert abs(cm.p1(e.nu)) <= 1e-8 * max(abs(cm.p1(x)) for x in (0.55, 0.62, 0.7))
    # below nu_star the cubic's own equilibria are unchanged
    assert [round(e.nu, 10) for e in analysis.equilibria if e.branch == "cubic"] == [a, b]
