"""Ctrl-C and runaway pools (issue 9, items 4 and 5): SIGINT during ``solve``
or ``sweep`` ends the command with status 130 and one line, pending work is
cancelled, the workers end, no partial file is left; ``--workers`` is capped;
pool workers ignore SIGINT and die with their parent."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
import time
import weakref
from concurrent.futures import Future, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import pytest

import granosc
from granosc.analysis.sweep import ENGINE_THREAD_NAME, WORKERS_PER_CORE, max_workers, process_pool

LINUX = sys.platform.startswith("linux")
#: A hang guard, not a speed test: the command must be gone long before this (s).
HANG_GUARD = 20.0
#: How long the command runs before the interrupt, past its marker (s).
SETTLE = 0.5
LONG_SWEEP = ["--param", "K", "--range", "1e4 mg/d:1e7 mg/d:400000", "--log"]

pytestmark = pytest.mark.skipif(not LINUX, reason="reads /proc for child processes and mapped libraries")


def children(pid: int) -> set[int]:
    """The live (not zombie) child processes of ``pid``, from /proc."""
    out = set()
    for task in os.listdir(f"/proc/{pid}/task"):
        try:
            out |= {int(c) for c in Path(f"/proc/{pid}/task/{task}/children").read_text().split()}
        except OSError:
            pass
    return {c for c in out if alive(c)}


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def wait_for(condition, what: str) -> None:
    deadline = time.monotonic() + HANG_GUARD
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"never saw {what}")
        time.sleep(0.05)


def _sigint_default() -> None:
    # a shell's background job (no job control) ignores SIGINT, and a child keeps that: a Python
    # started so never installs its KeyboardInterrupt handler (so a CI that runs the suite in the
    # background would test nothing here); the command's own SIGINT is what is tested
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(tmp_path: Path, *argv: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "granosc", *argv],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_sigint_default,
    )


@pytest.fixture(autouse=True)
def python_sigint_handler():
    """This process with Python's own SIGINT handler for the test (see _sigint_default)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def interrupt(proc: subprocess.Popen) -> tuple[int, str, str]:
    """SIGINT to ``proc``: its status, stdout, and stderr without warnings (a
    slow plugin load on a busy machine warns; that is not the interrupt's)."""
    time.sleep(SETTLE)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=HANG_GUARD)
    err = "".join(line for line in err.splitlines(keepends=True) if not line.startswith("granosc: warning: "))
    return proc.returncode, out, err


def thread_names(pid: int) -> list[str]:
    """The names of the threads of ``pid``, from /proc."""
    names = []
    for task in os.listdir(f"/proc/{pid}/task"):
        with contextlib.suppress(OSError):
            names.append(Path(f"/proc/{pid}/task/{task}/comm").read_text().strip())
    return names


def mapped(proc: subprocess.Popen, library: str) -> bool:
    return library in Path(f"/proc/{proc.pid}/maps").read_text()


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "m.toml"
    # fig6 over 20000 periods: about 3e5 steps, tens of seconds, interrupted long before
    path.write_text('[model]\nextends = "fig6"\n\n[solve]\nperiods = 20000\n', encoding="utf-8")
    return path


def test_sigint_during_solve_is_one_line_and_status_130(tmp_path, model):
    proc = start(tmp_path, "solve", str(model), "--csv", "orbit.csv", "--plot", "orbit.png")
    # matplotlib is loaded when --plot's format is checked, inside the command, just before solving
    wait_for(lambda: mapped(proc, "/matplotlib/"), "matplotlib loaded")
    status, out, err = interrupt(proc)
    assert status == 130 and err == "granosc: interrupted\n" and out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toml"]  # no partial CSV, no figure


