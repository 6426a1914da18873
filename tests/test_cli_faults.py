"""Faults at the CLI's edges: odd files, closed pipes, signals, outputs that must not clobber.

Each test runs ``tamp-wipe`` as a subprocess where the behaviour belongs to the process
(exit status, stderr being one line, signals, pipes, hangs). Signal tests give the run a
private TMPDIR and a marker in its environment, then check that no process carrying the
marker survives and that TMPDIR is empty.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import psutil
import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.cli import STDOUT_CLOSED, main
from tamp_wipe.commands._common import atomic_output
from tamp_wipe.core.errors import InvalidArgument

PROBLEMS = DOMAINS_DIR / "wipe" / "problems"
ONE_DIRT = PROBLEMS / "one_dirt.pddl"
FIVE_DIRT = PROBLEMS / "fig3_five_dirt.pddl"
CLI = [sys.executable, "-m", "tamp_wipe.cli"]


def run_cli(*args: str | Path, timeout: float = 120, env: dict[str, str] | None = None,
            limit_memory: bool = False) -> subprocess.CompletedProcess[str]:
    def limit() -> None:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))

    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=env, preexec_fn=limit if limit_memory else None, check=False)


def assert_one_line_error(r: subprocess.CompletedProcess[str], *words: str) -> None:
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for w in words:
        assert w in lines[0], lines[0]


# ---------------------------------------------------------------- odd input files


def test_a_device_as_problem_is_refused_without_reading_it():
    """/dev/zero is refused in one line (it used to be read until memory ran out)."""
    r = run_cli("plan", "/dev/zero", timeout=60, limit_memory=True)
    assert_one_line_error(r, "/dev/zero")


@pytest.mark.parametrize("role", ["problem", "domain"])
def test_a_fifo_is_refused_not_waited_on(tmp_path, role):
    """A FIFO as problem or --domain exits 2 at once (opening it used to block forever)."""
    fifo = tmp_path / "pipe.pddl"
    os.mkfifo(fifo)
    args = ["plan", fifo] if role == "problem" else ["plan", ONE_DIRT, "--domain", fifo]
    r = run_cli(*args, timeout=30)
    assert_one_line_error(r, str(fifo))


# ---------------------------------------------------------------- outputs


def test_render_onto_a_folder_is_refused(tmp_path):
    """`render -o` naming an existing folder exits 2 in one line; the folder is untouched."""
    folder = tmp_path / "top.png"
    folder.mkdir()
    r = run_cli("render", ONE_DIRT, "-o", folder)
    assert_one_line_error(r, "folder")
    assert folder.is_dir() and not any(folder.iterdir())


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc (a folder no file can be made in)")
def test_an_unwritable_output_folder_is_refused_before_any_work():
    """An output in a folder no file can be created in exits 2 in one line, not a traceback."""
    r = run_cli("render", ONE_DIRT, "-o", "/proc/top.png")
    assert_one_line_error(r, "/proc")


def test_detect_never_overwrites_its_domain(tmp_path):
    """`detect --out` naming the --domain file is refused; the domain is intact."""
    domain = tmp_path / "domain.png"
    shutil.copy(DOMAINS_DIR / "wipe" / "domain.pddl", domain)
    before = domain.read_bytes()
    r = run_cli("detect", ONE_DIRT, "--domain", domain, "--out", domain)
    assert_one_line_error(r, "input")
    assert domain.read_bytes() == before


def test_record_never_overwrites_the_problem_through_a_hard_link(tmp_path):
    """`solve --record` onto a hard link of the problem is refused before the run starts."""
    problem = tmp_path / "p.pddl"
    shutil.copy(ONE_DIRT, problem)
    link = tmp_path / "p.gif"
    os.link(problem, link)
    r = run_cli("solve", problem, "--oracle", "--record", link, timeout=60)
    assert_one_line_error(r, "input")
    assert problem.read_bytes() == ONE_DIRT.read_bytes()


def test_atomic_output_never_clobbers_a_file_made_meanwhile(tmp_path):
    """Without overwrite, a target another run created meanwhile is kept and the write refused."""
    out = tmp_path / "scene.pddl"
    with pytest.raises(InvalidArgument, match="exists"), atomic_output(out, overwrite=False) as tmp:
        tmp.write_text("ours")
        out.write_text("theirs")  # a concurrent run got there first
    assert out.read_text() == "theirs"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.pddl"]


def test_concurrent_scene_writers_leave_one_whole_file(tmp_path):
    """Two `scene random -o F` at once: one writes F, the other is refused; F is a whole problem."""
    out = tmp_path / "scene.pddl"
    procs = [subprocess.Popen([*CLI, "scene", "random", "--dirt", "40", "--seed", str(s), "-o", str(out)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for s in (1, 2)]
    codes = sorted(p.wait(timeout=60) for p in procs)
    assert codes == [0, 2]
    text = out.read_text()
    assert text.startswith("(define") and text.rstrip().endswith(")")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.pddl"]


def test_seed_out_of_range_is_an_argument_error(capsys):
    """A negative seed is a usage error (exit 2, one line), not a numpy traceback."""
    with pytest.raises(SystemExit) as e:
        main(["scene", "random", "--seed", "-1"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "seed" in err[0]


def test_a_trial_count_past_the_bound_is_refused_before_any_work(tmp_path, capsys):
    """--trials 10^9 would build a billion trial specs: one line, exit 2, no output folder."""
    out = tmp_path / "run"
    code = main(["eval", "scaling", "--trials", "1000000000", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--trials" in err[0]
    assert not out.exists()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the X display check is Linux's")
def test_gui_without_a_display_is_one_line():
    """`solve --gui` with no display exits 2 with a reason (pybullet used to end the process: 1)."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = run_cli("solve", ONE_DIRT, "--oracle", "--gui", env=env, timeout=60)
    assert_one_line_error(r, "DISPLAY")


