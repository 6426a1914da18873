"""The ``tamp-wipe`` command line: one sub-command per module in :mod:`tamp_wipe.commands`.

Exit status: 0 success, 1 task not achieved (also when no grounding of the plan is found:
a :class:`~tamp_wipe.core.errors.RefinementFailed`, one line on stderr), 2 bad input (one
line on stderr, no traceback).
A run stopped by a signal unwinds (temporary folders removed, child processes ended) and
exits 128 + the signal number (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP) with one line on
stderr; if one native call keeps Python from answering the signal for 10 s, the run and
its child processes are killed (137, one line). A closed stdout (``tamp-wipe plan --json
| head -c 10``) ends the run quietly with 141 (128 + SIGPIPE, what a C program reports).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import sys
from collections.abc import Sequence

from tamp_wipe import __version__
from tamp_wipe.core.errors import RefinementFailed, TampWipeError
from tamp_wipe.core.interrupt import MutedStderr, exit_status, signal_name, unwinding
from tamp_wipe.core.processes import ChildReaper
from tamp_wipe.core.watchdog import Watchdog

STDOUT_CLOSED = 141
"""Exit status when stdout is closed before the output is written (128 + SIGPIPE)."""

DESCRIPTION = """Task-and-motion planning for robotic surface wiping, in simulation.

PROBLEM is a PDDL problem file or a shipped problem's name, DOMAIN:NAME ('tamp-wipe
examples' lists them). Exit status: 0 success, 1 task not achieved, 2 bad input (one line
on stderr), 128 + N when stopped by signal N."""
"""What ``tamp-wipe --help`` says first."""

COMMANDS = ("solve", "plan", "paths", "detect", "render", "reach", "scene", "examples", "eval", "config",
            "completion")
"""Sub-command names; each is ``tamp_wipe.commands.<name>`` with ``register(subparsers)``."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print ``prog: error: message`` and exit 2."""
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every sub-command registered."""
    import importlib

    from tamp_wipe.commands._help import finish

    parser = _Parser(prog="tamp-wipe", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"tamp-wipe {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"tamp_wipe.commands.{name}").register(sub)
    finish(parser)  # plain-text help, examples, -v/-q on every command
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit status (see the module docstring).

    SIGTERM and SIGHUP unwind like Ctrl-C (:func:`tamp_wipe.core.interrupt.unwinding`);
    the first of them is passed on to the child processes the run started, and whatever
    the run started is ended before it returns (:class:`~tamp_wipe.core.processes.ChildReaper`).
    A stop that Python cannot answer within 10 s (one long native call) ends the run
    with SIGKILL (:class:`~tamp_wipe.core.watchdog.Watchdog`).
    """
    watchdog = Watchdog()  # first: the reaper leaves alone what exists before it
    try:
        return _main(argv, watchdog)
    finally:
        watchdog.close()


def _main(argv: Sequence[str] | None, watchdog: Watchdog) -> int:
    reaper = ChildReaper()
    muted = MutedStderr()

    def on_signal(signum: int) -> None:
        watchdog.answer()
        reaper.forward(signum)
        muted.mute()  # what libraries print while the run unwinds; the stop says one line

    who = "tamp-wipe"
    with unwinding(on_signal=on_signal) as stop:
        try:
            log = None
            try:
                args = build_parser().parse_args(argv)
                who = f"tamp-wipe {args.command}"
                log = _LogToStderr.attach(who, args)
                status = int(args.func(args))
                sys.stdout.flush()  # a closed pipe shows here, not at exit
            finally:
                stop.shield()  # a signal now is recorded: the clean-up below must finish
                reaper.reap()
                muted.restore()
                if log is not None:
                    log.detach()
        except RefinementFailed as exc:  # the input was fine; the task is not achieved
            status = _say(f"{who}: not achieved: {exc}", 1)
        except TampWipeError as exc:
            status = _say(f"{who}: error: {exc}", 2)
        except KeyboardInterrupt as exc:
            status = _say(f"{who}: interrupted ({signal_name(exit_status(exc) - 128)})", exit_status(exc))
        except BrokenPipeError:
            _to_devnull(sys.stdout)
            status = STDOUT_CLOSED
    return status


class _LogToStderr(logging.Handler):
    """The ``tamp_wipe`` logger's records, one line each on stderr: ``tamp-wipe CMD: level: text``.

    The level follows ``-v``/``-q``: warnings by default, ``-v`` info, ``-vv`` debug, ``-q``
    errors only, ``-qq`` nothing. Written to whatever ``sys.stderr`` is at the time.
    """

    def __init__(self, who: str, level: int) -> None:
        super().__init__(level)
        self._who = who
        self._logger = logging.getLogger("tamp_wipe")
        self._old_level = self._logger.level

    @classmethod
    def attach(cls, who: str, args: argparse.Namespace) -> _LogToStderr:
        """Route the library's log to stderr at the level the flags ask for."""
        from tamp_wipe.commands._help import verbosity

        v = verbosity(args)
        level = {2: logging.DEBUG, 1: logging.INFO, 0: logging.WARNING, -1: logging.ERROR}.get(
            max(-2, min(2, v)), logging.CRITICAL + 1)
        handler = cls(who, level)
        handler._logger.addHandler(handler)
        handler._logger.setLevel(level)
        return handler

    def detach(self) -> None:
        """Stop routing (a later ``main()`` in the same process starts afresh)."""
        self._logger.removeHandler(self)
        self._logger.setLevel(self._old_level)

    def emit(self, record: logging.LogRecord) -> None:
        """Write one line (a closed stderr is ignored)."""
        try:
            text = " ".join(record.getMessage().split())
            print(f"{self._who}: {record.levelname.lower()}: {text}", file=sys.stderr, flush=True)
        except OSError:
            pass
        except Exception:  # noqa: BLE001 - logging's contract: a bad record never raises
            self.handleError(record)


def _say(line: str, status: int) -> int:
    """Print one line on stderr (a closed stderr is ignored) and return ``status``."""
    try:
        print(line, file=sys.stderr, flush=True)
    except OSError:
        _to_devnull(sys.stderr)
    return status


def _to_devnull(stream: object) -> None:
    """Point ``stream``'s file descriptor at /dev/null, so the exit's flush cannot fail.

    Python's documented handling of a closed pipe (``signal`` module, "Note on SIGPIPE").
    """
    with contextlib.suppress(AttributeError, OSError, ValueError):
        fd = stream.fileno()  # type: ignore[attr-defined]
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)


if __name__ == "__main__":
    sys.exit(main())
