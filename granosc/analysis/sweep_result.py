"""The results of a parameter sweep: its points, its columns, and a sweep written as it ran.

:class:`SweepResult` holds a sweep in memory as columns (one array per swept
quantity and per :data:`RESULT_COLUMNS` entry), with its faces: points,
JSON, CSV, pandas and xarray; :class:`StreamedSweep` is the summary of a
sweep beyond memory whose rows went to a CSV file as they were computed.
:func:`granosc.analysis.sweep.sweep` makes them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..io.atomic import atomic_open
from ..io.csvrows import write_rows
from .columns import SWEEP_COLUMNS
from .results import jsonable

__all__ = [
    "SweepPoint",
    "SweepResult",
    "StreamedSweep",
    "regime",
    "write_result_rows",
    "RESULT_COLUMNS",
    "REGIMES",
]


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep (SI units; frequency in Hz).

    Parameters
    ----------
    values : dict
        The swept quantities' values at the point, SI.
    kind : str
        The orbit's kind (``periodic``, ``separatrix``, ...), or ``failed``.
    frequency_hz : float
        Hz (``nan`` when failed).
    period : float
        s.
    amplitude, nu_min, nu_max : float
        Half the range of ``nu``, and its ends.
    near_separatrix : bool
        A turning point close to a saddle (the period sensitive to the start).
    error : str
        Why the point failed, if it did.
    orbit : str
        The orbit's regime (:data:`REGIMES`): ``centre orbit`` (about one
        centre), ``over the saddle`` (about both wells), ``near separatrix``,
        ``separatrix``, ``equilibrium``, ``unbounded`` or ``failed``.
    equilibria : int
        The number of equilibria of the model at the point (-1 where unknown).

    Examples
    --------
    >>> point = SweepPoint({"linear_contact.K": 41.0}, "periodic", 22.06, 0.0453, 1.6e-4, 0.6007, 0.60103)
    >>> point.kind, point.frequency_hz
    ('periodic', 22.06)
    """

    values: dict
    kind: str
    frequency_hz: float
    period: float
    amplitude: float
    nu_min: float
    nu_max: float
    near_separatrix: bool = False
    error: str = ""
    orbit: str = ""
    equilibria: int = -1

    def row(self) -> dict[str, Any]:
        """The point as one row: the swept values, then ``kind``,
        ``frequency_hz`` (Hz), ``period_s`` (s), amplitude and range, flags.

        Examples
        --------
        >>> SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4, 0.6007, 0.60096, orbit="centre orbit",
        ...            equilibria=3).row()  # doctest: +NORMALIZE_WHITESPACE
        {'nu0': 0.6, 'kind': 'periodic', 'orbit': 'centre orbit', 'frequency_hz': 26.08, 'period_s': 0.0383,
         'amplitude': 0.00013, 'nu_min': 0.6007, 'nu_max': 0.60096, 'near_separatrix': False, 'equilibria': 3,
         'error': ''}
        """
        return {
            **self.values,
            "kind": self.kind,
            "orbit": self.orbit,
            "frequency_hz": self.frequency_hz,
            "period_s": self.period,
            "amplitude": self.amplitude,
            "nu_min": self.nu_min,
            "nu_max": self.nu_max,
            "near_separatrix": self.near_separatrix,
            "equilibria": self.equilibria,
            "error": self.error,
        }


#: The result columns of a sweep after the swept values, in the order of :meth:`SweepPoint.row`.
RESULT_COLUMNS = tuple(c.name for c in SWEEP_COLUMNS)  # their units and descriptions: granosc.analysis.columns
"""The result columns of a sweep, after the swept values (the CSV header's order).

Examples
--------
>>> RESULT_COLUMNS[:3]
('kind', 'orbit', 'frequency_hz')
"""
#: The regimes of the ``orbit`` column, a categorical refinement of ``kind``.
REGIMES = ("centre orbit", "over the saddle", "near separatrix", "separatrix", "equilibrium", "unbounded", "failed")
"""The values of a sweep's ``orbit`` column: a periodic orbit about one centre
(``centre orbit``) or about both wells (``over the saddle``), one with a turning
point or a saddle passage close to the separatrix (``near separatrix``), the
separatrix itself, a start at rest on an equilibrium, an orbit that leaves the
range, and a point that could not be computed.

Examples
--------
>>> REGIMES[:2]
('centre orbit', 'over the saddle')
"""


