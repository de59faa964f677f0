"""Parameter sweeps: frequency, amplitude and orbit type over a grid of values.

The work is a pure function of plain data, ``(model spec, names, points,
start, method)`` -> rows, so any :class:`concurrent.futures.Executor` can run
it: a process pool by default, a thread pool, or a Dask cluster's executor
(``distributed.Client(address).get_executor()``).  Each worker rebuilds the
model from its spec once and compiles it with the swept quantities left free
(:class:`~granosc.analysis.parametric.ParametricModel`), so a point costs milliseconds.

``method="exact"`` (default) analyses each orbit by quadrature;
``method="integrate"`` integrates it (``periods`` of it) instead, at a
rebuilt model per point: slower, for checking.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, ThreadPoolExecutor, as_completed, wait
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import GranoscError, ParameterError, clip, expect_count, expect_real
from ..io.atomic import atomic_open
from .pool import (  # re-exported: the sweep's pool, as before the pool had its own module
    ENDED_ON_ERROR,
    PR_SET_NAME,
    WORKERS_PER_CORE,
    daemonic,
    forks,
    max_workers,
    process_pool,
)
from .sweep_result import (  # re-exported: the results, as before they had their own module
    REGIMES,
    RESULT_COLUMNS,
    StreamedSweep,
    SweepPoint,
    SweepResult,
    regime,
    write_result_rows,
)

__all__ = [
    "SweepPoint",
    "SweepResult",
    "StreamedSweep",
    "sweep",
    "parse_range",
    "process_pool",
    "max_workers",
    "run_chunk",
    "analyse_points",
    "grid_axes",
    "grid_columns",
    "regime",
    "RESULT_COLUMNS",
    "REGIMES",
    "WORKERS_PER_CORE",
    "MAX_POINTS",
    "MEMORY_POINTS",
    "STREAM_PIECE",
]

METHODS = ("exact", "integrate")


#: The most points of a sweep (or values of a range) by default
#: (``max_points``, ``--max-points``): each point is held in memory as a
#: :class:`SweepPoint` (:data:`POINT_BYTES`) and takes about a millisecond of
#: quadrature, so a million is about 1 GB and 20 core-minutes.
MAX_POINTS = 1_000_000
"""The most points of a sweep or a range by default (``max_points``).

Examples
--------
>>> MAX_POINTS
1000000
"""
#: Bytes of memory per point of a sweep (its grid tuple, its SweepPoint and values dict), for messages.
POINT_BYTES = 1000
#: Points of a sweep kept in memory at most (``memory_points``,
#: ``--memory-points``): a larger grid is computed piece by piece and its rows
#: written to a CSV file as they come (``out``, ``--csv``), in constant memory.
MEMORY_POINTS = 1_000_000
"""Points of a sweep kept in memory at most by default (``memory_points``).

Examples
--------
>>> MEMORY_POINTS * POINT_BYTES / 1e9  # GB
1.0
"""
#: Points per task of a streamed sweep: large enough that a task is seconds of
#: work, small enough that the pieces in flight take little memory.
STREAM_PIECE = 2000
"""Points per task of a streamed sweep.

