import math

import numpy as np
import pytest

from tamp_wipe.control import HybridController
from tamp_wipe.core.errors import ExecutionFailed
from tamp_wipe.core.scene import DirtPatch, Plate, Scene
from tamp_wipe.motion import sponge_down_rotation
from tamp_wipe.robots import default_robot
from tamp_wipe.skills import ascend, descend, flat_rotation, move_to, summarize, wipe

Q_NOMINAL = default_robot().nominal_q

DOWN = sponge_down_rotation(math.pi)  # sponge long side (tool x) along world x



def test_the_wipe_profile_takes_corners_within_the_sideways_limit_and_turns_within_the_angular_one():
    """A right-angle corner rounded at 1 cm on a 0.25 m/s path: sampled every 2 ms, v^2 k stays
    under the sideways limit at every vertex and v times the sponge's turn per metre under the
    angular limit, the straights reach 0.25 m/s, and the corner is taken slower than that."""
    from tamp_wipe.skills.contact import _piece_profile, _SlideLimits
    from tamp_wipe.skills.corners import split_at_corners, vertex_curvature

    (piece,) = split_at_corners(np.array([[0.0, 0.0], [0.15, 0.0], [0.15, 0.15]]), 0.01, 120.0)
    limits = _SlideLimits(0.25, 0.8, 8.0, 2.0, 0.5)
    per_m = 2.0  # the sponge turns 2 rad per metre slid on the second half
    prof = _piece_profile(piece, limits, lambda s: np.where(s > 0.2, per_m, 0.0))
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(piece, axis=0).T))))
    k = np.abs(vertex_curvature(piece))
    v_at_vertex = np.array([prof.speed_at(x) for x in cum])
    assert np.all(v_at_vertex**2 * k <= 2.0 * (1 + 1e-9))
    t = np.arange(0.0, prof.duration_s, 0.002)
    x = np.array([prof(ti) for ti in t])
    assert np.all(x[x[:, 0] > 0.2 + 0.002, 1] * per_m <= 0.5 + 1e-9)
    assert x[:, 1].max() == pytest.approx(0.25)
    corner = np.argmax(k)
    assert v_at_vertex[corner] < 0.25 * 0.7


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


def test_touch_down_on_a_loose_plate_stays_near_its_setpoint():
    """Descending onto a plate (3.7 N setpoint): the 10 ms mean force stays within 1.25x of it."""
    scene = Scene(plates=(Plate("plate1", 0.555, -0.2),))
    z = scene.surface_top_z_m("plate1")
    force = scene.force_window("plate1").setpoint_n
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.55, -0.2, z + 0.02], DOWN)
        m = descend(world, ctrl, z, force)
    assert m.max_10ms_n <= 1.25 * force


def test_touch_down_on_the_table_is_faster_for_its_larger_setpoint_and_stays_near_it():
    """At 10 N (twice the touch reference) the slow zone goes twice as fast: the descent from
    2 cm takes at least 0.3 s less than at 5 N, and the 10 ms mean force stays within 1.25x."""
    scene = Scene()
    top = scene.table.top_z_m
    times = {}
    for force in (5.0, 10.0):
        with _world(scene) as world:
            ctrl = HybridController(q_nominal=Q_NOMINAL)
            move_to(world, ctrl, [0.55, -0.1, top + 0.02], DOWN)
            m = descend(world, ctrl, top, force)
        assert m.max_10ms_n <= 1.25 * force
        times[force] = m.sim_time_s
    assert times[10.0] < times[5.0] - 0.3


@pytest.mark.parametrize("speed_mps, max_s", [(0.1, math.inf), (0.25, 1.6)])
def test_a_right_angle_corner_keeps_the_force(speed_mps, max_s):
    """Sliding through a 90 deg corner keeps the 10 ms mean force within 1.3x of 10 N and loses no
    contact; at 0.25 m/s the profile slows into the corner (1 cm arc: 6 m/s^2 sideways at full
    speed) and speeds up after it, so the 20 cm take well under the 2 s they would at 0.1 m/s."""
    scene = Scene()
    top = scene.table.top_z_m
    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.50, -0.15, top + 0.02], DOWN)
        descend(world, ctrl, top, 10.0)
        m = wipe(world, ctrl, [[0.60, -0.15], [0.60, -0.05]], 10.0, speed_mps=speed_mps)
    assert m.max_10ms_n <= 13.0
    assert m.contact_loss_s == 0.0
    assert m.sim_time_s < max_s


