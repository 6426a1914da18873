"""Detection on real TinyRenderer frames of the simulated world (sim.World.render_top)."""

import math

import numpy as np
import pytest

pytest.importorskip("pybullet")

from tamp_wipe.core.scene import DirtPatch, Plate, Scene  # noqa: E402
from tamp_wipe.experiments.perception import (  # noqa: E402
    CONDITIONS,
    LIGHTINGS,
    SceneSampler,
    match_detections,
)
from tamp_wipe.perception import camera_of, detect_dirt  # noqa: E402
from tamp_wipe.sim.appearance import Appearance  # noqa: E402
from tamp_wipe.sim.world import World  # noqa: E402

PLATES = (Plate("plate1", 0.5, -0.2), Plate("plate2", 0.8, 0.2))
ARM_OVER_TABLE_Q = np.array([0.3, 0.9, 0.0, -1.2, 0.0, 1.0, 0.0])
"""Arm reaching over the table's near half (covers (0.6, 0.2) from the camera)."""
ARM_OVER_PLATE_Q = np.array([-0.2, 1.0, 0.0, -1.0, 0.0, 1.1, 0.0])
"""Arm hiding most of a plate at (0.5, -0.2)."""


def _render(scene, q0=None, **appearance):
    with World(scene, q0=q0, appearance=Appearance(**appearance)) as world:
        return world.render_top()


def _detect(scene, image):
    return detect_dirt(image, plate_hints={p.name: (p.x_m, p.y_m) for p in scene.plates})


def _assert_all_found(scene, result, tol_m=3e-3):
    m = match_detections(result.blobs, scene.dirt)
    assert not m.missed, f"missed {[d.name for d in m.missed]}"
    assert not m.false, f"false detections at {[(b.surface, b.x_m, b.y_m) for b in m.false]}"
    for d, b in m.pairs:
        assert math.hypot(b.x_m - d.x_m, b.y_m - d.y_m) < tol_m


def test_table_pixels_unproject_onto_table_plane():
    """Depth + camera model put every table pixel on z = 0.145 and plate pixels on 0.155."""
    scene = Scene(plates=PLATES)
    with World(scene) as world:
        img = world.render_top()
        plate_ids = set(world.plate_ids.values())
        table_id = world.table_id
    z = camera_of(img).depth_to_points(img.depth_m)[..., 2]
    assert np.abs(z[img.segmentation == table_id] - 0.145).max() < 2e-3  # side walls: < 2 mm
    assert np.median(np.abs(z[img.segmentation == table_id] - 0.145)) < 1e-5
    on_plates = np.isin(img.segmentation, list(plate_ids))
    assert np.median(np.abs(z[on_plates] - 0.155)) < 1e-5


def test_known_point_projects_onto_its_pixel():
    """A plate centre projects onto a pixel of that plate, and table corners onto the table's box."""
    scene = Scene(plates=(Plate("plate1", 0.42, 0.27),))
    with World(scene) as world:
        img = world.render_top()
        pid, tid = world.plate_ids["plate1"], world.table_id
    cam = camera_of(img)
    (u, v), _ = cam.world_to_pixel(np.array([0.42, 0.27, 0.155]))
    assert img.segmentation[int(round(v)), int(round(u))] == pid
    corners = np.array([[0.25, -0.4, 0.145], [1.05, 0.4, 0.145]])
    uv, _ = cam.world_to_pixel(corners)
    vs, us = np.nonzero(img.segmentation == tid)
    # The top face's corners bound the table's pixels (its side faces are hidden from above).
    assert min(uv[:, 0]) == pytest.approx(us.min(), abs=1.0)
    assert max(uv[:, 0]) == pytest.approx(us.max(), abs=1.0)
    assert min(uv[:, 1]) == pytest.approx(vs.min(), abs=1.0)
    assert max(uv[:, 1]) == pytest.approx(vs.max(), abs=1.0)


def test_plates_found_where_they_are():
    """Plates come out of the depth image within 1 mm of their true centres."""
    scene = Scene(plates=PLATES)
    r = _detect(scene, _render(scene))
    found = {s.name: s for s in r.surfaces if s.name != "table"}
    assert set(found) == {"plate1", "plate2"}
    for p in PLATES:
        assert math.hypot(found[p.name].center_xy_m[0] - p.x_m, found[p.name].center_xy_m[1] - p.y_m) < 1e-3
        assert found[p.name].radius_m == pytest.approx(p.radius_m, abs=2e-3)


def test_clean_scene_has_no_detections():
    """A clean table with plates gives no blobs."""
    scene = Scene(plates=PLATES)
    assert _detect(scene, _render(scene)).blobs == ()


def test_clean_wood_scene_has_no_detections():
    """The wood-grain table without dirt gives no blobs."""
    scene = Scene(plates=PLATES)
    assert _detect(scene, _render(scene, wood=True, wood_seed=3)).blobs == ()


def test_table_and_plate_dirt_found():
    """Dirt on the table and on both plates is found on the right surfaces within 1 mm."""
    dirt = (
        DirtPatch("d1", "table", 0.6, 0.2, 0.015),
        DirtPatch("d2", "plate1", 0.52, -0.18, 0.02),
        DirtPatch("d3", "plate2", 0.78, 0.22, 0.01),
    )
    scene = Scene(plates=PLATES, dirt=dirt)
    r = _detect(scene, _render(scene))
    _assert_all_found(scene, r, tol_m=1e-3)
    for d, b in match_detections(r.blobs, dirt).pairs:
        assert b.area_m2 == pytest.approx(math.pi * d.radius_m**2, rel=0.25)
        assert b.thickness == pytest.approx(d.stubbornness, rel=0.1)  # the documented 10 % (white light)


