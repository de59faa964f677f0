"""Running a deck in LAMMPS, resumably: ``granosc dem run DIR`` (issue 11, item 2).

:func:`run_deck` runs the deck :func:`granosc.dem.deck.write_deck` wrote in
``DIR`` with LAMMPS (``lmp`` on ``PATH``, or the executable the environment
variable :data:`LMP_ENV` names), through ``mpirun -np N`` for ``np > 1``
(with ``--allow-run-as-root`` when running as root, which Open MPI otherwise
refuses), reports its progress from LAMMPS's thermo output, and keeps the
state of the run in ``DIR/run.json``, so that running it again after an
interruption (Ctrl-C, a kill, a machine that stopped) goes on from the last
restart file, and running it once more after it finished says so.

How a run resumes
-----------------
The deck runs each stage in segments, each ending with a restart file and a
line ``granosc-restart FILE STEP`` (:mod:`granosc.dem.deck`).  On that line
the file is flushed to disk and recorded in ``run.json`` (steps done, the
file, LAMMPS's version, the command).  A later ``granosc dem run DIR``
starts LAMMPS with ``-var resume_from STEP -var restart_file FILE`` and the
part's own output files (``series.STEP.dat``, ``slabs.STEP.dat``,
``log.STEP.lammps``: a resumed LAMMPS cannot append to the first ones), and
when it ends, however it ends, stitches the parts into ``series.dat`` and
``slabs.dat`` by step (:func:`stitch`): each part gives the samples from its
first step up to the next part's, so the samples an interrupted part wrote
past its last restart file are replaced by the resumed part's, and none is
doubled or lost.  With one process, the stitched files are the
uninterrupted run's byte for byte (the deck's docstring says what that
takes, as measured).

Ctrl-C (SIGINT) and SIGTERM do not raise while LAMMPS runs: they stop it
(SIGTERM, then SIGKILL after :data:`STOP_GRACE` s; in a terminal LAMMPS has
had the Ctrl-C too), granosc reads its output to the end, so that a restart
file written meanwhile is recorded (an exception between reading that line
and recording it lost one, in a test), stitches, saves the state and then
raises ``KeyboardInterrupt`` (the CLI's ``granosc: interrupted``, status 130).

A second ``granosc dem run`` on a directory whose run is going on is
refused: the run holds an exclusive lock on ``DIR/.dem-run.lock``, which
LAMMPS inherits, so the lock lasts as long as either lives.  LAMMPS writes
its screen output into granosc's pipe; if granosc is killed, LAMMPS dies at
its next line of output (a broken pipe), within one thermo interval.
"""

from __future__ import annotations

import contextlib
import datetime
import fcntl
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import IO, Any

from ..errors import ConfigError, GranoscError, clip
from ..io.atomic import write_text
from ..kinds import Kind
from .deck import DECK_FILE, META_FILE, RESTART_MARKER, SERIES_FILE, SLABS_FILE, read_deck
from .lammps_files import Blocks, is_numbers, read_blocks  # read_blocks: the splitter stitch uses, re-exported

__all__ = [
    "LOCAL_MPI",
    "SINGLETON_MPI",
    "local_mpi",
    "LMP_ENV",
    "LMP_NAME",
    "MPIRUN",
    "STATE_FILE",
    "LOCK_FILE",
    "INSTALL_HINT",
    "TERMINAL_REFRESH",
    "PLAIN_INTERVAL",
    "Lammps",
    "RunState",
    "RunStatus",
    "RunSummary",
    "ThermoStep",
    "RestartWritten",
    "OutputParser",
    "ProgressReport",
    "find_lammps",
    "mpi_prefix",
    "Blocks",
    "read_blocks",
    "stitch",
    "stitch_files",
    "run_deck",
    "format_duration",
]

#: The environment variable naming the LAMMPS executable (a path, or a name looked up on PATH).
LMP_ENV = "GRANOSC_LMP"
#: LAMMPS's executable when :data:`LMP_ENV` is not set (Debian's and conda-forge's name).
LMP_NAME = "lmp"
#: The MPI launcher for ``--np N > 1``.
MPIRUN = "mpirun"
#: Where LAMMPS comes from, said by the error when it is missing.
INSTALL_HINT = (
    "install it with 'apt-get install lammps' (Debian/Ubuntu; it has the GRANULAR package) or "
    f"'conda install -c conda-forge lammps', or set {LMP_ENV} to its executable"
)
#: The LAMMPS package the deck needs.
PACKAGE = "GRANULAR"
#: The run's state, in the deck's directory.
STATE_FILE = "run.json"
#: The lock held while a run goes on (by granosc and by LAMMPS, which inherits it).
LOCK_FILE = ".dem-run.lock"
#: The first run's log; a part resumed from step S logs to ``log.S.lammps``.
LOG_FILE = "log.lammps"
#: Seconds between two redraws of the progress line on a terminal.
TERMINAL_REFRESH = 0.5
#: Seconds between two progress lines when stderr is no terminal (a CI log): few enough to read.
PLAIN_INTERVAL = 30.0
#: Seconds LAMMPS is given to end after an interrupt before it is killed.
STOP_GRACE = 10.0
#: Lines of LAMMPS's output kept to explain a failure.
TAIL_LINES = 20
#: Characters of a path named by :data:`LMP_ENV` echoed in a message (a path is shown whole, a stray value not).
PATH_ECHO = 1000
#: Seconds ``lmp -h`` may take (it answers in well under one).
PROBE_TIMEOUT = 60.0

