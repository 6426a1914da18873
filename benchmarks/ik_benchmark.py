"""IK success rate and solve time over random sponge-down targets on the table workspace.

Usage: python benchmarks/ik_benchmark.py [--n 200] [--seed 0] [--mode fixed|yaw|free]

Targets: x in [0.35, 0.95], y in [-0.35, 0.35], z in [0.145, 0.45] m, sponge face down.
Modes: ``fixed`` = full orientation with the sponge x axis toward the robot (yaw pi),
``yaw`` = full orientation with a random yaw in [pi/2, 3 pi/2], ``free`` = yaw-free IK.
Every solve starts from Q_NOMINAL (the "current configuration" of a fresh arm).

A target is counted as geometrically reachable when its wrist point (sponge down: the tip
raised by the wrist-to-tip length) lies in the shoulder's reachable shell: farther from the
shoulder than the elbow's joint limit allows and nearer than the stretched arm (lengths read
from the chain at Q_NOMINAL). Targets outside the shell cannot be reached by any IK.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from tamp_wipe.core.errors import IKFailed
from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.motion.ik import IKSolver, sponge_down_rotation
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q


def reach_shell() -> tuple[np.ndarray, float, float, float]:
    """Shoulder point [m], wrist-to-tip length [m], min and max shoulder-wrist distance [m]."""
    chain = robot_chain()
    P = chain.link_poses(Q_NOMINAL)
    shoulder, elbow, wrist = (P[chain.link_index(f"lbr_iiwa_link_{i}")][:3, 3] for i in (2, 4, 6))
    a, b = np.linalg.norm(elbow - shoulder), np.linalg.norm(wrist - elbow)
    bend = chain.upper_rad[3]  # largest elbow bend [rad]
    d_min = math.sqrt(a * a + b * b - 2.0 * a * b * math.cos(math.pi - bend))
    return shoulder, float(np.linalg.norm(P[-1][:3, 3] - wrist)), d_min, a + b


def main() -> None:
    """Run the benchmark and print the summary."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--mode", choices=("fixed", "yaw", "free"), default="fixed")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    solver = IKSolver()
    solver.solve([0.6, 0.0, 0.3], sponge_down_rotation(math.pi), Q_NOMINAL)  # build once
    shoulder, tip_len, d_min, d_max = reach_shell()
    times, pos, rot, fails = [], [], [], []
    n_reach, ok_reach = 0, 0
    t_all = time.perf_counter()
    for _ in range(args.n):
        p = rng.uniform([0.35, -0.35, 0.145], [0.95, 0.35, 0.45])
        yaw = math.pi if args.mode != "yaw" else rng.uniform(0.5 * math.pi, 1.5 * math.pi)
        d = float(np.linalg.norm(p + [0.0, 0.0, tip_len] - shoulder))
        reachable = d_min < d < d_max
        n_reach += reachable
        try:
            r = solver.solve(p, sponge_down_rotation(yaw), Q_NOMINAL, yaw_free=args.mode == "free")
        except IKFailed as e:
            fails.append((p.round(3).tolist(), round(d, 3), e.info["status"]))
            continue
        ok_reach += reachable
        times.append(r.solve_time_s)
        pos.append(r.position_error_m)
        rot.append(r.orientation_error_deg)
    wall = time.perf_counter() - t_all
    ok = len(times)
    print(f"mode={args.mode} n={args.n} seed={args.seed}")
    print(f"success {ok}/{args.n} = {100.0 * ok / args.n:.1f} % of all targets")
    print(f"success {ok_reach}/{n_reach} = {100.0 * ok_reach / max(n_reach, 1):.1f} % of the "
          f"geometrically reachable ones (shoulder-wrist {d_min:.3f}..{d_max:.3f} m)")
    if ok:
        t = np.array(times) * 1e3
        print(f"solve time ms: median {np.median(t):.2f}, p90 {np.percentile(t, 90):.2f}, "
              f"max {t.max():.2f}")
        print(f"max position error {max(pos) * 1e3:.4f} mm (per axis), "
              f"max orientation error {max(rot):.4f} deg")
    print(f"wall time {wall:.1f} s")
    for p, d, status in fails:
        if d_min < d < d_max:
            print("failed although reachable:", p, "shoulder-wrist", d, status)


if __name__ == "__main__":
    main()
