"""What a robot's URDF says: joints (frames, axes, limits), links and their collision meshes.

Read once per file (:func:`read_urdf`, cached) with the standard library's XML parser; the
kinematic chain (:mod:`tamp_wipe.motion.chain`), the robot description
(:class:`~tamp_wipe.robots.description.RobotDescription`) and the collision model all read
the same :class:`UrdfModel`. Mesh paths are resolved against the URDF's folder
(``package://`` prefixes are not supported: write paths relative to the file, or absolute).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import numpy.typing as npt

from tamp_wipe.core.errors import InvalidArgument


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


@dataclass(frozen=True, eq=False)
class JointSpec:
    """One URDF joint.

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


@dataclass(frozen=True, eq=False)
class CollisionMesh:
    """A link's collision mesh.

    Attributes:
        path: Mesh file (absolute).
        origin: Mesh frame in the link frame, (4, 4).
        scale: Per-axis scale of the mesh (3,).
    """

    path: Path
    origin: np.ndarray
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True, eq=False)
class UrdfModel:
    """The parts of a URDF this package uses.

    Attributes:
        path: The file.
        joints: Every joint, in file order.
        links: Every link name, in file order.
        collision_meshes: Link name -> its mesh collision geometries (links with none, or
            only primitive shapes, are absent).
    """

    path: Path
    joints: tuple[JointSpec, ...]
    links: tuple[str, ...]
    collision_meshes: dict[str, tuple[CollisionMesh, ...]]

    def chain_joints(self, tool_link: str) -> tuple[JointSpec, ...]:
        """The joints from the root link to ``tool_link``, fixed ones included, base first.

        Raises:
            InvalidArgument: No such link, or the joint graph has a cycle.
        """
        if tool_link not in self.links:
            raise InvalidArgument(f"{self.path}: no link {tool_link!r} (links: {', '.join(self.links)})")
        by_child = {j.child: j for j in self.joints}
        path: list[JointSpec] = []
        link = tool_link
        while link in by_child:
            j = by_child[link]
            path.append(j)
            link = j.parent
            if len(path) > len(self.joints):
                raise InvalidArgument(f"{self.path}: joint graph has a cycle")
        return tuple(reversed(path))

    def root_link(self, tool_link: str) -> str:
        """The root link of the chain that ends at ``tool_link``."""
        joints = self.chain_joints(tool_link)
        return joints[0].parent if joints else tool_link


def _floats(text: str | None, n: int, default: float = 0.0) -> list[float]:
    if text is None:
        return [default] * n
    vals = [float(v) for v in text.split()]
    if len(vals) != n:
        raise InvalidArgument(f"URDF: expected {n} numbers, got {text!r}")
    return vals


def _origin(el: ET.Element) -> np.ndarray:
    """The 4x4 transform of an element's ``<origin>`` child (identity when absent)."""
    T = np.eye(4)
    o = el.find("origin")
    if o is not None:
        T[:3, :3] = rpy_to_matrix(*_floats(o.get("rpy"), 3))
        T[:3, 3] = _floats(o.get("xyz"), 3)
    return T


def parse_joint(el: ET.Element) -> JointSpec:
    """One ``<joint>`` element.

    Raises:
        InvalidArgument: Unsupported joint type, missing parent or child, zero axis.
    """
    name = el.get("name", "")
    urdf_type = el.get("type", "")
    if urdf_type not in ("revolute", "continuous", "fixed"):
        raise InvalidArgument(f"URDF joint {name!r}: unsupported type {urdf_type!r}")
    parent = el.find("parent")
    child = el.find("child")
    if parent is None or child is None:
        raise InvalidArgument(f"URDF joint {name!r}: missing parent or child")
    ax = el.find("axis")
    axis = np.array(_floats(ax.get("xyz"), 3) if ax is not None else [1.0, 0.0, 0.0])
    if urdf_type == "fixed":  # a fixed joint's axis means nothing (often written as 0 0 0)
        axis = np.array([1.0, 0.0, 0.0])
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
        origin=_ro(_origin(el)),
        axis=_ro(axis),
        lower_rad=lower,
        upper_rad=upper,
        velocity_rad_s=vel,
        effort_nm=eff,
    )


def _meshes(link: ET.Element, folder: Path) -> tuple[CollisionMesh, ...]:
    out = []
    for col in link.findall("collision"):
        mesh = col.find("geometry/mesh")
        if mesh is None:
            continue
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            raise InvalidArgument(f"URDF link {link.get('name')!r}: package:// mesh paths are not supported")
        path = Path(name) if Path(name).is_absolute() else folder / name
        sx, sy, sz = _floats(mesh.get("scale"), 3, 1.0)
        out.append(CollisionMesh(path, _ro(_origin(col)), (sx, sy, sz)))
    return tuple(out)


@lru_cache(maxsize=16)
def read_urdf(path: Path) -> UrdfModel:
    """Read (once per path) the joints, links and collision meshes of a URDF.

    Args:
        path: The URDF file.

    Raises:
        InvalidArgument: The file cannot be read or parsed, or a joint is unsupported.
    """
    try:
        root = ET.parse(str(path)).getroot()
    except (OSError, ET.ParseError) as exc:
        raise InvalidArgument(f"{path}: cannot read URDF ({exc})") from None
    folder = Path(path).resolve().parent
    links = root.findall("link")
    return UrdfModel(
        path=Path(path),
        joints=tuple(parse_joint(el) for el in root.findall("joint")),
        links=tuple(el.get("name", "") for el in links),
        collision_meshes={
            el.get("name", ""): m for el in links if (m := _meshes(el, folder))
        },
    )
