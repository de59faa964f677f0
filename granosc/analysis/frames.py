"""Results as pandas DataFrames and xarray Datasets, with units and descriptions.

What ``SweepResult.to_pandas()``/``to_xarray()``, ``StreamedSweep``'s,
``Bifurcation``'s and ``Trajectory.to_pandas()`` return, built here:

* a sweep's DataFrame has one row per point, indexed by the swept values
  (a ``MultiIndex`` named by the swept quantities' full names, as in the CSV,
  for a grid of several); its Dataset has the grid's axes as dimensions (a
  K x nu0 sweep has dimensions ``linear_contact.K`` and ``nu0``), or one
  dimension ``point`` where the points are not a grid;
* a failed or unbounded point keeps its place: NaN where it has no number,
  its ``kind`` and ``orbit`` saying so, its reason in ``error``;
* ``kind`` and ``orbit`` are ``pandas.Categorical`` with every value they can
  take as categories (the same in every sweep, so that frames concatenate);
  in a Dataset they are strings (netCDF has no categorical type);
* units (SI, as in :mod:`granosc.units`: ``"1"`` dimensionless) and
  descriptions come from one table (:mod:`granosc.analysis.columns`) and from
  the model for the swept quantities: a Dataset's variables carry them as
  ``units`` and ``long_name`` (what xarray's plots label axes with), a
  DataFrame in ``DataFrame.attrs["units"]`` and ``attrs["descriptions"]``.

pandas and xarray are optional (``pip install 'granosc[pandas]'``,
``'granosc[xarray]'``), imported only when a conversion is asked for; without
them the conversion is one :class:`~granosc.errors.GranoscError` naming the
package and the install command.  A Dataset writes to netCDF with xarray's
``scipy`` engine (netCDF3, no further package) and to Zarr (``to_zarr``), and
reads back equal, attributes included: its texts are plain strings and its
attributes numbers and strings.  netCDF3 has no 64-bit integers: the
``equilibria`` counts read back from it as int32, the same numbers.

Examples
--------
>>> import granosc
>>> fig6 = granosc.scenario_model("fig6").model
>>> swept = granosc.sweep(fig6, {"K": [41.0, 4109.0], "nu0": [0.59, 0.6]}, nu=0.6007)
>>> ds = swept.to_xarray()
>>> ds["frequency_hz"].dims, ds["frequency_hz"].attrs["units"], ds["linear_contact.K"].attrs["units"]
(('linear_contact.K', 'nu0'), 'Hz', 'N/m')
"""

from __future__ import annotations

import importlib
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import GranoscError, ParameterError
from ..laws import LAYER_PARAMETERS
from .columns import BIFURCATION_COLUMNS, FOLD_COLUMNS, SWEEP_COLUMNS, TRAJECTORY_BRANCH, TRAJECTORY_COLUMNS, Column

if TYPE_CHECKING:  # pandas ships no types (pandas-stubs is separate): its frames are typed Any here
    import xarray as xr

    from .bifurcation import Bifurcation
    from .sweep import SweepResult
    from .trajectory import Trajectory

__all__ = [
    "EXTRAS",
    "POINT_DIM",
    "EQUILIBRIUM_DIM",
    "FOLD_DIM",
    "require",
    "grid_of",
    "sweep_frame",
    "sweep_dataset",
    "read_sweep_csv",
    "bifurcation_frame",
    "bifurcation_dataset",
    "trajectory_frame",
]

#: The optional packages of these faces, and the extra of granosc that installs each.
EXTRAS: dict[str, str] = {"pandas": "pandas", "xarray": "xarray"}
"""Optional package -> the extra that installs it (``pip install 'granosc[xarray]'``).

Examples
--------
>>> EXTRAS["xarray"]
'xarray'
"""

#: The dimension of a sweep's Dataset whose points are not a grid.
POINT_DIM = "point"
"""The one dimension of a sweep's Dataset whose points are no cartesian grid.

Examples
--------
>>> POINT_DIM
'point'
"""
#: The dimension of a bifurcation diagram's equilibria at one value (in order of nu).
EQUILIBRIUM_DIM = "equilibrium"
"""The equilibria at one value of a bifurcation diagram's Dataset, in order of ``nu`` (0 the lowest).

Examples
--------
>>> EQUILIBRIUM_DIM
'equilibrium'
"""
#: The dimension of a bifurcation diagram's folds.
FOLD_DIM = "fold"
"""The folds of a bifurcation diagram's Dataset, in order of value.

Examples
--------
>>> FOLD_DIM
'fold'
"""


