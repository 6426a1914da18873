"""``panda``: the Franka Emika Panda of ``pybullet_data`` with the sponge on its flange.

The URDF is built at first use from ``pybullet_data/franka_panda/panda.urdf``: the hand, its
fingers and the grasp target are taken off, a rigid sponge box (the iiwa's: 0.08 x 0.065 x
0.065 m, 0.2 kg) is welded on the flange link ``panda_link8`` with its top face on the
flange, the tool frame ``sponge_tip`` at the centre of its bottom face, and the meshes'
``package://`` paths are made absolute. The file is kept under
:func:`tamp_wipe.core.cache.cache_dir` (a private temporary folder without one), named by a
hash of the source, so a changed ``pybullet_data`` makes a new one.

Kinematics and simulation load; the rest of the pipeline (gains, reach, postures over the
table) is not yet tuned or measured for this arm (issue 16).
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path

import numpy as np

from tamp_wipe.core.cache import cache_dir
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.robots.description import Robot, RobotDescription

FLANGE_LINK = "panda_link8"
"""The flange: the link the hand is mounted on, and now the sponge."""

REMOVED_LINKS = ("panda_hand", "panda_leftfinger", "panda_rightfinger", "panda_grasptarget")
"""The hand and what hangs from it."""

SPONGE_SIZE_M = (0.08, 0.065, 0.065)
"""The sponge box (the iiwa's) [m]."""

_VERSION = 1
"""Bumped when the built URDF changes (a new file name)."""

NOMINAL_Q = (0.0228, -0.0594, -0.0227, -2.3217, -0.0018, 2.2623, 0.0013)
"""Sponge down, its long side along x, its tip at (0.5, 0, 0.30) m, elbow up [rad].

Made with tamp_wipe.motion.ik (position (0.5, 0, 0.30) m, rotation sponge_down_rotation(0),
pos_tol 1e-6 m, rot_tol 0.001 deg) from the Panda's "ready" posture (0, -pi/4, 0, -3 pi/4, 0,
pi/2, pi/4) as start and nominal, rounded to 4 decimals; every joint is 0.8 rad inside its
limits. tests/robots/test_panda.py checks the pose."""

PARK_Q = (0.0, -1.2, 0.0, -2.9, 0.0, 1.75, 0.7854)
"""Folded back over the base, the sponge behind the table's near edge [rad]."""

ACCELERATION_LIMITS_RAD_S2 = (5.0, 2.5, 3.3, 4.2, 5.0, 6.7, 6.7)
"""A third of Franka's published joint acceleration maxima (15, 7.5, 10, 12.5, 15, 20, 20
rad/s^2), the margin the iiwa's timing keeps too [rad/s^2]."""


def source_urdf() -> Path:
    """``franka_panda/panda.urdf`` of ``pybullet_data``.

    Raises:
        InvalidArgument: pybullet_data is not installed or lacks the file.
    """
    try:
        import pybullet_data  # the data files only (no simulator import)
    except ImportError:
        raise InvalidArgument("robot 'panda' needs pybullet_data (pip install pybullet)") from None
    path = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
    if not path.is_file():
        raise InvalidArgument(f"robot 'panda': {path} is missing")
    return path


def sponge_urdf_text(source: Path) -> str:
    """The Panda's URDF with the sponge on the flange in place of the hand, meshes absolute."""
    root = ET.fromstring(source.read_text(encoding="utf-8"))
    for el in list(root):
        child = el.find("child")
        if el.tag == "link" and el.get("name") in REMOVED_LINKS:
            root.remove(el)
        elif el.tag == "joint" and child is not None and child.get("link") in REMOVED_LINKS:
            root.remove(el)
    folder = source.resolve().parent
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            mesh.set("filename", str(folder / name[len("package://"):]))
    sx, sy, sz = SPONGE_SIZE_M
    size = f"{sx} {sy} {sz}"
    tail = f"""
  <joint name="sponge_weld" type="fixed">
    <parent link="{FLANGE_LINK}"/><child link="sponge"/><origin rpy="0 0 0" xyz="0 0 {sz / 2}"/>
  </joint>
  <link name="sponge">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.2"/>
      <inertia ixx="0.00014" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><box size="{size}"/></geometry>
      <material name="SpongeYellow"><color rgba="0.95 0.85 0.2 1.0"/></material></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 0"/><geometry><box size="{size}"/></geometry></collision>
  </link>
  <joint name="sponge_tip_joint" type="fixed">
    <parent link="sponge"/><child link="sponge_tip"/><origin rpy="0 0 0" xyz="0 0 {sz / 2}"/>
  </joint>
  <link name="sponge_tip">
    <inertial><origin rpy="0 0 0" xyz="0 0 0"/><mass value="0.001"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="1e-8" iyz="0" izz="1e-8"/></inertial>
  </link>
"""
    for el in ET.fromstring(f"<r>{tail}</r>"):
        root.append(el)
    root.set("name", "panda_sponge")
    return '<?xml version="1.0" ?>\n<!-- built by tamp_wipe.robots.panda -->\n' + ET.tostring(
        root, encoding="unicode")


@cache
def _private_dir() -> Path:
    folder = Path(tempfile.mkdtemp(prefix="tamp_wipe_panda_"))
    atexit.register(shutil.rmtree, folder, True)
    return folder


def sponge_urdf() -> Path:
    """The built URDF's path (built once per source and kept)."""
    source = source_urdf()
    text = sponge_urdf_text(source)
    key = hashlib.sha256(f"{_VERSION}|".encode() + text.encode()).hexdigest()[:16]
    folder = cache_dir()
    folder = folder / "robots" if folder is not None else _private_dir()
    path = folder / f"panda_sponge-{key}.urdf"
    if path.is_file():
        return path
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".panda-", suffix=".urdf", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except OSError:  # an unwritable cache: a private folder for this process
        path = _private_dir() / path.name
        path.write_text(text, encoding="utf-8")
    return path


class Panda(Robot):
    """Franka Emika Panda (``pybullet_data``), sponge on the flange in place of the hand."""

    name = "panda"
    summary = "Franka Emika Panda with the sponge on its flange (pybullet_data's franka_panda)"
    rank = 10

    def describe(self) -> RobotDescription:
        """The Panda; limits as its URDF gives them (Franka's published speeds and torques)."""
        return RobotDescription(
            name=self.name,
            urdf_path=sponge_urdf(),
            tool_link="sponge_tip",
            sponge_link="sponge",
            nominal_q=np.array(NOMINAL_Q),
            park_q=np.array(PARK_Q),
            acceleration_limits_rad_s2=np.array(ACCELERATION_LIMITS_RAD_S2),
            limit_notes=(
                "Speeds and torques are the URDF's, which are Franka's published ones "
                "(2.175 / 2.61 rad/s, 87 / 12 N m); its position limits are a little wider "
                "than Franka's data sheet (e.g. J4 up to 0 rad against -0.07) and are used as given."
            ),
            gains={"joint_viscous_friction_nms_per_rad": 0.0},  # the URDF has no joint damping
        )
