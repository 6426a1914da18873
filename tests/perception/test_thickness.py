"""The camera's thickness agrees with the dirt map's: read without saturation up to 3, seen above clean."""

import numpy as np
import pytest

from tamp_wipe.core.dirt_optics import dirt_opacity, thickness_from_opacity
from tamp_wipe.core.physics import CLEAN_THRESHOLD
from tamp_wipe.perception.config import DetectorConfig
from tamp_wipe.perception.detect import _suppress_shadows, _thickness

pytest.importorskip("pybullet")

from tamp_wipe.core.scene import DirtPatch, Plate, Scene  # noqa: E402
from tamp_wipe.experiments.perception import LIGHTINGS, match_detections  # noqa: E402
from tamp_wipe.perception import detect_dirt  # noqa: E402
from tamp_wipe.sim.appearance import Appearance, texture_image  # noqa: E402
from tamp_wipe.sim.world import World  # noqa: E402

SHADE = 0.936
"""TinyRenderer's default light scales a flat top's texture by about this (measured)."""

PLATES = (Plate("plate1", 0.55, -0.2, radius_m=0.12), Plate("plate2", 0.82, -0.15, radius_m=0.12))
THICK = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
THIN = (0.03, 0.05, 0.06)


def _scene() -> Scene:
    """Table patches of every thickness in THICK + THIN, and plate patches of some."""
    table = [DirtPatch(f"t{i}", "table", 0.42 + 0.06 * (i % 5), 0.12 + 0.07 * (i // 5), 0.02, h)
             for i, h in enumerate(THICK + THIN)]
    spots = [(0.50, -0.2), (0.60, -0.2), (0.55, -0.26), (0.55, -0.14), (0.77, -0.15), (0.87, -0.15),
             (0.82, -0.21), (0.82, -0.09)]
    hs = (0.05, 0.06, 1.0, 3.0, 2.0, 2.5, 0.03, 1.5)
    plate = [DirtPatch(f"p{j}", "plate1" if j < 4 else "plate2", x, y, 0.018, h)
             for j, (h, (x, y)) in enumerate(zip(hs, spots, strict=True))]
    return Scene(plates=PLATES, dirt=tuple(table + plate))


@pytest.fixture(scope="module", params=["default", "dim", "grazing"])
def seen(request):
    """(scene, {patch name: estimated thickness}) for one render under a white lighting."""
    scene = _scene()
    with World(scene, appearance=Appearance(**LIGHTINGS[request.param])) as world:
        image = world.render_top()
    result = detect_dirt(image, plate_hints={p.name: (p.x_m, p.y_m) for p in scene.plates})
    match = match_detections(result.blobs, scene.dirt)
    assert not match.false
    return scene, {d.name: b.thickness for d, b in match.pairs}


def test_texture_tells_thick_dirt_apart():
    """Drawn dirt of 2.5, 2.75 and 3 units differs by grey levels (the old exp law: by none)."""
    a = Appearance()
    for base in (a.table_rgb, a.plate_rgb):
        img = texture_image(np.array([[2.5, 2.75, 3.0]]), np.array([[base] * 3]), a)[0].astype(int)
        assert np.abs(img[0] - img[2]).max() >= 4
        assert np.abs(img[1] - img[2]).max() >= 2


def test_opacity_law_round_trips():
    """thickness_from_opacity inverts dirt_opacity over the whole accepted range."""
    h = np.array([0.0, 0.01, 0.05, 0.5, 1.0, 3.0, 20.0])
    assert np.allclose(thickness_from_opacity(dirt_opacity(h, 0.5), 0.5), h)


def test_estimate_ignores_the_light_level():
    """Pixels of known dirt over a surface, dimmed by any factor, give back the thickness."""
    cfg = DetectorConfig()
    a = Appearance()
    for base in (np.array(a.table_rgb), np.array(a.plate_rgb)):
        h = np.array([0.05, 0.5, 1.0, 2.0, 3.0])
        op = dirt_opacity(h, cfg.dirt_opacity_scale)[:, None]
        colour = (1 - op) * base + op * np.asarray(cfg.dirt_rgb)
        for k in (0.5, 0.94):
            est = _thickness(255 * k * colour, 255 * k * base, cfg)
            assert np.allclose(est, h, rtol=1e-6)


def test_rendered_thick_dirt_is_read_without_saturation(seen):
    """Rendered patches of 0.5 to 3 units on the table and plates read within 10 % (old: 1.8 for 3)."""
    scene, est = seen
    for d in scene.dirt:
        if d.stubbornness >= 0.5:
            assert est[d.name] == pytest.approx(d.stubbornness, rel=0.1), d


def test_residue_above_the_clean_threshold_is_seen(seen):
    """Dirt of 0.05 and 0.06 units (not clean for the dirt map) is detected (old floor: ~0.07)."""
    scene, est = seen
    for d in scene.dirt:
        if CLEAN_THRESHOLD <= d.stubbornness < 0.1:
            assert d.name in est, d
            assert est[d.name] == pytest.approx(d.stubbornness, rel=0.15)


def test_dirt_the_map_calls_clean_is_not_reported(seen):
    """Dirt of 0.03 units (clean for the dirt map) is not reported: the loop stops on it."""
    scene, est = seen
    assert not [d.name for d in scene.dirt if d.stubbornness < CLEAN_THRESHOLD and d.name in est]


@pytest.mark.parametrize("h", [0.04, 0.05, 0.06])
def test_thin_dirt_on_a_white_plate_is_not_taken_for_shadow(h):
    """Thin dirt pixels on the plate stay candidates (old test: shadow below 0.06); shadow does not."""
    cfg = DetectorConfig()
    a = Appearance()
    plate = np.round(255 * SHADE * np.asarray(a.plate_rgb))
    op = float(dirt_opacity(h, cfg.dirt_opacity_scale))
    dirt = np.round(255 * SHADE * ((1 - op) * np.asarray(a.plate_rgb) + op * np.asarray(a.dirt_rgb)))
    rgb = np.array([[plate, dirt, np.round(0.7 * plate)]]).astype(np.uint8)
    weak = np.array([[0, 1, 1]], dtype=np.uint8)
    strong = weak.copy()
    _suppress_shadows(rgb, plate, weak, strong, cfg, cfg.shadow_max_sine)
    assert weak.tolist() == [[0, 1, 0]] and strong.tolist() == [[0, 1, 0]]


@pytest.mark.parametrize("force_n,slide_m", [(10.0, None), (6.0, 0.065)])
def test_passes_from_the_estimate_clear_the_true_dirt(seen, force_n, slide_m):
    """Strokes planned from each rendered patch's estimate remove >= 1.03 x its true thickness."""
    scene, est = seen
    model, sponge = scene.dirt_model, scene.sponge
    slide = sponge.size_m[0] if slide_m is None else slide_m
    per_pass = (force_n / model.reference_force_n) * slide / min(sponge.size_m[:2])
    for d in scene.dirt:
        if d.name in est:
            n = model.passes_needed(est[d.name], force_n, sponge, slide_m=slide_m)
            assert n * per_pass >= 1.03 * d.stubbornness, (d, est[d.name], n)
