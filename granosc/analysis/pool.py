"""The process pool of sweeps and stores: workers that ignore Ctrl-C, die with
their parent, and are ended at once (or let finish their piece) when the
work stops.

:func:`process_pool` is the one way granosc starts processes for its work
(:mod:`granosc.analysis.sweep`, :mod:`granosc.analysis.store`, the CLI's
``--workers``); :func:`forks` and :func:`daemonic` say whether this process
may give its workers what it holds by a fork, and start processes at all.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import weakref
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor

from ..errors import ParameterError

__all__ = [
    "WORKERS_PER_CORE",
    "ENDED_ON_ERROR",
    "PR_SET_NAME",
    "max_workers",
    "worker_start",
    "process_pool",
    "forks",
    "daemonic",
    "end_pool",
]

#: At most this many pool processes per core (:func:`max_workers`): more only
#: add memory and forks (with the fork start method a pool starts all of them
#: at once), never speed, for work that is all CPU.
WORKERS_PER_CORE = 4
"""Pool processes per core at most (:func:`max_workers`).

Examples
--------
>>> max_workers() == WORKERS_PER_CORE * (os.cpu_count() or 1)
True
"""
#: prctl(2) options: the signal a process gets when its parent dies; the calling thread's name (Linux).
PR_SET_PDEATHSIG = 1
PR_SET_NAME = 15
#: Seconds to wait for a terminated worker to be gone (SIGTERM ends one at once:
#: the workers set no handler for it).
JOIN_TIMEOUT = 1.0
#: The pools of :func:`process_pool`, which end their workers on an exception and
#: so fail their pending pieces; cancelling those first would race the pool's own
#: manager thread (CPython 3.11 raises InvalidStateError there, printed at exit).
ENDED_ON_ERROR: weakref.WeakSet = weakref.WeakSet()


def max_workers() -> int:
    """The most processes :func:`process_pool` starts: :data:`WORKERS_PER_CORE` per core.

    Examples
    --------
    >>> import os
    >>> max_workers() // (os.cpu_count() or 1)
    4
    """
    return WORKERS_PER_CORE * (os.cpu_count() or 1)


def worker_start(parent: int | None) -> None:
    """Initializer of a pool process: it ignores SIGINT (Ctrl-C reaches the
    whole process group; the parent alone handles it, by ending the pool) and,
    on Linux, is killed when its parent dies, however the parent dies
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``; elsewhere a killed parent's workers
    finish their current piece and then find the pool gone)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        if parent is not None and os.getppid() != parent:  # it died before the prctl: no signal will come
            os._exit(1)


@contextlib.contextmanager
def process_pool(workers: int | None = None, *, finish_running: bool = False) -> Iterator[ProcessPoolExecutor]:
    """A process pool of ``workers`` processes (default: one per core) for a sweep.

    ``workers`` beyond :func:`max_workers` is a :class:`ParameterError`.  The
    processes ignore SIGINT and die with their parent (:func:`worker_start`).
    On leaving normally the pool is shut down after its work; on an exception
    (an interrupt included) pending work is cancelled and the processes are
    ended at once, so that Ctrl-C does not wait for the running pieces; with
    ``finish_running`` the running pieces are let finish instead (for pieces
    of a fraction of a second whose results are large: a worker ended while
    it wrote one leaves the pool's reader waiting forever on the rest of it).

    Parameters
    ----------
    workers : int, optional
        Processes, 1 to :func:`max_workers` (default: one per core).
    finish_running : bool
        On an exception, wait for the pieces running (not the pending ones).

    Raises
    ------
    ParameterError
        ``workers`` out of that range.

    Examples
    --------
    >>> with process_pool(1) as pool:
    ...     pool.submit(abs, -2).result()
    2
    >>> with process_pool(0) as pool:
    ...     pass
    Traceback (most recent call last):
    ...
    granosc.errors.ParameterError: workers = 0: expected 1 to ...
    """
    cap = max_workers()
    workers = (os.cpu_count() or 1) if workers is None else workers
    if not 1 <= workers <= cap:
        raise ParameterError(
            f"workers = {workers}: expected 1 to {cap} ({WORKERS_PER_CORE} per core, {os.cpu_count() or 1} cores)"
        )
    # under fork the workers' parent is this process, which worker_start checks is still there
    pool = ProcessPoolExecutor(
        max_workers=workers, initializer=worker_start, initargs=(os.getpid() if forks() else None,)
    )
    if not finish_running:
        ENDED_ON_ERROR.add(pool)
    try:
        yield pool
    except BaseException:
        if finish_running:
            pool.shutdown(wait=True, cancel_futures=True)
        else:
            end_pool(pool)
        raise
    pool.shutdown()


def forks() -> bool:
    import multiprocessing

    return multiprocessing.get_start_method() == "fork"


def daemonic() -> bool:
    """Whether this process is a daemonic one (a multiprocessing pool's worker, a
    Dask nanny's), which may not start processes of its own."""
    import multiprocessing

    return bool(multiprocessing.current_process().daemon)


def end_pool(pool: ProcessPoolExecutor) -> None:
    """End ``pool``'s processes now, then shut it down, its queued work cancelled.

    The workers go first (SIGTERM; they set no handler), so that the shutdown,
    which waits for the pool's manager thread, does not wait for their pieces;
    waiting for that thread keeps it from closing its pipes while the
    interpreter's exit hook still writes to them (a traceback at exit).
    ``terminate_workers()`` (Python 3.14) would shut down without waiting, so
    the process table is read directly: the only handle on the workers before
    it.  The queue of pieces is not flushed: its feeder thread may be stuck
    writing a piece no worker will read, and would hold up the exit."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pieces = getattr(pool, "_call_queue", None)
    if pieces is not None:
        pieces.cancel_join_thread()
    for p in processes:
        p.terminate()
    for p in processes:
        p.join(timeout=JOIN_TIMEOUT)
    pool.shutdown(wait=True, cancel_futures=True)
