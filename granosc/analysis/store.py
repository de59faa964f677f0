"""Sweeps too large for memory, chunk by chunk into a resumable Zarr store.

:func:`sweep_to_store` cuts the grid into chunks of ``chunk_points`` points,
computes each with :func:`granosc.analysis.sweep.run_chunk` on any
:class:`concurrent.futures.Executor` (a process pool by default, a Dask
cluster's ``client.get_executor()``, or this process for a small grid), and
writes each chunk's columns into a Zarr v3 group as soon as it arrives.  A
chunk is marked done only after its data are written, so an interrupted run
(Ctrl-C, a killed job, a lost cluster) is resumed by the same call: only the
chunks not done are computed, and the arrays are those of an uninterrupted
run (a point's digits do not depend on its chunk).  :func:`open_store` reads
a store back, column by column.

Layout of a store (a directory)::

    zarr.json                    group; attributes["granosc_sweep"]: what was swept (names, shape,
                                 start, method, model spec hash, granosc version, chunk_points, axes,
                                 and the swept quantities' units, descriptions and ranges)
    axes/<name>                  each swept quantity's values, SI
    <name>, frequency_hz, ...    one 1-D array per column of SweepResult, chunked along the grid index
                                 (grid order: the last name fastest), chunk_points per chunk; float64
                                 columns as float64, ``kind`` and ``orbit`` as int8 codes
                                 (attributes["categories"], -1 where not computed), ``near_separatrix``
                                 bool, ``equilibria`` int64, ``error`` as variable-length strings
    chunks/done                  one flag per chunk, set after the chunk's data and tallies
    chunks/kinds, chunks/frequency_min, chunks/frequency_max
                                 each chunk's kind counts and frequency range (Hz), for the summary

Zarr is an optional dependency (``pip install 'granosc[dask]'``); this module
imports it only when a store is written or read.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import AnalysisError, GranoscError, ParameterError, clip, expect_count, expect_real
from . import sweep as sweep_module
from .orbits import OrbitKind
from .pool import process_pool
from .results import jsonable
from .sweep import MAX_POINTS, grid_columns
from .sweep_result import REGIMES, RESULT_COLUMNS, SweepResult

__all__ = [
    "StoredSweep",
    "SweepStore",
    "sweep_to_store",
    "open_store",
    "CHUNK_POINTS",
    "MAX_CHUNK_POINTS",
    "MAX_CHUNKS",
    "IN_PROCESS_POINTS",
    "STORE_FORMAT",
    "CATEGORIES",
    "require_zarr",
]

#: Points per chunk of a store by default: a float column's chunk is 2 MB
#: (Zarr reads and writes best in chunks of a few MB), a task about two
#: seconds of the array engine, and a 1e9-point grid 3815 chunks.
CHUNK_POINTS = 262144
"""Points per chunk of a store by default (``chunk_points``).

Examples
--------
>>> CHUNK_POINTS * 8 / 2**20  # MB per float64 column chunk
2.0
"""
#: The largest ``chunk_points``: a task's columns (about 100 bytes a point)
#: stay a few hundred MB in flight.
MAX_CHUNK_POINTS = 4_194_304
"""The most points per chunk (``chunk_points``).

Examples
--------
>>> MAX_CHUNK_POINTS == 2**22
True
"""
#: The most chunks of a store: each chunk is one file per column, so a tiny
#: ``chunk_points`` on a large grid would be millions of files.
MAX_CHUNKS = 1_000_000
"""The most chunks a store may have (points / ``chunk_points``, rounded up).

Examples
--------
>>> MAX_CHUNKS
1000000
"""
#: A grid of at most this many points is computed in this process when no
#: executor is given (about four seconds of the array engine): a process pool
#: costs each worker a rebuild of the model, seconds of sympy.
IN_PROCESS_POINTS = 2 * CHUNK_POINTS
"""Points computed in this process at most when no executor is given.

Examples
--------
>>> IN_PROCESS_POINTS == 2 * CHUNK_POINTS
True
"""
#: The version of the store's layout, in its attributes: a store of another
#: version is refused, not read or extended.
STORE_FORMAT = 1
"""The layout version a store records (``attributes["granosc_sweep"]["format"]``).

Examples
--------
>>> STORE_FORMAT
1
"""
#: The text columns kept as int8 codes, with their categories: fixed, so
#: that a code means the same in every chunk and every run.  Other text
#: columns (``error``) are variable-length strings.
CATEGORIES: dict[str, tuple[str, ...]] = {"kind": (*(str(k) for k in OrbitKind), "failed"), "orbit": REGIMES}
"""The categorical columns of a store and their categories (code ``i`` is ``categories[i]``, -1 not computed).

