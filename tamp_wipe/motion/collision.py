"""Collision world of a robot with its sponge, the table, the plates and extra boxes (python-fcl).

Geometry:
- Arm links: the convex hulls (trimesh) of the URDF collision meshes of the robot's chain
  (:mod:`tamp_wipe.motion.self_collision`), as ``fcl.Convex`` (GJK). A hull contains its
  mesh, so the check is conservative; the iiwa's hulls have 374-1148 faces against
  1157-3038 for the meshes and are 2-3x faster to test.
- Sponge: the scene's sponge box, in the robot's sponge link frame.
- Environment: the table box, the plate cylinders (standing on the table top), optional
  axis-aligned boxes (obstacles), and the floor (a thin slab below z = 0). Every environment
  shape is inflated by ``clearance_m`` (boxes grow by the clearance on every side, cylinders
  in radius and height), so "no contact with the inflated shapes" means "at least about
  ``clearance_m`` away".

Checks in :meth:`CollisionWorld.is_valid`:
- the arm's links and the sponge against the inflated environment (the sponge is skipped
  when ``allow_sponge_contact`` is set, for wiping), but the fixed base link;
- self-collision between the pairs derived from the robot's model
  (:func:`~tamp_wipe.motion.self_collision.self_collision_pairs`: every pair but adjacent
  ones and hull artefacts).

fcl's dynamic AABB-tree managers do the broad phase in C++ (one manager for the environment,
one per body for its self-collision partners), so a check runs only a handful of GJK queries.
A world is not thread-safe: queries move its fcl objects.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import fcl
import numpy as np
import numpy.typing as npt

from tamp_wipe.core.errors import InvalidArgument, InvalidScene
from tamp_wipe.core.scene import Scene
from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.motion.self_collision import body_names, link_hull, self_collision_pairs
from tamp_wipe.robots import RobotDescription, default_robot

if TYPE_CHECKING:
    import trimesh

FLOOR_THICKNESS_M = 0.1
"""Thickness of the floor slab under z = 0 [m]."""


@dataclass(frozen=True, slots=True)
class Box:
    """An axis-aligned box obstacle.

    Attributes:
        center_m: Centre (x, y, z) in the world [m].
        size_m: Extents (x, y, z) [m].
    """

    center_m: tuple[float, float, float]
    size_m: tuple[float, float, float]

    def __post_init__(self) -> None:
        """Validate the fields."""
        if len(self.center_m) != 3 or len(self.size_m) != 3:
            raise InvalidScene("box: center_m and size_m need 3 numbers each")
        if not all(math.isfinite(v) for v in self.center_m):
            raise InvalidScene(f"box: center_m must be finite, got {self.center_m!r}")
        if not all(v > 0.0 and math.isfinite(v) for v in self.size_m):
            raise InvalidScene(f"box: size_m must be positive, got {self.size_m!r}")


@dataclass(frozen=True, slots=True)
class CollisionConfig:
    """What the validity check demands.

    Attributes:
        clearance_m: Distance kept from the environment by arm links and sponge [m].
        floor: Whether the floor (z < 0) is an obstacle.
        self_collision: Whether to check non-adjacent arm bodies against each other.
    """

    clearance_m: float = 0.01
    floor: bool = True
    self_collision: bool = True

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not (self.clearance_m >= 0.0 and math.isfinite(self.clearance_m)):
            raise InvalidArgument(
                f"CollisionConfig: clearance_m must be >= 0, got {self.clearance_m!r}"
            )


class _Shape:
    """An fcl object with its bounding sphere (centre in the body frame, radius)."""

    __slots__ = ("obj", "center", "radius")

    def __init__(self, geom: fcl.CollisionGeometry, center: np.ndarray, radius: float):
        self.obj = fcl.CollisionObject(geom)
        self.center = np.asarray(center, dtype=float)
        self.radius = float(radius)


def _convex(mesh: trimesh.Trimesh) -> _Shape:
    faces = np.hstack([np.full((len(mesh.faces), 1), 3), mesh.faces]).ravel()
    geom = fcl.Convex(np.asarray(mesh.vertices, dtype=float), len(mesh.faces), faces)
    lo, hi = mesh.bounds
    center = 0.5 * (lo + hi)
    radius = float(np.max(np.linalg.norm(mesh.vertices - center, axis=1)))
    return _Shape(geom, center, radius)


def _box(size: npt.ArrayLike) -> _Shape:
    size_m = np.asarray(size, dtype=float)
    return _Shape(fcl.Box(*size_m), np.zeros(3), 0.5 * float(np.linalg.norm(size_m)))


def _cylinder(radius: float, height: float) -> _Shape:
    return _Shape(fcl.Cylinder(radius, height), np.zeros(3), math.hypot(radius, 0.5 * height))


def _place(shape: _Shape, R: np.ndarray, t: np.ndarray) -> None:
    shape.obj.setTransform(fcl.Transform(R, t))


def _bisection_order(n: int, include_start: bool) -> np.ndarray:
    """Indices n, then 1..n-1 in bisection order (midpoints first), then 0 if asked."""
    order = [n]
    seen = {0, n}
    queue = [(0, n)]
    while queue:
        nxt = []
        for a, b in queue:
            if b - a < 2:
                continue
            m = (a + b) // 2
            if m not in seen:
                seen.add(m)
                order.append(m)
            nxt += [(a, m), (m, b)]
        queue = nxt
    if include_start:
        order.append(0)
    return np.array(order, dtype=float)


def _manager(objs: Iterable[fcl.CollisionObject]) -> fcl.DynamicAABBTreeCollisionManager:
    mgr = fcl.DynamicAABBTreeCollisionManager()
    mgr.registerObjects(list(objs))
    mgr.setup()
    return mgr


class CollisionWorld:
    """Arm, sponge and environment geometry for one scene; answers validity queries.

    Args:
        scene: Table, plates and sponge.
        obstacles: Extra axis-aligned boxes.
        config: Clearance and which checks to run.
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
    """

    def __init__(
        self,
        scene: Scene,
        obstacles: Sequence[Box] = (),
        config: CollisionConfig | None = None,
        robot: RobotDescription | None = None,
    ) -> None:
        self.scene = scene
        self.obstacles = tuple(obstacles)
        self.config = config if config is not None else CollisionConfig()
        self.robot = robot if robot is not None else default_robot()
        self.chain = robot_chain(self.robot)
        names = body_names(self.robot)
        self.body_names: tuple[str, ...] = names
        self._rows = np.array([self.chain.link_index(n) for n in names])
        self._bodies = [_convex(link_hull(m)) for _, m in self.robot.collision_links]
        self._bodies.append(_box(scene.sponge.size_m))
        self._env, self._env_names = self._build_env(self.config.clearance_m)
        self._env_plain, _ = self._build_env(0.0)
        sponge = len(names) - 1
        objs = [b.obj for b in self._bodies]
        self._env_mgr = _manager(e.obj for e in self._env)
        # the base link is fixed: it is only checked against the arm itself
        first = 1 if names[0] == self.robot.base_link else 0
        self._first_moving = first
        self._robot_mgr = _manager(objs[first:])
        self._arm_mgr = _manager(objs[first:sponge])
        pairs: list[tuple[int, int]] = []
        if self.config.self_collision:
            index = {n: k for k, n in enumerate(names)}
            pairs = [(index[a], index[b]) for a, b in self_collision_pairs(self.robot, scene.sponge.size_m)]
        self._pairs = tuple(pairs)
        self._lipschitz = self._compute_lipschitz()
        self._siblings: dict[float, CollisionWorld] = {}
        # per body, a broad-phase manager of it and one of the bodies it must not touch
        # (manager-vs-manager queries skip python-fcl's slow callback type check)
        partners: dict[int, list[int]] = {}
        for i, j in pairs:
            partners.setdefault(i, []).append(j)
        self._self_checks = tuple(
            (_manager([objs[i]]), _manager(objs[j] for j in js))
            for i, js in sorted(partners.items())
        )

    def with_clearance(self, clearance_m: float) -> CollisionWorld:
        """The same scene, obstacles and checks with another clearance (cached) [m]."""
        key = round(float(clearance_m), 12)
        if key == round(self.config.clearance_m, 12):
            return self
        if key not in self._siblings:
            cfg = replace(self.config, clearance_m=key)
            self._siblings[key] = CollisionWorld(self.scene, self.obstacles, cfg, self.robot)
        return self._siblings[key]

    @property
    def max_point_speed_m_per_rad(self) -> float:
        """Bound L on how far any point of the arm or sponge moves per joint-space step [m/rad].

        For a joint step dq, no point moves farther than L * ||dq||_2. Per joint i, r_i bounds
        the distance from joint i to any point beyond it (distances between successive frame
        origins along the chain plus the body's radius about its frame); then
        |dx| <= sum_i r_i |dq_i| <= sqrt(sum_i r_i^2) ||dq||_2.
        """
        return self._lipschitz

    def _compute_lipschitz(self) -> float:
        chain = self.chain
        joint_rows = [i + 1 for i, j in enumerate(chain.joints) if j.kind == "revolute"]
        origins = chain.link_poses(np.zeros(chain.n_dof))[:, :3, 3]
        seg = np.linalg.norm(np.diff(origins, axis=0), axis=1)
        # distance along the chain from each link frame to the next ones
        along = np.concatenate(([0.0], np.cumsum(seg)))
        reach = [
            float(np.linalg.norm(b.center)) + b.radius for b in self._bodies
        ]  # farthest point of each body from its own frame origin
        r = []
        for row in joint_rows:
            r.append(
                max(
                    along[body_row] - along[row] + reach[k]
                    for k, body_row in enumerate(self._rows)
                    if body_row >= row
                )
            )
        return float(np.linalg.norm(r))

    def _build_env(self, c: float) -> tuple[list[_Shape], list[str]]:
        """Environment shapes inflated by ``c``, placed in the world, and their names."""
        out: list[_Shape] = []
        names: list[str] = []

        def add_box(name: str, center: Sequence[float], size: Sequence[float]) -> None:
            size_c = np.asarray(size, dtype=float) + 2.0 * c
            s = _box(size_c)
            _place(s, np.eye(3), np.asarray(center, dtype=float))
            out.append(s)
            names.append(name)

        t = self.scene.table
        add_box("table", t.center_m, t.size_m)
        for p in self.scene.plates:
            r, h = p.radius_m + c, p.height_m + 2.0 * c
            center = np.array([p.x_m, p.y_m, t.top_z_m + 0.5 * p.height_m])
            s = _cylinder(r, h)
            _place(s, np.eye(3), center)
            out.append(s)
            names.append(p.name)
        for k, b in enumerate(self.obstacles):
            add_box(f"box{k}", b.center_m, b.size_m)
        if self.config.floor:
            add_box("floor", (0.0, 0.0, -0.5 * FLOOR_THICKNESS_M), (10.0, 10.0, FLOOR_THICKNESS_M))
        return out, names

    def _poses(self, q: np.ndarray) -> np.ndarray:
        return self.chain.link_poses(q)[self._rows]

    def _place_all(self, poses: np.ndarray) -> None:
        for b, T in zip(self._bodies, poses, strict=True):
            b.obj.setRotation(T[:3, :3])
            b.obj.setTranslation(T[:3, 3])
        # the base (body 0) is fixed, but placing it keeps the code free of special cases

    def colliding_pairs(self, q: np.ndarray, allow_sponge_contact: bool = False) -> list[tuple[str, str]]:
        """Every checked pair in collision at ``q`` (environment shapes inflated); for debugging.

        Args:
            q: Joint positions (n_dof,) [rad].
            allow_sponge_contact: Skip sponge-environment pairs.

        Returns:
            (body, other) name pairs; an empty list means collision-free.
        """
        self._place_all(self._poses(q))
        req = fcl.CollisionRequest()
        found: list[tuple[str, str]] = []
        last = len(self._bodies) - (1 if allow_sponge_contact else 0)
        for bi in range(self._first_moving, last):
            for shape, name in zip(self._env, self._env_names, strict=True):
                if fcl.collide(self._bodies[bi].obj, shape.obj, req, fcl.CollisionResult()):
                    found.append((self.body_names[bi], name))
        for i, j in self._pairs:
            if fcl.collide(self._bodies[i].obj, self._bodies[j].obj, req, fcl.CollisionResult()):
                found.append((self.body_names[i], self.body_names[j]))
        return found

    def _valid_at(self, poses: np.ndarray, allow_sponge_contact: bool) -> bool:
        """Collision test of one configuration given its body poses (limits not checked)."""
        self._place_all(poses)
        mgr = self._arm_mgr if allow_sponge_contact else self._robot_mgr
        mgr.update()
        data = fcl.CollisionData()
        mgr.collide(self._env_mgr, data, fcl.defaultCollisionCallback)
        if data.result.is_collision:
            return False
        for body, partners in self._self_checks:
            body.update()
            partners.update()
            data = fcl.CollisionData()
            body.collide(partners, data, fcl.defaultCollisionCallback)
            if data.result.is_collision:
                return False
        return True

    def segment_valid(
        self,
        q_a: np.ndarray,
        q_b: np.ndarray,
        step_rad: float,
        allow_sponge_contact: bool = False,
        include_start: bool = False,
    ) -> bool:
        """Whether the straight joint-space segment from q_a to q_b is valid.

        States ``step_rad`` apart (at most) are checked, the end first and then in bisection
        order, so a blocked segment is usually rejected after a few checks.

        Args:
            q_a: Segment start (n_dof,) [rad] (checked only with ``include_start``).
            q_b: Segment end (n_dof,) [rad].
            step_rad: Largest joint-space distance between checked states [rad].
            allow_sponge_contact: Let the sponge touch the environment.
            include_start: Also check q_a.

        Returns:
            True when every checked state is valid.
        """
        q_a = np.asarray(q_a, dtype=float)
        q_b = np.asarray(q_b, dtype=float)
        n = max(1, math.ceil(float(np.linalg.norm(q_b - q_a)) / step_rad))
        ks = _bisection_order(n, include_start)
        qs = q_a + (ks / n)[:, None] * (q_b - q_a)
        lo, hi = self.chain.lower_rad, self.chain.upper_rad
        if ((qs < lo) | (qs > hi)).any():
            return False
        poses = self.chain.link_poses_batch(qs)[:, self._rows]
        for P in poses:
            if not self._valid_at(P, allow_sponge_contact):
                return False
        return True

    def is_valid(self, q: np.ndarray, allow_sponge_contact: bool = False) -> bool:
        """Whether ``q`` is within the joint limits and collision-free with clearance.

        Args:
            q: Joint positions (n_dof,) [rad].
            allow_sponge_contact: Let the sponge touch the environment (wiping).

        Returns:
            True when no checked pair collides.
        """
        q = np.asarray(q, dtype=float)
        if ((q < self.chain.lower_rad) | (q > self.chain.upper_rad)).any():
            return False
        return self._valid_at(self._poses(q), allow_sponge_contact)

    def min_distance(self, q: np.ndarray, allow_sponge_contact: bool = False) -> float:
        """Smallest distance from the moving arm links (and the sponge) to the true environment [m].

        Args:
            q: Joint positions (n_dof,) [rad].
            allow_sponge_contact: Leave the sponge out.

        Returns:
            The distance [m]; 0 or negative when touching (fcl's penetration estimate).
        """
        self._place_all(self._poses(q))
        last = len(self._bodies) - (1 if allow_sponge_contact else 0)
        best = math.inf
        req = fcl.DistanceRequest()
        for bi in range(self._first_moving, last):
            for shape in self._env_plain:
                res = fcl.DistanceResult()
                best = min(best, fcl.distance(self._bodies[bi].obj, shape.obj, req, res))
        return best
