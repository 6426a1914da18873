"""A stop Python cannot answer ends the run anyway (tamp_wipe.core.watchdog)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(not hasattr(signal, "set_wakeup_fd") or sys.platform == "win32",
                                reason="POSIX only")

# Busy in one native call that holds the GIL (sum over a range runs in C without ever
# returning to the interpreter), or in Python code, when the signal comes.
_RUN = """
import os, signal, sys, time
from tamp_wipe.core.interrupt import unwinding
from tamp_wipe.core.watchdog import Watchdog
watchdog = Watchdog(grace_s=1.0)
child = os.fork()
if child == 0:  # a child of the run, which the watchdog must not leave behind
    time.sleep(120)
    os._exit(0)
print(child, flush=True)
try:
    with unwinding(on_signal=lambda s: watchdog.answer()):
        if sys.argv[1] == "native":
            sum(range(10**12))
        else:
            while True:
                time.sleep(0.01)
except KeyboardInterrupt:
    os.kill(child, signal.SIGKILL)
    sys.exit(143)
finally:
    watchdog.close()
"""


def _run_and_stop(mode: str) -> tuple[int, str, int, float]:
    proc = subprocess.Popen([sys.executable, "-c", _RUN, mode], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    child = int(proc.stdout.readline())
    time.sleep(0.3)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    return proc.returncode, err, child, time.monotonic() - t0


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] in ("Z", "X")
    except OSError:
        return True


def test_a_stop_stuck_behind_native_code_is_killed_with_its_children():
    """SIGTERM during a long native call: killed after the grace period, one line, no orphan."""
    code, err, child, took = _run_and_stop("native")
    assert code == -signal.SIGKILL
    assert err.strip().splitlines() == [err.strip()] and "not answered" in err
    assert took < 10
    time.sleep(0.2)
    assert _gone(child)


def test_an_answered_stop_is_left_to_unwind():
    """SIGTERM while Python runs: the handler answers, the run unwinds and exits by itself."""
    code, err, child, _ = _run_and_stop("python")
    assert code == 143 and err == ""
    time.sleep(0.2)
    assert _gone(child)
