"""`tamp-wipe render`: render the top-down camera image of a problem's scene, dirt included.

The image is what the camera delivers: the renderer's frame through the sensor model
(``--camera-noise``; ``ideal`` is the renderer's exact frame). ``--depth depth.npy`` also
writes the depth [m] the camera measured, ``--camera camera.json`` its intrinsics, pose and
the table's height, ``--plates plates.json`` the problem's plates: the files
``tamp-wipe detect --image`` reads (docs/CAMERA_FILES.md).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from pathlib import Path

import numpy as np

from tamp_wipe.commands._common import (
    add_camera_noise_arguments,
    add_config_argument,
    add_problem_argument,
    atomic_output,
    output_path,
    print_json,
    read_settings,
    same_file,
    with_camera_noise,
)
from tamp_wipe.core.errors import InvalidArgument


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `render` sub-command."""
    p = sub.add_parser(
        "render",
        help="render the top-down camera image of a problem",
        description=__doc__.split(": ", 1)[1],
    )
    add_problem_argument(p)
    add_config_argument(p)
    p.add_argument("-o", "--output", type=Path, required=True, help="output image (.png)")
    p.add_argument("--width", type=int, default=None, help="image width [px] (default 640)")
    p.add_argument("--height", type=int, default=None, help="image height [px] (default 480)")
    p.add_argument("--wood", action="store_true", help="draw the table top as wood")
    add_camera_noise_arguments(p)
    p.add_argument("--depth", type=Path, default=None, metavar="DEPTH.npy",
                   help="also write the depth: (H, W) float64 metres along the optical axis, 0 = missing")
    p.add_argument("--camera", type=Path, default=None, metavar="CAMERA.json",
                   help="also write the camera: width, height, fx, fy, cx, cy, world_to_camera, table_z_m")
    p.add_argument("--plates", type=Path, default=None, metavar="PLATES.json",
                   help="also write the problem's plates: name, x, y, radius_m, height_m")
    p.add_argument("--json", action="store_true", help="print the camera matrices as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Load the problem, build the world with the arm parked, render, write the files."""
    inputs = (args.problem, args.domain)
    out = output_path(args.output, suffixes=(".png",), inputs=inputs)
    extra = {"depth": (args.depth, (".npy",)), "camera": (args.camera, (".json",)),
             "plates": (args.plates, (".json",))}
    files = {k: output_path(path, suffixes=sfx, inputs=inputs) for k, (path, sfx) in extra.items()
             if path is not None}
    paths = [out, *files.values()]
    for i, a in enumerate(paths):
        if any(same_file(a, b) for b in paths[:i]):
            raise InvalidArgument(f"{a}: named for two outputs")
    settings = with_camera_noise(read_settings(args).config, args)
    camera = settings.camera
    width = camera.width_px if args.width is None else args.width
    height = camera.height_px if args.height is None else args.height
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise InvalidArgument(
            f"image size must be 16..4096 px per side, got {width}x{height}"
        )
    from PIL import Image

    from tamp_wipe.perception.camera import CameraModel
    from tamp_wipe.perception.camera_file import camera_json, plates_json
    from tamp_wipe.sim import Appearance, World
    from tamp_wipe.sim.sensor import apply_sensor, frame_rng
    from tamp_wipe.task import load_problem

    problem = load_problem(args.problem, args.domain)
    appearance = Appearance(wood=bool(args.wood))
    with World(problem.scene, appearance=appearance, camera=camera.placement,
               robot=settings.robot.description) as world:
        t0 = time.perf_counter()
        image = world.render_top(width, height)
        render_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    image = apply_sensor(image, camera.sensor, frame_rng(camera.noise_seed, 0))
    sensor_s = time.perf_counter() - t0
    model = CameraModel.from_matrices(image.view_matrix, image.projection_matrix, image.width, image.height)
    table = problem.scene.table
    (tx, ty), (sx, sy) = table.center_m[:2], table.size_m[:2]
    corners = [(tx + a * sx / 2, ty + b * sy / 2) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    cam_json = camera_json(model, table_z_m=table.top_z_m, table_polygon_m=corners, near_m=image.near_m,
                           far_m=image.far_m)
    with contextlib.ExitStack() as stack:  # every file appears, or none
        tmp = stack.enter_context(atomic_output(out))
        Image.fromarray(image.rgb).save(tmp, format="PNG")
        if "depth" in files:
            with stack.enter_context(atomic_output(files["depth"])).open("wb") as fh:
                np.save(fh, np.asarray(image.depth_m, dtype=np.float64), allow_pickle=False)
        for key, obj in (("camera", cam_json), ("plates", plates_json(problem.scene.plates))):
            if key in files:
                stack.enter_context(atomic_output(files[key])).write_text(
                    json.dumps(obj, indent=2) + "\n", encoding="utf-8")
    if args.json:
        print_json(
            {
                "output": str(out),
                "files": {k: str(v) for k, v in files.items()},
                "camera": {
                    "width": image.width,
                    "height": image.height,
                    "view_matrix": list(image.view_matrix),
                    "projection_matrix": list(image.projection_matrix),
                    "near_m": image.near_m,
                    "far_m": image.far_m,
                    "noise": camera.noise,
                    "noise_seed": camera.noise_seed,
                },
                "timing_s": {"render": render_s, "sensor": sensor_s},
            }
        )
    return 0