def test_small_dirt_found():
    """5 mm radius patches on the table and a plate are found within 2 mm."""
    dirt = (DirtPatch("d1", "table", 0.33, 0.31, 0.005), DirtPatch("d2", "plate2", 0.83, 0.17, 0.005))
    scene = Scene(plates=PLATES, dirt=dirt)
    _assert_all_found(scene, _detect(scene, _render(scene)), tol_m=2e-3)


def test_dirt_touching_plate_rim_found():
    """A patch on a plate that touches its rim is found on that plate."""
    d = DirtPatch("d1", "plate1", 0.5 + 0.0849, -0.2, 0.015)
    scene = Scene(plates=PLATES, dirt=(d,))
    _assert_all_found(scene, _detect(scene, _render(scene)), tol_m=2e-3)


def test_arm_over_table_hides_only_what_is_under_it():
    """With the arm over the table, visible dirt is found and the arm adds no blobs."""
    dirt = (
        DirtPatch("d1", "table", 0.6, 0.2, 0.015),  # under the arm
        DirtPatch("d2", "table", 0.45, 0.05, 0.01),
        DirtPatch("d3", "plate1", 0.55, -0.2, 0.02),
    )
    scene = Scene(plates=(Plate("plate1", 0.5, -0.2),), dirt=dirt)
    r = _detect(scene, _render(scene, q0=ARM_OVER_TABLE_Q, shadow=True))
    m = match_detections(r.blobs, dirt)
    assert not m.false
    assert {d.name for d in m.missed} == {"d1"}


def test_partly_hidden_plate_keeps_its_centre():
    """A plate mostly hidden by the arm is still found, its centre within 6 mm."""
    scene = Scene(plates=(Plate("plate1", 0.5, -0.2),))
    r = _detect(scene, _render(scene, q0=ARM_OVER_PLATE_Q))
    (plate,) = [s for s in r.surfaces if s.name == "plate1"]
    assert math.hypot(plate.center_xy_m[0] - 0.5, plate.center_xy_m[1] + 0.2) < 6e-3
    assert r.blobs == ()


@pytest.mark.parametrize("lighting", ["dim", "warm", "cool", "grazing", "shadow_warm"])
def test_lighting_keeps_detections(lighting):
    """Under each lighting every patch of a mixed scene is found and nothing else."""
    scene = SceneSampler(table_dirt=(3, 3), plate_dirt=(1, 1), plates=(2, 2)).sample(11)
    image = _render(scene, **LIGHTINGS[lighting])
    _assert_all_found(scene, _detect(scene, image))


def test_wood_table_under_warm_light_keeps_detections():
    """On the wood-grain table in warm light every patch is found and nothing else."""
    scene = SceneSampler(table_dirt=(4, 4), plate_dirt=(1, 1), plates=(1, 1)).sample(12)
    cond = next(c for c in CONDITIONS if c.name == "wood/warm")
    _assert_all_found(scene, _detect(scene, _render(scene, **cond.appearance_kwargs(12))))


@pytest.mark.parametrize("seed", [3, 100007])
def test_wood_grain_through_the_default_camera_is_not_dirt(seed):
    """Clean wood table in grazing light through the realsense-like camera: no blob, and a patch is found.

    The camera's noise filter softens the grain below what the old texture test called
    textured, so grain lines seeded 118 and 125 blobs in these two frames."""
    from tamp_wipe.sim.sensor import apply_sensor, frame_rng, sensor_preset

    cond = next(c for c in CONDITIONS if c.name == "wood/grazing")
    camera = sensor_preset("realsense-like")
    clean = SceneSampler().sample(seed, clean=True)
    image = apply_sensor(_render(clean, **cond.appearance_kwargs(seed)), camera, frame_rng(seed, 0))
    assert _detect(clean, image).blobs == ()
    dirty = Scene(dirt=(DirtPatch("d1", "table", 0.45, 0.0, 0.015, 1.0),))
    image = apply_sensor(_render(dirty, **cond.appearance_kwargs(seed)), camera, frame_rng(seed, 0))
    _assert_all_found(dirty, _detect(dirty, image))


@pytest.mark.slow
@pytest.mark.parametrize("condition", [c.name for c in CONDITIONS])
def test_sweep_random_scenes(condition):
    """Ten random scenes and three clean ones per condition: all found, none false."""
    cond = next(c for c in CONDITIONS if c.name == condition)
    sampler = SceneSampler()
    for seed in range(10):
        scene = sampler.sample(seed)
        _assert_all_found(scene, _detect(scene, _render(scene, **cond.appearance_kwargs(seed))))
    for seed in range(100, 103):
        scene = sampler.sample(seed, clean=True)
        assert _detect(scene, _render(scene, **cond.appearance_kwargs(seed))).blobs == ()


def test_thin_dirt_limit_on_plain_surfaces():
    """Thickness 0.1 is found on the plain table and a plate (estimate within 20 %); 0.03 is not."""
    plate = Plate("plate1", 0.5, -0.2)
    thick = Scene(
        plates=(plate,),
        dirt=(
            DirtPatch("d1", "table", 0.6, 0.2, 0.015, 0.1),
            DirtPatch("d2", "plate1", 0.5, -0.2, 0.015, 0.1),
        ),
    )
    r = _detect(thick, _render(thick))
    _assert_all_found(thick, r)
    assert all(b.thickness == pytest.approx(0.1, rel=0.2) for b in r.blobs)
    faint = Scene(
        plates=(plate,),
        dirt=(
            DirtPatch("d1", "table", 0.6, 0.2, 0.015, 0.03),
            DirtPatch("d2", "plate1", 0.5, -0.2, 0.015, 0.03),
        ),
    )
    assert _detect(faint, _render(faint)).blobs == ()