Examples
--------
>>> CATEGORIES["kind"]
('periodic', 'separatrix', 'unbounded', 'equilibrium', 'failed')
>>> CATEGORIES["orbit"][:2]
('centre orbit', 'over the saddle')
"""
#: The key of the group attributes that describe a sweep store.
_ATTRS = "granosc_sweep"
#: Code of a point not computed yet, in a categorical column.
_NOT_COMPUTED = -1
#: Zarr chunk of an axis array (values).
_AXIS_CHUNK = 1 << 20


def require_zarr():
    """The zarr module (3 or later), or one clear error naming the extra that installs it.

    Raises
    ------
    GranoscError
        zarr is not installed, or older than 3 (``pip install 'granosc[dask]'``).

    Examples
    --------
    >>> int(require_zarr().__version__.split(".")[0]) >= 3
    True
    """
    try:
        import zarr
    except ImportError:
        raise GranoscError("Zarr output needs zarr 3 or later: pip install 'granosc[dask]'") from None
    major = zarr.__version__.split(".")[0]
    if not major.isdigit() or int(major) < 3:
        raise GranoscError(
            f"Zarr output needs zarr 3 or later, found zarr {zarr.__version__}: pip install 'granosc[dask]'"
        )
    return zarr


@dataclass(frozen=True)
class StoredSweep:
    """The summary of a sweep written to a Zarr store (:func:`sweep_to_store`).

    Parameters
    ----------
    names : tuple of str
        The full names of the swept quantities.
    path : str
        The store (a directory); :func:`open_store` reads it.
    count : int
        Points in the store, all computed.
    computed : int
        Points computed by this call (the rest were done by an earlier run).
    kinds : dict
        How many points are of each orbit kind (``periodic``, ``failed``, ...).
    frequency_range : tuple of float
        The lowest and highest finite frequency, Hz (NaN, NaN when none).
    shape : tuple of int
        Values per swept quantity (the grid is their product).
    method : str
        ``"exact"``.
    start : dict
        The start of every orbit: ``nu`` or ``nu1``, and ``rate`` (1/s).

    Examples
    --------
    >>> s = StoredSweep(("nu0",), "s.zarr", 2, 2, {"failed": 2}, (float("nan"), float("nan")), (2,), "exact")
    >>> s.to_dict()["frequency_range"], s.to_dict()["kinds"]
    ([None, None], {'failed': 2})
    """

    names: tuple[str, ...]
    path: str
    count: int
    computed: int
    kinds: dict
    frequency_range: tuple[float, float]
    shape: tuple[int, ...]
    method: str
    start: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The summary as plain data for JSON (NaN as ``None``).

        Examples
        --------
        >>> StoredSweep(("nu0",), "s.zarr", 3, 1, {"periodic": 3}, (20.0, 27.0), (3,), "exact").to_dict()["computed"]
        1
        """
        return jsonable(
            {
                "names": list(self.names),
                "method": self.method,
                "start": self.start,
                "path": self.path,
                "count": self.count,
                "computed": self.computed,
                "kinds": self.kinds,
                "frequency_range": list(self.frequency_range),
                "shape": list(self.shape),
            }
        )


