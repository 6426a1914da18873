"""`tamp-wipe detect`: find the dirt in the top-down camera's image: of a problem's scene, or from files.

``detect PROBLEM`` renders the scene with the arm parked out of view (the robot's ``park_q``),
passes the frame through the camera's sensor model (``--camera-noise``) and detects; the
detector sees only the image, its depth and the camera matrices, plus the plate names and
nominal positions of the problem (to name the plates it finds).

``detect --image rgb.png --camera camera.json [--depth depth.npy] [--plates plates.json]``
runs the same detector on files (no simulator, no problem): what ``tamp-wipe render
--depth --camera --plates`` writes, or a camera's own frame (docs/CAMERA_FILES.md has the
formats). Without ``--depth`` the depth is that of the table plane (``table_z_m`` of the
camera file) with the plates' discs of ``--plates`` on it.

``timing_s.detect`` is the per-frame cost; ``detect_first_call`` includes one-off set-up
(OpenCV tables, the camera's ray grid).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tamp_wipe.commands._common import (
    add_camera_noise_arguments,
    add_config_argument,
    add_problem_argument,
    atomic_output,
    output_path,
    print_json,
    read_settings,
    with_camera_noise,
)
from tamp_wipe.core.errors import InvalidArgument

if TYPE_CHECKING:
    from tamp_wipe.perception import DetectionResult, DetectorConfig
    from tamp_wipe.perception.detect import CameraImageLike


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `detect` sub-command."""
    p = sub.add_parser(
        "detect",
        help="detect the dirt in the top camera's image of a problem, or in image files",
        description=__doc__,
    )
    add_problem_argument(p, optional=True)
    add_config_argument(p)
    add_camera_noise_arguments(p)
    files = p.add_argument_group("detection from files (instead of PROBLEM)")
    files.add_argument("--image", type=Path, default=None, metavar="RGB.png",
                       help="colour image (8-bit PNG or JPEG)")
    files.add_argument("--camera", type=Path, default=None, metavar="CAMERA.json",
                       help="the camera: width, height, fx, fy, cx, cy, world_to_camera[, table_z_m]")
    files.add_argument("--depth", type=Path, default=None, metavar="DEPTH.npy",
                       help="depth along the optical axis: float metres or uint16 millimetres, 0 = missing")
    files.add_argument("--plates", type=Path, default=None, metavar="PLATES.json",
                       help="plate names and nominal centres (name, x, y[, radius_m, height_m])")
    p.add_argument("--out", type=Path, default=None, help="write an overlay image (.png or .jpg)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _check_mode(args: argparse.Namespace) -> None:
    """PROBLEM or --image with --camera, and only the options that go with the one chosen."""
    if args.image is not None and args.problem is not None:
        raise InvalidArgument("give a PROBLEM or --image files, not both")
    if args.image is None:
        given = [f"--{k}" for k in ("camera", "depth", "plates") if getattr(args, k) is not None]
        if args.problem is None:
            raise InvalidArgument("give a PROBLEM to render, or --image and --camera files")
        if given:
            raise InvalidArgument(f"{given[0]} goes with --image (detection from files), not with a PROBLEM")
        return
    if args.camera is None:
        raise InvalidArgument("--image needs --camera CAMERA.json (the camera's intrinsics and pose)")
    for flag, value in (("--camera-noise", args.camera_noise), ("--camera-seed", args.camera_seed),
                        ("--domain", args.domain)):
        if value is not None:
            raise InvalidArgument(f"{flag} goes with a rendered PROBLEM, not with --image files")


def run(args: argparse.Namespace) -> int:
    """Render (or read) the frame, detect, print."""
    _check_mode(args)
    out = None
    settings = with_camera_noise(read_settings(args).config, args)
    detector = settings.perception
    if args.out is not None:
        inputs = (args.problem, args.domain, args.image, args.depth, args.camera, args.plates)
        out = output_path(args.out, suffixes=(".png", ".jpg", ".jpeg"), inputs=inputs)
    if args.image is not None:
        image, hints, detector, read_s = _read_files(args, detector)
        timing = {"read": read_s}
    else:
        image, hints, detector, timing = _render(args, settings, detector)

    from tamp_wipe.perception import detect_dirt, save_overlay

    # The first detection in a process also builds OpenCV's colour tables and the camera's
    # ray grid; report it apart from the per-frame cost measured on a second run.
    first_s = detect_dirt(image, plate_hints=hints, config=detector).timing_s
    result = detect_dirt(image, plate_hints=hints, config=detector)
    if out is not None:
        with atomic_output(out) as tmp:
            save_overlay(tmp, image.rgb, result)
    timing.update(detect=result.timing_s, detect_first_call=first_s)
    if args.json:
        print_json({**result_json(result), "timing_s": timing, "overlay": None if out is None else str(out)})
    else:
        _print_table(result, timing, out)
    return 0


def _render(
    args: argparse.Namespace, settings: Any, detector: DetectorConfig
) -> tuple[CameraImageLike, dict[str, tuple[float, float]], DetectorConfig, dict[str, float]]:
    """The problem's scene rendered by the top camera, through its sensor model.

    Also the detector looking for the problem's table, and the timing [s].
    """
    from tamp_wipe.sim.sensor import apply_sensor, frame_rng
    from tamp_wipe.sim.world import World
    from tamp_wipe.task import load_problem

    camera = settings.camera
    scene = load_problem(args.problem, args.domain).scene
    hints = {p.name: (p.x_m, p.y_m) for p in scene.plates}
    with World(scene, camera=camera.placement, robot=settings.robot.description) as world:  # parked
        t0 = time.perf_counter()
        image = world.render_top(camera.width_px, camera.height_px)
        t1 = time.perf_counter()
    image = apply_sensor(image, camera.sensor, frame_rng(camera.noise_seed, 0))
    detector = replace(detector, table_top_z_prior_m=scene.table.top_z_m)
    return image, hints, detector, {"render": t1 - t0, "sensor": time.perf_counter() - t1}


def _read_files(
    args: argparse.Namespace, detector: DetectorConfig
) -> tuple[CameraImageLike, dict[str, tuple[float, float]] | None, DetectorConfig, float]:
    """The frame of the files, the plate hints of --plates, the detector looking for the file's table."""
    from tamp_wipe.perception.camera_file import read_frame, read_plates_json

    t0 = time.perf_counter()
    plates = read_plates_json(args.plates) if args.plates is not None else ()
    image, cam = read_frame(args.image, args.camera, args.depth, plates)
    if cam.table_z_m is not None:  # the file's table height is where the detector looks for it
        detector = replace(detector, table_top_z_prior_m=cam.table_z_m)
    hints = {p.name: (p.x_m, p.y_m) for p in plates} if args.plates is not None else None
    return image, hints, detector, time.perf_counter() - t0


def result_json(result: DetectionResult) -> dict[str, Any]:
    """``detections`` (per blob) and ``surfaces`` (per surface) of ``detect --json``."""
    return {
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
    }


def _print_table(result: DetectionResult, timing: Mapping[str, float], out: Path | None) -> None:
    plates = [s for s in result.surfaces if s.name != "table"]
    source = ", ".join(f"{k} {1e3 * v:.0f} ms" for k, v in timing.items() if k in ("render", "read"))
    print(
        f"{len(result.blobs)} dirt blob(s) on {1 + len(plates)} surface(s) "
        f"({source}, detect {1e3 * result.timing_s:.1f} ms)"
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
