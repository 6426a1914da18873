"""The Panda: its built URDF (sponge on the flange), FK against pybullet, the simulator, its pairs."""

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb
import pytest

from tamp_wipe.core import Scene
from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.robots import get_robot, robot_names
from tamp_wipe.robots.panda import FLANGE_LINK, REMOVED_LINKS

ROBOT = get_robot("panda")
CHAIN = robot_chain(ROBOT)


def _random_configs(n, seed):
    return np.random.default_rng(seed).uniform(CHAIN.lower_rad, CHAIN.upper_rad, size=(n, CHAIN.n_dof))


def test_the_panda_is_installed_and_is_not_the_default():
    """panda is a registered robot beside iiwa14."""
    assert {"iiwa14", "panda"} <= set(robot_names()) and ROBOT.name == "panda"


def test_the_built_urdf_has_the_sponge_on_the_flange_and_no_hand():
    """No hand or finger is left; the sponge hangs from the flange; every mesh path exists."""
    root = ET.parse(ROBOT.urdf_path).getroot()
    links = {el.get("name") for el in root.findall("link")}
    assert not links & set(REMOVED_LINKS)
    weld = {j.find("child").get("link"): j.find("parent").get("link") for j in root.findall("joint")}
    assert weld[ROBOT.sponge_link] == FLANGE_LINK and weld[ROBOT.tool_link] == ROBOT.sponge_link
    meshes = [m.get("filename") for m in root.iter("mesh")]
    assert meshes and all(not f.startswith("package://") and __import__("os").path.isfile(f) for f in meshes)
    assert ROBOT.n_dof == 7 and all(j.kind == "revolute" for j in ROBOT.arm_joints)


def test_numeric_and_casadi_fk_match_pybullet_link_frames():
    """Every link frame (and the CasADi tool pose) agrees with pybullet's to 1e-6 over random q."""
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(ROBOT.urdf_path), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE,
                           physicsClientId=cid)
        index = {pb.getJointInfo(body, j, physicsClientId=cid)[12].decode(): j
                 for j in range(pb.getNumJoints(body, physicsClientId=cid))}
        joints = {pb.getJointInfo(body, j, physicsClientId=cid)[1].decode(): j
                  for j in range(pb.getNumJoints(body, physicsClientId=cid))}
        for q in _random_configs(40, seed=3):
            for name, v in zip(ROBOT.arm_joint_names, q, strict=True):
                pb.resetJointState(body, joints[name], float(v), physicsClientId=cid)
            poses = CHAIN.link_poses(q)
            for k, link in enumerate(CHAIN.link_names[1:], start=1):
                s = pb.getLinkState(body, index[link], computeForwardKinematics=1, physicsClientId=cid)
                R = np.array(pb.getMatrixFromQuaternion(s[5])).reshape(3, 3)
                assert np.abs(poses[k][:3, 3] - s[4]).max() < 1e-6
                assert np.abs(poses[k][:3, :3] - R).max() < 1e-6
            p, R = (np.asarray(v) for v in CHAIN.casadi_fk(q))
            np.testing.assert_allclose(p.reshape(-1), poses[-1][:3, 3], atol=1e-12)
            np.testing.assert_allclose(R, poses[-1][:3, :3], atol=1e-12)
    finally:
        pb.disconnect(cid)


def test_fk_follows_a_moved_and_turned_base_as_the_simulator_does():
    """Base at (0.2, 0.6) turned 90 deg: the chain's tool pose is the simulator's."""
    from tamp_wipe.sim import World

    moved = dataclasses.replace(ROBOT, base_pose=(0.2, 0.6, math.pi / 2))
    with World(Scene(), robot=moved) as w:
        for q in _random_configs(5, seed=4):
            w.reset_arm(q)
            s = w.robot_state()
            T = robot_chain(moved).fk(q)
            assert np.abs(T[:3, 3] - s.tip_position_m).max() < 1e-6
            assert np.abs(T[:3, :3] - s.tip_rotation).max() < 1e-6
    np.testing.assert_allclose(robot_chain(moved).fk(q)[:2, 3], [0.2, 0.6] + CHAIN.fk(q)[[1, 0], 3] * [-1, 1])


