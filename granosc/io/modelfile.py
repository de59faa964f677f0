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

This module composes the pieces: :mod:`.extends` resolves ``[model] extends``
into one document, :mod:`.readers` reads each table through a
:class:`~granosc.io.table.Table` (which words every message), and the
settings dataclasses live in :mod:`.settings` (re-exported here).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path

from ..errors import ConfigError, GranoscError, clip
from ..model.layer import Layer
from ..model.model import Model
from ..plugin import default_registry
from ..units import ReducedUnits
from . import readers
from .extends import parse
from .settings import BoomingSettings, ExperimentSettings, InitialState, SolveSettings
from .table import Table

__all__ = [
    "ModelFile",
    "InitialState",
    "SolveSettings",
    "ExperimentSettings",
    "load",
    "loads",
    "load_scenario",
    "BoomingSettings",
]


@dataclass(frozen=True)
class ModelFile:
    """What a model file holds: the model and the run settings.

    ``source`` names the file in messages; ``units`` are the reduced units
    of its grains; ``raw`` is the document as read (``extends`` resolved).

    Parameters
    ----------
    model : granosc.Model
        The model the file describes (contracted if it has ``[contraction]``).
    source : str
        The file's name (or ``"scenario fig6"``), for messages.
    name, description : str
        From ``[model]``.
    initial : InitialState, optional
        ``[initial]``: the start of a run.
    solve : SolveSettings, optional
        ``[solve]``: duration or periods, tolerances, method.
    experiment : ExperimentSettings, optional
        ``[experiment]``: the quantity varied, its values, the figure.
    booming : BoomingSettings, optional
        ``[booming]``: grain material and band (Hz).
    units : ReducedUnits, optional
        The reduced units of the grains (``d`` in m, ``mg/d`` in N/m, ...).
    raw : dict
        The document as read.

    Examples
    --------
    >>> fig6 = load_scenario("fig6")
    >>> fig6.name, fig6.initial.nu, fig6.solve.duration  # -, -, s
    ('fig6', 0.600700140441, 0.2)
    """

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
        """``(nu, rate)`` of ``[initial]`` (volume fraction, 1/s) on the axis of
        ``model`` (default: the file's model): a contracted model moves the
        start with its axis.

        Parameters
        ----------
        model : granosc.Model, optional
            The model the start is for (the file's model with a value
            changed, or contracted).

        Raises
        ------
        granosc.ConfigError
            The file has no ``[initial]`` table.

        Examples
        --------
        >>> import granosc
        >>> fig6 = load_scenario("fig6")
        >>> fig6.start()
        (0.600700140441, 0.0)
        >>> fig6.start(granosc.contract(fig6.model, 0.5))  # 0.566 + 0.5 (0.6007 - 0.566)
        (0.5833500702204999, 0.0)
        """
        model = model or self.model
        init = self.initial
        if init is None:
            raise ConfigError(f"{self.source}: no [initial] table")
        c = model.contraction
        base = c.base if c is not None else model
        if init.nu is not None:
            nu = init.nu
        else:
            assert init.nu1 is not None  # read_initial requires nu or nu1
            nu = float(base.nu0) + init.nu1
        return (c.map(nu) if c is not None else nu), init.rate


