"""What the robot believes is dirty, each round: the oracle's view or the camera's.

An observer is ``observer(runtime, scene, round_index) -> (believed scene, info)``. The
camera observer parks the arm out of view, renders the top camera, detects dirt blobs with
:mod:`tamp_wipe.perception` (pixels in, blobs out) and turns each blob into a dirt patch
of the believed scene; the oracle reads the problem's (and the simulator's) ground truth.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable
from dataclasses import replace
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidScene
from tamp_wipe.core.scene import TABLE, DirtBlob, DirtPatch, Plate, Scene
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.timing import time_parameterize
from tamp_wipe.skills import follow_joint_path

PARK_TOLERANCE_RAD = 0.02
"""Joint distance from the park pose below which the arm counts as parked [rad]."""


def oracle_observer(runtime: Runtime, scene: Scene, round_index: int) -> tuple[Scene, dict[str, Any]]:
    """The problem's own dirt; after the first round, the patches the simulator says are not clean.

    This is ground truth (``--oracle``). A patch's stubbornness is scaled by the fraction of
    its dirt that remains, so the loop can tell whether wiping made progress.
    """
    if round_index == 0:
        return scene, {}
    clean = runtime.world.dirt_clean()
    removed = runtime.world.dirt_removed_pct()
    dirt = tuple(
        replace(d, stubbornness=max(1e-3, d.stubbornness * (1.0 - 0.01 * removed[d.name])))
        for d in scene.dirt
        if not clean[d.name]
    )
    return replace(scene, dirt=dirt), {}


def screen_goal(believed: Scene, truth: Scene, goal_dirt: Iterable[str]) -> tuple[Scene, dict[str, str]]:
    """The believed scene without the dirt that belongs to a patch the goal does not ask to clean.

    The oracle's patches carry the problem's names; the camera's blobs (``r1b2``) are matched
    to the problem's patches by place, as :mod:`tamp_wipe.loop.memory` matches them: same
    surface, centres closer than the larger radius. A blob is left out when it matches a
    patch outside the goal and no goal patch; one that matches no patch stays.

    Args:
        believed: What the observer saw.
        truth: The problem's scene (its dirty patches, with the names the goal uses).
        goal_dirt: Names of the patches the goal asks to clean.

    Returns:
        (the scene to plan for, perceived name -> the patch outside the goal it belongs to).
    """
    goal = set(goal_dirt)
    outside = [d for d in truth.dirt if d.name not in goal]
    if not outside:
        return believed, {}
    inside = [d for d in truth.dirt if d.name in goal]
    names = {d.name for d in truth.dirt}

    def near(a: DirtPatch, b: DirtPatch) -> bool:
        apart = math.hypot(a.x_m - b.x_m, a.y_m - b.y_m)
        return a.surface == b.surface and apart < max(a.radius_m, b.radius_m)

    keep: list[DirtPatch] = []
    left: dict[str, str] = {}
    for d in believed.dirt:
        if d.name in names:
            owner = None if d.name in goal else d.name
        elif any(near(d, g) for g in inside):
            owner = None
        else:
            owner = next((o.name for o in outside if near(d, o)), None)
        if owner is None:
            keep.append(d)
        else:
            left[d.name] = owner
    return replace(believed, dirt=tuple(keep)), left


def park(runtime: Runtime) -> None:
    """Drive the arm to the park pose (out of the camera's view) with the torque controller."""
    robot = runtime.controller.robot
    q = runtime.world.robot_state().q
    if float(np.max(np.abs(q - robot.park_q))) < PARK_TOLERANCE_RAD:
        return
    traj = time_parameterize(np.array([q, robot.park_q]), runtime.settings.motion.timing, robot=robot)
    runtime.log(follow_joint_path(runtime.world, runtime.controller, traj.t_s, traj.q, traj.dq,
                                  **runtime.settings.skills.follow_joint_path.kwargs()))


def blob_to_patch(blob: DirtBlob, name: str, plate: Plate | None) -> DirtPatch:
    """A dirt patch covering a blob: its centroid, the radius reaching its outline.

    On a plate the radius is capped so the patch stays on the plate.
    """
    r = blob.radius_m
    if blob.polygon:
        poly = np.asarray(blob.polygon)
        r = max(r, float(np.max(np.hypot(poly[:, 0] - blob.x_m, poly[:, 1] - blob.y_m))))
    if plate is not None:
        r = min(r, plate.radius_m - math.hypot(blob.x_m - plate.x_m, blob.y_m - plate.y_m))
    return DirtPatch(
        name=name,
        surface=blob.surface,
        x_m=blob.x_m,
        y_m=blob.y_m,
        radius_m=max(r, 1e-3),
        stubbornness=max(blob.thickness, 1e-3),
    )


def camera_observer(runtime: Runtime, scene: Scene, round_index: int) -> tuple[Scene, dict[str, Any]]:
    """Park, render, detect; the believed scene has the perceived plates and dirt.

    The frame passes through the camera's sensor model (``settings.camera.noise``) first.
    The detector gets the image, its depth and the camera matrices, plus the plate names
    and nominal positions of the problem (to name the discs it finds); never the dirt.
    """
    from tamp_wipe.perception import detect_dirt
    from tamp_wipe.sim.sensor import apply_sensor, frame_rng

    park(runtime)
    t0 = time.perf_counter()
    camera = runtime.settings.camera
    image = runtime.world.render_top(camera.width_px, camera.height_px)
    # What the camera delivers; round k is frame k of the run's noise.
    image = apply_sensor(image, camera.sensor, frame_rng(camera.noise_seed, round_index))
    t1 = time.perf_counter()
    hints = {p.name: (p.x_m, p.y_m) for p in scene.plates}
    # The workcell's table height is calibration, like the camera's matrices.
    detector = replace(runtime.settings.perception, table_top_z_prior_m=scene.table.top_z_m)
    result = detect_dirt(image, plate_hints=hints, config=detector)
    t2 = time.perf_counter()
    plates = []
    for s in result.surfaces:
        if s.name != TABLE and s.center_xy_m is not None:
            nominal = scene.plate(s.name)
            plates.append(replace(nominal, x_m=s.center_xy_m[0], y_m=s.center_xy_m[1]))
    seen = {p.name for p in plates}
    plates += [p for p in scene.plates if p.name not in seen]
    by_name = {p.name: p for p in plates}
    dirt: list[DirtPatch] = []
    skipped: list[str] = []
    base = replace(scene, plates=tuple(plates), dirt=())
    for k, blob in enumerate(result.blobs):
        patch = blob_to_patch(blob, f"r{round_index + 1}b{k + 1}", by_name.get(blob.surface))
        try:
            replace(base, dirt=(patch,))
        except InvalidScene as exc:
            skipped.append(str(exc))
            continue
        dirt.append(patch)
    info = {
        "blobs": len(result.blobs),
        "render_s": t1 - t0,
        "detect_s": t2 - t1,
        "perception_s": t2 - t0,
        "skipped": skipped,
        "seen": [
            {"name": d.name, "surface": d.surface, "x": d.x_m, "y": d.y_m, "radius_m": d.radius_m,
             "thickness": d.stubbornness}
            for d in dirt
        ],
    }
    return replace(base, dirt=tuple(dirt)), info
