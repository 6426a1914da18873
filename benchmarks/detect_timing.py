"""Detection time per 640x480 frame through each camera preset: median over scenes and repeats.

Usage: python benchmarks/detect_timing.py [--scenes N] [--repeats R] [--seed S] [--threads T]

Renders N benchmark scenes with plates once (``experiments.perception.ROBUSTNESS_SAMPLER``),
passes each through every sensor preset (``sim.sensor.PRESETS``) and a 3 mm depth-noise
frame, and times ``detect_dirt`` R times on each (wall clock, the detector's own
``timing_s``). ``--threads`` sets OpenCV's thread count (default 1: one core, as a worker
of ``eval`` gets). Run it on a quiet machine: the target is 30 ms a frame (issue 13).
"""

from __future__ import annotations

import argparse
import statistics

import cv2

from tamp_wipe.experiments.perception import ROBUSTNESS_SAMPLER
from tamp_wipe.experiments.perception_effects import EFFECTS
from tamp_wipe.perception import detect_dirt, warm_up
from tamp_wipe.sim.sensor import PRESETS, apply_sensor, frame_rng
from tamp_wipe.sim.world import World


def main() -> None:
    """Print the median detection time per preset [ms]."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    cv2.setNumThreads(args.threads)
    depth3 = next(e for e in EFFECTS if e.label == "depth noise 3 mm").model
    models = dict(PRESETS) | {"depth noise 3 mm": depth3}
    times: dict[str, list[float]] = {name: [] for name in models}
    for i in range(args.scenes):
        seed = args.seed + i
        scene = ROBUSTNESS_SAMPLER.sample(seed)
        with World(scene) as world:
            clean = world.render_top()
        hints = {p.name: (p.x_m, p.y_m) for p in scene.plates}
        if i == 0:
            warm_up(clean)
        for name, model in models.items():
            image = apply_sensor(clean, model, frame_rng(seed, 0))
            for _ in range(args.repeats):
                times[name].append(detect_dirt(image, plate_hints=hints).timing_s)
    print(f"{args.scenes} scenes x {args.repeats} repeats, OpenCV threads {args.threads}")
    for name, ts in times.items():
        print(f"  {name:18s} median {1e3 * statistics.median(ts):6.1f} ms   max {1e3 * max(ts):6.1f} ms")


if __name__ == "__main__":
    main()