def test_the_nominal_posture_holds_the_sponge_down_over_the_table():
    """FK(nominal_q): the sponge tip at (0.5, 0, 0.30) m, bottom face down."""
    T = CHAIN.fk(ROBOT.nominal_q)
    np.testing.assert_allclose(T[:3, 3], [0.5, 0.0, 0.30], atol=1e-3)
    np.testing.assert_allclose(T[:3, :3], sponge_down_rotation(0.0), atol=1e-3)


def test_the_simulator_loads_it_at_its_park_posture_out_of_view():
    """World(robot=panda): 7 joints, the tool where FK puts it, no arm pixel in the top camera."""
    from tamp_wipe.sim import World

    with World(Scene(), robot=ROBOT) as w:
        s = w.robot_state()
        assert s.q.shape == (7,) and s.mass_matrix.shape == (7, 7) and s.jacobian.shape == (6, 7)
        np.testing.assert_allclose(s.q, ROBOT.park_q, atol=1e-9)
        np.testing.assert_allclose(s.tip_position_m, CHAIN.fk(ROBOT.park_q)[:3, 3], atol=1e-6)
        assert not np.any(w.render_top().segmentation == w.robot_id)


def test_its_self_collision_pairs_skip_adjacent_links():
    """The derived pairs hold no two links one joint apart and include the base and the sponge."""
    from tamp_wipe.core.scene import Sponge
    from tamp_wipe.motion.self_collision import adjacent_pairs, self_collision_pairs

    pairs = set(self_collision_pairs(ROBOT, Sponge().size_m))
    assert not pairs & adjacent_pairs(ROBOT)
    assert (ROBOT.base_link, ROBOT.sponge_link) in pairs


@pytest.mark.parametrize("experiment", ["formulations", "scaling"])
def test_eval_refuses_another_robot_where_no_arm_runs(capsys, tmp_path, experiment):
    """`eval formulations --robot panda`: exit 2, one line; the run makes no folder."""
    from tamp_wipe.cli import main

    code = main(["eval", experiment, "--robot", "panda", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--robot" in err and not (tmp_path / "o").exists()


@pytest.mark.slow
def test_the_panda_cleans_fig3_with_the_oracle():
    """Fig. 3 with the oracle on the Panda: all dirt off, force RMS <= 5 %, no arm collision."""
    from tamp_wipe.api import solve
    from tamp_wipe.loop.config import SolveConfig
    from tamp_wipe.robots import RobotConfig

    config = SolveConfig(observer="oracle", rounds=1, robot=RobotConfig("panda"))
    report = solve("wipe:fig3_five_dirt", config)
    assert report.success and report.dirt_removed_pct > 99.0
    assert report.force.rms_error_pct <= 5.0 and not report.arm_collisions


NEAR_BASE = """(define (problem near-base) (:domain wipe)
  (:objects table - surface d1 - dirt)
  (:init (on d1 table) (dirty d1) (= (x d1) 0.33) (= (y d1) 0.0) (= (radius d1) 0.015))
  (:goal (not (dirty d1))))
"""


def test_reach_is_the_robots_own(tmp_path, capsys):
    """Dirt 0.33 m from the base: out of the iiwa's reach (elbow limit), in the Panda's; plan says so."""
    import json

    from tamp_wipe.cli import main
    from tamp_wipe.operators.wipe import Wipe
    from tamp_wipe.task import load_problem

    path = tmp_path / "near.pddl"
    path.write_text(NEAR_BASE, encoding="utf-8")
    scene = load_problem(path).scene
    assert "d1" in Wipe.unworkable(scene, get_robot("iiwa14")) and not Wipe.unworkable(scene, ROBOT)
    argv = ["plan", str(path), "--no-motion-planning", "--json"]
    assert main([*argv, "--robot", "iiwa14"]) == 1
    capsys.readouterr()
    assert main([*argv, "--robot", "panda"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["unreachable"] == [] and ["wipe", "d1", "table"] in out["plan"]
