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
import gc
import multiprocessing as mp
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument, TampWipeError
from tamp_wipe.core.interrupt import MutedStderr, unwinding
from tamp_wipe.core.processes import ChildReaper, flush_std_streams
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

OnResult = Callable[[TrialResult], object]
"""``on_result(result)``, called in this process as each trial finishes (before progress)."""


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
    on_result: OnResult | None = None,
) -> list[TrialResult]:
    """Run every trial and return the results in spec order.

    Args:
        specs: The trials.
        workers: Parallel workers; 1 runs inline with ``local``.
        executor: ``local`` (this process or a process pool) or ``ray``.
        progress: Called with (done, total) after each trial.
        on_result: Called with each result as its trial finishes, in finishing order (eval
            journals it there, so an interrupted run keeps every finished trial).

    Returns:
        One result per spec, sorted by index.

    Raises:
        InvalidArgument: ``workers < 1`` or an unknown executor.
        ExecutorUnavailable: ``ray`` requested but not installed.
    """
    if workers < 1:
        raise InvalidArgument(f"--workers must be >= 1, got {workers}")
    check_executor(executor)
    results: list[TrialResult] = []

    def finished(result: TrialResult) -> None:
        results.append(result)
        if on_result is not None:
            on_result(result)
        if progress:
            progress(len(results), len(specs))

    with _stdout_to_stderr():
        if executor == "ray":
            _run_ray(specs, workers, finished)
        elif workers == 1 or len(specs) <= 1:
            for spec in specs:
                finished(run_trial(spec))
        else:
            _run_pool(specs, workers, finished)
    return sorted(results, key=lambda r: r.index)


def _context() -> mp.context.BaseContext:
    methods = mp.get_all_start_methods()
    return mp.get_context("forkserver" if "forkserver" in methods else "spawn")


def _worker_init() -> None:
    """Keep workers off stdout (the parent's stdout may carry the only JSON).

    Between trials a stop signal ends a worker at once (nothing to clean up); see
    :func:`_pooled_trial` for one during a trial.
    """
    sys.stdout.flush()
    os.dup2(2, 1)
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _pooled_trial(spec: TrialSpec) -> TrialResult:
    """:func:`run_trial` in a pool worker: a stop signal unwinds the trial, then ends the worker.

    The pool would otherwise catch the interrupt, send it back and start the next trial.
    The trial's own child processes are ended when it ends, however it ends; after a stop,
    what its frames held (a half-built World, temporary folders) is freed before the exit.
    """
    reaper = ChildReaper()

    def on_signal(signum: int) -> None:
        reaper.forward(signum)
        MutedStderr().mute()  # the parent reports the stop; this worker says nothing more
        with contextlib.suppress(OSError):  # nor on its stdout, which is the parent's stderr
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.close(devnull)

    result = None
    with unwinding(on_signal=on_signal) as stop:
        try:
            result = run_trial(spec)
        except KeyboardInterrupt:
            pass  # the stop has unwound the trial; its traceback (and frames) go with this block
        finally:
            stop.shield()
            reaper.reap()
    if result is not None and stop.received is None:
        return result
    gc.collect()  # frames in reference cycles: their objects' finalizers delete what they own
    flush_std_streams()
    os._exit(128 + (stop.received or int(signal.SIGINT)))


def _run_pool(specs: Sequence[TrialSpec], workers: int, finished: Callable[[TrialResult], None]) -> None:
    done_count = 0
    with _single_thread_env():
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(specs)), mp_context=_context(), initializer=_worker_init
        )
    try:
        pending = {pool.submit(_pooled_trial, s) for s in specs}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                finished(fut.result())
                done_count += 1
    except BrokenProcessPool:
        pool.shutdown(wait=False, cancel_futures=True)
        raise WorkerDied(
            f"a worker process died after {done_count} of {len(specs)} trials; "
            "rerun with --workers 1 to see the failing trial's error"
        ) from None
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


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


def _run_ray(specs: Sequence[TrialSpec], workers: int, finished: Callable[[TrialResult], None]) -> None:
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
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for result in ray.get(done):
                finished(result)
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
