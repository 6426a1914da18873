"""The friction pairs of ARCHITECTURE.md come out of Bullet's per-body product, measured."""

import numpy as np
import pybullet as p
import pytest
from sim_drive import press_and_slide

from tamp_wipe.core import GRAVITY_MPS2, Plate, Scene
from tamp_wipe.sim import World


def _friction_ratio(cps):
    """|lateral friction force| / normal force summed over contact points."""
    fn = sum(c[9] for c in cps)
    ff = sum(np.array(c[11]) * c[10] + np.array(c[13]) * c[12] for c in cps)
    return float(np.linalg.norm(ff) / fn)


def _push_plate(w, force_n, steps=400):
    """Push plate1 sideways at its centre; return (acceleration [m/s^2], friction ratio)."""
    cid = w.client_id
    body = w.plate_ids["plate1"]
    vs = []
    for _ in range(steps):
        pos = p.getBasePositionAndOrientation(body, physicsClientId=cid)[0]
        p.applyExternalForce(body, -1, [force_n, 0, 0], pos, p.WORLD_FRAME, physicsClientId=cid)
        w.step(w.robot_state().bias)
        vs.append(p.getBaseVelocity(body, physicsClientId=cid)[0][0])
    cps = p.getContactPoints(bodyA=body, bodyB=w.table_id, physicsClientId=cid)
    accel = (vs[-1] - vs[steps // 4]) / ((steps - 1 - steps // 4) * w.timestep_s)
    return accel, _friction_ratio(cps)


@pytest.fixture
def plate_world():
    with World(Scene(plates=(Plate("plate1", 0.6, 0.0, mass_kg=0.5),))) as w:
        for _ in range(100):
            w.step(w.robot_state().bias)
        yield w


def test_pushed_plate_slides_with_plate_table_friction(plate_world):
    """A plate pushed with 3 N accelerates as (F - 0.3 m g) / m; contacts show ratio 0.3."""
    m = 0.5
    accel, ratio = _push_plate(plate_world, 3.0)
    mu = (3.0 - m * accel) / (m * GRAVITY_MPS2)
    assert mu == pytest.approx(0.3, abs=0.015)
    assert ratio == pytest.approx(0.3, abs=0.005)


def test_plate_below_the_slip_force_stays(plate_world):
    """A push of 80 % of 0.3 m g does not move the plate."""
    start = plate_world.plate_positions()["plate1"]
    _push_plate(plate_world, 0.8 * 0.3 * 0.5 * GRAVITY_MPS2)
    assert np.linalg.norm(plate_world.plate_positions()["plate1"] - start) < 1e-4


def test_sponge_slides_on_the_table_with_sponge_friction():
    """While the pressed sponge slides on the table, friction / normal force is 0.5."""
    with World(Scene()) as w:
        ratios = []

        def record(phase, c):
            if phase == "slide" and c.slide_speed_mps > 0.03:
                cps = p.getContactPoints(
                    bodyA=w.robot_id, linkIndexA=w.robot_body.sponge_link, bodyB=w.table_id,
                    physicsClientId=w.client_id,
                )
                ratios.append(_friction_ratio(cps))

        press_and_slide(w, np.array([0.6, -0.05]), np.array([0.6, 0.03]), press_n=10.0,
                        on_step=record)
        assert len(ratios) > 500
        assert np.median(ratios) == pytest.approx(0.5, abs=0.005)


def test_wiping_a_plate_inside_its_force_window_keeps_it_still():
    """At 5 N (window < 7.35 N) the sponge slides over the plate with ratio 0.5; it stays."""
    scene = Scene(plates=(Plate("plate1", 0.6, -0.1),))
    assert scene.force_window("plate1").max_n == pytest.approx(7.3575)
    with World(scene) as w:
        start = w.plate_positions()["plate1"]
        ratios = []

        def record(phase, c):
            if phase == "slide" and c.slide_speed_mps > 0.03:
                assert c.surface == "plate1"
                cps = p.getContactPoints(
                    bodyA=w.robot_id, linkIndexA=w.robot_body.sponge_link, bodyB=w.plate_ids["plate1"],
                    physicsClientId=w.client_id,
                )
                ratios.append(_friction_ratio(cps))

        press_and_slide(w, np.array([0.6, -0.15]), np.array([0.6, -0.07]), press_n=5.0,
                        on_step=record)
        assert np.median(ratios) == pytest.approx(0.5, abs=0.01)
        assert np.linalg.norm(w.plate_positions()["plate1"] - start) < 1e-3


@pytest.mark.slow
def test_wiping_a_plate_above_its_force_window_drags_it():
    """At 12 N (> 7.35 N) the plate slides along with the sponge and hardly any dirt goes."""
    from tamp_wipe.core import DirtPatch

    scene = Scene(plates=(Plate("plate1", 0.6, -0.1),),
                  dirt=(DirtPatch("d2", "plate1", 0.6, -0.1, 0.02),))
    with World(scene) as w:
        start = w.plate_positions()["plate1"]
        press_and_slide(w, np.array([0.6, -0.15]), np.array([0.6, -0.05]), press_n=12.0)
        moved = np.linalg.norm(w.plate_positions()["plate1"] - start)
        assert moved > 0.05
        assert w.dirt_removed_pct()["d2"] < 5.0
