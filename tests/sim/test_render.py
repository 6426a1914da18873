"""Rendering: what the top and perspective cameras show, depth, segmentation, backdrops."""

import numpy as np
import pytest
from sim_drive import place_tip

from tamp_wipe.core import DirtPatch, Scene
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.sim import World

FIG3 = ((0.6, 0.2), (0.4, -0.2), (0.7, 0.0), (0.6, -0.2), (0.4, 0.2))


def test_parked_arm_is_out_of_the_camera_view(world):
    """At PARK_Q no pixel of the top camera's segmentation belongs to the arm."""
    img = world.render_top()
    assert img.rgb.shape == (480, 640, 3) and img.rgb.dtype == np.uint8
    assert not np.any(img.segmentation == world.robot_id)
    assert np.any(img.segmentation == world.table_id)
    assert np.any(img.segmentation == world.plate_ids["plate1"])


def test_arm_over_the_table_is_in_view(world):
    """With the sponge just above the table the arm does show up (the check can fail)."""
    place_tip(world, np.array([0.6, 0.0, world.scene.table.top_z_m + 0.05]))
    img = world.render_top()
    assert np.any(img.segmentation == world.robot_id)


def test_depth_is_metric_along_the_axis(world):
    """Depth at the image centre is the camera height over the table top."""
    img = world.render_top()
    h = world.camera.height_above_table_m
    centre = img.depth_m[img.height // 2, img.width // 2]
    assert centre == pytest.approx(h, abs=2e-3)


def _dark_at(img, world_xy, z):
    """Mean brightness of a 5x5 pixel block at a projected world point."""
    from tamp_wipe.sim import project_points

    u, v = project_points(np.array([[*world_xy, z]]), img)[0]
    r, c = int(round(v)), int(round(u))
    return float(img.rgb[r - 2 : r + 3, c - 2 : c + 3].astype(float).mean())


def test_render_shows_dirt_where_the_scene_puts_it():
    """Projected dirt centres are dark; points between them are light."""
    scene = Scene(dirt=tuple(DirtPatch(f"d{i}", "table", x, y, 0.02) for i, (x, y) in enumerate(FIG3)))
    with World(scene) as w:
        img = w.render_top()
        top = scene.table.top_z_m
        clean = _dark_at(img, (0.5, 0.0), top)
        for xy in FIG3:
            assert _dark_at(img, xy, top) < 0.6 * clean
        for xy in ((0.5, 0.1), (0.75, -0.3), (0.3, 0.0)):
            assert _dark_at(img, xy, top) > 180


def test_render_shows_dirt_on_a_plate(world):
    """The plate's dirt is dark in the image, the rest of the plate light."""
    img = world.render_top()
    z = world.scene.surface_top_z_m("plate1")
    assert _dark_at(img, (0.57, -0.13), z) < 120
    assert _dark_at(img, (0.50, -0.20), z) > 200
    top = world.scene.table.top_z_m
    assert _dark_at(img, (0.65, 0.2), top) < 120  # the table's dirt, not its mirror image
    assert _dark_at(img, (0.65, -0.2), top) > 180


def test_render_rgb_backdrop_replaces_the_floor_only_for_that_frame(world):
    """With a backdrop, empty pixels show it (floor hidden); the next render has the floor."""
    from tamp_wipe.sim.camera import perspective_camera

    cam = perspective_camera(world.scene, 160, 120)
    corner = (2, 2)  # far floor or background in this view, never the table
    backdrop = np.zeros((120, 160, 3), dtype=np.uint8)
    backdrop[:] = (255, 0, 255)
    img = world.render_rgb(cam, 160, 120, backdrop=backdrop)
    assert tuple(img[corner]) == (255, 0, 255)
    full = world.render(cam, 160, 120)
    assert not np.any(np.all(full.rgb == (255, 0, 255), axis=-1))
    table = full.segmentation == world.table_id
    assert np.array_equal(img[table], full.rgb[table])
    with pytest.raises(InvalidArgument):
        world.render_rgb(cam, 160, 120, backdrop=backdrop[:10])


def test_table_segmentation_covers_its_textured_top(world):
    """The table top's tiles count as the table in renders (no other body id on the top)."""
    img = world.render_top()
    ids = set(np.unique(img.segmentation).tolist())
    assert ids <= {-1, world.robot_id, world.table_id, world.plate_ids["plate1"], world.floor_id}


def test_top_camera_matrices_are_the_ones_render_top_uses(world):
    """top_camera_matrices is the placement's top camera, and render_top renders with it."""
    from tamp_wipe.sim.camera import top_camera

    cam = world.top_camera_matrices(320, 240)
    assert cam == top_camera(world.scene.table, 320, 240, world.camera)
    img = world.render_top(320, 240)
    assert img.view_matrix == cam.view_matrix and img.projection_matrix == cam.projection_matrix
