"""The ``ordered`` formulation's path with each TSP solver: fast-tsp (default) against LKH-3.

The scenes of ``tamp-wipe eval scaling`` (the paper's dirt distribution, start and end):
for each size and scene, ``plan_wipe_path("ordered", ...)`` once with
``WipePathConfig(tsp_solver="fast-tsp")`` and once with ``tsp_solver="lkh"`` (needs
``pip install 'tamp-wipe[lkh]'``; LKH-3 is for academic and non-commercial use only).
Printed per scene: both path lengths, their ratio, and the wall times (order alone and the
whole solve). The issue's bar: fast-tsp's length within 1 % of LKH's at 200 and 1000 dirt.

Usage::

    python benchmarks/tsp_solvers.py                      # 200 and 1000 dirt, seed 0
    python benchmarks/tsp_solvers.py --sizes 200,1000,5000 --seeds 0,1,2 --json
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from tamp_wipe.experiments.paper_scenes import PAPER_END_XY, PAPER_START_XY, sample_dirt
from tamp_wipe.wipepath import WipePathConfig, plan_wipe_path
from tamp_wipe.wipepath.config import TSP_SOLVERS


def run(sizes: list[int], seeds: list[int], solvers: tuple[str, ...]) -> list[dict]:
    """One row per (size, seed): length and times per solver."""
    rows = []
    for n in sizes:
        for seed in seeds:
            dirt = sample_dirt(np.random.default_rng(seed), n)
            row: dict = {"n_dirt": n, "seed": seed}
            for solver in solvers:
                path = plan_wipe_path("ordered", dirt, PAPER_START_XY, PAPER_END_XY, seed=seed,
                                      config=WipePathConfig(tsp_solver=solver))
                assert path.pct_reached == 100.0, (solver, n, seed)
                row[solver] = {"length_m": path.length_m, "order_time_s": path.info["tsp_time_s"],
                               "solve_time_s": path.solve_time_s, "method": path.info["order_method"]}
            if {"fast-tsp", "lkh"} <= set(solvers):
                row["fast_tsp_over_lkh"] = row["fast-tsp"]["length_m"] / row["lkh"]["length_m"]
            rows.append(row)
            print(_line(row), file=sys.stderr, flush=True)
    return rows


def _line(row: dict) -> str:
    parts = [f"{row['n_dirt']:>5} dirt seed {row['seed']}:"]
    for solver in TSP_SOLVERS:
        if solver in row:
            r = row[solver]
            parts.append(f"{solver} {r['length_m']:.4f} m (order {r['order_time_s']:.2f} s, "
                         f"solve {r['solve_time_s']:.2f} s)")
    if "fast_tsp_over_lkh" in row:
        parts.append(f"fast-tsp / LKH = {row['fast_tsp_over_lkh']:.4f}")
    return "  ".join(parts)


def main() -> int:
    """Parse the options, run, print one line per scene (and JSON with ``--json``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="200,1000", help="dirt counts (default 200,1000)")
    ap.add_argument("--seeds", default="0", help="scene seeds (default 0)")
    ap.add_argument("--solvers", default=",".join(TSP_SOLVERS), help="default fast-tsp,lkh")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON on stdout")
    args = ap.parse_args()
    solvers = tuple(s for s in args.solvers.split(",") if s)
    rows = run([int(s) for s in args.sizes.split(",")], [int(s) for s in args.seeds.split(",")], solvers)
    if args.json:
        json.dump(rows, sys.stdout, indent=2)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
