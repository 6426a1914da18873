import math

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument, NoMotionPlan
from tamp_wipe.core.scene import Scene
from tamp_wipe.motion.collision import Box, CollisionConfig, CollisionWorld
from tamp_wipe.motion.ik import solve_ik, sponge_down_rotation
from tamp_wipe.motion.planner import (
    MotionPlanner,
    PlannerConfig,
    check_step,
    densify,
    guaranteed_clearance,
    plan_motion,
)
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q

TALL_BOX = Box((0.6, 0.0, 0.145 + 0.25), (0.15, 0.1, 0.5))  # a 0.5 m wall on the table


@pytest.fixture(scope="module")
def boxed():
    """World with a tall box between two sponge-down configurations left and right of it."""
    world = CollisionWorld(Scene(), obstacles=(TALL_BOX,))
    R = sponge_down_rotation(math.pi)
    qa = solve_ik([0.6, -0.3, 0.25], R, Q_NOMINAL).q
    qb = solve_ik([0.6, 0.3, 0.25], R, Q_NOMINAL).q
    return world, qa, qb


def test_straight_move_is_blocked_by_the_box(boxed):
    """The joint-space straight line between the two configurations hits the box."""
    world, qa, qb = boxed
    assert not all(world.is_valid(q) for q in densify(np.vstack((qa, qb)), 0.01))


def test_path_around_box_is_valid_everywhere(boxed):
    """The planned path starts and ends at the queries and every dense state is valid."""
    world, qa, qb = boxed
    plan = plan_motion(world, qa, qb, PlannerConfig(timeout_s=10.0))
    assert plan.planner == "RRTConnect"
    np.testing.assert_array_equal(plan.path[0], qa)
    np.testing.assert_array_equal(plan.path[-1], qb)
    # between checked states the arm may use up half of the 1 cm clearance, never more
    step = check_step(world, PlannerConfig())
    assert guaranteed_clearance(world, step) == pytest.approx(0.005)
    half = CollisionWorld(Scene(), (TALL_BOX,), CollisionConfig(clearance_m=0.005))
    assert all(half.is_valid(q) for q in densify(plan.waypoints, 0.002))
    assert np.max(np.linalg.norm(np.diff(plan.path, axis=0), axis=1)) <= 0.05 + 1e-12


def test_free_move_is_a_direct_segment():
    """Without obstacles in the way the straight segment is returned, no planner run."""
    world = CollisionWorld(Scene())
    R = sponge_down_rotation(math.pi)
    qa = solve_ik([0.5, -0.2, 0.3], R, Q_NOMINAL).q
    qb = solve_ik([0.7, 0.2, 0.3], R, Q_NOMINAL).q
    plan = plan_motion(world, qa, qb)
    assert plan.planner == "direct" and len(plan.waypoints) == 2


def test_goal_in_collision_raises_with_pairs(boxed):
    """A goal inside the box raises NoMotionPlan naming the colliding pair."""
    world, qa, _ = boxed
    q_in = solve_ik([0.6, 0.0, 0.45], sponge_down_rotation(math.pi), Q_NOMINAL).q
    with pytest.raises(NoMotionPlan, match="goal configuration is in collision") as exc:
        plan_motion(world, qa, q_in)
    assert exc.value.info["reason"] == "invalid_goal"
    assert ("sponge", "box0") in exc.value.info["colliding_pairs"]


def test_planner_timeout_raises_with_status(boxed):
    """When the time limit runs out before a path is found, NoMotionPlan carries the status."""
    world, qa, qb = boxed
    with pytest.raises(NoMotionPlan, match="found no path") as exc:
        plan_motion(world, qa, qb, PlannerConfig(timeout_s=0.001))
    info = exc.value.info
    assert info["reason"] == "no_path" and info["planner"] == "RRTConnect"
    assert "status" in info and info["q_goal"] == qb.tolist()


def test_bad_planner_name_lists_choices():
    """An unknown planner name is rejected, listing the available ones."""
    with pytest.raises(InvalidArgument, match="RRTConnect"):
        PlannerConfig(planner="Dijkstra")


def test_densify_keeps_vertices_and_step():
    """densify keeps the first and last vertex and never steps farther than asked."""
    wps = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.35]])
    d = densify(wps, 0.1)
    np.testing.assert_array_equal(d[0], wps[0])
    np.testing.assert_array_equal(d[-1], wps[-1])
    assert np.max(np.linalg.norm(np.diff(d, axis=0), axis=1)) <= 0.1 + 1e-12
    assert any(np.allclose(p, wps[1]) for p in d)


def test_motion_planner_returns_a_timed_path(boxed):
    """MotionPlanner.plan gives a trajectory from start to goal that follows the plan."""
    world, qa, qb = boxed
    planner = MotionPlanner(world)
    motion = planner.plan(qa, qb)
    np.testing.assert_allclose(motion.q[0], qa)
    np.testing.assert_allclose(motion.q[-1], qb)
    assert motion.t_s.shape[0] == motion.q.shape[0] == motion.dq.shape[0]
    assert motion.duration_s > 0 and motion.plan.planner == "RRTConnect"


def test_motion_planner_for_scene_builds_its_world():
    """for_scene makes a world of the scene; a free move is a direct, timed segment."""
    planner = MotionPlanner.for_scene(Scene(), seed=3)
    assert planner.config.seed == 3
    q_goal = Q_NOMINAL + np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    motion = planner.plan(Q_NOMINAL, q_goal)
    assert motion.plan.planner == "direct"
