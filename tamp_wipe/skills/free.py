"""Free-space skills: a minimum-jerk Cartesian move, and tracking a planned joint path."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.control.target import CartesianTarget, JointTarget
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.skills._checks import check_positive, check_posture, check_rotation
from tamp_wipe.skills._vec import norm3
from tamp_wipe.skills.metrics import SkillMetrics
from tamp_wipe.skills.profiles import hermite, min_jerk, min_jerk_duration_s
from tamp_wipe.skills.rotations import Turn
from tamp_wipe.skills.run import SkillRun, settle

if TYPE_CHECKING:
    from tamp_wipe.motion.chain import KinematicChain


def move_to(
    world: WorldInterface,
    controller: HybridController,
    position_m: np.ndarray,
    rotation: np.ndarray,
    *,
    duration_s: float | None = None,
    max_speed_mps: float = 0.25,
    max_angular_speed_radps: float = 1.0,
    position_tol_m: float = 2e-3,
    orientation_tol_deg: float = 1.0,
    speed_tol_mps: float = 5e-3,
    settle_timeout_s: float = 2.0,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
) -> SkillMetrics:
    """Move the tool along a minimum-jerk Cartesian path to a pose in free space.

    Position and orientation (geodesic on SO(3)) follow the same minimum-jerk profile. The
    skill ends once the tool is settled: position error < ``position_tol_m``, orientation
    error < ``orientation_tol_deg`` and speed < ``speed_tol_mps`` (angular speed below
    ``10 * speed_tol_mps`` rad/s).

    Args:
        world: The world the arm acts in.
        controller: The hybrid controller.
        position_m: Goal tool position (3,) [m].
        rotation: Goal tool orientation (3, 3).
        duration_s: Path duration [s]; default from the speed limits (at least 0.3 s).
        max_speed_mps: Peak linear speed when ``duration_s`` is None [m/s].
        max_angular_speed_radps: Peak angular speed when ``duration_s`` is None [rad/s].
        position_tol_m: Settling tolerance on position [m].
        orientation_tol_deg: Settling tolerance on orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        settle_timeout_s: Time allowed after the path to settle [s].
        posture_q: Null-space posture (n_dof,) [rad]; default the controller's nominal one.
        trace_every: Keep every n-th step in the trace.

    Returns:
        The skill's metrics.

    Raises:
        InvalidArgument: Bad goal or limits.
        ExecutionFailed: Not settled within ``settle_timeout_s`` after the path.
    """
    goal_p = np.asarray(position_m, dtype=float).reshape(3)
    if not np.all(np.isfinite(goal_p)):
        raise InvalidArgument(f"position_m must be finite, got {position_m!r}")
    goal_r = check_rotation(rotation)
    run = SkillRun(world, controller, "move_to", trace_every=trace_every)
    p0 = run.state.tip_position_m.copy()
    turn = Turn(run.state.tip_rotation.copy(), goal_r)
    dp = goal_p - p0
    length = norm3(dp)
    if duration_s is None:
        duration_s = max(
            min_jerk_duration_s(length, check_positive("max_speed_mps", max_speed_mps)),
            min_jerk_duration_s(
                turn.angle_rad, check_positive("max_angular_speed_radps", max_angular_speed_radps)
            ),
            0.3,
        )
    duration = check_positive("duration_s", duration_s)
    post = check_posture(posture_q, None, controller.robot.n_dof)
    n_path = int(math.ceil(duration / run.dt))
    px, py, pz = p0.tolist()
    dx, dy, dz = dp.tolist()
    for k in range(1, n_path + 1):
        s, ds, dds = min_jerk(k * run.dt / duration)
        ds, dds = ds / duration, dds / (duration * duration)
        run.step(
            CartesianTarget.trusted(
                np.array((px + s * dx, py + s * dy, pz + s * dz)),
                turn.rotation(s),
                velocity_mps=np.array((ds * dx, ds * dy, ds * dz)),
                angular_velocity_radps=turn.angular_velocity(ds),
                acceleration_mps2=np.array((dds * dx, dds * dy, dds * dz)),
                posture_q=post,
            )
        )
    hold = CartesianTarget(goal_p, goal_r, posture_q=post)
    return settle(run, hold, position_tol_m, orientation_tol_deg, speed_tol_mps, settle_timeout_s)


def follow_joint_path(
    world: WorldInterface,
    controller: HybridController,
    t_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray | None = None,
    *,
    chain: KinematicChain | None = None,
    position_tol_m: float = 2e-3,
    orientation_tol_deg: float = 1.0,
    speed_tol_mps: float = 5e-3,
    settle_timeout_s: float = 2.0,
    start_tol_m: float = 0.02,
    start_tol_rad: float = 0.1,
    fk_period_s: float = 0.005,
    trace_every: int = 10,
) -> SkillMetrics:
    """Track a time-parameterized joint trajectory with the same torque controller.

    The whole arm tracks q(t), dq(t), ddq(t) (cubic Hermite between samples) as a
    :class:`~tamp_wipe.control.target.JointTarget`, so it stays on the configurations the
    motion planner checked for collisions (a tool-frame task could let the redundant arm
    change branch near a singularity). Forward kinematics of q(t) gives the tool pose
    that tracking and settling are measured against. At the end the arm holds q[-1] until
    the tool has settled at FK(q[-1]).

    Args:
        world: The world the arm acts in.
        controller: The hybrid controller.
        t_s: Sample times (K,), increasing [s]; ``t_s[0]`` is the start.
        q: Joint positions (K, n_dof) [rad].
        dq: Joint velocities (K, n_dof) [rad/s]; default finite differences of q.
        chain: A :class:`tamp_wipe.motion.chain.KinematicChain` to the tool frame; default
            the controller's robot's (:func:`tamp_wipe.motion.chain.robot_chain`).
        position_tol_m: Settling tolerance on the final tool position [m].
        orientation_tol_deg: Settling tolerance on the final tool orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        settle_timeout_s: Time allowed after the path to settle [s].
        start_tol_m: Largest allowed distance between the tool and FK(q[0]) at the start [m].
        start_tol_rad: Largest allowed joint difference between the arm and q[0] at the
            start [rad]: the same tool pose in another arm posture is another path (joint
            tracking would swing the arm over to it).
        fk_period_s: Forward kinematics of q(t) (the monitored tool pose) is evaluated this
            often; in between it moves on with the last twist [s].
        trace_every: Keep every n-th step in the trace.

    Returns:
        The skill's metrics.

    Raises:
        InvalidArgument: Inconsistent shapes or non-increasing times.
        ExecutionFailed: The path starts away from the tool or from the arm's joints, or the
            tool does not settle.
    """
    t_arr = np.asarray(t_s, dtype=float).reshape(-1)
    q_arr = np.asarray(q, dtype=float)
    n = controller.robot.n_dof
    if q_arr.ndim != 2 or q_arr.shape[1] != n or q_arr.shape[0] != t_arr.size or t_arr.size < 2:
        raise InvalidArgument(f"q must be (K, {n}) with K = len(t_s) >= 2, got {q_arr.shape}")
    if not np.all(np.diff(t_arr) > 0):
        raise InvalidArgument("t_s must be strictly increasing")
    if dq is None:
        dq_arr = np.gradient(q_arr, t_arr, axis=0)
    else:
        dq_arr = np.asarray(dq, dtype=float)
        if dq_arr.shape != q_arr.shape:
            raise InvalidArgument(f"dq must have the shape of q {q_arr.shape}, got {dq_arr.shape}")
    if chain is None:
        from tamp_wipe.motion.chain import robot_chain

        chain = robot_chain(controller.robot)
    run = SkillRun(world, controller, "follow_joint_path", trace_every=trace_every)
    start = chain.fk(q_arr[0])
    gap = norm3(start[:3, 3] - run.state.tip_position_m)
    if gap > start_tol_m:
        raise run.fail(f"joint path starts {1e3 * gap:.0f} mm away from the tool")
    dq0 = float(np.max(np.abs(q_arr[0] - run.state.q)))
    if dq0 > start_tol_rad:
        raise run.fail(f"joint path starts {dq0:.2f} rad away from the arm's configuration")
    t_rel = t_arr - t_arr[0]
    n_steps = int(math.ceil(t_rel[-1] / run.dt))
    i = 0
    fk_every = max(1, int(round(fk_period_s / run.dt)))
    for k in range(1, n_steps + 1):
        qd, dqd, ddqd, i = hermite(t_rel, q_arr, dq_arr, k * run.dt, i)
        if (k - 1) % fk_every == 0:  # FK + Jacobian (~80 us) every fk_period_s only
            poses = chain.link_poses(qd)
            v = (chain.jacobian_from_poses(poses) @ dqd)[:3]
            tool_p, tool_r, k_fk = poses[-1][:3, 3].copy(), poses[-1][:3, :3].copy(), k
        run.step(JointTarget.trusted(qd, dqd, ddqd, tool_p + ((k - k_fk) * run.dt) * v, tool_r))
    goal = chain.fk(q_arr[-1])
    hold = JointTarget(q_arr[-1], np.zeros(n), np.zeros(n), goal[:3, 3], goal[:3, :3])
    return settle(run, hold, position_tol_m, orientation_tol_deg, speed_tol_mps, settle_timeout_s)