Examples
--------
>>> STREAM_PIECE
2000
"""


def _too_many(what: str, count: int, max_points: int) -> ParameterError:
    size = count * POINT_BYTES
    shown = f"{size / 1e9:.3g} GB" if size >= 1e9 else f"{size / 1e6:.3g} MB"
    return ParameterError(
        f"{what}: {count:.6g} points, more than max_points = {max_points} (about {POINT_BYTES} "
        f"bytes each in memory: {shown}); raise the limit with --max-points N "
        f"(or max_points=N), or take fewer points"
    )


def parse_range(
    text: str, log: bool, unit: str | None = None, si_unit: str = "1", reduced=None, max_points: int = MAX_POINTS
) -> np.ndarray:
    """``"start:stop:count"`` as an array (geometric with ``log``); ``start`` and
    ``stop`` may carry units (``"1e4 mg/d:1e7 mg/d:200"``), or take ``unit``;
    ``count`` at most ``max_points`` (:data:`MAX_POINTS`).

    Parameters
    ----------
    text : str
        ``"START:STOP:COUNT"`` (the CLI's ``--range``).
    log : bool
        Geometric spacing (START and STOP positive) instead of linear.
    unit : str, optional
        The unit of START and STOP given without one (``"mg/d"``).
    si_unit : str
        The SI unit of the quantity (``"N/m"``); the values come back in it.
    reduced : ReducedUnits, optional
        The grains' reduced units, for ``d``, ``mg/d``, ...
    max_points : int
        The largest COUNT accepted.

    Raises
    ------
    ParameterError
        Not three parts, a COUNT that is not a whole number from 1 to
        ``max_points``, a bad value or unit, or ``log`` with a value <= 0.

    Examples
    --------
    >>> parse_range("0.55:0.66:3", log=False)
    array([0.55 , 0.605, 0.66 ])
    >>> import granosc
    >>> grains = granosc.scenario_model("fig6").units
    >>> parse_range("1e4 mg/d:1e7 mg/d:4", log=True, si_unit="N/m", reduced=grains).round(1).tolist()  # N/m
    [20.5, 205.5, 2054.6, 20546.0]
    >>> parse_range("1:2", log=False)
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: --range '1:2': expected START:STOP:COUNT
    """
    from ..units import parse_quantity

    if not isinstance(text, str):
        raise ParameterError(f"--range {clip(repr(text))}: expected START:STOP:COUNT as a string")
    parts = text.split(":")
    if len(parts) != 3:
        raise ParameterError(f"--range {clip(repr(text))}: expected START:STOP:COUNT")
    count_text = parts[2].strip()
    if not count_text.isdigit() or len(count_text) > 18:  # 18 digits: an int64, far past any limit
        raise ParameterError(
            f"--range {clip(repr(text))}: COUNT {clip(repr(parts[2]))} is not a whole number of at most 18 digits"
        )
    count = int(count_text)
    if count < 1:
        raise ParameterError(f"--range {clip(repr(text))}: COUNT must be at least 1")
    if count > max_points:
        raise _too_many(f"--range {clip(repr(text))}", count, max_points)

    def value(s):
        s = s.strip()
        if unit and s and not any(c.isalpha() for c in s.replace("e", "").replace("E", "")):
            s = f"{s} {unit}"
        try:
            return parse_quantity(float(s) if _is_number(s) else s, si_unit, name="--range", reduced=reduced)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None

    start, stop = value(parts[0]), value(parts[1])
    if log:
        if start <= 0 or stop <= 0:
            raise ParameterError(f"--range {text!r}: --log needs positive START and STOP")
        return np.geomspace(start, stop, count)
    return np.linspace(start, stop, count)


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


# -- the work, as plain data ----------------------------------------------------------------

_WORKER_CACHE: dict[str, Any] = {}


def _parametric(spec_json: str, names: tuple[str, ...], model=None):
    """The parametric model of ``spec_json`` over ``names``, built once per process
    (from ``model`` where the caller has it, the model that spec is of, else from
    the spec) and kept for the tasks that follow and for the workers forked after."""
    key = spec_json + "|" + ",".join(names)
    pm = _WORKER_CACHE.get(key)
    if pm is None:
        from ..model.model import Model
        from .parametric import ParametricModel

        base = Model.from_spec(json.loads(spec_json)) if model is None else model
        pm = ParametricModel(base, names)
        _WORKER_CACHE.clear()  # one model at a time per worker
        _WORKER_CACHE[key] = pm
    return pm


def run_chunk(
    spec_json: str,
    names: tuple[str, ...],
    points,
    start: dict,
    method: str = "exact",
    periods: float = 20.0,
    rtol: float = 1e-10,
) -> dict[str, np.ndarray]:
    """Analyse ``points`` of the model ``spec_json``: the unit of work of a pool or a cluster.

    Returns the columns of :class:`SweepResult` (plain arrays, so that any
    executor can send them back).  The worker's parametric model is built
    once per model and names (:func:`_parametric`), not once per task.

    Parameters
    ----------
    spec_json : str
        The model's spec (:meth:`granosc.Model.to_spec`) as JSON.
    names : tuple of str
        The swept quantities' full names.
    points : array_like
        ``(n, len(names))`` values, SI (or a list of value tuples).
    start : dict
        ``nu`` or ``nu1``, and ``rate`` (1/s).
    method : str
        ``"exact"`` or ``"integrate"``.
    periods, rtol : float
        The integration's length and tolerance with ``method="integrate"``.

    Examples
    --------
    >>> import granosc, json
    >>> spec = json.dumps(granosc.scenario_model("fig6").model.to_spec())
    >>> cols = run_chunk(spec, ("linear_contact.K",), [(41.0,), (4109.0,)], {"nu": 0.6007, "rate": 0.0})
    >>> cols["kind"].tolist(), cols["frequency_hz"].round(2).tolist()  # Hz
    (['periodic', 'periodic'], [22.06, 27.5])
    """
    points = np.asarray(points, dtype=float).reshape(-1, len(names))
    pm = _parametric(spec_json, names) if method == "exact" else None
    if method == "exact":
        return analyse_points(pm, names, points.T, start)
    return _integrated(spec_json, names, points, start, periods, rtol)


def analyse_points(pm, names: tuple[str, ...], values: Sequence[np.ndarray], start: dict) -> dict[str, np.ndarray]:
    """The exact orbit at every point of ``values`` (one array per name, SI) of the
    :class:`~granosc.analysis.parametric.ParametricModel` ``pm``, as columns.

    The array engine (:func:`granosc.numeric.batch.batch_orbits`) takes every
    point it can vouch for at once; the points it defers (near a separatrix,
    an equilibrium, a fold ...) and every point of a model it cannot compile
    go through the scalar exact path one by one
    (:func:`granosc.analysis.orbits.orbit_of`).  A point whose orbit cannot be
    computed is ``failed`` with its error.

    Parameters
    ----------
    pm : ParametricModel
        The model with the swept quantities free.
    names : tuple of str
        Their full names (the columns' keys).
    values : sequence of ndarray
        One array of values per name, SI, all of one length.
    start : dict
        ``nu`` or ``nu1``, and ``rate`` (1/s).

    Examples
    --------
    >>> import granosc, numpy as np
    >>> from granosc.analysis.parametric import ParametricModel
    >>> pm = ParametricModel(granosc.scenario_model("fig6").model, ["linear_contact.K"])
    >>> cols = analyse_points(pm, ("linear_contact.K",), [np.array([41.0, 4109.0])], {"nu": 0.6, "rate": 0.0})
    >>> cols["kind"].tolist()  # at rest on the saddle: the scalar path's answer
    ['equilibrium', 'equilibrium']
    """
    values = [np.asarray(v, dtype=float) for v in values]
    cols, rest = _engine_pass(pm, names, values, start)
    _scalar_points(pm, values, start, cols, rest)
    return cols


def _engine_pass(
    pm,
    names,
    values: list[np.ndarray],
    start: dict,
    progress: Callable[[int, int], None] | None = None,
    threads: int = 1,
    spec_json: str | None = None,
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The columns of the points of ``values`` the array engine takes, computed in
    blocks of :data:`BLOCK` here (a chunk of 262144 points at once took 900 MB,
    180 MB so), on ``threads`` cores, and the indices of those it leaves to the
    scalar path (every point of a model it cannot compile).

    On more than one core, and with :data:`POOL_BLOCKS` blocks or more, the
    blocks go to a forked process pool (:func:`process_pool`) where processes
    fork (``spec_json`` given: the workers find the model built and warm in
    :func:`_parametric`'s cache, inherited, and rebuild nothing); else, or
    for fewer blocks, to threads.  Processes, because two threads took the
    fig. 6 K sweep only 1.4x faster on two cores (the GIL is held between
    numpy's thousands of calls per block), two processes 1.9x (the blocks'
    columns, 1.3 MB each, pickled back, cost little).  Each block is
    computed alone, so the results do not depend on the number of workers.
    """
    n = len(values[0]) if values else 0
    bm = pm.batch
    if bm is None or not n:
        return _empty_columns(names, values, n), np.arange(n)
    rate = float(start.get("rate", 0.0))
    bounds = [(lo, min(n, lo + BLOCK)) for lo in range(0, n, BLOCK)]

    def block(bound):
        lo, hi = bound
        return _engine_columns(bm, [v[lo:hi] for v in values], start, rate)

    rest = []
    found: Iterator[dict]
    with contextlib.ExitStack() as stack:
        if threads > 1 and len(bounds) >= POOL_BLOCKS and spec_json is not None and forks() and not daemonic():
            # the values reach the workers by the fork (a task is its block's bounds): a block's
            # arguments pickled (130 kB each, twice a pipe's buffer) could leave the pool's feeder
            # thread stuck on a pipe no worker reads after a Ctrl-C, and the command hung
            work = next(_ENGINE_PASSES)
            _ENGINE_WORK[work] = (values, start)
            stack.callback(_ENGINE_WORK.pop, work, None)
            # a block's columns (1.3 MB) are written back through a pipe: on a Ctrl-C the running
            # blocks (~60 ms) finish, since a worker ended mid-write left the pool's reader hanging
            processes = stack.enter_context(process_pool(min(threads, len(bounds)), finish_running=True))
            # futures of our own, not pool.map's: on a Ctrl-C map cancels its pending ones, which
            # races the pool's manager thread as process_pool ends the workers (InvalidStateError)
            pending = [processes.submit(_engine_block, spec_json, tuple(names), work, lo, hi) for lo, hi in bounds]
            found = (future.result() for future in pending)
        elif threads > 1 and len(bounds) > 1:
            pool = stack.enter_context(
                ThreadPoolExecutor(min(threads, len(bounds)), ENGINE_THREAD_NAME, initializer=_name_engine_thread)
            )
            # pending blocks are dropped on an error or a Ctrl-C; a running one ends with its block
            stack.callback(pool.shutdown, wait=True, cancel_futures=True)
            found = pool.map(block, bounds)
        else:
            found = map(block, bounds)
        # made after the workers forked: pages the parent writes are its own, not copied from a shared one
        cols = _empty_columns(names, values, n)
        for (lo, hi), columns in zip(bounds, found, strict=False):
            rest.append(_fill(cols, columns, lo, hi))
            if progress is not None:
                progress(hi, n)
    return cols, np.concatenate(rest)


def _engine_block(spec_json: str, names: tuple[str, ...], work: int, lo: int, hi: int) -> dict:
    """The points ``lo:hi`` of the array engine's pass ``work`` in a pool worker
    (:func:`_engine_pass`): the values are those :data:`_ENGINE_WORK` held when
    the worker was forked, the model the one :func:`_parametric` keeps, both
    inherited from the parent."""
    values, start = _ENGINE_WORK[work]
    bm = _parametric(spec_json, names).batch
    return _engine_columns(bm, [v[lo:hi] for v in values], start, float(start.get("rate", 0.0)))


#: The values and start of each engine pass on a process pool, by its number, while it runs
#: (:func:`_engine_pass`): the pool's forked workers inherit them.
_ENGINE_WORK: dict[int, tuple[list[np.ndarray], dict]] = {}
#: The numbers of those passes.
_ENGINE_PASSES = itertools.count()


def _name_engine_thread() -> None:
    """An engine thread's name in the operating system too (``top -H``, /proc), on Linux."""
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_NAME, ENGINE_THREAD_NAME.encode(), 0, 0, 0)


def engine_threads() -> int:
    """Workers (processes or threads) of the in-process array engine: the cores this
    process may run on, at most :data:`ENGINE_THREADS`."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(cores, ENGINE_THREADS))


def _scalar_points(pm, values: list[np.ndarray], start: dict, cols: dict, index: np.ndarray) -> None:
    """The points ``index`` through the scalar exact path, one by one, into ``cols``."""
    rate = float(start.get("rate", 0.0))
    for i in index.tolist():
        _scalar_point(pm, tuple(float(v[i]) for v in values), start, rate, cols, i)


def _object_column(n: int, value: str) -> np.ndarray:
    """``n`` references to ``value`` in an object array: ``fill``, which is 25x faster
    than ``np.full`` for objects (63 ms against 2.6 ms for 1e6 strings, numpy 2.4)."""
    out = np.empty(n, dtype=object)
    out.fill(value)
    return out


def _empty_columns(names, values, n: int) -> dict[str, np.ndarray]:
    cols: dict[str, np.ndarray] = {name: np.array(v, dtype=float) for name, v in zip(names, values, strict=False)}
    for key in ("frequency_hz", "period_s", "amplitude", "nu_min", "nu_max"):
        cols[key] = np.full(n, math.nan)
    cols["kind"] = _object_column(n, "failed")
    cols["orbit"] = _object_column(n, "failed")
    cols["near_separatrix"] = np.zeros(n, dtype=bool)
    cols["equilibria"] = np.full(n, -1, dtype=np.int64)
    cols["error"] = _object_column(n, "")
    return {k: cols[k] for k in (*names, *RESULT_COLUMNS)}


def _scalar_point(pm, values: tuple[float, ...], start: dict, rate: float, cols: dict, i: int) -> None:
    """Point ``i`` through the scalar exact path, into ``cols``."""
    from .orbits import orbit_of

    try:
        nu = start["nu"] if start.get("nu") is not None else pm.nu0(values) + start["nu1"]
        problem = pm.orbit_problem(values)
        cols["equilibria"][i] = len(pm.equilibria(values))
        ob = orbit_of(problem, nu, rate)
    except GranoscError as exc:
        cols["error"][i] = str(exc)
        return
    cols["kind"][i] = str(ob.kind)
    cols["orbit"][i] = regime(ob.kind, ob.near_separatrix, ob.nu_min, ob.nu_max, problem.saddles)
    cols["frequency_hz"][i], cols["period_s"][i] = ob.frequency_hz, ob.period
    for key, v in (("amplitude", ob.amplitude), ("nu_min", ob.nu_min), ("nu_max", ob.nu_max)):
        cols[key][i] = math.nan if v is None else v
    cols["near_separatrix"][i] = ob.near_separatrix


def _integrated(
    spec_json: str, names: tuple[str, ...], points: np.ndarray, start: dict, periods: float, rtol: float
) -> dict[str, np.ndarray]:
    """``method="integrate"``: each point's model rebuilt and its orbit integrated, as columns."""
    from ..model.model import Model
    from .oscillator import solve
    from .parametric import concrete

    cols = _empty_columns(names, list(points.T), len(points))
    for i, values in enumerate(points.tolist()):
        try:
            model = concrete(Model.from_spec(json.loads(spec_json)), names, values)
            nu = start["nu"] if start.get("nu") is not None else float(model.nu0) + start["nu1"]
            tr = solve(model, nu=nu, rate=start.get("rate", 0.0), periods=periods, rtol=rtol)
        except GranoscError as exc:
            cols["error"][i] = str(exc)
            continue
        exact = tr.exact
        assert exact is not None  # solve() always sets the exact orbit it is compared with
        cols["kind"][i] = str(exact.kind)
        saddles = [float(e.nu) for e in model.equilibria(symbolic=False).equilibria if e.kind == "saddle"]
        cols["orbit"][i] = regime(exact.kind, exact.near_separatrix, exact.nu_min, exact.nu_max, saddles)
        cols["equilibria"][i] = len(model.equilibria(symbolic=False).equilibria)
        cols["frequency_hz"][i], cols["period_s"][i] = tr.frequency_hz, tr.period
        cols["amplitude"][i], cols["nu_min"][i], cols["nu_max"][i] = tr.amplitude, tr.nu_min, tr.nu_max
        cols["near_separatrix"][i] = exact.near_separatrix
    return cols


def _concatenate(parts: list[dict[str, np.ndarray]], names) -> dict[str, np.ndarray]:
    """Columns of consecutive pieces as one set of columns."""
    keys = (*names, *RESULT_COLUMNS)
    if not parts:
        return _empty_columns(names, [np.zeros(0) for _ in names], 0)
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}


