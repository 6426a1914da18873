"""`tamp-wipe scene random`: write a random wipe problem (the paper's distribution)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from tamp_wipe.commands._common import atomic_output, output_path, seed_value
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.task import RandomSceneConfig, problem_to_pddl, random_scene
from tamp_wipe.task.problem_io import check_pddl_name


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `scene` sub-command."""
    p = sub.add_parser("scene", help="generate problems", description=__doc__)
    kinds = p.add_subparsers(dest="kind", metavar="KIND", parser_class=type(p))
    kinds.required = True
    r = kinds.add_parser("random", help="a random scene as a PDDL problem")
    r.add_argument("--dirt", type=int, default=5, help="dirt patches on the table (default 5)")
    r.add_argument("--plates", type=int, default=0, help="plates on the table (default 0)")
    r.add_argument("--dirt-per-plate", type=int, default=1, help="dirt patches per plate")
    r.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    r.add_argument("--radius-min", type=float, default=0.01, help="smallest dirt radius [m]")
    r.add_argument("--radius-max", type=float, default=0.025, help="largest dirt radius [m]")
    r.add_argument("--stubbornness-max", type=float, default=1.0,
                   help="stubbornness drawn uniformly from [1, this] (default 1)")
    r.add_argument("--min-gap", type=float, default=0.01,
                   help="smallest gap between two dirt patches [m] (default 0.01; a negative gap "
                        "lets patches overlap, for dense crumb fields)")
    r.add_argument("--robot", default=None, metavar="NAME",
                   help="the arm whose reach --in-reach tests (default iiwa14); an unknown name "
                        "lists the installed ones")
    r.add_argument("--in-reach", action="store_true",
                   help="draw again every dirt patch the robot's sponge cannot cover whole")
    r.add_argument("--name", default=None,
                   help="problem name: a letter, then letters, digits, '-' or '_' (default random-S)")
    r.add_argument("-o", "--output", type=Path, default=None, help="write here (default stdout)")
    r.add_argument("--force", action="store_true", help="overwrite an existing output file")
    r.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Sample the scene and write it."""
    name = check_pddl_name(args.name, "--name") if args.name is not None else f"random-{args.seed}"
    if not math.isfinite(args.min_gap):
        raise InvalidArgument(f"--min-gap must be a finite distance [m], got {args.min_gap}")
    cfg = RandomSceneConfig(
        min_gap_m=args.min_gap,
        radius_m=(args.radius_min, args.radius_max),
        dirt_per_plate=args.dirt_per_plate,
        stubbornness=(1.0, args.stubbornness_max),
        in_reach_only=args.in_reach,
        **({} if args.robot is None else {"robot": args.robot}),
    )
    out = None if args.output is None else output_path(args.output, suffixes=(".pddl",))
    if out is not None and out.exists() and not args.force:
        raise InvalidArgument(f"{out} exists; pass --force to overwrite it")
    scene = random_scene(args.dirt, args.plates, seed=args.seed, config=cfg)
    text = problem_to_pddl(scene, name)
    if out is None:
        sys.stdout.write(text)
        return 0
    with atomic_output(out, overwrite=args.force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return 0
