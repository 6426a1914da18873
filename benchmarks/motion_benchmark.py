"""Collision-check cost, OMPL planning time and time-parameterization cost.

Usage: python benchmarks/motion_benchmark.py [--plans 20] [--seed 0]

Collision: is_valid on uniformly random configurations and near Q_NOMINAL, in the default
scene with two plates. Planning: the tall-box problem of tests/motion/test_planner.py
(sponge-down configurations left and right of a 0.5 m wall), planned --plans times, and
random pairs of sponge-down configurations over the table with the wall in place.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from tamp_wipe.core.errors import IKFailed, NoMotionPlan
from tamp_wipe.core.scene import Plate, Scene
from tamp_wipe.motion.collision import Box, CollisionWorld
from tamp_wipe.motion.ik import solve_ik, sponge_down_rotation
from tamp_wipe.motion.planner import (
    PlannerConfig,
    check_step,
    densify,
    guaranteed_clearance,
    plan_motion,
)
from tamp_wipe.motion.timing import time_parameterize
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q

TALL_BOX = Box((0.6, 0.0, 0.145 + 0.25), (0.15, 0.1, 0.5))


def _us_per_call(world: CollisionWorld, qs: np.ndarray) -> tuple[float, float]:
    t = time.perf_counter()
    valid = [world.is_valid(q) for q in qs]
    return (time.perf_counter() - t) / len(qs) * 1e6, float(np.mean(valid))


def main() -> None:
    """Run the three measurements and print a summary."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)

    scene = Scene(plates=(Plate("plate1", 0.5, -0.2), Plate("plate2", 0.75, 0.2)))
    world = CollisionWorld(scene)
    chain = world.chain
    world.is_valid(Q_NOMINAL)
    us_rand, frac_rand = _us_per_call(world, rng.uniform(chain.lower_rad, chain.upper_rad,
                                                         size=(5000, 7)))
    us_near, frac_near = _us_per_call(world, Q_NOMINAL + rng.normal(0.0, 0.3, size=(5000, 7)))
    print(f"is_valid: {us_rand:.0f} us/check on random configurations ({frac_rand:.0%} valid), "
          f"{us_near:.0f} us near Q_NOMINAL ({frac_near:.0%} valid)")

    boxed = CollisionWorld(Scene(), obstacles=(TALL_BOX,))
    R = sponge_down_rotation(math.pi)
    qa = solve_ik([0.6, -0.3, 0.25], R, Q_NOMINAL).q
    qb = solve_ik([0.6, 0.3, 0.25], R, Q_NOMINAL).q
    cfg = PlannerConfig()
    print(f"check step {check_step(boxed, cfg):.4f} rad "
          f"(L = {boxed.max_point_speed_m_per_rad:.2f} m/rad, clearance "
          f"{boxed.config.clearance_m} m)")
    totals, plans, lengths, checks, timing_s, durations = [], [], [], [], [], []
    for _ in range(args.plans):
        p = plan_motion(boxed, qa, qb, cfg)
        totals.append(p.total_time_s)
        plans.append(p.plan_time_s)
        lengths.append(p.length_rad)
        checks.append(p.checks)
        half = boxed.with_clearance(guaranteed_clearance(boxed, check_step(boxed, cfg)))
        assert all(half.is_valid(q) for q in densify(p.waypoints, 0.002))
        t = time.perf_counter()
        tr = time_parameterize(p.waypoints)
        timing_s.append(time.perf_counter() - t)
        durations.append(tr.duration_s)
    print(f"tall box, {args.plans} plans: total median {np.median(totals):.2f} s "
          f"(p90 {np.percentile(totals, 90):.2f}, max {max(totals):.2f}), RRTConnect alone "
          f"median {np.median(plans):.2f} s, path {np.median(lengths):.2f} rad "
          f"(straight {np.linalg.norm(qb - qa):.2f}), {np.median(checks):.0f} checks")
    print(f"time parameterization: median {np.median(timing_s) * 1e3:.0f} ms, "
          f"trajectory {np.median(durations):.2f} s")

    ok, direct, totals = 0, 0, []
    n_pairs = 0
    while n_pairs < args.plans:
        pts = rng.uniform([0.4, -0.35, 0.2], [0.8, 0.35, 0.4], size=(2, 3))
        try:
            qs = [solve_ik(p, R, Q_NOMINAL).q for p in pts]
        except IKFailed:
            continue
        if not all(boxed.is_valid(q) for q in qs):
            continue
        n_pairs += 1
        try:
            p = plan_motion(boxed, qs[0], qs[1], cfg)
        except NoMotionPlan:
            continue
        ok += 1
        direct += p.planner == "direct"
        totals.append(p.total_time_s)
    print(f"random sponge-down pairs around the box: {ok}/{n_pairs} planned "
          f"({direct} direct), median {np.median(totals):.2f} s, max {max(totals):.2f} s")


if __name__ == "__main__":
    main()
