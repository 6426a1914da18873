"""The world's pybullet bodies: building robot, table, tiles, plates, basins, floor; poses.

Each function creates its bodies in the given physics client and returns their ids; none
keeps state. :func:`build_bodies` calls them in a fixed order (robot, table, plates, basins,
floor, table top), so body ids are the same in every run.

Dynamics. Inertias come from the URDF (``URDF_USE_INERTIA_FROM_FILE``), self-collision is
off, pybullet's artificial link damping is set to zero so the arm obeys ``M ddq + bias = tau``
up to the URDF's viscous joint damping (0.5 N m s/rad, kept as joint friction). Contacts are
Bullet's rigid ones (a 10 N press sinks the sponge by about 0.05 mm).

Basins. Each scene basin is a static open box (bottom and four walls, with collision)
holding visual-only water.

The table top is drawn as tiles of :data:`~tamp_wipe.sim.layout.TABLE_TILE_CELLS` cells
square, visual-only bodies of up to 16 quads each (see :mod:`tamp_wipe.sim.textures`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import TABLE, Basin, Plate, Scene, Table
from tamp_wipe.robots import RobotDescription
from tamp_wipe.sim._bullet import pybullet as p
from tamp_wipe.sim.appearance import Appearance
from tamp_wipe.sim.layout import TABLE_TILE_CELLS, WATER_BELOW_RIM_M
from tamp_wipe.sim.meshes import UNIT_CYLINDER_OBJ, unit_box_sides_obj, unit_quad_obj

_SHAPES_PER_BODY = 16
"""pybullet's limit on shapes in one visual shape array (more crash it)."""

Tile = tuple[int, int, int, int, int, int]
"""A textured tile: (body id, visual shape index or -1, row0, row1, col0, col1) of a map."""


class RobotBody(NamedTuple):
    """The loaded arm.

    Attributes:
        body_id: pybullet body id.
        link_names: Link index -> URDF link name (-1: the base).
        effort_limits_nm: Joint torque limits as pybullet read them from the URDF (n_dof,)
            [N m], read-only.
        joint_damping_nms: Viscous joint damping (n_dof,) [N m s/rad], read-only.
        arm_joints: pybullet joint indices of the arm's joints, base to tool.
        sponge_link: pybullet link index of the sponge.
        tip_link: pybullet link index of the tool frame.
    """

    body_id: int
    link_names: dict[int, str]
    effort_limits_nm: np.ndarray
    joint_damping_nms: np.ndarray
    arm_joints: tuple[int, ...]
    sponge_link: int
    tip_link: int


def build_robot(cid: int, robot: RobotDescription, sponge_friction: float) -> RobotBody:
    """Load a robot with its sponge at its base pose in torque mode (no motors, no artificial damping).

    Joints and links are found by their names in the description.

    Args:
        cid: pybullet physics client id.
        robot: The robot's description.
        sponge_friction: Lateral friction coefficient of the sponge link.

    Returns:
        The arm's body id, link names and indices, torque limits and joint damping.

    Raises:
        InvalidArgument: The loaded body lacks a joint or link the description names.
    """
    x, y, yaw = robot.base_pose
    robot_id = p.loadURDF(
        str(robot.urdf_path),
        basePosition=(x, y, 0.0),
        baseOrientation=p.getQuaternionFromEuler((0.0, 0.0, yaw)),
        useFixedBase=True,
        flags=p.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=cid,
    )
    n = p.getNumJoints(robot_id, physicsClientId=cid)
    link_names = {-1: robot.base_link}
    joint_index: dict[str, int] = {}
    for j in range(n):
        info = p.getJointInfo(robot_id, j, physicsClientId=cid)
        link_names[j] = info[12].decode()
        joint_index[info[1].decode()] = j
    link_index = {v: k for k, v in link_names.items()}
    missing = [nm for nm in robot.arm_joint_names if nm not in joint_index]
    missing += [nm for nm in (robot.sponge_link, robot.tool_link) if nm not in link_index]
    if missing:
        raise InvalidArgument(f"{robot.urdf_path}: pybullet finds no {', '.join(missing)}")
    arm_joints = tuple(joint_index[nm] for nm in robot.arm_joint_names)
    limits, damping = [], []
    for j in arm_joints:
        info = p.getJointInfo(robot_id, j, physicsClientId=cid)
        damping.append(info[6])
        limits.append(info[10])
    sponge_link, tip_link = link_index[robot.sponge_link], link_index[robot.tool_link]
    effort_limits = np.asarray(limits, dtype=np.float64)
    effort_limits.setflags(write=False)
    joint_damping = np.asarray(damping, dtype=np.float64)
    joint_damping.setflags(write=False)
    # Torque mode: no velocity motors; no artificial link damping (the URDF's joint
    # damping stays, as a physical joint friction).
    p.setJointMotorControlArray(
        robot_id, arm_joints, p.VELOCITY_CONTROL, forces=[0.0] * len(arm_joints), physicsClientId=cid
    )
    for link in range(-1, n):
        p.changeDynamics(robot_id, link, linearDamping=0.0, angularDamping=0.0, physicsClientId=cid)
    p.changeDynamics(robot_id, sponge_link, lateralFriction=sponge_friction, physicsClientId=cid)
    return RobotBody(
        robot_id, link_names, effort_limits, joint_damping, arm_joints, sponge_link, tip_link
    )