def require(package: str, what: str) -> Any:
    """The module ``package`` (``"pandas"``, ``"xarray"``), or one clear error
    naming it, what needs it and the install command.

    Parameters
    ----------
    package : str
        A key of :data:`EXTRAS`.
    what : str
        What needs it, for the message (``"SweepResult.to_pandas()"``).

    Raises
    ------
    GranoscError
        ``package`` is not installed, or fails to import.

    Examples
    --------
    >>> require("pandas", "SweepResult.to_pandas()").__name__
    'pandas'
    """
    try:
        return importlib.import_module(package)
    except ImportError as exc:
        install = f"pip install 'granosc[{EXTRAS[package]}]'"
        if isinstance(exc, ModuleNotFoundError) and exc.name in (package, None):
            raise GranoscError(f"{what} needs {package}, which is not installed: {install}") from None
        raise GranoscError(f"{what} needs {package}, which fails to import ({exc}): {install}") from None


def _attrs(c: Column, unit: str | None = None) -> dict[str, str]:
    """A variable's attributes: its description as ``long_name``, its unit if it has one."""
    unit = c.unit if unit is None else unit
    return {"long_name": c.description, **({"units": unit} if unit else {})}


def _quantity_attrs(name: str, quantities: dict) -> dict[str, str]:
    """A swept quantity's unit and description: the model's (``quantities``), or a
    layer quantity's by its name; none for a law parameter of an unknown model."""
    found = quantities.get(name)
    parameter = found.parameter if found is not None else LAYER_PARAMETERS.get(name)
    if parameter is None:
        return {}
    return {"long_name": parameter.description or name, "units": parameter.unit}


def _version() -> str:
    from ..plugin.registry import granosc_version

    return granosc_version()


def _start_attrs(start: dict) -> dict[str, float]:
    """The start of every orbit as attributes (netCDF takes numbers, not a mapping or None)."""
    return {f"start_{k}": float(v) for k, v in start.items() if v is not None}


def grid_of(names: tuple[str, ...], columns: dict) -> list[np.ndarray] | None:
    """The axes whose cartesian product (the last fastest) the points of
    ``columns`` are, in order, or None when they are not such a grid (points
    given one by one, an axis with a value twice).

    Parameters
    ----------
    names : tuple of str
        The swept quantities' full names.
    columns : dict of ndarray
        At least one column per name (SI), in grid order.

    Examples
    --------
    >>> import numpy as np
    >>> [a.tolist() for a in grid_of(("a", "b"), {"a": np.array([1.0, 1.0, 2.0, 2.0]),
    ...                                            "b": np.array([5.0, 6.0, 5.0, 6.0])})]
    [[1.0, 2.0], [5.0, 6.0]]
    >>> grid_of(("a", "b"), {"a": np.array([1.0, 2.0]), "b": np.array([5.0, 6.0])}) is None
    True
    """
    from .sweep import grid_columns

    n = len(columns[names[0]]) if names else 0
    axes = []
    for name in names:
        values = np.asarray(columns[name])
        _, first = np.unique(values, return_index=True)
        axes.append(values[np.sort(first)])  # in order of first appearance
    if math.prod(len(a) for a in axes) != n:
        return None
    if not all(np.array_equal(made, columns[name]) for made, name in zip(grid_columns(axes, 0, n), names, strict=True)):
        return None
    return axes


def _categories(key: str) -> tuple[str, ...]:
    from .store import CATEGORIES

    return CATEGORIES[key]


def _categorical(pd, values: np.ndarray, categories: tuple[str, ...]):
    """``values`` as a Categorical of ``categories`` (and of any other value found, after them: none is lost)."""
    extra = sorted(set(values.tolist()) - set(categories))
    return pd.Categorical(values, categories=[*categories, *extra])


