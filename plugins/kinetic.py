"""Kinetic theory of dense inclined flows: temperature and steady pressure.

Relations of Jenkins & Berzi as used by Tan, Richard & Jenkins (paper eqs.
2-3):

* ``restitution_function``: ``J(e)``;
* ``jenkins_berzi_temperature``: the depth-averaged steady temperature ``T0``
  (provides ``T0`` when a model does not give it);
* ``hydrostatic_pressure``: ``p0 = (H - y) rho_s nu0 g cos(phi)``, taken at a
  height ``y = y_over_H * H`` above the base, mid-depth by default (provides
  ``p0``).

The paper's values ``e = 0.60`` and ``c_hat = 0.50`` are the defaults here and
nowhere else.
"""

from __future__ import annotations

import sympy as sp

from granosc import LAYER_PARAMETERS, Parameter, Relation, hookimpl

RESTITUTION = Parameter(
    "e",
    "1",
    "effective coefficient of restitution (inelastic, frictional grains)",
    default=0.60,
    lower=0.0,
    upper=1.0,
)
C_HAT = Parameter("c_hat", "1", "fitted parameter of the extended kinetic theory", default=0.50, lower=0.0)
Y_OVER_H = Parameter(
    "y_over_H",
    "1",
    "height above the base, as a fraction of the depth, where p0 is taken",
    default=0.5,
    lower=0.0,
    upper=1.0,
    lower_open=False,
)


def restitution_function(e):
    """``J(e)``, dimensionless (Jenkins & Berzi)."""
    return (1 + e) / 2 + sp.pi / 4 * (3 * e - 1) * (1 + e) ** 2 / (24 - (1 - e) * (11 - e))


def jenkins_berzi_temperature(e, c_hat, phi, H0, g):
    """Depth-averaged steady granular temperature ``T0``, m^2/s^2 (paper eq. 2)."""
    J = restitution_function(e)
    return (
        ((25 * sp.pi ** sp.Rational(3, 2) / 192) * c_hat / J**2) ** 3
        * (1 + e) ** 5
        / (1 - e) ** 3
        * sp.tan(phi) ** 9
        * H0
        * g
        * sp.cos(phi)
        / 4
    )


def hydrostatic_pressure(rho_s, nu0, g, phi, H0, y_over_H):
    """Steady pressure ``(H - y) rho_s nu0 g cos(phi)`` at ``y = y_over_H H``, Pa (paper eq. 3)."""
    return (1 - y_over_H) * H0 * rho_s * nu0 * g * sp.cos(phi)


_L = LAYER_PARAMETERS

RELATIONS = (
    Relation(
        name="restitution_function",
        quantity="J",
        unit="1",
        summary="J(e) of Jenkins & Berzi's extended kinetic theory",
        parameters=(RESTITUTION,),
        formula=restitution_function,
        reference="Tan, Richard & Jenkins, text after eq. 2; Jenkins & Berzi",
    ),
    Relation(
        name="jenkins_berzi_temperature",
        quantity="T0",
        unit="m^2/s^2",
        summary="depth-averaged steady granular temperature of a dense inclined flow",
        parameters=(RESTITUTION, C_HAT, _L["phi"], _L["H0"], _L["g"]),
        formula=jenkins_berzi_temperature,
        provides=True,
        reference="Tan, Richard & Jenkins eq. 2; Jenkins & Berzi",
    ),
    Relation(
        name="hydrostatic_pressure",
        quantity="p0",
        unit="Pa",
        summary="steady pressure (H - y) rho_s nu0 g cos(phi) at a height y above the base",
        parameters=(_L["rho_s"], _L["nu0"], _L["g"], _L["phi"], _L["H0"], Y_OVER_H),
        formula=hydrostatic_pressure,
        provides=True,
        reference="Tan, Richard & Jenkins, text before eq. 2",
    ),
)


@hookimpl
def granosc_register_relations(register):
    for relation in RELATIONS:
        register(relation)