def sweep(
    model,
    params: Mapping[str, Sequence[float]],
    *,
    nu: float | None = None,
    nu1: float | None = None,
    rate: float = 0.0,
    method: str = "exact",
    executor: Executor | None = None,
    chunks: int | None = None,
    periods: float = 20.0,
    rtol: float = 1e-10,
    progress: Callable[[int, int], None] | None = None,
    max_points: int = MAX_POINTS,
    out=None,
    memory_points: int = MEMORY_POINTS,
) -> SweepResult | StreamedSweep:
    """Frequency, amplitude and orbit type of ``model`` over the grid of ``params``.

    Parameters
    ----------
    model : Model
        A numeric model.
    params : mapping
        Quantity name (``"nu0"``, ``"phi"``, ``"linear_contact.K"``, or a law
        parameter name owned by one law, ``"K"``) -> values (SI).  Several
        names make a grid (their cartesian product).
    nu, nu1, rate
        The start of every orbit: ``nu`` (fixed), or ``nu0 + nu1`` at each point;
        ``rate`` in 1/s.
    method : {"exact", "integrate"}
        Quadrature of the exact orbit, or time integration over ``periods``.
    executor : Executor, optional
        Default: a process pool on every core.  Any executor works (threads,
        ``distributed.Client(...).get_executor()``).
    chunks : int, optional
        Number of tasks (default: two per worker, at most one per point).
    progress : callable, optional
        ``progress(done, total)`` after each finished task.
    periods : float
        Periods integrated per point with ``method="integrate"``.
    rtol : float
        The integrator's relative tolerance with ``method="integrate"``.
    max_points : int
        At most this many points in the grid (:data:`MAX_POINTS`); a larger
        one is refused before any work, naming the limit.
    out : str or path-like, optional
        A CSV file for a grid of more than ``memory_points`` points: its rows
        are written as they are computed (grid order, as
        :meth:`SweepResult.write_csv`; under a temporary name until complete)
        and a :class:`StreamedSweep` summary is returned.  A smaller grid is
        returned whole, and written there too.
    memory_points : int
        Points kept in memory at most (:data:`MEMORY_POINTS`); a larger grid
        needs ``out``.

    Returns
    -------
    SweepResult or StreamedSweep
        A point whose orbit cannot be computed is ``failed`` with its error,
        not an exception.

    Raises
    ------
    ParameterError, UnknownNameError
        A bad method, start, quantity or value (the extreme values are
        checked on the model before any work), a contracted model, or too
        many points.

    Examples
    --------
    >>> import granosc
    >>> from concurrent.futures import ThreadPoolExecutor
    >>> swept = granosc.sweep(granosc.scenario_model("fig6").model, {"K": [41.0, 4109.0]}, nu=0.6007,
    ...                       executor=ThreadPoolExecutor(1))  # K in N/m; by default a process pool
    >>> [(p.kind, round(p.frequency_hz, 2)) for p in swept.points]  # Hz
    [('periodic', 22.06), ('periodic', 27.5)]
    """
    if method not in METHODS:
        raise ParameterError(f"method = {method!r}: expected one of {', '.join(METHODS)}")
    if (nu is None) == (nu1 is None):
        raise ParameterError("give the start of the orbits as nu or as nu1 (not both)")
    nu, nu1 = (None if v is None else expect_real(k, v) for k, v in (("nu", nu), ("nu1", nu1)))
    rate, periods, rtol = expect_real("rate", rate), expect_real("periods", periods), expect_real("rtol", rtol)
    if chunks is not None:
        chunks = expect_count("chunks", chunks, 1)
    if not params:
        raise ParameterError("a sweep needs at least one quantity to vary")
    if getattr(model, "contraction", None) is not None:
        raise ParameterError(
            "sweeps of a contracted model are not supported: the contraction's origin is an "
            "equilibrium that moves with the swept values; run an [experiment] instead"
        )
    names, axes = grid_axes(model, params, expect_count("max_points", max_points, 1))
    quantities = {n: model.quantity(n) for n in names}  # their units and descriptions, for to_xarray()
    memory_points = expect_count("memory_points", memory_points, 1)
    total = math.prod(len(axis) for axis in axes)
    if total > memory_points and out is None:
        raise ParameterError(
            f"a grid of {total} points is more than memory_points = {memory_points} kept in memory; "
            "give a CSV file to write the rows to as they come (--csv FILE, or out=FILE), or raise "
            "the limit with --memory-points N (or memory_points=N)"
        )
    spec_json = json.dumps(model.to_spec())
    start = {"nu": nu, "nu1": nu1, "rate": rate}
    if executor is None and method == "exact":
        # built through the workers' own cache: a pool forked below inherits it, built and warm, and
        # rebuilds nothing with sympy (0.2-0.6 s per worker, more than a small sweep's whole work)
        pm = _parametric(spec_json, names, model)
        # the array engine, or little work, or a daemonic process (which may not start a pool): here
        if pm.batch is not None or total <= SCALAR_IN_PROCESS or daemonic():
            if total > memory_points:
                return replace(
                    _stream_in_process(pm, spec_json, axes, out, progress, names, start), quantities=quantities
                )
            columns = _in_process(pm, spec_json, grid_columns(axes, 0, total), progress, names, start)
            return _finish(
                SweepResult(names=names, columns=columns, method=method, start=start, quantities=quantities), out
            )
    first = None  # the grid's first point, computed here to warm the model up before the workers fork
    if executor is None and method == "exact" and forks():
        # the scalar path's functions are made on first use: once here, not once per worker
        first = analyse_points(pm, names, [axis[:1] for axis in axes], start)
    with process_pool() if executor is None else contextlib.nullcontext(executor) as executor:
        if total > memory_points:  # (the streamed grid computes its first point again: it writes in order)
            return replace(
                _stream(executor, axes, out, progress, spec_json, names, start, method, periods, rtol),
                quantities=quantities,
            )
        grid = np.stack(grid_columns(axes, 0, total), axis=1) if total else np.zeros((0, len(names)))
        told = progress
        if first is not None:  # that point is done: the pool takes the rest
            grid = grid[1:]
            if progress is not None:

                def told(done: int, of: int) -> None:
                    progress(done + 1, of + 1)

        columns = _run_chunks(
            executor, _chunks(grid, executor, chunks), told, spec_json, names, start, method, periods, rtol
        )
        if first is not None:
            columns = _concatenate([first, columns], names)
    return _finish(SweepResult(names=names, columns=columns, method=method, start=start, quantities=quantities), out)