def sweep_frame(result: SweepResult) -> Any:
    """A sweep as a DataFrame: :meth:`granosc.analysis.sweep.SweepResult.to_pandas`.

    Parameters
    ----------
    result : SweepResult
        The sweep.

    Returns
    -------
    pandas.DataFrame
        A row per point, in grid order.

    Examples
    --------
    >>> import granosc
    >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007)
    >>> sweep_frame(swept).index.name
    'linear_contact.K'
    """
    pd = require("pandas", "SweepResult.to_pandas()")
    c = result.columns
    if len(result.names) == 1:
        index = pd.Index(np.array(c[result.names[0]], dtype=np.float64), name=result.names[0])
    else:
        index = pd.MultiIndex.from_arrays(
            [np.array(c[n], dtype=np.float64) for n in result.names], names=list(result.names)
        )
    data = {}
    for col in SWEEP_COLUMNS:
        values = c[col.name]
        if col.dtype == "category":
            data[col.name] = _categorical(pd, values, _categories(col.name))
        elif col.dtype == "int64":  # -1 (unknown) as pandas' missing integer
            data[col.name] = pd.arrays.IntegerArray(np.array(values, dtype=np.int64), mask=values < 0)
        elif col.dtype == "str":  # pandas' own string type where it has one (3.0), else objects
            data[col.name] = np.array(values, dtype=object)
        else:
            data[col.name] = np.array(values, dtype=bool if col.dtype == "bool" else np.float64)
    frame = pd.DataFrame(data, index=index)
    units = {n: a["units"] for n in result.names if "units" in (a := _quantity_attrs(n, result.quantities))}
    descriptions = {
        n: a["long_name"] for n in result.names if "long_name" in (a := _quantity_attrs(n, result.quantities))
    }
    frame.attrs = {
        "units": {**units, **{col.name: col.unit for col in SWEEP_COLUMNS if col.unit}},
        "descriptions": {**descriptions, **{col.name: col.description for col in SWEEP_COLUMNS}},
        "method": result.method,
        "start": dict(result.start),
    }
    return frame


