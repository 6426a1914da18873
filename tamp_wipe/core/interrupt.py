"""Signals as orderly unwinding: SIGTERM and SIGHUP stop a run the way Ctrl-C does.

Python turns SIGINT into :class:`KeyboardInterrupt`, so ``with`` blocks and ``finally``
clauses run and temporary folders, simulators and child processes are cleaned up. SIGTERM
(what ``timeout``, ``kill`` and job schedulers send) and SIGHUP (a closed terminal) kill
the process outright by default, leaving all of that behind. Within :func:`unwinding` all
three raise :class:`Interrupted` (a :class:`KeyboardInterrupt`, so every handler of Ctrl-C
handles it too) in the main thread, made dependable:

* ``on_signal(signum)`` runs first, before anything unwinds: the place to pass the stop on
  to child processes that did not get it (another process group, another session), so
  they are gone before the folders they write into are removed;
* the stop is raised until it is seen to unwind. An exception raised by a signal handler
  can be lost: in a destructor (``__del__``, a weakref finalizer) Python prints "Exception
  ignored in ..." and carries on, and a C extension that checks for signals in a callback
  (CasADi does, during IPOPT's iterations) may swallow it and return normally. So the
  handler also traces the main thread: the next line of Python that runs while the stop
  is not being handled (by an ``except``, ``finally`` or ``__exit__`` running because of
  it) raises it again; and the signal is sent again every :data:`REPEAT_S` until then;
* a stop never lands inside clean-up code: in a destructor, a ``__exit__`` or a ``close``
  method it is raised when that returns, so a clean-up on the normal path (a simulator's
  ``close`` disconnecting, then deleting its folder) is never cut half way;
* other signals while the run unwinds are ignored, so a second Ctrl-C or a ``timeout``
  followed by the shell's own SIGTERM cannot abort a clean-up half way (SIGKILL still
  stops the process); :meth:`Unwinding.shield` ends all raising for the last clean-up.

Exit status by convention: 128 + the signal number (130 SIGINT, 143 SIGTERM, 129 SIGHUP),
see :func:`exit_status`. :class:`MutedStderr` keeps what libraries print while a stopped
run unwinds off stderr, so a stop says one line.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import tempfile
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import IO, Any

STOP_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
"""The signals :func:`unwinding` turns into :class:`Interrupted`."""

REPEAT_S = 0.3
"""Period at which a received stop signal is sent again until it unwinds [s]."""


class Interrupted(KeyboardInterrupt):
    """The run was stopped by a signal; raised in the main thread by :func:`unwinding`.

    Attributes:
        signum: The signal number (``signal.SIGTERM``, ...).
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal_name(signum))
        self.signum = int(signum)