@dataclass(frozen=True)
class SweepStore:
    """A sweep store opened for reading (:func:`open_store`).

    Parameters
    ----------
    path : str
        The store's directory.
    names : tuple of str
        The full names of the swept quantities.
    shape : tuple of int
        Values per swept quantity.
    method : str
        ``"exact"``.
    start : dict
        The start of every orbit.
    chunk_points : int
        Points per chunk.
    done : ndarray of bool
        Which chunks are computed.
    arrays : dict
        The store's column arrays as Zarr arrays (lazy; ``kind`` as codes),
        keyed as :attr:`SweepResult.columns`; empty before the first chunk.
    attributes : dict
        Everything the store records of the sweep (spec hash, granosc version, axes).

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.zarr"
    >>> _ = sweep_to_store(granosc.scenario_model("fig6").model, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007, path=path)
    >>> store = open_store(path)
    >>> store.complete, len(store), store.column("kind").tolist()
    (True, 3, ['periodic', 'periodic', 'periodic'])
    """

    path: str
    names: tuple[str, ...]
    shape: tuple[int, ...]
    method: str
    start: dict
    chunk_points: int
    done: np.ndarray
    arrays: dict
    attributes: dict

    def __len__(self) -> int:
        return math.prod(self.shape)

    @property
    def complete(self) -> bool:
        """Every chunk computed.

        Examples
        --------
        >>> import numpy as np
        >>> SweepStore("s", ("nu0",), (2,), "exact", {}, 1, np.array([True, False]), {}, {}).complete
        False
        """
        return bool(self.done.all())

    def column(self, key: str, lo: int = 0, hi: int | None = None) -> np.ndarray:
        """Points ``lo`` to ``hi`` (grid order) of one column, as :attr:`SweepResult.columns` holds it:
        float64 (SI, Hz, s), ``kind`` and ``error`` object arrays of str, ``near_separatrix`` bool.
        Points of chunks not done read as NaN, ``kind`` ``""``.

        Parameters
        ----------
        key : str
            A swept name or a result column (``frequency_hz``, ``kind``, ...).
        lo, hi : int
            The first point and one past the last (default: all).

        Raises
        ------
        ParameterError
            An unknown column, or a range outside ``0 .. len(store)``.

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.zarr"
        >>> _ = sweep_to_store(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007, path=path)
        >>> open_store(path).column("frequency_hz").round(2).tolist()  # Hz
        [22.06, 27.5]
        """
        if key not in self.arrays:
            known = ", ".join(self.arrays) or "none yet: no chunk is done"
            raise ParameterError(f"{self.path}: column {key!r}: expected one of {known}")
        n = len(self)
        hi = n if hi is None else hi
        if not 0 <= lo <= hi <= n:
            raise ParameterError(f"{self.path}: points {lo} to {hi}: expected 0 <= lo <= hi <= {n}")
        arr = self.arrays[key]
        raw = arr[lo:hi]
        categories = arr.attrs.get("categories")
        if categories is not None:  # "" (the last entry) for code -1: not computed
            return np.array([*categories, ""], dtype=object)[raw]
        if raw.dtype.kind in "OTU":
            return raw.astype(object)
        return raw

    @property
    def columns(self) -> dict[str, np.ndarray]:
        """Every column read whole (:meth:`column`), keyed as :attr:`SweepResult.columns`.

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.zarr"
        >>> _ = sweep_to_store(granosc.scenario_model("fig6").model, {"K": [41.0]}, nu=0.6007, path=path)
        >>> columns = open_store(path).columns
        >>> columns["linear_contact.K"].tolist(), columns["kind"].tolist(), columns["near_separatrix"].tolist()
        ([41.0], ['periodic'], [False])
        """
        return {key: self.column(key) for key in self.arrays}

    def to_result(self) -> SweepResult:
        """The whole store as a :class:`SweepResult` (in memory: for a store that fits).

        Raises
        ------
        ParameterError
            The store is not complete.

        Examples
        --------
        >>> import granosc, pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.zarr"
        >>> _ = sweep_to_store(granosc.scenario_model("fig6").model, {"K": [41.0]}, nu=0.6007, path=path)
        >>> open_store(path).to_result().point(0).kind
        'periodic'
        """
        if not self.complete:
            raise ParameterError(
                f"{self.path}: {int(self.done.sum())} of {len(self.done)} chunks done; "
                "re-run the sweep to finish the store"
            )
        return SweepResult(
            names=self.names,
            columns=self.columns,
            method=self.method,
            start=dict(self.start),
            quantities=self.quantities,
        )

    @property
    def quantities(self) -> dict:
        """The swept quantities (:class:`granosc.model.Quantity`: SI unit, description and range)
        by full name, as the store recorded them (empty for a store written before they were)."""
        found = {}
        for data in self.attributes.get("quantities") or ():
            with contextlib.suppress(KeyError, TypeError, ValueError):  # a damaged record: not known
                q = _quantity_of(data)
                found[q.name] = q
        return found


# -- what the store records of a sweep --------------------------------------------------------


def _axis_record(name: str, axis: np.ndarray) -> dict[str, Any]:
    """What identifies an axis: its name, count, ends and the SHA-256 of its float64 bytes."""
    import hashlib

    values = np.ascontiguousarray(axis, dtype="<f8")
    return {
        "name": name,
        "count": len(values),
        "first": float(values[0]),
        "last": float(values[-1]),
        "sha256": hashlib.sha256(values.tobytes()).hexdigest(),
    }


