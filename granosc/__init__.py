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
registry, sympy with the first name that needs it (``granosc.Model``,
``granosc.symbols``, ...), and the solvers (scipy) on first use of a verb.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .errors import (
    AnalysisError,
    ConfigError,
    GranoscError,
    ParameterError,
    PluginError,
    UnknownNameError,
)

if TYPE_CHECKING:  # annotations only; at run time these load on first use (_LAZY)
    from .laws import Law, Relation
    from .plugin import hookimpl

__version__ = "0.1.0"

#: The verbs and result types of the analysis layer (scipy), by module.
_VERBS = {
    "solve": "granosc.analysis.oscillator",
    "Trajectory": "granosc.analysis.trajectory",
    "orbit": "granosc.analysis.orbits",
    "Orbit": "granosc.analysis.orbits",
    "OrbitKind": "granosc.analysis.orbits",
    "sweep": "granosc.analysis.sweep",
    "SweepResult": "granosc.analysis.sweep",
    "bifurcation": "granosc.analysis.bifurcation",
    "Bifurcation": "granosc.analysis.bifurcation",
    "run_experiment": "granosc.analysis.experiment",
    "Claim": "granosc.analysis.experiment",
    "ExperimentResult": "granosc.analysis.experiment",
}

#: Every public name that lives in a module importing sympy (the symbols, the
#: law types, the model) or scipy (the verbs), with its module, loaded on
#: first use by the module ``__getattr__``: ``import granosc``, and so
#: ``granosc --help`` and a cached ``granosc laws``, import neither.
#: ``symbols`` is the submodule itself.
_LAZY = {
    "symbols": "granosc.symbols",
    # the plugin machinery (pluggy, importlib.metadata: 50 ms) with the first plugin or registry that
    # asks: `granosc --help` never does, and a Ctrl-C while the command starts finds its watch sooner
    "hookimpl": "granosc.plugin",
    **dict.fromkeys(
        ("Construction", "Domain", "Law", "LawSpec", "LawSum", "Outside", "Parameter", "Relation", "Scenario"),
        "granosc.laws",
    ),
    **dict.fromkeys(("LAYER_PARAMETERS", "Layer", "Model", "contract"), "granosc.model"),
    **dict.fromkeys(
        ("DomainEdge", "Equilibrium", "EquilibriumAnalysis", "EquilibriumKind"), "granosc.analysis.results"
    ),
    **_VERBS,
}

__all__ = [  # noqa: PLE0604 (*_VERBS: the lazy verbs' names, the keys of a dict)
    "AnalysisError",
    "ConfigError",
    "GranoscError",
    "ParameterError",
    "PluginError",
    "UnknownNameError",
    "Construction",
    "Domain",
    "Law",
    "LawSpec",
    "LawSum",
    "Outside",
    "Parameter",
    "Relation",
    "Scenario",
    "LAYER_PARAMETERS",
    "Layer",
    "Model",
    "DomainEdge",
    "Equilibrium",
    "EquilibriumAnalysis",
    "EquilibriumKind",
    "hookimpl",
    "symbols",
    "law",
    "relation",
    "get_registry",
    "load_model",
    "scenario_model",
    "contract",
    *_VERBS,
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'granosc' has no attribute {name!r}")
    loaded = importlib.import_module(module)
    value = loaded if module == f"{__name__}.{name}" else getattr(loaded, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


def get_registry():
    """The process-wide plugin registry (loaded on first call).

    Returns
    -------
    granosc.plugin.Registry
        Every registered law, relation and scenario, with its plugin.

    Examples
    --------
    >>> import granosc
    >>> registry = granosc.get_registry()
    >>> "cubic" in registry.names("law")
    True
    """
    from .plugin import get_registry as _get

    return _get()


def law(
    name: str, construction: str | None = None, label: str | None = None, *, symbolic: bool = False, **values: Any
) -> Law:
    """An instance of the registered law ``name`` with parameter values (SI).

    Parameters
    ----------
    name : str
        A registered law (``"cubic"``, ``"linear_contact"``; ``granosc laws`` lists them).
    construction : str, optional
        How the law is stated (``"roots"``, ``"slopes"``); by default the
        first construction that takes every parameter given.
    label : str, optional
        Its name in a model (default: ``name``), for two laws of one kind.
    symbolic : bool
        Leave the parameters not given as sympy symbols (for symbolic analysis).
    **values : float, str or sympy expression
        Parameter values in SI units, or strings with a unit that needs no
        grains (``"30 GPa"``).

    Returns
    -------
    Law

    Raises
    ------
    granosc.UnknownNameError
        An unknown law, construction or parameter.
    granosc.ParameterError
        A missing or out-of-range value, or values that break a constraint
        (``nu_a < nu_b < nu_c``).

    Examples
    --------
    >>> import granosc
    >>> granosc.law("cubic", construction="slopes", nu_a=0.566, nu_c=0.667, s_a=4e4, s_c=6e4)
    Law('cubic': cubic[slopes](nu_a=0.566, nu_c=0.667, s_a=40000, s_c=60000))
    >>> granosc.law("cubic", symbolic=True).pressure
    C1*T0*rho_s*(nu - nu_a)*(nu - nu_b)*(nu - nu_c)
    """
    return get_registry().law(name, construction, label, symbolic=symbolic, **values)


def relation(name: str) -> Relation:
    """The registered relation ``name``.

    Parameters
    ----------
    name : str
        A registered relation (``"jenkins_berzi_temperature"``).

    Raises
    ------
    granosc.UnknownNameError
        No relation has that name.

    Examples
    --------
    >>> import granosc
    >>> T0 = granosc.relation("jenkins_berzi_temperature")
    >>> T0.quantity, T0.unit
    ('T0', 'm^2/s^2')
    """
    return get_registry().relation(name)


def load_model(path):
    """The model (and run settings) of a TOML model file; see :mod:`granosc.io.modelfile`.

    Parameters
    ----------
    path : str or path-like
        The model file.

    Returns
    -------
    granosc.io.modelfile.ModelFile
        ``.model`` and the run settings (``.initial``, ``.solve``, ...).

    Raises
    ------
    granosc.ConfigError
        The file cannot be read or does not describe a valid model (the
        message names the file, table, key, value and allowed range).

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "steeper.toml"
    >>> _ = path.write_text('[model]\\nextends = "fig6"\\n[flow]\\nphi = "18 deg"\\n')
    >>> granosc.load_model(path).model.layer.number("phi")  # rad
    0.3141592653589793
    """
    from .io.modelfile import load

    return load(path)


def scenario_model(name: str | None = None):
    """The model of a registered scenario (the default one without a name).

    Parameters
    ----------
    name : str, optional
        A registered scenario (``"fig6"``, ``"fig4"``); ``granosc laws`` lists them.

    Returns
    -------
    granosc.io.modelfile.ModelFile
        ``.model`` and the run settings of the scenario's file.

    Raises
    ------
    granosc.UnknownNameError
        No scenario has that name.

    Examples
    --------
    >>> import granosc
    >>> fig6 = granosc.scenario_model("fig6")
    >>> fig6.model.layer.number("nu0"), [law.name for law in fig6.model.laws]
    (0.6, ['cubic', 'linear_contact'])
    """
    from .io.modelfile import load_scenario

    return load_scenario(name)