def _finish(result: SweepResult, out) -> SweepResult:
    if out is not None:
        result.write_csv(out)
    return result


#: Points per block of the in-process array engine: large enough that numpy's
#: per-call cost vanishes, small enough for the blocks' arrays to stay in cache.
BLOCK = 16384
#: Points left to the scalar path at most in this process; more go to a process
#: pool on every core (each about a millisecond).
SCALAR_IN_PROCESS = 500
#: Cores of the in-process array engine at most (:func:`engine_threads`): processes where
#: they fork, else threads (:func:`_engine_pass`).
ENGINE_THREADS = 8
#: Blocks of :data:`BLOCK` points at least for the array engine to take a process pool
#: (starting one costs some 20-50 ms, a block 50-70 ms of one core).
POOL_BLOCKS = 4
#: Their name (also the operating system's, on Linux: at most 15 bytes).
ENGINE_THREAD_NAME = "granosc-engine"


def grid_columns(axes: list[np.ndarray], lo: int, hi: int) -> list[np.ndarray]:
    """The values of the grid points ``lo`` to ``hi`` (grid order: the last axis fastest), one array per axis.

    Parameters
    ----------
    axes : list of ndarray
        The values of each swept quantity; the grid is their cartesian product.
    lo, hi : int
        The first point and one past the last, in grid order.

    Examples
    --------
    >>> import numpy as np
    >>> [c.tolist() for c in grid_columns([np.array([1.0, 2.0]), np.array([10.0, 20.0, 30.0])], 2, 5)]
    [[1.0, 2.0, 2.0], [30.0, 10.0, 20.0]]
    """
    index = np.unravel_index(np.arange(lo, hi), tuple(len(a) for a in axes))
    return [axis[i] for axis, i in zip(axes, index, strict=False)]