def _quantity_record(quantity) -> dict[str, Any]:
    """What a store keeps of a swept quantity (:class:`granosc.model.Quantity`): its
    name, law and every field of its parameter (unit, description, default, range;
    an exact fraction as its text, ``"3/2"``, which JSON cannot hold as a number;
    a parameter's numbers are finite)."""
    import dataclasses
    from fractions import Fraction

    fields = {f.name: getattr(quantity.parameter, f.name) for f in dataclasses.fields(quantity.parameter)}
    return {
        "name": quantity.name,
        "law": quantity.law,
        "parameter": {k: str(v) if isinstance(v, Fraction) else v for k, v in fields.items()},
    }


def _quantity_of(data: dict):
    """The :class:`granosc.model.Quantity` :func:`_quantity_record` wrote."""
    from fractions import Fraction

    from ..laws.parameter import Parameter
    from ..model.quantity import Quantity

    fields = dict(data["parameter"])
    for key in ("default", "lower", "upper"):
        if isinstance(fields.get(key), str):
            fields[key] = Fraction(fields[key])
    return Quantity(name=data["name"], parameter=Parameter(**fields), law=data["law"])


def _record(names, axes, spec_json: str, start: dict, chunk_points: int, quantities=None) -> dict[str, Any]:
    from ..cache import key_hash
    from ..plugin.registry import granosc_version

    return {
        # the swept quantities' units and descriptions, for to_result().to_xarray() read back without the
        # model (not compared on a resume: a store written before they were recorded is still the same sweep)
        "quantities": [_quantity_record(q) for q in (quantities or {}).values()],
        "format": STORE_FORMAT,
        "names": list(names),
        "shape": [len(a) for a in axes],
        "start": start,
        "method": "exact",
        "spec_hash": key_hash(spec_json),
        "granosc_version": granosc_version(),
        "chunk_points": chunk_points,
        "axes": [_axis_record(n, a) for n, a in zip(names, axes, strict=True)],
        "result_columns": list(RESULT_COLUMNS),
        "categories": {k: list(v) for k, v in CATEGORIES.items()},
    }


#: What each recorded field is called in a message when a re-run differs from the store.
_FIELDS = {
    "format": "store format",
    "names": "swept quantities",
    "shape": "grid shape",
    "start": "start",
    "method": "method",
    "spec_hash": "model (spec hash)",
    "granosc_version": "granosc version",
    "chunk_points": "chunk_points",
    "result_columns": "result columns",
    "categories": "categories",
}


def _differences(stored: dict, wanted: dict) -> list[str]:
    """What differs between the sweep a store holds and the one asked for, one phrase each."""
    out = []
    for key, what in _FIELDS.items():
        if stored.get(key) != wanted[key]:
            out.append(f"{what} {clip(json.dumps(stored.get(key)))} in the store, {clip(json.dumps(wanted[key]))} here")
    if stored.get("names") == wanted["names"]:
        # strict=False: a damaged store may record fewer axes than its names; the axes it has are compared
        for old, new in zip(stored.get("axes") or [], wanted["axes"], strict=False):
            if old != new:
                out.append(
                    f"values of {new['name']}: {old.get('count')} from {old.get('first'):.17g} to "
                    f"{old.get('last'):.17g} in the store, {new['count']} from {new['first']:.17g} to "
                    f"{new['last']:.17g} here"
                    if old.get("count")
                    else f"values of {new['name']} differ"
                )
    return out


# -- the sweep ----------------------------------------------------------------------------------


def _chunk_task(spec_json: str, names: tuple[str, ...], points: np.ndarray, start: dict) -> dict[str, np.ndarray]:
    """One chunk of a store: :func:`~granosc.analysis.sweep.run_chunk` on its points (the
    array engine takes them in blocks that stay in cache; the worker's model is
    run_chunk's, built once)."""
    return sweep_module.run_chunk(spec_json, names, points, start)


