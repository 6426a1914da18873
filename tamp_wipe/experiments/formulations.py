"""The wipe-path formulations benchmark: the paper's Tables 1-3 and Fig. 3, and more.

Scenes follow the paper's evaluation distribution (ARCHITECTURE.md): dirt centres uniform in
x in [0.35, 0.75], y in [-0.35, 0.35], path from (0.8, 0.1) to (0.55, 0.0). Every
formulation runs on the same scenes. "% wiped" is the paper's check (a dirt centre is
reached when a waypoint lies within sqrt(1e-3) m; for ordered and coverage a pressing
segment counts too). Path lengths are compared with the optimum for the formulation's eps
(threshold 5e-4, the others 1e-4): the shortest polyline from start to end with a vertex
within sqrt(eps) of every dirt centre, computed by brute force over all orders (one cone
problem each) up to ``brute_force_max`` dirt and by the exact branch and bound of
:mod:`tamp_wipe.wipepath.exact_order` (certified) beyond.

``tamp-wipe eval formulations`` (:class:`FormulationsExperiment`): a trial is one random
scene with K dirt, on which every formulation runs; ``--trials`` scenes per K for
K = 1..``--max-dirt``. The report (:mod:`tamp_wipe.experiments.formulations_report`) sets
the paper's numbers beside ours.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments.base import Experiment, RunInfo, TrialResult, TrialSpec, choose_names, get_option
from tamp_wipe.experiments.formulations_report import ScalingRow, TrialRow, write_benchmark, write_run_report
from tamp_wipe.experiments.paper_scenes import PAPER_END_XY, PAPER_START_XY, sample_dirt
from tamp_wipe.experiments.runner import derive_seed
from tamp_wipe.wipepath import DEFAULT_EPSILON, FORMULATIONS, WipePath, WipePathConfig, plan_wipe_path


def formulation_names(text: str | Sequence[str]) -> list[str]:
    """Formulation names from ``a,b,c`` (or a sequence; ``all`` for every one).

    Raises:
        InvalidArgument: An unknown name, or none.
    """
    return choose_names(text, FORMULATIONS, "formulations")


class FormulationsExperiment(Experiment):
    """Every wipe-path formulation on the same random scenes, K = 1..max_dirt."""

    name = "formulations"
    summary = "wipe-path formulations: the paper's Tables 1-3 and Fig. 3"
    default_trials = 10
    trial_unit = "scenes per dirt count"
    timing_columns = frozenset({"solve_time_s"})
    rank = 10

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """``--max-dirt``, ``--formulations``, ``--dirt-radius``, ``--brute-force-max``."""
        parser.add_argument("--max-dirt", type=int, default=None, help="largest dirt count K (default 9)")
        parser.add_argument("--formulations", default=None,
                            help=f"comma-separated subset (default: {','.join(FORMULATIONS)})")
        parser.add_argument("--dirt-radius", type=float, default=None,
                            help="patch radius given to coverage [m] (default 0.02)")
        parser.add_argument("--brute-force-max", type=int, default=None,
                            help="largest K whose optimum is found by brute force (default 7)")

    def options(self, args: argparse.Namespace | Mapping[str, Any]) -> dict[str, Any]:
        """max_dirt, formulations, dirt_radius_m, brute_force_max."""
        opts: dict[str, Any] = {
            "max_dirt": int(get_option(args, "max_dirt", 9)),
            "formulations": formulation_names(get_option(args, "formulations", "all")),
            "dirt_radius_m": float(get_option(args, "dirt_radius", get_option(args, "dirt_radius_m", 0.02))),
            "brute_force_max": int(get_option(args, "brute_force_max", 7)),
        }
        if opts["max_dirt"] < 1:
            raise InvalidArgument(f"--max-dirt must be >= 1, got {opts['max_dirt']}")
        if not (math.isfinite(opts["dirt_radius_m"]) and opts["dirt_radius_m"] > 0):
            raise InvalidArgument(f"--dirt-radius must be > 0, got {opts['dirt_radius_m']}")
        return opts

    def specs(self, options: Mapping[str, Any], trials: int, seed: int) -> list[TrialSpec]:
        """One spec per (K, scene)."""
        keys = [(k, t) for k in range(1, options["max_dirt"] + 1) for t in range(trials)]
        return [
            TrialSpec(self.name, i, seed, {**options, "n_dirt": k, "trial": t})
            for i, (k, t) in enumerate(keys)
        ]

    def trial(self, spec: TrialSpec) -> tuple[list[dict[str, Any]], dict[str, Any]]:
        """Every formulation on scene (K, trial): one row per formulation."""
        p = spec.params
        rows = scene_trial(spec.seed, p["n_dirt"], p["trial"], p["formulations"],
                           dirt_radius_m=p["dirt_radius_m"], brute_force_max=p["brute_force_max"])
        return [dataclasses.asdict(r) for r in rows], {}

    def report(self, out_dir: Path, results: Sequence[TrialResult], run: RunInfo) -> dict[str, Any]:
        """The benchmark's report.md, trials.csv, fig3.png, times.png; per-formulation summary."""
        return write_run_report(out_dir, results, run)