def _in_process(pm, spec_json: str, values: list[np.ndarray], progress, names, start) -> dict[str, np.ndarray]:
    """The points of ``values`` through the array engine on every core
    (:func:`_engine_pass`: forked workers, or threads).  The points it defers
    go to the scalar path, on a process pool when there are more than
    :data:`SCALAR_IN_PROCESS` of them."""
    cols, rest = _engine_pass(pm, names, values, start, progress, threads=engine_threads(), spec_json=spec_json)
    if len(rest) > SCALAR_IN_PROCESS and not daemonic():
        grid = np.stack([v[rest] for v in values], axis=1)
        with process_pool() as pool:
            found = _run_chunks(pool, _chunks(grid, pool, None), None, spec_json, names, start, "exact", 20.0, 1e-10)
        for key in RESULT_COLUMNS:
            cols[key][rest] = found[key]
    else:
        _scalar_points(pm, values, start, cols, rest)
        if pm.batch is None and progress is not None and len(rest):  # the engine pass told nothing
            progress(len(rest), len(rest))
    return cols


def _engine_columns(bm, block: list[np.ndarray], start: dict, rate: float) -> dict[str, np.ndarray]:
    """The array engine on one block of points: its columns and each point's deferral code."""
    from ..numeric.batch import batch_orbits

    n = len(block[0])
    nu = (
        np.full(n, float(start["nu"]))
        if start.get("nu") is not None
        else np.broadcast_to(np.asarray(bm.nu0_of(*block), dtype=float), (n,)) + float(start["nu1"])
    )
    o = batch_orbits(bm, block, nu, rate)
    return {
        "kind": o.kind,
        "frequency_hz": o.frequency_hz,
        "period_s": o.period,
        "amplitude": o.amplitude,
        "nu_min": o.nu_min,
        "nu_max": o.nu_max,
        "equilibria": o.equilibria,
        "deferred": o.deferred,
        "over_saddle": o.over_saddle,
        "near_separatrix": o.near_separatrix,
        "start": nu,
    }