def regime(kind: str, near_separatrix: bool, nu_min: float | None, nu_max: float | None, saddles) -> str:
    """The ``orbit`` column's value (:data:`REGIMES`) of an orbit.

    Parameters
    ----------
    kind : str
        The orbit's kind (:class:`granosc.analysis.orbits.OrbitKind`), or ``failed``.
    near_separatrix : bool
        Its flag.
    nu_min, nu_max : float or None
        Its turning points.
    saddles : iterable of float
        The model's saddles (maxima of ``U``) at the point.

    Examples
    --------
    >>> regime("periodic", False, 0.59, 0.61, [0.6]), regime("periodic", False, 0.6007, 0.601, [0.6])
    ('over the saddle', 'centre orbit')
    """
    if kind == "periodic":
        if near_separatrix:
            return "near separatrix"
        over = nu_min is not None and nu_max is not None and any(nu_min < s < nu_max for s in saddles)
        return "over the saddle" if over else "centre orbit"
    return {"separatrix": "separatrix", "equilibrium": "equilibrium", "unbounded": "unbounded"}.get(str(kind), "failed")


@dataclass(frozen=True)
class SweepResult:
    """All points of a sweep, in grid order, as columns.

    Parameters
    ----------
    names : tuple of str
        The full names of the swept quantities.
    columns : dict of ndarray
        One array per swept name (SI) and per :data:`RESULT_COLUMNS` entry
        (``kind`` and ``error`` as object arrays of str, ``near_separatrix``
        bool, the rest float: Hz, s, volume fractions), all of one length.
    method : str
        ``"exact"`` or ``"integrate"``.
    start : dict
        The start of every orbit: ``nu`` or ``nu1``, and ``rate`` (1/s).
    quantities : dict
        The swept quantities (:class:`granosc.model.Quantity`: SI unit and
        description) by full name, for the faces that show units
        (:meth:`to_xarray`); empty where not known.

    Examples
    --------
    >>> import granosc
    >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007)
    >>> swept.names, swept.column("frequency_hz").round(2).tolist()  # K in N/m, f in Hz
    (('linear_contact.K',), [22.06, 26.08, 27.5])
    """

    names: tuple[str, ...]
    columns: dict
    method: str
    start: dict = field(default_factory=dict)
    quantities: dict = field(default_factory=dict)

    @classmethod
    def of_points(cls, names, points: Sequence[SweepPoint], method: str, start: dict | None = None) -> SweepResult:
        """The result holding ``points`` (:class:`SweepPoint`), in their order.

        Parameters
        ----------
        names : sequence of str
            The swept quantities' full names (keys of each point's ``values``).
        points : sequence of SweepPoint
            The points, in grid order.
        method : str
            ``"exact"`` or ``"integrate"``.
        start : dict, optional
            The start of every orbit.

        Examples
        --------
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4,
        ...                                                      0.6007, 0.60096)], "exact")
        >>> result.column("nu0"), result.column("kind")
        (array([0.6]), array(['periodic'], dtype=object))
        """
        rows = [p.row() for p in points]
        return cls(
            names=tuple(names), columns=_columns_of_rows(tuple(names), rows), method=method, start=dict(start or {})
        )

    def __len__(self) -> int:
        return len(self.columns["kind"])

    def column(self, key: str) -> np.ndarray:
        """One column (a swept name, or ``frequency_hz``, ``amplitude``, ...) as an array.

        Parameters
        ----------
        key : str
            A swept name or one of :data:`RESULT_COLUMNS` (``"kind"`` gives an object array).

        Examples
        --------
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4,
        ...                                                      0.6007, 0.60096)], "exact")
        >>> result.column("amplitude")
        array([0.00013])
        """
        if key not in self.columns:
            raise ParameterError(f"column {key!r}: expected one of {', '.join(self.columns)}")
        return self.columns[key]

    @property
    def grid(self) -> tuple[tuple[float, ...], ...]:
        """The values of each point, SI, in the order of ``names``.

        Examples
        --------
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4,
        ...                                                      0.6007, 0.60096)], "exact")
        >>> result.grid
        ((0.6,),)
        """
        return tuple(zip(*(self.columns[n].tolist() for n in self.names), strict=False))

    @cached_property
    def points(self) -> tuple[SweepPoint, ...]:
        """The points as :class:`SweepPoint` objects (built on first use, about a
        microsecond each: a large sweep is best read by :meth:`column`, or :meth:`point`).

        Examples
        --------
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4,
        ...                                                      0.6007, 0.60096)], "exact")
        >>> [p.kind for p in result.points]
        ['periodic']
        """
        return tuple(
            SweepPoint(
                values=dict(zip(self.names, values, strict=False)),
                kind=kind,
                frequency_hz=f,
                period=T,
                amplitude=amp,
                nu_min=lo,
                nu_max=hi,
                near_separatrix=near,
                error=err,
                orbit=orbit,
                equilibria=count,
            )
            for values, kind, orbit, f, T, amp, lo, hi, near, count, err in zip(
                self.grid, *(self.columns[k].tolist() for k in RESULT_COLUMNS), strict=False
            )
        )

    def point(self, i: int) -> SweepPoint:
        """Point ``i`` (grid order) as a :class:`SweepPoint`.

        Parameters
        ----------
        i : int
            The point's index in grid order.

        Examples
        --------
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4,
        ...                                                      0.6007, 0.60096)], "exact")
        >>> result.point(0).frequency_hz
        26.08
        """
        c = self.columns
        return SweepPoint(
            values={n: float(c[n][i]) for n in self.names},
            kind=str(c["kind"][i]),
            frequency_hz=float(c["frequency_hz"][i]),
            period=float(c["period_s"][i]),
            amplitude=float(c["amplitude"][i]),
            nu_min=float(c["nu_min"][i]),
            nu_max=float(c["nu_max"][i]),
            near_separatrix=bool(c["near_separatrix"][i]),
            error=str(c["error"][i]),
            orbit=str(c["orbit"][i]),
            equilibria=int(c["equilibria"][i]),
        )

    def to_dict(self) -> dict[str, Any]:
        """The sweep as plain data for JSON: names, method, start, and each
        point's row (NaN as ``None``).

        Examples
        --------
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "failed", float("nan"),
        ...                      float("nan"), float("nan"), float("nan"), float("nan"), error="left the range")],
        ...                      "exact", {"nu": 0.6007, "nu1": None, "rate": 0.0})
        >>> result.to_dict()["points"][0]["frequency_hz"], result.to_dict()["points"][0]["error"]
        (None, 'left the range')
        """
        return jsonable(
            {
                "names": list(self.names),
                "method": self.method,
                "start": self.start,
                "points": [p.row() for p in self.points],
            }
        )

    def write_csv(self, path) -> None:
        """One row per point (:meth:`SweepPoint.row`, SI, floats to 17 digits).

        Parameters
        ----------
        path : str or path-like
            The CSV file to write (parent folders made).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> result = SweepResult.of_points(("nu0",), [SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4,
        ...                                                      0.6007, 0.60096)], "exact")
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "sweep.csv"
        >>> result.write_csv(path)
        >>> header, row = path.read_text().splitlines()
        >>> header, row.split(",")[:3]
        ('nu0,kind,orbit,frequency_hz,period_s,amplitude,nu_min,nu_max,near_separatrix,equilibria,error', ['0.59999999999999998', 'periodic', ''])
        """  # noqa: E501 (doctest output is one line, as printed)
        with atomic_open(path, newline="") as fh:  # complete or not at all
            fh.write(",".join((*self.names, *RESULT_COLUMNS)) + "\n")
            write_result_rows(fh, self.names, self.columns)

    def to_pandas(self):
        """The sweep as a :class:`pandas.DataFrame`: a row per point in grid order,
        indexed by the swept values (a ``MultiIndex`` for several), a column per
        :data:`RESULT_COLUMNS` entry; see :mod:`granosc.analysis.frames`.

        ``kind`` and ``orbit`` are categorical, ``equilibria`` a nullable
        integer (missing where unknown), the numbers float64 in SI (Hz, s; NaN
        where a point has none), ``error`` the reason a point failed.  Units and
        descriptions are in ``attrs["units"]`` and ``attrs["descriptions"]``.

        Raises
        ------
        GranoscError
            pandas is not installed (``pip install 'granosc[pandas]'``).

        Examples
        --------
        >>> import granosc
        >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0], "nu0": [0.59, 0.6]},
        ...                       nu=0.6007)
        >>> frame = swept.to_pandas()
        >>> frame.index.names, frame.loc[(4109.0, 0.6), "frequency_hz"].round(2), frame.attrs["units"]["frequency_hz"]
        (FrozenList(['linear_contact.K', 'nu0']), np.float64(27.5), 'Hz')
        """
        from .frames import sweep_frame

        return sweep_frame(self)

    def to_xarray(self):
        """The sweep as an :class:`xarray.Dataset` on its grid's axes: a K x nu0
        sweep has dimensions ``linear_contact.K`` and ``nu0`` (one dimension
        ``point`` where the points are no grid), a variable per
        :data:`RESULT_COLUMNS` entry with ``units`` and ``long_name``; write it
        with ``to_netcdf(path, engine="scipy")`` or ``to_zarr(path)``.  See
        :mod:`granosc.analysis.frames`.

        Raises
        ------
        GranoscError
            xarray is not installed (``pip install 'granosc[xarray]'``).

        Examples
        --------
        >>> import granosc
        >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0], "nu0": [0.59, 0.6]},
        ...                       nu=0.6007)
        >>> ds = swept.to_xarray()
        >>> dict(ds.sizes), ds["linear_contact.K"].attrs["units"], ds["period_s"].attrs["units"]
        ({'linear_contact.K': 2, 'nu0': 2}, 'N/m', 's')
        >>> ds["frequency_hz"].sel(nu0=0.6).round(2).values.tolist()  # Hz, at K = 41 and 4109 N/m
        [22.06, 27.5]
        """
        from .frames import sweep_dataset

        return sweep_dataset(self)