def brute_force_optimum(
    dirt_xy: np.ndarray, start: Sequence[float], end: Sequence[float], epsilon: float
) -> tuple[float, tuple[int, ...]]:
    """Shortest path through the eps-disks over all K! orders, one cone solve each.

    Args:
        dirt_xy: (K, 2) dirt centres [m].
        start: Path start [m].
        end: Path end [m].
        epsilon: Squared disk radius [m^2].

    Returns:
        (length [m], order).
    """
    from tamp_wipe.wipepath.socp import DiskPathSOCP

    k = len(dirt_xy)
    socp = DiskPathSOCP(k, math.sqrt(epsilon))
    s, e = np.asarray(start, float), np.asarray(end, float)
    best, best_order = math.inf, tuple(range(k))
    for perm in itertools.permutations(range(k)):
        sol = socp.solve(dirt_xy[list(perm)], s, e)
        if sol.solved and sol.length_m < best:
            best, best_order = sol.length_m, perm
    return best, best_order


def reference_optimum(
    dirt_xy: np.ndarray,
    start: Sequence[float],
    end: Sequence[float],
    epsilon: float,
    brute_force_max: int = 7,
) -> tuple[float, str]:
    """Optimal length for ``epsilon``: brute force up to ``brute_force_max`` dirt, else B&B.

    Returns:
        (length [m], method), method "brute force" or "exact B&B (certified)"; the B&B
        result is marked "(uncertified)" if it ran out of budget.
    """
    if len(dirt_xy) <= brute_force_max:
        return brute_force_optimum(dirt_xy, start, end, epsilon)[0], "brute force"
    from tamp_wipe.wipepath.exact_order import exact_order

    res = exact_order(
        dirt_xy, np.asarray(start, float), np.asarray(end, float), math.sqrt(epsilon),
        max_nodes=10**6, max_socps=10**5,
    )
    tag = "certified" if res.certified else "uncertified"
    return res.solution.length_m, f"exact B&B ({tag})"


def scene_dirt(seed: int, n_dirt: int, trial: int) -> tuple[np.ndarray, int]:
    """The dirt of scene ``trial`` with ``n_dirt`` dirt, and the formulations' seed.

    Each scene has its own seed derived from (seed, n_dirt, trial), so scenes do not depend
    on which others were run, or in which order (any worker count gives the same scenes).

    Returns:
        ((n_dirt, 2) dirt centres [m], seed of the formulations' random choices).
    """
    rng = np.random.default_rng(derive_seed(seed, n_dirt, trial))
    dirt = sample_dirt(rng, n_dirt)
    return dirt, int(rng.integers(2**31))


def scene_trial(
    seed: int,
    n_dirt: int,
    trial: int,
    formulations: Sequence[str] = FORMULATIONS,
    *,
    dirt_radius_m: float = 0.02,
    config: WipePathConfig | None = None,
    brute_force_max: int = 7,
) -> list[TrialRow]:
    """Every formulation on one scene (see :func:`scene_dirt`), one row each.

    Args:
        seed: Master seed.
        n_dirt: Dirt count K.
        trial: Scene index within K.
        formulations: Which formulations to run.
        dirt_radius_m: Patch radius given to ``coverage`` [m].
        config: Planner settings (default :class:`WipePathConfig()`).
        brute_force_max: Largest K whose optimum is found by brute force.
    """
    cfg = config or WipePathConfig()
    dirt, trial_seed = scene_dirt(seed, n_dirt, trial)
    refs: dict[float, float] = {}
    rows = []
    for name in formulations:
        ref_eps = DEFAULT_EPSILON["threshold"] if name == "threshold" else 1e-4
        if ref_eps not in refs:
            refs[ref_eps] = reference_optimum(dirt, PAPER_START_XY, PAPER_END_XY, ref_eps, brute_force_max)[0]
        path = plan_wipe_path(
            name, dirt, PAPER_START_XY, PAPER_END_XY, config=cfg,
            dirt_radii_m=np.full(n_dirt, dirt_radius_m), seed=trial_seed,
        )
        rows.append(_row(path, n_dirt, trial, trial_seed, refs[ref_eps], ref_eps))
    return rows


