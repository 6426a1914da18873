"""Detection on rendered frames through a real camera's faults: noise, blur, JPEG, contrast, depth noise."""

import math

import cv2
import numpy as np
import pytest

pytest.importorskip("pybullet")

from tamp_wipe.core.physics import CLEAN_THRESHOLD  # noqa: E402
from tamp_wipe.core.scene import DirtPatch, Plate, Scene  # noqa: E402
from tamp_wipe.experiments.perception import SceneSampler, match_detections  # noqa: E402
from tamp_wipe.perception import DetectorConfig, detect_dirt  # noqa: E402
from tamp_wipe.sim.appearance import Appearance  # noqa: E402
from tamp_wipe.sim.sensor import SensorModel, sensor_preset  # noqa: E402
from tamp_wipe.sim.world import World  # noqa: E402

SEEDS = (0, 3, 5)
"""Benchmark scenes with plates and dirt on the table and on plates (seeds 0 and 3: 3 plates each)."""


def _render(scene: Scene):
    with World(scene, appearance=Appearance()) as world:
        return world.render_top()


@pytest.fixture(scope="module")
def frames():
    """(scene, clean frame) of the benchmark scenes SEEDS, rendered once."""
    out = []
    for seed in SEEDS:
        scene = SceneSampler().sample(seed)
        out.append((scene, _render(scene)))
    return out


@pytest.fixture(scope="module")
def residue():
    """(scene, clean frame): patches of 0.03 (clean), 0.05 and 0.06 units on the table and two plates."""
    plates = (Plate("plate1", 0.55, -0.2, radius_m=0.12), Plate("plate2", 0.82, -0.15, radius_m=0.12))
    dirt = [DirtPatch(f"t{i}", "table", 0.42 + 0.07 * i, 0.15 + 0.08 * (i % 2), 0.016, h)
            for i, h in enumerate((0.03, 0.05, 0.06, 0.05, 0.06))]
    dirt += [DirtPatch("p0", "plate1", 0.50, -0.2, 0.015, 0.05),
             DirtPatch("p1", "plate1", 0.60, -0.2, 0.015, 0.03),
             DirtPatch("p2", "plate2", 0.82, -0.2, 0.015, 0.06)]
    scene = Scene(plates=plates, dirt=tuple(dirt))
    return scene, _render(scene)


def _through(image, effect, seed=0):
    """The frame with ``effect(rgb, depth, rng) -> (rgb, depth)`` applied."""
    rgb, depth = effect(image.rgb, image.depth_m, np.random.default_rng(seed))
    return image._replace(rgb=np.ascontiguousarray(rgb), depth_m=depth)


def _sensor(**fields):
    return SensorModel(**fields).apply


def _detect(scene, image, config=None):
    return detect_dirt(image, plate_hints={p.name: (p.x_m, p.y_m) for p in scene.plates}, config=config)


def _check_all(frames, effect, *, max_median_mm=1.0):
    """Every patch of every scene found on its surface, nothing else, centroid median within the bound."""
    errors = []
    for scene, image in frames:
        result = _detect(scene, _through(image, effect))
        m = match_detections(result.blobs, scene.dirt)
        assert not m.missed, f"missed {[(d.name, d.surface) for d in m.missed]}"
        assert not m.false, f"false {[(b.surface, round(b.x_m, 3), round(b.y_m, 3)) for b in m.false]}"
        assert len(result.surfaces) == 1 + len(scene.plates)
        errors += [1e3 * math.hypot(b.x_m - d.x_m, b.y_m - d.y_m) for d, b in m.pairs]
    assert float(np.median(errors)) < max_median_mm


def _check_residue(residue, effect):
    """Residue from the clean threshold up is reported, 0.03 units (clean for the dirt map) is not."""
    scene, image = residue
    m = match_detections(_detect(scene, _through(image, effect)).blobs, scene.dirt)
    seen = {d.name for d, _ in m.pairs}
    assert not m.false
    assert {d.name for d in scene.dirt if d.stubbornness >= CLEAN_THRESHOLD} <= seen
    assert not {d.name for d in scene.dirt if d.stubbornness < CLEAN_THRESHOLD} & seen


def test_gaussian_noise_keeps_every_patch(frames):
    """Read noise of 8 grey levels: every patch found, nothing false, centroids within 1 mm."""
    _check_all(frames, _sensor(read_noise_dn=8.0))


def test_noise_keeps_the_clean_threshold_in_sight(residue):
    """Under 4 grey levels of read noise dirt of 0.05 units is still seen (old: floor 0.1), 0.03 is not."""
    _check_residue(residue, _sensor(read_noise_dn=4.0))


def test_default_camera_keeps_the_clean_threshold_in_sight(residue):
    """Through the realsense-like preset (shot, read and depth noise, blur, dropouts): 0.05 seen, 0.03 not."""
    _check_residue(residue, sensor_preset("realsense-like").apply)


def test_default_camera_keeps_every_patch(frames):
    """Through the realsense-like preset every patch is found (old: 38 % recall) and nothing else."""
    _check_all(frames, sensor_preset("realsense-like").apply)


def test_salt_and_pepper_does_not_hide_dirt(frames):
    """2 % impulse pixels: every patch found (old: half of them)."""
    _check_all(frames, _sensor(impulse_fraction=0.02))


def test_jpeg_gives_no_false_detections_and_keeps_centroids(frames):
    """JPEG at quality 80: no ringing blob at rims or round patches, centroids within 1 mm (old: 1.3 mm)."""
    _check_all(frames, _sensor(jpeg_quality=80))