def _columns_of_rows(names: tuple[str, ...], rows: list[dict]) -> dict[str, np.ndarray]:
    """Rows (:meth:`SweepPoint.row`) as columns."""
    out: dict[str, np.ndarray] = {n: np.array([r[n] for r in rows], dtype=float) for n in names}
    for key in RESULT_COLUMNS:
        dtype = (
            object
            if key in ("kind", "orbit", "error")
            else bool
            if key == "near_separatrix"
            else np.int64
            if key == "equilibria"
            else float
        )
        out[key] = np.array([str(r[key]) if dtype is object else r[key] for r in rows], dtype=dtype)
    return out


def write_result_rows(fh, names: tuple[str, ...], columns: dict) -> None:
    """The rows of ``columns`` as CSV lines (floats as ``"%.17g"``, texts quoted as
    ``csv`` would), vectorised in blocks (:func:`granosc.io.csvrows.write_rows`)."""
    write_rows(fh, [columns[key] for key in (*names, *RESULT_COLUMNS)])


@dataclass(frozen=True)
class StreamedSweep:
    """A sweep too large to keep in memory, whose rows went to a CSV file as
    they were computed (:func:`sweep` with ``out``).

    Parameters
    ----------
    names : tuple of str
        The full names of the swept quantities.
    path : str
        The CSV file, one row per point in grid order (as :meth:`SweepResult.write_csv`).
    count : int
        Points computed.
    kinds : dict
        How many points are of each orbit kind (``periodic``, ``failed``, ...).
    frequency_range : tuple of float
        The lowest and highest finite frequency, Hz (NaN, NaN when none).
    method : str
        ``"exact"`` or ``"integrate"``.
    start : dict
        The start of every orbit: ``nu`` or ``nu1``, and ``rate`` (1/s).
    quantities : dict
        The swept quantities (:class:`granosc.model.Quantity`) by full name.

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.csv"
    >>> s = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007,
    ...                   executor=ThreadPoolExecutor(1), out=path, memory_points=2)
    >>> s.count, s.kinds, len(path.read_text().splitlines())
    (3, {'periodic': 3}, 4)
    """

    names: tuple[str, ...]
    path: str
    count: int
    kinds: dict
    frequency_range: tuple[float, float]
    method: str
    start: dict = field(default_factory=dict)
    quantities: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The summary as plain data for JSON (NaN as ``None``).

        Examples
        --------
        >>> s = StreamedSweep(("nu0",), "s.csv", 2, {"failed": 2}, (float("nan"), float("nan")), "exact")
        >>> s.to_dict()["frequency_range"], s.to_dict()["kinds"]
        ([None, None], {'failed': 2})
        """
        return jsonable(
            {
                "names": list(self.names),
                "method": self.method,
                "start": self.start,
                "path": self.path,
                "count": self.count,
                "kinds": self.kinds,
                "frequency_range": list(self.frequency_range),
            }
        )

    def result(self) -> SweepResult:
        """The whole sweep read back from its CSV file into memory, as a :class:`SweepResult`
        (about 100 bytes a point; a file beyond memory is read in pieces:
        ``pandas.read_csv(path, chunksize=...)``).

        Raises
        ------
        GranoscError
            pandas (which reads the file) is not installed.

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.csv"
        >>> s = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007, out=path,
        ...                   memory_points=1)
        >>> s.result().column("frequency_hz").round(2).tolist()  # Hz
        [22.06, 27.5]
        """
        from .frames import read_sweep_csv

        return SweepResult(
            names=self.names,
            columns=read_sweep_csv(self.path, self.names),
            method=self.method,
            start=dict(self.start),
            quantities=dict(self.quantities),
        )

    def to_pandas(self):
        """The sweep read from its CSV file as :meth:`SweepResult.to_pandas` gives it.

        Raises
        ------
        GranoscError
            pandas is not installed.

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.csv"
        >>> s = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007, out=path,
        ...                   memory_points=1)
        >>> s.to_pandas()["kind"].tolist()
        ['periodic', 'periodic']
        """
        return self.result().to_pandas()

    def to_xarray(self):
        """The sweep read from its CSV file as :meth:`SweepResult.to_xarray` gives it.

        Raises
        ------
        GranoscError
            pandas or xarray is not installed.

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.csv"
        >>> s = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007, out=path,
        ...                   memory_points=1)
        >>> s.to_xarray()["linear_contact.K"].attrs["units"]
        'N/m'
        """
        return self.result().to_xarray()
