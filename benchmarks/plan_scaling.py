"""``tamp-wipe plan`` on crumb fields: the whole command's wall time, and the plan's cost against the optimum.

Crumb fields: ``N`` dirt of radius 2.5-3.5 mm uniform on the table top (``--region table``,
the default; about a third of it is beyond the arm's reach) or on the reference paper's
dirt region (``--region paper``), optionally with plates carrying one crumb each, written
with :func:`tamp_wipe.task.problem_to_pddl` (``tamp-wipe scene random`` keeps a gap between
patches, which 5000 crumbs do not leave).

Two measurements per field:

1. ``tamp-wipe plan FIELD --json`` run as a user runs it (a fresh process, motion planning
   on): its wall time, the stages of its ``timing_s`` and the engine it chose.
2. The cost comparison, on the symbolic task alone: :func:`tamp_wipe.task.planner.plan_task`
   with the engine chosen by size against the same task planned by A* with LM-cut over the
   whole task (``OPTIMAL_MAX_DIRT`` lifted), given ``--optimal-limit`` seconds; the relative
   difference of the two costs is printed where the optimal search finishes.

Usage::

    python benchmarks/plan_scaling.py                       # 1000 and 5000 table crumbs
    python benchmarks/plan_scaling.py --sizes 20,100,1000 --plates 2 --seeds 0,1,2
    python benchmarks/plan_scaling.py --sizes 30,60,120 --compare-only --plates 2
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.registry import load_operators
from tamp_wipe.core.scene import DirtPatch, Plate, Scene
from tamp_wipe.task import load_problem, problem_to_pddl
from tamp_wipe.task import planner as task_planner
from tamp_wipe.task.planner import TaskPlanFailed, plan_task

REGIONS = {
    "table": ((0.25, 1.05), (-0.4, 0.4)),
    "paper": ((0.35, 0.75), (-0.35, 0.35)),
}
"""Where the crumbs' centres are drawn [m]."""

PLATE_SPOTS = ((0.5, -0.22), (0.72, 0.2), (0.62, -0.05), (0.45, 0.22))
"""Plate centres for ``--plates`` [m] (in the arm's reach, apart from each other)."""


def crumb_field(n: int, seed: int, region: str = "table", plates: int = 0) -> Scene:
    """``n`` crumbs uniform over the region (none under a plate), one more on each plate."""
    rng = np.random.default_rng(seed)
    (x0, x1), (y0, y1) = REGIONS[region]
    ps = tuple(Plate(f"plate{i + 1}", x, y) for i, (x, y) in enumerate(PLATE_SPOTS[:plates]))
    dirt: list[DirtPatch] = []
    while len(dirt) < n:
        r = float(rng.uniform(0.0025, 0.0035))
        x, y = float(rng.uniform(x0 + r, x1 - r)), float(rng.uniform(y0 + r, y1 - r))
        if all(np.hypot(x - p.x_m, y - p.y_m) > p.radius_m + 0.03 for p in ps):
            dirt.append(DirtPatch(f"d{len(dirt) + 1}", "table", round(x, 5), round(y, 5), round(r, 5)))
    dirt += [DirtPatch(f"p{i + 1}", p.name, p.x_m + 0.02, p.y_m, 0.01) for i, p in enumerate(ps)]
    return Scene(plates=ps, dirt=tuple(dirt))


def run_plan(path: Path, timeout_s: float) -> dict[str, object]:
    """``tamp-wipe plan PATH --json`` in a fresh process: exit code, wall time, its report."""
    t0 = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-m", "tamp_wipe.cli", "plan", str(path), "--json"],
                              capture_output=True, text=True, timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired:
        return {"exit": None, "wall_s": time.perf_counter() - t0, "error": f"no answer in {timeout_s:g} s"}
    out: dict[str, object] = {"exit": proc.returncode, "wall_s": time.perf_counter() - t0}
    try:
        out["report"] = json.loads(proc.stdout)
    except json.JSONDecodeError:
        out["error"] = proc.stderr.strip()[-300:]
    return out


