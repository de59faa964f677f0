"""A time budget for symbolic work, and progress reports while it runs.

sympy's solvers and simplifiers have no notion of time: a ``solve`` that
checks Cardano roots of a cubic with six symbols can run for an hour.  A
:class:`Budget` gives a symbolic computation a deadline (``timeout``, in
seconds; :data:`SYMBOLIC_TIMEOUT` by default) and cuts it into named
steps; :meth:`Budget.step` runs one step and raises :class:`BudgetExceeded`
when the deadline passes, so the caller can return what it derived so far.

How a step is interrupted (sympy cannot be interrupted cooperatively: it
never looks at a clock):

* **In the main thread on POSIX** (a script, the CLI, a notebook kernel)
  a real-time interval timer (``signal.setitimer(ITIMER_REAL)``) delivers
  ``SIGALRM`` at the deadline; its handler raises :class:`BudgetExceeded`
  inside whatever sympy is doing.  The exception derives from
  :class:`BaseException`, like :class:`KeyboardInterrupt`, so sympy's own
  ``except Exception`` blocks do not swallow it, and the timer repeats every
  :data:`REPEAT_ALARM` seconds until the step ends, in case a bare
  ``except:`` did.  The step really stops: no thread is left computing.
* **Elsewhere** (a worker thread of a sweep or a web server, Windows, or
  when another ``ITIMER_REAL`` is already armed, which is left alone) no
  signal can be used: the deadline is checked between steps only, so a
  step already started runs to its end.  A thread that is abandoned at its
  deadline instead would keep one of the machine's cores busy for as long
  as sympy takes, possibly forever, which is worse than an overrun.

Progress: each step is reported as a :class:`ProgressStep` to ``progress``:
a callable, ``False`` for silence, or ``None`` (the default) for a one-line
report that is rewritten in place: in a Jupyter notebook a text output
updated in place, on a terminal a line on stderr (only when stderr is a
terminal, so logs and pipes stay clean).  No dependency is needed for either.

Not tqdm, which draws a sweep's bar (:func:`granosc.analysis.sweep.terminal_progress`):
this report is a status line, not a bar.  The steps are sympy calls of
unlike cost, often with no known total, so a bar's fraction and its steps
per second would say nothing, while the name of the step running says what
sympy is stuck on; a task quicker than :data:`KEEP_LINE_AFTER` wipes its
line, and in a notebook the report is a plain text output that needs no
ipywidgets (tqdm's notebook bar does).
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError

__all__ = [
    "SYMBOLIC_TIMEOUT",
    "REPEAT_ALARM",
    "Budget",
    "BudgetExceeded",
    "ProgressStep",
    "SymbolicTimeoutWarning",
    "resolve_progress",
]

#: Default time budget of a symbolic computation, s.  Long enough for the
#: symbolic analysis of every shipped law with every parameter symbolic (a
#: few seconds each), short enough that a hopeless ``solve`` is given up
#: while the user still waits for it.
SYMBOLIC_TIMEOUT = 30.0

#: Once the deadline has passed, the alarm is raised again every this many
#: seconds until the step ends (s): a step that swallowed the first one is
#: interrupted at the next.
REPEAT_ALARM = 0.05

#: A task that took this long or more leaves its last progress line
#: (``... done``) on the terminal, s; a quicker one wipes it.
KEEP_LINE_AFTER = 1.0

#: Progress lines are cut to this many characters (one terminal line).
TERMINAL_WIDTH = 119

#: The shortest timer armed, s: ``setitimer`` with 0 would disarm it.
_MIN_ALARM = 1e-4


class BudgetExceeded(BaseException):
    """A symbolic step ran past its budget's deadline.

    A :class:`BaseException` (not an :class:`Exception`) so that it passes
    through sympy's ``except Exception`` blocks; :meth:`Budget.step` raises
    it, and the analysis that owns the budget catches it.
    """

    def __init__(self, step: str, elapsed: float, timeout: float) -> None:
        super().__init__(f"{step}: not done after {elapsed:.1f} s (symbolic_timeout = {timeout:g} s)")
        self.step = step
        self.elapsed = elapsed
        self.timeout = timeout


class SymbolicTimeoutWarning(UserWarning):
    """A symbolic computation ran out of time: its result is partial, or numeric."""


@dataclass(frozen=True)
class ProgressStep:
    """One step of a symbolic computation, as reported to a progress callback.

    ``index`` counts from 1 to ``total`` (``total`` is ``None`` where the
    number of steps is not known in advance); ``elapsed`` is the time since
    the computation started, s; ``done`` is set on the last report.
    """

    task: str
    step: str
    index: int
    total: int | None
    elapsed: float
    done: bool = False

    def text(self) -> str:
        """``symbolic equilibria [2/4, 1.3 s]: branch vdw+linear_contact: roots``."""
        count = f"{self.index}/{self.total}" if self.total else f"{self.index}"
        state = "done" if self.done else self.step
        return f"{self.task} [{count}, {self.elapsed:.1f} s]: {state}"


def _in_notebook() -> bool:
    """Whether the code runs in a Jupyter kernel (IPython already imported by it)."""
    ipython = sys.modules.get("IPython")
    if ipython is None:
        return False
    try:
        shell = ipython.get_ipython()
    except Exception:  # a broken or partial IPython: no notebook output
        return False
    return shell is not None and getattr(shell, "kernel", None) is not None


class _TerminalProgress:
    """One line on stderr, rewritten in place; at the end, kept as the task's
    time when it took :data:`KEEP_LINE_AFTER` or more, else wiped."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.width = 0

    def __call__(self, step: ProgressStep) -> None:
        line = step.text()[:TERMINAL_WIDTH]
        if step.done and step.elapsed < KEEP_LINE_AFTER:
            line, end = "", "\r"
        else:
            end = "\n" if step.done else ""
        pad = " " * max(0, self.width - len(line))
        self.width = len(line)
        self.stream.write("\r" + line + pad + end)
        self.stream.flush()


