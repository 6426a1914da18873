"""``tamp-wipe eval scaling``: wipe-path solve time and length against the dirt count.

A trial is one formulation on one random scene of the paper's distribution (dirt x in
[0.35, 0.75], y in [-0.35, 0.35], start (0.8, 0.1), end (0.55, 0.0)) with N dirt, for N in
``--sizes`` (default 10, 50, 200, 1000). ``ordered`` by default; the paper's optimisation
formulations scale badly (the paper: 18 s at 9 dirt for strict), so add them only with
small sizes.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments.base import (
    Experiment,
    RunInfo,
    TrialResult,
    TrialSpec,
    choose_names,
    get_option,
)
from tamp_wipe.experiments.paper_scenes import PAPER_END_XY, PAPER_START_XY, sample_dirt
from tamp_wipe.experiments.report import doc_body
from tamp_wipe.experiments.runner import derive_seed
from tamp_wipe.experiments.scaling_report import write_run_report
from tamp_wipe.wipepath import FORMULATIONS, plan_wipe_path

DEFAULT_SIZES = (10, 50, 200, 1000)
"""Dirt counts of the default run."""


def parse_sizes(text: str | Sequence[int]) -> tuple[int, ...]:
    """Dirt counts from ``10,50,200`` (or a sequence).

    Raises:
        InvalidArgument: A size below 1 or not an integer.
    """
    try:
        sizes = tuple(int(s) for s in (text.split(",") if isinstance(text, str) else text) if str(s).strip())
    except ValueError:
        raise InvalidArgument(f"--sizes: expected comma-separated integers, got {text!r}") from None
    if not sizes or min(sizes) < 1:
        raise InvalidArgument(f"--sizes: need dirt counts >= 1, got {text!r}")
    return sizes


class ScalingExperiment(Experiment):
    """Solve time and path length of wipe-path formulations on large scenes."""

    name = "scaling"
    summary = "wipe-path time and length against dirt count (ordered; others optional)"
    default_trials = 3
    trial_unit = "scenes per size and formulation"
    timing_columns = frozenset({"solve_time_s", "order_time_s", "socp_time_s", "local_search_time_s"})
    rank = 40

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """``--sizes``, ``--formulations``, ``--dirt-radius``."""
        parser.add_argument("--sizes", default=None,
                            help=f"comma-separated dirt counts (default {','.join(map(str, DEFAULT_SIZES))})")
        parser.add_argument("--formulations", default=None,
                            help="comma-separated formulations (default ordered)")
        parser.add_argument("--dirt-radius", type=float, default=None,
                            help="patch radius given to coverage [m] (default 0.02)")

    def options(self, args: argparse.Namespace | Mapping[str, Any]) -> dict[str, Any]:
        """sizes, formulations, dirt_radius_m."""
        opts: dict[str, Any] = {
            "sizes": list(parse_sizes(get_option(args, "sizes", DEFAULT_SIZES))),
            "formulations": choose_names(get_option(args, "formulations", "ordered"), FORMULATIONS,
                                         "formulations"),
            "dirt_radius_m": float(get_option(args, "dirt_radius", get_option(args, "dirt_radius_m", 0.02))),
        }
        if not (math.isfinite(opts["dirt_radius_m"]) and opts["dirt_radius_m"] > 0):
            raise InvalidArgument(f"--dirt-radius must be > 0, got {opts['dirt_radius_m']}")
        return opts

    def specs(self, options: Mapping[str, Any], trials: int, seed: int) -> list[TrialSpec]:
        """One spec per (formulation, size, scene); scene t of size N is shared by formulations."""
        keys = [(f, n, t) for f in options["formulations"] for n in options["sizes"] for t in range(trials)]
        return [
            TrialSpec(self.name, i, derive_seed(seed, n, t),
                      {"formulation": f, "n_dirt": n, "trial": t, "dirt_radius_m": options["dirt_radius_m"],
                       "keep_path": t == 0})
            for i, (f, n, t) in enumerate(keys)
        ]

    def trial(self, spec: TrialSpec) -> tuple[list[dict[str, Any]], dict[str, Any]]:
        """Plan one path; the row has time, length, % reached and how the order was found."""
        p = spec.params
        n = int(p["n_dirt"])
        dirt = sample_dirt(np.random.default_rng(spec.seed), n)
        path = plan_wipe_path(p["formulation"], dirt, PAPER_START_XY, PAPER_END_XY,
                              dirt_radii_m=np.full(n, p["dirt_radius_m"]), seed=spec.seed)
        info = path.info
        row = {
            "formulation": p["formulation"],
            "n_dirt": n,
            "trial": p["trial"],
            "seed": spec.seed,
            "solved": path.solved,
            "pct_reached": path.pct_reached,
            "all_reached": bool(np.all(path.reached)),
            "length_m": path.length_m,
            "lower_bound_m": path.lower_bound_m,
            "sum_sq_steps": path.sum_sq_steps,
            "waypoints": int(len(path.waypoints)),
            "optimal": path.optimal,
            "method": str(info.get("order_method", path.status)),
            "solve_time_s": path.solve_time_s,
            "order_time_s": float(info.get("tsp_time_s", math.nan)),
            "socp_time_s": float(info.get("first_socp_time_s", math.nan)),
            "local_search_time_s": float(info.get("local_search_time_s", math.nan)),
        }
        extra = {"dirt": dirt.tolist(), "waypoints": path.waypoints.tolist(),
                 "contact": path.contact.tolist()} if p.get("keep_path") else {}
        return [row], extra

    def report(self, out_dir: Path, results: Sequence[TrialResult], run: RunInfo) -> dict[str, Any]:
        """report.md, trials.csv, scaling.png (time and length), paths.png (one scene per size)."""
        return write_run_report(out_dir, results, run, description=doc_body(__doc__))
