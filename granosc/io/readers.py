"""One small reader per table of a model file.

Each ``read_<table>`` function takes its :class:`~granosc.io.table.Table`
(and only what it needs besides: the reduced units, the registry, the model
built so far) and returns SI values or a settings dataclass
(:mod:`granosc.io.settings`); every message comes from the ``Table``.
:func:`granosc.io.modelfile.loads` calls them in the order a file is read:
``[model]``, ``[grains]``, ``[flow]``, ``[[laws]]``, ``[contraction]``,
``[initial]``, ``[solve]``, ``[experiment]``, ``[booming]``.

Why one module and not a package with one module per table: the readers are
10 to 50 lines each, share the same three helpers, and read best side by
side; a ``tables/`` subpackage would be nine files of imports around them
(and one more entry in the package list of ``pyproject.toml``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError, GranoscError, clip
from ..laws import Law, Parameter, Relation
from ..model.contraction import ContractionRule, contract
from ..model.layer import LAYER_PARAMETERS
from ..model.model import Model
from ..numeric.integrators import ATOL_MAX, ATOL_MIN, RTOL_MAX, RTOL_MIN, check_method
from ..units import ReducedUnits, is_quantity
from . import roles
from .settings import BoomingSettings, ExperimentSettings, InitialState, SolveSettings
from .table import Table, suggestion

if TYPE_CHECKING:
    from ..plugin import Registry

__all__ = [
    "TABLES",
    "GRAIN_KEYS",
    "FLOW_LAYER_KEYS",
    "INITIAL",
    "SOLVE",
    "MODEL_KEYS",
    "EXPERIMENT_KEYS",
    "BOOMING_KEYS",
    "check_top_level",
    "read_model",
    "read_grains",
    "grain_units",
    "read_flow",
    "read_laws",
    "read_contraction",
    "read_initial",
    "read_solve",
    "read_experiment",
    "read_booming",
    "plugins_off",
    "MAX_STEPS_CEILING",
]

#: The tables of a model file, in the order the reference lists them.
TABLES = ("model", "grains", "flow", "laws", "contraction", "initial", "solve", "experiment", "booming")
MODEL_KEYS = ("name", "description", "extends")
GRAIN_KEYS = ("d", "rho_s", "g")
#: The layer quantities ``[flow]`` takes (besides the inputs of the relations that provide the others).
FLOW_LAYER_KEYS = ("phi", "H0", "nu0", "T0", "p0")
LAW_KEYS = ("law", "construction", "label", "subtract_steady")

INITIAL: dict[str, Parameter] = {
    "nu": Parameter("nu", "1", "initial volume fraction", lower=0.0, upper=1.0),
    "nu1": Parameter("nu1", "1", "initial perturbation nu - nu0", lower=-1.0, upper=1.0),
    "rate": Parameter("rate", "1/s", "initial rate d nu1/dt"),
}
SOLVE: dict[str, Parameter] = {
    "duration": Parameter("duration", "s", "time to integrate", lower=0.0),
    "periods": Parameter("periods", "1", "number of periods to integrate", lower=0.0),
    "rtol": Parameter(
        "rtol",
        "1",
        "relative tolerance of the integrator",
        lower=RTOL_MIN,
        upper=RTOL_MAX,
        lower_open=False,
        upper_open=False,
    ),
    "atol": Parameter(
        "atol",
        "1",
        "absolute tolerance of the integrator",
        lower=ATOL_MIN,
        upper=ATOL_MAX,
        lower_open=False,
        upper_open=False,
    ),
    "max_step": Parameter("max_step", "s", "largest time step", lower=0.0),
}
#: The largest ``[solve] max_steps`` a file may ask for: a bound on the bound,
#: so that a typo of digits is not a run of days (1e9 steps is about 130 GB).
MAX_STEPS_CEILING = 10**9
EXPERIMENT_KEYS = ("figure", "title", "vary", "values", "perturbations", "assumptions")
#: ``[booming]`` keys; ``G``, ``psi`` and ``contacts`` are the inputs ``G``, ``psi``, ``k`` of the stiffness relation.
BOOMING_KEYS = ("G", "psi", "contacts", "band", "stiffness")
_BOOMING_INPUTS = {"G": "G", "psi": "psi", "contacts": "k"}
_ABOUT = Parameter("about", "1", "origin of the map", lower=0.0, upper=1.0)
_SCALE = Parameter("scale", "1", "contraction scale", lower=0.0)
_BAND = Parameter("band", "1/s", "booming frequency band", lower=0.0)


def _detail(names: tuple[str, ...]) -> dict[str, str]:
    # "key 'rho_s' is missing (grain material density, kg/m^3)"
    return {k: f" ({LAYER_PARAMETERS[k].description}, {LAYER_PARAMETERS[k].unit})" for k in names}


def check_top_level(top: Table) -> None:
    """Every key of the document names one of :data:`TABLES`."""
    for key in top:
        if key not in TABLES:
            raise top.fail(
                f"unknown table or key {clip(repr(key))} at the top level{suggestion(key, TABLES)}; "
                f"expected tables {', '.join('[' + t + ']' for t in TABLES)}"
            )


def read_model(table: Table) -> dict[str, str]:
    """``[model]``: ``name``, ``description`` (strings; ``extends`` was resolved already)."""
    for key, _ in table.items(MODEL_KEYS):
        table.string(key)
    return {k: table[k] for k in ("name", "description") if k in table}


def read_grains(table: Table) -> dict[str, float]:
    """``[grains]``: ``d`` (m), ``rho_s`` (kg/m^3), ``g`` (m/s^2), all required, SI."""
    values = {key: table.quantity(key, LAYER_PARAMETERS[key], None) for key, _ in table.items(GRAIN_KEYS)}
    table.require(*GRAIN_KEYS, detail=_detail(GRAIN_KEYS))
    return values


def grain_units(table: Table, grains: Mapping[str, float], registry: Registry) -> ReducedUnits:
    """The reduced units (``d``, ``mg/d``, ...) of the ``[grains]`` just read."""
    try:
        return roles.reduced_units(registry, d=grains["d"], g=grains["g"], rho_s=grains["rho_s"])
    except GranoscError as exc:
        raise table.fail(str(exc)) from None


def plugins_off(registry: Registry) -> str:
    """``"; plugin kinetic (granosc) is disabled (GRANOSC_DISABLE_PLUGINS): ..."``
    naming the plugins that are not loaded, for a message about an unknown
    key or law that one of them may provide; ``""`` when every plugin is loaded."""
    off = [p for p in registry.plugins() if p.status != "loaded"]
    if not off:
        return ""
    why = {"disabled": "disabled by GRANOSC_DISABLE_PLUGINS", "skipped": "skipped (it failed to load)"}
    listed = ", ".join(f"{p.name} ({p.distribution}, {why.get(str(p.status), str(p.status))})" for p in off)
    return (
        f"; not loaded: plugin{'s' if len(off) > 1 else ''} {listed}: the laws, relations and keys "
        f"{'they' if len(off) > 1 else 'it'} would provide are unknown while off (see 'granosc plugins')"
    )


def _relation_parameters(registry: Registry) -> dict[str, Parameter]:
    # only relations that compute layer quantities read [flow] (e, c_hat, y_over_H)
    out: dict[str, Parameter] = {}
    for rel in registry.relations():
        if rel.provides:
            for p in rel.parameters:
                if p.name not in LAYER_PARAMETERS and p.name not in out:
                    out[p.name] = p
    return out


def read_flow(
    table: Table, units: ReducedUnits, registry: Registry
) -> tuple[dict[str, float | Fraction], dict[str, float]]:
    """``[flow]``: ``(layer quantities, relation inputs)``, SI.

    ``H0`` and ``nu0`` are required; ``phi``, ``T0``, ``p0`` optional; the
    other keys are inputs of the relations that provide a missing layer
    quantity (``e``, ``c_hat`` of the temperature relation).
    """
    options = _relation_parameters(registry)
    allowed = list(FLOW_LAYER_KEYS) + sorted(options)
    layer: dict[str, float | Fraction] = {}
    inputs: dict[str, float] = {}
    for key in table:
        if key not in allowed:
            raise table.unknown(key, allowed, "expected " + ", ".join(allowed) + plugins_off(registry))
    for key, _ in table.items(allowed):
        if key in FLOW_LAYER_KEYS:
            layer[key] = table.quantity(key, LAYER_PARAMETERS[key], units, exact=True)
        else:
            inputs[key] = table.quantity(key, options[key], units)
    table.require("H0", "nu0", detail=_detail(("H0", "nu0")))
    return layer, inputs


def read_laws(top: Table, units: ReducedUnits, registry: Registry) -> list[Law]:
    """``[[laws]]``: at least one law, each a registered law with its parameters."""
    entries = top.get("laws")
    if entries is None:
        raise top.fail("no [[laws]]: a model needs at least one law")
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise top.fail("'laws' must be an array of tables, [[laws]], one per law")
    if not entries:
        raise top.fail("no [[laws]]: a model needs at least one law")
    return [
        _read_law(Table(top.source, f"[[laws]] #{i}", entry), units, registry)
        for i, entry in enumerate(entries, start=1)
    ]


def _read_law(table: Table, units: ReducedUnits, registry: Registry) -> Law:
    name = table.get("law")
    if name is None:
        raise table.fail("key 'law' is missing: which law is it?")
    if not isinstance(name, str):
        raise table.fail(f"law = {clip(repr(name))}: expected a law name (a string)")
    try:
        spec = registry.law_spec(name)
    except GranoscError as exc:
        raise table.fail(str(exc) + plugins_off(registry)) from None
    table = table.at(f"{table.where} ({name})")
    subtract = table.boolean("subtract_steady", True)
    construction = table.string("construction")
    label = table.identifier("label", "letters, digits, _")
    given = {k: v for k, v in table.items() if k not in LAW_KEYS}
    try:
        c = spec.construction(construction, given)
    except GranoscError as exc:
        raise table.fail(str(exc)) from None
    values: dict[str, Any] = {}  # the law's parameters, passed to make() by name
    for key, value in given.items():
        try:
            param = c.parameter(key)
        except GranoscError as exc:
            raise table.fail(f"construction {c.name!r}: {exc}") from None
        values[key] = table.number(value, param, units, exact=True)
    try:
        return spec.make(c.name, label, owner=table.where, subtract_steady=subtract, **values)
    except GranoscError as exc:
        raise ConfigError(f"{table.source}: {exc}") from None


def read_contraction(table: Table, units: ReducedUnits, registry: Registry, model: Model) -> Model:
    """``[contraction]``: ``model`` with its axis contracted by ``scale`` or
    by the relation ``rule`` (inputs: numbers or model quantities); ``model``
    itself without the table."""
    if not table:
        return model
    about = table.quantity("about", _ABOUT, units) if "about" in table else None
    description = table.string("description", "")
    table.one_of("scale", "rule", both=_SCALE_OR_RULE, neither=_SCALE_OR_RULE)
    try:
        if "scale" in table:
            extra = set(table) - {"scale", "about", "description"}
            if extra:
                raise table.unknown(
                    sorted(extra)[0], ("scale", "about", "description"), "with scale: about, description"
                )
            scale = table.quantity("scale", _SCALE, units)
            return contract(model, scale, about=about, description=description)
        return contract(model, rule=_contraction_rule(table, units, registry), about=about, description=description)
    except ConfigError:
        raise
    except GranoscError as exc:
        raise table.fail(str(exc)) from None


_SCALE_OR_RULE = "give scale (a number) or rule (a relation name), not both or neither"


def _contraction_rule(table: Table, units: ReducedUnits, registry: Registry) -> ContractionRule:
    name = table["rule"]
    if not isinstance(name, str):
        raise table.fail(f"rule = {clip(repr(name))}: expected a relation name")
    rel = registry.relation(name)
    inputs: list[tuple[str, Any]] = []
    for p in rel.parameters:
        if p.name not in table:
            if p.default is None:
                raise table.fail(
                    f"rule {name} needs {p.name} ({p.description}, {p.unit}): a number or the name of a model quantity"
                )
            continue
        value = table[p.name]
        # a model quantity ("nu0", "linear_contact.K") or a value ("2e5 mg/d")
        if isinstance(value, str) and (value in LAYER_PARAMETERS or ("." in value and not is_quantity(value))):
            inputs.append((p.name, value))
        else:
            inputs.append((p.name, table.number(value, p, units)))
    allowed = ("rule", "about", "description") + rel.parameter_names
    extra = set(table) - set(allowed)
    if extra:
        raise table.unknown(sorted(extra)[0], allowed, f"rule {name} takes {', '.join(rel.parameter_names)}")
    return ContractionRule(name, tuple(inputs))


def read_initial(table: Table, units: ReducedUnits) -> InitialState | None:
    """``[initial]``: ``nu`` or ``nu1`` (exactly one) and ``rate`` (1/s); ``None`` without the table."""
    if not table:
        return None
    values = {key: table.quantity(key, INITIAL[key], units) for key, _ in table.items(tuple(INITIAL))}
    table.one_of("nu", "nu1", neither="give the starting volume fraction as nu or nu1")
    return InitialState(**values)


def read_solve(table: Table, units: ReducedUnits) -> SolveSettings | None:
    """``[solve]``: ``duration`` (s) or ``periods``, tolerances, ``method``; ``None`` without the table."""
    if not table:
        return None
    values: dict[str, Any] = {}
    for key, value in table.items(tuple(SOLVE) + ("method", "max_steps")):
        if key == "max_steps":
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_STEPS_CEILING:
                raise table.fail(
                    f"max_steps = {clip(repr(value))}: expected a whole number from 1 to {MAX_STEPS_CEILING:.0e}"
                )
            values[key] = value
        elif key == "method":
            try:
                values[key] = check_method(value)
            except GranoscError as exc:
                raise table.fail(str(exc)) from None
        else:
            values[key] = table.quantity(key, SOLVE[key], units)
    table.one_of("duration", "periods", required=False)
    if "periods" in values and not math.isfinite(values["periods"]):
        raise table.fail("periods must be finite")
    return SolveSettings(**values)


def read_experiment(table: Table, units: ReducedUnits, model: Model, initial: Table) -> ExperimentSettings | None:
    """``[experiment]``: what varies over which values, and the starts; ``None``
    without the table.  ``initial`` is the file's ``[initial]`` (the start
    of every run when there are no ``perturbations``)."""
    if not table:
        return None
    table.allow(*EXPERIMENT_KEYS)
    table.require("figure", "vary", "values")
    figure, title, vary = table.string("figure"), table.string("title", ""), table.string("vary")
    assert figure is not None and vary is not None  # required above
    table.identifier("figure", "it names the file")
    param = _varied_parameter(table, vary, model)
    values = table["values"]
    if not isinstance(values, list) or not values:
        raise table.fail(f"values = {clip(repr(values))}: expected a non-empty array")
    at = table.at(f"{table.where} values")
    numbers = tuple(at.number(v, param, units) for v in values)
    perturbations = table.get("perturbations", [])
    if not isinstance(perturbations, list):
        raise table.fail(f"perturbations = {clip(repr(perturbations))}: expected an array of nu1 values")
    at = table.at(f"{table.where} perturbations")
    starts = tuple(at.number(v, INITIAL["nu1"], units) for v in perturbations)
    if not starts and not initial:
        raise table.fail("give perturbations, or an [initial] table for every run")
    assumptions = table.get("assumptions", [])
    if not isinstance(assumptions, list) or not all(isinstance(a, str) for a in assumptions):
        raise table.fail("assumptions must be an array of strings")
    return ExperimentSettings(
        figure=figure,
        title=title,
        vary=vary,
        values=numbers,
        labels=tuple(str(v) for v in values),
        perturbations=starts,
        assumptions=tuple(assumptions),
    )


def _varied_parameter(table: Table, vary: str, model: Model) -> Parameter:
    if vary in LAYER_PARAMETERS or "." in vary:
        try:
            return model.quantity(vary, role="quantity to vary").parameter
        except GranoscError as exc:
            raise table.fail(f"vary = {clip(repr(vary))}: {exc}") from None
    laws = [law.label for law in model.laws]
    raise table.fail(
        f"vary = {clip(repr(vary))}: expected a layer quantity ({', '.join(LAYER_PARAMETERS)}) "
        f"or <law label>.<parameter> with a label among {', '.join(laws)}"
    )


def read_booming(table: Table, units: ReducedUnits, registry: Registry) -> BoomingSettings | None:
    """``[booming]``: the grain material ``G`` (Pa), ``psi``, ``contacts``,
    the ``band`` ``[low, high]`` (Hz), all required, and optionally the
    ``stiffness`` relation; ``None`` without the table.

    Without ``stiffness`` the relation is the one registered that gives a
    contact stiffness from the material (:data:`roles.CONTACT_STIFFNESS`);
    its parameters ``G``, ``psi``, ``k`` check the values.
    """
    if not table:
        return None
    rel = _stiffness_relation(table, registry)
    params = {p.name: p for p in rel.parameters}
    values: dict[str, Any] = {"stiffness": rel.name}
    for key, value in table.items(BOOMING_KEYS):
        if key in _BOOMING_INPUTS:
            values[key] = table.quantity(key, params[_BOOMING_INPUTS[key]], units)
        elif key == "band":
            if not isinstance(value, list) or len(value) != 2:
                raise table.fail(f"band = {clip(repr(value))}: expected two frequencies, [low, high]")
            band = tuple(table.number(v, _BAND, units) for v in value)
            if not band[0] < band[1]:
                raise table.fail(f"band = {clip(repr(value))}: expected low < high")
            values["band"] = band
    table.require("G", "psi", "contacts", "band")
    return BoomingSettings(**values)


def _stiffness_relation(table: Table, registry: Registry) -> Relation:
    name = table.get("stiffness")
    if name is None:
        try:
            return roles.relation_for(
                registry, roles.CONTACT_STIFFNESS, choose='name one with stiffness = "<relation>"'
            )
        except GranoscError as exc:
            raise table.fail(str(exc)) from None
    if not isinstance(name, str):
        raise table.fail(f"stiffness = {clip(repr(name))}: expected a relation name")
    try:
        rel = registry.relation(name)
    except GranoscError as exc:
        raise table.fail(f"stiffness: {exc}") from None
    try:
        return roles.check_role(rel, roles.CONTACT_STIFFNESS)
    except GranoscError as exc:
        raise table.fail(f"stiffness = {clip(repr(name))}: {exc}") from None
