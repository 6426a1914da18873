import math

import fcl
import numpy as np
import pytest
import trimesh

from tamp_wipe import ASSETS_DIR
from tamp_wipe.core.scene import Plate, Scene
from tamp_wipe.motion.collision import Box, CollisionConfig, CollisionWorld
from tamp_wipe.motion.ik import solve_ik, sponge_down_rotation
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q

# straight arm tipped 1.9 rad forward at the shoulder: forearm and wrist go into the table
Q_FOREARM_IN_TABLE = np.array([0.0, 1.9, 0.0, 0.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def world():
    return CollisionWorld(Scene(plates=(Plate("plate1", 0.5, -0.2),)))


def test_nominal_and_upright_configurations_are_valid(world):
    """Q_NOMINAL (sponge 15 cm above the table) and the upright q = 0 are collision-free."""
    assert world.is_valid(Q_NOMINAL)
    assert world.is_valid(np.zeros(7))


def test_forearm_through_table_is_caught(world, chain):
    """Tipping the arm onto the table puts the wrist links into it: invalid, pairs named."""
    wrist = chain.link_poses(Q_FOREARM_IN_TABLE)[chain.link_index("lbr_iiwa_link_6")][:3, 3]
    assert wrist[2] < 0.145 and world.scene.table.contains_xy(wrist[0], wrist[1])
    assert not world.is_valid(Q_FOREARM_IN_TABLE)
    pairs = world.colliding_pairs(Q_FOREARM_IN_TABLE)
    assert ("lbr_iiwa_link_5", "table") in pairs


def test_sponge_on_table_needs_permission(world):
    """Sponge pressed on the table: invalid for free-space moves, valid when contact is allowed."""
    q = solve_ik([0.7, 0.1, 0.145], sponge_down_rotation(math.pi), Q_NOMINAL).q
    assert not world.is_valid(q)
    assert world.colliding_pairs(q) == [("sponge", "table")]
    assert world.is_valid(q, allow_sponge_contact=True)


def test_clearance_is_enforced_for_the_sponge(world):
    """A sponge 5 mm above the table violates the 1 cm clearance; 2 cm above it does not."""
    R = sponge_down_rotation(math.pi)
    near = solve_ik([0.7, 0.1, 0.150], R, Q_NOMINAL, pos_tol_m=1e-4).q
    far = solve_ik([0.7, 0.1, 0.165], R, Q_NOMINAL, pos_tol_m=1e-4).q
    assert not world.is_valid(near)
    assert world.is_valid(far)


def test_plate_is_an_obstacle(world):
    """The sponge 5 mm above the plate top is too close; the plate is named."""
    q = solve_ik([0.5, -0.2, 0.155 + 0.005], sponge_down_rotation(math.pi), Q_NOMINAL,
                 pos_tol_m=1e-4).q
    assert ("sponge", "plate1") in world.colliding_pairs(q)


def test_zero_clearance_world_accepts_what_the_margin_rejects():
    """With clearance 0 the 5 mm hover is valid; with 1 cm it is not."""
    q = solve_ik([0.7, 0.1, 0.150], sponge_down_rotation(math.pi), Q_NOMINAL, pos_tol_m=1e-4).q
    assert CollisionWorld(Scene(), config=CollisionConfig(clearance_m=0.0)).is_valid(q)
    assert not CollisionWorld(Scene()).is_valid(q)


def test_box_obstacle_blocks_the_arm():
    """A box around the nominal sponge position makes Q_NOMINAL invalid."""
    box = Box((0.6, 0.0, 0.3), (0.1, 0.1, 0.1))
    assert not CollisionWorld(Scene(), obstacles=(box,)).is_valid(Q_NOMINAL)


def test_self_collision_with_the_base_is_caught():
    """Among random configurations, one folding the arm onto the base (link 0) is invalid."""
    w = CollisionWorld(Scene(), config=CollisionConfig(floor=False))
    found = None
    rng = np.random.default_rng(7)
    for q in rng.uniform(w.chain.lower_rad, w.chain.upper_rad, size=(3000, 7)):
        pairs = w.colliding_pairs(q)
        if any(a == "lbr_iiwa_link_0" or b == "lbr_iiwa_link_0" for a, b in pairs):
            found = q
            break
    assert found is not None and not w.is_valid(found)


def test_is_valid_agrees_with_brute_force_pairs(world, random_configs):
    """The broad-phase check gives the same verdict as testing every pair."""
    for q in random_configs(300, seed=5):
        assert world.is_valid(q) == (not world.colliding_pairs(q))


def test_joint_limits_make_a_state_invalid(world):
    """A configuration beyond a joint limit is invalid."""
    q = Q_NOMINAL.copy()
    q[3] = -2.2
    assert not world.is_valid(q)


def test_min_distance_of_nominal_is_sponge_height_or_less(world):
    """At Q_NOMINAL the nearest obstacle is at most the sponge's 0.155 m height above the table."""
    d = world.min_distance(Q_NOMINAL)
    assert 0.1 < d <= 0.155 + 1e-6


def test_links_5_and_7_meshes_never_touch(chain, random_configs):
    """The exempted hull pair (links 5, 7) never collides with the real meshes."""
    def bvh(i):
        m = trimesh.load(ASSETS_DIR / "iiwa_meshes" / f"link_{i}.stl", force="mesh")
        g = fcl.BVHModel()
        g.beginModel(len(m.vertices), len(m.faces))
        g.addSubModel(m.vertices, m.faces)
        g.endModel()
        return fcl.CollisionObject(g)

    o5, o7 = bvh(5), bvh(7)
    i5, i7 = chain.link_index("lbr_iiwa_link_5"), chain.link_index("lbr_iiwa_link_7")
    qs = random_configs(300, seed=6)
    qs[:, 5] = np.sign(qs[:, 5]) * np.linspace(1.9, 2.09, len(qs))  # where the hulls overlap
    for q in qs:
        P = chain.link_poses(q)
        o5.setTransform(fcl.Transform(P[i5][:3, :3], P[i5][:3, 3]))
        o7.setTransform(fcl.Transform(P[i7][:3, :3], P[i7][:3, 3]))
        assert not fcl.collide(o5, o7, fcl.CollisionRequest(), fcl.CollisionResult())


def test_point_speed_bound_holds(world, random_configs):
    """The sponge tip never moves farther than L * ||dq|| for a small joint step."""
    L = world.max_point_speed_m_per_rad
    rng = np.random.default_rng(8)
    for q in random_configs(30, seed=9):
        dq = rng.normal(size=7)
        dq *= 1e-3 / np.linalg.norm(dq)
        P0, P1 = world.chain.link_poses(q), world.chain.link_poses(q + dq)
        tip_move = np.linalg.norm(P1[-1][:3, 3] - P0[-1][:3, 3])
        assert tip_move <= L * 1e-3


def test_segment_valid_matches_state_by_state_checks(world, random_configs):
    """segment_valid agrees with is_valid on the same grid of states."""
    qs = random_configs(40, seed=10)
    for a, b in zip(qs[:-1], qs[1:], strict=True):
        b = a + 0.3 * (b - a)  # shorter segments: a mix of valid and blocked ones
        n = int(np.ceil(np.linalg.norm(b - a) / 0.02))
        grid = [a + k / n * (b - a) for k in range(1, n + 1)]
        assert world.segment_valid(a, b, 0.02) == all(world.is_valid(q) for q in grid)


def test_with_clearance_changes_only_the_clearance(world):
    """A sibling world with zero clearance accepts a 5 mm sponge hover that the original rejects."""
    q = solve_ik([0.7, 0.1, 0.150], sponge_down_rotation(math.pi), Q_NOMINAL, pos_tol_m=1e-4).q
    loose = world.with_clearance(0.0)
    assert loose.config.clearance_m == 0.0 and loose.scene is world.scene
    assert loose.is_valid(q) and not world.is_valid(q)
    assert world.with_clearance(0.0) is loose
