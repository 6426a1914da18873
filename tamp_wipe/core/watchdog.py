"""A stop that Python cannot answer: a watchdog process ends the run the hard way.

Python runs a signal handler only between two steps of Python code; a stop that arrives
while one native call runs for minutes (CasADi building a large NLP, a long search) waits
for it, and ``timeout``'s SIGTERM would seem ignored. :class:`Watchdog` forks, at the
start of a run, a small process that hears of every signal at the C level (through
``signal.set_wakeup_fd``, written by Python's own C handler, which needs no lock) and of
each time the Python handler runs (:meth:`~Watchdog.answer`). If a signal is not answered
within ``grace_s``, it says so in one line on stderr, kills the run's descendants and the
run with SIGKILL (exit status 137): what the signal alone would have done before, minus
the orphans. Once answered, the run unwinds in order and the watchdog stands down. It
exits when the run does (its pipe closes); it ignores the stop signals itself.
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
import threading
import time

from tamp_wipe.core.interrupt import STOP_SIGNALS, signal_name
from tamp_wipe.core.processes import descendants

GRACE_S = 10.0
"""How long a stop may wait for Python to answer it before the watchdog ends the run [s]."""


class Watchdog:
    """The watchdog process of one run (see the module docstring); a no-op where it cannot work.

    It needs ``os.fork`` and the main thread (``set_wakeup_fd``); elsewhere, or when another
    wakeup fd is set already (an asyncio loop), it does nothing.
    """

    def __init__(self, grace_s: float = GRACE_S, *, who: str = "tamp-wipe") -> None:
        self.pid: int | None = None
        self._fds: list[int] = []
        self._answer_w = -1
        if not hasattr(os, "fork") or threading.current_thread() is not threading.main_thread():
            return
        previous = signal.set_wakeup_fd(-1)
        if previous != -1:  # someone else's (an asyncio loop): leave it
            signal.set_wakeup_fd(previous)
            return
        wake_r, wake_w = os.pipe()
        answer_r, answer_w = os.pipe()
        alive_r, alive_w = os.pipe()
        for fd in (wake_w, answer_w):
            os.set_blocking(fd, False)
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:  # the watchdog
            code = 0
            try:
                for fd in (wake_w, answer_w, alive_w):
                    os.close(fd)
                _watch(parent, wake_r, answer_r, alive_r, grace_s, who)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        for fd in (wake_r, answer_r, alive_r):
            os.close(fd)
        signal.set_wakeup_fd(wake_w, warn_on_full_buffer=False)
        self.pid = pid
        self._fds = [wake_w, answer_w, alive_w]
        self._answer_w = answer_w

    def answer(self) -> None:
        """Tell the watchdog that Python is handling the stop (from the signal handler)."""
        if self._answer_w >= 0:
            with contextlib.suppress(OSError):
                os.write(self._answer_w, b"a")

    def close(self) -> None:
        """Stop the watchdog and collect it (idempotent)."""
        if self.pid is None:
            return
        with contextlib.suppress(ValueError):
            signal.set_wakeup_fd(-1)
        for fd in self._fds:
            with contextlib.suppress(OSError):
                os.close(fd)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(self.pid, 0)
        self.pid, self._fds, self._answer_w = None, [], -1


def _watch(parent: int, wake_r: int, answer_r: int, alive_r: int, grace_s: float, who: str) -> None:
    """The watchdog's loop: wait for a signal, then for its answer, else end ``parent``."""
    for signum in STOP_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    with contextlib.suppress(OSError):  # hold neither the run's stdin nor its stdout
        devnull = os.open(os.devnull, os.O_RDWR)
        os.dup2(devnull, 0)
        os.dup2(devnull, 1)
        os.close(devnull)
    deadline: float | None = None
    first = 0
    answered = False
    while True:
        timeout = None if deadline is None else max(0.0, deadline - time.monotonic())
        ready, _, _ = select.select([wake_r, answer_r, alive_r], [], [], timeout)
        if alive_r in ready:  # the run ended
            return
        if answer_r in ready:
            answered, deadline = bool(os.read(answer_r, 64)) or answered, None
        if wake_r in ready:
            data = os.read(wake_r, 64)
            if data and not answered and deadline is None:
                first = next((b for b in data if b in {int(s) for s in STOP_SIGNALS}), 0)
                if first:
                    deadline = time.monotonic() + grace_s
        if deadline is not None and time.monotonic() >= deadline:
            _end(parent, first, grace_s, who)
            return


def _end(parent: int, signum: int, grace_s: float, who: str) -> None:
    """Kill ``parent``'s descendants (but this process) and ``parent``, after one line on stderr."""
    with contextlib.suppress(OSError):
        os.write(2, f"{who}: {signal_name(signum)} not answered within {grace_s:g} s (busy in native "
                    "code): killed\n".encode())
    me = os.getpid()
    for p in reversed(descendants(parent)):
        if p.pid != me:
            with contextlib.suppress(OSError):
                os.kill(p.pid, signal.SIGKILL)
    with contextlib.suppress(OSError):
        os.kill(parent, signal.SIGKILL)
