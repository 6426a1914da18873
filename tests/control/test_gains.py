import pytest

from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.robots import default_robot


def test_defaults_take_the_robots_torque_limits():
    """The default gains set no torque limits; on a robot they are its effort limits, one per joint."""
    robot = default_robot()
    assert ControllerGains().torque_limits_nm == ()
    on_robot = ControllerGains().for_robot(robot)
    assert on_robot.torque_limits_nm == tuple(robot.effort_limits_nm)
    assert len(on_robot.torque_limits_nm) == robot.n_dof
    mine = ControllerGains(torque_limits_nm=(5.0,) * robot.n_dof).for_robot(robot)
    assert mine.torque_limits_nm == (5.0,) * robot.n_dof


def test_a_robots_gains_replace_only_defaults():
    """A robot's own gains apply where the config keeps the default; a value set wins."""
    robot = replace_gains(default_robot(), {"posture_stiffness_per_s2": 50.0, "force_integral_per_s": 10.0})
    g = ControllerGains(force_integral_per_s=30.0).for_robot(robot)
    assert g.posture_stiffness_per_s2 == 50.0 and g.force_integral_per_s == 30.0
    with pytest.raises(InvalidArgument, match="no controller gain 'stiffness'"):
        ControllerGains().for_robot(replace_gains(default_robot(), {"stiffness": 1.0}))


def replace_gains(robot, gains):
    """The robot with other controller gains."""
    import dataclasses

    return dataclasses.replace(robot, gains=gains)


def test_negative_gain_is_rejected_naming_the_field():
    """A negative stiffness raises InvalidArgument naming the field."""
    with pytest.raises(InvalidArgument, match="plane_stiffness_n_per_m"):
        ControllerGains(plane_stiffness_n_per_m=-1.0)


def test_wrong_number_of_torque_limits_is_rejected():
    """Six torque limits for a 7-joint arm are rejected."""
    with pytest.raises(InvalidArgument, match="torque_limits_nm"):
        ControllerGains(torque_limits_nm=(1.0,) * 6).for_robot(default_robot())
