import math

import numpy as np
import pytest

from tamp_wipe.control import HybridController
from tamp_wipe.core.errors import ExecutionFailed
from tamp_wipe.core.scene import DirtPatch, Plate, Scene
from tamp_wipe.execution import (
    SkillMetrics,
    Trace,
    _split_at_corners,
    ascend,
    descend,
    flat_rotation,
    follow_joint_path,
    min_jerk,
    move_to,
    summarize,
    trapezoid,
    wipe,
)
from tamp_wipe.motion import Q_NOMINAL, sponge_down_rotation

DOWN = sponge_down_rotation(math.pi)  # sponge long side (tool x) along world x


# ----------------------------------------------------------------------------- helpers


def test_min_jerk_starts_and_ends_at_rest():
    """s goes 0 -> 1 with zero velocity and acceleration at both ends."""
    assert min_jerk(0.0) == (0.0, 0.0, 0.0)
    s, ds, dds = min_jerk(1.0)
    assert s == pytest.approx(1.0) and abs(ds) < 1e-12 and abs(dds) < 1e-12
    assert min_jerk(0.5)[1] == pytest.approx(1.875)


def test_trapezoid_covers_the_distance_within_the_speed_limit():
    """The profile ends at the distance and never exceeds the cruise speed."""
    prof = trapezoid(0.1, 0.05, 0.5)
    ts = np.linspace(0.0, prof.duration_s + 0.1, 500)
    samples = np.array([prof(t) for t in ts])
    assert samples[-1, 0] == pytest.approx(0.1)
    assert samples[:, 1].max() <= 0.05 + 1e-12
    assert prof.duration_s == pytest.approx(0.1 / 0.05 + 0.05 / 0.5)


def test_trapezoid_is_triangular_for_short_distances():
    """A distance too short to reach cruise speed peaks below it and still ends there."""
    prof = trapezoid(0.001, 0.05, 0.5)
    peak = max(prof(t)[1] for t in np.linspace(0, prof.duration_s, 200))
    assert peak < 0.05 and prof(prof.duration_s)[0] == pytest.approx(0.001)


def test_corners_are_rounded_within_the_radius():
    """A 90 deg corner becomes an arc; the path cuts it by (sqrt2 - 1) r at most."""
    pts = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]])
    (piece,) = _split_at_corners(pts, 0.01, 120.0)
    np.testing.assert_allclose(piece[0], pts[0])
    np.testing.assert_allclose(piece[-1], pts[-1])
    gap = np.min(np.linalg.norm(piece - pts[1], axis=1))
    assert gap == pytest.approx((math.sqrt(2) - 1) * 0.01, rel=0.02)
    steps = np.diff(piece, axis=0)
    heading = np.degrees(np.arctan2(steps[:, 1], steps[:, 0]))
    assert np.max(np.abs(np.diff(heading))) <= 3.0 + 1e-9


def test_reversal_splits_the_path():
    """A 180 deg turn splits the polyline into two pieces meeting at the waypoint."""
    pts = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.0]])
    a, b = _split_at_corners(pts, 0.01, 120.0)
    np.testing.assert_allclose(a[-1], [0.1, 0.0])
    np.testing.assert_allclose(b[0], [0.1, 0.0])


def test_flat_rotation_points_the_sponge_down_and_keeps_the_heading():
    """flat_rotation of a tilted tool has z = -world z and the same heading."""
    c, s = math.cos(0.05), math.sin(0.05)
    tilt = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    r = flat_rotation(tilt @ DOWN)
    np.testing.assert_allclose(r[:, 2], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(r[:, 0], DOWN[:, 0], atol=1e-12)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)


def _metrics(samples, setpoint):
    empty = Trace(np.zeros(0), np.zeros(0), np.zeros((0, 3)))
    return SkillMetrics(
        skill="wipe", sim_time_s=1.0, wall_time_s=0.5, setpoint_n=setpoint,
        force_samples_n=np.asarray(samples, float), rms_error_n=0.0, rms_error_10ms_n=0.0, max_n=0.0,
        contact_loss_s=0.0, max_tilt_deg=0.5, max_tilt_contact_deg=0.5, max_tracking_error_m=0.0,
        max_orientation_error_deg=0.5, contact_length_m=0.1, free_length_m=0.0, arm_collisions=(),
        plate_displacement_m={}, final_position_error_m=0.0, final_orientation_error_deg=0.0,
        trace=empty,
    )


def test_summarize_pools_force_errors_over_skills():
    """The pooled RMS is over all samples, each against its own setpoint."""
    s = summarize([_metrics([9.0, 11.0], 10.0), _metrics([5.0, 5.0], 5.0)])
    assert s.rms_error_n == pytest.approx(math.sqrt(2 / 4))
    assert s.max_n == 11.0 and s.sim_time_s == 2.0 and s.speed_ratio == pytest.approx(2.0)


# ----------------------------------------------------------------------------- simulation

sim = pytest.importorskip("tamp_wipe.sim.world")


def _world(scene: Scene):
    return sim.World(scene, q0=Q_NOMINAL)


def test_descend_without_a_surface_fails():
    """Descending in free space raises ExecutionFailed instead of pressing on nothing."""
    with _world(Scene()) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        with pytest.raises(ExecutionFailed, match="no contact"):
            descend(world, ctrl, 0.29, 10.0, contact_speed_mps=0.03, slow_zone_m=0.0,
                    max_overshoot_m=0.005)


