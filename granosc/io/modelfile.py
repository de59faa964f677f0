"""Model files: TOML -> :class:`~granosc.Model` and run settings.

A model file names laws and gives numbers; that is all it can do (nothing in
it is evaluated as code).  Layout::

    [model]                 # optional
    name = "fig6"
    description = "..."
    # extends = "fig6"      # start from a registered scenario; tables here update it

    [grains]
    d = "0.4 mm"            # grain diameter
    rho_s = "2500 kg/m^3"   # material density
    g = "9.81 m/s^2"

    [flow]
    phi = "17.5 deg"        # inclination
    H0 = "40 d"             # steady depth
    nu0 = 0.600             # steady volume fraction
    e = 0.6                 # parameters of the relations that compute T0, p0
    c_hat = 0.5
    # T0 = "4.9e-3 g d"     # optional: overrides the Jenkins-Berzi relation
    # p0 = "80 Pa"          # optional: overrides the hydrostatic relation

    [[laws]]
    law = "cubic"           # a registered law
    construction = "roots"  # optional; otherwise chosen from the keys
    # label = "cubic"       # optional name in reports (default: the law's)
    # subtract_steady = false  # optional: take the law as written, not minus its value at nu0
    nu_a = 0.566
    ...

    [initial]               # optional, for the solver
    nu = 0.6006             # or nu1 = ..., and rate = "0 1/s"

    [solve]                 # optional, for the solver
    periods = 20            # or duration = "0.5 s"
    rtol = 1e-10

A value is a number in SI units or a string with a unit: ``"0.4 mm"``,
``"40 d"``, ``"17.5 deg"``, ``"2e5 mg/d"``, ``"0.5 s"``.  Every error names the
file, the table, the key, the value and what was expected.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError, GranoscError
from ..numeric.integrators import check_method
from ..laws import Parameter
from ..model.layer import LAYER_PARAMETERS, Layer
from ..model.model import Model
from ..units import ReducedUnits, parse_quantity
from ..plugin import default_registry

__all__ = ["ModelFile", "InitialState", "SolveSettings", "ExperimentSettings", "load", "loads", "load_scenario",
           "BoomingSettings"]

_TABLES = ("model", "grains", "flow", "laws", "contraction", "initial", "solve", "experiment", "booming")
_GRAIN_KEYS = ("d", "rho_s", "g")
_FLOW_LAYER_KEYS = ("phi", "H0", "nu0", "T0", "p0")

_INITIAL = {
    "nu": Parameter("nu", "1", "initial volume fraction", lower=0.0, upper=1.0),
    "nu1": Parameter("nu1", "1", "initial perturbation nu - nu0", lower=-1.0, upper=1.0),
    "rate": Parameter("rate", "1/s", "initial rate d nu1/dt"),
}
_SOLVE = {
    "duration": Parameter("duration", "s", "time to integrate", lower=0.0),
    "periods": Parameter("periods", "1", "number of periods to integrate", lower=0.0),
    "rtol": Parameter("rtol", "1", "relative tolerance of the integrator", lower=0.0, upper=1.0),
    "atol": Parameter("atol", "1", "absolute tolerance of the integrator", lower=0.0),
    "max_step": Parameter("max_step", "s", "largest time step", lower=0.0),
}


@dataclass(frozen=True)
class InitialState:
    """The ``[initial]`` table: start at ``nu`` (or ``nu0 + nu1``) with ``rate`` (1/s)."""

    nu: float | None = None
    nu1: float | None = None
    rate: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"nu": self.nu, "nu1": self.nu1, "rate": self.rate}


@dataclass(frozen=True)
class SolveSettings:
    """The ``[solve]`` table (``duration`` in s or a number of ``periods``)."""

    duration: float | None = None
    periods: float | None = None
    rtol: float | None = None
    atol: float | None = None
    max_step: float | None = None
    method: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("duration", "periods", "rtol", "atol", "max_step", "method")}


@dataclass(frozen=True)
class ExperimentSettings:
    """The ``[experiment]`` table: a family of runs of one model.

    Attributes
    ----------
    figure : str
        Name of the figure (``fig4``): ``granosc reproduce`` writes ``<figure>.png``.
    title : str
        What the experiment shows.
    vary : str
        What changes from curve to curve: a layer quantity (``"nu0"``) or a
        law parameter as ``"<law label>.<parameter>"`` (``"linear_contact.K"``).
    values : tuple of float
        Its values, SI.
    labels : tuple of str
        The values as written in the file (for legends).
    perturbations : tuple of float
        Starts ``nu1`` (about each curve's ``nu0``), one run each; empty: the
        ``[initial]`` table.
    assumptions : tuple of str
        What the paper leaves open and how this file reads it.
    """

    figure: str
    title: str
    vary: str
    values: tuple[float, ...]
    labels: tuple[str, ...]
    perturbations: tuple[float, ...] = ()
    assumptions: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {"figure": self.figure, "title": self.title, "vary": self.vary, "values": list(self.values),
                "labels": list(self.labels), "perturbations": list(self.perturbations),
                "assumptions": list(self.assumptions)}


@dataclass(frozen=True)
class BoomingSettings:
    """The ``[booming]`` table: bulk grain material and the band to aim at.

    ``G`` (Pa) and ``psi`` are the grain material's shear modulus and Poisson
    ratio, ``contacts`` the mean number of contacts per particle, ``band``
    the frequency band (Hz) of booming sand.
    """

    G: float
    psi: float
    contacts: float
    band: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        return {"G": self.G, "psi": self.psi, "contacts": self.contacts, "band_hz": list(self.band)}


@dataclass(frozen=True)
class ModelFile:
    """What a model file holds: the model and the run settings."""

    model: Model
    source: str
    name: str = ""
    description: str = ""
    initial: InitialState | None = None
    solve: SolveSettings | None = None
    experiment: ExperimentSettings | None = None
    booming: BoomingSettings | None = None
    units: ReducedUnits | None = None
    raw: dict = field(default_factory=dict, repr=False)

    def start(self, model=None) -> tuple[float, float]:
        """``(nu, rate)`` of ``[initial]`` on the axis of ``model`` (default:
        the file's model): a contracted model moves the start with its axis."""
        model = model or self.model
        init = self.initial
        if init is None:
            raise ConfigError(f"{self.source}: no [initial] table")
        c = model.contraction
        base = c.base if c is not None else model
        nu = init.nu if init.nu is not None else float(base.nu0) + init.nu1
        return (c.map(nu) if c is not None else nu), init.rate


def load(path: str | Path, registry=None) -> ModelFile:
    """Read the model file at ``path``.

    Raises
    ------
    ConfigError
        When the file cannot be read, is not TOML, or does not describe a
        valid model; the message names file, table, key, value and what was
        expected.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such model file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, not a model file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read: {exc}") from None
    return loads(text, source=str(path), registry=registry)


def load_scenario(name: str | None = None, registry=None) -> ModelFile:
    """The model of the registered scenario ``name`` (the default without one)."""
    registry = default_registry(registry)
    sc = registry.scenario(name) if name else registry.default_scenario()
    mf = loads(sc.text, source=f"scenario {sc.name}", registry=registry)
    if not mf.name:
        mf = ModelFile(**{**mf.__dict__, "name": sc.name})
    return mf


def loads(text: str, source: str = "<string>", registry=None) -> ModelFile:
    """Read a model file from its TOML ``text``; ``source`` names it in errors."""
    registry = default_registry(registry)
    data = _parse(text, source, registry, ())
    return _Reader(source, registry).read(data)


def _parse(text: str, source: str, registry, chain: tuple[str, ...]) -> dict:
    """TOML ``text`` with ``[model] extends = "<scenario>"`` resolved.

    The extending file's tables update the base's key by key (a key replaces
    its alternative: ``nu1`` the base's ``nu``, ``periods`` its ``duration``);
    each of its ``[[laws]]`` updates the base law with the same ``label`` (or,
    without one, the same ``law`` name), removes it with ``remove = true``, or
    is added.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None
    meta = data.get("model")
    base_name = meta.get("extends") if isinstance(meta, dict) else None
    if base_name is None:
        return data
    if not isinstance(base_name, str):
        raise ConfigError(f"{source}: [model]: extends = {base_name!r}: expected a scenario name")
    if base_name in chain:
        raise ConfigError(f"{source}: [model]: extends = {base_name!r} makes a cycle ({' -> '.join(chain + (base_name,))})")
    try:
        base_sc = registry.scenario(base_name)
    except GranoscError as exc:
        raise ConfigError(f"{source}: [model]: extends: {exc}") from None
    base = _parse(base_sc.text, f"scenario {base_name}", registry, chain + (base_name,))
    merged = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    merged.pop("experiment", None)  # an experiment is not inherited: it names its own figure
    # keys that exclude each other: giving one in the extending file drops the other
    alternatives = {"initial": ({"nu"}, {"nu1"}), "solve": ({"duration"}, {"periods"}),
                    "contraction": ({"scale"}, {"rule", "K", "K_ref", "beta"})}
    for key, value in data.items():
        if key == "laws" and isinstance(value, list) and isinstance(merged.get("laws"), list):
            laws = [dict(e) for e in merged["laws"]]
            for entry in value:
                if not isinstance(entry, dict):
                    raise ConfigError(f"{source}: 'laws' must be an array of tables, [[laws]], one per law")
                key_of = (lambda e: e.get("label") or e.get("law"))
                match = [e for e in laws if key_of(e) == key_of(entry)]
                if entry.get("remove") is True:
                    if not match:
                        raise ConfigError(f"{source}: [[laws]] {key_of(entry)!r}: remove = true, but the base "
                                          f"scenario {base_name!r} has no such law")
                    laws.remove(match[0])
                elif match:
                    match[0].update(entry)
                else:
                    laws.append(dict(entry))
            merged["laws"] = laws
        elif isinstance(value, dict) and isinstance(merged.get(key), dict):
            base_table = dict(merged[key])
            for group in alternatives.get(key, ()):
                if group & set(value):
                    for other in alternatives[key]:
                        if other is not group:
                            for k in other:
                                base_table.pop(k, None)
            merged[key] = {**base_table, **value}
        else:
            merged[key] = value
    merged["model"] = {k: v for k, v in merged.get("model", {}).items() if k != "extends"}
    return merged


class _Reader:
    def __init__(self, source: str, registry) -> None:
        self.source = source
        self.registry = registry

    def fail(self, where: str, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: {where}: {message}")

    def table(self, data: dict, name: str, required: bool) -> dict:
        value = data.get(name)
        if value is None:
            if required:
                raise ConfigError(f"{self.source}: the table [{name}] is missing")
            return {}
        if not isinstance(value, dict):
            raise ConfigError(f"{self.source}: [{name}] must be a table, got {type(value).__name__} {value!r}")
        return value

    def quantity(self, where: str, p: Parameter, value: Any, reduced: ReducedUnits | None) -> float:
        try:
            number = parse_quantity(value, p.unit, name=p.name, reduced=reduced)
        except GranoscError as exc:
            raise self.fail(where, str(exc)) from None
        try:
            p.validate(number, f"{self.source}: {where}")
        except GranoscError as exc:
            raise ConfigError(str(exc)) from None
        return number

    def read(self, data: dict) -> ModelFile:
        for key in data:
            if key not in _TABLES:
                raise ConfigError(f"{self.source}: unknown table or key {key!r} at the top level; "
                                  f"expected tables {', '.join('[' + t + ']' for t in _TABLES)}")
        meta = self.table(data, "model", required=False)
        for key, value in meta.items():
            if key not in ("name", "description", "extends"):
                raise self.fail("[model]", f"unknown key {key!r}; expected name, description, extends")
            if not isinstance(value, str):
                raise self.fail("[model]", f"{key} = {value!r}: expected a string")

        grains = self.table(data, "grains", required=True)
        layer_values: dict[str, float] = {}
        for key, value in grains.items():
            if key not in _GRAIN_KEYS:
                raise self.fail("[grains]", f"unknown key {key!r}; expected {', '.join(_GRAIN_KEYS)}")
            layer_values[key] = self.quantity("[grains]", LAYER_PARAMETERS[key], value, None)
        for key in _GRAIN_KEYS:
            if key not in layer_values:
                p = LAYER_PARAMETERS[key]
                raise self.fail("[grains]", f"key {key!r} is missing ({p.description}, {p.unit})")
        reduced = self.reduced_units(layer_values)

        flow = self.table(data, "flow", required=True)
        relation_params = self.relation_parameters()
        options: dict[str, float] = {}
        for key, value in flow.items():
            if key in _FLOW_LAYER_KEYS:
                layer_values[key] = self.quantity("[flow]", LAYER_PARAMETERS[key], value, reduced)
            elif key in relation_params:
                options[key] = self.quantity("[flow]", relation_params[key], value, reduced)
            else:
                allowed = list(_FLOW_LAYER_KEYS) + sorted(relation_params)
                raise self.fail("[flow]", f"unknown key {key!r}; expected {', '.join(allowed)}")
        for key in ("H0", "nu0"):
            if key not in layer_values:
                p = LAYER_PARAMETERS[key]
                raise self.fail("[flow]", f"key {key!r} is missing ({p.description}, {p.unit})")

        laws = self.laws(data, reduced)
        try:
            layer = Layer(**layer_values, **options)
            model = Model(laws, layer, registry=self.registry, name=meta.get("name", ""))
        except GranoscError as exc:
            raise ConfigError(f"{self.source}: {exc}") from None
        model = self.contraction(data, reduced, model)
        return ModelFile(
            model=model, source=self.source, name=meta.get("name", ""), description=meta.get("description", ""),
            initial=self.initial(data, reduced), solve=self.solve(data, reduced),
            experiment=self.experiment(data, reduced, model), booming=self.booming(data, reduced),
            units=reduced, raw=data,
        )

    def reduced_units(self, grains: dict[str, float]) -> ReducedUnits:
        mass = self.registry.relation("particle_mass").evaluate(rho_s=grains["rho_s"], d=grains["d"])
        return ReducedUnits(d=grains["d"], g=grains["g"], m=float(mass))

    def relation_parameters(self) -> dict[str, Parameter]:
        out: dict[str, Parameter] = {}
        for rel in self.registry.relations():
            if not rel.provides:
                continue  # only relations that compute layer quantities read [flow]
            for p in rel.parameters:
                if p.name not in LAYER_PARAMETERS and p.name not in out:
                    out[p.name] = p
        return out

    def laws(self, data: dict, reduced: ReducedUnits):
        entries = data.get("laws")
        if entries is None:
            raise ConfigError(f"{self.source}: no [[laws]]: a model needs at least one law")
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise ConfigError(f"{self.source}: 'laws' must be an array of tables, [[laws]], one per law")
        if not entries:
            raise ConfigError(f"{self.source}: no [[laws]]: a model needs at least one law")
        out = []
        for i, entry in enumerate(entries, start=1):
            where = f"[[laws]] #{i}"
            name = entry.get("law")
            if name is None:
                raise self.fail(where, "key 'law' is missing: which law is it?")
            if not isinstance(name, str):
                raise self.fail(where, f"law = {name!r}: expected a law name (a string)")
            where = f"[[laws]] #{i} ({name})"
            try:
                spec = self.registry.law_spec(name)
            except GranoscError as exc:
                raise self.fail(f"[[laws]] #{i}", str(exc)) from None
            construction = entry.get("construction")
            label = entry.get("label")
            subtract = entry.get("subtract_steady", True)
            if not isinstance(subtract, bool):
                raise self.fail(where, f"subtract_steady = {subtract!r}: expected true or false")
            for key, val in (("construction", construction), ("label", label)):
                if val is not None and not isinstance(val, str):
                    raise self.fail(where, f"{key} = {val!r}: expected a string")
            if label is not None and not label.isidentifier():
                raise self.fail(where, f"label = {label!r}: expected an identifier (letters, digits, _)")
            given = {k: v for k, v in entry.items() if k not in ("law", "construction", "label", "subtract_steady")}
            try:
                c = spec.construction(construction, given)
            except GranoscError as exc:
                raise self.fail(where, str(exc)) from None
            values = {}
            for key, value in given.items():
                try:
                    param = c.parameter(key)
                except GranoscError as exc:
                    raise self.fail(where, f"construction {c.name!r}: {exc}") from None
                values[key] = self.quantity(where, param, value, reduced)
            try:
                out.append(spec.make(c.name, label, owner=where, subtract_steady=subtract, **values))
            except GranoscError as exc:
                msg = str(exc)
                raise ConfigError(f"{self.source}: {msg}") from None
        return out

    def initial(self, data: dict, reduced: ReducedUnits) -> InitialState | None:
        table = self.table(data, "initial", required=False)
        if not table:
            return None
        values = {}
        for key, value in table.items():
            if key not in _INITIAL:
                raise self.fail("[initial]", f"unknown key {key!r}; expected {', '.join(_INITIAL)}")
            values[key] = self.quantity("[initial]", _INITIAL[key], value, reduced)
        if "nu" in values and "nu1" in values:
            raise self.fail("[initial]", "give nu or nu1, not both")
        if "nu" not in values and "nu1" not in values:
            raise self.fail("[initial]", "give the starting volume fraction as nu or nu1")
        return InitialState(**values)

    def experiment(self, data: dict, reduced: ReducedUnits, model: Model) -> ExperimentSettings | None:
        table = self.table(data, "experiment", required=False)
        if not table:
            return None
        where = "[experiment]"
        allowed = ("figure", "title", "vary", "values", "perturbations", "assumptions")
        for key in table:
            if key not in allowed:
                raise self.fail(where, f"unknown key {key!r}; expected {', '.join(allowed)}")
        for key in ("figure", "vary", "values"):
            if key not in table:
                raise self.fail(where, f"key {key!r} is missing")
        figure, title, vary = table["figure"], table.get("title", ""), table["vary"]
        for key, val in (("figure", figure), ("title", title), ("vary", vary)):
            if not isinstance(val, str):
                raise self.fail(where, f"{key} = {val!r}: expected a string")
        if not figure.isidentifier():
            raise self.fail(where, f"figure = {figure!r}: expected an identifier (it names the file)")
        param = self.varied_parameter(where, vary, model)
        values = table["values"]
        if not isinstance(values, list) or not values:
            raise self.fail(where, f"values = {values!r}: expected a non-empty array")
        numbers = tuple(self.quantity(f"{where} values", param, v, reduced) for v in values)
        perturbations = table.get("perturbations", [])
        if not isinstance(perturbations, list):
            raise self.fail(where, f"perturbations = {perturbations!r}: expected an array of nu1 values")
        starts = tuple(self.quantity(f"{where} perturbations", _INITIAL["nu1"], v, reduced) for v in perturbations)
        if not starts and not self.table(data, "initial", required=False):
            raise self.fail(where, "give perturbations, or an [initial] table for every run")
        assumptions = table.get("assumptions", [])
        if not isinstance(assumptions, list) or not all(isinstance(a, str) for a in assumptions):
            raise self.fail(where, "assumptions must be an array of strings")
        return ExperimentSettings(figure=figure, title=title, vary=vary, values=numbers,
                                  labels=tuple(str(v) for v in values), perturbations=starts,
                                  assumptions=tuple(assumptions))

    def contraction(self, data: dict, reduced: ReducedUnits, model: Model) -> Model:
        table = self.table(data, "contraction", required=False)
        if not table:
            return model
        from ..model.contraction import ContractionRule, contract

        where = "[contraction]"
        about = None
        if "about" in table:
            about = self.quantity(where, Parameter("about", "1", "origin of the map", lower=0.0, upper=1.0),
                                  table["about"], reduced)
        description = table.get("description", "")
        if not isinstance(description, str):
            raise self.fail(where, f"description = {description!r}: expected a string")
        if ("scale" in table) == ("rule" in table):
            raise self.fail(where, "give scale (a number) or rule (a relation name), not both or neither")
        try:
            if "scale" in table:
                extra = set(table) - {"scale", "about", "description"}
                if extra:
                    raise self.fail(where, f"unknown key {sorted(extra)[0]!r}; with scale: about, description")
                scale = self.quantity(where, Parameter("scale", "1", "contraction scale", lower=0.0),
                                      table["scale"], reduced)
                return contract(model, scale, about=about, description=description)
            name = table["rule"]
            if not isinstance(name, str):
                raise self.fail(where, f"rule = {name!r}: expected a relation name")
            rel = self.registry.relation(name)
            inputs = []
            for p in rel.parameters:
                if p.name not in table:
                    if p.default is None:
                        raise self.fail(where, f"rule {name} needs {p.name} ({p.description}, {p.unit}): "
                                               f"a number or the name of a model quantity")
                    continue
                value = table[p.name]
                if isinstance(value, str) and (value in LAYER_PARAMETERS or "." in value and not _is_quantity(value)):
                    inputs.append((p.name, value))
                else:
                    inputs.append((p.name, self.quantity(where, p, value, reduced)))
            extra = set(table) - {"rule", "about", "description"} - set(rel.parameter_names)
            if extra:
                raise self.fail(where, f"unknown key {sorted(extra)[0]!r}; rule {name} takes "
                                       f"{', '.join(rel.parameter_names)}")
            return contract(model, rule=ContractionRule(name, tuple(inputs)), about=about, description=description)
        except ConfigError:
            raise
        except GranoscError as exc:
            raise self.fail(where, str(exc)) from None

    def booming(self, data: dict, reduced: ReducedUnits) -> BoomingSettings | None:
        table = self.table(data, "booming", required=False)
        if not table:
            return None
        where = "[booming]"
        params = self.registry.relation("hertz_stiffness").parameters
        by_name = {p.name: p for p in params}
        spec = {"G": by_name["G"], "psi": by_name["psi"], "contacts": by_name["k"]}
        values: dict[str, Any] = {}
        for key, value in table.items():
            if key in spec:
                values[key] = self.quantity(where, spec[key], value, reduced)
            elif key == "band":
                if not isinstance(value, list) or len(value) != 2:
                    raise self.fail(where, f"band = {value!r}: expected two frequencies, [low, high]")
                hz = Parameter("band", "1/s", "booming frequency band", lower=0.0)
                band = tuple(self.quantity(where, hz, v, reduced) for v in value)
                if not band[0] < band[1]:
                    raise self.fail(where, f"band = {value!r}: expected low < high")
                values["band"] = band
            else:
                raise self.fail(where, f"unknown key {key!r}; expected G, psi, contacts, band")
        for key in ("G", "psi", "contacts", "band"):
            if key not in values:
                raise self.fail(where, f"key {key!r} is missing")
        return BoomingSettings(**values)

    def varied_parameter(self, where: str, vary: str, model: Model) -> Parameter:
        if vary in LAYER_PARAMETERS or "." in vary:
            try:
                return model.quantity(vary, role="quantity to vary").parameter
            except GranoscError as exc:
                raise self.fail(where, f"vary = {vary!r}: {exc}") from None
        laws = [law.label for law in model.laws]
        raise self.fail(where, f"vary = {vary!r}: expected a layer quantity ({', '.join(LAYER_PARAMETERS)}) "
                               f"or <law label>.<parameter> with a label among {', '.join(laws)}")

    def solve(self, data: dict, reduced: ReducedUnits) -> SolveSettings | None:
        table = self.table(data, "solve", required=False)
        if not table:
            return None
        values: dict[str, Any] = {}
        for key, value in table.items():
            if key == "method":
                try:
                    values[key] = check_method(value)
                except GranoscError as exc:
                    raise self.fail("[solve]", str(exc)) from None
            elif key in _SOLVE:
                values[key] = self.quantity("[solve]", _SOLVE[key], value, reduced)
            else:
                raise self.fail("[solve]", f"unknown key {key!r}; expected {', '.join(list(_SOLVE) + ['method'])}")
        if "duration" in values and "periods" in values:
            raise self.fail("[solve]", "give duration or periods, not both")
        if "periods" in values and not math.isfinite(values["periods"]):
            raise self.fail("[solve]", "periods must be finite")
        return SolveSettings(**values)


def _is_quantity(text: str) -> bool:
    """Whether ``text`` reads as a number with a unit (``"2e5 mg/d"``)."""
    from ..units import _NUMBER

    return bool(_NUMBER.match(text))