def signal_name(signum: int) -> str:
    """``SIGTERM`` for 15 (the number as text for an unknown one)."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return str(signum)


def exit_status(exc: BaseException) -> int:
    """128 + the signal number for :class:`Interrupted`, 130 for any other KeyboardInterrupt."""
    return 128 + (exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT))


class Unwinding:
    """The state of :func:`unwinding`: the first signal received, if any.

    Attributes:
        received: The first signal number received, or None.
    """

    def __init__(self, on_signal: Callable[[int], object] | None) -> None:
        self.received: int | None = None
        self._on_signal = on_signal
        self._raise = True
        self._stop_repeating = threading.Event()
        self._repeater: threading.Thread | None = None
        self._armed: tuple[Any, list[tuple[FrameType, Any]]] | None = None
        self._stop = Interrupted(signal.SIGINT)
        self._forwarding = False

    def shield(self) -> None:
        """From now on signals are only recorded (the first in ``received``), never raised.

        For the last clean-up of a run, which must not be cut short: the caller checks
        ``received`` when it is done.
        """
        self._raise = False
        self._stop_repeating.set()
        if threading.current_thread() is threading.main_thread():
            self._disarm()

    def close(self) -> None:
        """Stop sending the signal again (idempotent); :func:`unwinding` calls it on exit."""
        self.shield()
        if self._repeater is not None and self._repeater is not threading.current_thread():
            self._repeater.join()

    def handler(self, signum: int, frame: FrameType | None) -> None:
        """The signal handler: on the first signal forward it, then raise until it unwinds."""
        if self._forwarding:  # a signal while this handler passes the first one on
            return
        if self.received is None:
            self.received = signum
            if self._raise:
                self._repeat(signum)
            if self._on_signal is not None:
                self._forwarding = True
                try:
                    self._on_signal(signum)
                except Exception:  # noqa: S110 - forwarding is best effort; the stop still unwinds
                    pass
                finally:
                    self._forwarding = False
        if not self._raise or _unwinding_now():
            return
        in_cleanup = _in_cleanup(frame)
        stop = self._stop = Interrupted(self.received)
        self._arm(frame)  # last: from here on, any Python code that runs is traced
        if not in_cleanup:
            raise stop

    def _arm(self, frame: FrameType | None) -> None:
        """Trace the main thread until the stop is seen unwinding (or raise it at the next line).

        If the exception the handler raises is swallowed (by a C extension's callback, by a
        destructor), or not raised (in clean-up code), the next line of Python code that runs
        outside clean-up code raises it; if it propagates, the first ``finally`` or ``except``
        it runs disarms the trace.
        """
        if self._armed is None:
            self._armed = (sys.gettrace(), [])
        frames = self._armed[1]
        while frame is not None:
            if frame.f_trace is not self._trace:
                frames.append((frame, frame.f_trace))
                frame.f_trace = self._trace
            frame = frame.f_back
        sys.settrace(self._trace)

    def _disarm(self) -> None:
        if self._armed is None:
            return
        previous, frames = self._armed
        self._armed = None
        for frame, trace in frames:
            frame.f_trace = trace
        sys.settrace(previous)

    def _trace(self, frame: FrameType, event: str, arg: object) -> Any:
        """The trace function of :meth:`_arm`."""
        if self._armed is None:
            return None
        if frame.f_code.co_filename == __file__:  # this handler, on its way out
            return self._trace
        if not self._raise or _unwinding_now():
            self._disarm()
            return None
        if _in_cleanup(frame):
            return self._trace
        self._disarm()
        raise self._stop

    def _repeat(self, signum: int) -> None:
        def run() -> None:
            pid = os.getpid()
            while not self._stop_repeating.wait(REPEAT_S):
                with contextlib.suppress(OSError):
                    os.kill(pid, signum)

        self._repeater = threading.Thread(target=run, name="tamp-wipe-stop", daemon=True)
        self._repeater.start()


@contextlib.contextmanager
def unwinding(on_signal: Callable[[int], object] | None = None) -> Iterator[Unwinding]:
    """Within the block, SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted`.

    Signals that were ignored when the block was entered (``nohup``, a shell's background
    job) stay ignored. Outside the main thread, where Python cannot set handlers, the block
    changes nothing. The previous handlers are restored on exit.

    Args:
        on_signal: Called with the signal number when the first signal arrives, before
            anything unwinds (e.g. to pass it on to child processes).

    Yields:
        The :class:`Unwinding` state (``received``, ``shield()``).
    """
    state = Unwinding(on_signal)
    previous = _install(state.handler)
    try:
        yield state
    finally:
        state.close()
        for signum, old in previous.items():
            signal.signal(signum, old)


def _install(handler: Callable[[int, FrameType | None], Any]) -> dict[int, Any]:
    """Set ``handler`` for every stop signal not ignored; return the previous handlers."""
    previous: dict[int, Any] = {}
    if threading.current_thread() is not threading.main_thread():
        return previous
    for signum in STOP_SIGNALS:
        old = signal.getsignal(signum)
        if old is signal.SIG_IGN:
            continue
        signal.signal(signum, handler)
        previous[signum] = old
    return previous


CLEANUP_FUNCTIONS = frozenset({"__del__", "__exit__", "__aexit__", "close"})
"""Names of functions a stop is never raised in (it is raised when they return)."""

_deferring = 0
"""Depth of :class:`deferred` blocks in the main thread."""


class deferred:
    """A block a stop is not raised in (it is raised when the block ends).

    For the few lines that create a resource and take ownership of it (a temporary file and
    the variable that will delete it): a stop between the two would leave it behind. Keep
    the block short; a stop still ends the run as soon as it is left.
    """

    def __enter__(self) -> None:
        global _deferring
        _deferring += 1

    def __exit__(self, *exc: object) -> None:
        global _deferring
        _deferring -= 1


def _in_cleanup(frame: FrameType | None) -> bool:
    """Whether ``frame`` runs in clean-up code or a block a stop must not cut.

    A destructor, a weakref callback or finalizer, a ``__exit__`` or a ``close``; :mod:`tempfile`
    (between making a temporary file or folder and returning it); a :class:`deferred` block.
    """
    if _deferring > 0:
        return True
    depth = 0
    while frame is not None and depth < 500:
        code = frame.f_code
        if code.co_name in CLEANUP_FUNCTIONS or code.co_filename == tempfile.__file__:
            return True
        if code.co_filename.endswith(("weakref.py", "_weakrefset.py")):  # finalizers, weakref callbacks
            return True
        frame, depth = frame.f_back, depth + 1
    return False


def _unwinding_now() -> bool:
    """Whether the exception being handled (in an except, finally or __exit__) comes from an interrupt."""
    exc: BaseException | None = sys.exc_info()[1]
    for _ in range(50):
        if exc is None:
            return False
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


class MutedStderr:
    """Sends stderr (Python's ``sys.stderr`` and file descriptor 2) to /dev/null until restored.

    What libraries print while a stopped run unwinds (CasADi's "KeyboardInterruptException"
    warning, a worker's last words) is noise: the process that was stopped says one line.
    """

    def __init__(self) -> None:
        self._stream: IO[str] | None = None
        self._fd: int | None = None

    def mute(self) -> None:
        """Mute stderr (idempotent)."""
        if self._stream is not None:
            return
        self._stream = sys.stderr
        with contextlib.suppress(Exception):
            self._stream.flush()
        sys.stderr = open(os.devnull, "w", encoding="utf-8")  # noqa: SIM115 - closed in restore()
        with contextlib.suppress(OSError):  # no descriptor 2 (a daemon): nothing to mute
            self._fd = os.dup(2)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 2)
            os.close(devnull)

    def restore(self) -> None:
        """Give stderr back (idempotent)."""
        if self._stream is None:
            return
        muted, sys.stderr = sys.stderr, self._stream
        muted.close()
        if self._fd is not None:
            os.dup2(self._fd, 2)
            os.close(self._fd)
        self._stream, self._fd = None, None