#: The ``orbit`` label of a periodic orbit, by :func:`_fill`'s code (0 about a centre,
#: 1 near the separatrix, 2 over the saddle).
_PERIODIC_LABELS = np.array(["centre orbit", "near separatrix", "over the saddle"], dtype=object)


def _fill(cols: dict[str, np.ndarray], found: dict[str, np.ndarray], lo: int, hi: int) -> np.ndarray:
    """The engine's results for the points ``lo:hi`` into ``cols``; returns the deferred ones' indices
    (a point the engine refuses, too close to the separatrix, is failed with the reason).

    Where the engine took the whole block (the usual case) its columns are copied as slices,
    and the ``orbit`` labels are taken from :data:`_PERIODIC_LABELS` by code: ``np.where``
    over object arrays and fancy indexing cost 5 ms per block of 16384, a third of what
    the main thread did while the engine's threads computed."""
    from ..numeric.batch import Deferral
    from .orbits import unresolved_message

    index = np.arange(lo, hi)
    refused = found["deferred"] == Deferral.UNRESOLVED
    if np.any(refused):
        failed = index[refused]
        cols["kind"][failed] = cols["orbit"][failed] = "failed"
        starts = found["start"][refused] if "start" in found else np.full(len(failed), np.nan)
        cols["error"][failed] = [unresolved_message(float(s)) for s in starts.tolist()]
    done = found["deferred"] == 0
    every = bool(np.all(done))
    at: slice | np.ndarray = slice(lo, hi) if every else index[done]

    def taken(key: str) -> np.ndarray:
        return found[key] if every else found[key][done]

    kind = taken("kind")
    orbit = kind.copy()
    periodic = kind == "periodic"
    code = np.where(taken("near_separatrix"), 1, np.where(taken("over_saddle"), 2, 0))
    orbit[periodic] = _PERIODIC_LABELS[code[periodic]]
    cols["kind"][at], cols["orbit"][at] = kind, orbit
    for key in ("equilibria", "frequency_hz", "period_s", "amplitude", "nu_min", "nu_max", "near_separatrix"):
        cols[key][at] = taken(key)
    return index[~done & ~refused]


