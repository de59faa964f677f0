"""granosc: equation-of-state models of dense granular flows.

Pressure laws are symbolic components registered through pluggy; a model is a
sum of laws about a steady state; sympy derives its equilibria, Jacobian and
linear stability.  Start with::

    import granosc
    cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16e7)
    layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
    model = granosc.Model(cubic, layer)
    print(model.equilibria())

Nothing is discovered at import time: the plugins load on first use of the
registry.
"""

from __future__ import annotations

from typing import Any

from . import symbols
from .errors import (
    AnalysisError,
    ConfigError,
    GranoscError,
    ParameterError,
    PluginError,
    UnknownNameError,
)
from .plugin.hookspecs import hookimpl
from .laws import Construction, Domain, Law, LawSpec, LawSum, Parameter, Relation
from .model.layer import LAYER_PARAMETERS, Layer
from .model.model import Model
from .analysis.results import DomainEdge, Equilibrium, EquilibriumAnalysis
from .laws import Scenario

__version__ = "0.1.0"

__all__ = [
    "AnalysisError", "ConfigError", "GranoscError", "ParameterError", "PluginError", "UnknownNameError",
    "Construction", "Domain", "Law", "LawSpec", "LawSum", "Parameter", "Relation", "Scenario",
    "LAYER_PARAMETERS", "Layer", "Model", "DomainEdge", "Equilibrium", "EquilibriumAnalysis",
    "hookimpl", "symbols", "law", "relation", "get_registry", "load_model", "scenario_model",
]


def get_registry():
    """The process-wide plugin registry (loaded on first call)."""
    from .plugin.registry import get_registry as _get

    return _get()


def law(name: str, construction: str | None = None, label: str | None = None, *,
        symbolic: bool = False, **values: Any) -> Law:
    """An instance of the registered law ``name`` with parameter values (SI).

    ``granosc.law("cubic", construction="slopes", nu_a=0.566, nu_c=0.667, s_a=4e4, s_c=6e4)``
    """
    return get_registry().law(name, construction, label, symbolic=symbolic, **values)


def relation(name: str) -> Relation:
    """The registered relation ``name``."""
    return get_registry().relation(name)


def load_model(path):
    """The model (and run settings) of a TOML model file; see :mod:`granosc.config`."""
    from .io.modelfile import load

    return load(path)


def scenario_model(name: str | None = None):
    """The model of a registered scenario (the default one without a name)."""
    from .io.modelfile import load_scenario

    return load_scenario(name)
