"""`tamp-wipe paths`: plan a wipe path over one surface's dirt and print it."""

from __future__ import annotations

import argparse
import logging
from dataclasses import replace
from typing import Any

from tamp_wipe.commands._common import (
    add_config_argument,
    add_problem_argument,
    print_json,
    read_settings,
    seed_value,
    xy_pair,
)
from tamp_wipe.core.scene import TABLE


def _sci(value: float) -> str:
    """``1e-4`` for 0.0001, ``5e-4`` for 0.0005 (as the help text writes tolerances)."""
    mantissa, exponent = f"{value:e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `paths` sub-command."""
    from tamp_wipe.wipepath import DEFAULT_EPSILON, FORMULATIONS

    p = sub.add_parser(
        "paths",
        help="wipe path only (no simulation)",
        description="Plan a wipe path over the dirt centres of one surface, and show how much of "
        "each dirt the sponge's footprint can reach (the planner's reach test; JSON: "
        "footprint_reach). Exit 0 when the solver succeeded and every dirt centre is reached, "
        "1 otherwise, 2 on bad input.",
    )
    add_problem_argument(p)
    add_config_argument(p)
    p.add_argument("--formulation", "-f", required=True, metavar="F",
                   help=f"one of: {', '.join(FORMULATIONS)}")
    p.add_argument("--surface", default=TABLE,
                   help="surface whose dirt to plan over (default: table)")
    p.add_argument("--start", type=xy_pair, default=None, metavar="X,Y",
                   help="path start [m] (default: the scene's wipe start)")
    p.add_argument("--end", type=xy_pair, default=None, metavar="X,Y",
                   help="path end [m] (default: the scene's wipe end)")
    p.add_argument("--epsilon", type=float, default=None, metavar="E",
                   help="squared reach tolerance [m^2] (default: "
                   + ", ".join(f"{n} {_sci(e)}" for n, e in DEFAULT_EPSILON.items()) + ")")
    p.add_argument("--waypoints", type=int, default=None, metavar="N",
                   help="waypoints of the paper's formulations, start and end included "
                   "(default 20; needs N >= dirt + 2)")
    p.add_argument("--seed", type=seed_value, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load the problem, plan, print; 0 if solved with every dirt reached, else 1."""
    from tamp_wipe.api import load_problem, wipe_path
    from tamp_wipe.motion.footprint import patch_reach
    from tamp_wipe.wipepath import get_formulation

    formulation = get_formulation(args.formulation)
    if args.epsilon is not None and formulation.default_epsilon is None:
        logging.getLogger(__name__).warning("--epsilon is not used by %s", args.formulation)
    settings = read_settings(args).config
    config = settings.wipe_path
    changes: dict[str, Any] = {}
    if args.waypoints is not None:
        changes["n_waypoints"] = args.waypoints
    if args.epsilon is not None:
        changes["epsilon"] = args.epsilon
    config = replace(config, **changes)
    scene = load_problem(args.problem, args.domain).scene
    path = wipe_path(scene, args.surface, args.formulation, config=config,
                     start_xy=args.start, end_xy=args.end, seed=args.seed)
    dirt = scene.dirt_on(args.surface)
    ok = path.solved and path.pct_reached >= 100.0
    robot = settings.robot.description
    reach = [patch_reach(scene, d, robot) for d in dirt]  # the planner's reach test (arm and sponge)
    if args.json:
        out = path.to_json()
        out["surface"] = args.surface
        out["dirt"] = [d.name for d in dirt]
        out["footprint_reach"] = [r.to_json() for r in reach]
        print_json(out)
    else:
        names = [dirt[i].name for i in path.order]
        print(f"{path.formulation} on {args.surface}: {len(path.waypoints)} waypoints, "
              f"length {path.length_m:.4f} m (contact {path.contact_length_m:.4f} m), "
              f"sum sq steps {path.sum_sq_steps:.4f} m^2")
        print(f"reached {path.pct_reached:.1f} % of {len(dirt)} dirt; order {' '.join(names)}")
        cert = f", optimal (gap {path.gap:.1e})" if path.optimal else ""
        print(f"status {path.status}; solved {path.solved}{cert}; "
              f"solve time {path.solve_time_s:.4f} s")
        print("in reach of the sponge's footprint: "
              + ", ".join(f"{r.name} {100.0 * r.share:.0f} %" for r in reach))
    return 0 if ok else 1