def build_table(
    cid: int, table: Table, side_rgb: Sequence[float], friction: float, mesh_dir: Path
) -> int:
    """The table box; its top is drawn by :func:`build_table_top`'s tiles.

    The box's own visual is the box without its top, in ``side_rgb`` (the clean colour of the
    map's first cell, what a single texture showed on the sides).

    Args:
        cid: pybullet physics client id.
        table: The scene's table.
        side_rgb: Colour of the sides, 3 floats in [0, 1].
        friction: Lateral friction coefficient of the table.
        mesh_dir: Folder the meshes are written to (kept until the world closes).

    Returns:
        The table's body id.
    """
    half = [0.5 * s for s in table.size_m]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
    sides_obj, quad_obj = mesh_dir / "box_sides.obj", mesh_dir / "quad.obj"
    sides_obj.write_text(unit_box_sides_obj(), encoding="utf-8")
    quad_obj.write_text(unit_quad_obj(), encoding="utf-8")
    vis = p.createVisualShape(
        p.GEOM_MESH, fileName=str(sides_obj), meshScale=list(table.size_m),
        rgbaColor=[*side_rgb, 1.0], physicsClientId=cid,
    )
    table_id = p.createMultiBody(
        baseMass=0.0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=list(table.center_m), physicsClientId=cid,
    )
    p.changeDynamics(table_id, -1, lateralFriction=friction, physicsClientId=cid)
    return table_id


def build_table_top(
    cid: int, table: Table, map_shape: tuple[int, int], mesh_dir: Path
) -> tuple[list[int], list[Tile]]:
    """The visual-only tile bodies of the table top (built last, so other body ids stay put).

    Args:
        cid: pybullet physics client id.
        table: The scene's table.
        map_shape: (rows, cols) of the table's dirt map [cells].
        mesh_dir: Folder holding ``quad.obj`` (written by :func:`build_table`).

    Returns:
        The tile bodies' ids, and every tile with its body, shape index and cells.
    """
    quad_obj = mesh_dir / "quad.obj"
    rows, cols = map_shape
    n = TABLE_TILE_CELLS
    tiles = [
        (r0, min(r0 + n, rows), c0, min(c0 + n, cols))
        for r0 in range(0, rows, n)
        for c0 in range(0, cols, n)
    ]
    sx, sy, sz = table.size_m
    top_ids: list[int] = []
    out: list[Tile] = []
    for g in range(0, len(tiles), _SHAPES_PER_BODY):
        group = tiles[g : g + _SHAPES_PER_BODY]
        vis = p.createVisualShapeArray(
            shapeTypes=[p.GEOM_MESH] * len(group),
            fileNames=[str(quad_obj)] * len(group),
            meshScales=[[sx * (c1 - c0) / cols, sy * (r1 - r0) / rows, 1.0]
                        for r0, r1, c0, c1 in group],
            visualFramePositions=[
                [sx * (0.5 * (c0 + c1) / cols - 0.5), sy * (0.5 * (r0 + r1) / rows - 0.5),
                 0.5 * sz]
                for r0, r1, c0, c1 in group
            ],
            rgbaColors=[[1.0, 1.0, 1.0, 1.0]] * len(group),
            physicsClientId=cid,
        )
        body = p.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis,
            basePosition=list(table.center_m), physicsClientId=cid,
        )
        top_ids.append(body)
        out += [(body, k, *tile) for k, tile in enumerate(group)]
    return top_ids, out