def sweep_to_store(
    model,
    params: Mapping[str, Sequence[float]],
    *,
    nu: float | None = None,
    nu1: float | None = None,
    rate: float = 0.0,
    path,
    executor: Executor | None = None,
    chunk_points: int = CHUNK_POINTS,
    progress: Callable[[int, int], None] | None = None,
    max_points: int = MAX_POINTS,
    in_flight: int | None = None,
) -> StoredSweep:
    """The sweep of ``model`` over the grid of ``params`` into a Zarr store at ``path``,
    chunk by chunk, resumed where an earlier run of the same sweep stopped.

    The grid (the cartesian product of ``params``, the last name fastest) is
    cut into chunks of ``chunk_points`` points; each chunk's columns (those of
    :class:`~granosc.analysis.sweep.SweepResult`) are written as it arrives
    and the chunk is marked done after them.  On an existing store of the same
    sweep (model spec, names, values, start, chunk size, granosc version) only
    the chunks not done are computed; the arrays are those of an uninterrupted
    run.  Memory is that of the chunks in flight (two per worker), however
    large the grid.

    Parameters
    ----------
    model : Model
        A numeric model.
    params : mapping
        Quantity name -> values (SI), as for :func:`granosc.sweep`.
    nu, nu1, rate
        The start of every orbit: ``nu`` (fixed), or ``nu0 + nu1`` at each
        point; ``rate`` in 1/s.
    path : str or path-like
        The store: a new path, an empty directory, or a store of this sweep.
    executor : Executor, optional
        Any :class:`concurrent.futures.Executor` (a Dask cluster's
        ``client.get_executor()``).  Default: this process for a grid of at
        most :data:`IN_PROCESS_POINTS` points, a process pool on every core
        beyond.
    chunk_points : int
        Points per chunk (:data:`CHUNK_POINTS`), 1 to :data:`MAX_CHUNK_POINTS`,
        at most :data:`MAX_CHUNKS` chunks.
    progress : callable, optional
        ``progress(done, total)`` (points) after each chunk written.
    max_points : int
        At most this many points (:data:`~granosc.analysis.sweep.MAX_POINTS`):
        a larger grid is refused before any work.
    in_flight : int, optional
        Chunks submitted at once at most (default two per worker of the
        executor, or per local core when it does not say).

    Returns
    -------
    StoredSweep
        The summary of the whole store (kinds and frequency range of every point).

    Raises
    ------
    ParameterError, UnknownNameError
        A bad start, quantity, value or chunk size, too many points, a
        contracted model, a path that cannot be a store (a file, a folder of
        other files, an unwritable place), or a store of another sweep at
        ``path`` (the message names what differs).
    GranoscError
        zarr 3 is not installed.

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.zarr"
    >>> fig6 = granosc.scenario_model("fig6").model
    >>> s = sweep_to_store(fig6, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007, path=path, chunk_points=2)  # K in N/m
    >>> s.count, s.computed, s.kinds, [round(f, 2) for f in s.frequency_range]  # Hz
    (3, 3, {'periodic': 3}, [22.06, 27.5])
    >>> sweep_to_store(fig6, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007, path=path, chunk_points=2).computed
    0
    """
    zarr = require_zarr()
    if (nu is None) == (nu1 is None):
        raise ParameterError("give the start of the orbits as nu or as nu1 (not both)")
    nu, nu1 = (None if v is None else expect_real(k, v) for k, v in (("nu", nu), ("nu1", nu1)))
    rate = expect_real("rate", rate)
    chunk_points = expect_count("chunk_points", chunk_points, 1)
    if chunk_points > MAX_CHUNK_POINTS:
        raise ParameterError(f"chunk_points = {chunk_points}: expected 1 to {MAX_CHUNK_POINTS}")
    if in_flight is not None:
        in_flight = expect_count("in_flight", in_flight, 1)
    if getattr(model, "contraction", None) is not None:
        raise ParameterError(
            "sweeps of a contracted model are not supported: the contraction's origin is an "
            "equilibrium that moves with the swept values; run an [experiment] instead"
        )
    names, axes = sweep_module.grid_axes(
        model, params, expect_count("max_points", max_points, 1), caller="sweep_to_store"
    )
    total = math.prod(len(a) for a in axes)
    n_chunks = -(-total // chunk_points)
    if n_chunks > MAX_CHUNKS:
        raise ParameterError(
            f"chunk_points = {chunk_points}: {total} points make {n_chunks} chunks, more than "
            f"{MAX_CHUNKS} (a file per chunk and column); expected at least "
            f"{-(-total // MAX_CHUNKS)} points per chunk"
        )
    spec_json = json.dumps(model.to_spec())
    start = {"nu": nu, "nu1": nu1, "rate": rate}
    record = _record(names, axes, spec_json, start, chunk_points, {n: model.quantity(n) for n in names})
    with _writer_lock(Path(path)):
        return _sweep_into(
            zarr,
            Path(path),
            record,
            axes,
            n_chunks,
            total,
            chunk_points,
            spec_json,
            names,
            start,
            executor,
            in_flight,
            progress,
        )


def _sweep_into(
    zarr,
    path: Path,
    record: dict,
    axes,
    n_chunks: int,
    total: int,
    chunk_points: int,
    spec_json: str,
    names,
    start: dict,
    executor,
    in_flight,
    progress,
) -> StoredSweep:
    """:func:`sweep_to_store`'s work, under the store's writer lock."""
    store = _Store.open_or_create(zarr, path, record, axes, n_chunks)
    todo = [k for k in range(n_chunks) if not store.done[k]]
    computed = 0

    def points(k: int) -> np.ndarray:
        return np.stack(grid_columns(axes, k * chunk_points, min(total, (k + 1) * chunk_points)), axis=1)

    def written(k: int, cols: dict) -> None:
        nonlocal computed
        store.write(k, k * chunk_points, cols)
        computed += len(cols["kind"])
        if progress is not None:
            progress(int(store.done_points(total)), total)

    if todo and executor is None and total <= IN_PROCESS_POINTS:
        for k in todo:  # here: the model built once, in this process (run_chunk's cache)
            written(k, _chunk_task(spec_json, names, points(k), start))
    elif todo:
        with process_pool() if executor is None else contextlib.nullcontext(executor) as pool:
            workers = getattr(pool, "_max_workers", None) or os.cpu_count() or 1
            _run(pool, todo, in_flight or 2 * workers, lambda k: (spec_json, names, points(k), start), written)
    return store.summary(str(path), names, computed, total)


@contextlib.contextmanager
def _writer_lock(path: Path):
    """One writer at a time per store: an exclusive ``flock`` on the store's
    folder (made here if new) for as long as a sweep writes it.  The kernel
    releases it however the writer ends, so a killed run leaves no stale lock.
    Where ``flock`` is missing (Windows) or the path is not a folder (the
    store's own check then says so), no lock is taken.

    Raises
    ------
    ParameterError
        When another process (or another sweep in this one) is writing the store.
    """
    try:
        import fcntl
    except ImportError:  # no flock here: one writer is the user's to ensure
        yield
        return
    if path.exists() and not path.is_dir():
        yield
        return
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDONLY)
    except OSError as exc:
        raise ParameterError(f"{path}: cannot write a sweep store there: {exc.strerror or exc}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ParameterError(
                f"{path}: another sweep is writing this store now; wait for it to end (a store "
                "resumes where it stopped) or give another path"
            ) from None
        except OSError:  # a file system without locks: as without flock
            pass
        yield
    finally:
        os.close(fd)  # closing the folder's descriptor releases the lock


