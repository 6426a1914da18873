"""Signals as orderly unwinding (tamp_wipe.core.interrupt)."""

from __future__ import annotations

import os
import signal
import sys
import time

import pytest

from tamp_wipe.core.interrupt import Interrupted, MutedStderr, exit_status, unwinding


def _wait(seconds: float) -> None:
    """Run Python code (not one long C call) for ``seconds``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        time.sleep(0.005)


def test_sigterm_unwinds_like_ctrl_c_and_handlers_come_back():
    """SIGTERM raises Interrupted (a KeyboardInterrupt, exit 143); the old handler is restored."""
    before = signal.getsignal(signal.SIGTERM)
    cleaned = []
    with pytest.raises(KeyboardInterrupt) as info, unwinding():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            _wait(2.0)
        finally:
            cleaned.append(True)
    assert isinstance(info.value, Interrupted) and info.value.signum == signal.SIGTERM
    assert exit_status(info.value) == 143 and cleaned == [True]
    assert signal.getsignal(signal.SIGTERM) is before


def test_first_signal_is_forwarded_before_unwinding():
    """on_signal runs once, with the signal number, before the block unwinds."""
    seen = []
    with pytest.raises(Interrupted), unwinding(on_signal=seen.append):
        os.kill(os.getpid(), signal.SIGINT)
        _wait(2.0)
    assert seen == [signal.SIGINT]


def test_a_signal_in_a_destructor_is_not_lost(monkeypatch):
    """A stop landing in __del__ is raised after it, not printed as 'Exception ignored' and dropped."""
    unraisable = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)

    class Dropped:
        def __del__(self) -> None:
            signal.raise_signal(signal.SIGTERM)  # the handler runs here, inside the destructor
            _wait(0.05)

    with pytest.raises(Interrupted), unwinding():
        Dropped()
        _wait(2.0)
    assert unraisable == []


def test_a_swallowed_stop_is_raised_again():
    """A stop caught and dropped (as a C extension's callback does) comes back at the next line."""
    swallowed = []
    with pytest.raises(Interrupted), unwinding():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            _wait(2.0)
        except Interrupted:
            swallowed.append(True)
        _wait(2.0)
    assert swallowed == [True]


def test_a_second_signal_does_not_cut_the_clean_up_short():
    """While the stop unwinds, another signal is ignored: the finally block runs to its end."""
    done = []
    with pytest.raises(Interrupted), unwinding():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            _wait(2.0)
        finally:
            os.kill(os.getpid(), signal.SIGINT)
            _wait(0.8)  # the repeats of the first signal land here too
            done.append(True)
    assert done == [True]


def test_shield_records_a_signal_without_raising():
    """After shield() a signal is only recorded, for the caller to report."""
    with unwinding() as stop:
        stop.shield()
        os.kill(os.getpid(), signal.SIGTERM)
        _wait(0.2)
    assert stop.received == signal.SIGTERM


def test_an_ignored_signal_stays_ignored():
    """A signal ignored on entry (nohup, a background job) is not turned into a stop."""
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        with unwinding() as stop:
            os.kill(os.getpid(), signal.SIGHUP)
            _wait(0.2)
        assert stop.received is None
    finally:
        signal.signal(signal.SIGHUP, old)


def test_muted_stderr_drops_output_and_gives_the_stream_back(capfd):
    """What is written while muted (Python or file descriptor 2) never shows; later output does."""
    muted = MutedStderr()
    muted.mute()
    print("noise", file=sys.stderr)
    os.write(2, b"c-level noise\n")
    muted.restore()
    print("the one line", file=sys.stderr)
    assert capfd.readouterr().err == "the one line\n"
