"""The van der Waals test law of the tests of laws beyond the paper (issue 8).

``p = rho_s T0 (nu/(1 - b nu) - a nu^2)``, Pa: a classic van der Waals
equation of state in volume fraction, with a pole at ``1/b``, as a plugin
author would write it.  :func:`vdw_spec` makes it with no domain (granosc
must find the pole) or undefined past ``1/b`` (the edge moves with ``b``);
:func:`plugin` wraps specs in a plugin module for
:func:`granosc.testing.registered`.
"""

from __future__ import annotations

import types

import granosc
from granosc import hookimpl
from granosc.symbols import T0, nu, rho_s

__all__ = ["A", "B", "vdw_pressure", "vdw_spec", "plugin"]

#: The attraction, in units of ``rho_s T0``.
A = granosc.Parameter("a", "1", "attraction, in units of rho_s T0", lower=0.0)
#: The excluded volume per unit volume fraction: the pole is at ``1/b``.
B = granosc.Parameter("b", "1", "excluded volume per unit volume fraction", lower=0.0)


def vdw_pressure(a, b, **_):
    """``rho_s T0 (nu/(1 - b nu) - a nu^2)``, Pa."""
    return rho_s * T0 * (nu / (1 - b * nu) - a * nu**2)


def vdw_spec(name: str, capped: bool = False) -> granosc.LawSpec:
    """The law called ``name``: with no domain, or (``capped``) undefined past ``1/b``."""
    if capped:
        return granosc.LawSpec(
            name=name,
            summary="van der Waals in volume fraction, undefined past 1/b (test plugin)",
            parameters=(A, B),
            pressure=vdw_pressure,
            domain=lambda a, b: granosc.Domain(upper=1 / b, outside="undefined"),
        )
    return granosc.LawSpec(
        name=name,
        summary="van der Waals in volume fraction, no domain (test plugin)",
        parameters=(A, B),
        pressure=vdw_pressure,
    )


def plugin(*specs: granosc.LawSpec, module: str = "test_plugin_vdw") -> types.ModuleType:
    """A plugin module registering ``specs``."""
    mod = types.ModuleType(module)

    @hookimpl
    def granosc_register_laws(register):
        for spec in specs:
            register(spec)

    mod.granosc_register_laws = granosc_register_laws
    return mod