def load(path: str | Path, registry=None) -> ModelFile:
    """Read the model file at ``path``.

    Parameters
    ----------
    path : str or path-like
        The TOML model file (UTF-8).
    registry : Registry, optional
        Where laws, relations and scenarios are found (default: the
        process-wide one).

    Returns
    -------
    ModelFile

    Raises
    ------
    ConfigError
        When the file cannot be read, is not TOML, or does not describe a
        valid model; the message names file, table, key, value and what was
        expected.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "deeper.toml"
    >>> _ = path.write_text('[model]\\nextends = "fig6"\\n[flow]\\nH0 = "80 d"\\n')
    >>> load(path).model.number("H0")  # m
    0.032
    >>> load(path.parent / "missing.toml")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: .../missing.toml: no such model file
    """
    if not isinstance(path, (str, PathLike)):
        raise ConfigError(
            f"load: path = {clip(repr(path))}: expected a file name (a str or a Path), got {type(path).__name__}"
        )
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
    """The model of the registered scenario ``name`` (the default without one).

    Parameters
    ----------
    name : str, optional
        A registered scenario (``"fig6"``); the default scenario without one.
    registry : Registry, optional
        Where scenarios, laws and relations are found (default: the
        process-wide one).

    Raises
    ------
    granosc.UnknownNameError
        No scenario has that name.

    Examples
    --------
    >>> load_scenario("fig4").name, load_scenario().name
    ('fig4', 'fig6')
    """
    registry = default_registry(registry)
    sc = registry.scenario(name) if name else registry.default_scenario()
    mf = loads(sc.text, source=f"scenario {sc.name}", registry=registry)
    if not mf.name:
        mf = ModelFile(**{**mf.__dict__, "name": sc.name})
    return mf


def loads(text: str, source: str = "<string>", registry=None) -> ModelFile:
    """Read a model file from its TOML ``text``; ``source`` names it in errors.

    Parameters
    ----------
    text : str
        The TOML text (decoded).
    source : str
        What messages call it.
    registry : Registry, optional
        Where laws, relations and scenarios are found (default: the
        process-wide one).

    Returns
    -------
    ModelFile

    Raises
    ------
    ConfigError
        Not TOML, or not a valid model (file, table, key, value and what
        was expected, in one line).

    Examples
    --------
    >>> loads('[model]\\nextends = "fig6"\\n[flow]\\nnu0 = 0.61\\n', source="mine.toml").model.nu0
    0.610000000000000
    >>> loads('[grains]\\nd = "0.4 mm"\\n', source="bad.toml")
    Traceback (most recent call last):
    ...
    granosc.errors.ConfigError: bad.toml: [grains]: key 'rho_s' is missing (grain material density, kg/m^3)
    """
    if not isinstance(text, str):
        hint = " (decode it first: data.decode('utf-8'))" if isinstance(text, (bytes, bytearray)) else ""
        raise ConfigError(
            f"loads: text = {clip(repr(text))}: expected the TOML text as a str{hint}, got {type(text).__name__}"
        )
    if not isinstance(source, str):
        raise ConfigError(f"loads: source = {clip(repr(source))}: expected a str naming the text in messages")
    registry = default_registry(registry)
    data = parse(text, source, registry)
    top = Table(source, "", data)
    readers.check_top_level(top)

    def table(name: str, required: bool = False) -> Table:
        return Table.of(source, data, name, required=required)

    # the order of reading is the order of the messages: the first mistake in it is reported
    meta = readers.read_model(table("model"))
    grains_table = table("grains", required=True)
    grains = readers.read_grains(grains_table)
    units = readers.grain_units(grains_table, grains, registry)
    layer_values, options = readers.read_flow(table("flow", required=True), units, registry)
    laws = readers.read_laws(top, units, registry)
    try:
        layer = Layer(**grains, **layer_values, **options)
        model = Model(laws, layer, registry=registry, name=meta.get("name", ""))
    except GranoscError as exc:
        raise top.fail(str(exc)) from None
    model = readers.read_contraction(table("contraction"), units, registry, model)
    initial = readers.read_initial(table("initial"), units)
    solve = readers.read_solve(table("solve"), units)
    experiment = readers.read_experiment(table("experiment"), units, model, table("initial"))
    booming = readers.read_booming(table("booming"), units, registry)
    return ModelFile(
        model=model,
        source=source,
        name=meta.get("name", ""),
        description=meta.get("description", ""),
        initial=initial,
        solve=solve,
        experiment=experiment,
        booming=booming,
        units=units,
        raw=data,
    )