def _stream_in_process(pm, spec_json: str, axes: list[np.ndarray], out, progress, names, start: dict) -> StreamedSweep:
    """A grid beyond memory through the array engine here, piece by piece, each
    piece's rows written to ``out`` as it is done."""
    total = math.prod(len(a) for a in axes)
    tally = _Tally()
    with atomic_open(out, newline="") as fh:  # complete or not at all
        fh.write(",".join((*names, *RESULT_COLUMNS)) + "\n")
        for lo in range(0, total, STREAM_BLOCK):
            hi = min(total, lo + STREAM_BLOCK)
            cols = _in_process(pm, spec_json, grid_columns(axes, lo, hi), None, names, start)
            write_result_rows(fh, names, cols)
            tally.add(cols)
            if progress is not None:
                progress(hi, total)
    return tally.summary(names, out, "exact", start)


#: Points per piece of a grid beyond memory computed in this process.
STREAM_BLOCK = 262144


@dataclass
class _Tally:
    """The running summary of a streamed sweep: points, kinds, frequency range."""

    count: int = 0
    kinds: dict = field(default_factory=dict)
    low: float = math.inf
    high: float = -math.inf

    def add(self, cols: dict[str, np.ndarray]) -> None:
        self.count += len(cols["kind"])
        kinds, counts = np.unique(cols["kind"].astype(str), return_counts=True)
        for k, c in zip(kinds.tolist(), counts.tolist(), strict=False):
            self.kinds[k] = self.kinds.get(k, 0) + c
        f = cols["frequency_hz"][np.isfinite(cols["frequency_hz"])]
        if len(f):
            self.low, self.high = min(self.low, float(f.min())), max(self.high, float(f.max()))

    def summary(self, names, out, method: str, start: dict) -> StreamedSweep:
        span = (self.low, self.high) if self.low <= self.high else (math.nan, math.nan)
        return StreamedSweep(
            names=names,
            path=str(out),
            count=self.count,
            kinds=dict(sorted(self.kinds.items())),
            frequency_range=span,
            method=method,
            start=start,
        )


def grid_axes(
    model, params: Mapping[str, Sequence[float]], max_points: int = MAX_POINTS, caller: str = "sweep"
) -> tuple[tuple[str, ...], list[np.ndarray]]:
    """The resolved quantity names and their values (SI), whose cartesian
    product is the grid: its size checked against ``max_points`` before the
    product is built, and the extreme values on the concrete model, so that a
    bad value is one clear error here and not a column of failed points.

    Parameters
    ----------
    model : Model
        A numeric model.
    params : mapping
        Quantity name -> values (SI).
    max_points : int
        The most points of the grid.
    caller : str
        The function named in the messages.

    Raises
    ------
    ParameterError, UnknownNameError
        Not a non-empty mapping, a quantity given twice (by two of its names),
        too many points, or a value out of its range.

    Examples
    --------
    >>> import granosc
    >>> names, axes = grid_axes(granosc.scenario_model("fig6").model, {"K": [41.0, 410.9], "nu0": [0.6]})
    >>> names, [len(a) for a in axes]
    (('linear_contact.K', 'nu0'), [2, 1])
    """
    from .parametric import concrete, values_of

    if not isinstance(params, Mapping):
        raise ParameterError(
            f"{caller}: params = {clip(repr(params))}: expected a mapping of quantity name to values "
            f"({{'K': [...]}}), got {type(params).__name__}"
        )
    if not params:
        raise ParameterError(
            f"{caller}: params = {{}}: expected a non-empty mapping of quantity name to values ({{'K': [...]}})"
        )
    names = tuple(model.quantity(n, role="quantity to vary").name for n in params)
    if len(set(names)) != len(names):
        raise ParameterError(f"{caller}: {', '.join(names)}: a quantity is given more than once")
    axes = [values_of(n, vals) for n, vals in zip(names, params.values(), strict=False)]
    total = math.prod(len(axis) for axis in axes)
    if total > max_points:  # before the product is built: 1e5 x 1e5 points would not fit in memory
        raise _too_many(" x ".join(f"{n} ({len(a)})" for n, a in zip(names, axes, strict=False)), total, max_points)
    for axis, name in zip(axes, names, strict=False):
        for v in {float(axis.min()), float(axis.max())}:
            concrete(model, [name], [v])
    return names, axes


