"""Serial kinematic chain read from a URDF: numeric FK, geometric Jacobian, CasADi FK.

The chain runs from the URDF's root link to a tool link (a robot's: :func:`robot_chain`,
to the centre of its sponge's bottom face). Fixed joints on the way are folded in as
constant transforms; revolute (and continuous) joints are the degrees of freedom, in
base-to-tool order. Poses are 4x4 homogeneous transforms in the world frame, the root link
at the robot's base pose (z up). The URDF itself is read by :mod:`tamp_wipe.robots.urdf`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.robots import RobotDescription, default_robot
from tamp_wipe.robots.urdf import JointSpec, read_urdf, rpy_to_matrix

__all__ = ["JointSpec", "KinematicChain", "axis_angle_matrix", "load_chain", "robot_chain", "rpy_to_matrix"]

def _ro(a: npt.ArrayLike) -> np.ndarray:
    """Return ``a`` as a read-only float array."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation about a unit axis (Rodrigues' formula).

    Args:
        axis: Unit rotation axis (3,).
        angle: Rotation angle [rad].

    Returns:
        Rotation matrix, shape (3, 3).
    """
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    return np.array(
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    )


@dataclass(frozen=True, eq=False)
class KinematicChain:
    """A serial chain from a base link to a tool link.

    Attributes:
        base_link: Root link (world frame).
        tool_link: Tool link at the end of the chain.
        joints: Every joint from base to tool, fixed ones included, in order.
        base_in_world: Pose of the base link in the world (4, 4).
    """

    base_link: str
    tool_link: str
    joints: tuple[JointSpec, ...]
    base_in_world: np.ndarray = field(default_factory=lambda: _ro(np.eye(4)))

    @cached_property
    def movable(self) -> tuple[JointSpec, ...]:
        """The revolute joints, base to tool."""
        return tuple(j for j in self.joints if j.kind == "revolute")

    @property
    def n_dof(self) -> int:
        """Number of revolute joints."""
        return len(self.movable)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the revolute joints, base to tool."""
        return tuple(j.name for j in self.movable)

    @cached_property
    def link_names(self) -> tuple[str, ...]:
        """Base link then each joint's child link; indexes :meth:`link_poses`."""
        return (self.base_link,) + tuple(j.child for j in self.joints)

    @cached_property
    def lower_rad(self) -> np.ndarray:
        """Lower joint limits (n_dof,) [rad]."""
        return _ro([j.lower_rad for j in self.movable])

    @cached_property
    def upper_rad(self) -> np.ndarray:
        """Upper joint limits (n_dof,) [rad]."""
        return _ro([j.upper_rad for j in self.movable])

    @cached_property
    def velocity_limits_rad_s(self) -> np.ndarray:
        """URDF velocity limits (n_dof,) [rad/s]."""
        return _ro([j.velocity_rad_s for j in self.movable])

    @cached_property
    def effort_limits_nm(self) -> np.ndarray:
        """URDF effort limits (n_dof,) [N m]."""
        return _ro([j.effort_nm for j in self.movable])

    def link_index(self, link: str) -> int:
        """Index of ``link`` in :attr:`link_names`.

        Raises:
            InvalidArgument: The link is not on the chain (the message lists the links).
        """
        try:
            return self.link_names.index(link)
        except ValueError:
            raise InvalidArgument(
                f"link {link!r} is not on the chain (links: {', '.join(self.link_names)})"
            ) from None

    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.n_dof,):
            raise InvalidArgument(f"q must have {self.n_dof} entries, got {q.size}")
        return q

    @cached_property
    def _local_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per-joint A, B, C with local(q) = A + sin(q) B + (1 - cos(q)) C, and q indices.

        For a joint with origin O and axis a (skew matrix K), Rodrigues' formula gives
        O Rot(a, q) = O + sin(q) O K + (1 - cos(q)) O K^2; fixed joints have B = C = 0.
        """
        n = len(self.joints)
        A = np.zeros((n, 4, 4))
        B = np.zeros((n, 4, 4))
        C = np.zeros((n, 4, 4))
        idx = np.full(n, -1, dtype=int)
        k = 0
        for i, j in enumerate(self.joints):
            A[i] = j.origin
            if j.kind == "revolute":
                x, y, z = j.axis
                K = np.zeros((4, 4))
                K[:3, :3] = [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]
                B[i] = j.origin @ K
                C[i] = j.origin @ K @ K
                idx[i] = k
                k += 1
        return A, B, C, idx

    @cached_property
    def _revolute_rows(self) -> np.ndarray:
        """Rows of :meth:`link_poses` that are the child links of the revolute joints."""
        return np.array([i + 1 for i, j in enumerate(self.joints) if j.kind == "revolute"])

    @cached_property
    def _revolute_axes(self) -> np.ndarray:
        """Joint axes of the revolute joints in their joint frames (n_dof, 3)."""
        return _ro([j.axis for j in self.movable])

    def link_poses(self, q: np.ndarray) -> np.ndarray:
        """World poses of every link on the chain.

        Args:
            q: Joint positions (n_dof,) [rad].

        Returns:
            (len(link_names), 4, 4) transforms, ordered as :attr:`link_names`.
        """
        q = self._check_q(q)
        A, B, C, idx = self._local_terms
        qq = np.where(idx >= 0, q[np.maximum(idx, 0)], 0.0)
        local = A + np.sin(qq)[:, None, None] * B + (1.0 - np.cos(qq))[:, None, None] * C
        out = np.empty((len(self.joints) + 1, 4, 4))
        out[0] = self.base_in_world
        T = out[0]
        for i in range(len(self.joints)):
            T = np.dot(T, local[i], out=out[i + 1])
        return out

    def link_poses_batch(self, qs: np.ndarray) -> np.ndarray:
        """World poses of every link for many configurations at once.

        Args:
            qs: Joint positions (B, n_dof) [rad].

        Returns:
            (B, len(link_names), 4, 4) transforms.
        """
        qs = np.asarray(qs, dtype=float)
        if qs.ndim != 2 or qs.shape[1] != self.n_dof:
            raise InvalidArgument(f"qs must be (B, {self.n_dof}), got shape {qs.shape}")
        A, B, C, idx = self._local_terms
        qq = np.where(idx >= 0, qs[:, np.maximum(idx, 0)], 0.0)  # (B, J)
        local = A + np.sin(qq)[..., None, None] * B + (1.0 - np.cos(qq))[..., None, None] * C
        out = np.empty((qs.shape[0], len(self.joints) + 1, 4, 4))
        out[:, 0] = self.base_in_world
        for i in range(len(self.joints)):
            np.matmul(out[:, i], local[:, i], out=out[:, i + 1])
        return out

    def fk(self, q: np.ndarray, link: str | None = None) -> np.ndarray:
        """World pose of the tool link (or of ``link``).

        Args:
            q: Joint positions (n_dof,) [rad].
            link: A link on the chain; default the tool link.

        Returns:
            (4, 4) homogeneous transform [m].
        """
        poses = self.link_poses(q)
        return poses[-1] if link is None else poses[self.link_index(link)]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian of the tool frame in the world frame.

        Args:
            q: Joint positions (n_dof,) [rad].

        Returns:
            (6, n_dof): rows 0-2 map joint rates to the tool origin's linear velocity
            [m/rad], rows 3-5 to its angular velocity [1].
        """
        return self.jacobian_from_poses(self.link_poses(q))

    def jacobian_from_poses(self, poses: np.ndarray) -> np.ndarray:
        """Tool Jacobian (6, n_dof) from :meth:`link_poses` output (saves a second FK)."""
        child = poses[self._revolute_rows]
        # A joint's rotation leaves its own axis and origin fixed: read them off the child.
        w = np.einsum("nij,nj->ni", child[:, :3, :3], self._revolute_axes)
        r = poses[-1, :3, 3] - child[:, :3, 3]
        J = np.empty((6, w.shape[0]))
        J[0] = w[:, 1] * r[:, 2] - w[:, 2] * r[:, 1]
        J[1] = w[:, 2] * r[:, 0] - w[:, 0] * r[:, 2]
        J[2] = w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]
        J[3:] = w.T
        return J

    def casadi_fk_expr(self, q: ca.SX | ca.MX, link: str | None = None) -> tuple:
        """Symbolic world pose of the tool link (or ``link``) as CasADi expressions.

        Args:
            q: Symbolic joint positions (n_dof x 1), SX or MX.
            link: A link on the chain; default the tool link.

        Returns:
            (position (3x1), rotation (3x3)) expressions of the same type as ``q``.
        """
        stop = len(self.joints) if link is None else self.link_index(link)
        R = ca.DM(self.base_in_world[:3, :3])
        p = ca.DM(self.base_in_world[:3, 3])
        k = 0
        for j in self.joints[:stop]:
            Ro = ca.DM(j.origin[:3, :3])
            po = ca.DM(j.origin[:3, 3])
            p = p + R @ po
            R = R @ Ro
            if j.kind == "revolute":
                x, y, z = (float(v) for v in j.axis)
                c: Any = ca.cos(q[k])
                s: Any = ca.sin(q[k])
                t = 1 - c
                Rj = ca.vertcat(
                    ca.horzcat(t * x * x + c, t * x * y - s * z, t * x * z + s * y),
                    ca.horzcat(t * x * y + s * z, t * y * y + c, t * y * z - s * x),
                    ca.horzcat(t * x * z - s * y, t * y * z + s * x, t * z * z + c),
                )
                R = R @ Rj
                k += 1
        return p, R

    @cached_property
    def casadi_fk(self) -> ca.Function:
        """CasADi function ``fk(q) -> (p, R)``: tool position (3x1) [m], rotation (3x3).

        Built once from SX expressions; call it with numbers or with SX/MX symbols.
        """
        q = ca.SX.sym("q", self.n_dof)
        p, R = self.casadi_fk_expr(q)
        return ca.Function("fk_tool", [q], [p, R], ["q"], ["p", "R"])


