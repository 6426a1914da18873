"""`tamp-wipe detect`: render the top-down camera in a problem's scene and detect the dirt.

The arm is parked out of view (``sim.layout.PARK_Q``). The detector sees only the rendered
image, its depth and the camera matrices, plus the plate names and nominal positions of the
problem (to name the plates it finds). ``timing_s.detect`` is the per-frame cost;
``detect_first_call`` includes one-off set-up (OpenCV tables, the camera's ray grid).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from tamp_wipe.commands._common import (
    add_config_argument,
    add_problem_argument,
    atomic_output,
    output_path,
    print_json,
    read_settings,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `detect` sub-command."""
    p = sub.add_parser(
        "detect",
        help="render the top-down camera and print the detected dirt",
        description=__doc__,
    )
    add_problem_argument(p)
    add_config_argument(p)
    p.add_argument("--out", type=Path, default=None, help="write an overlay image (.png or .jpg)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build the world, park the arm, render, detect, print."""
    out = None
    settings = read_settings(args).config
    camera, detector = settings.camera, settings.perception
    if args.out is not None:
        out = output_path(args.out, suffixes=(".png", ".jpg", ".jpeg"), inputs=(args.problem, args.domain))

    from tamp_wipe.perception import detect_dirt, save_overlay
    from tamp_wipe.sim.layout import PARK_Q
    from tamp_wipe.sim.world import World
    from tamp_wipe.task import load_problem

    problem = load_problem(args.problem, args.domain)
    scene = problem.scene
    hints = {p.name: (p.x_m, p.y_m) for p in scene.plates}
    with World(scene, q0=PARK_Q, camera=camera.placement) as world:
        t0 = time.perf_counter()
        image = world.render_top(camera.width_px, camera.height_px)
        render_s = time.perf_counter() - t0
    # The first detection in a process also builds OpenCV's colour tables and the camera's
    # ray grid; report it apart from the per-frame cost measured on a second run.
    first_s = detect_dirt(image, plate_hints=hints, config=detector).timing_s
    result = detect_dirt(image, plate_hints=hints, config=detector)
    if out is not None:
        with atomic_output(out) as tmp:
            save_overlay(tmp, image.rgb, result)

    if args.json:
        print_json(
            {
                "detections": [
                    {
                        "surface": b.surface,
                        "x": b.x_m,
                        "y": b.y_m,
                        "area_m2": b.area_m2,
                        "polygon": [list(xy) for xy in b.polygon],
                        "radius_m": b.radius_m,
                        "thickness": b.thickness,
                    }
                    for b in result.blobs
                ],
                "surfaces": [
                    {
                        "name": s.name,
                        "z": s.z_m,
                        "x": None if s.center_xy_m is None else s.center_xy_m[0],
                        "y": None if s.center_xy_m is None else s.center_xy_m[1],
                        "radius_m": s.radius_m,
                    }
                    for s in result.surfaces
                ],
                "timing_s": {
                    "render": render_s,
                    "detect": result.timing_s,
                    "detect_first_call": first_s,
                },
                "overlay": None if out is None else str(out),
            }
        )
        return 0
    plates = [s for s in result.surfaces if s.name != "table"]
    print(
        f"{len(result.blobs)} dirt blob(s) on {1 + len(plates)} surface(s) "
        f"(render {1e3 * render_s:.0f} ms, detect {1e3 * result.timing_s:.1f} ms)"
    )
    if result.blobs:
        head = ("#", "surface", "x [m]", "y [m]", "r [mm]", "area [cm2]", "thick")
        print("{:>3} {:<10} {:>8} {:>8} {:>7} {:>10} {:>6}".format(*head))
        for i, b in enumerate(result.blobs):
            print(
                f"{i:>3} {b.surface:<10} {b.x_m:>8.4f} {b.y_m:>8.4f} {1e3 * b.radius_m:>7.1f} "
                f"{1e4 * b.area_m2:>10.2f} {b.thickness:>6.2f}"
            )
    for s in plates:
        (cx, cy), r = s.center_xy_m or (float("nan"), float("nan")), s.radius_m or float("nan")
        print(f"    plate {s.name}: centre ({cx:.4f}, {cy:.4f}) m, radius {1e3 * r:.1f} mm")
    if out is not None:
        print(f"overlay written to {out}")
    return 0
