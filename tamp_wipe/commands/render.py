"""`tamp-wipe render`: render the top-down camera image of a problem's scene, dirt included."""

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
from tamp_wipe.core.errors import InvalidArgument


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `render` sub-command."""
    p = sub.add_parser(
        "render",
        help="render the top-down camera image of a problem",
        description=__doc__.splitlines()[0].split(": ", 1)[1],
    )
    add_problem_argument(p)
    add_config_argument(p)
    p.add_argument("-o", "--output", type=Path, required=True, help="output image (.png)")
    p.add_argument("--width", type=int, default=None, help="image width [px] (default 640)")
    p.add_argument("--height", type=int, default=None, help="image height [px] (default 480)")
    p.add_argument("--wood", action="store_true", help="draw the table top as wood")
    p.add_argument("--json", action="store_true", help="print the camera matrices as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load the problem, build the world with the arm parked, render, write the PNG."""
    out = output_path(args.output, suffixes=(".png",), inputs=(args.problem, args.domain))
    camera = read_settings(args).config.camera
    width = camera.width_px if args.width is None else args.width
    height = camera.height_px if args.height is None else args.height
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise InvalidArgument(
            f"image size must be 16..4096 px per side, got {width}x{height}"
        )
    from PIL import Image

    from tamp_wipe.sim import Appearance, World
    from tamp_wipe.task import load_problem

    problem = load_problem(args.problem, args.domain)
    appearance = Appearance(wood=bool(args.wood))
    with World(problem.scene, appearance=appearance, camera=camera.placement) as world:
        t0 = time.perf_counter()
        image = world.render_top(width, height)
        render_s = time.perf_counter() - t0
    with atomic_output(out) as tmp:
        Image.fromarray(image.rgb).save(tmp)
    if args.json:
        print_json(
            {
                "output": str(out),
                "camera": {
                    "width": image.width,
                    "height": image.height,
                    "view_matrix": list(image.view_matrix),
                    "projection_matrix": list(image.projection_matrix),
                    "near_m": image.near_m,
                    "far_m": image.far_m,
                },
                "timing_s": {"render": render_s},
            }
        )
    return 0
