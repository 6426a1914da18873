"""Child processes: find every descendant of this process and make sure none outlives a run.

A run starts processes of its own (worker pools, Fast Downward's driver and its translator
and search) and some of them in another session (unified-planning starts the planner with
``start_new_session``), where neither Ctrl-C nor ``timeout``'s signal reaches them. A
:class:`ChildReaper` made at the start of a run passes a stop on to every process the run
started (:meth:`~ChildReaper.forward`) and, at the end, terminates whatever is left,
SIGTERM first, SIGKILL after a grace period (:meth:`~ChildReaper.reap`). Processes that
existed before it was made are left alone, and so is multiprocessing's resource tracker,
which ignores SIGTERM and exits by itself when this process does (killing it makes
multiprocessing warn). multiprocessing's fork server is stopped last, after the workers it
forked, so they stay this process's descendants while they are reaped.

The process table is read from ``/proc`` (Linux) or from ``ps`` (other POSIX systems).
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass

GRACE_S = 5.0
"""How long :meth:`ChildReaper.reap` waits after SIGTERM before it sends SIGKILL [s]."""

_HELPERS = (b"multiprocessing.resource_tracker", b"multiprocessing.forkserver")
_TRACKER = _HELPERS[0]


@dataclass(frozen=True, slots=True)
class ProcessInfo:
    """One row of the process table.

    Attributes:
        pid: Process id.
        ppid: Parent's process id.
        pgid: Process group id.
        start: Start time in clock ticks since boot (``/proc``; 0 from ``ps``): with the
            pid it names one process even after the pid is reused.
        zombie: The process has exited and waits for its parent to collect it.
    """

    pid: int
    ppid: int
    pgid: int
    start: int
    zombie: bool


def process_table() -> dict[int, ProcessInfo]:
    """Every process visible to this one, by pid."""
    if os.path.isdir("/proc/self"):
        return _proc_table()
    return _ps_table()


def _proc_table() -> dict[int, ProcessInfo]:
    out: dict[int, ProcessInfo] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as f:
                raw = f.read()
        except OSError:  # gone meanwhile, or not ours to read
            continue
        fields = raw[raw.rfind(b")") + 2 :].split()
        if len(fields) < 20:
            continue
        out[int(entry)] = ProcessInfo(int(entry), int(fields[1]), int(fields[2]), int(fields[19]),
                                      fields[0] in (b"Z", b"X"))
    return out


def _ps_table() -> dict[int, ProcessInfo]:
    try:
        text = subprocess.run(["ps", "-A", "-o", "pid=", "-o", "ppid=", "-o", "pgid=", "-o", "stat="],
                              capture_output=True, text=True, timeout=10, check=False).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    out: dict[int, ProcessInfo] = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 4 and parts[0].isdigit():
            pid = int(parts[0])
            out[pid] = ProcessInfo(pid, int(parts[1]), int(parts[2]), 0, parts[3].startswith("Z"))
    return out


def descendants(root: int | None = None, table: dict[int, ProcessInfo] | None = None) -> list[ProcessInfo]:
    """The live (not zombie) descendants of ``root`` (default: this process), parents first."""
    table = process_table() if table is None else table
    children: dict[int, list[ProcessInfo]] = {}
    for p in table.values():
        children.setdefault(p.ppid, []).append(p)
    out: list[ProcessInfo] = []
    frontier = [os.getpid() if root is None else root]
    while frontier:
        nxt = []
        for pid in frontier:
            for c in children.get(pid, ()):
                if c.pid != pid:
                    if not c.zombie:
                        out.append(c)
                    nxt.append(c.pid)
        frontier = nxt
    return out


def _cmdline(pid: int) -> bytes:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read()
    except OSError:
        return b""


def _kill(pid: int, signum: int, *, group: bool = False) -> None:
    with contextlib.suppress(OSError):  # already gone, or not ours
        (os.killpg if group else os.kill)(pid, signum)


class ChildReaper:
    """Passes a stop on to the processes a run started and, at its end, ends the rest.

    Make one when the run starts: the descendants alive then are not the run's and are
    left alone.
    """

    def __init__(self) -> None:
        self._pid = os.getpid()
        self._pgid = os.getpgid(0)
        self._before = {(p.pid, p.start) for p in descendants()}
        self._seen: dict[int, ProcessInfo] = {}
        self._groups: dict[int, int] = {}  # process group id -> its leader's start time

    def _ours(self) -> tuple[list[ProcessInfo], list[ProcessInfo]]:
        """(the run's live descendants except multiprocessing's helpers, the helpers)."""
        table = process_table()
        work, helpers = [], []
        for p in descendants(self._pid, table):
            if (p.pid, p.start) in self._before:
                continue
            if p.ppid == self._pid and any(h in _cmdline(p.pid) for h in _HELPERS):
                helpers.append(p)
                continue
            work.append(p)
            self._seen[p.pid] = p
            if p.pgid == p.pid and p.pgid != self._pgid:  # a group it leads, e.g. a new session
                self._groups[p.pgid] = p.start
        return work, helpers

    def forward(self, signum: int = signal.SIGTERM) -> None:
        """Send SIGTERM to every process the run started, and to their process groups.

        For a signal handler (:func:`tamp_wipe.core.interrupt.unwinding`'s ``on_signal``):
        children in this process's group got a Ctrl-C already, those in another session did
        not, and none got a SIGTERM sent to this process alone. multiprocessing's helpers are
        spared (see the module's docstring). Any ``signum`` is passed on as SIGTERM.
        """
        work, _ = self._ours()
        for p in work:
            _kill(p.pid, signal.SIGTERM)
        self._signal_groups(signal.SIGTERM)

    def reap(self, grace_s: float = GRACE_S) -> int:
        """End every process the run started: SIGTERM, then SIGKILL after ``grace_s``.

        Processes seen before (by :meth:`forward` or an earlier call) that have left this
        process's tree since (their parent died) are ended too.

        Returns:
            How many processes were still running and had to be signalled.
        """
        work, _ = self._ours()
        listed = {p.pid for p in work}
        strays = self._alive([p for p in self._seen.values() if p.pid not in listed])
        count = len(work) + len(strays)
        if work or strays or self._groups:
            self._end(work + strays, grace_s)
        _, helpers = self._ours()
        if helpers:
            fork_servers = [p for p in helpers if _TRACKER not in _cmdline(p.pid)]
            self._end(fork_servers, grace_s)
        return count

    def _end(self, procs: list[ProcessInfo], grace_s: float) -> None:
        for p in procs:
            _kill(p.pid, signal.SIGTERM)
        self._signal_groups(signal.SIGTERM)
        deadline = time.monotonic() + grace_s
        while time.monotonic() < deadline and self._alive(procs):
            time.sleep(0.05)
        left = self._alive(procs)
        for p in left:
            _kill(p.pid, signal.SIGKILL)
        self._signal_groups(signal.SIGKILL)
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline and self._alive(left):
            time.sleep(0.02)

    def _signal_groups(self, signum: int) -> None:
        """Signal the process groups the run's processes led (members may have outlived the leader).

        A group id is not reused while the group has a member; a group with no member left,
        or whose id now names another process (a different start time), is forgotten.
        """
        table = process_table()
        live = {p.pgid for p in table.values() if not p.zombie}
        for g, start in list(self._groups.items()):
            leader = table.get(g)
            if g not in live or (leader is not None and leader.start != start):
                del self._groups[g]  # gone, or the id is another's now
                continue
            _kill(g, signum, group=True)

    def _alive(self, procs: list[ProcessInfo]) -> list[ProcessInfo]:
        table = process_table()
        return [p for p in procs if (q := table.get(p.pid)) is not None and q.start == p.start
                and not q.zombie]


def flush_std_streams() -> None:
    """Flush Python's stdout and stderr, ignoring a closed pipe (before ``os._exit``)."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
