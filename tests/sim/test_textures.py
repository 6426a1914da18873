"""Dirt textures: the clean look, uploads after a wipe, only the touched tiles reloaded."""

import numpy as np
import pytest
from sim_drive import press_and_slide

from tamp_wipe.core import TABLE, DirtPatch, Scene
from tamp_wipe.sim import World, project_points


def test_wood_table_renders_grain():
    """With the wood appearance the clean table top is textured, not one colour."""
    from tamp_wipe.sim import Appearance

    with World(Scene(), appearance=Appearance(wood=True)) as w:
        img = w.render_top()
        seg = img.segmentation == w.table_id
        assert img.rgb[seg].astype(float).std(axis=0).mean() > 5.0


def _brightness(img, xy, z):
    u, v = project_points(np.array([[*xy, z]]), img)[0]
    r, c = int(round(v)), int(round(u))
    return float(img.rgb[r - 2 : r + 3, c - 2 : c + 3].astype(float).mean())


def test_render_after_wiping_shows_the_dirt_gone():
    """The camera sees a patch dark before a 10 N stroke over it and clean after."""
    scene = Scene(dirt=(DirtPatch("d1", TABLE, 0.6, 0.0, 0.02), DirtPatch("d2", TABLE, 0.4, 0.2, 0.02)))
    top = scene.table.top_z_m
    with World(scene) as w:
        before = w.render_top()
        uploads = w.texture_uploads
        assert w.render_top() is not None and w.texture_uploads == uploads  # nothing changed
        press_and_slide(w, np.array([0.6, -0.06]), np.array([0.6, 0.06]), press_n=10.0)
        w.reset_arm(w.robot.park_q)
        after = w.render_top()
        assert w.texture_uploads == uploads + 1
        clean = _brightness(before, (0.5, 0.0), top)
        assert _brightness(before, (0.6, 0.0), top) < 0.6 * clean
        assert _brightness(after, (0.6, 0.0), top) == pytest.approx(clean, abs=3.0)
        assert _brightness(after, (0.4, 0.2), top) < 0.6 * clean  # the other patch is left
        assert w.dirt_clean() == {"d1": True, "d2": False}


def test_a_wipe_reloads_only_the_table_tiles_it_touched():
    """A 10 cm stroke loads a few tile textures, not the whole table top's."""
    scene = Scene(dirt=(DirtPatch("d1", TABLE, 0.6, 0.0, 0.02),))
    with World(scene) as w:
        loads = w.texture_loads
        press_and_slide(w, np.array([0.6, -0.05]), np.array([0.6, 0.05]), press_n=10.0)
        w.render_top()
        assert 1 <= w.texture_loads - loads <= 9
