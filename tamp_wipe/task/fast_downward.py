"""Run Fast Downward (shipped by ``up-fast-downward``) on a task: translate, then search.

The two components run as child processes of ours, in our process group (so a Ctrl-C at
the terminal reaches them too) and in a private temporary directory (the translator
writes ``output.sas`` into its working directory); whatever ends the call, a ``finally``
kills a component still running and the directory is removed. Fast Downward's driver is
not used: it would start the components as its own children, which a kill of the driver
leaves running.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

from tamp_wipe.core.errors import TampWipeError


class TaskPlanFailed(TampWipeError):
    """Fast Downward found no plan (the goal is unreachable symbolically) or failed."""


MEMORY_LIMIT_BYTES = 4 * 1024**3
"""Address-space limit of each component [bytes]: a task too large to ground fails cleanly."""

TIME_LIMIT_S = 600.0
"""Default wall-time limit of translation and search together [s]."""


class Engine(NamedTuple):
    """A Fast Downward search configuration.

    Attributes:
        name: What reports call it.
        search: The search component's options.
        optimal: Whether its plans are optimal (A* with an admissible heuristic).
    """

    name: str
    search: tuple[str, ...]
    optimal: bool


OPTIMAL = Engine("fast-downward-opt", ("--search", "astar(lmcut())"), True)
"""A* with LM-cut: optimal plans (what unified-planning's ``fast-downward-opt`` runs)."""


@lru_cache(maxsize=1)
def _fd_dir() -> Path:
    """The ``downward`` folder of ``up-fast-downward``, found without importing the package.

    Importing it would import unified-planning: about 3 s.

    Raises:
        TaskPlanFailed: up-fast-downward is not installed.
    """
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise TaskPlanFailed("Fast Downward is not installed (pip install up-fast-downward)")
    return Path(next(iter(spec.submodule_search_locations))).resolve() / "downward"


def _build_dir() -> Path:
    """Fast Downward's build: the search binary and the translator package."""
    return _fd_dir() / "builds" / "release" / "bin"


@lru_cache(maxsize=1)
def _aliases() -> dict[str, list[str]]:
    """Fast Downward's driver aliases, from the installed driver (loaded under a private name)."""
    name = "_tamp_wipe_fd_driver"
    if name not in sys.modules:
        folder = _fd_dir() / "driver"
        spec = importlib.util.spec_from_file_location(
            name, folder / "__init__.py", submodule_search_locations=[str(folder)])
        if spec is None or spec.loader is None:
            raise TaskPlanFailed(f"cannot load Fast Downward's driver from {folder}")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    aliases: dict[str, list[str]] = importlib.import_module(f"{name}.aliases").ALIASES
    return aliases


def lama() -> Engine:
    """LAMA's first iteration (Fast Downward's ``lama-first`` alias): fast, satisficing."""
    return Engine("fast-downward lama-first", tuple(_aliases()["lama-first"]), False)


SEARCH_STATUS = {
    20: "the translator ran out of memory",
    21: "the translator ran out of time",
    10: "the translator proved the task unsolvable",
    11: "unsolvable (the search space holds no plan)",
    12: "no plan found (the search is incomplete)",
    22: "the search ran out of memory",
    23: "the search ran out of time",
    24: "the search ran out of memory and time",
}
"""Fast Downward's exit codes for a run without a plan."""


def _limit_memory(limit_bytes: int | None) -> Callable[[], None] | None:
    """A ``preexec_fn`` that caps the child's address space (POSIX), or None."""
    if limit_bytes is None:
        return None
    try:
        import resource
    except ImportError:  # not POSIX
        return None

    def cap() -> None:  # the soft limit only, never above an inherited hard limit
        _, hard = resource.getrlimit(resource.RLIMIT_AS)
        soft = limit_bytes if hard == resource.RLIM_INFINITY else min(limit_bytes, hard)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))

    return cap


def _run(cmd: list[str], cwd: Path, log: Path, stdin: Path | None, env: dict[str, str] | None,
         deadline: float | None, memory_bytes: int | None) -> int:
    """Run one component to its end and return its exit code; kill it on any way out."""
    source = stdin if stdin is not None else Path(os.devnull)
    with open(log, "w", encoding="utf-8") as out, open(source, "rb") as inp:
        proc: subprocess.Popen[bytes] | None = None
        try:
            proc = subprocess.Popen(cmd, cwd=cwd, stdin=inp, stdout=out, stderr=subprocess.STDOUT, env=env,
                                    preexec_fn=_limit_memory(memory_bytes))  # noqa: PLW1509
            timeout = None if deadline is None else max(0.0, deadline - time.monotonic())
            return proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise TaskPlanFailed("Fast Downward ran out of its time limit",
                                 info={"status": "TIMEOUT"}) from None
        finally:
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()


def _tail(path: Path, n: int = 400) -> str:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return ""
    return " ".join(text[-n:].split())


def solve(
    domain_pddl: str,
    problem_pddl: str,
    engine: Engine,
    *,
    time_limit_s: float | None = TIME_LIMIT_S,
    memory_limit_bytes: int | None = MEMORY_LIMIT_BYTES,
) -> tuple[tuple[str, ...], ...]:
    """Plan with Fast Downward.

    Args:
        domain_pddl: The domain as Fast Downward reads it (no numeric fluents but costs).
        problem_pddl: The problem.
        engine: The search configuration.
        time_limit_s: Wall-time limit of translation and search together [s] (None: none).
        memory_limit_bytes: Address-space limit of each component [bytes] (None: none).

    Returns:
        The plan: ground actions as (name, arg, ...), lower-case.

    Raises:
        TaskPlanFailed: No plan (``info["status"]`` says why) or a component failed.
    """
    deadline = None if time_limit_s is None else time.monotonic() + time_limit_s
    build = _build_dir()
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{build}{os.pathsep}{env['PYTHONPATH']}" if env.get("PYTHONPATH") else str(build)
    with tempfile.TemporaryDirectory(prefix="tamp_wipe_fd_") as tmp_name:
        tmp = Path(tmp_name)
        (tmp / "domain.pddl").write_text(domain_pddl, encoding="utf-8")
        (tmp / "problem.pddl").write_text(problem_pddl, encoding="utf-8")
        code = _run([sys.executable, "-m", "fast_downward.translate", "domain.pddl", "problem.pddl",
                     "--sas-file", "output.sas"], tmp, tmp / "translate.log", None, env, deadline,
                    memory_limit_bytes)
        if code != 0:
            status = SEARCH_STATUS.get(code, f"the translator failed (exit {code})")
            raise TaskPlanFailed(f"{status}: {_tail(tmp / 'translate.log')}",
                                 info={"status": "UNSOLVABLE" if code == 10 else "ERROR"})
        binary = build / "downward"
        cmd = [str(binary), *engine.search, "--internal-plan-file", "sas_plan"]
        code = _run(cmd, tmp, tmp / "search.log", tmp / "output.sas", None, deadline, memory_limit_bytes)
        plan_file = tmp / "sas_plan"
        if code != 0 or not plan_file.exists():
            status = SEARCH_STATUS.get(code, f"the search failed (exit {code})")
            kind = "UNSOLVABLE" if code in (10, 11) else "UNSOLVED" if code == 12 else "ERROR"
            raise TaskPlanFailed(status, info={"status": kind, "exit_code": code})
        lines = plan_file.read_text(encoding="utf-8").splitlines()
    return tuple(
        tuple(line.strip().strip("()").split())
        for line in lines
        if line.strip() and not line.lstrip().startswith(";")
    )
