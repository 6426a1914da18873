"""The arm: its state (dynamics, tool frame, caching), torque clipping, gravity compensation."""

import numpy as np
import pybullet as p
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.state import RobotState
from tamp_wipe.robots import default_robot

PARK_Q = default_robot().park_q


def test_robot_state_is_consistent(world):
    """M is symmetric positive definite, J dq is the tip twist, bias at rest is gravity."""
    q = np.array([0.1, 0.6, -0.2, -1.4, 0.3, 0.9, 0.2])
    world.reset_arm(q)
    s = world.robot_state()
    assert isinstance(s, RobotState)
    assert s.mass_matrix.shape == (7, 7) and s.jacobian.shape == (6, 7)
    assert np.allclose(s.mass_matrix, s.mass_matrix.T)
    assert np.all(np.linalg.eigvalsh(s.mass_matrix) > 0)
    assert np.allclose(s.q, q) and np.allclose(s.dq, 0.0)
    assert np.allclose(s.tip_rotation @ s.tip_rotation.T, np.eye(3), atol=1e-9)
    # bias with dq = 0 holds the arm: one step with tau = bias leaves it at rest
    world.step(s.bias)
    assert np.abs(world.robot_state().dq).max() < 1e-6
    # Jacobian against a central difference of the tip position (pybullet's link positions
    # are float32-precise, so the step is not tiny)
    eps = 1e-4
    fd = np.zeros((3, 7))
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = eps
        world.reset_arm(q + dq)
        plus = world.robot_state().tip_position_m
        world.reset_arm(q - dq)
        fd[:, j] = (plus - world.robot_state().tip_position_m) / (2 * eps)
    assert np.allclose(s.jacobian[:3], fd, atol=2e-3)


def test_robot_state_is_cached_until_the_next_step(world):
    """Repeated calls between steps return the same read-only state; a step refreshes it."""
    s1 = world.robot_state()
    assert world.robot_state() is s1
    with pytest.raises(ValueError):
        s1.q[0] = 1.0
    world.step(np.zeros(7))  # unsupported arm falls a little
    s2 = world.robot_state()
    assert s2 is not s1 and not np.allclose(s2.dq, 0.0)
    world.reset_arm(PARK_Q)
    assert world.robot_state() is not s2


def test_tip_is_the_centre_of_the_sponge_bottom(world):
    """The tool frame sits half the sponge thickness beyond the sponge centre along its z."""
    s = world.robot_state()
    cid = world.client_id
    body = world.robot_body
    centre = np.array(p.getLinkState(world.robot_id, body.sponge_link, physicsClientId=cid)[4])
    assert np.allclose(s.tip_position_m, centre + 0.0325 * s.tip_rotation[:, 2], atol=1e-9)
    assert world.robot_body.link_names[body.tip_link] == world.robot.tool_link


def test_gravity_compensation_holds_the_arm(world):
    """With tau = bias every step the parked arm stays put for a second."""
    for _ in range(1000):
        world.step(world.robot_state().bias)
    assert np.abs(world.robot_state().q - PARK_Q).max() < 1e-3
    assert world.time_s == pytest.approx(1.0)


def test_torques_are_clipped_and_checked(world):
    """step clips to the URDF effort limits and rejects malformed torque vectors."""
    q0 = world.robot_state().q
    world.step(np.full(7, 1e6))
    dq_huge = world.robot_state().dq
    world.reset_arm(q0)
    world.step(np.asarray(world.effort_limits_nm, dtype=float))
    dq_limit = world.robot_state().dq
    world.reset_arm(q0)
    world.step(0.5 * np.asarray(world.effort_limits_nm, dtype=float))
    dq_half = world.robot_state().dq
    np.testing.assert_allclose(dq_huge, dq_limit, rtol=1e-9, atol=1e-12)  # 1e6 N m acts as the limit
    assert np.abs(dq_limit - dq_half).max() > 1e-3
    with pytest.raises(InvalidArgument):
        world.step(np.zeros(6))
    with pytest.raises(InvalidArgument):
        world.step(np.array([np.nan] * 7))