# ---------------------------------------------------------------- closed stdout


@pytest.mark.parametrize("args", [
    ["plan", FIVE_DIRT, "--json", "--no-motion-planning"],
    ["paths", FIVE_DIRT, "-f", "ordered", "--json"],
    ["render", ONE_DIRT, "-o", "{tmp}/top.png", "--json"],
    pytest.param(["solve", ONE_DIRT, "--oracle", "--json", "--no-motion-planning"], marks=pytest.mark.slow),
], ids=["plan", "paths", "render", "solve"])
def test_a_closed_stdout_ends_quietly(tmp_path, args):
    """`... --json | head -c 0`: exit 141, nothing on stderr (it used to be a BrokenPipeError)."""
    argv = [str(a).replace("{tmp}", str(tmp_path)) for a in args]
    proc = subprocess.Popen([*CLI, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before anything is written
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == STDOUT_CLOSED
    assert err == ""


# ---------------------------------------------------------------- signals


@dataclass
class Stopped:
    """What a signalled run left: exit status (-1: not done 60 s later), stderr, survivors, temp files."""

    returncode: int
    stderr: str
    signalled: bool
    survivors: list[str]
    temp_left: list[str]


Moment = Callable[[psutil.Process, float], bool]
"""``moment(process, seconds since start)``: True when the signal is to be sent."""


def after(seconds: float) -> Moment:
    return lambda _p, t: t >= seconds


def _workers(p: psutil.Process) -> list[psutil.Process]:
    """The run's live descendants but its watchdog (a fork of it: the same command line)."""
    own = p.cmdline()
    return [c for c in p.children(recursive=True)
            if c.status() != psutil.STATUS_ZOMBIE and not (c.ppid() == p.pid and c.cmdline() == own)]


def with_children(min_children: int = 1, plus_s: float = 0.0) -> Moment:
    """Once the run has ``min_children`` descendants (its watchdog aside), ``plus_s`` later."""
    first: list[float] = []

    def moment(p: psutil.Process, t: float) -> bool:
        if not first:
            try:
                if len(_workers(p)) >= min_children:
                    first.append(t)
            except psutil.Error:
                return False
        return bool(first) and t >= first[0] + plus_s

    return moment


def after_children(plus_s: float = 0.5) -> Moment:
    """``plus_s`` after the run's child processes (Fast Downward) are gone again."""
    state: dict[str, float] = {}

    def moment(p: psutil.Process, t: float) -> bool:
        try:
            n = len(_workers(p))
        except psutil.Error:
            return False
        if n and "seen" not in state:
            state["seen"] = t
        if "seen" in state and not n and "gone" not in state:
            state["gone"] = t
        return "gone" in state and t >= state["gone"] + plus_s

    return moment


def stop_run(argv: Sequence[str | Path], moment: Moment, sig: int, tmp_path: Path, *,
             group: bool = False, timeout: float = 300) -> Stopped:
    """Start ``tamp-wipe argv``, send ``sig`` at ``moment`` (to its process group if ``group``)."""
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    marker = uuid.uuid4().hex
    env = dict(os.environ, TMPDIR=str(tmpdir), TAMP_WIPE_TEST_RUN=marker)
    proc = subprocess.Popen([*CLI, *map(str, argv)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, env=env, start_new_session=True)
    ps = psutil.Process(proc.pid)
    t0 = time.monotonic()
    signalled = False
    while proc.poll() is None and time.monotonic() - t0 < timeout:
        if moment(ps, time.monotonic() - t0):
            (os.killpg if group else os.kill)(proc.pid, sig)
            signalled = True
            break
        time.sleep(0.05)
    hung = False
    try:
        _, err = proc.communicate(timeout=60)  # until every holder of its stderr is gone
    except subprocess.TimeoutExpired:
        hung, err = True, ""
    survivors = _marked(marker, grace_s=5.0)
    names = [" ".join(p.cmdline())[:120] for p in survivors]
    with contextlib.suppress(OSError):
        os.killpg(proc.pid, signal.SIGKILL)  # the group outlives its leader while members remain
    for p in survivors:  # do not leave them to the next test
        with contextlib.suppress(psutil.Error):
            p.kill()
    if hung:
        proc.communicate(timeout=30)
    left = sorted(str(p.relative_to(tmpdir)) for p in tmpdir.iterdir())
    return Stopped(-1 if hung else proc.returncode, err, signalled, names, left)


def _marked(marker: str, grace_s: float) -> list[psutil.Process]:
    """Live processes whose environment carries ``marker``, after up to ``grace_s`` to exit."""
    end = time.monotonic() + grace_s
    while True:
        found = []
        for p in psutil.process_iter():
            try:
                if p.status() != psutil.STATUS_ZOMBIE and p.environ().get("TAMP_WIPE_TEST_RUN") == marker:
                    found.append(p)
            except psutil.Error:
                continue
        if not found or time.monotonic() > end:
            return found
        time.sleep(0.1)


def assert_clean_stop(s: Stopped, sig: int) -> None:
    assert not s.survivors, s.survivors
    assert not s.temp_left, s.temp_left
    if not s.signalled:  # finished before the moment came: nothing to stop
        return
    assert "Traceback" not in s.stderr, s.stderr
    if s.returncode in (0, 1):  # the signal came as the run ended: it may say nothing
        assert len(s.stderr.strip().splitlines()) <= 1, s.stderr
        return
    assert s.returncode == 128 + sig, s.stderr
    lines = s.stderr.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0], s.stderr


@pytest.fixture(scope="module")
def crowded_problem(tmp_path_factory) -> Path:
    """300 small table dirt: Fast Downward runs for a while, refinement much longer."""
    path = tmp_path_factory.mktemp("problems") / "crowded.pddl"
    assert main(["scene", "random", "--dirt", "300", "--seed", "1", "--radius-min", "0.002",
                 "--radius-max", "0.003", "-o", str(path)]) == 0
    return path


def test_sigterm_while_fast_downward_runs_leaves_nothing(tmp_path, crowded_problem):
    """SIGTERM to `plan` (what `timeout` sends) while the planner runs: 143, no orphan, no temp folder."""
    s = stop_run(["plan", crowded_problem, "--json"], with_children(), signal.SIGTERM, tmp_path)
    assert s.signalled
    assert_clean_stop(s, signal.SIGTERM)


PLAN_MOMENTS = {"start": after(0.7), "planner": with_children(plus_s=0.3), "refinement": after_children(1.0)}


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["TERM", "INT"])
@pytest.mark.parametrize("when", list(PLAN_MOMENTS), ids=list(PLAN_MOMENTS))
def test_plan_stopped_at_any_moment_leaves_nothing(tmp_path, crowded_problem, when, sig):
    """`plan` stopped while starting, planning or refining: no child, no temp folder, one line."""
    s = stop_run(["plan", crowded_problem, "--json"], PLAN_MOMENTS[when], sig, tmp_path,
                 group=sig == signal.SIGINT)
    assert_clean_stop(s, sig)


@pytest.mark.slow
@pytest.mark.parametrize(("when", "sig"), [
    (after(1.0), signal.SIGTERM), (with_children(), signal.SIGTERM), (after_children(1.0), signal.SIGINT),
    (after(12.0), signal.SIGTERM), (after(20.0), signal.SIGINT),
], ids=["start", "planner", "refinement", "simulation", "simulation-INT"])
def test_solve_stopped_at_any_moment_leaves_nothing(tmp_path, when, sig):
    """`solve --oracle` stopped at any stage: no child, no temp folder (textures, planner), one line."""
    s = stop_run(["solve", FIVE_DIRT, "--oracle", "--json"], when, sig, tmp_path, group=sig == signal.SIGINT)
    assert_clean_stop(s, sig)


@pytest.mark.slow
@pytest.mark.parametrize(("workers", "when", "sig", "group"), [
    (2, with_children(3), signal.SIGTERM, False),
    (2, with_children(3, plus_s=4.0), signal.SIGTERM, False),
    (2, with_children(3, plus_s=8.0), signal.SIGINT, True),
    (2, with_children(3, plus_s=6.0), signal.SIGTERM, True),
    (1, after(8.0), signal.SIGTERM, False),
], ids=["pool-starting", "pool-TERM", "pool-INT-group", "pool-TERM-group", "inline"])
def test_eval_stopped_at_any_moment_leaves_nothing(tmp_path, workers, when, sig, group):
    """`eval e2e` stopped while its workers run trials: workers gone, no temp folder, one line."""
    out = tmp_path / "out"
    s = stop_run(["eval", "e2e", "--trials", "6", "--workers", str(workers), "--oracle", "--dirt", "3",
                  "--plates", "0-1", "--out", out, "--no-progress"], when, sig, tmp_path, group=group)
    assert_clean_stop(s, sig)


@pytest.mark.slow
def test_an_interrupted_recording_keeps_the_earlier_file(tmp_path):
    """`solve --record` stopped mid-run leaves the earlier recording as it was and no partial file."""
    gif = tmp_path / "run.gif"
    gif.write_bytes(b"an earlier recording")

    def recording(_p: psutil.Process, _t: float) -> bool:  # frames are being written
        return any(f.stat().st_size > 10_000 for f in tmp_path.glob(".run.*.gif"))

    s = stop_run(["solve", ONE_DIRT, "--oracle", "--record", gif], recording, signal.SIGTERM, tmp_path)
    assert s.signalled and s.returncode == 143, s.stderr
    assert gif.read_bytes() == b"an earlier recording"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.gif", "tmpdir"]