class _NotebookProgress:
    """A text output of the notebook cell, updated in place."""

    def __init__(self) -> None:
        self.handle = None

    def __call__(self, step: ProgressStep) -> None:
        from IPython.display import display  # only reached inside a kernel, where IPython is loaded

        data = {"text/plain": step.text()}
        if self.handle is None:
            self.handle = display(data, raw=True, display_id=True)
        else:
            self.handle.update(data, raw=True)


def resolve_progress(progress: Callable[[ProgressStep], None] | bool | None) -> Callable[[ProgressStep], None] | None:
    """The reporter for ``progress``: the callable itself; nothing for
    ``False``; for ``None`` or ``True`` a notebook output in a notebook, a
    stderr line where stderr is a terminal, else (``None``) nothing."""
    if callable(progress):
        return progress
    if progress is False:
        return None
    if _in_notebook():
        return _NotebookProgress()
    stream = sys.stderr
    isatty = getattr(stream, "isatty", None)
    if progress is True or (isatty is not None and isatty()):
        return _TerminalProgress(stream)
    return None


def _can_signal() -> bool:
    """Whether a step can be interrupted by ``SIGALRM`` here: the main thread,
    a platform with ``setitimer``, and no other real-time timer armed."""
    if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        return False
    return signal.getitimer(signal.ITIMER_REAL)[0] == 0.0


