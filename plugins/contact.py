"""Force chains over a strongly bumpy base (paper eqs. 10-11).

Chains that reach the base add, for ``nu >= nu_star``, the stress of the
grains that transmit forces at 45 degrees, ``n d/sqrt 2`` per unit of contact
force with ``n = 6 nu0/(pi d^3)`` and a deflection ``(nu - nu_star) d``:

* ``linear_contact``: ``(3 sqrt 2 nu0 K/(pi d)) (nu - nu_star)``, ``K`` given
  (paper eq. 11);
* ``hertz_chain``: the same with ``K`` from Hertz contact at the steady
  pressure ``p0`` (:func:`granosc_plugins.hertz.hertz_stiffness`);
* ``hertz_nonlinear``: the chain with the full Hertz law,
  ``(3 sqrt 2 nu0 M/(pi d^2)) (6 (nu - nu_star))^(3/2)``, whose tangent at a
  deflection is the linear law with the Hertz tangent stiffness there.
"""

from __future__ import annotations

import sympy as sp

from granosc import Domain, LawSpec, Parameter, hookimpl
from granosc.symbols import d, nu, nu0, p0

from .hertz import CONTACTS, POISSON_RATIO, SHEAR_MODULUS, hertz_modulus, hertz_stiffness

STIFFNESS = Parameter("K", "N/m", "contact stiffness of a grain pair (paper eq. 8)", lower=0.0)
CHAIN_ONSET = Parameter(
    "nu_star", "1", "volume fraction at which chains reach the base", lower=0.0, upper=1.0, shared=True
)


def chain_pressure(K, nu_star):
    """Pressure of chains of contact stiffness ``K`` past ``nu_star``, Pa (paper eq. 11)."""
    return 3 * sp.sqrt(2) * nu0 * K / (sp.pi * d) * (nu - nu_star)


def hertz_chain_pressure(M, nu_star):
    """Pressure of Hertzian chains of modulus ``M`` past ``nu_star``, Pa."""
    return 3 * sp.sqrt(2) * nu0 * M / (sp.pi * d**2) * (6 * (nu - nu_star)) ** sp.Rational(3, 2)


def _chain_domain(nu_star, **_):
    return Domain(lower=nu_star)


LAWS = (
    LawSpec(
        name="linear_contact",
        summary="force chains spanning the flow, linear in nu - nu_star with stiffness K",
        parameters=(STIFFNESS, CHAIN_ONSET),
        pressure=chain_pressure,
        domain=_chain_domain,
        role="contact",
        reference="Tan, Richard & Jenkins eq. 11",
    ),
    LawSpec(
        name="hertz_chain",
        summary="linear force chains with K from Hertz contact at the steady pressure p0",
        parameters=(SHEAR_MODULUS, POISSON_RATIO, CONTACTS, CHAIN_ONSET),
        pressure=lambda G, psi, k, nu_star: chain_pressure(hertz_stiffness(G, psi, d, p0, k, nu0), nu_star),
        domain=_chain_domain,
        derived=lambda G, psi, k, nu_star: {"K": hertz_stiffness(G, psi, d, p0, k, nu0)},
        derived_units={"K": "N/m"},
        role="contact",
        reference="Tan, Richard & Jenkins eqs. 6-11",
    ),
    LawSpec(
        name="hertz_nonlinear",
        summary="force chains with the full Hertz 3/2-power law past nu_star",
        parameters=(SHEAR_MODULUS, POISSON_RATIO, CHAIN_ONSET),
        pressure=lambda G, psi, nu_star: hertz_chain_pressure(hertz_modulus(G, psi, d), nu_star),
        domain=_chain_domain,
        role="contact",
        reference="Tan, Richard & Jenkins eqs. 5-6 and 10, without linearising",
    ),
)


@hookimpl
def granosc_register_laws(register):
    for law in LAWS:
        register(law)
