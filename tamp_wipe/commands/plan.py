"""`tamp-wipe plan`: the symbolic plan and its refinement (IK, motion, wipe paths), no simulation."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from tamp_wipe.commands._common import add_problem_argument, print_json, seed_value


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `plan` sub-command."""
    from tamp_wipe.wipepath import FORMULATIONS

    p = sub.add_parser("plan", help="symbolic plan and refinement, no simulation", description=__doc__)
    add_problem_argument(p)
    p.add_argument("--formulation", default="ordered", choices=FORMULATIONS, help="wipe-path formulation")
    p.add_argument("--seed", type=seed_value, default=0, help="random seed")
    p.add_argument("--no-motion-planning", action="store_true", help="skip OMPL for free moves")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan and refine; exit 0 when every dirt is planned for whole, 1 when some is out of reach.

    Out of reach: the sponge's footprint covers none of it (``unreachable``) or only part of
    it (``partially_covered``, with the share it covers), by the reach test of
    :mod:`tamp_wipe.motion.footprint`.
    """
    from tamp_wipe.loop.config import SolveConfig
    from tamp_wipe.loop.solve import refine
    from tamp_wipe.operators.contact_plan import plan_contact
    from tamp_wipe.operators.segments import plan_segments
    from tamp_wipe.sim.layout import PARK_Q
    from tamp_wipe.task import load_problem

    problem = load_problem(args.problem, args.domain)
    config = SolveConfig(
        formulation=args.formulation, seed=args.seed, plan_motion=not args.no_motion_planning
    )
    rp = refine(problem, problem.goal_scene, np.asarray(PARK_Q), config)
    out: dict[str, Any] = {
        "problem": problem.name,
        "plan": [list(a) for a in (rp.task_plan.actions if rp.task_plan else ())],
        "cost_mm": rp.task_plan.cost if rp.task_plan else 0,
        "task_planner": rp.task_plan.planner if rp.task_plan else None,
        "refinements": [
            {"action": list(r.action), "summary": r.summary,
             "end_q": None if r.end_q is None else np.round(r.end_q, 4).tolist()}
            for r in rp.refinements
        ],
        "unreachable": [
            {"dirt": k, "reason": f.reason, "message": f.message} for k, f in rp.unreachable.items()
        ],
        "left": [item._asdict() for item in problem.left],
        "partially_covered": [
            {"dirt": k, "covered_pct": 100.0 * v, "uncovered_pct": 100.0 * (1.0 - v)}
            for k, v in rp.partially_covered.items()
        ],
        "timing_s": {"task_planning": rp.task_planning_s, **(rp.context.timing_s if rp.context else {})},
    }
    if rp.context is not None:
        out["contact_segments"] = []
        for seg in plan_segments(rp.context):
            plan = plan_contact(rp.context, seg)  # cached by the refinement
            out["contact_segments"].append(
                {
                    "surface": seg.surface,
                    "dirt": list(seg.dirt),
                    "force_setpoint_n": plan.window.setpoint_n,
                    "strokes": [[s.start_xy.tolist(), s.end_xy.tolist(), s.contact] for s in plan.strokes],
                    "wipe_path_length_m": plan.wipe_path.length_m,
                    "covered_pct": {d.name: 100.0 * v for d, v in zip(plan.dirt, plan.covered, strict=True)},
                }
            )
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
    return 1 if rp.unreachable or rp.partially_covered else 0