def sweep_dataset(result: SweepResult) -> xr.Dataset:
    """A sweep as a Dataset on its grid's axes: :meth:`granosc.analysis.sweep.SweepResult.to_xarray`.

    Parameters
    ----------
    result : SweepResult
        The sweep.

    Returns
    -------
    xarray.Dataset
        A variable per result column, on the grid's axes.

    Examples
    --------
    >>> import granosc
    >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"nu0": [0.59, 0.6]}, nu=0.6007)
    >>> sweep_dataset(swept)["kind"].values.tolist()
    ['periodic', 'periodic']
    """
    xr = require("xarray", "SweepResult.to_xarray()")
    names, c = result.names, result.columns
    axes = grid_of(names, c) if names else None
    if axes is not None:
        dims: tuple[str, ...] = names
        shape = tuple(len(a) for a in axes)
        coords = {
            n: (n, np.array(a, dtype=np.float64), _quantity_attrs(n, result.quantities))
            for n, a in zip(names, axes, strict=True)
        }
    else:
        dims, shape = (POINT_DIM,), (len(result),)
        coords = {
            n: (POINT_DIM, np.array(c[n], dtype=np.float64), _quantity_attrs(n, result.quantities)) for n in names
        }
    dtypes = {"float64": np.float64, "int64": np.int64, "bool": bool, "category": object, "str": object}
    data = {
        col.name: (dims, np.array(c[col.name], dtype=dtypes[col.dtype]).reshape(shape), _attrs(col))
        for col in SWEEP_COLUMNS
    }
    attrs = {
        "title": "granosc sweep",
        "source": f"granosc {_version()}",
        "method": result.method,
        "swept": ", ".join(names),
        **_start_attrs(result.start),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def read_sweep_csv(path, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The columns of a sweep's CSV file (:meth:`SweepResult.write_csv`, a
    :class:`StreamedSweep`'s file), read whole, as :attr:`SweepResult.columns`.

    Parameters
    ----------
    path : str or path-like
        The CSV file.
    names : tuple of str
        The swept quantities' full names (its first columns).

    Raises
    ------
    GranoscError
        pandas is not installed.
    ParameterError
        The file's header is not a sweep's of ``names``.

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.csv"
    >>> granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0]}, nu=0.6007).write_csv(path)
    >>> read_sweep_csv(path, ("linear_contact.K",))["kind"].tolist()
    ['periodic']
    """
    pd = require("pandas", "StreamedSweep.to_pandas()")
    expected = [*names, *(col.name for col in SWEEP_COLUMNS)]
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().rstrip("\n").split(",")
    if header != expected:
        raise ParameterError(f"{path}: header {','.join(header)[:200]!r}: expected a sweep's, {','.join(expected)}")
    floats = dict.fromkeys(names, np.float64)
    floats.update({col.name: np.float64 for col in SWEEP_COLUMNS if col.dtype == "float64"})
    texts = {col.name: object for col in SWEEP_COLUMNS if col.dtype in ("category", "str")}
    # texts as written (an empty error stays ""); only a float column's "nan" is missing; floats parsed
    # exactly: pandas 3's default, while pandas 2's default parser is off by an ulp at times (0.58 read
    # as 0.5799999999999998) and needs "round_trip" (which pandas 3 deprecates)
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    table = pd.read_csv(
        path,
        dtype={**floats, **texts, "equilibria": np.int64, "near_separatrix": bool},
        keep_default_na=False,
        na_values={n: ["nan"] for n in floats},
        **exact,
    )
    out = {n: table[n].to_numpy(dtype=np.float64) for n in floats}
    for col in SWEEP_COLUMNS:
        if col.dtype in ("category", "str"):
            out[col.name] = np.array(table[col.name].tolist(), dtype=object)
        elif col.dtype != "float64":
            out[col.name] = table[col.name].to_numpy(dtype=np.int64 if col.dtype == "int64" else bool)
    return {k: out[k] for k in expected}


def bifurcation_frame(diagram: Bifurcation, folds: bool = False) -> Any:
    """A bifurcation diagram as a DataFrame: :meth:`granosc.analysis.bifurcation.Bifurcation.to_pandas`.

    Parameters
    ----------
    diagram : Bifurcation
        The diagram.
    folds : bool
        The folds instead of the equilibria.

    Returns
    -------
    pandas.DataFrame
        A row per equilibrium and value (or per fold).

    Examples
    --------
    >>> import granosc
    >>> diagram = granosc.bifurcation(granosc.scenario_model("fig6").model, "K", [41.0, 410.9])
    >>> bifurcation_frame(diagram).index.names
    FrozenList(['linear_contact.K', 'equilibrium'])
    """
    pd = require("pandas", "Bifurcation.to_pandas()")
    quantity = _quantity_attrs(diagram.name, {diagram.name: diagram.quantity} if diagram.quantity else {})
    if folds:
        table = FOLD_COLUMNS
        index = pd.RangeIndex(len(diagram.folds), name=FOLD_DIM)
        frame = pd.DataFrame(
            {
                "fold_value": np.array([f.value for f in diagram.folds], dtype=np.float64),
                "fold_nu": np.array([f.nu for f in diagram.folds], dtype=np.float64),
                "fold_kind": _categorical(
                    pd, np.array([f.kind for f in diagram.folds], dtype=object), ("fold", "exchange")
                ),
            },
            index=index,
        )
        units = {"fold_value": quantity.get("units", ""), "fold_nu": "1"}
    else:
        table = BIFURCATION_COLUMNS
        counts = diagram.count()
        value = np.repeat(np.array(diagram.values, dtype=np.float64), counts)
        position = np.concatenate([np.arange(k) for k in counts]) if len(counts) else np.zeros(0, dtype=int)
        index = pd.MultiIndex.from_arrays([value, position], names=[diagram.name, EQUILIBRIUM_DIM])
        rows = [e for eqs in diagram.equilibria for e in eqs]
        frame = pd.DataFrame(
            {
                "nu": np.array([e.nu for e in rows], dtype=np.float64),
                "kind": _categorical(pd, np.array([str(e.kind) for e in rows], dtype=object), _equilibrium_kinds()),
                "dp1_dnu_Pa": np.array([e.slope for e in rows], dtype=np.float64),
            },
            index=index,
        )
        units = {diagram.name: quantity.get("units", ""), **{c.name: c.unit for c in table}}
    frame.attrs = {
        "units": {k: v for k, v in units.items() if v},
        "descriptions": {
            **({diagram.name: quantity["long_name"]} if quantity and not folds else {}),
            **{c.name: c.description for c in table},
        },
    }
    return frame


def _equilibrium_kinds() -> tuple[str, ...]:
    from .results import EquilibriumKind

    return tuple(str(k) for k in EquilibriumKind)


def bifurcation_dataset(diagram: Bifurcation) -> xr.Dataset:
    """A bifurcation diagram as a Dataset: :meth:`granosc.analysis.bifurcation.Bifurcation.to_xarray`.

    Parameters
    ----------
    diagram : Bifurcation
        The diagram.

    Returns
    -------
    xarray.Dataset
        The equilibria on (value, equilibrium), the folds on ``fold``.

    Examples
    --------
    >>> import granosc
    >>> diagram = granosc.bifurcation(granosc.scenario_model("fig6").model, "K", [41.0, 410.9])
    >>> dict(bifurcation_dataset(diagram).sizes)
    {'linear_contact.K': 2, 'equilibrium': 3, 'fold': 0}
    """
    xr = require("xarray", "Bifurcation.to_xarray()")
    name = diagram.name
    quantity = _quantity_attrs(name, {name: diagram.quantity} if diagram.quantity else {})
    grid = (name, EQUILIBRIUM_DIM)
    nu, kind, slope = BIFURCATION_COLUMNS
    fold_value, fold_nu, fold_kind = FOLD_COLUMNS
    m = diagram.nu.shape[1]
    data = {
        nu.name: (grid, np.array(diagram.nu, dtype=np.float64), _attrs(nu)),
        kind.name: (grid, np.array(diagram.kind, dtype=object), _attrs(kind)),
        slope.name: (grid, np.array(diagram.slope, dtype=np.float64), _attrs(slope)),
        "equilibria": (
            (name,),
            diagram.count().astype(np.int64),
            {"long_name": "number of equilibria at the value (NaN and '' past the last)"},
        ),
        fold_value.name: (
            (FOLD_DIM,),
            np.array([f.value for f in diagram.folds], dtype=np.float64),
            _attrs(fold_value, quantity.get("units", "")),
        ),
        fold_nu.name: ((FOLD_DIM,), np.array([f.nu for f in diagram.folds], dtype=np.float64), _attrs(fold_nu)),
        fold_kind.name: ((FOLD_DIM,), np.array([f.kind for f in diagram.folds], dtype=object), _attrs(fold_kind)),
    }
    coords = {
        name: (name, np.array(diagram.values, dtype=np.float64), quantity),
        EQUILIBRIUM_DIM: (
            EQUILIBRIUM_DIM,
            np.arange(m, dtype=np.int64),
            {"long_name": "the equilibria at one value, in order of nu (0 the lowest)"},
        ),
    }
    attrs = {"title": "granosc bifurcation diagram", "source": f"granosc {_version()}", "varied": name}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def trajectory_frame(run: Trajectory, samples: bool | None = None) -> Any:
    """An integrated orbit as a DataFrame: :meth:`granosc.analysis.trajectory.Trajectory.to_pandas`.

    Parameters
    ----------
    run : Trajectory
        The orbit.
    samples : bool, optional
        The evenly spaced samples (True), every step (False), or, by default,
        as :meth:`Trajectory.write_csv`: the samples if any were taken, else the steps.

    Returns
    -------
    pandas.DataFrame
        A row per sample or step, indexed by time (s).

    Raises
    ------
    ParameterError
        ``samples=True`` for a run that took none.

    Examples
    --------
    >>> import granosc
    >>> run = granosc.solve(granosc.scenario_model("fig6").model, nu=0.6007, duration=0.05, samples=50)
    >>> list(trajectory_frame(run).columns), trajectory_frame(run, samples=False).columns[-1]
    (['nu', 'nu1', 'rate_per_s'], 'branch')
    """
    pd = require("pandas", "Trajectory.to_pandas()")
    if samples is None:
        samples = bool(len(run.sample_t))
    if samples and not len(run.sample_t):
        raise ParameterError(
            "samples = True: this run took no samples; solve it with samples=N, or take its steps (samples=False)"
        )
    t, nu, rate = (run.sample_t, run.sample_nu, run.sample_rate) if samples else (run.t, run.nu, run.rate)
    time, *rest = TRAJECTORY_COLUMNS
    values = dict(zip((c.name for c in rest), (nu, nu - run.nu0, rate), strict=True))
    table = tuple(rest) if samples else (*rest, TRAJECTORY_BRANCH)
    if not samples:
        values[TRAJECTORY_BRANCH.name] = run.branch
    frame = pd.DataFrame(
        {c.name: np.array(values[c.name], dtype=np.int64 if c.dtype == "int64" else np.float64) for c in table},
        index=pd.Index(np.array(t, dtype=np.float64), name=time.name),
    )
    frame.attrs = {
        "units": {c.name: c.unit for c in (time, *table)},
        "descriptions": {c.name: c.description for c in (time, *table)},
        "method": run.method,
        "nu0": float(run.nu0),
    }
    return frame
