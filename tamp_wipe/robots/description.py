"""A robot as data: :class:`RobotDescription`, and :class:`Robot`, the plugin that ships one.

A description names the robot's URDF (arm plus welded sponge), its tool and sponge links,
where its base stands, its postures, the limits the planners and the controller respect,
and the controller-gain changes it needs. Position, velocity and effort limits are read
from the URDF; a description overrides the velocity or effort limits only where the URDF
is known to be wrong, and says why (:attr:`RobotDescription.limit_notes`). What follows from
the model rather than being written down (the kinematic chain, the collision hulls, the
self-collision pairs, the reach of the flat sponge) is computed from it in
:mod:`tamp_wipe.motion` and cached there.

Robots are entry points of the group ``tamp_wipe.robots`` (:mod:`tamp_wipe.robots.registry`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.robots.urdf import CollisionMesh, JointSpec, UrdfModel, read_urdf


def _ro(a: npt.ArrayLike) -> np.ndarray:
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class RobotDescription:
    """One arm with its sponge, as data.

    Attributes:
        name: Registry name (``iiwa14``).
        urdf_path: URDF of the arm with the sponge welded on (the simulator loads it,
            the kinematic chain is read from it).
        tool_link: Tool frame: the centre of the sponge's bottom face, z away from the flange.
        sponge_link: Link of the sponge box (the only link meant to touch surfaces).
        nominal_q: Posture the IK pulls toward and the controller's null space holds,
            sponge down above the table [rad].
        park_q: Posture out of the top camera's view, for observing [rad].
        acceleration_limits_rad_s2: Joint accelerations for trajectory timing [rad/s^2]
            (URDFs carry none).
        base_pose: Base (x [m], y [m], yaw [rad]) in the world; the URDF's root frame.
        velocity_limits_override_rad_s: Replaces the URDF's joint speeds (None: the URDF's).
        effort_limits_override_nm: Replaces the URDF's joint torques (None: the URDF's).
        limit_notes: Why each override is there (its source).
        gains: :class:`~tamp_wipe.control.gains.ControllerGains` fields this robot changes
            from their defaults (name -> value).
        self_collision_samples: Random configurations sampled to derive the self-collision
            pairs (:func:`tamp_wipe.motion.self_collision.self_collision_pairs`).
    """

    name: str
    urdf_path: Path
    tool_link: str
    sponge_link: str
    nominal_q: np.ndarray
    park_q: np.ndarray
    acceleration_limits_rad_s2: np.ndarray
    base_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    velocity_limits_override_rad_s: np.ndarray | None = None
    effort_limits_override_nm: np.ndarray | None = None
    limit_notes: str = ""
    gains: Mapping[str, float] = field(default_factory=dict)
    self_collision_samples: int = 3000

    def __post_init__(self) -> None:
        """Freeze the arrays and check every per-joint vector against the URDF's joints."""
        n = self.n_dof
        for name in ("nominal_q", "park_q", "acceleration_limits_rad_s2",
                     "velocity_limits_override_rad_s", "effort_limits_override_nm"):
            v = getattr(self, name)
            if v is None:
                continue
            arr = _ro(v).reshape(-1)
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise InvalidArgument(f"robot {self.name!r}: {name} must be {n} finite numbers, got {v!r}")
            object.__setattr__(self, name, arr)
        for name in ("acceleration_limits_rad_s2", "velocity_limits_rad_s", "effort_limits_nm"):
            if not np.all(getattr(self, name) > 0.0):
                raise InvalidArgument(f"robot {self.name!r}: {name} must be positive")
        for name in ("nominal_q", "park_q"):
            q = getattr(self, name)
            if np.any(q < self.lower_rad) or np.any(q > self.upper_rad):
                raise InvalidArgument(f"robot {self.name!r}: {name} is outside the joint limits")
        if len(self.base_pose) != 3 or not all(math.isfinite(v) for v in self.base_pose):
            raise InvalidArgument(f"robot {self.name!r}: base_pose must be 3 finite numbers (x, y, yaw)")
        if self.sponge_link not in self.urdf.links:
            raise InvalidArgument(f"{self.urdf_path}: no sponge link {self.sponge_link!r}")
        object.__setattr__(self, "gains", MappingProxyType(dict(self.gains)))

    @cached_property
    def urdf(self) -> UrdfModel:
        """The URDF, read once."""
        return read_urdf(Path(self.urdf_path))

    @cached_property
    def chain_joints(self) -> tuple[JointSpec, ...]:
        """Every joint from the root link to the tool link, fixed ones included."""
        return self.urdf.chain_joints(self.tool_link)

    @cached_property
    def arm_joints(self) -> tuple[JointSpec, ...]:
        """The revolute joints from base to tool: the arm's degrees of freedom."""
        return tuple(j for j in self.chain_joints if j.kind == "revolute")

    @property
    def arm_joint_names(self) -> tuple[str, ...]:
        """Names of the arm's joints, base to tool."""
        return tuple(j.name for j in self.arm_joints)

    @property
    def n_dof(self) -> int:
        """Number of arm joints."""
        return len(self.arm_joints)

    @property
    def base_link(self) -> str:
        """The URDF's root link (fixed to the world at :attr:`base_pose`)."""
        return self.urdf.root_link(self.tool_link)

    @cached_property
    def lower_rad(self) -> np.ndarray:
        """Lower joint limits from the URDF (n_dof,) [rad]."""
        return _ro([j.lower_rad for j in self.arm_joints])

    @cached_property
    def upper_rad(self) -> np.ndarray:
        """Upper joint limits from the URDF (n_dof,) [rad]."""
        return _ro([j.upper_rad for j in self.arm_joints])

    @cached_property
    def urdf_velocity_limits_rad_s(self) -> np.ndarray:
        """Joint speeds the URDF gives (n_dof,) [rad/s]."""
        return _ro([j.velocity_rad_s for j in self.arm_joints])

    @cached_property
    def urdf_effort_limits_nm(self) -> np.ndarray:
        """Joint torques the URDF gives (n_dof,) [N m]."""
        return _ro([j.effort_nm for j in self.arm_joints])

    @property
    def velocity_limits_rad_s(self) -> np.ndarray:
        """Joint speeds for trajectory timing (n_dof,) [rad/s]: the override, else the URDF's."""
        o = self.velocity_limits_override_rad_s
        return self.urdf_velocity_limits_rad_s if o is None else o

    @property
    def effort_limits_nm(self) -> np.ndarray:
        """Joint torques the controller may command (n_dof,) [N m]: the override, else the URDF's."""
        o = self.effort_limits_override_nm
        return self.urdf_effort_limits_nm if o is None else o

    @cached_property
    def collision_links(self) -> tuple[tuple[str, tuple[CollisionMesh, ...]], ...]:
        """The chain's links with collision meshes, base first, and their meshes.

        The sponge, a box the scene sizes, is not among them.
        """
        names = (self.base_link,) + tuple(j.child for j in self.chain_joints)
        return tuple(
            (n, self.urdf.collision_meshes[n])
            for n in names
            if n in self.urdf.collision_meshes and n != self.sponge_link
        )

    def base_transform(self) -> np.ndarray:
        """The base frame in the world (4, 4), from :attr:`base_pose`."""
        x, y, yaw = self.base_pose
        c, s = math.cos(yaw), math.sin(yaw)
        T = np.eye(4)
        T[:2, :2] = [[c, -s], [s, c]]
        T[:2, 3] = (x, y)
        return T


class Robot:
    """A robot plugin: an entry point of ``tamp_wipe.robots`` naming a subclass of this.

    Subclasses set :attr:`name` (the entry point's key), :attr:`summary` and :attr:`rank`
    (listing order) and implement :meth:`describe`.
    """

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    rank: ClassVar[int] = 0

    def describe(self) -> RobotDescription:
        """The robot's description (built once per process by the registry)."""
        raise NotImplementedError
