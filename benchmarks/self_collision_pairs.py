"""How often each pair of arm bodies (links 0-7, sponge) collides in random configurations.

Usage: python benchmarks/self_collision_pairs.py [--n 30000] [--seed 1]

Uses the collision world's own geometry (convex hulls of the link meshes, the sponge box)
and tests every pair that is not adjacent along the chain. The pairs checked are derived
from such a sample (motion.self_collision.self_collision_pairs: all but adjacent pairs and
hull-only ones, links 5 and 7 on the iiwa).
"""

from __future__ import annotations

import argparse
import itertools
from collections import Counter

import fcl
import numpy as np

from tamp_wipe.core.scene import Scene
from tamp_wipe.motion.collision import CollisionWorld


def main() -> None:
    """Count collisions per body pair and print them."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=30000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    world = CollisionWorld(Scene())
    chain = world.chain
    names = world.body_names
    pairs = [(i, j) for i, j in itertools.combinations(range(len(names)), 2) if j > i + 1]
    counts: Counter[tuple[int, int]] = Counter()
    req = fcl.CollisionRequest()
    rng = np.random.default_rng(args.seed)
    for q in rng.uniform(chain.lower_rad, chain.upper_rad, size=(args.n, chain.n_dof)):
        world._place_all(world._poses(q))
        for i, j in pairs:
            a, b = world._bodies[i].obj, world._bodies[j].obj
            if fcl.collide(a, b, req, fcl.CollisionResult()):
                counts[(i, j)] += 1
    print(f"{args.n} random configurations, seed {args.seed}")
    for (i, j), c in sorted(counts.items()):
        print(f"  {names[i]} - {names[j]} (gap {j - i}): {c}")
    never = [f"{names[i][-1] if i < 8 else 's'}-{names[j][-1] if j < 8 else 's'}"
             for i, j in pairs if counts[(i, j)] == 0]
    print("never in collision:", ", ".join(never))


if __name__ == "__main__":
    main()
