"""No child process outlives a run (tamp_wipe.core.processes)."""

from __future__ import annotations

import subprocess
import sys
import time

import psutil

from tamp_wipe.core.processes import ChildReaper, descendants

# A child that starts a grandchild in its own session (as unified-planning starts Fast
# Downward), then waits; SIGTERM is ignored by both, so only SIGKILL ends them.
_TREE = """
import signal, subprocess, sys, time
signal.signal(signal.SIGTERM, signal.SIG_IGN)
subprocess.Popen([sys.executable, "-c",
                  "import signal, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); time.sleep(60)"],
                 start_new_session=True)
time.sleep(60)
"""


def _tree(timeout_s: float = 10.0) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", _TREE], start_new_session=True)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and not psutil.Process(proc.pid).children():
        time.sleep(0.02)
    return proc


def _running(p: psutil.Process) -> bool:
    try:
        return p.is_running() and p.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def test_descendants_lists_the_whole_tree():
    """A grandchild in another session is still a descendant."""
    proc = _tree()
    try:
        pids = {p.pid for p in descendants()}
        grandchild = psutil.Process(proc.pid).children()[0].pid
        assert {proc.pid, grandchild} <= pids
    finally:
        for p in psutil.Process(proc.pid).children() + [psutil.Process(proc.pid)]:
            p.kill()
        proc.wait()


def test_reap_ends_what_the_run_started_and_nothing_else():
    """reap() kills a stubborn child and its grandchild in another session; older children stay."""
    older = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        reaper = ChildReaper()
        proc = _tree()
        grandchild = psutil.Process(proc.pid).children()[0]
        assert reaper.reap(grace_s=0.3) >= 2
        proc.wait(timeout=5)
        assert not _running(grandchild)
        assert older.poll() is None
    finally:
        older.kill()
        older.wait()


def test_forward_reaches_a_child_in_another_session():
    """forward() sends SIGTERM to a child Ctrl-C would not reach (its own session)."""
    reaper = ChildReaper()
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"], start_new_session=True)
    try:
        time.sleep(0.2)
        reaper.forward()
        assert proc.wait(timeout=5) == -15
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
