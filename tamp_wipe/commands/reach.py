"""`tamp-wipe reach`: draw where on the table a robot can wipe, from its model.

The blue band is where the sponge's centre can be held flat on the table top (the robot's
reach map at the table's height, :mod:`tamp_wipe.motion.reach`), the green region where its
footprint reaches (the planner's reach test, :mod:`tamp_wipe.motion.footprint`), so a user
can place the table or the base before writing problems. With PROBLEM, its table and its
table dirt, each patch coloured by the reach test (green: whole, orange: in part, red: not
at all); without, the default table. ``--json`` prints the shares of the table top in reach
and each patch's test.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.commands._common import (
    add_config_argument,
    add_problem_argument,
    add_robot_argument,
    atomic_output,
    output_path,
    print_json,
    read_settings,
    with_robot,
)

GRID_M = 0.005
"""Spacing of the table-top points the shares are counted on [m]."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `reach` sub-command."""
    p = sub.add_parser(
        "reach",
        help="draw where on the table a robot can wipe (flat sponge, footprint)",
        description=__doc__.split(": ", 1)[1],
    )
    add_problem_argument(p, optional=True)
    add_robot_argument(p)
    add_config_argument(p)
    p.add_argument("-o", "--output", type=Path, required=True, help="output image (.png)")
    p.add_argument("--json", action="store_true",
                   help="print the shares in reach and each patch's test as JSON")
    p.set_defaults(func=run)


def table_shares(
    scene: Any, robot: Any, footprint: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> dict[str, float]:
    """Shares of the table top [%] where the sponge centre is held flat, and that its footprint reaches.

    Counted on points :data:`GRID_M` apart: a centre point needs the reach map (heading
    tangential to the base, as strokes run there) inside the table's edge margin; a
    footprint point lies between the footprint's edge (``footprint``: azimuths, inner and
    outer radii, :func:`~tamp_wipe.experiments.e2e_report.footprint_edge`) interpolated at
    its azimuth.
    """
    from tamp_wipe.core.scene import TABLE
    from tamp_wipe.motion.reach import reach_map
    from tamp_wipe.motion.sweep import surface_bounds

    t = scene.table
    (cx, cy), (sx, sy) = t.center_m[:2], t.size_m[:2]
    xs = np.arange(cx - 0.5 * sx + 0.5 * GRID_M, cx + 0.5 * sx, GRID_M)
    ys = np.arange(cy - 0.5 * sy + 0.5 * GRID_M, cy + 0.5 * sy, GRID_M)
    gx, gy = np.meshgrid(xs, ys)
    xy = np.column_stack((gx.ravel(), gy.ravel()))
    for p in scene.plates:  # the table under a plate is no table top to wipe
        xy = xy[np.hypot(xy[:, 0] - p.x_m, xy[:, 1] - p.y_m) > p.radius_m]
    az = np.arctan2(xy[:, 1], xy[:, 0])
    rho = np.hypot(xy[:, 0], xy[:, 1])
    _, lo, hi = surface_bounds(scene, TABLE)
    inset = np.all((xy >= lo) & (xy <= hi), axis=1)
    flat = inset & reach_map(scene.surface_top_z_m(TABLE), robot).contains(xy, az + 0.5 * math.pi)
    rays, f_in, f_out = footprint
    ok = ~np.isnan(f_in)
    foot = np.zeros(len(xy), dtype=bool)
    if ok.any():
        lo_r = np.interp(az, rays[ok], f_in[ok], left=np.nan, right=np.nan)
        hi_r = np.interp(az, rays[ok], f_out[ok], left=np.nan, right=np.nan)
        foot = (rho >= lo_r) & (rho <= hi_r)
    n = max(len(xy), 1)
    return {"flat_centre_pct": 100.0 * float(flat.sum()) / n, "footprint_pct": 100.0 * float(foot.sum()) / n}


def run(args: argparse.Namespace) -> int:
    """Load the problem (or the default scene), draw the robot's reach on its table."""
    inputs = (args.problem, args.domain) if args.problem is not None else ()
    out = output_path(args.output, suffixes=(".png",), inputs=inputs)
    settings = with_robot(read_settings(args).config, args)
    robot = settings.robot.description

    from tamp_wipe.core.scene import Scene
    from tamp_wipe.experiments.e2e_report import REACH_PLOT_STEP_DEG, footprint_edge, plot_reach
    from tamp_wipe.motion.footprint import scene_reach
    from tamp_wipe.task import load_problem

    scene = load_problem(args.problem, args.domain).scene if args.problem is not None else Scene()
    reach = scene_reach(scene, robot)
    patches = [{"dirt": d.name, "surface": d.surface, "x_m": d.x_m, "y_m": d.y_m, "radius_m": d.radius_m,
                "reach": reach[d.name].kind, "covered_pct": 100.0 * reach[d.name].share} for d in scene.dirt]
    title = f"where {robot.name} wipes flat on this table"
    if patches:
        title += " (and the problem's table dirt)"
    edge = footprint_edge(scene, robot, REACH_PLOT_STEP_DEG)  # ~3 s of reach tests: once, for both
    with atomic_output(out) as tmp:
        plot_reach(tmp, patches, REACH_PLOT_STEP_DEG, robot, scene=scene, title=title, footprint=edge)
    shares = table_shares(scene, robot, edge)
    if args.json:
        t = scene.table
        table = {"center_m": list(t.center_m[:2]), "size_m": list(t.size_m[:2]), "top_z_m": t.top_z_m}
        dirt = [{k: p[k] for k in ("dirt", "surface", "reach", "covered_pct")} for p in patches]
        print_json({"robot": robot.name, "output": str(out), **shares, "table": table, "dirt": dirt})
    else:
        print(f"{robot.name}: sponge centre flat on {shares['flat_centre_pct']:.1f} % of the table top, "
              f"footprint on {shares['footprint_pct']:.1f} %")
        for p in patches:
            print(f"  {p['dirt']} on {p['surface']}: {p['reach']} ({p['covered_pct']:.0f} % coverable)")
        print(f"reach map written to {out}")
    return 0