def test_defocus_blur_keeps_patches_apart(frames):
    """Defocus of 2 px: every patch found once, no blob along blurred rims and borders."""
    _check_all(frames, _sensor(defocus_sigma_px=2.0))


def test_low_contrast_still_shows_dirt(frames):
    """Contrast reduced to 5 % about mid-grey (dirt 5 grey levels deep): every patch found (old: none)."""

    def flat(rgb, depth, rng):
        return np.clip((rgb.astype(float) - 128.0) * 0.05 + 128.0, 0, 255).round().astype(np.uint8), depth

    _check_all(frames, flat)


def test_linear_light_contrast_keeps_greyed_dirt_apart_from_shadow(frames):
    """The sensor's contrast 0.2 about the frame's mean, in linear light: every patch found.

    It pulls dirt on the grey table towards grey too, so its change from the clean colour
    turns towards a shadow's (the shadow test took every table patch of a scene for one)."""
    _check_all(frames, _sensor(contrast=0.2))


@pytest.mark.parametrize("min_area_m2,found", [(DetectorConfig().shadow_min_area_m2, True), (0.0, False)])
def test_a_small_patch_greyed_by_jpeg_is_not_a_shadow(min_area_m2, found):
    """JPEG at quality 50 takes the hue of 5 mm patches (chroma subsampling): a grey spot, a scaled
    copy of the table's colour like a shadow. Shadow-like regions smaller than a cast shadow stay
    dirt; without that rule (area 0) the shadow test drops the patch."""
    dirt = tuple(DirtPatch(f"d{i}", "table", x, y, 0.005, 1.0)
                 for i, (x, y) in enumerate([(0.92, -0.21), (0.45, 0.25), (0.62, -0.3)]))
    scene = Scene(plates=(Plate("plate1", 0.6, 0.05, radius_m=0.1),), dirt=dirt)
    image = _through(_render(scene), _sensor(jpeg_quality=50))
    result = _detect(scene, image, DetectorConfig(shadow_min_area_m2=min_area_m2))
    m = match_detections(result.blobs, scene.dirt)
    assert not m.false
    assert (not m.missed) is found, [d.name for d in m.missed]


@pytest.mark.parametrize("sigma_m", [0.002, 0.003])
def test_depth_noise_keeps_surfaces(frames, sigma_m):
    """Depth noise of 2 and 3 mm at the table: every plate and patch found (old: 3 mm, no plate)."""
    table_depth_m = 1.2
    _check_all(frames, _sensor(depth_sigma_m_at_1m=sigma_m / table_depth_m**2, depth_quantum_m=0.001,
                               depth_edge_dropout=0.5))


def test_edge_band_follows_the_blur(frames):
    """The band left out along surface outlines is wider in a blurred frame than in a sharp one."""
    scene, image = frames[0]
    sharp = _detect(scene, image).appearance
    blurred = _detect(scene, _through(image, _sensor(defocus_sigma_px=2.0))).appearance
    assert all(b.margin_px > s.margin_px for s, b in zip(sharp, blurred, strict=True))


def test_clean_frames_are_unchanged_by_the_noise_handling(frames):
    """On the simulator's clean frames the noise handling does nothing: same blobs with it off."""
    off = DetectorConfig(max_edge_band_px=0, blob_relative_floor=0.0, denoise_above_grey=1e9, impulse_min=1.0)
    for scene, image in frames:
        a, b = _detect(scene, image), _detect(scene, image, off)
        assert len(a.blobs) == len(b.blobs)
        for x, y in zip(a.blobs, b.blobs, strict=True):
            assert math.hypot(x.x_m - y.x_m, x.y_m - y.y_m) < 3e-4
            assert x.thickness == pytest.approx(y.thickness, rel=0.05)


def test_tilted_table_is_one_plane(frames):
    """A camera pose 0.7 deg off (the table seen tilted, 1 cm across): table and plates found, dirt too."""
    scene, image = frames[0]
    h, w = image.depth_m.shape
    ramp = np.linspace(-0.005, 0.005, w)[None, :] * np.ones((h, 1))
    tilted = image._replace(depth_m=image.depth_m + ramp)
    result = _detect(scene, tilted)
    assert len(result.surfaces) == 1 + len(scene.plates)
    flat_table = _detect(scene, image).surfaces[0].mask.sum()
    assert result.surfaces[0].mask.sum() > 0.97 * flat_table
    m = match_detections(result.blobs, scene.dirt)
    assert not m.missed and not m.false


def test_impulse_filter_is_chosen_from_the_image():
    """The noise estimate finds impulse pixels and white noise in a frame and nothing in a clean one."""
    from tamp_wipe.perception.noise import denoise, noise_sigma

    rng = np.random.default_rng(1)
    flat = np.full((240, 320, 3), 150, np.uint8)
    cv2.circle(flat, (160, 120), 40, (90, 70, 40), -1)
    assert denoise(flat, sigma_min_grey=1.0, impulse_min=3e-5).noise.filters == ()
    noisy = np.clip(flat + rng.normal(0, 5, flat.shape), 0, 255).astype(np.uint8)
    assert noise_sigma(noisy[..., 0].astype(float)) == pytest.approx(5.0, rel=0.15)
    salted = flat.copy()
    salted[rng.random(flat.shape[:2]) < 0.01] = 255
    found = denoise(salted, sigma_min_grey=1.0, impulse_min=3e-5)
    assert found.noise.filters == ("median3",) and found.noise.impulse_fraction > 1e-3
