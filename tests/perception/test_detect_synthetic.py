"""Detection on numpy ray-cast images (no simulator): behaviour of each detector stage."""

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.perception import DetectorConfig, detect_dirt
from tamp_wipe.perception.overlay import draw_overlay

from .synthetic import SynthDirt, SynthScene, render

PLATES = ((0.5, -0.2, 0.1), (0.8, 0.2, 0.1))
HINTS = {"plate1": (0.5, -0.2), "plate2": (0.8, 0.2)}


def _only(result, surface):
    return [b for b in result.blobs if b.surface == surface]


def test_clean_table_has_no_detections():
    """A clean, flat table gives no blobs."""
    assert detect_dirt(render(SynthScene())).blobs == ()


def test_clean_wood_table_with_plates_has_no_detections():
    """Wood grain and plates without dirt give no blobs."""
    r = detect_dirt(render(SynthScene(plates=PLATES, wood=True)), plate_hints=HINTS)
    assert r.blobs == ()


def test_table_dirt_centroid_and_area():
    """A 15 mm table patch is found within 1 mm with its area within 15 %."""
    r = detect_dirt(render(SynthScene(dirt=(SynthDirt(0.6, 0.2, 0.015),))))
    (b,) = r.blobs
    assert b.surface == "table"
    assert np.hypot(b.x_m - 0.6, b.y_m - 0.2) < 1e-3
    assert b.area_m2 == pytest.approx(np.pi * 0.015**2, rel=0.15)


def test_polygon_surrounds_centroid_with_matching_area():
    """The world polygon encloses the centroid and has about the blob's area."""
    (b,) = detect_dirt(render(SynthScene(dirt=(SynthDirt(0.7, -0.1, 0.02),)))).blobs
    poly = np.array(b.polygon)
    x, y = poly[:, 0], poly[:, 1]
    shoelace = 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))
    assert shoelace == pytest.approx(b.area_m2, rel=0.2)
    assert x.min() < b.x_m < x.max() and y.min() < b.y_m < y.max()


def test_plates_found_from_depth_and_named_by_hints():
    """Raised discs become surfaces named after the nearest hinted plate."""
    r = detect_dirt(render(SynthScene(plates=PLATES)), plate_hints={"b": (0.81, 0.19), "a": (0.49, -0.2)})
    plates = {s.name: s for s in r.surfaces if s.name != "table"}
    assert set(plates) == {"a", "b"}
    assert np.hypot(*(np.subtract(plates["a"].center_xy_m, (0.5, -0.2)))) < 2e-3
    assert plates["b"].radius_m == pytest.approx(0.1, abs=3e-3)
    assert plates["a"].z_m == pytest.approx(0.155, abs=5e-4)


def test_plates_without_hints_are_numbered_by_x():
    """Without hints plates are plate1, plate2 in order of x."""
    r = detect_dirt(render(SynthScene(plates=PLATES)))
    names = {s.name: s.center_xy_m[0] for s in r.surfaces if s.name != "table"}
    assert names["plate1"] < names["plate2"]


def test_unmatched_plate_is_unknown():
    """A disc far from every hinted position is called unknown_plate1."""
    r = detect_dirt(render(SynthScene(plates=PLATES)), plate_hints={"plate1": (0.5, -0.2)})
    assert {s.name for s in r.surfaces} == {"table", "plate1", "unknown_plate1"}


def test_plate_dirt_is_on_that_plate():
    """Dirt on a plate is reported on that plate at the plate-top height."""
    r = detect_dirt(
        render(SynthScene(plates=PLATES, dirt=(SynthDirt(0.52, -0.18, 0.02),))), plate_hints=HINTS
    )
    (b,) = r.blobs
    assert b.surface == "plate1"
    assert np.hypot(b.x_m - 0.52, b.y_m - 0.18 * -1) < 1e-3


def test_small_dirt_is_found():
    """A 5 mm radius patch is detected within 1.5 mm."""
    (b,) = detect_dirt(render(SynthScene(dirt=(SynthDirt(0.45, -0.25, 0.005),)))).blobs
    assert np.hypot(b.x_m - 0.45, b.y_m + 0.25) < 1.5e-3


def test_dirt_touching_plate_rim_is_found():
    """A patch on a plate touching its rim is found on the plate."""
    d = SynthDirt(0.8 + 0.09, 0.2, 0.01)
    (b,) = detect_dirt(render(SynthScene(plates=PLATES, dirt=(d,))), plate_hints=HINTS).blobs
    assert b.surface == "plate2"
    assert np.hypot(b.x_m - d.x_m, b.y_m - d.y_m) < 2e-3


def test_occluder_gives_no_false_detections():
    """An object above the table hides what is under it and adds no blobs."""
    scene = SynthScene(dirt=(SynthDirt(0.4, 0.25, 0.01),), occluder=(0.6, -0.1, 0.8, 0.05), wood=True)
    (b,) = detect_dirt(render(scene)).blobs
    assert np.hypot(b.x_m - 0.4, b.y_m - 0.25) < 1e-3


@pytest.mark.parametrize(
    "light,light_rgb", [(0.55, (1.0, 1.0, 1.0)), (1.0, (1.0, 0.8, 0.6)), (0.8, (0.7, 0.8, 1.0))]
)
def test_lighting_changes_keep_detections(light, light_rgb):
    """Dimmer or coloured light keeps one blob per patch and none on clean plates."""
    scene = SynthScene(
        plates=PLATES,
        dirt=(SynthDirt(0.6, 0.2, 0.01), SynthDirt(0.47, -0.22, 0.01)),
        light=light,
        light_rgb=light_rgb,
    )
    r = detect_dirt(render(scene), plate_hints=HINTS)
    assert sorted(b.surface for b in r.blobs) == ["plate1", "table"]


def test_thicker_dirt_estimates_thicker():
    """A thicker (darker) patch gets a larger thickness estimate."""
    scene = SynthScene(dirt=(SynthDirt(0.5, 0.2, 0.015, 0.5), SynthDirt(0.7, -0.2, 0.015, 1.5)))
    blobs = {round(b.x_m, 1): b for b in detect_dirt(render(scene)).blobs}
    assert blobs[0.7].thickness > blobs[0.5].thickness > 0.0


def test_min_contrast_guard_suppresses_faint_dirt():
    """With min_contrast above a patch's contrast, that patch is not reported."""
    scene = SynthScene(dirt=(SynthDirt(0.6, 0.0, 0.015, 0.5),))
    assert len(detect_dirt(render(scene)).blobs) == 1
    assert detect_dirt(render(scene), config=DetectorConfig(min_contrast=30.0)).blobs == ()


def test_overlay_has_upscaled_shape_and_marks():
    """The overlay is the scaled image with coloured outlines drawn on it."""
    img = render(SynthScene(plates=PLATES, dirt=(SynthDirt(0.6, 0.2, 0.01),)))
    out = draw_overlay(img.rgb, detect_dirt(img, plate_hints=HINTS), scale=2.0)
    assert out.shape == (960, 1280, 3) and out.dtype == np.uint8
    assert np.any(np.all(out == (255, 0, 200), axis=-1))


def test_rejects_mismatched_depth():
    """A depth image of the wrong size is rejected with InvalidArgument."""
    img = render(SynthScene())
    with pytest.raises(InvalidArgument, match="depth"):
        detect_dirt(img._replace(depth_m=img.depth_m[:-1]))
