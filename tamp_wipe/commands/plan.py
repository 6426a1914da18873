"""`tamp-wipe plan`: the symbolic plan and its refinement (IK, motion, wipe paths), no simulation."""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

from tamp_wipe.commands._common import (
    add_config_argument,
    add_planner_argument,
    add_problem_argument,
    add_robot_argument,
    print_json,
    read_settings,
    seed_value,
    with_planner,
    with_robot,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `plan` sub-command."""
    from tamp_wipe.wipepath import FORMULATIONS

    p = sub.add_parser("plan", help="symbolic plan and refinement, no simulation", description=__doc__)
    add_problem_argument(p)
    add_config_argument(p)
    p.add_argument("--formulation", default=None, choices=FORMULATIONS,
                   help="wipe-path formulation (default ordered)")
    p.add_argument("--seed", type=seed_value, default=None, help="random seed (default 0)")
    add_planner_argument(p)
    add_robot_argument(p)
    p.add_argument("--no-motion-planning", action="store_true", help="skip OMPL for free moves")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan and refine; exit 0 when every dirt is planned for whole, 1 when some is out of reach.

    Out of reach: the sponge's footprint covers none of it (``unreachable``) or only part of
    it (``partially_covered``, with the share it covers), by the reach test of
    :mod:`tamp_wipe.motion.footprint`.
    """
    from tamp_wipe.api import load_problem, plan

    config = read_settings(args).config
    changes: dict[str, Any] = {}
    if args.formulation is not None:
        changes["formulation"] = args.formulation
    if args.seed is not None:
        changes["seed"] = args.seed
    if args.no_motion_planning:
        changes["plan_motion"] = False
    config = with_robot(with_planner(replace(config, **changes), args), args)
    report = plan(load_problem(args.problem, args.domain), config)
    out = report.to_json()
    if args.json:
        print_json(out)
    else:
        for r in out["refinements"]:
            print(f"{' '.join(r['action']):<28} {r['summary']}")
        for u in out["unreachable"]:
            print(f"unreachable: {u['dirt']} ({u['reason']}: {u['message']})")
        for p in out["partially_covered"]:
            print(f"partially covered: {p['dirt']} ({p['covered_pct']:.0f} % in reach of the sponge's "
                  f"footprint, {p['uncovered_pct']:.0f} % not)")
    return 0 if report.complete else 1
