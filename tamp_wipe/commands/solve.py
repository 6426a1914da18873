"""`tamp-wipe solve`: plan, refine and execute a wipe problem in simulation."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from tamp_wipe.commands._common import (
    add_problem_argument,
    atomic_output,
    output_path,
    print_json,
    seed_value,
)
from tamp_wipe.core.errors import InvalidArgument


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `solve` sub-command."""
    from tamp_wipe.wipepath import FORMULATIONS

    p = sub.add_parser("solve", help="run the whole loop in simulation", description=__doc__)
    add_problem_argument(p)
    p.add_argument("--formulation", default="ordered", choices=FORMULATIONS, help="wipe-path formulation")
    p.add_argument("--oracle", action="store_true", help="plan from the problem's dirt, not the camera")
    p.add_argument("--rounds", type=int, default=None,
                   help="most observe-plan-wipe rounds (default 5 with the camera, 1 with --oracle)")
    p.add_argument("--seed", type=seed_value, default=0, help="random seed")
    p.add_argument("--epsilon", type=float, default=None, help="squared reach tolerance [m^2]")
    p.add_argument("--wipe-speed", type=float, default=0.1, help="sponge speed in contact [m/s]")
    p.add_argument("--force-limit", type=float, default=2.0, metavar="FACTOR",
                   help="a contact skill backs off and the loop plans again when the 10 ms mean "
                        "contact force exceeds FACTOR x its setpoint (default 2, > 1)")
    p.add_argument("--no-motion-planning", action="store_true", help="straight Cartesian free moves")
    p.add_argument("--gui", action="store_true", help="open pybullet's GUI (needs a display)")
    p.add_argument("--record", type=Path, default=None,
                   help="record the run to a .gif or .mp4 (one frame per 0.1 s simulated)")
    p.add_argument("--json", action="store_true", help="print only the JSON report")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve; exit 0 when every dirt is clean, 1 otherwise."""
    from tamp_wipe.loop.config import SolveConfig
    from tamp_wipe.loop.observe import camera_observer, oracle_observer
    from tamp_wipe.loop.run import run_solve
    from tamp_wipe.skills.guard import ForceGuard
    from tamp_wipe.task import load_problem
    from tamp_wipe.wipepath import WipePathConfig

    if not (0.0 < args.wipe_speed <= 0.5):
        raise InvalidArgument(f"--wipe-speed must be in (0, 0.5] m/s, got {args.wipe_speed}")
    if args.rounds is not None and args.rounds < 1:
        raise InvalidArgument(f"--rounds must be >= 1, got {args.rounds}")
    if not (args.force_limit > 1.0 and args.force_limit < float("inf")):
        raise InvalidArgument(f"--force-limit must be a finite factor > 1, got {args.force_limit}")
    guard = ForceGuard(limit_factor=args.force_limit)
    if args.record is not None:
        output_path(args.record, suffixes=(".gif", ".mp4"), inputs=(args.problem, args.domain))
    if args.gui:
        from tamp_wipe.sim.display import require_display

        require_display()
    problem = load_problem(args.problem, args.domain)
    wipe_config = WipePathConfig(epsilon=args.epsilon) if args.epsilon is not None else None
    config = SolveConfig(
        formulation=args.formulation,
        wipe_config=wipe_config,
        rounds=args.rounds or (1 if args.oracle else 5),
        seed=args.seed,
        gui=args.gui,
        plan_motion=not args.no_motion_planning,
        wipe_speed_mps=args.wipe_speed,
        force_guard=guard,
    )
    progress = None if args.json or not sys.stderr.isatty() else (lambda m: print(m, file=sys.stderr))
    observer = oracle_observer if args.oracle else camera_observer
    with contextlib.ExitStack() as outputs:
        record = None if args.record is None else outputs.enter_context(atomic_output(args.record))
        report = run_solve(problem, config, observer=observer, progress=progress, record=record)
    if args.record is not None and "recording" in report:
        report["recording"]["path"] = str(args.record)
    if args.json:
        print_json(report)
    else:
        _print_summary(report)
    return 0 if report["success"] else 1


def _print_summary(r: dict) -> None:
    print(f"{r['problem']}: {'success' if r['success'] else 'NOT achieved'}, "
          f"{r['dirt_removed_pct']:.1f} % removed in {r['rounds']} round(s)")
    for d in r["dirt"]:
        print(f"  {d['name']:>6} on {d['surface']:<8} {d['removed_pct']:6.1f} %")
    for u in r["unreachable"]:
        print(f"  unreachable: {u['dirt']} ({u['reason']}: {u['message']})")
    f = r["force"]
    for e in r.get("force_guard_events", []):
        print(f"  force guard: {e['skill']} on {e['surface']} at t = {e['time_s']:.2f} s, "
              f"{e['force_10ms_n']:.1f} N > {e['limit_n']:.1f} N")
    print(f"  force RMS error {f['rms_error_n']:.2f} N, max {f['max_n']:.2f} N "
          f"(10 ms mean {f.get('max_10ms_n', float('nan')):.2f} N); "
          f"tilt max {r['orientation_max_err_deg']:.2f} deg; sim {r['sim_time_s']:.1f} s "
          f"in {r['timing_s']['total']:.1f} s wall")