def _stream(
    executor: Executor,
    axes: list[np.ndarray],
    out,
    progress: Callable[[int, int], None] | None,
    spec_json: str,
    names: tuple[str, ...],
    start: dict,
    method: str,
    periods: float,
    rtol: float,
) -> StreamedSweep:
    """The grid of ``axes`` in pieces of :data:`STREAM_PIECE` points, a few in
    flight at a time (two per worker), each piece's rows written to ``out``
    in grid order as soon as the pieces before it are: memory stays that of
    the pieces in flight, however large the grid."""
    total = math.prod(len(a) for a in axes)
    n_pieces = -(-total // STREAM_PIECE)
    workers = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
    in_flight = 2 * workers

    def piece(k: int) -> np.ndarray:
        return np.stack(grid_columns(axes, k * STREAM_PIECE, min((k + 1) * STREAM_PIECE, total)), axis=1)

    tally = _Tally()
    futures: dict = {}
    ready: dict[int, dict] = {}
    submitted = written = 0
    with atomic_open(out, newline="") as fh:  # complete or not at all
        fh.write(",".join((*names, *RESULT_COLUMNS)) + "\n")
        try:
            while written < n_pieces:
                while submitted < n_pieces and len(futures) < in_flight:
                    futures[
                        executor.submit(run_chunk, spec_json, names, piece(submitted), start, method, periods, rtol)
                    ] = submitted
                    submitted += 1
                finished, _ = wait(futures, return_when=FIRST_COMPLETED)
                for fut in finished:
                    ready[futures.pop(fut)] = fut.result()
                while written in ready:
                    cols = ready.pop(written)
                    write_result_rows(fh, names, cols)
                    tally.add(cols)
                    written += 1
                    if progress is not None:
                        progress(tally.count, total)
        except BaseException:  # as _run_chunks: nothing pending is worth running
            if executor not in ENDED_ON_ERROR:
                for fut in futures:
                    fut.cancel()
            raise
    return tally.summary(names, out, method, start)


def _chunks(grid: np.ndarray, executor: Executor, chunks: int | None) -> list[np.ndarray]:
    """``grid`` (points x names) cut into tasks: ``chunks`` of them, or two per worker of the
    executor (per local core when it does not say, as a Dask one), at most one per point."""
    workers = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
    n_chunks = max(1, min(len(grid), chunks or 2 * workers))
    bounds = np.linspace(0, len(grid), n_chunks + 1).astype(int)
    return [grid[a:b] for a, b in itertools.pairwise(bounds) if b > a]


def _run_chunks(
    executor: Executor,
    pieces: list[np.ndarray],
    progress: Callable[[int, int], None] | None,
    spec_json: str,
    names: tuple[str, ...],
    start: dict,
    method: str,
    periods: float,
    rtol: float,
) -> dict[str, np.ndarray]:
    """Every piece through :func:`run_chunk` on ``executor``; the columns back in
    grid order, ``progress(done, total)`` told after each finished piece."""
    futures = {}
    try:
        for k, piece in enumerate(pieces):
            futures[executor.submit(run_chunk, spec_json, names, piece, start, method, periods, rtol)] = k
        total = sum(len(piece) for piece in pieces)
        results: dict[int, dict] = {}
        done = 0
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            done += len(pieces[futures[fut]])
            if progress is not None:
                progress(done, total)
    except BaseException:  # an interrupt or a failed piece: nothing pending is worth running
        if executor not in ENDED_ON_ERROR:  # such a pool fails its pending pieces itself as it ends
            for fut in futures:
                fut.cancel()
        raise
    return _concatenate([results[k] for k in range(len(pieces))], names)


class _SweepBar:
    """The tqdm bar :func:`terminal_progress` moves: made at a sweep's first
    report, closed at its last; a report of another total, or of fewer points
    than the one before (a new sweep after an interrupted one), starts a new bar."""

    def __init__(self) -> None:
        self.bar: Any = None
        self.done = 0

    def __call__(self, done: int, total: int) -> None:
        if self.bar is not None and (self.bar.total != total or done < self.done):
            self.close()
        if self.bar is None:
            # imported here: only a sweep that shows its progress needs tqdm
            from tqdm.auto import tqdm  # type: ignore[import-untyped]  # tqdm ships no types

            self.bar = tqdm(total=total, initial=done, desc="sweep", unit="point", file=sys.stderr, dynamic_ncols=True)
        else:
            self.bar.update(done - self.done)
        self.done = done
        if done >= total:
            self.close()

    def close(self) -> None:
        """End the bar (left on screen, at the count it reached)."""
        if self.bar is not None:
            self.bar.close()
        self.bar, self.done = None, 0


_SWEEP_BAR = _SweepBar()


def terminal_progress(done: int, total: int) -> None:
    """A sweep's progress bar, drawn by tqdm (``tqdm.auto``): a line on stderr
    rewritten in place, or in a notebook with ipywidgets a widget.

    A ``progress(done, total)`` callback (points) for :func:`sweep` and
    :func:`granosc.analysis.store.sweep_to_store`.  The CLI passes it only
    when stderr is a terminal and ``--json`` is not given, so pipes, logs and
    the JSON output stay clean.  A store resumed part-way starts the bar at
    the points already written.

    Parameters
    ----------
    done : int
        Points finished so far.
    total : int
        Points of the sweep.
    """
    _SWEEP_BAR(done, total)