def build_plates(
    cid: int, plates: Sequence[Plate], top_z_m: float, friction: float
) -> dict[str, int]:
    """The loose plates, cylinders standing on the table top.

    Args:
        cid: pybullet physics client id.
        plates: The scene's plates.
        top_z_m: Height of the table top [m].
        friction: Lateral friction coefficient of every plate.

    Returns:
        Plate name -> body id.
    """
    out: dict[str, int] = {}
    for pl in plates:
        col = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=pl.radius_m, height=pl.height_m, physicsClientId=cid
        )
        vis = p.createVisualShape(
            p.GEOM_MESH, fileName=str(UNIT_CYLINDER_OBJ),
            meshScale=[pl.radius_m, pl.radius_m, pl.height_m], rgbaColor=[1, 1, 1, 1],
            physicsClientId=cid,
        )
        body = p.createMultiBody(
            baseMass=pl.mass_kg, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=[pl.x_m, pl.y_m, top_z_m + 0.5 * pl.height_m], physicsClientId=cid,
        )
        p.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=cid)
        out[pl.name] = body
    return out


def build_basin(cid: int, basin: Basin, appearance: Appearance) -> int:
    """A static open box on the floor (bottom + 4 walls, with collision), water inside.

    The water is a visual-only box up to :data:`~tamp_wipe.sim.layout.WATER_BELOW_RIM_M`
    under the rim.

    Args:
        cid: pybullet physics client id.
        basin: The scene's basin.
        appearance: Colours of the basin and the water.

    Returns:
        The basin's body id.
    """
    sx, sy, sz = basin.size_m
    t = basin.wall_m
    hx, hy = 0.5 * sx, 0.5 * sy
    boxes = [  # (half extents, centre) in the basin frame (origin on the floor)
        ((hx, hy, 0.5 * t), (0.0, 0.0, 0.5 * t)),
        ((0.5 * t, hy, 0.5 * sz), (hx - 0.5 * t, 0.0, 0.5 * sz)),
        ((0.5 * t, hy, 0.5 * sz), (-hx + 0.5 * t, 0.0, 0.5 * sz)),
        ((hx - t, 0.5 * t, 0.5 * sz), (0.0, hy - 0.5 * t, 0.5 * sz)),
        ((hx - t, 0.5 * t, 0.5 * sz), (0.0, -hy + 0.5 * t, 0.5 * sz)),
    ]
    water_top = max(sz - WATER_BELOW_RIM_M, 2.0 * t)
    water = ((hx - t, hy - t, 0.5 * (water_top - t)), (0.0, 0.0, 0.5 * (water_top + t)))
    col = p.createCollisionShapeArray(
        shapeTypes=[p.GEOM_BOX] * len(boxes),
        halfExtents=[list(h) for h, _ in boxes],
        collisionFramePositions=[list(c) for _, c in boxes],
        physicsClientId=cid,
    )
    a = appearance
    vis = p.createVisualShapeArray(
        shapeTypes=[p.GEOM_BOX] * (len(boxes) + 1),
        halfExtents=[list(h) for h, _ in boxes] + [list(water[0])],
        visualFramePositions=[list(c) for _, c in boxes] + [list(water[1])],
        rgbaColors=[[*a.basin_rgb, 1.0]] * len(boxes) + [[*a.water_rgb, 1.0]],
        physicsClientId=cid,
    )
    return p.createMultiBody(
        baseMass=0.0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
        basePosition=[basin.x_m, basin.y_m, 0.0], physicsClientId=cid,
    )


