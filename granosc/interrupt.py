"""Ctrl-C during a ``granosc`` command: always the same one line and status 130.

Python turns SIGINT into a ``KeyboardInterrupt`` at whatever bytecode runs
next, and on a loaded machine that bytecode is sometimes one where the
exception cannot do its job.  Seen in the command's own tests:

- inside the import of a compiled module, where it becomes
  ``ImportError: initialization failed``;
- inside a weak-reference callback (importlib's module locks use them),
  where Python prints "Exception ignored in ..." and goes on, so the command
  runs to its end as if nothing had been pressed;
- after passing through the C API's ``PyRun_String`` (compiled extensions
  call it while they load), which marks the interrupt unhandled for the
  interpreter's exit: ``python -m granosc`` then kills itself with SIGINT
  (status -2 to its parent) although the command caught it.

:class:`CtrlC` watches a command: it notes that a Ctrl-C came; one that
Python could only report as "Exception ignored" is delivered again
:data:`REDELIVER` seconds later (not shown), so that it still stops the
command.  The command asks :attr:`CtrlC.seen` on every way out (an error
after a Ctrl-C, or a command that ran to its end because a library swallowed
it, is reported as interrupted); the program exits with ``os._exit`` after an
interrupt (``granosc.cli.entry``).
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Any

__all__ = ["CTRL_C", "CtrlC", "REDELIVER"]

#: Seconds after Python reported a Ctrl-C it could not raise until it is delivered again (s).
REDELIVER = 0.05


class CtrlC:
    """Watches SIGINT while a command runs (a context manager, not reentrant).

    Only Python's default handler is replaced, and only in the main thread;
    a notebook's or a test runner's own handler is left alone (then
    :attr:`seen` stays False and an interrupt is whatever that handler makes
    of it).
    """

    def __init__(self) -> None:
        self.seen = False
        self._previous: Any = None
        self._hook: Any = None
        self._lock = threading.Lock()
        self._timers: list[threading.Timer] = []
        self._done = False

    def __enter__(self) -> CtrlC:
        self.seen = self._done = False
        self._previous = None
        try:
            if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
                self._previous = signal.signal(signal.SIGINT, self._on_sigint)
        except ValueError:  # not the main thread: no signal reaches this command
            return self
        if self._previous is not None:
            self._hook, sys.unraisablehook = sys.unraisablehook, self._unraisable
        return self

    def __exit__(self, *exc: Any) -> None:
        self.acknowledge()
        if self._previous is not None:
            _install(self._previous)
            sys.unraisablehook = self._hook
            self._previous = self._hook = None

    def acknowledge(self) -> None:
        """The command has taken the interrupt: it is not delivered again, and
        a second Ctrl-C is ignored until the watch ends."""
        with self._lock:
            self._done = True
            timers, self._timers = self._timers, []
        for timer in timers:
            timer.cancel()
            timer.join()
        if self._previous is not None and self.seen:
            _install(signal.SIG_IGN)

    def _on_sigint(self, signum: int, frame: Any) -> None:
        self.seen = True
        signal.default_int_handler(signum, frame)  # raises KeyboardInterrupt, as Python's own handler does

    def _unraisable(self, report: Any) -> None:
        if not (self.seen and isinstance(report.exc_value, KeyboardInterrupt)):
            self._hook(report)
            return
        # Python could only report this interrupt ("Exception ignored in ..."), the command goes on:
        # delivered again a moment later, once this callback is left, and not shown
        with self._lock:
            if not self._done:
                # a real signal to the main thread: it also ends a sleep or a wait (interrupt_main would not)
                timer = threading.Timer(REDELIVER, signal.pthread_kill, (threading.main_thread().ident, signal.SIGINT))
                timer.daemon = True
                self._timers.append(timer)
                timer.start()


def _install(handler: Any) -> None:
    """``signal.signal(SIGINT, handler)``, past a delivery pending when it is
    called (signal.signal runs pending handlers first)."""
    while True:
        try:
            signal.signal(signal.SIGINT, handler)
            return
        except KeyboardInterrupt:
            continue


#: The watch of the command running in this process.
CTRL_C = CtrlC()