def _run(executor: Executor, todo: list[int], in_flight: int, task_args, written) -> None:
    """The chunks ``todo`` on ``executor``, at most ``in_flight`` at once, each
    written as it finishes (in any order: each has its own place)."""
    futures: dict = {}
    queue = iter(todo)
    try:
        for k in queue:
            futures[executor.submit(_chunk_task, *task_args(k))] = k
            if len(futures) >= in_flight:
                break
        while futures:
            finished, _ = wait(futures, return_when=FIRST_COMPLETED)
            # in chunk order: an earlier chunk's failure stops the run before a later chunk that
            # finished with it is written (a set's order would make what an interrupt leaves depend on timing)
            for fut in sorted(finished, key=futures.__getitem__):
                written(futures.pop(fut), fut.result())
            for k in queue:
                futures[executor.submit(_chunk_task, *task_args(k))] = k
                if len(futures) >= in_flight:
                    break
    except BaseException:  # an interrupt or a failed chunk: what is pending is not worth running
        # A process pool is left alone: granosc's (pool.process_pool) ends its workers and fails
        # their pieces itself, and a cancel racing that fails in the pool's thread (CPython 3.11);
        # at most in_flight chunks are pending in any case.
        if not isinstance(executor, ProcessPoolExecutor):
            for fut in futures:
                fut.cancel()
        raise


# -- the store on disk --------------------------------------------------------------------------


