"""Speed and agreement of the footprint reach test: the reach map, the per-patch test, the scene share.

Usage: python benchmarks/reach_benchmark.py [--scenes 300] [--seed 7] [--ik-checks 40]

Prints:
  - the time to build the reach map at the table's height (no cache) and to read it back;
  - the map's radii against exact IK: of ``--ik-checks`` random poses (centre 0.3-0.9 m from
    the base, any azimuth on the table's side, any heading), how many the map and IK agree on,
    and of those they disagree on, how far inside the map's margin they lie (the map's
    margin must hold them: it lies inside what IK solves);
  - the time of the reach test per patch (interior patches and patches near the inner limit);
  - on ``--scenes`` scenes of ``tamp-wipe eval e2e``'s distribution (1-5 table dirt, 0-3
    plates, one dirt each), the share whose every patch the footprint can cover whole, at
    least half, at all (the "geometric maximum" e2e reports), and the time it took.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time

import numpy as np

from tamp_wipe.core.errors import IKFailed
from tamp_wipe.core.scene import DirtPatch, Scene
from tamp_wipe.experiments.e2e import E2EExperiment
from tamp_wipe.motion.footprint import patch_reach, scene_reach
from tamp_wipe.motion.ik import default_solver, sponge_down_rotation
from tamp_wipe.motion.reach import REACH_MARGIN_M, build_reach_map, reach_map
from tamp_wipe.robots import default_robot
from tamp_wipe.task import RandomSceneConfig, random_scene

Q_NOMINAL = default_robot().nominal_q


def main() -> None:
    """Run the measurements and print them."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--ik-checks", type=int, default=40)
    args = ap.parse_args()
    z = Scene().table.top_z_m

    t0 = time.perf_counter()
    build_reach_map(z)
    print(f"reach map at z = {z:.3f} m: built in {time.perf_counter() - t0:.2f} s")
    with tempfile.TemporaryDirectory() as tmp:
        import os

        os.environ["TAMP_WIPE_CACHE_DIR"] = tmp
        from tamp_wipe.motion import reach as reach_mod

        reach_mod._cached_map.cache_clear()
        reach_map(z)
        reach_mod._cached_map.cache_clear()
        t0 = time.perf_counter()
        m = reach_map(z)
        print(f"read back from the disk cache in {1e3 * (time.perf_counter() - t0):.1f} ms")
        del os.environ["TAMP_WIPE_CACHE_DIR"]

    rng = np.random.default_rng(args.seed)
    agree, worst = 0, 0.0
    for _ in range(args.ik_checks):
        rho, phi, h = rng.uniform(0.3, 0.9), rng.uniform(-1.2, 1.2), rng.uniform(-math.pi, math.pi)
        xy = rho * np.array([math.cos(phi), math.sin(phi)])
        clear = float(m.clearance_m(xy, h)[0])
        try:
            default_solver().solve(np.array([*xy, z]), sponge_down_rotation(h), Q_NOMINAL)
            ik = True
        except IKFailed:
            ik = False
        if ik == (clear >= 0.0):
            agree += 1
        elif clear >= 0.0:  # the map says yes, IK says no: must lie within the margin
            worst = max(worst, clear)
    print(f"map against exact IK: {agree} of {args.ik_checks} agree; deepest map-only pose "
          f"{1e3 * worst:.1f} mm inside (margin {1e3 * REACH_MARGIN_M:.0f} mm)")

    scene = Scene()
    for label, xs in (("interior", (0.5, 0.6, 0.7)), ("near the inner limit", (0.37, 0.38, 0.39))):
        patches = [DirtPatch("d", "table", x, y, 0.02) for x in xs for y in (-0.1, 0.0, 0.1)]
        t0 = time.perf_counter()
        for p in patches:
            patch_reach(scene, p)
        print(f"reach test, {label}: {1e3 * (time.perf_counter() - t0) / len(patches):.1f} ms per patch")

    exp = E2EExperiment()
    opts = exp.options({"plates": (0, 3), "stubbornness_max": 3})
    counts = {"full": 0, "half": 0, "any": 0}
    t0 = time.perf_counter()
    for spec in exp.specs(opts, args.scenes, args.seed):
        p = spec.params
        sc = random_scene(p["n_table_dirt"], p["n_plates"], seed=p["scene_seed"],
                          config=RandomSceneConfig(dirt_per_plate=1, stubbornness=(1.0, 3.0)))
        low = min(r.share for r in scene_reach(sc).values())
        counts["full"] += low >= 1.0
        counts["half"] += low >= 0.5
        counts["any"] += low > 0.0
    dt = time.perf_counter() - t0
    n = args.scenes
    print(f"{n} e2e scenes (seed {args.seed}): every patch in reach whole {100 * counts['full'] / n:.1f} %, "
          f"at least half {100 * counts['half'] / n:.1f} %, at all {100 * counts['any'] / n:.1f} % "
          f"({1e3 * dt / n:.0f} ms per scene)")


if __name__ == "__main__":
    main()
