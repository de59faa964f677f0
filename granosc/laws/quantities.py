"""The layer quantities as parameters: name, SI unit, description and valid range.

The symbols a law may use besides ``nu`` and its own parameters are the layer
(:data:`granosc.symbols.LAYER_SYMBOLS`); this is the one table of their units
and ranges, used by the layer to validate values and by the plugin registry to
check the dimension of each law's pressure.
"""

from __future__ import annotations

import math

from .. import symbols
from .parameter import Parameter

__all__ = ["LAYER_PARAMETERS"]

#: The layer quantities, their units and valid ranges (no defaults: a model
#: states its own).
LAYER_PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter("d", "m", "grain diameter", lower=0.0),
        Parameter("rho_s", "kg/m^3", "grain material density", lower=0.0),
        Parameter("g", "m/s^2", "gravitational acceleration", lower=0.0),
        Parameter("phi", "rad", "inclination of the flow", lower=0.0, upper=math.pi / 2),
        Parameter("H0", "m", "steady depth of the layer", lower=0.0),
        Parameter("nu0", "1", "steady-state volume fraction", lower=0.0, upper=1.0),
        Parameter("T0", "m^2/s^2", "granular temperature of the steady state", lower=0.0),
        Parameter("p0", "Pa", "steady pressure (for contact laws)", lower=0.0),
    )
}
"""The layer quantities by name: each a :class:`Parameter` with its SI unit
and valid range (``d`` in m, ``rho_s`` in kg/m^3, ``phi`` in rad, ...).

Examples
--------
>>> sorted(LAYER_PARAMETERS)
['H0', 'T0', 'd', 'g', 'nu0', 'p0', 'phi', 'rho_s']
>>> LAYER_PARAMETERS["phi"].unit, LAYER_PARAMETERS["phi"].range_text()
('rad', '0 < phi < 1.5708')
"""
assert set(LAYER_PARAMETERS) == set(symbols.LAYER_SYMBOLS)