def run_trials(
    trials: int,
    max_dirt: int,
    seed: int,
    formulations: Sequence[str] = FORMULATIONS,
    *,
    dirt_radius_m: float = 0.02,
    config: WipePathConfig | None = None,
    brute_force_max: int = 7,
    progress: bool = False,
) -> list[TrialRow]:
    """Run every formulation on ``trials`` random scenes for each dirt count 1..max_dirt.

    Args:
        trials: Scenes per dirt count.
        max_dirt: Largest dirt count.
        seed: Master seed (scenes and formulations' random choices derive from it).
        formulations: Which formulations to run.
        dirt_radius_m: Patch radius given to ``coverage`` [m].
        config: Planner settings (default :class:`WipePathConfig()`).
        brute_force_max: Largest K whose optimum is found by brute force.
        progress: Print one line per dirt count.

    Returns:
        One row per (formulation, scene).
    """
    rows: list[TrialRow] = []
    for k in range(1, max_dirt + 1):
        t0 = time.perf_counter()
        for trial in range(trials):
            rows += scene_trial(seed, k, trial, formulations, dirt_radius_m=dirt_radius_m,
                                config=config, brute_force_max=brute_force_max)
        if progress:
            print(f"  {k} dirt: {trials} scenes in {time.perf_counter() - t0:.1f} s", flush=True)
    return rows


def _row(path: WipePath, k: int, trial: int, seed: int, opt: float, ref_eps: float) -> TrialRow:
    return TrialRow(
        formulation=path.formulation, n_dirt=k, trial=trial, seed=seed,
        pct_reached=path.pct_reached, all_reached=bool(path.reached.all()),
        solved=path.solved, optimal=path.optimal, length_m=path.length_m,
        opt_length_m=opt, ref_epsilon=ref_eps, length_ratio=path.length_m / opt,
        sum_sq_steps=path.sum_sq_steps, solve_time_s=path.solve_time_s,
        attempts=int(path.info.get("attempts", 1)), status=path.status,
    )


def scaling_run(
    sizes: Iterable[int] = (10, 50, 200, 1000),
    trials: int = 3,
    seed: int = 0,
    config: WipePathConfig | None = None,
) -> list[ScalingRow]:
    """``ordered`` on large random scenes of the paper's distribution."""
    cfg = config or WipePathConfig()
    rng = np.random.default_rng(seed)
    rows = []
    for k in sizes:
        for trial in range(trials):
            dirt = sample_dirt(rng, k)
            p = plan_wipe_path("ordered", dirt, PAPER_START_XY, PAPER_END_XY, config=cfg, seed=trial)
            rows.append(ScalingRow(k, trial, p.solve_time_s, p.length_m, p.pct_reached,
                                   str(p.info.get("order_method", ""))))
    return rows


def run_benchmark(
    out_dir: Path,
    *,
    trials: int = 10,
    max_dirt: int = 9,
    seed: int = 0,
    formulations: Sequence[str] = FORMULATIONS,
    scaling_sizes: Sequence[int] = (10, 50, 200, 1000),
    scaling_trials: int = 3,
    dirt_radius_m: float = 0.02,
    command: str = "",
    brute_force_max: int = 7,
    progress: bool = False,
) -> dict[str, Path]:
    """Run the benchmark and write report.md, trials.csv, scaling.csv, fig3.png, times.png.

    Returns:
        Name -> written path.
    """
    rows = run_trials(trials, max_dirt, seed, formulations, dirt_radius_m=dirt_radius_m,
                      brute_force_max=brute_force_max, progress=progress)
    scaling = scaling_run(scaling_sizes, scaling_trials, seed) if scaling_sizes else []
    return write_benchmark(out_dir, rows, scaling, trials=trials, seed=seed, dirt_radius_m=dirt_radius_m,
                           command=command, brute_force_max=brute_force_max)
