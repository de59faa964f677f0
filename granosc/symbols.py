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
    "nu",
    "nu1",
    "w",
    "t",
    "s",
    "rho_s",
    "d",
    "g",
    "phi",
    "H0",
    "nu0",
    "T0",
    "p0",
    "LAYER_SYMBOLS",
    "symbol_for",
]

nu = sp.Symbol("nu", positive=True)
"""Volume fraction (absolute), dimensionless: the variable of every pressure law.

Examples
--------
>>> nu.is_positive
True
"""
nu1 = sp.Symbol("nu1", real=True)
"""Volume-fraction perturbation ``nu - nu0``, dimensionless (of either sign).

Examples
--------
>>> (nu - nu0).subs(nu, nu0 + nu1)
nu1
"""
w = sp.Symbol("w", real=True)
"""Rate of the perturbation ``d nu1/dt``, 1/s.

Examples
--------
>>> w.is_real, w.is_positive
(True, None)
"""
t = sp.Symbol("t", real=True)
"""Time, s.

Examples
--------
>>> t.is_real
True
"""
s = sp.Symbol("s", real=True)
"""Integration variable for potentials (a volume fraction).

Examples
--------
>>> sp.integrate(s, (s, 0, nu))
nu**2/2
"""

rho_s = sp.Symbol("rho_s", positive=True)
"""Grain material density, kg/m^3.

Examples
--------
>>> (rho_s * T0).is_positive  # the scale of a collisional pressure, Pa
True
"""
d = sp.Symbol("d", positive=True)
"""Grain diameter, m.

Examples
--------
>>> sp.sqrt(d**2)
d
"""
g = sp.Symbol("g", positive=True)
"""Gravitational acceleration, m/s^2.

Examples
--------
>>> sp.sqrt(g / d)  # the reduced frequency, 1/s
sqrt(g)/sqrt(d)
"""
phi = sp.Symbol("phi", positive=True)
"""Inclination of the flow, rad.

Examples
--------
>>> phi.is_positive
True
"""
H0 = sp.Symbol("H0", positive=True)
"""Steady depth of the layer, m.

Examples
--------
>>> sp.sqrt(H0**2)
H0
"""
nu0 = sp.Symbol("nu0", positive=True)
"""Steady-state volume fraction, dimensionless.

Examples
--------
>>> (nu0 + nu1).subs(nu1, 0)
nu0
"""
T0 = sp.Symbol("T0", positive=True)
"""Granular temperature of the steady state, m^2/s^2.

Examples
--------
>>> T0.is_positive
True
"""
p0 = sp.Symbol("p0", positive=True)
"""Steady pressure, Pa.

Examples
--------
>>> p0.is_positive
True
"""

LAYER_SYMBOLS: dict[str, sp.Symbol] = {sym.name: sym for sym in (rho_s, d, g, phi, H0, nu0, T0, p0)}
"""Symbols a law may use besides ``nu`` and its own parameters: the layer, by name.

Examples
--------
>>> LAYER_SYMBOLS["H0"] is H0, sorted(LAYER_SYMBOLS)
(True, ['H0', 'T0', 'd', 'g', 'nu0', 'p0', 'phi', 'rho_s'])
"""


def symbol_for(name: str, positive: bool) -> sp.Symbol:
    """The symbol granosc uses for a quantity called ``name``.

    Parameters
    ----------
    name : str
        A layer quantity (its symbol above) or a parameter's name.
    positive : bool
        For a name not of the layer: a positive symbol, else a real one.

    Examples
    --------
    >>> symbol_for("H0", False) is H0
    True
    >>> symbol_for("K", True).is_positive, symbol_for("c", False).is_positive
    (True, None)
    """
    if name in LAYER_SYMBOLS:
        return LAYER_SYMBOLS[name]
    return sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)
