import math

import numpy as np
import pybullet as pb
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.motion.chain import load_chain
from tamp_wipe.robots import default_robot


def _set(bullet, q):
    cid, body = bullet
    for i, v in enumerate(q):
        pb.resetJointState(body, i, float(v), physicsClientId=cid)


def _bullet_pose(bullet, link_index):
    cid, body = bullet
    s = pb.getLinkState(body, link_index, computeForwardKinematics=1, physicsClientId=cid)
    R = np.array(pb.getMatrixFromQuaternion(s[5])).reshape(3, 3)
    return np.array(s[4]), R


def test_chain_reads_seven_revolute_joints_to_sponge_tip(chain):
    """The chain has the iiwa's 7 joints and ends at sponge_tip."""
    assert chain.n_dof == 7
    assert chain.tool_link == "sponge_tip"
    assert chain.link_names[0] == "lbr_iiwa_link_0"
    assert chain.link_names[-2:] == ("sponge", "sponge_tip")


def test_chain_reads_joint_limits(chain):
    """Position, velocity and effort limits come from the URDF."""
    np.testing.assert_allclose(chain.upper_rad[:2], [2.96705972839, 2.09439510239])
    np.testing.assert_allclose(chain.lower_rad[6], -3.05432619099)
    assert np.all(chain.velocity_limits_rad_s == 10.0)
    assert np.all(chain.effort_limits_nm == 300.0)


def test_zero_configuration_points_straight_up(chain):
    """At q = 0 the arm is vertical: tip at z = 0.36 + 0.42 + 0.4 + 0.081 + 0.1005 m."""
    T = chain.fk(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.0, 1.3615], atol=1e-9)


def test_numeric_fk_matches_pybullet_link_frames(chain, bullet, random_configs):
    """Every link frame agrees with pybullet to 1e-6 m / 1e-6 over random configurations."""
    for q in random_configs(50, seed=1):
        _set(bullet, q)
        poses = chain.link_poses(q)
        for i in range(len(chain.joints)):
            p, R = _bullet_pose(bullet, i)
            assert np.abs(poses[i + 1][:3, 3] - p).max() < 1e-6
            assert np.abs(poses[i + 1][:3, :3] - R).max() < 1e-6


def test_casadi_fk_matches_numeric_fk_and_pybullet(chain, bullet, random_configs):
    """The CasADi FK gives the numeric FK's tool pose and pybullet's to 1e-6 m."""
    tip = len(chain.joints) - 1
    for q in random_configs(50, seed=2):
        p, R = (np.asarray(v) for v in chain.casadi_fk(q))
        T = chain.fk(q)
        np.testing.assert_allclose(p.reshape(-1), T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(R, T[:3, :3], atol=1e-12)
        _set(bullet, q)
        p_b, R_b = _bullet_pose(bullet, tip)
        assert np.abs(p.reshape(-1) - p_b).max() < 1e-6
        assert np.abs(R - R_b).max() < 1e-6


def _so3_log(R):
    angle = math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(R) - 1.0))))
    if angle < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return angle / (2.0 * math.sin(angle)) * w


def test_jacobian_matches_finite_differences(chain, random_configs):
    """Linear rows match d p / d q and angular rows match the rotation's increments."""
    h = 1e-6
    for q in random_configs(20, seed=3):
        J = chain.jacobian(q)
        T0 = chain.fk(q)
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = h
            Tp, Tm = chain.fk(q + dq), chain.fk(q - dq)
            np.testing.assert_allclose(J[:3, i], (Tp[:3, 3] - Tm[:3, 3]) / (2 * h), atol=1e-7)
            # world-frame angular velocity: log(R(q + h) R(q)^T) / h
            w = (_so3_log(Tp[:3, :3] @ T0[:3, :3].T) - _so3_log(Tm[:3, :3] @ T0[:3, :3].T)) / (2 * h)
            np.testing.assert_allclose(J[3:, i], w, atol=1e-7)


def test_jacobian_matches_pybullet(chain, bullet, random_configs):
    """The tool Jacobian agrees with pybullet's calculateJacobian at sponge_tip."""
    cid, body = bullet
    tip = len(chain.joints) - 1
    for q in random_configs(20, seed=4):
        _set(bullet, q)
        zeros = [0.0] * 7
        jl, ja = pb.calculateJacobian(
            body, tip, [0.0, 0.0, 0.0], list(map(float, q)), zeros, zeros, physicsClientId=cid
        )
        J = chain.jacobian(q)
        np.testing.assert_allclose(J[:3], np.array(jl), atol=1e-6)
        np.testing.assert_allclose(J[3:], np.array(ja), atol=1e-6)


def test_fk_rejects_wrong_length_q(chain):
    """A configuration with the wrong number of joints raises InvalidArgument."""
    with pytest.raises(InvalidArgument, match="7 entries"):
        chain.fk(np.zeros(6))


def test_load_chain_names_missing_tool_link():
    """Asking for a link that the URDF lacks lists the links it has."""
    with pytest.raises(InvalidArgument, match="no link 'gripper'.*sponge_tip"):
        load_chain(default_robot().urdf_path, "gripper")


def test_chain_to_link_7_stops_before_sponge():
    """A chain to another tool link ends there."""
    c = load_chain(default_robot().urdf_path, "lbr_iiwa_link_7")
    assert c.n_dof == 7 and c.link_names[-1] == "lbr_iiwa_link_7"


def test_batched_link_poses_match_single(chain, random_configs):
    """link_poses_batch gives link_poses for every configuration."""
    qs = random_configs(10, seed=11)
    batch = chain.link_poses_batch(qs)
    for q, P in zip(qs, batch, strict=True):
        np.testing.assert_allclose(P, chain.link_poses(q), atol=1e-14)