def build_floor(cid: int, table: Table, floor_rgb: Sequence[float] | None) -> int | None:
    """A visual-only floor around the table, as a frame (no overdraw under the table).

    TinyRenderer shades every pixel a triangle covers, so a floor under the whole table
    would cost as much as the table itself.

    Args:
        cid: pybullet physics client id.
        table: The scene's table.
        floor_rgb: Floor colour, 3 floats in [0, 1]; None for no floor.

    Returns:
        The floor's body id, or None without a floor.
    """
    if floor_rgb is None:
        return None
    hx, hy = 0.5 * table.size_m[0], 0.5 * table.size_m[1]
    reach = 2.0  # floor extent beyond the table edges [m]
    thick = 0.005
    parts = [  # (half extents, centre offset) of the four frame boards
        ((hx + reach, 0.5 * reach, thick), (0.0, hy + 0.5 * reach)),
        ((hx + reach, 0.5 * reach, thick), (0.0, -hy - 0.5 * reach)),
        ((0.5 * reach, hy, thick), (hx + 0.5 * reach, 0.0)),
        ((0.5 * reach, hy, thick), (-hx - 0.5 * reach, 0.0)),
    ]
    vis = p.createVisualShapeArray(
        shapeTypes=[p.GEOM_BOX] * 4,
        halfExtents=[list(h) for h, _ in parts],
        visualFramePositions=[[dx, dy, 0.0] for _, (dx, dy) in parts],
        rgbaColors=[[*floor_rgb, 1.0]] * 4,
        physicsClientId=cid,
    )
    return p.createMultiBody(
        baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=vis,
        basePosition=[table.center_m[0], table.center_m[1], -thick], physicsClientId=cid,
    )


def positions_m(cid: int, body_ids: Mapping[str, int]) -> dict[str, np.ndarray]:
    """Name -> current base position (3,) [m] of each body."""
    return {
        n: np.array(p.getBasePositionAndOrientation(b, physicsClientId=cid)[0])
        for n, b in body_ids.items()
    }


def yaws_rad(cid: int, body_ids: Mapping[str, int]) -> dict[str, float]:
    """Name -> current rotation about the world z axis [rad] of each body."""
    out = {}
    for n, b in body_ids.items():
        quat = p.getBasePositionAndOrientation(b, physicsClientId=cid)[1]
        out[n] = float(p.getEulerFromQuaternion(quat)[2])
    return out


class Bodies(NamedTuple):
    """Every body of one world.

    Attributes:
        robot: The arm.
        table_id: Body id of the table.
        plate_ids: Plate name -> body id.
        basin_ids: Basin name -> body id.
        floor_id: Body id of the floor, or None without one.
        top_ids: Body ids of the table top's tiles.
        tiles: Surface name -> the textured tiles its dirt map is drawn on.
    """

    robot: RobotBody
    table_id: int
    plate_ids: dict[str, int]
    basin_ids: dict[str, int]
    floor_id: int | None
    top_ids: list[int]
    tiles: dict[str, list[Tile]]


def build_bodies(
    cid: int,
    scene: Scene,
    appearance: Appearance,
    friction: Mapping[str, float],
    map_shapes: Mapping[str, tuple[int, int]],
    table_side_rgb: Sequence[float],
    mesh_dir: Path,
    robot: RobotDescription,
) -> Bodies:
    """Build every body of a scene, in a fixed order (the ids are the same in every run).

    Args:
        cid: pybullet physics client id.
        scene: The scene.
        appearance: Colours of basins, water and floor.
        friction: Per-body lateral friction (``"sponge"``, ``"table"``, ``"plate"``).
        map_shapes: Surface name -> (rows, cols) of its dirt map [cells].
        table_side_rgb: Colour of the table's sides, 3 floats in [0, 1].
        mesh_dir: Folder the meshes are written to (kept until the world closes).
        robot: The arm's description.

    Returns:
        The bodies' ids and the textured tiles of each surface.
    """
    arm = build_robot(cid, robot, friction["sponge"])
    table_id = build_table(cid, scene.table, table_side_rgb, friction["table"], mesh_dir)
    plate_ids = build_plates(cid, scene.plates, scene.table.top_z_m, friction["plate"])
    tiles: dict[str, list[Tile]] = {}
    for name, body in plate_ids.items():
        rows, cols = map_shapes[name]
        tiles[name] = [(body, -1, 0, rows, 0, cols)]
    basin_ids = {b.name: build_basin(cid, b, appearance) for b in scene.basins}
    floor_id = build_floor(cid, scene.table, appearance.floor_rgb)
    top_ids, tiles[TABLE] = build_table_top(cid, scene.table, map_shapes[TABLE], mesh_dir)
    return Bodies(arm, table_id, plate_ids, basin_ids, floor_id, top_ids, tiles)
