"""Serial kinematic chain read from a URDF: numeric FK, geometric Jacobian, CasADi FK.

The chain runs from the URDF's root link to a tool link (default: ``sponge_tip``, the centre
of the sponge's bottom face in ``assets/iiwa_sponge.urdf``). Fixed joints on the way are
folded in as constant transforms; revolute (and continuous) joints are the degrees of
freedom, in base-to-tool order. Poses are 4x4 homogeneous transforms in the world frame
(the URDF root frame: robot base at the origin, z up).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from tamp_wipe import ASSETS_DIR
from tamp_wipe.core.errors import InvalidArgument

DEFAULT_URDF = ASSETS_DIR / "iiwa_sponge.urdf"
"""The iiwa 14 with the welded sponge."""

TOOL_LINK = "sponge_tip"
"""Tool frame: centre of the sponge's bottom face, z pointing away from the flange."""

IIWA14_VELOCITY_LIMITS_RAD_S = np.deg2rad([85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0])
"""Rated joint speeds of the LBR iiwa 14 R820 (KUKA data sheet: 85, 85, 100, 75, 130, 135,
135 deg/s) [rad/s]. The URDF says 10 rad/s for every joint, which the real arm cannot do;
time parameterization uses these."""

IIWA14_ACCELERATION_LIMITS_RAD_S2 = np.array([5.0, 5.0, 6.0, 6.0, 8.0, 10.0, 10.0])
"""Joint accelerations for trajectory timing [rad/s^2].

KUKA publishes no joint acceleration limits for the iiwa 14 and the URDF has none, so these
are our own conservative choice: about the speed a joint reaches in a quarter of a second
(0.25 s to full rated speed on axes 1-4, a bit quicker on the light wrist). At these values
the inertial torque of the stretched-out arm (proximal axes, roughly 3-5 kg m^2) stays at a
few tens of N m, far below the rated 320/320/176/176/110/40/40 N m, which leaves the torque
controller headroom for gravity and tracking. Scale them in the timing config if needed.
"""

IIWA14_EFFORT_LIMITS_NM = np.array([320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0])
"""Rated joint torques of the LBR iiwa 14 R820 (KUKA data sheet) [N m]; the URDF says 300."""


def _ro(a: npt.ArrayLike) -> np.ndarray:
    """Return ``a`` as a read-only float array."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed axes x, y, z) to a rotation matrix.

    Args:
        roll: Rotation about x [rad].
        pitch: Rotation about y [rad].
        yaw: Rotation about z [rad].

    Returns:
        Rotation matrix Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3).
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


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
class JointSpec:
    """One URDF joint on the chain.

    Attributes:
        name: Joint name.
        kind: ``"revolute"`` (continuous joints too) or ``"fixed"``.
        parent: Parent link name.
        child: Child link name.
        origin: Child joint frame in the parent link frame at q = 0, (4, 4).
        axis: Unit rotation axis in the joint frame (3,).
        lower_rad: Lower position limit [rad] (-inf for continuous/fixed).
        upper_rad: Upper position limit [rad] (+inf for continuous/fixed).
        velocity_rad_s: URDF velocity limit [rad/s].
        effort_nm: URDF effort limit [N m].
    """

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower_rad: float = -math.inf
    upper_rad: float = math.inf
    velocity_rad_s: float = math.inf
    effort_nm: float = math.inf


def _floats(text: str | None, n: int, default: float = 0.0) -> list[float]:
    if text is None:
        return [default] * n
    vals = [float(v) for v in text.split()]
    if len(vals) != n:
        raise InvalidArgument(f"URDF: expected {n} numbers, got {text!r}")
    return vals


def _parse_joint(el: ET.Element) -> JointSpec:
    name = el.get("name", "")
    urdf_type = el.get("type", "")
    if urdf_type not in ("revolute", "continuous", "fixed"):
        raise InvalidArgument(f"URDF joint {name!r}: unsupported type {urdf_type!r}")
    parent = el.find("parent")
    child = el.find("child")
    if parent is None or child is None:
        raise InvalidArgument(f"URDF joint {name!r}: missing parent or child")
    origin = np.eye(4)
    o = el.find("origin")
    if o is not None:
        origin[:3, :3] = rpy_to_matrix(*_floats(o.get("rpy"), 3))
        origin[:3, 3] = _floats(o.get("xyz"), 3)
    ax = el.find("axis")
    axis = np.array(_floats(ax.get("xyz"), 3) if ax is not None else [1.0, 0.0, 0.0])
    if np.linalg.norm(axis) < 1e-12:
        raise InvalidArgument(f"URDF joint {name!r}: zero axis")
    axis = axis / np.linalg.norm(axis)
    lower, upper, vel, eff = -math.inf, math.inf, math.inf, math.inf
    lim = el.find("limit")
    if lim is not None:
        vel = float(lim.get("velocity", "inf"))
        eff = float(lim.get("effort", "inf"))
        if urdf_type == "revolute":
            lower = float(lim.get("lower", "0"))
            upper = float(lim.get("upper", "0"))
    return JointSpec(
        name=name,
        kind="fixed" if urdf_type == "fixed" else "revolute",
        parent=parent.get("link", ""),
        child=child.get("link", ""),
        origin=_ro(origin),
        axis=_ro(axis),
        lower_rad=lower,
        upper_rad=upper,
        velocity_rad_s=vel,
        effort_nm=eff,
    )


@dataclass(frozen=True, eq=False)
class KinematicChain:
    """A serial chain from a base link to a tool link.

    Attributes:
        base_link: Root link (world frame).
        tool_link: Tool link at the end of the chain.
        joints: Every joint from base to tool, fixed ones included, in order.
    """

    base_link: str
    tool_link: str
    joints: tuple[JointSpec, ...]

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
        out[0] = np.eye(4)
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
        out[:, 0] = np.eye(4)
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
        R = ca.DM.eye(3)
        p = ca.DM.zeros(3, 1)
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
    urdf_path: Path | str = DEFAULT_URDF, tool_link: str = TOOL_LINK
) -> KinematicChain:
    """Read the serial chain from the URDF's root link to ``tool_link``.

    Args:
        urdf_path: URDF file.
        tool_link: Last link of the chain.

    Returns:
        The chain.

    Raises:
        InvalidArgument: The file cannot be read, the tool link does not exist, or a joint
            on the way is of an unsupported type.
    """
    try:
        root = ET.parse(str(urdf_path)).getroot()
    except (OSError, ET.ParseError) as exc:
        raise InvalidArgument(f"{urdf_path}: cannot read URDF ({exc})") from None
    joints = [_parse_joint(el) for el in root.findall("joint")]
    by_child = {j.child: j for j in joints}
    links = [el.get("name", "") for el in root.findall("link")]
    if tool_link not in links:
        raise InvalidArgument(f"{urdf_path}: no link {tool_link!r} (links: {', '.join(links)})")
    path: list[JointSpec] = []
    link = tool_link
    while link in by_child:
        j = by_child[link]
        path.append(j)
        link = j.parent
        if len(path) > len(joints):
            raise InvalidArgument(f"{urdf_path}: joint graph has a cycle")
    return KinematicChain(base_link=link, tool_link=tool_link, joints=tuple(reversed(path)))


@lru_cache(maxsize=1)
def default_chain() -> KinematicChain:
    """The iiwa-with-sponge chain to ``sponge_tip``, parsed once and shared."""
    return load_chain(DEFAULT_URDF, TOOL_LINK)
