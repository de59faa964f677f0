"""Relations against physics.md section 2 and hand calculations (section 4)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc

from .conftest import D, G, H0, PHI, RHO


def hand_J(e):
    return (1 + e) / 2 + math.pi / 4 * (3 * e - 1) * (1 + e) ** 2 / (24 - (1 - e) * (11 - e))


def hand_T0(e, c_hat, phi, H, g):
    return (
        ((25 * math.pi**1.5 / 192) * c_hat / hand_J(e) ** 2) ** 3
        * (1 + e) ** 5
        / (1 - e) ** 3
        * math.tan(phi) ** 9
        * H
        * g
        * math.cos(phi)
        / 4
    )


def test_J_at_paper_restitution():
    J = granosc.relation("restitution_function").evaluate(e=0.6)
    assert J == pytest.approx(0.8810733588, rel=1e-9)


def test_T0_reference_value():
    T0 = granosc.relation("jenkins_berzi_temperature").evaluate(phi=PHI, H0=H0, g=G)
    # physics.md gives 6 significant figures; the formula itself to 1e-9
    assert T0 == pytest.approx(1.92308e-5, rel=5e-6)
    assert T0 / (G * D) == pytest.approx(4.9008e-3, rel=2e-5)
    assert T0 == pytest.approx(hand_T0(0.6, 0.5, PHI, H0, G), rel=1e-9)


def test_T0_defaults_are_the_papers():
    rel = granosc.relation("jenkins_berzi_temperature")
    defaults = {p.name: p.default for p in rel.parameters}
    assert defaults["e"] == 0.60 and defaults["c_hat"] == 0.50


@settings(max_examples=40, deadline=None)
@given(e=st.floats(0.05, 0.95), c_hat=st.floats(0.1, 2.0), phi_deg=st.floats(5, 40))
def test_T0_matches_hand_formula(e, c_hat, phi_deg):
    phi = math.radians(phi_deg)
    T0 = granosc.relation("jenkins_berzi_temperature").evaluate(e=e, c_hat=c_hat, phi=phi, H0=H0, g=G)
    assert T0 == pytest.approx(hand_T0(e, c_hat, phi, H0, G), rel=1e-9)


def test_T0_scales_as_tan9_phi():
    rel = granosc.relation("jenkins_berzi_temperature")
    a, b = math.radians(17.5), math.radians(20.0)
    ratio = rel.evaluate(phi=b, H0=H0, g=G) / rel.evaluate(phi=a, H0=H0, g=G)
    assert ratio == pytest.approx((math.tan(b) / math.tan(a)) ** 9 * math.cos(b) / math.cos(a), rel=1e-12)


def test_hydrostatic_pressure_mid_depth():
    p0 = granosc.relation("hydrostatic_pressure").evaluate(rho_s=RHO, nu0=0.6, g=G, phi=PHI, H0=H0)
    assert p0 == pytest.approx(0.5 * H0 * RHO * 0.6 * G * math.cos(PHI), rel=1e-12)
    base = granosc.relation("hydrostatic_pressure").evaluate(rho_s=RHO, nu0=0.6, g=G, phi=PHI, H0=H0, y_over_H=0.0)
    assert base == pytest.approx(2 * p0, rel=1e-12)


def test_particle_mass():
    m = granosc.relation("particle_mass").evaluate(rho_s=RHO, d=D)
    assert m == pytest.approx(RHO * math.pi * D**3 / 6, rel=1e-14)


def test_hertz_modulus_and_stiffness_by_hand():
    Gm, psi, k, nu0, p0 = 30e9, 0.2, 4.0, 0.6, 100.0
    M_hand = 2 / (9 * math.sqrt(3)) * Gm * D**2 / (1 - psi)
    M = granosc.relation("hertz_modulus").evaluate(G=Gm, psi=psi, d=D)
    assert M == pytest.approx(M_hand, rel=1e-12)
    Delta0 = (math.pi * D**2 * p0 / (k * nu0 * M_hand)) ** (2 / 3)
    delta0 = Delta0 * D / 6
    K_hand = 9 * M_hand / D * (6 * delta0 / D) ** 0.5
    K = granosc.relation("hertz_stiffness").evaluate(G=Gm, psi=psi, d=D, p0=p0, k=k, nu0=nu0)
    assert K == pytest.approx(K_hand, rel=1e-12)

    # K is the tangent dP/d delta of the Hertz law P = M (6 delta/d)^(3/2) at delta0
    def P(delta):
        return M_hand * (6 * delta / D) ** 1.5

    h = delta0 * 1e-6
    assert (P(delta0 + h) - P(delta0 - h)) / (2 * h) == pytest.approx(K, rel=1e-8)
    # and the isotropic compression at delta0 carries p0: p0 = k nu0 M Delta0^(3/2)/(pi d^2)
    assert k * nu0 * M_hand * Delta0**1.5 / (math.pi * D**2) == pytest.approx(p0, rel=1e-12)


@pytest.mark.parametrize(
    "name, values, bad",
    [
        ("restitution_function", {"e": 1.0}, "e"),
        ("restitution_function", {"e": -0.1}, "e"),
        ("jenkins_berzi_temperature", {"phi": 2.0, "H0": 0.016, "g": 9.81}, "phi"),
        ("hertz_modulus", {"G": 3e10, "psi": 0.7, "d": 4e-4}, "psi"),
    ],
)
def test_relation_inputs_are_range_checked(name, values, bad):
    with pytest.raises(granosc.ParameterError, match=bad):
        granosc.relation(name).evaluate(**values)


def test_relation_missing_and_unknown_inputs():
    rel = granosc.relation("jenkins_berzi_temperature")
    with pytest.raises(granosc.ParameterError, match="phi"):
        rel.evaluate(H0=H0, g=G)
    with pytest.raises(granosc.UnknownNameError, match="chi"):
        rel.evaluate(chi=1.0, phi=PHI, H0=H0, g=G)
