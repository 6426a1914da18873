"""`tamp-wipe solve`: plan, refine and execute a wipe problem in simulation."""

from __future__ import annotations

import argparse
import contextlib
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tamp_wipe.commands._common import (
    add_camera_noise_arguments,
    add_config_argument,
    add_planner_argument,
    add_problem_argument,
    add_robot_argument,
    atomic_output,
    output_path,
    print_json,
    progress_lines,
    read_settings,
    seed_value,
    with_camera_noise,
    with_planner,
    with_robot,
)
from tamp_wipe.core.errors import InvalidArgument

if TYPE_CHECKING:
    from tamp_wipe.loop.config import SolveConfig


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `solve` sub-command."""
    from tamp_wipe.wipepath import FORMULATIONS

    p = sub.add_parser("solve", help="run the whole loop in simulation", description=__doc__)
    add_problem_argument(p)
    add_config_argument(p)
    p.add_argument("--formulation", default=None, choices=FORMULATIONS,
                   help="wipe-path formulation (default ordered)")
    p.add_argument("--oracle", action="store_true", help="plan from the problem's dirt, not the camera")
    p.add_argument("--rounds", type=int, default=None,
                   help="most observe-plan-wipe rounds (default 5 with the camera, 1 with --oracle)")
    p.add_argument("--seed", type=seed_value, default=None, help="random seed (default 0)")
    p.add_argument("--epsilon", type=float, default=None, help="squared reach tolerance [m^2]")
    p.add_argument("--wipe-speed", type=float, default=None,
                   help="top sponge speed in contact [m/s] (default 0.25)")
    p.add_argument("--force-limit", type=float, default=None, metavar="FACTOR",
                   help="a contact skill backs off and the loop plans again when the 10 ms mean "
                        "contact force exceeds FACTOR x its setpoint (default 2, > 1)")
    add_planner_argument(p)
    add_robot_argument(p)
    add_camera_noise_arguments(p)
    p.add_argument("--no-motion-planning", action="store_true", help="straight Cartesian free moves")
    p.add_argument("--gui", action="store_true", help="open pybullet's GUI (needs a display)")
    p.add_argument("--record", type=Path, default=None,
                   help="record the run to a .gif or an .mp4 (H.264, plays in browsers); one frame "
                        "per 0.1 s simulated")
    p.add_argument("--json", action="store_true", help="print only the JSON report")
    p.set_defaults(func=run)


def solve_config(args: argparse.Namespace) -> SolveConfig:
    """The run's settings: ``--config``'s file (or the defaults), then the options given.

    The oracle observer (``--oracle``, or ``observer = "oracle"`` in the file) runs one round
    unless ``--rounds`` or the file's ``rounds`` say otherwise, as the camera runs five.

    Raises:
        InvalidArgument: A bad settings file or option value.
    """
    settings = read_settings(args)
    config = settings.config
    if args.wipe_speed is not None and not (0.0 < args.wipe_speed <= 0.5):
        raise InvalidArgument(f"--wipe-speed must be in (0, 0.5] m/s, got {args.wipe_speed}")
    if args.rounds is not None and args.rounds < 1:
        raise InvalidArgument(f"--rounds must be >= 1, got {args.rounds}")
    if args.force_limit is not None and not (1.0 < args.force_limit < float("inf")):
        raise InvalidArgument(f"--force-limit must be a finite factor > 1, got {args.force_limit}")
    if args.epsilon is not None and not (0.0 < args.epsilon < float("inf")):
        raise InvalidArgument(f"--epsilon must be a positive squared distance [m^2], got {args.epsilon}")
    changes: dict[str, Any] = {}
    if args.oracle:
        changes["observer"] = "oracle"
    oracle = args.oracle or config.observer == "oracle"
    if oracle and args.rounds is None and "rounds" not in settings.keys:
        changes["rounds"] = 1
    options = {"formulation": args.formulation, "rounds": args.rounds, "seed": args.seed,
               "wipe_speed_mps": args.wipe_speed}
    changes.update({k: v for k, v in options.items() if v is not None})
    if args.epsilon is not None:
        changes["wipe_path"] = replace(config.wipe_path, epsilon=args.epsilon)
    if args.force_limit is not None:
        changes["force_guard"] = replace(config.force_guard, limit_factor=args.force_limit)
    if args.no_motion_planning:
        changes["plan_motion"] = False
    if args.gui:
        changes["gui"] = True
    return with_robot(with_camera_noise(with_planner(replace(config, **changes), args), args), args)


def run(args: argparse.Namespace) -> int:
    """Solve; exit 0 when every dirt is clean, 1 otherwise."""
    from tamp_wipe.api import load_problem, solve

    config = solve_config(args)
    if args.record is not None:
        output_path(args.record, suffixes=(".gif", ".mp4"), inputs=(args.problem, args.domain))
    if config.gui:
        from tamp_wipe.sim.display import require_display

        require_display()
    problem = load_problem(args.problem, args.domain)
    progress = progress_lines(args)
    with contextlib.ExitStack() as outputs:
        record = None if args.record is None else outputs.enter_context(atomic_output(args.record))
        report = solve(problem, config, progress=progress, record=record)
    if args.record is not None and report.recording is not None:
        report = replace(report, recording=replace(report.recording, path=str(args.record)))
    if args.json:
        print_json(report.to_json())
    else:
        _print_summary(report.to_json())
    return 0 if report.success else 1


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