def load_chain(
    urdf_path: Path | str, tool_link: str, base_in_world: np.ndarray | None = None
) -> KinematicChain:
    """Read the serial chain from the URDF's root link to ``tool_link``.

    Args:
        urdf_path: URDF file.
        tool_link: Last link of the chain.
        base_in_world: Pose of the root link in the world (4, 4); default the identity.

    Returns:
        The chain.

    Raises:
        InvalidArgument: The file cannot be read, the tool link does not exist, or a joint
            on the way is of an unsupported type.
    """
    urdf = read_urdf(Path(urdf_path))
    joints = urdf.chain_joints(tool_link)
    base = np.eye(4) if base_in_world is None else np.asarray(base_in_world, dtype=float)
    return KinematicChain(
        base_link=urdf.root_link(tool_link), tool_link=tool_link, joints=joints,
        base_in_world=_ro(base),
    )


def robot_chain(robot: RobotDescription | None = None) -> KinematicChain:
    """The chain of ``robot`` from its base to its tool link, placed at its base pose.

    Default :func:`~tamp_wipe.robots.default_robot`; parsed once per robot and shared.
    """
    return _chain_of(robot if robot is not None else default_robot())


@lru_cache(maxsize=8)
def _chain_of(robot: RobotDescription) -> KinematicChain:
    return load_chain(robot.urdf_path, robot.tool_link, robot.base_transform())