def compare_costs(path: Path, optimal_limit_s: float) -> dict[str, Any]:
    """The cost of the engine chosen by size against A* + LM-cut over the whole task."""
    problem = load_problem(path)
    ops = load_operators()
    t0 = time.perf_counter()
    chosen = plan_task(problem, operators=ops)
    t_chosen = time.perf_counter() - t0
    old = task_planner.OPTIMAL_MAX_DIRT
    task_planner.OPTIMAL_MAX_DIRT = 10**9
    try:
        t0 = time.perf_counter()
        full = plan_task(problem, operators=ops, time_limit_s=optimal_limit_s)
        optimal, t_opt = full.cost, time.perf_counter() - t0
    except TaskPlanFailed:
        optimal, t_opt = None, None
    finally:
        task_planner.OPTIMAL_MAX_DIRT = old
    gap = None if optimal is None else (chosen.cost - optimal) / optimal
    return {"engine": chosen.planner, "cost": chosen.cost, "engine_s": t_chosen,
            "optimal_cost": optimal, "optimal_s": t_opt, "gap": gap}


def main(argv: list[str] | None = None) -> int:
    """Generate the fields, time ``plan`` on each, compare the costs; print a table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="1000,5000", help="crumb counts (default 1000,5000)")
    ap.add_argument("--seeds", default="0", help="seeds (default 0)")
    ap.add_argument("--region", choices=sorted(REGIONS), default="table")
    ap.add_argument("--plates", type=int, default=0, help="plates with one crumb each (0-4)")
    ap.add_argument("--optimal-limit", type=float, default=60.0,
                    help="seconds the whole-task optimal search gets for the comparison (default 60)")
    ap.add_argument("--compare-only", action="store_true", help="skip timing the plan command")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds a plan command may take")
    ap.add_argument("--keep", type=Path, default=None, help="write the problems into this folder")
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    seeds = [int(s) for s in args.seeds.split(",") if s]
    if args.keep is not None:
        args.keep.mkdir(parents=True, exist_ok=True)
        return _run(args, sizes, seeds, args.keep)
    with tempfile.TemporaryDirectory(prefix="plan_scaling_") as tmp:
        return _run(args, sizes, seeds, Path(tmp))


def _run(args: argparse.Namespace, sizes: list[int], seeds: list[int], folder: Path) -> int:
    """The table over every size and seed, the problems written into ``folder``."""
    print(f"# crumb fields on the {args.region}, {args.plates} plate(s); problems in {folder}")
    print("| crumbs | seed | exit | wall [s] | load+plan+refine stages [s] | engine | cost [mm] | "
          "optimal cost [mm] | gap | optimal search [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in sizes:
        for seed in seeds:
            path = folder / f"crumbs_{args.region}_{n}_{seed}.pddl"
            path.write_text(problem_to_pddl(crumb_field(n, seed, args.region, args.plates),
                                            f"crumbs-{n}-{seed}"), encoding="utf-8")
            run = {} if args.compare_only else run_plan(path, args.timeout)
            report = run.get("report")
            timing = report.get("timing_s", {}) if isinstance(report, dict) else {}
            stages = ", ".join(f"{k} {v:.2f}" for k, v in timing.items())
            cmp = compare_costs(path, args.optimal_limit)
            gap = "-" if cmp["gap"] is None else f"{100 * float(cmp['gap']):+.2f} %"
            opt = "-" if cmp["optimal_cost"] is None else str(cmp["optimal_cost"])
            opt_s = f"> {args.optimal_limit:g}" if cmp["optimal_s"] is None else f"{cmp['optimal_s']:.2f}"
            wall = "-" if not run else f"{run['wall_s']:.2f}"
            print(f"| {n} | {seed} | {run.get('exit', '-')} | {wall} | {stages or run.get('error', '-')} | "
                  f"{cmp['engine']} | {cmp['cost']} | {opt} | {gap} | {opt_s} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
