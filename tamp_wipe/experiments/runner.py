"""Run an experiment's trials: inline, in local worker processes, or as Ray tasks.

A trial is an independent task given by a :class:`~tamp_wipe.experiments.base.TrialSpec`
(experiment name, index, seed, parameters); :func:`run_trial` looks the experiment up in
the registry and runs it, so the same function runs in this process, in a
``ProcessPoolExecutor`` worker (forkserver or spawn context, each worker with its own
pybullet) or in a Ray worker. Results come back in spec
order whatever the executor, so a seeded run gives the same table with any worker count.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument, TampWipeError
from tamp_wipe.experiments.base import TrialResult, TrialSpec
from tamp_wipe.experiments.registry import get_experiment

EXECUTORS = ("local", "ray")
"""Backends of :func:`run_specs`."""

_SINGLE_THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
"""BLAS/OpenMP thread counts pinned to 1 in worker processes (one trial per core)."""


class ExecutorUnavailable(TampWipeError):
    """The requested executor cannot run here (e.g. Ray is not installed)."""


class WorkerDied(TampWipeError):
    """A worker process ended abruptly (a crash in native code, out of memory)."""


Progress = Callable[[int, int], None]
"""``progress(done, total)``, called after every finished trial."""


def derive_seed(seed: int, *keys: int) -> int:
    """A 31-bit seed from the run seed and integer keys (trial index, dirt count, ...).

    Independent of the order in which trials run, so any worker count gives the same seeds.
    """
    state = np.random.SeedSequence([int(seed) & 0xFFFFFFFF, *(int(k) for k in keys)]).generate_state(1)
    return int(state[0] >> 1)


def run_trial(spec: TrialSpec) -> TrialResult:
    """Run one trial of its experiment (the task every executor runs).

    Raises:
        UnknownExperiment: ``spec.experiment`` is not registered.
    """
    exp = get_experiment(spec.experiment)
    t0 = time.perf_counter()
    rows, extra = exp.trial(spec)
    return TrialResult(spec.index, tuple(dict(r) for r in rows), dict(extra), time.perf_counter() - t0)


def run_specs(
    specs: Sequence[TrialSpec],
    *,
    workers: int = 1,
    executor: str = "local",
    progress: Progress | None = None,
) -> list[TrialResult]:
    """Run every trial and return the results in spec order.

    Args:
        specs: The trials.
        workers: Parallel workers; 1 runs inline with ``local``.
        executor: ``local`` (this process or a process pool) or ``ray``.
        progress: Called with (done, total) after each trial.

    Returns:
        One result per spec, sorted by index.

    Raises:
        InvalidArgument: ``workers < 1`` or an unknown executor.
        ExecutorUnavailable: ``ray`` requested but not installed.
    """
    if workers < 1:
        raise InvalidArgument(f"--workers must be >= 1, got {workers}")
    check_executor(executor)
    with _stdout_to_stderr():
        if executor == "ray":
            results = _run_ray(specs, workers, progress)
        elif workers == 1 or len(specs) <= 1:
            results = []
            for i, spec in enumerate(specs):
                results.append(run_trial(spec))
                if progress:
                    progress(i + 1, len(specs))
        else:
            results = _run_pool(specs, workers, progress)
    return sorted(results, key=lambda r: r.index)


def _context() -> mp.context.BaseContext:
    methods = mp.get_all_start_methods()
    return mp.get_context("forkserver" if "forkserver" in methods else "spawn")


def _worker_init() -> None:
    """Keep workers off stdout (the parent's stdout may carry the only JSON)."""
    sys.stdout.flush()
    os.dup2(2, 1)


def _run_pool(specs: Sequence[TrialSpec], workers: int, progress: Progress | None) -> list[TrialResult]:
    results: list[TrialResult] = []
    with _single_thread_env():
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(specs)), mp_context=_context(), initializer=_worker_init
        )
    try:
        pending = {pool.submit(run_trial, s) for s in specs}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                results.append(fut.result())
                if progress:
                    progress(len(results), len(specs))
    except BrokenProcessPool:
        pool.shutdown(wait=False, cancel_futures=True)
        raise WorkerDied(
            f"a worker process died after {len(results)} of {len(specs)} trials; "
            "rerun with --workers 1 to see the failing trial's error"
        ) from None
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return results


def check_executor(executor: str) -> None:
    """Fail early when ``executor`` cannot run here.

    Raises:
        InvalidArgument: Unknown executor.
        ExecutorUnavailable: ``ray`` without Ray installed.
    """
    if executor not in EXECUTORS:
        raise InvalidArgument(f"unknown executor {executor!r}; valid: {', '.join(EXECUTORS)}")
    if executor == "ray":
        import importlib.util

        if importlib.util.find_spec("ray") is None:
            raise ExecutorUnavailable("ray is not installed; install the extra: pip install 'tamp-wipe[ray]'")


def _run_ray(specs: Sequence[TrialSpec], workers: int, progress: Progress | None) -> list[TrialResult]:
    check_executor("ray")
    import ray

    started = False
    if not ray.is_initialized():
        # With RAY_ADDRESS set, ray.init() joins that cluster and must not be given num_cpus.
        kwargs: dict[str, Any] = {} if os.environ.get("RAY_ADDRESS") else {"num_cpus": workers}
        ray.init(include_dashboard=False, log_to_driver=False, **kwargs)
        started = True
    try:
        remote = ray.remote(num_cpus=1)(run_trial)
        pending = [remote.remote(s) for s in specs]
        results: list[TrialResult] = []
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            results.extend(ray.get(done))
            if progress:
                progress(len(results), len(specs))
        return results
    finally:
        if started:
            ray.shutdown()


@contextlib.contextmanager
def _single_thread_env() -> Iterator[None]:
    """Pin BLAS/OpenMP threads to 1 in the environment workers inherit (unless set)."""
    saved = {k: os.environ.get(k) for k in _SINGLE_THREAD_ENV}
    for k, v in saved.items():
        if v is None:
            os.environ[k] = "1"
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)


@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send file descriptor 1 to stderr while trials run (solver banners, C-level prints)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        yield
        return
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        os.dup2(2, fd)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, fd)
        os.close(saved)


def prepare_out_dir(path: Path, *, force: bool = False) -> Path:
    """Create the output folder; refuse a non-empty one unless ``force``.

    Raises:
        InvalidArgument: ``path`` is a file, or a non-empty folder and ``force`` is False.
    """
    if path.exists() and not path.is_dir():
        raise InvalidArgument(f"{path} is a file, not a folder")
    if path.is_dir() and any(path.iterdir()) and not force:
        raise InvalidArgument(f"{path} is not empty; pass --force to overwrite it")
    path.mkdir(parents=True, exist_ok=True)
    return path