class _Store:
    """An open store being written: its group, column arrays (made on the first
    chunk, from its columns' types) and per-chunk flags and tallies."""

    def __init__(self, zarr, group, record: dict, n_chunks: int):
        self.zarr, self.group, self.record = zarr, group, record
        self.chunk_points = record["chunk_points"]
        self.total = math.prod(record["shape"])
        chunks = group["chunks"]
        self.done_array, self.kinds_array = chunks["done"], chunks["kinds"]
        self.fmin_array, self.fmax_array = chunks["frequency_min"], chunks["frequency_max"]
        self.done = np.asarray(self.done_array[:], dtype=bool)
        self.columns = {key: group[key] for key in record.get("columns", ())}

    @classmethod
    def open_or_create(cls, zarr, path: Path, record: dict, axes: list[np.ndarray], n_chunks: int) -> _Store:
        if path.exists() and not path.is_dir():
            raise ParameterError(f"{path}: exists and is not a folder; a sweep store is a folder: give a new path")
        if (path / "zarr.json").is_file():
            stored = _read_record(zarr, path)
            differs = _differences(stored, record)
            if differs:
                raise ParameterError(
                    f"{path}: holds another sweep ({'; '.join(differs)}); give a new path, or "
                    "remove the store to start again"
                )
            return cls(zarr, zarr.open_group(store=str(path), mode="r+"), stored, n_chunks)
        if path.is_dir() and any(path.iterdir()):
            raise ParameterError(
                f"{path}: a folder of other files, not a sweep store; give a new path or an empty folder"
            )
        try:
            group = zarr.open_group(store=str(path), mode="w-", zarr_format=3)
            axis_group = group.create_group("axes")
            for rec, axis in zip(record["axes"], axes, strict=True):
                arr = axis_group.create_array(
                    rec["name"], shape=axis.shape, dtype="f8", chunks=(min(len(axis), _AXIS_CHUNK),)
                )
                arr[:] = axis
            chunks = group.create_group("chunks")
            # a flag is one byte in its own file, written after its chunk: uncompressed
            chunks.create_array("done", shape=(n_chunks,), chunks=(1,), dtype=bool, fill_value=False, compressors=None)
            chunks.create_array(
                "kinds",
                shape=(n_chunks, len(CATEGORIES["kind"])),
                chunks=(1, len(CATEGORIES["kind"])),
                dtype="i8",
                fill_value=0,
            )
            for key in ("frequency_min", "frequency_max"):
                chunks.create_array(key, shape=(n_chunks,), chunks=(1,), dtype="f8", fill_value=math.nan)
            group.attrs[_ATTRS] = record  # last: a folder without it is not taken for a store
        except OSError as exc:
            raise ParameterError(f"{path}: cannot write a sweep store there: {exc.strerror or exc}") from None
        return cls(zarr, group, record, n_chunks)

    def _make_columns(self, cols: dict[str, np.ndarray]) -> None:
        """The column arrays, typed after the first chunk's columns, recorded in the attributes."""
        n, c = self.total, (min(self.total, self.chunk_points),)
        for key, col in cols.items():
            if key in CATEGORIES:
                arr = self.group.create_array(
                    key,
                    shape=(n,),
                    chunks=c,
                    dtype="i1",
                    fill_value=_NOT_COMPUTED,
                    attributes={"categories": list(CATEGORIES[key])},
                    overwrite=True,
                )
            elif col.dtype == object:
                arr = self.group.create_array(key, shape=(n,), chunks=c, dtype=str, fill_value="", overwrite=True)
            elif col.dtype == bool:
                arr = self.group.create_array(key, shape=(n,), chunks=c, dtype=bool, fill_value=False, overwrite=True)
            elif col.dtype.kind in "iu":
                arr = self.group.create_array(key, shape=(n,), chunks=c, dtype="i8", fill_value=-1, overwrite=True)
            else:
                arr = self.group.create_array(
                    key, shape=(n,), chunks=c, dtype="f8", fill_value=math.nan, overwrite=True
                )
            self.columns[key] = arr
        self.record = {**self.record, "columns": list(cols)}
        self.group.attrs[_ATTRS] = self.record

    def write(self, k: int, lo: int, cols: dict[str, np.ndarray]) -> None:
        """Chunk ``k`` (points from ``lo``): its columns, its tallies, then its flag."""
        if not self.columns:
            self._make_columns(cols)
        if list(cols) != list(self.columns):
            raise AnalysisError(
                f"{self.group.store}: chunk {k} has the columns {', '.join(cols)}, the store {', '.join(self.columns)}"
            )
        hi = lo + len(cols["kind"])
        for key, col in cols.items():
            self.columns[key][lo:hi] = _encode(key, col) if key in CATEGORIES else col
        codes = _encode("kind", cols["kind"])
        self.kinds_array[k, :] = np.bincount(codes, minlength=len(CATEGORIES["kind"]))
        f = cols["frequency_hz"][np.isfinite(cols["frequency_hz"])]
        if len(f):
            self.fmin_array[k], self.fmax_array[k] = float(f.min()), float(f.max())
        self.done_array[k] = True
        self.done[k] = True

    def done_points(self, total: int) -> int:
        last = len(self.done) - 1
        full = int(self.done.sum()) * self.chunk_points
        return full - (self.chunk_points * len(self.done) - total if self.done[last] else 0)

    def summary(self, path: str, names, computed: int, total: int) -> StoredSweep:
        counts = np.asarray(self.kinds_array[:]).sum(axis=0)
        kinds = {name: int(c) for name, c in sorted(zip(CATEGORIES["kind"], counts.tolist(), strict=True)) if c}
        lows, highs = np.asarray(self.fmin_array[:]), np.asarray(self.fmax_array[:])
        span = (float(np.nanmin(lows)), float(np.nanmax(highs))) if np.isfinite(lows).any() else (math.nan, math.nan)
        return StoredSweep(
            names=tuple(names),
            path=path,
            count=total,
            computed=computed,
            kinds=kinds,
            frequency_range=span,
            shape=tuple(self.record["shape"]),
            method=self.record["method"],
            start=dict(self.record["start"]),
        )