_FILES = {"series": (SERIES_FILE, False), "slabs": (SLABS_FILE, True)}  # kind -> (stitched file, in blocks)


class RunStatus(Kind):
    """How :func:`run_deck` left a run."""

    FINISHED = "finished"  # this call ran it to its last step
    ALREADY_FINISHED = "already finished"  # it had been run to the end before: nothing was run


# -- LAMMPS and MPI -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Lammps:
    """A LAMMPS executable found by :func:`find_lammps`.

    Attributes
    ----------
    executable : str
        Its path.
    version : str
        As ``lmp -h`` states it (``"29 Sep 2021 - Update 2"`` for Debian's 20220106).
    packages : tuple of str
        Its installed packages.
    """

    executable: str
    version: str
    packages: tuple[str, ...]


def _probe(executable: str) -> tuple[str, tuple[str, ...]]:
    """Version and packages from ``lmp -h``."""
    try:
        done = subprocess.run(
            [executable, "-h"],
            capture_output=True,
            text=True,
            timeout=PROBE_TIMEOUT,
            stdin=subprocess.DEVNULL,
            errors="replace",
            env=local_mpi(os.environ, 1),  # 'lmp -h' starts MPI too: no daemon, no listening socket
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise GranoscError(f"LAMMPS {executable!r} cannot be run ({exc}); {INSTALL_HINT}") from None
    text = done.stdout
    match = re.search(r"Simulator\s*-\s*(.+?)\s*$", text, re.M)
    if match is None:
        raise GranoscError(
            f"{executable!r} does not answer '-h' as LAMMPS does (no 'Large-scale Atomic/Molecular "
            f"Massively Parallel Simulator - VERSION' line); {INSTALL_HINT}"
        )
    packages = text.split("Installed packages:", 1)[1] if "Installed packages:" in text else ""
    packages = packages.split("List of individual style", 1)[0]
    return match.group(1), tuple(packages.split())


#: Open MPI's settings for a run on this machine alone (:func:`local_mpi`): ranks talk through
#: shared memory, not TCP; a single process starts no daemon; what mpirun's daemon advertises
#: is the loopback.
LOCAL_MPI = {
    "OMPI_MCA_btl": "self,vader",
    "OMPI_MCA_oob_tcp_if_include": "lo",
    "OMPI_MCA_btl_tcp_if_include": "lo",
}
#: And for one process (``np = 1``): no ``orted`` daemon, which listens on every interface.
SINGLETON_MPI = {"OMPI_MCA_ess_singleton_isolated": "1"}


def local_mpi(environ: Mapping[str, str], np: int) -> dict[str, str]:
    """The environment LAMMPS runs with: ``environ`` and, where it does not set them,
    Open MPI's settings for one machine (:data:`LOCAL_MPI`, and :data:`SINGLETON_MPI`
    for one process).

    Debian's ``lmp`` is an MPI program: run alone it starts Open MPI's ``orted``
    daemon, and it and LAMMPS listened on ``0.0.0.0`` (TCP ports 1024 and up,
    measured with ``ss -ltnp``). With these settings a one-process run listens
    on nothing; under ``mpirun`` the ranks listen on nothing, and ``mpirun``'s own
    out-of-band listener (which Open MPI 4 binds to every interface whatever
    ``oob_tcp_if_include`` says) advertises the loopback only.  A setting the
    environment already has is kept (a cluster's own MPI configuration).

    Examples
    --------
    >>> env = local_mpi({"OMPI_MCA_btl": "self,tcp"}, 1)
    >>> env["OMPI_MCA_btl"], env["OMPI_MCA_ess_singleton_isolated"]
    ('self,tcp', '1')
    >>> "OMPI_MCA_ess_singleton_isolated" in local_mpi({}, 2)
    False
    """
    wanted = {**LOCAL_MPI, **(SINGLETON_MPI if np == 1 else {})}
    return {**wanted, **environ}


def find_lammps(environ: Mapping[str, str] | None = None) -> Lammps:
    """The LAMMPS to run: the executable :data:`LMP_ENV` names, else ``lmp`` on ``PATH``.

    Parameters
    ----------
    environ : mapping, optional
        The environment (default ``os.environ``): its ``PATH`` and :data:`LMP_ENV`.

    Raises
    ------
    GranoscError
        No LAMMPS (one line naming what is missing and how to install it), one
        that does not run or answer as LAMMPS does, or one without the GRANULAR package.
    """
    environ = os.environ if environ is None else environ
    path = environ.get("PATH", os.defpath)
    named = environ.get(LMP_ENV)
    if named:
        executable = shutil.which(named, path=path)
        if executable is None:
            raise GranoscError(
                f"{LMP_ENV}={clip(named, PATH_ECHO)}: no such executable (not a file that can be run, nor a "
                f"name on PATH); set it to LAMMPS's executable, or unset it to use '{LMP_NAME}' on PATH"
            )
    else:
        executable = shutil.which(LMP_NAME, path=path)
        if executable is None:
            raise GranoscError(f"LAMMPS not found: no '{LMP_NAME}' on PATH and {LMP_ENV} not set; {INSTALL_HINT}")
    executable = os.path.abspath(executable)  # LAMMPS runs in the deck's directory: a relative path would move
    version, packages = _probe(executable)
    if PACKAGE not in packages:
        raise GranoscError(
            f"LAMMPS {executable} ({version}) has no {PACKAGE} package (installed: "
            f"{clip(' '.join(packages) or 'none listed')}); {INSTALL_HINT}"
        )
    return Lammps(executable=executable, version=version, packages=packages)


def mpi_prefix(
    np: int, *, mpirun: str | None = None, root: bool | None = None, environ: Mapping[str, str] | None = None
) -> list[str]:
    """What goes before ``lmp`` to run it on ``np`` processes: nothing for
    one, else ``mpirun -np N``, with ``--allow-run-as-root`` only when running
    as root (Open MPI refuses root without it).

    Parameters
    ----------
    np : int
        Processes, at least 1.
    mpirun : str, optional
        The launcher (default: ``mpirun`` on the environment's ``PATH``).
    root : bool, optional
        Whether this runs as root (default: the effective user id is 0).
    environ : mapping, optional
        The environment whose ``PATH`` is searched.

    Raises
    ------
    GranoscError
        ``np < 1``, or ``np > 1`` and no ``mpirun``.

    Examples
    --------
    >>> mpi_prefix(1)
    []
    >>> mpi_prefix(2, mpirun="/usr/bin/mpirun", root=False)
    ['/usr/bin/mpirun', '-np', '2']
    >>> mpi_prefix(2, mpirun="/usr/bin/mpirun", root=True)
    ['/usr/bin/mpirun', '--allow-run-as-root', '-np', '2']
    """
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise GranoscError(f"--np {clip(np)}: expected a whole number of processes >= 1")
    if np == 1:
        return []
    if mpirun is None:
        environ = os.environ if environ is None else environ
        mpirun = shutil.which(MPIRUN, path=environ.get("PATH", os.defpath))
        if mpirun is None:
            raise GranoscError(
                f"--np {np} needs '{MPIRUN}', not found on PATH; install MPI ('apt-get install "
                "openmpi-bin' on Debian/Ubuntu, 'conda install -c conda-forge openmpi'), or run with "
                "--np 1"
            )
        mpirun = os.path.abspath(mpirun)
    if root is None:
        root = os.geteuid() == 0
    return [mpirun, *(["--allow-run-as-root"] if root else []), "-np", str(np)]


# -- LAMMPS's screen output: thermo lines and restart markers -----------------------------------------------


@dataclass(frozen=True)
class ThermoStep:
    """A thermo line: the step LAMMPS has reached."""

    step: int


@dataclass(frozen=True)
class RestartWritten:
    """The deck's ``granosc-restart FILE STEP`` line: ``file`` is whole, at ``step``."""

    file: str
    step: int


class OutputParser:
    """LAMMPS's screen output, one line at a time (:meth:`feed`).

    Thermo lines are the all-number lines after a header whose first word is
    ``Step`` (as many numbers as the header has names) and before the
    ``Loop time`` line that ends a run; the deck's marker is
    ``granosc-restart FILE STEP``.  The last :data:`TAIL_LINES` lines and the
    first ``ERROR`` line are kept to explain a failure.

    Examples
    --------
    >>> p = OutputParser()
    >>> [p.feed(line) for line in ["Step Time v_zcm", "       0            0    13.51787", "Loop time of 1.2",
    ...                            "granosc-restart restart.a 2000"]]
    [None, ThermoStep(step=0), None, RestartWritten(file='restart.a', step=2000)]
    """

    def __init__(self) -> None:
        self.columns = 0  # names of the thermo header being read, 0 outside thermo output
        self.tail: deque[str] = deque(maxlen=TAIL_LINES)
        self.error: str | None = None

    def feed(self, line: str) -> ThermoStep | RestartWritten | None:
        line = line.rstrip("\n")
        if line.strip():
            self.tail.append(line)
        tokens = line.split()
        if not tokens:
            return None
        if tokens[0] == RESTART_MARKER and len(tokens) == 3 and tokens[2].isdigit():
            return RestartWritten(file=tokens[1], step=int(tokens[2]))
        if tokens[0].startswith("ERROR") and self.error is None:
            self.error = line.strip()
        if tokens[0] == "Step":
            self.columns = len(tokens)
            return None
        if tokens[0] == "Loop":  # "Loop time of ...": the run's thermo output is over
            self.columns = 0
        elif self.columns and len(tokens) == self.columns and tokens[0].isdigit() and is_numbers(tokens):
            return ThermoStep(step=int(tokens[0]))
        return None  # a warning amid the thermo lines does not end them


def format_duration(seconds: float) -> str:
    """A duration for a person: ``"45 s"``, ``"12 min 05 s"``, ``"3 h 07 min"``.

    Examples
    --------
    >>> format_duration(45.2), format_duration(725), format_duration(11225)
    ('45 s', '12 min 05 s', '3 h 07 min')
    """
    seconds = max(0, round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    minutes, sec = divmod(seconds, 60)
    if minutes < 60:
        return f"{minutes} min {sec:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


class ProgressReport:
    """Progress of a run on a stream (stderr): the step, the simulated time
    in ``sqrt(d/g)``, steps per second and the time left.

    On a terminal one line is redrawn, at most every :data:`TERMINAL_REFRESH`
    s (and when a restart file is written); otherwise (a CI log) a plain line
    every :data:`PLAIN_INTERVAL` s, the first that long after the first
    thermo line (a run shorter than that shows none).  The rate is
    measured from the first thermo line of this run (LAMMPS's start-up and a
    resumed run's reading of its restart file are not counted).

    Parameters
    ----------
    total_steps : int
        The step the run ends at.
    timestep : float
        ``dt``, ``sqrt(d/g)``.
    stream : file
        Where the lines go.
    terminal : bool
        Redraw one line (``\\r``) rather than print plain lines.
    clock : callable
        Seconds, monotonic (``time.monotonic``; a test gives its own).
    """

    def __init__(
        self,
        total_steps: int,
        timestep: float,
        stream: IO[str],
        *,
        terminal: bool,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.total, self.dt, self.stream, self.terminal, self.clock = total_steps, timestep, stream, terminal, clock
        self.interval = TERMINAL_REFRESH if terminal else PLAIN_INTERVAL
        self.first: tuple[int, float] | None = None
        self.last_shown: float | None = None
        self.step = 0
        self.drawn = False

    def rate(self, step: int, now: float) -> float | None:
        """Steps per second since the first thermo line (None before a measurable span)."""
        if self.first is None or now <= self.first[1] or step <= self.first[0]:
            return None
        return (step - self.first[0]) / (now - self.first[1])

    def text(self, step: int, now: float) -> str:
        """The progress line at ``step``."""
        rate = self.rate(step, now)
        pct = 100.0 * step / self.total if self.total else 100.0
        speed = "measuring steps/s" if rate is None else f"{rate:.0f} steps/s"
        left = "" if rate is None else f", {format_duration((self.total - step) / rate)} left"
        return (
            f"step {step} of {self.total} ({pct:.1f}%), t = {step * self.dt:.6g} of {self.total * self.dt:.6g} "
            f"sqrt(d/g), {speed}{left}"
        )

    def update(self, step: int, *, restart: bool = False) -> str | None:
        """LAMMPS reached ``step``; returns the line shown, if one was."""
        now = self.clock()
        if self.first is None:
            self.first = (step, now)
            if not self.terminal:  # the first plain line once there is a rate to tell
                self.last_shown = now
        self.step = step
        due = self.last_shown is None or now - self.last_shown >= self.interval
        if not due and not (restart and self.terminal):
            return None
        line = self.text(step, now)
        self.last_shown = now
        if self.terminal:
            self.stream.write(f"\r{line}\x1b[K")
            self.drawn = True
        else:
            self.stream.write(f"dem run: {line}\n")
        self.stream.flush()
        return line

    def close(self) -> None:
        """End the redrawn line (on a terminal), so that what follows starts on its own."""
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False


# -- stitching the parts of a run by step -------------------------------------------------------------------


def stitch(parts: Iterable[tuple[int, Blocks]]) -> Blocks:
    """One series from the parts of a run, keyed by step: part ``k``, resumed at
    step ``s_k``, gives its samples with ``s_k <= step < s_(k+1)``, the last
    part all from its ``s_k`` on.  Samples a part wrote past the next part's
    start (an interrupted run goes on after its last restart file) are
    replaced by the next part's; a part whose start repeats replaces the one
    before it.  The header is the first part's that has one.

    Parameters
    ----------
    parts : iterable of (int, Blocks)
        Each part's first step and its samples, in any order.

    Examples
    --------
    >>> first = read_blocks("#h\\n0 1\\n10 2\\n20 3\\n30 4\\n", chunked=False)
    >>> resumed = read_blocks("#h\\n20 3\\n30 4\\n40 5\\n", chunked=False)
    >>> stitch([(0, first), (20, resumed)]).steps
    (0, 10, 20, 30, 40)
    """
    by_start: dict[int, Blocks] = {}
    for start, blocks in parts:
        by_start[start] = blocks  # the later of two parts from one step
    starts = sorted(by_start)
    header = next((by_start[s].header for s in starts if by_start[s].header), "")
    steps: list[int] = []
    texts: list[str] = []
    for k, start in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else None
        blocks = by_start[start]
        for step, text in zip(blocks.steps, blocks.texts, strict=True):
            if step >= start and (end is None or step < end):
                steps.append(step)
                texts.append(text)
    return Blocks(header=header, steps=tuple(steps), texts=tuple(texts))


def stitch_files(directory: Path, kind: str, parts: Iterable[tuple[int, str]]) -> int:
    """Stitch ``series.dat`` (``kind="series"``) or ``slabs.dat`` in ``directory``
    from the first run's file and the parts ``(first step, file name)``,
    written atomically; returns the samples in it.  A part that is missing or
    holds no whole sample (a resumed LAMMPS that failed at once) is left out:
    it replaces nothing of what the others hold."""
    target, chunked = _FILES[kind]
    loaded = []
    for start, name in [(0, target), *parts]:
        path = directory / name
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            continue
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{path}: cannot be read: {exc}") from None
        try:
            blocks = read_blocks(text, chunked=chunked)
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from None
        if blocks.steps or start == 0:  # a part that failed before its first sample replaces nothing
            loaded.append((start, blocks))
    if not loaded:
        return 0
    whole = stitch(loaded)
    write_text(directory / target, whole.header + "".join(whole.texts))
    return len(whole.steps)


# -- the state of a run -------------------------------------------------------------------------------------


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


@dataclass
class RunState:
    """What ``DIR/run.json`` keeps of a run (mutable: it follows the run).

    Attributes
    ----------
    deck_sha256 : str
        The hash of ``in.chute`` the run started with (a deck written again is another run).
    total_steps : int
        The step the run ends at.
    steps_done : int
        The step of the last restart file written (0: none yet).
    restart : str or None
        That file.
    restart_stat : list of int
        Its size and modification time (ns) then: a file written over since is not resumed from.
    finished : bool
        LAMMPS ran to ``total_steps`` and ended cleanly.
    np : int
        Processes the run was started on.
    lammps : dict
        ``executable`` and ``version`` of the LAMMPS that ran it last.
    command : list of str
        The last LAMMPS command run.
    parts : list of dict
        Resumed parts whose outputs are not yet stitched: ``{"from": STEP, "series": FILE, "slabs": FILE}``.
    history : list of dict
        Every ``granosc dem run`` of it: ``from``, ``reached``, ``started``, ``ended``, ``outcome``, ``command``.
    granosc : str
        granosc's version.
    """

    deck_sha256: str
    total_steps: int
    steps_done: int = 0
    restart: str | None = None
    restart_stat: list[int] = field(default_factory=list)
    finished: bool = False
    np: int = 1
    lammps: dict[str, str] = field(default_factory=dict)
    command: list[str] = field(default_factory=list)
    parts: list[dict[str, Any]] = field(default_factory=list)
    history: list[dict[str, Any]] = field(default_factory=list)
    granosc: str = ""

    def to_dict(self) -> dict[str, Any]:
        """For ``run.json``."""
        return asdict(self)

    @classmethod
    def load(cls, path: Path) -> RunState | None:
        """The state in ``path``, or None if there is none.

        Raises
        ------
        ConfigError
            A file that is not such a state.
        """
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise ConfigError(f"{path}: not the state of a granosc dem run ({exc}); remove it to start over") from None
        try:
            state = cls(
                **{k: data[k] for k in ("deck_sha256", "total_steps")},
                **{
                    k: data[k]
                    for k in (
                        "steps_done",
                        "restart",
                        "restart_stat",
                        "finished",
                        "np",
                        "lammps",
                        "command",
                        "parts",
                        "history",
                        "granosc",
                    )
                    if k in data
                },
            )
            if not (
                isinstance(state.steps_done, int)
                and isinstance(state.total_steps, int)
                and isinstance(state.parts, list)
            ):
                raise TypeError("steps are not whole numbers")
        except (KeyError, TypeError) as exc:
            raise ConfigError(
                f"{path}: not the state of a granosc dem run (missing or bad {exc}); remove it to start over"
            ) from None
        return state

    def save(self, path: Path) -> None:
        write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")


# -- the run ------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RunSummary:
    """What :func:`run_deck` did.

    Attributes
    ----------
    directory : str
        The deck's directory.
    status : RunStatus
        ``finished`` (run to the end now) or ``already finished``.
    steps_done, total_steps : int
        Steps the run has done (the last restart file's) and the step it ends at.
    timestep : float
        ``sqrt(d/g)``.
    resumed_from : int or None
        The step this call went on from (None: it started the run, or ran nothing).
    steps_run : int
        Steps this call ran.
    wall_seconds : float
        How long this call's LAMMPS ran, s.
    steps_per_second : float or None
        Its mean rate (None when it ran nothing).
    lammps : dict
        ``executable``, ``version`` of the LAMMPS that ran last.
    command : list of str
        The last LAMMPS command.
    np : int
        Processes.
    samples : dict
        Samples in ``series.dat`` and ``slabs.dat``.
    """

    directory: str
    status: RunStatus
    steps_done: int
    total_steps: int
    timestep: float
    resumed_from: int | None
    steps_run: int
    wall_seconds: float
    steps_per_second: float | None
    lammps: dict[str, str]
    command: list[str]
    np: int
    samples: dict[str, int]

    @property
    def simulated_time(self) -> float:
        """``steps_done * timestep``, ``sqrt(d/g)``."""
        return self.steps_done * self.timestep

    def to_dict(self) -> dict[str, Any]:
        """For JSON (``granosc dem run --json``)."""
        return {
            **asdict(self),
            "status": str(self.status),
            "simulated_time": self.simulated_time,
            "units": {"timestep": "sqrt(d/g)", "simulated_time": "sqrt(d/g)", "wall_seconds": "s"},
        }


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _stat(path: Path) -> list[int]:
    """Size and modification time (ns) of a restart file, as the state records it."""
    info = path.stat()
    return [info.st_size, info.st_mtime_ns]


def _fsync(path: Path) -> None:
    """A restart file on disk before the state names it (a machine that stops loses what is only cached)."""
    with contextlib.suppress(OSError), open(path, "rb") as fh:
        os.fsync(fh.fileno())


@contextlib.contextmanager
def _locked(directory: Path):
    """The run's lock (an open file with an exclusive flock), or an error if another run holds it."""
    path = directory / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise ConfigError(f"{directory}: cannot write in it ({exc.strerror or exc}); a run needs to") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
            raise GranoscError(
                f"{directory}: a granosc dem run is going on in it (pid {holder}); wait for it, "
                "or stop it (Ctrl-C) first"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield fd
    finally:
        os.close(fd)


class _NotStarted(Exception):
    """LAMMPS's command could not be started (the outcome says why)."""


class _StopRequest:
    """Ctrl-C (SIGINT) and SIGTERM while LAMMPS runs: they do not raise in
    granosc (an exception between reading a line and recording it would lose
    a restart file's line); the first stops LAMMPS (SIGTERM, then SIGKILL after
    :data:`STOP_GRACE` s), a second kills it, and granosc, reading LAMMPS's
    output to its end, then ends as interrupted."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self.proc: subprocess.Popen | None = None
        self.killer: threading.Timer | None = None

    def _on_signal(self, signum: int, frame: Any) -> None:
        first = self.signal is None
        self.signal = signum if first else self.signal
        if self.proc is not None:
            self._stop(first)

    def _stop(self, first: bool) -> None:
        proc = self.proc
        if proc is None:  # not started yet: attach() stops it when it is
            return
        with contextlib.suppress(OSError):
            if first:
                proc.terminate()
                self.killer = threading.Timer(STOP_GRACE, proc.kill)
                self.killer.daemon = True
                self.killer.start()
            else:
                proc.kill()

    def attach(self, proc: subprocess.Popen) -> None:
        """LAMMPS is started: a signal that came before it stops it now."""
        self.proc = proc
        if self.signal is not None:
            self._stop(True)

    @contextlib.contextmanager
    def catching(self):
        """Take SIGINT and SIGTERM (in the main thread; elsewhere none reaches this), give them back after."""
        previous = {}
        for signum in (signal.SIGINT, signal.SIGTERM):
            try:
                previous[signum] = signal.signal(signum, self._on_signal)
            except ValueError:  # not the main thread
                break
        try:
            yield self
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
            if self.killer is not None:
                self.killer.cancel()


def _shielded(call: Callable[[], Any]) -> Any:
    """Run ``call`` to its end through further Ctrl-Cs (what it does must be whole: stop LAMMPS, stitch, save)."""
    while True:
        try:
            return call()
        except KeyboardInterrupt:
            continue


def _stop(proc: subprocess.Popen, handle: Callable[[str], None]) -> None:
    """Make LAMMPS end (SIGTERM, then SIGKILL after :data:`STOP_GRACE` s) and
    wait for it, reading its output to the end meanwhile: a restart file it
    writes while it stops is recorded (unread, the pipe would let it write
    several, and the state would name a file written over since)."""
    if proc.poll() is None:
        with contextlib.suppress(OSError):
            proc.terminate()
    killer = threading.Timer(STOP_GRACE, proc.kill)
    killer.daemon = True
    killer.start()
    try:
        if proc.stdout is not None and not proc.stdout.closed:
            for line in proc.stdout:
                handle(line)
        proc.wait()
    finally:
        killer.cancel()


def _finished_summary(directory: Path, state: RunState, timestep: float) -> RunSummary:
    return RunSummary(
        directory=str(directory),
        status=RunStatus.ALREADY_FINISHED,
        steps_done=state.steps_done,
        total_steps=state.total_steps,
        timestep=timestep,
        resumed_from=None,
        steps_run=0,
        wall_seconds=0.0,
        steps_per_second=None,
        lammps=dict(state.lammps),
        command=list(state.command),
        np=state.np,
        samples=_samples(directory),
    )


def _samples(directory: Path) -> dict[str, int]:
    counts = {}
    for name, chunked in _FILES.values():
        try:
            counts[name] = len(read_blocks((directory / name).read_text(encoding="utf-8"), chunked=chunked).steps)
        except (OSError, UnicodeDecodeError, ConfigError):
            counts[name] = 0
    return counts


def _describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"was ended by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"was ended by signal {-code}"
    return f"stopped with status {code}"


def run_deck(
    directory,
    np: int | None = None,
    *,
    stream: IO[str] | None = None,
    terminal: bool | None = None,
    environ: Mapping[str, str] | None = None,
    clock: Callable[[], float] = time.monotonic,
) -> RunSummary:
    """Run (or resume) the deck in ``directory`` with LAMMPS to its end.

    Parameters
    ----------
    directory : str or path-like
        A directory :func:`granosc.dem.deck.write_deck` wrote.
    np : int, optional
        MPI processes (default: 1 for a new run, the run's own for a resumed one).
    stream : file, optional
        Where progress goes (default ``sys.stderr``).
    terminal : bool, optional
        Redraw one progress line (default: whether ``stream`` is a terminal).
    environ : mapping, optional
        The environment LAMMPS is looked for in and run with (default ``os.environ``).
    clock : callable
        Monotonic seconds, for the progress's rates.

    Returns
    -------
    RunSummary

    Raises
    ------
    ConfigError
        ``directory`` is not a deck granosc wrote (or one too old to resume), its
        deck changed since the run started, or it holds a run granosc did not start.
    GranoscError
        No LAMMPS (or no ``mpirun`` for ``np > 1``), a run going on in it, or
        LAMMPS failed or was killed (the message says the step, the log and how
        to go on; the state is kept, so running again resumes).
    KeyboardInterrupt
        Ctrl-C or SIGTERM: LAMMPS is stopped, the outputs stitched and the
        state kept first (running again resumes).
    """
    directory = Path(directory)
    stream = sys.stderr if stream is None else stream
    terminal = bool(getattr(stream, "isatty", lambda: False)()) if terminal is None else terminal
    environ = dict(os.environ if environ is None else environ)
    if not directory.is_dir():
        raise ConfigError(f"{directory}: no such directory (expected a deck from granosc dem deck --out DIR)")
    if not (directory / DECK_FILE).is_file() or not (directory / META_FILE).is_file():
        raise ConfigError(
            f"{directory}: not a granosc deck (no {DECK_FILE} and {META_FILE}; write one with "
            "granosc dem deck --out DIR)"
        )
    deck = read_deck(directory)
    if not deck.resumable:
        raise ConfigError(
            f"{directory / DECK_FILE}: written by an older granosc dem deck, without the resumable "
            "segments granosc dem run needs; write it again with granosc dem deck (in a new directory)"
        )
    state_path = directory / STATE_FILE
    with _locked(directory) as lock:
        state = RunState.load(state_path)
        if state is not None and state.finished:
            return _finished_summary(directory, state, deck.timestep)
        if state is None:
            started_by_hand = [
                n for n in (LOG_FILE, SERIES_FILE, SLABS_FILE, "restart.a", "restart.b") if (directory / n).exists()
            ]
            if started_by_hand:
                raise ConfigError(
                    f"{directory}: holds outputs of a LAMMPS run that granosc dem run did not start "
                    f"({', '.join(started_by_hand)}); run the deck in a new directory"
                )
        sha = _sha256(directory / DECK_FILE)
        if state is not None and state.deck_sha256 != sha:
            raise ConfigError(
                f"{directory / DECK_FILE}: changed since the run in {directory} started (another "
                "deck was written there); run it in a new directory"
            )
        if state is not None and state.restart and state.steps_done == deck.total_steps:
            # LAMMPS had written its last restart file when the granosc running it was killed: nothing to run
            _stitch_parts(directory, state)
            state.finished = True
            state.save(state_path)
            return _finished_summary(directory, state, deck.timestep)
        lammps = find_lammps(environ)
        if np is None:
            np = state.np if state is not None else 1
        prefix = mpi_prefix(np, environ=environ)
        if state is None:
            state = RunState(deck_sha256=sha, total_steps=deck.total_steps, np=np)
        elif np != state.np:
            stream.write(
                f"dem run: warning: the run was started on {state.np} processes, goes on with {np}: "
                "the series will not be the uninterrupted run's bit for bit\n"
            )
        return _run(directory, deck, state, lammps, prefix, np, lock, stream, terminal, local_mpi(environ, np), clock)


def _run(
    directory: Path,
    deck,
    state: RunState,
    lammps: Lammps,
    prefix: list[str],
    np: int,
    lock: int,
    stream: IO[str],
    terminal: bool,
    environ: dict[str, str],
    clock,
) -> RunSummary:
    state_path = directory / STATE_FILE
    # what an earlier granosc, killed before it could, left unstitched
    _stitch_parts(directory, state)
    restart = state.restart
    start = state.steps_done if restart else 0
    if start and restart:
        if start not in deck.segment_ends:
            raise ConfigError(f"{state_path}: steps_done = {start} is not where a segment of the deck ends")
        if not (directory / restart).is_file():
            raise ConfigError(
                f"{directory / restart}: the restart file of step {start} is gone; the run "
                "cannot go on (start it again in a new directory)"
            )
        if state.restart_stat and _stat(directory / restart) != state.restart_stat:
            raise ConfigError(
                f"{directory / restart}: written again since {STATE_FILE} recorded it at step "
                f"{start} (size and time differ); the run cannot go on from it (start it again in a "
                "new directory)"
            )
        files = {"series": f"series.{start}.dat", "slabs": f"slabs.{start}.dat", "log": f"log.{start}.lammps"}
        variables = [
            "-var",
            "resume_from",
            str(start),
            "-var",
            "restart_file",
            restart,
            "-var",
            "series_file",
            files["series"],
            "-var",
            "slabs_file",
            files["slabs"],
        ]
        state.parts = [p for p in state.parts if p.get("from") != start] + [{"from": start, **files}]
    else:
        files = {"log": LOG_FILE}
        variables = []
    command = [*prefix, lammps.executable, "-in", DECK_FILE, "-log", files["log"], *variables]
    state.np, state.command, state.granosc = np, command, _version()
    state.lammps = {"executable": lammps.executable, "version": lammps.version}
    entry = {
        "from": start,
        "reached": start,
        "started": _now(),
        "ended": None,
        "outcome": "running",
        "command": command,
    }
    state.history.append(entry)
    state.save(state_path)  # the part is named before LAMMPS writes it: a killed granosc leaves it findable

    where = f"going on from step {start} ({state.restart})" if start else "from the start"
    stream.write(
        f"dem run: {directory}: {where} to step {deck.total_steps}, LAMMPS {lammps.version} "
        f"({lammps.executable}), {np} process{'es' if np > 1 else ''}\n"
    )
    stream.flush()
    progress = ProgressReport(deck.total_steps, deck.timestep, stream, terminal=terminal, clock=clock)
    parser = OutputParser()
    reached = start
    began = clock()
    outcome = "stopped by an error in granosc"  # what an exception other than those below leaves
    proc: subprocess.Popen | None = None
    stop = _StopRequest()

    def handle(line: str) -> None:
        nonlocal reached
        event = parser.feed(line)
        if isinstance(event, ThermoStep):
            reached = max(reached, event.step)
            progress.update(event.step)
        elif isinstance(event, RestartWritten):
            path = directory / event.file
            _fsync(path)
            state.steps_done, state.restart, state.restart_stat = event.step, event.file, _stat(path)
            entry["reached"] = reached = max(reached, event.step)
            state.save(state_path)
            progress.update(event.step, restart=True)

    try:
        with stop.catching():
            try:
                proc = subprocess.Popen(
                    command,
                    cwd=directory,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.STDOUT,
                    stdin=subprocess.DEVNULL,
                    text=True,
                    errors="replace",
                    bufsize=1,
                    pass_fds=(lock,),
                    env=environ,
                )
            except OSError as exc:
                outcome = f"could not be started ({exc.strerror or exc})"
                raise _NotStarted from None
            stop.attach(proc)
            # every line is read, to the end: a Ctrl-C or SIGTERM stops LAMMPS (stop.catching), whose last
            # lines, a restart file's among them, are still recorded
            assert proc.stdout is not None  # stdout=PIPE
            for line in proc.stdout:
                handle(line)
            code = proc.wait()
        if stop.signal is not None:
            outcome = "interrupted"
        else:
            outcome = "finished" if code == 0 and state.steps_done == deck.total_steps else _describe_exit(code)
    except _NotStarted:
        pass
    finally:
        if proc is not None and proc.poll() is None:  # an error of granosc's own: LAMMPS does not go on alone
            _shielded(lambda: _stop(proc, handle))
        wall = clock() - began

        def finish():
            progress.close()
            state.finished = outcome == "finished"
            entry.update(reached=reached, ended=_now(), outcome=outcome)
            _stitch_parts(directory, state)
            state.save(state_path)

        _shielded(finish)
    if outcome == "interrupted":
        stream.write(
            f"dem run: {directory}: stopped at step {reached}; 'granosc dem run {directory}' goes on "
            f"from step {state.steps_done}" + (f" ({state.restart})" if state.restart else "") + "\n"
        )
        stream.flush()
        raise KeyboardInterrupt
    if outcome != "finished":
        log = directory / files["log"]
        why = f": {clip(parser.error)}" if parser.error else (f": {clip(parser.tail[-1])}" if parser.tail else "")
        raise GranoscError(
            f"LAMMPS {outcome} at step {reached} of {deck.total_steps}{why} (log: {log}); "
            f"'granosc dem run {directory}' goes on from step {state.steps_done}"
        )
    ran = reached - start
    return RunSummary(
        directory=str(directory),
        status=RunStatus.FINISHED,
        steps_done=state.steps_done,
        total_steps=deck.total_steps,
        timestep=deck.timestep,
        resumed_from=start or None,
        steps_run=ran,
        wall_seconds=wall,
        steps_per_second=ran / wall if wall > 0 else None,
        lammps=dict(state.lammps),
        command=command,
        np=np,
        samples=_samples(directory),
    )


def _stitch_parts(directory: Path, state: RunState) -> None:
    """Stitch the resumed parts into ``series.dat`` and ``slabs.dat`` and remove
    them (written before they are removed, so a stitch cut short is done again
    the next time, with the same result)."""
    if not state.parts:
        return
    for kind in _FILES:
        stitch_files(directory, kind, [(p["from"], p[kind]) for p in state.parts])
    for part in state.parts:
        for kind in _FILES:
            with contextlib.suppress(FileNotFoundError):
                (directory / part[kind]).unlink()
    state.parts = []
    state.save(directory / STATE_FILE)


def _version() -> str:
    from .. import __version__

    return __version__
