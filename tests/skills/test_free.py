import math

import numpy as np
import pytest

from tamp_wipe.control import HybridController
from tamp_wipe.core.errors import ExecutionFailed
from tamp_wipe.core.scene import Scene
from tamp_wipe.motion import sponge_down_rotation
from tamp_wipe.robots import default_robot
from tamp_wipe.skills import follow_joint_path, min_jerk
from tamp_wipe.skills.profiles import hermite

Q_NOMINAL = default_robot().nominal_q

DOWN = sponge_down_rotation(math.pi)  # sponge long side (tool x) along world x

sim = pytest.importorskip("tamp_wipe.sim.world")


def _world(scene: Scene):
    return sim.World(scene, q0=Q_NOMINAL)


def test_follow_joint_path_reaches_the_end_of_the_path():
    """A min-jerk joint path is tracked to within 2 mm at the end, 1 cm along the way."""
    from tamp_wipe.motion import robot_chain, solve_ik

    top = Scene().table.top_z_m
    goal = solve_ik(np.array([0.5, 0.15, top + 0.05]), DOWN, Q_NOMINAL).q
    t = np.linspace(0.0, 1.2, 61)
    s = np.array([min_jerk(x / 1.2)[0] for x in t])
    ds = np.array([min_jerk(x / 1.2)[1] / 1.2 for x in t])
    q = Q_NOMINAL + s[:, None] * (goal - Q_NOMINAL)
    dq = ds[:, None] * (goal - Q_NOMINAL)
    with _world(Scene()) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        m = follow_joint_path(world, ctrl, t, q, dq)
        tip = world.robot_state().tip_position_m
    np.testing.assert_allclose(tip, robot_chain().fk(goal)[:3, 3], atol=2e-3)
    assert m.max_tracking_error_m < 0.01


def test_follow_joint_path_keeps_the_arm_on_the_path_through_a_shoulder_singularity():
    """Parking from over the table crosses q2 = 0 (joints 1 and 3 aligned): the joints follow.

    A tool-frame task with only a null-space posture let the arm change branch there (joint
    3 ran to its limit and the tool never settled); the joint path is what was checked.
    """
    from tamp_wipe.motion.timing import time_parameterize
    PARK_Q = default_robot().park_q

    start = np.array([0.3, 0.9, -0.4, -1.2, 0.3, 1.1, 0.5])
    traj = time_parameterize(np.array([start, PARK_Q]))
    with sim.World(Scene(), q0=start) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        worst = [0.0]
        ts, qs = traj.t_s - traj.t_s[0], traj.q

        def watch(w):
            qd = hermite(ts, qs, traj.dq, w.time_s - t0, 0)[0]
            worst[0] = max(worst[0], float(np.max(np.abs(w.robot_state().q - qd))))

        t0 = world.time_s
        world.add_step_hook(watch)
        follow_joint_path(world, ctrl, traj.t_s, traj.q, traj.dq)
        q_end = world.robot_state().q
    np.testing.assert_allclose(q_end, PARK_Q, atol=0.02)  # settled to 2 mm / 1 deg at the tool
    assert worst[0] < 0.01  # rad


def test_follow_joint_path_refuses_a_path_that_starts_in_another_posture():
    """Same tool position, joint 7 turned 0.3 rad: tracking it would swing the arm; it fails."""
    q0 = Q_NOMINAL + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3])
    q = np.array([q0, q0 + 0.01])
    with _world(Scene()) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        with pytest.raises(ExecutionFailed, match="rad away from the arm"):
            follow_joint_path(world, ctrl, np.array([0.0, 0.5]), q)


def test_a_transit_from_a_posture_far_from_nominal_holds_it_and_settles():
    """Trial 143 of e2e seed 57: lifted between strokes with the elbow far from the nominal
    posture, a move pulled toward the nominal posture swings the elbow round and drives the wrist's
    roll joint into its stop (not settled: 5.7 mm, 18 deg); holding the posture it started in, it settles."""
    from tamp_wipe.motion.ik import solve_ik as ik
    from tamp_wipe.skills import move_to

    q0 = np.radians([-60.8, 61.4, 66.3, -112.9, -69.3, 59.3, -107.6])  # where the arm lifted
    goal = np.array([0.44706526, -0.1498324, 0.175])
    rot = sponge_down_rotation(math.radians(-20.47))
    assert ik(goal, rot, q0).position_error_m < 1e-3  # the pose is reachable (IK raises where not)
    for posture, settles in ((None, False), (q0, True)):
        with sim.World(Scene(), q0=q0) as world:
            ctrl = HybridController(q_nominal=Q_NOMINAL)
            if settles:
                move_to(world, ctrl, goal, rot, posture_q=posture)
                np.testing.assert_allclose(world.robot_state().tip_position_m, goal, atol=2e-3)
                assert abs(math.degrees(world.robot_state().q[6])) < 170.0
            else:
                with pytest.raises(ExecutionFailed, match="did not settle"):
                    move_to(world, ctrl, goal, rot, posture_q=posture)
