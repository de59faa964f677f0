"""The shared sympy symbols of granosc.

Laws, relations and models build their expressions from these, so that the
same quantity is the same symbol everywhere.  Quantities that are positive by
nature carry ``positive=True``: sympy then simplifies ``sqrt(H0**2)`` and the
signs of eigenvalues.  Parameter symbols of laws are made by
:attr:`granosc.law.Parameter.symbol` with the same rule.

Examples
--------
>>> from granosc import symbols
>>> symbols.nu.is_positive, symbols.nu1.is_positive
(True, None)
>>> sorted(symbols.LAYER_SYMBOLS)
['H0', 'T0', 'd', 'g', 'nu0', 'p0', 'phi', 'rho_s']
>>> symbols.symbol_for("nu0", True) is symbols.nu0
True
"""

from __future__ import annotations

import sympy as sp

__all__ = [
    "nu", "nu1", "w", "t", "s",
    "rho_s", "d", "g", "phi", "H0", "nu0", "T0", "p0",
    "LAYER_SYMBOLS", "symbol_for",
]

#: volume fraction (absolute), dimensionless
nu = sp.Symbol("nu", positive=True)
#: volume-fraction perturbation ``nu - nu0``, dimensionless
nu1 = sp.Symbol("nu1", real=True)
#: rate of the perturbation ``d nu1/dt``, 1/s
w = sp.Symbol("w", real=True)
#: time, s
t = sp.Symbol("t", real=True)
#: integration variable for potentials
s = sp.Symbol("s", real=True)

#: grain material density, kg/m^3
rho_s = sp.Symbol("rho_s", positive=True)
#: grain diameter, m
d = sp.Symbol("d", positive=True)
#: gravitational acceleration, m/s^2
g = sp.Symbol("g", positive=True)
#: inclination of the flow, rad
phi = sp.Symbol("phi", positive=True)
#: steady depth of the layer, m
H0 = sp.Symbol("H0", positive=True)
#: steady-state volume fraction, dimensionless
nu0 = sp.Symbol("nu0", positive=True)
#: granular temperature of the steady state, m^2/s^2
T0 = sp.Symbol("T0", positive=True)
#: steady pressure, Pa
p0 = sp.Symbol("p0", positive=True)

#: Symbols a law may use besides ``nu`` and its own parameters: the layer.
LAYER_SYMBOLS: dict[str, sp.Symbol] = {
    sym.name: sym for sym in (rho_s, d, g, phi, H0, nu0, T0, p0)
}


def symbol_for(name: str, positive: bool) -> sp.Symbol:
    """The symbol granosc uses for a quantity called ``name``."""
    if name in LAYER_SYMBOLS:
        return LAYER_SYMBOLS[name]
    return sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)
