"""granosc: equation-of-state models of dense granular flows.

Pressure laws are symbolic components registered through pluggy; a model is a
sum of laws about a steady state; sympy derives its equilibria, Jacobian and
linear stability.  Start with::

    import granosc
    cubic = granosc.law("cubic", nu_a=0.566, nu_b=0.600, nu_c=0.667, C1=1.16e7)
    layer = granosc.Layer(d=0.4e-3, rho_s=2500, g=9.81, phi="17.5 deg", H0=0.016, nu0=0.600)
    model = granosc.Model(cubic, layer)
    print(model.equilibria())
    print(granosc.orbit(model, 0.601))

Nothing is discovered at import time: the plugins load on first use of the
registry, and the solvers (scipy) load on first use of a verb.
"""

from __future__ import annotations

import importlib
from typing import Any

from . import symbols
from .analysis.results import DomainEdge, Equilibrium, EquilibriumAnalysis, EquilibriumKind
from .errors import (
    AnalysisError,
    ConfigError,
    GranoscError,
    ParameterError,
    PluginError,
    UnknownNameError,
)
from .laws import Construction, Domain, Law, LawSpec, LawSum, Outside, Parameter, Relation, Scenario
from .model import LAYER_PARAMETERS, Layer, Model, contract
from .plugin import hookimpl

__version__ = "0.1.0"

#: The verbs and result types that live in the analysis layer, loaded on
#: first use so that ``import granosc`` does not import scipy.
_LAZY = {
    "solve": "granosc.analysis.oscillator", "Trajectory": "granosc.analysis.trajectory",
    "orbit": "granosc.analysis.orbits", "Orbit": "granosc.analysis.orbits", "OrbitKind": "granosc.analysis.orbits",
    "sweep": "granosc.analysis.sweep", "SweepResult": "granosc.analysis.sweep",
    "bifurcation": "granosc.analysis.bifurcation", "Bifurcation": "granosc.analysis.bifurcation",
    "run_experiment": "granosc.analysis.experiment", "Claim": "granosc.analysis.experiment",
    "ExperimentResult": "granosc.analysis.experiment",
}

__all__ = [
    "AnalysisError", "ConfigError", "GranoscError", "ParameterError", "PluginError", "UnknownNameError",
    "Construction", "Domain", "Law", "LawSpec", "LawSum", "Outside", "Parameter", "Relation", "Scenario",
    "LAYER_PARAMETERS", "Layer", "Model", "DomainEdge", "Equilibrium", "EquilibriumAnalysis", "EquilibriumKind",
    "hookimpl", "symbols", "law", "relation", "get_registry", "load_model", "scenario_model", "contract",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'granosc' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


def get_registry():
    """The process-wide plugin registry (loaded on first call)."""
    from .plugin import get_registry as _get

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
    """The model (and run settings) of a TOML model file; see :mod:`granosc.io.modelfile`."""
    from .io.modelfile import load

    return load(path)


def scenario_model(name: str | None = None):
    """The model of a registered scenario (the default one without a name)."""
    from .io.modelfile import load_scenario

    return load_scenario(name)