class Budget:
    """A deadline for a symbolic computation cut into steps, with progress.

    Parameters
    ----------
    timeout : float or None
        Seconds from construction until the deadline (:data:`SYMBOLIC_TIMEOUT`
        by default); ``None`` for no deadline.
    progress : callable, bool or None
        Where each step is reported (see :func:`resolve_progress`).
    task : str
        What the computation is, for the reports (``"symbolic equilibria"``).
    total : int, optional
        The number of steps, when known.

    Raises
    ------
    ParameterError
        When ``timeout`` is not a positive number of seconds.
    """

    def __init__(
        self,
        timeout: float | None = SYMBOLIC_TIMEOUT,
        *,
        progress: Any = None,
        task: str = "symbolic computation",
        total: int | None = None,
    ) -> None:
        if timeout is not None:
            try:
                timeout = float(timeout)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"symbolic_timeout = {timeout!r}: expected a number of seconds > 0, or None for no limit"
                ) from None
            if not timeout > 0 or timeout != timeout:
                raise ParameterError(
                    f"symbolic_timeout = {timeout!r}: expected a number of seconds > 0, or None for no limit"
                )
        self.timeout = timeout
        self.task = task
        self.total = total
        self.start = time.monotonic()
        self.index = 0
        self._report = resolve_progress(progress)
        self._armed = False
        #: the innermost step running, named when the deadline interrupts it
        self.current = ""

    @property
    def elapsed(self) -> float:
        """Seconds since the budget was made."""
        return time.monotonic() - self.start

    @property
    def remaining(self) -> float | None:
        """Seconds left before the deadline (``None``: no deadline)."""
        return None if self.timeout is None else self.timeout - self.elapsed

    @property
    def expired(self) -> bool:
        """Whether the deadline has passed."""
        return self.timeout is not None and self.elapsed >= self.timeout

    def report(self, step: str, done: bool = False) -> None:
        """Tell the progress reporter that ``step`` starts (or, ``done``, that the task ended)."""
        if not done:
            self.index += 1
        if self._report is not None:
            self._report(ProgressStep(self.task, step, self.index, self.total, self.elapsed, done))

    def done(self) -> None:
        """Report the end of the computation."""
        self.report("", done=True)

    def step(self, name: str) -> _Step:
        """A context manager that runs its body as the step ``name``: reported,
        and interrupted at the deadline by :class:`BudgetExceeded` (see the
        module's notes on how).

        A step nested in another runs under the outer step's timer.  Raises
        :class:`BudgetExceeded` at once when the deadline has already passed.
        """
        return _Step(self, name)

    def run(self, name: str, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        """``fn(*args, **kwargs)`` as the step ``name`` (see :meth:`step`)."""
        with self.step(name):
            return fn(*args, **kwargs)


class _Step:
    """One step of a :class:`Budget` (see :meth:`Budget.step`).

    A class rather than a generator context manager: the alarm can fire at
    any bytecode, and only ``__exit__`` is sure to run once the body has
    started, whatever it raised; it disarms the timer before it restores the
    previous handler, and an alarm that lands while it does is ignored.
    """

    def __init__(self, budget: Budget, name: str) -> None:
        self.budget = budget
        self.name = name
        self.previous: Any = None
        self.owner = False  # whether this step armed the timer
        self.live = False  # whether an alarm now interrupts the step
        self.outer = ""  # the step this one is nested in

    def _on_alarm(self, signum: int, frame: Any) -> None:
        b = self.budget
        if self.live and b.timeout is not None:  # live only under a timeout (__enter__)
            raise BudgetExceeded(b.current, b.elapsed, b.timeout)

    def __enter__(self) -> _Step:
        b = self.budget
        b.report(self.name)
        if b.timeout is not None and b.expired:
            raise BudgetExceeded(self.name, b.elapsed, b.timeout)
        self.outer, b.current = b.current, self.name
        remaining = b.remaining
        if remaining is None or b._armed or not _can_signal():
            return self
        self.previous = signal.signal(signal.SIGALRM, self._on_alarm)
        self.owner = b._armed = self.live = True
        signal.setitimer(signal.ITIMER_REAL, max(remaining, _MIN_ALARM), REPEAT_ALARM)
        return self

    def __exit__(self, *exc: Any) -> None:
        self.budget.current = self.outer
        if not self.owner:
            return
        while True:  # an alarm raised inside this block is retried past, not let out
            try:
                self.live = False
                signal.setitimer(signal.ITIMER_REAL, 0.0)
                signal.signal(signal.SIGALRM, self.previous)
                break
            except BudgetExceeded:
                continue
        self.budget._armed = False
        self.owner = False
