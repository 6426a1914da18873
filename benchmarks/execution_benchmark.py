"""Force tracking, tilt and simulation speed of the execution skills on the pybullet World.

Usage: python benchmarks/execution_benchmark.py [--repeat 1] [--random 0] [--seed 1]

Scenarios (all from Q_NOMINAL, sponge down with its long side along x):
  table:  approach above (0.55, 0.1), descend to 10 N, 10 cm stroke over a dirt patch at
          (0.6, 0.1), ascend 10 cm.
  plate:  the same on a loose plate at (0.55, -0.2), at its force setpoint, 8 cm stroke.
  path:   the paper's wipe path start (0.8, 0.1) -> end (0.55, 0.0) through two waypoints.

  --random N: N random 10 cm table strokes (start x in [0.42, 0.72], y in [-0.25, 0.25], any
          direction, clipped to x in [0.4, 0.74], |y| <= 0.3) at 10 N; prints mean and max RMS.

Prints per scenario: force RMS error in the wipe (N and % of setpoint), max force, contact
loss, max tilt, plate displacement, dirt removed, and the speed ratio (simulated seconds per
wall second of the whole loop, controller included), plus a per-step time breakdown.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from tamp_wipe.control import HybridController
from tamp_wipe.core.scene import DirtPatch, Plate, Scene
from tamp_wipe.motion import sponge_down_rotation
from tamp_wipe.robots import default_robot
from tamp_wipe.sim.world import World
from tamp_wipe.skills import ascend, descend, move_to, summarize, wipe

Q_NOMINAL = default_robot().nominal_q

DOWN = sponge_down_rotation(math.pi)


class _Timed:
    """Wraps a World (or controller) and accumulates the wall time of chosen methods."""

    def __init__(self, inner: object, names: tuple[str, ...]) -> None:
        self._inner = inner
        self.seconds = dict.fromkeys(names, 0.0)
        for name in names:
            setattr(self, name, self._wrap(name, getattr(inner, name)))

    def _wrap(self, name, fn):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[name] += time.perf_counter() - t0

        return timed

    def __getattr__(self, name):
        return getattr(self._inner, name)

    def __setattr__(self, name, value):
        if name.startswith("_") or name == "seconds" or name in getattr(self, "seconds", {}):
            object.__setattr__(self, name, value)
        else:
            setattr(self._inner, name, value)


def run(name: str) -> dict:
    """Run one scenario; return its numbers."""
    if name == "table":
        scene = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02),))
        surface, pts = "table", [(0.55, 0.1), (0.65, 0.1)]
    elif name == "plate":
        scene = Scene(plates=(Plate("plate1", 0.55, -0.2),),
                      dirt=(DirtPatch("d1", "plate1", 0.55, -0.2, 0.02),))
        surface, pts = "plate1", [(0.51, -0.2), (0.59, -0.2)]
    else:
        scene = Scene()
        surface, pts = "table", [(0.8, 0.1), (0.72, 0.12), (0.62, 0.04), (0.55, 0.0)]
    z = scene.surface_top_z_m(surface)
    force = scene.force_window(surface).setpoint_n
    world = World(scene, q0=Q_NOMINAL)
    timed_world = _Timed(world, ("robot_state", "step", "arm_collisions", "plate_positions"))
    ctrl = _Timed(HybridController(q_nominal=Q_NOMINAL), ("torque",))
    t0 = time.perf_counter()
    ms = [move_to(timed_world, ctrl, [pts[0][0], pts[0][1], z + 0.02], DOWN)]
    ms.append(descend(timed_world, ctrl, z, force))
    ms.append(wipe(timed_world, ctrl, pts[1:], force))
    ms.append(ascend(timed_world, ctrl, 0.1))
    wall = time.perf_counter() - t0
    total = summarize(ms)
    removed = world.dirt_removed_pct()
    world.close()
    steps = round(total.sim_time_s / world.timestep_s)
    w = ms[2]
    parts = {**timed_world.seconds, **ctrl.seconds}
    parts["skills (rest)"] = wall - sum(parts.values())
    return {
        "scenario": name,
        "setpoint_n": force,
        "wipe_rms_n": w.rms_error_n,
        "wipe_rms_pct": 100.0 * w.rms_error_n / force,
        "wipe_rms10_pct": 100.0 * w.rms_error_10ms_n / force,
        "wipe_max_n": w.max_n,
        "contact_loss_s": w.contact_loss_s,
        "descend_rms_n": ms[1].rms_error_n,
        "max_tilt_deg": total.max_tilt_deg,
        "plates_moved_mm": {k: 1e3 * v for k, v in total.plate_displacement_m.items()},
        "dirt_removed_pct": removed,
        "arm_collisions": total.arm_collisions,
        "sim_s": total.sim_time_s,
        "wall_s": wall,
        "speed_ratio": total.sim_time_s / wall,
        "us_per_step": {k: 1e6 * v / steps for k, v in parts.items()},
    }


def random_strokes(n: int, seed: int) -> None:
    """Wipe ``n`` random table strokes; print the force RMS error (% of 10 N) per stroke."""
    rng = np.random.default_rng(seed)
    scene = Scene()
    z = scene.table.top_z_m
    pct, tilt, speed = [], [], []
    for _ in range(n):
        a = np.array([rng.uniform(0.42, 0.72), rng.uniform(-0.25, 0.25)])
        ang = rng.uniform(-math.pi, math.pi)
        b = np.clip(a + 0.1 * np.array([math.cos(ang), math.sin(ang)]), [0.4, -0.3], [0.74, 0.3])
        with World(scene, q0=Q_NOMINAL) as world:
            ctrl = HybridController(q_nominal=Q_NOMINAL)
            t0 = time.perf_counter()
            ms = [move_to(world, ctrl, [a[0], a[1], z + 0.02], DOWN), descend(world, ctrl, z, 10.0)]
            ms.append(wipe(world, ctrl, [b], 10.0))
            wall = time.perf_counter() - t0
        pct.append(10.0 * ms[2].rms_error_n)
        tilt.append(ms[2].max_tilt_contact_deg)
        speed.append(summarize(ms).sim_time_s / wall)
    print(f"random strokes (n={n}, seed={seed}): wipe RMS mean {np.mean(pct):.1f} % max "
          f"{np.max(pct):.1f} % | tilt max {np.max(tilt):.2f} deg | speed mean {np.mean(speed):.2f}x")
    print("  per stroke RMS %: " + " ".join(f"{v:.1f}" for v in pct))


def main() -> None:
    """Run the scenarios and print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--random", type=int, default=0, help="random table strokes to add")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if args.random:
        random_strokes(args.random, args.seed)
    for _ in range(args.repeat):
        for name in ("table", "plate", "path"):
            r = run(name)
            print(
                f"{r['scenario']:6s} F {r['setpoint_n']:5.2f} N | wipe RMS {r['wipe_rms_n']:.3f} N "
                f"({r['wipe_rms_pct']:.1f} %, 10 ms avg {r['wipe_rms10_pct']:.1f} %)"
                f" max {r['wipe_max_n']:.1f} N loss {r['contact_loss_s']:.3f} s"
                f" | descend RMS {r['descend_rms_n']:.3f} N | tilt {r['max_tilt_deg']:.2f} deg"
                f" | plates {np.round(list(r['plates_moved_mm'].values()), 2).tolist()} mm"
                f" | dirt {r['dirt_removed_pct']} | collisions {list(r['arm_collisions'])}"
                f" | sim {r['sim_s']:.2f} s wall {r['wall_s']:.2f} s speed {r['speed_ratio']:.2f}x"
            )
            print("        us/step: " + ", ".join(f"{k} {v:.0f}" for k, v in r["us_per_step"].items()))


if __name__ == "__main__":
    main()
