"""Hertz contact of two identical spheres (paper eqs. 5-9).

    P = M (6 delta/d)^(3/2),        M = (2/(9 sqrt 3)) G d^2 / (1 - psi)
    K = (9 M/d) (6 delta0/d)^(1/2)  (contact stiffness at the steady state)
    delta0 = Delta0 d/6,            Delta0 = (pi d^2 p0 / (k nu0 M))^(2/3)

``delta`` is each grain's own deflection (half the overlap of the pair), so
per unit of total overlap the stiffness is ``K/2`` (compare with a DEM normal
stiffness accordingly).  The formulas live here once; the chain laws of
:mod:`granosc_plugins.contact` call them.
"""

from __future__ import annotations

import sympy as sp

from granosc import LAYER_PARAMETERS, Parameter, Relation, hookimpl

SHEAR_MODULUS = Parameter("G", "Pa", "shear modulus of the grain material", lower=0.0)
POISSON_RATIO = Parameter("psi", "1", "Poisson ratio of the grain material", lower=-1.0, upper=0.5)
CONTACTS = Parameter("k", "1", "mean number of contacts per particle", lower=0.0)
HERTZ_MODULUS = Parameter("M", "N", "Hertz modulus (2/(9 sqrt 3)) G d^2/(1 - psi)", lower=0.0)

_L = LAYER_PARAMETERS


def particle_mass(rho_s, d):
    """Mass of one sphere, ``rho_s pi d^3/6``, kg."""
    return rho_s * sp.pi * d**3 / 6


def hertz_modulus(G, psi, d):
    """``M = (2/(9 sqrt 3)) G d^2/(1 - psi)``, N (paper eq. 6)."""
    return 2 / (9 * sp.sqrt(3)) * G * d**2 / (1 - psi)


def volume_strain(M, d, p0, k, nu0):
    """``Delta0 = (pi d^2 p0/(k nu0 M))^(2/3)`` of the isotropic compression at ``p0`` (paper eq. 9)."""
    return (sp.pi * d**2 * p0 / (k * nu0 * M)) ** sp.Rational(2, 3)


def contact_stiffness(M, d, p0, k, nu0):
    """Tangent stiffness ``K = (9M/d)(6 delta0/d)^(1/2)`` at the steady state, N/m (paper eq. 8).

    With ``delta0 = Delta0 d/6`` the factor ``6 delta0/d`` is the volume strain.
    """
    return 9 * M / d * sp.sqrt(volume_strain(M, d, p0, k, nu0))


def hertz_stiffness(G, psi, d, p0, k, nu0):
    """Contact stiffness ``K`` from the grain material and the steady pressure, N/m."""
    return contact_stiffness(hertz_modulus(G, psi, d), d, p0, k, nu0)


RELATIONS = (
    Relation(
        name="particle_mass",
        quantity="m",
        unit="kg",
        summary="mass of one spherical grain, rho_s pi d^3/6 (the m of the reduced unit mg/d)",
        parameters=(_L["rho_s"], _L["d"]),
        formula=particle_mass,
    ),
    Relation(
        name="hertz_modulus",
        quantity="M",
        unit="N",
        summary="Hertz modulus of two identical elastic spheres",
        parameters=(SHEAR_MODULUS, POISSON_RATIO, _L["d"]),
        formula=hertz_modulus,
        reference="Tan, Richard & Jenkins eq. 6; Love",
    ),
    Relation(
        name="hertz_stiffness",
        quantity="K",
        unit="N/m",
        summary="Hertz contact stiffness at the steady pressure p0 with k contacts per particle",
        parameters=(SHEAR_MODULUS, POISSON_RATIO, _L["d"], _L["p0"], CONTACTS, _L["nu0"]),
        formula=hertz_stiffness,
        reference="Tan, Richard & Jenkins eqs. 6-9; Jenkins & Strack",
    ),
)


@hookimpl
def granosc_register_relations(register):
    for relation in RELATIONS:
        register(relation)