def _encode(key: str, col: np.ndarray) -> np.ndarray:
    """A text column as int8 codes of :data:`CATEGORIES` ``[key]``."""
    categories = CATEGORIES[key]
    values, inverse = np.unique(np.asarray(col).astype(str), return_inverse=True)
    index = {c: i for i, c in enumerate(categories)}
    unknown = [v for v in values.tolist() if v not in index]
    if unknown:
        raise AnalysisError(f"column {key}: {clip(repr(unknown[0]))} is not one of {', '.join(categories)}")
    return np.array([index[v] for v in values.tolist()], dtype=np.int8)[inverse.reshape(-1)]


def _read_record(zarr, path: Path) -> dict:
    """The sweep a store at ``path`` records, or a ParameterError saying it is not one."""
    try:
        group = zarr.open_group(store=str(path), mode="r")
        record = dict(group.attrs).get(_ATTRS)
    except (OSError, ValueError, KeyError, TypeError) as exc:  # a damaged zarr.json, another kind of node
        raise ParameterError(f"{path}: not a readable sweep store: {clip(exc, 200)}") from None
    if not isinstance(record, dict):
        raise ParameterError(
            f"{path}: a Zarr store, but not a granosc sweep store (no {_ATTRS!r} attributes); give a new path"
        )
    if record.get("format") != STORE_FORMAT:
        raise ParameterError(f"{path}: sweep store format {clip(repr(record.get('format')))}: expected {STORE_FORMAT}")
    return record


def open_store(path, *, partial: bool = False) -> SweepStore:
    """The sweep store at ``path`` (:func:`sweep_to_store`), for reading.

    Parameters
    ----------
    path : str or path-like
        The store's directory.
    partial : bool
        Open a store whose sweep is not finished (the points of chunks not
        done read as NaN, ``kind`` ``""``); by default that is an error.

    Returns
    -------
    SweepStore
        Its columns by :meth:`SweepStore.column` (numpy, read on demand) or
        :attr:`SweepStore.arrays` (Zarr arrays, lazy).

    Raises
    ------
    ParameterError
        No store at ``path``, not a granosc sweep store, or not finished
        (without ``partial``).
    GranoscError
        zarr 3 is not installed.

    Examples
    --------
    >>> import granosc, pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "k.zarr"
    >>> _ = sweep_to_store(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007, path=path)
    >>> store = open_store(path)
    >>> store.names, store.shape, store.column("linear_contact.K").tolist()  # N/m
    (('linear_contact.K',), (2,), [41.0, 4109.0])
    """
    zarr = require_zarr()
    path = Path(path)
    if not (path / "zarr.json").is_file():
        raise ParameterError(f"{path}: no sweep store there (no zarr.json)")
    record = _read_record(zarr, path)
    group = zarr.open_group(store=str(path), mode="r")
    done = np.asarray(group["chunks"]["done"][:], dtype=bool)
    if not partial and not done.all():
        raise ParameterError(
            f"{path}: {int(done.sum())} of {len(done)} chunks done; re-run the sweep to finish "
            "the store (or open it with partial=True)"
        )
    arrays = {key: group[key] for key in record.get("columns", ())}
    return SweepStore(
        path=str(path),
        names=tuple(record["names"]),
        shape=tuple(record["shape"]),
        method=record["method"],
        start=dict(record["start"]),
        chunk_points=record["chunk_points"],
        done=done,
        arrays=arrays,
        attributes=record,
    )
