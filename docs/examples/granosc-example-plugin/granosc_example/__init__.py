"""An example granosc plugin: force chains with a power-law contact pressure.

Past a chain onset ``nu_star`` the grains of the spanning chains are pressed
together, and the contact pressure they add grows as a power of the
compression,

    p_contact = A ((nu - nu_star) / (1 - nu_star))^n,   nu >= nu_star,

zero below ``nu_star``.  ``A`` (Pa) is a reference pressure scale: the
pressure the chains would carry if compressed all the way to ``nu = 1``.
``n = 1`` is the linear chain of the paper (eq. 11, the shipped
``linear_contact`` with ``A = 3 sqrt(2) nu0 K (1 - nu_star)/(pi d)``);
``n = 3/2`` has the exponent of Hertz contact (the shipped ``hertz_nonlinear``
ties ``A`` to the grain material instead).

The module registers, through granosc's hooks,

* the law ``power_contact`` (role ``contact``), and
* the scenario ``example_power_contact``: the paper's fig. 6 set-up with this
  law in place of the linear chain.

It is found through the entry point ``example`` in the group ``granosc``
(see ``pyproject.toml``); nothing here runs until granosc asks.
"""

from __future__ import annotations

import granosc
from granosc.symbols import nu

__all__ = ["LAW", "SCENARIO_FILE", "power_contact_pressure", "granosc_register_laws", "granosc_register_scenarios"]

__version__ = "0.1.0"

#: The model file of the scenario, shipped as package data.
SCENARIO_FILE = "example_power_contact.toml"

REFERENCE_PRESSURE = granosc.Parameter(
    "A",
    "Pa",
    "reference pressure scale of the chains (their pressure at nu = 1)",
    lower=0.0,
)
# Inclusive bounds: n = 1 (linear chains) and n = 3 are both meaningful
# limits; past 3 the onset is so soft that the law stops describing contacts.
EXPONENT = granosc.Parameter(
    "n",
    "1",
    "exponent of the contact pressure in the compression past nu_star",
    default=1.5,
    lower=1.0,
    upper=3.0,
    lower_open=False,
    upper_open=False,
)
# The chain onset of the shipped chain laws: the same name, declared shared
# as they declare it, so that symbolic models mixing them share one onset
# symbol (a parameter not shared gets a symbol of its law's own).
CHAIN_ONSET = granosc.Parameter(
    "nu_star",
    "1",
    "volume fraction at which chains reach the base",
    lower=0.0,
    upper=1.0,
    shared=True,
)


def power_contact_pressure(A, n, nu_star):
    """``A ((nu - nu_star)/(1 - nu_star))^n``, Pa (inside the domain ``nu >= nu_star``)."""
    return A * ((nu - nu_star) / (1 - nu_star)) ** n


def _onset_domain(A, n, nu_star):
    # "zero" outside (the Domain default): below the onset no chain spans the
    # flow, so the law adds nothing, rather than being undefined there.
    return granosc.Domain(lower=nu_star)


LAW = granosc.LawSpec(
    name="power_contact",
    summary="force chains past nu_star with contact pressure A ((nu - nu_star)/(1 - nu_star))^n",
    parameters=(REFERENCE_PRESSURE, EXPONENT, CHAIN_ONSET),
    pressure=power_contact_pressure,
    domain=_onset_domain,
    role="contact",
    reference="granosc example plugin; n = 1 is Tan, Richard & Jenkins eq. 11",
)


@granosc.hookimpl
def granosc_register_laws(register):
    register(LAW)


@granosc.hookimpl
def granosc_register_scenarios(register):
    # Read here, not at import, so a missing data file is reported as this
    # plugin's registration failure and the host keeps working.
    register(
        granosc.Scenario.from_resource(
            __name__,
            SCENARIO_FILE,
            summary="paper fig. 6 set-up with power-law chains (n = 1.5) in place of the linear ones",
        )
    )
