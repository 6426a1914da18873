"""Robot descriptions: limits from the URDF, documented overrides, validation, collision links."""

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.robots import default_robot


def _urdf_limits(path, names):
    """(lower, upper, velocity, effort) per named joint, read straight from the XML."""
    joints = {j.get("name"): j.find("limit") for j in ET.parse(path).getroot().findall("joint")}
    return np.array([[float(joints[n].get(k)) for k in ("lower", "upper", "velocity", "effort")]
                     for n in names])


def test_limits_are_the_urdfs():
    """Position, velocity and effort limits read from the URDF equal the file's numbers."""
    robot = default_robot()
    lim = _urdf_limits(robot.urdf_path, robot.arm_joint_names)
    np.testing.assert_array_equal(robot.lower_rad, lim[:, 0])
    np.testing.assert_array_equal(robot.upper_rad, lim[:, 1])
    np.testing.assert_array_equal(robot.urdf_velocity_limits_rad_s, lim[:, 2])
    np.testing.assert_array_equal(robot.urdf_effort_limits_nm, lim[:, 3])


def test_overrides_replace_the_urdf_limits_and_only_they():
    """With no override the URDF's speed and torque hold; an override is used as given."""
    robot = default_robot()
    plain = dataclasses.replace(robot, velocity_limits_override_rad_s=None, effort_limits_override_nm=None)
    np.testing.assert_array_equal(plain.velocity_limits_rad_s, robot.urdf_velocity_limits_rad_s)
    np.testing.assert_array_equal(plain.effort_limits_nm, robot.urdf_effort_limits_nm)
    v = np.linspace(1.0, 2.0, robot.n_dof)
    np.testing.assert_array_equal(
        dataclasses.replace(robot, velocity_limits_override_rad_s=v).velocity_limits_rad_s, v)


def test_the_iiwa_overrides_are_documented_where_the_urdf_differs():
    """The iiwa's speeds and torques differ from its URDF's, and the description says why."""
    robot = default_robot()
    assert not np.array_equal(robot.velocity_limits_rad_s, robot.urdf_velocity_limits_rad_s)
    assert not np.array_equal(robot.effort_limits_nm, robot.urdf_effort_limits_nm)
    assert "data sheet" in robot.limit_notes


def test_the_arm_joints_are_the_revolute_joints_from_base_to_tool():
    """Every chain joint that moves is an arm joint, in order, and they end at the tool link."""
    robot = default_robot()
    assert [j.name for j in robot.chain_joints if j.kind == "revolute"] == list(robot.arm_joint_names)
    assert robot.chain_joints[-1].child == robot.tool_link
    assert robot.chain_joints[0].parent == robot.base_link


@pytest.mark.parametrize("field, value", [
    ("nominal_q", np.zeros(6)), ("park_q", np.full(7, math.nan)),
    ("acceleration_limits_rad_s2", -np.ones(7)), ("effort_limits_override_nm", np.zeros(7)),
    ("park_q", np.full(7, 4.0)),
])
def test_a_bad_field_is_refused_by_name(field, value):
    """A vector of the wrong length, not finite, not positive or outside the limits names its field."""
    with pytest.raises(InvalidArgument, match=field.replace("_override", "")):
        dataclasses.replace(default_robot(), **{field: value})


def test_collision_links_are_the_chain_links_with_meshes_but_the_sponge():
    """Every link with a collision mesh on the chain is a collision body, base first; files exist."""
    robot = default_robot()
    names = [n for n, _ in robot.collision_links]
    on_chain = [robot.base_link] + [j.child for j in robot.chain_joints]
    assert names == [n for n in on_chain if n in names] and names[0] == robot.base_link
    assert robot.sponge_link not in names
    assert all(m.path.is_file() for _, meshes in robot.collision_links for m in meshes)


def test_base_pose_is_a_planar_transform():
    """The base transform moves by (x, y) and turns by yaw about z."""
    T = dataclasses.replace(default_robot(), base_pose=(0.2, 0.6, math.pi / 2)).base_transform()
    np.testing.assert_allclose(T @ [1.0, 0.0, 0.0, 1.0], [0.2, 1.6, 0.0, 1.0], atol=1e-12)