def test_sigint_during_sweep_cancels_ends_workers_and_leaves_no_csv(tmp_path, model):
    proc = start(tmp_path, "sweep", str(model), *LONG_SWEEP, "--workers", "2", "--csv", "grid.csv")
    wait_for(lambda: len(children(proc.pid)) >= 2, "2 workers")
    pool = children(proc.pid)
    status, out, err = interrupt(proc)
    assert status == 130 and err == "granosc: interrupted\n" and out == ""
    assert not [pid for pid in pool if alive(pid)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toml"]


def test_sigint_during_an_in_process_sweep_leaves_no_csv(tmp_path, model):
    """By default the array engine runs the sweep on this process's cores (forked
    workers, or threads where processes do not fork): a million points,
    interrupted while they are computed; the workers end with the command."""
    long = ["--param", "K", "--range", "1e4 mg/d:1e7 mg/d:1000000", "--log"]
    proc = start(tmp_path, "sweep", str(model), *long, "--csv", "grid.csv")
    wait_for(
        lambda: children(proc.pid) or ENGINE_THREAD_NAME in thread_names(proc.pid), "the engine's workers"
    )  # computing
    pool = children(proc.pid)
    status, out, err = interrupt(proc)
    assert status == 130 and err == "granosc: interrupted\n" and out == ""
    assert not [pid for pid in pool if alive(pid)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toml"]


def test_workers_die_with_a_killed_parent(tmp_path, model):
    proc = start(tmp_path, "sweep", str(model), *LONG_SWEEP, "--workers", "2")
    wait_for(lambda: len(children(proc.pid)) >= 2, "2 workers")
    pool = children(proc.pid)
    proc.kill()  # SIGKILL: no handler, no cleanup in the parent
    proc.communicate(timeout=HANG_GUARD)
    wait_for(lambda: not [pid for pid in pool if alive(pid)], "the workers gone")


def _worker_state(_=None) -> tuple:
    """In a pool worker: its SIGINT disposition and its parent-death signal."""
    import ctypes

    sig = ctypes.c_int(0)
    ctypes.CDLL(None, use_errno=True).prctl(2, ctypes.byref(sig), 0, 0, 0)  # PR_GET_PDEATHSIG
    return signal.getsignal(signal.SIGINT), sig.value, os.getppid()


def test_pool_workers_ignore_sigint_and_have_a_parent_death_signal():
    with process_pool(1) as pool:
        handler, death, parent = pool.submit(_worker_state).result()
    assert handler == signal.SIG_IGN and death == signal.SIGKILL and parent == os.getpid()


def test_an_exception_in_a_pool_ends_its_running_workers():
    with pytest.raises(KeyboardInterrupt):
        with process_pool(2) as pool:
            pids = {pool.submit(os.getpid).result() for _ in range(8)}
            running = [pool.submit(time.sleep, 3600) for _ in range(4)]
            raise KeyboardInterrupt
    # the sleeps were not waited for: the workers are gone, and no sleep is left pending or ran to its end
    assert not [pid for pid in pids if alive(pid)]
    assert all(f.done() and (f.cancelled() or isinstance(f.exception(), BrokenProcessPool)) for f in running)


class _Recording(ThreadPoolExecutor):
    """A one-thread executor that keeps the futures it hands out; every piece
    after the first waits for ``release`` (so that none finishes behind the test's back)."""

    def __init__(self):
        super().__init__(max_workers=1)
        self.futures: list[Future] = []
        self.release = threading.Event()

    def submit(self, fn, *args, **kwargs):
        first = not self.futures

        def held(*a, **k):
            if not first:
                self.release.wait(HANG_GUARD)
            return fn(*a, **k)

        fut = super().submit(held, *args, **kwargs)
        self.futures.append(fut)
        return fut


def test_an_interrupted_sweep_cancels_its_pending_pieces():
    model = granosc.scenario_model("fig6").model
    executor = _Recording()

    def progress(done, total):  # Ctrl-C as the first piece comes back
        raise KeyboardInterrupt

    with executor:
        with pytest.raises(KeyboardInterrupt):
            granosc.sweep(
                model, {"K": [400.0 + k for k in range(40)]}, nu1=5e-4, executor=executor, chunks=20, progress=progress
            )
        executor.release.set()
    # the first piece ran; the second may have started (then it cannot be cancelled); the other 18 never ran
    assert not executor.futures[0].cancelled() and sum(f.cancelled() for f in executor.futures[1:]) >= 18


@pytest.mark.parametrize("n", [0, max_workers() + 1])
def test_a_pool_beyond_the_cap_is_refused(n):
    with pytest.raises(granosc.ParameterError, match=rf"workers = {n}: expected 1 to {max_workers()}"):
        with process_pool(n):
            pass


@pytest.mark.parametrize("n", ["0", "100000"])
def test_workers_beyond_the_cap_are_one_line(capsys, model, n):
    from granosc import cli

    with pytest.raises(SystemExit) as info:
        cli.main(["sweep", str(model), "--param", "K", "--range", "1e4 mg/d:1e5 mg/d:3", "--workers", n])
    assert info.value.code == 2
    assert capsys.readouterr().err == (
        f"granosc: error: --workers {n}: expected 1 to {max_workers()} "
        f"({WORKERS_PER_CORE} per core on {os.cpu_count() or 1} cores)\n"
    )


def test_no_temporary_file_is_left_by_an_interrupted_write(tmp_path):
    from granosc.output.files import atomic_path

    with pytest.raises(KeyboardInterrupt):
        with atomic_path(tmp_path / "grid.csv") as tmp:
            tmp.write_text("t,nu\n0,0.6\n")
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []  # neither grid.csv nor its temporary file


# What a Ctrl-C can become on its way out.  The three ways it was seen to escape the one line and
# status 130 on a loaded machine: an ImportError ("initialization failed") when it lands inside a
# compiled module's import; a library that swallows it; and CPython killing itself with SIGINT at
# exit (status -2) once a KeyboardInterrupt has passed through a C-level PyRun_String, even though
# the command caught it.


def _signalled(then):
    """A stand-in for a command's function: Ctrl-C to this process, then ``then``."""

    def command(args):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(HANG_GUARD)  # the handler runs at the next bytecode
        except KeyboardInterrupt:
            return then()
        raise AssertionError("SIGINT never arrived")

    return command


def _import_failed():
    raise ImportError("initialization failed")


@pytest.mark.parametrize("then, what", [(_import_failed, "an ImportError"), (lambda: 0, "a swallowed interrupt")])
def test_what_a_ctrl_c_became_is_still_interrupted(capsys, monkeypatch, model, then, what):
    from granosc import cli

    monkeypatch.setattr(cli, "cmd_analyze", _signalled(then))
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert cli.main(["analyze", str(model)]) == 130, what
    assert capsys.readouterr().err == "granosc: interrupted\n"
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the command's handler is gone


def _in_a_weakref_callback(args):
    """A command whose Ctrl-C lands inside a weak-reference callback (as in
    importlib's module locks): Python only reports it and goes on."""

    class Thing:
        pass

    def callback(ref):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10**6):  # the handler runs here, inside the callback
            pass

    thing = Thing()
    ref = weakref.ref(thing, callback)
    del thing
    time.sleep(HANG_GUARD)  # delivered again, it ends this
    return 0 if ref else 1


def test_a_ctrl_c_python_could_only_report_still_stops_the_command(capsys, monkeypatch, model):
    from granosc import cli

    monkeypatch.setattr(cli, "cmd_analyze", _in_a_weakref_callback)
    started = time.monotonic()
    assert cli.main(["analyze", str(model)]) == 130
    assert time.monotonic() - started < HANG_GUARD / 2
    assert capsys.readouterr().err == "granosc: interrupted\n"  # and no "Exception ignored in ..."


def test_an_error_without_a_ctrl_c_is_still_the_error(capsys, monkeypatch, model):
    from granosc import cli

    monkeypatch.setattr(cli, "cmd_analyze", lambda args: _import_failed())
    assert cli.main(["analyze", str(model)]) == 1
    assert capsys.readouterr().err.startswith("granosc: internal error: ImportError: initialization failed")


def test_an_interrupt_through_pyrun_string_exits_130_not_by_sigint(tmp_path, model):
    """The program (``entry``, run as ``python -m``) after a KeyboardInterrupt
    that passed through the C API's PyRun_String, which marks it unhandled for
    the interpreter's exit (which then kills itself with SIGINT: status -2)."""
    script = tmp_path / "run.py"
    script.write_text(
        "import ctypes, sys\n"
        "from granosc import cli\n"
        "def command(args):\n"
        "    run = ctypes.pythonapi.PyRun_String\n"
        "    run.restype, run.argtypes = ctypes.py_object, [ctypes.c_char_p, ctypes.c_int, ctypes.py_object,"
        " ctypes.py_object]\n"
        "    run(b'import os, signal, time\\nos.kill(os.getpid(), signal.SIGINT)\\ntime.sleep(20)\\n', 257, {}, {})\n"
        "cli.cmd_analyze = command\n"
        f"sys.argv = ['granosc', 'analyze', {str(model)!r}]\n"
        "cli.entry()\n",
        encoding="utf-8",
    )
    proc = subprocess.run(
        [sys.executable, "-m", "run"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD * 3,
        preexec_fn=_sigint_default,
    )
    assert (proc.returncode, proc.stderr, proc.stdout) == (130, "granosc: interrupted\n", "")
