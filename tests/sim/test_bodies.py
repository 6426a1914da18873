"""The bodies the World builds: friction per body, plates resting where the scene puts them."""

import pybullet as p
import pytest


def test_bodies_carry_the_chosen_friction(world):
    """The sponge link, table and plate have those lateral friction values in pybullet."""
    cid = world.client_id
    got = {
        "sponge": p.getDynamicsInfo(world.robot_id, world.robot_body.sponge_link, physicsClientId=cid)[1],
        "table": p.getDynamicsInfo(world.table_id, -1, physicsClientId=cid)[1],
        "plate": p.getDynamicsInfo(world.plate_ids["plate1"], -1, physicsClientId=cid)[1],
    }
    for name, mu in world.friction.items():
        assert got[name] == pytest.approx(mu)


def test_plate_rests_where_the_scene_puts_it(world):
    """Plates start at their scene position, resting on the table, and stay there."""
    for _ in range(200):
        world.step(world.robot_state().bias)
    c = world.plate_positions()["plate1"]
    assert c == pytest.approx([0.55, -0.15, world.scene.table.top_z_m + 0.005], abs=2e-4)
