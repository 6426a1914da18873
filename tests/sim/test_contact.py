"""Dirt removal from the real contacts of the sponge in the pybullet World; arm collisions."""

import numpy as np
import pytest
from sim_drive import place_tip, press_and_slide, push_torque

from tamp_wipe.core import CLEAN_THRESHOLD, TABLE, DirtPatch, Scene
from tamp_wipe.sim import World

SX, SY = 0.08, 0.065


def test_pressing_without_sliding_removes_nothing():
    """Once the sponge has landed, a second of 10 N pressing in place wears nothing."""
    scene = Scene(dirt=(DirtPatch("d1", TABLE, 0.6, 0.0, 0.02),))
    with World(scene) as w:
        place_tip(w, np.array([0.6, 0.0, scene.table.top_z_m + 0.002]))
        xy = np.array([0.6, 0.0])
        for _ in range(300):
            w.step(push_torque(w, xy, press_n=10.0))
        landed = w.dirt_removed_pct()["d1"]
        forces = []
        for _ in range(1000):
            c = w.step(push_torque(w, xy, press_n=10.0))
            forces.append(c.normal_force_n)
            assert c.surface == TABLE
        assert np.mean(forces) == pytest.approx(10.0, rel=0.15)
        # rigid contact: the sponge does not sink noticeably into the table at 10 N
        sink = scene.table.top_z_m - w.robot_state().tip_position_m[2]
        assert abs(sink) < 5e-4
        assert w.dirt_removed_pct()["d1"] == landed
        assert landed < 2.0


def test_sliding_without_pressing_removes_nothing():
    """Sliding across the dirt 1 mm above the table touches nothing and wears nothing."""
    scene = Scene(dirt=(DirtPatch("d1", TABLE, 0.6, 0.0, 0.02),))
    with World(scene) as w:
        contacts = press_and_slide(
            w, np.array([0.6, -0.06]), np.array([0.6, 0.06]), hover_m=0.001, settle_s=0.3
        )
        assert all(c.normal_force_n == 0.0 and c.surface is None for c in contacts)
        gap = w.robot_state().tip_position_m[2] - scene.table.top_z_m
        assert 0.0 < gap < 0.002
        assert w.dirt_removed_pct()["d1"] == 0.0


def test_press_and_slide_wears_only_under_the_footprint():
    """A 10 N stroke clears the cells it passed over and leaves the rest of a big patch."""
    scene = Scene(dirt=(DirtPatch("big", TABLE, 0.6, 0.0, 0.12),))
    with World(scene) as w:
        tips = []
        contacts = press_and_slide(
            w, np.array([0.6, -0.06]), np.array([0.6, 0.06]), press_n=10.0,
            on_step=lambda phase, c: tips.append(w.robot_state().tip_position_m),
        )
        forces = np.array([c.normal_force_n for c in contacts])
        speeds = np.array([c.slide_speed_mps for c in contacts[200:]])
        assert forces.mean() == pytest.approx(10.0, rel=0.15)
        assert np.median(speeds) == pytest.approx(0.05, rel=0.1)
        tips = np.array(tips)
        y0, y1 = tips[:, 1].min(), tips[:, 1].max()
        assert y1 - y0 > 0.1
        m = w.dirt_maps[TABLE]
        xs, ys = m.cell_centers_m()
        h, h0 = m.thickness, m.initial_thickness
        # cells under the sponge for a whole footprint length of the stroke are clean
        mid = np.ix_((ys > y0 + SY / 2 + 0.003) & (ys < y1 - SY / 2 - 0.003), np.abs(xs - 0.6) < 0.03)
        assert h[mid].max() < CLEAN_THRESHOLD
        # cells well beside the path or beyond its ends are untouched
        beside = np.ix_(np.abs(ys) < 0.05, np.abs(xs - 0.6) > SX / 2 + 0.01)
        assert np.array_equal(h[beside], h0[beside])
        ends = np.ix_((ys > y1 + SY / 2 + 0.01) | (ys < y0 - SY / 2 - 0.01), np.abs(xs - 0.6) < 0.03)
        assert np.array_equal(h[ends], h0[ends])
        assert 0.0 < w.dirt_removed_pct()["big"] < 50.0


def test_contact_reports_force_point_and_surface():
    """The step's contact names the table, sums the force and puts the point under the tip."""
    with World(Scene()) as w:
        contacts = press_and_slide(
            w, np.array([0.55, 0.1]), np.array([0.55, 0.12]), press_n=8.0, settle_s=0.3
        )
        c = contacts[-1]
        s = w.robot_state()
        assert c.surface == TABLE
        assert c.normal_force_n == pytest.approx(8.0, rel=0.2)
        assert c.point_m[2] == pytest.approx(w.scene.table.top_z_m, abs=1e-3)
        # a rigid box on a rigid table: the force sits somewhere on the bottom face
        local = s.tip_rotation.T @ (c.point_m - s.tip_position_m)
        assert abs(local[0]) <= SX / 2 + 1e-3 and abs(local[1]) <= SY / 2 + 1e-3
        assert abs(local[2]) < 1e-3


def test_arm_collisions_report_links_other_than_the_sponge(world):
    """An arm link pushed into the table is reported; the sponge alone is not."""
    top = world.scene.table.top_z_m
    place_tip(world, np.array([0.6, 0.0, top - 0.002]))  # sponge slightly in the table
    assert world.arm_collisions() == []
    q = np.array([0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # arm leaning into the table
    world.reset_arm(q)
    pairs = world.arm_collisions()
    assert ("lbr_iiwa_link_4", "table") in pairs
    assert all(link != "sponge" and body in ("table", "plate1") for link, body in pairs)
