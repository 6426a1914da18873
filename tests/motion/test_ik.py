import math

import numpy as np
import pytest

from tamp_wipe.core.errors import IKFailed, InvalidArgument
from tamp_wipe.motion.ik import (
    IKConfig,
    IKSolver,
    default_solver,
    rotation_angle_deg,
    solve_ik,
    sponge_down_rotation,
)
from tamp_wipe.robots import default_robot
from tamp_wipe.robots.iiwa14 import NOMINAL_TIP_POSITION_M as Q_NOMINAL_TIP_POSITION_M

Q_NOMINAL = default_robot().nominal_q

WORKSPACE_LO = np.array([0.35, -0.35, 0.145])
WORKSPACE_HI = np.array([0.95, 0.35, 0.45])
WRIST_ABOVE_TIP_M = 0.1815  # link 6 origin to sponge tip with the sponge down
SHOULDER_M = np.array([0.0, 0.0, 0.36])


def _reachable_targets(n, seed):
    """Sponge-down targets in the table workspace whose wrist lies well inside the arm's shell
    (0.45..0.78 m from the shoulder; the arm spans 0.41..0.82 m)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        p = rng.uniform(WORKSPACE_LO, WORKSPACE_HI)
        d = np.linalg.norm(p + [0.0, 0.0, WRIST_ABOVE_TIP_M] - SHOULDER_M)
        if 0.45 < d < 0.78:
            out.append((p, rng.uniform(0.5 * math.pi, 1.5 * math.pi)))
    return out


def test_q_nominal_puts_sponge_down_where_documented(chain):
    """FK(Q_NOMINAL) is the sponge tip at (0.6, 0, 0.30) m, bottom face down, yaw pi."""
    T = chain.fk(Q_NOMINAL)
    np.testing.assert_allclose(T[:3, 3], Q_NOMINAL_TIP_POSITION_M, atol=1e-5)
    assert rotation_angle_deg(T[:3, :3], sponge_down_rotation(math.pi)) < 0.01


def test_q_nominal_keeps_margin_to_joint_limits_with_elbow_up(chain):
    """Q_NOMINAL is at least 0.6 rad inside every limit and the elbow is above the wrist."""
    margin = np.minimum(Q_NOMINAL - chain.lower_rad, chain.upper_rad - Q_NOMINAL)
    assert margin.min() > 0.6
    poses = chain.link_poses(Q_NOMINAL)
    assert poses[chain.link_index("lbr_iiwa_link_4")][2, 3] > poses[-1][2, 3] + 0.3


def test_sponge_down_rotation_is_proper_and_points_z_down():
    """The sponge-down rotation is in SO(3), z axis down, x axis at the given yaw."""
    R = sponge_down_rotation(0.3)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], [0, 0, -1])
    np.testing.assert_allclose(R[:, 0], [math.cos(0.3), math.sin(0.3), 0], atol=1e-12)


def test_ik_reaches_random_workspace_targets_within_tolerance(chain):
    """Random reachable sponge-down targets: <= 1 mm per axis and <= 1 deg, by our own FK."""
    solver = default_solver()
    for p, yaw in _reachable_targets(25, seed=0):
        R = sponge_down_rotation(yaw)
        res = solver.solve(p, R, Q_NOMINAL)
        T = chain.fk(res.q)
        assert np.abs(T[:3, 3] - p).max() <= 1e-3 + 1e-9
        assert rotation_angle_deg(T[:3, :3], R) <= 1.0 + 1e-6
        assert res.position_error_m <= 1e-3 + 1e-9 and res.orientation_error_deg <= 1.0 + 1e-6
        assert np.all(res.q >= chain.lower_rad) and np.all(res.q <= chain.upper_rad)


def test_ik_yaw_free_keeps_only_the_tool_axis_down(chain):
    """Yaw-free IK points the sponge down within 1 deg at any yaw."""
    for p, _ in _reachable_targets(10, seed=1):
        res = solve_ik(p, sponge_down_rotation(0.0), Q_NOMINAL, yaw_free=True)
        T = chain.fk(res.q)
        assert np.abs(T[:3, 3] - p).max() <= 1e-3 + 1e-9
        z_err = math.degrees(math.acos(min(1.0, -T[2, 2])))
        assert z_err <= 1.0 + 1e-6
        assert res.orientation_error_deg == pytest.approx(z_err, abs=1e-6)


def test_ik_yaw_free_stays_nearer_to_q_nom_than_fixed_yaw():
    """Freeing the yaw can only lower the cost ||q - q_nom||^2 (a relaxation)."""
    p = np.array([0.55, 0.25, 0.2])
    R = sponge_down_rotation(0.0)  # a yaw far from Q_NOMINAL's
    fixed = solve_ik(p, R, Q_NOMINAL)
    free = solve_ik(p, R, Q_NOMINAL, yaw_free=True)
    cost = lambda q: float(np.sum((q - Q_NOMINAL) ** 2))  # noqa: E731
    assert cost(free.q) <= cost(fixed.q) + 1e-6


def test_ik_honours_tighter_tolerances(chain):
    """With pos_tol 10 um and rot_tol 0.05 deg the solution meets those bounds."""
    p = np.array([0.7, -0.1, 0.25])
    R = sponge_down_rotation(math.pi)
    res = solve_ik(p, R, Q_NOMINAL, pos_tol_m=1e-5, rot_tol_deg=0.05)
    T = chain.fk(res.q)
    assert np.abs(T[:3, 3] - p).max() <= 1e-5 * (1 + 1e-5)
    assert rotation_angle_deg(T[:3, :3], R) <= 0.05 * (1 + 1e-5)


def test_ik_raises_for_out_of_reach_target():
    """A target 1.5 m away raises IKFailed naming the target, with status in the info."""
    solver = IKSolver(config=IKConfig(random_restarts=1))
    with pytest.raises(IKFailed, match=r"1\.500, 0\.000, 0\.200") as exc:
        solver.solve([1.5, 0.0, 0.2], sponge_down_rotation(math.pi), Q_NOMINAL)
    info = exc.value.info
    assert info["target_position_m"] == [1.5, 0.0, 0.2]
    assert isinstance(info["status"], str) and info["best_position_error_m"] > 0.1


def test_ik_rejects_bad_rotation_shape():
    """A rotation that is not 3x3 raises InvalidArgument."""
    with pytest.raises(InvalidArgument, match="3x3"):
        solve_ik([0.6, 0.0, 0.3], np.eye(2), Q_NOMINAL)


def test_ik_config_rejects_nonpositive_tolerance():
    """IKConfig refuses a zero position tolerance."""
    with pytest.raises(InvalidArgument, match="pos_tol_m"):
        IKConfig(pos_tol_m=0.0)