@pytest.mark.slow
def test_a_reversal_with_the_elbow_near_its_limit_does_not_chatter():
    """Out and back to 0.43 m from the base (elbow 3.4 deg from its limit): 10 ms mean <= 1.3x."""
    from tamp_wipe.motion.chain import robot_chain

    scene = Scene()
    top = scene.table.top_z_m
    q0 = np.array([-0.025, 0.778, -0.313, -1.705, 0.337, 0.712, -2.715])  # e2e seed 11 trial 36
    rot = flat_rotation(robot_chain().fk(q0)[:3, :3])
    with sim.World(scene, q0=q0) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        descend(world, ctrl, top, 10.0, rotation=rot)
        m = wipe(world, ctrl, [[0.430, -0.012], [0.534, -0.080]], 10.0, rotation=rot, speed_mps=0.1)
    assert m.max_10ms_n <= 13.0


def test_a_turning_stroke_has_its_heading_when_it_arrives():
    """A 52 deg turn along a 12.6 cm stroke at 0.1 m/s: within 6 deg of the heading on arrival.

    The planner checks the footprint at the stroke's heading at its end; turning on its own
    clock the sponge was still 25 deg short there (e2e seed 11 trial 8: a corner swept
    into a plate 1 cm away and moved it 5 mm).
    """
    from tamp_wipe.control.so3 import so3_log

    scene = Scene()
    top = scene.table.top_z_m
    goal, goal_rot = np.array([0.457, 0.03]), sponge_down_rotation(math.radians(-176.3))
    errors = []

    def on_arrival(w):
        st = w.robot_state()
        if not errors and np.hypot(*(st.tip_position_m[:2] - goal)) < 2e-3:
            errors.append(math.degrees(np.linalg.norm(so3_log(goal_rot @ st.tip_rotation.T))))

    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.416, -0.09, top + 0.02], sponge_down_rotation(math.radians(-123.9)))
        descend(world, ctrl, top, 10.0)
        world.add_step_hook(on_arrival)
        m = wipe(world, ctrl, [goal], 10.0, rotation=goal_rot, speed_mps=0.1)
    assert errors and errors[0] < 6.0
    assert m.final_orientation_error_deg < 2.0


def test_a_gently_bent_path_is_wiped_in_one_go_at_every_vertex_heading():
    """Four 4 cm strokes whose headings step 12, 0, 12, 0 deg (a path bent around the reach's
    edge), one wipe call with a heading per vertex: the sponge has each vertex's heading as it
    passes it (within 2 deg; the turn spread evenly over the path would be 6 deg off), keeps
    sliding there (no stop) and holds the force."""
    from tamp_wipe.control.so3 import so3_log

    scene = Scene()
    top = scene.table.top_z_m
    steps = np.radians([0.0, 12.0, 12.0, 24.0, 24.0])
    pts = [np.array([0.5, -0.08])]
    for k in range(1, 5):
        a = float(steps[k])
        pts.append(pts[-1] + 0.04 * np.array([math.cos(a), math.sin(a)]))
    rots = [sponge_down_rotation(math.pi + a) for a in steps]
    seen = {}

    def at_vertex(w):
        st = w.robot_state()
        for k in range(1, 4):
            if k not in seen and np.hypot(*(st.tip_position_m[:2] - pts[k])) < 1.5e-3:
                err = math.degrees(np.linalg.norm(so3_log(rots[k] @ st.tip_rotation.T)))
                seen[k] = (err, float(np.linalg.norm(st.tip_twist[:3])))

    with _world(scene) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [*pts[0], top + 0.02], rots[0])
        descend(world, ctrl, top, 10.0)
        world.add_step_hook(at_vertex)
        m = wipe(world, ctrl, np.array(pts), 10.0, rotations=rots, speed_mps=0.1)
    assert sorted(seen) == [1, 2, 3]
    assert all(err < 2.0 for err, _ in seen.values()), seen
    assert all(v > 0.05 for _, v in seen.values()), seen
    assert m.final_orientation_error_deg < 2.0 and m.rms_error_n <= 1.0