def test_descend_onto_the_table_that_lands_on_a_plate_fails_naming_it():
    """Pressing on a plate's rim while the table was meant is an execution failure, not a wipe."""
    scene = Scene(plates=(Plate("plate1", 0.55, -0.2),))
    table_z = scene.table.top_z_m
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.55, -0.11, table_z + 0.03], DOWN)  # footprint half over the rim
        with pytest.raises(ExecutionFailed, match="touched plate1"):
            descend(world, ctrl, table_z, 10.0, surface="table")


def test_short_wipe_holds_the_force_and_keeps_the_sponge_flat():
    """Smoke: approach, descend to 10 N, wipe 5 cm, ascend: RMS <= 10 %, tilt <= 2 deg."""
    scene = Scene()
    top = scene.table.top_z_m
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        ms = [move_to(world, ctrl, [0.6, 0.0, top + 0.02], DOWN)]
        ms.append(descend(world, ctrl, top, 10.0))
        ms.append(wipe(world, ctrl, [[0.65, 0.0]], 10.0))
        ms.append(ascend(world, ctrl, 0.03))
    w = ms[2]
    assert w.rms_error_n <= 1.0
    assert w.contact_loss_s <= 0.01
    assert summarize(ms).max_tilt_deg <= 2.0
    assert summarize(ms).max_tilt_contact_deg <= 2.0
    assert w.contact_length_m > 0.04
    assert summarize(ms).arm_collisions == ()


def test_wipe_turns_to_a_new_heading_while_pressing():
    """A wipe asked for a heading 0.5 rad away turns smoothly: RMS <= 10 %, heading reached."""
    scene = Scene()
    top = scene.table.top_z_m
    goal_rot = sponge_down_rotation(math.pi + 0.5)
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.55, 0.0, top + 0.02], DOWN)
        descend(world, ctrl, top, 10.0)
        m = wipe(world, ctrl, [[0.65, 0.05]], 10.0, rotation=goal_rot)
    assert m.rms_error_n <= 1.0
    assert m.final_orientation_error_deg < 1.0


def test_follow_joint_path_reaches_the_end_of_the_path():
    """A min-jerk joint path is tracked to within 2 mm at the end, 1 cm along the way."""
    from tamp_wipe.motion import default_chain, solve_ik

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
    np.testing.assert_allclose(tip, default_chain().fk(goal)[:3, 3], atol=2e-3)
    assert m.max_tracking_error_m < 0.01


def test_follow_joint_path_keeps_the_arm_on_the_path_through_a_shoulder_singularity():
    """Parking from over the table crosses q2 = 0 (joints 1 and 3 aligned): the joints follow.

    A tool-frame task with only a null-space posture let the arm change branch there (joint
    3 ran to its limit and the tool never settled); the joint path is what was checked.
    """
    from tamp_wipe.execution import _hermite
    from tamp_wipe.motion.timing import time_parameterize
    from tamp_wipe.sim.world import PARK_Q

    start = np.array([0.3, 0.9, -0.4, -1.2, 0.3, 1.1, 0.5])
    traj = time_parameterize(np.array([start, PARK_Q]))
    with sim.World(Scene(), q0=start) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        worst = [0.0]
        ts, qs = traj.t_s - traj.t_s[0], traj.q

        def watch(w):
            qd = _hermite(ts, qs, traj.dq, w.time_s - t0, 0)[0]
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


def test_wiping_a_table_patch_removes_it():
    """Approach, descend to 10 N, 10 cm stroke over a patch, ascend: >= 99 % removed."""
    scene = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02),))
    top = scene.table.top_z_m
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        ms = [move_to(world, ctrl, [0.55, 0.1, top + 0.02], DOWN)]
        ms.append(descend(world, ctrl, top, 10.0))
        ms.append(wipe(world, ctrl, [[0.65, 0.1]], 10.0))
        ms.append(ascend(world, ctrl, 0.1))
        removed = world.dirt_removed_pct()["d1"]
    total = summarize(ms)
    assert removed >= 99.0
    assert ms[2].rms_error_n <= 0.1 * 10.0
    assert total.max_tilt_deg <= 2.0
    assert total.arm_collisions == ()


def test_wiping_a_plate_at_its_setpoint_does_not_move_it():
    """An 8 cm stroke across a loose plate at its force setpoint moves it < 5 mm."""
    scene = Scene(plates=(Plate("plate1", 0.55, -0.2),))
    z = scene.surface_top_z_m("plate1")
    force = scene.force_window("plate1").setpoint_n
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        start = world.plate_positions()["plate1"]
        ms = [move_to(world, ctrl, [0.51, -0.2, z + 0.02], DOWN)]
        ms.append(descend(world, ctrl, z, force))
        ms.append(wipe(world, ctrl, [[0.59, -0.2]], force))
        ms.append(ascend(world, ctrl, 0.05))
        moved = np.linalg.norm(world.plate_positions()["plate1"] - start)
    assert moved < 0.005
    assert summarize(ms).plate_displacement_m["plate1"] < 0.005
    assert ms[2].rms_error_10ms_n <= 0.1 * force
