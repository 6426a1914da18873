"""What strokes of the flat sponge sweep: cells, whole passes, slide, plates in the way."""

import math

import numpy as np

from tamp_wipe.core import DirtPatch, Sponge
from tamp_wipe.motion.sweep import Stroke, coverage, covered_share, line_coverage, patch_cells

SPONGE = Sponge()  # 8 x 6.5 cm


def test_a_stroke_along_the_long_axis_covers_a_band_of_its_width():
    """Along x the footprint sweeps 3.25 cm either side; cells it passes whole get a full pass."""
    s = Stroke(np.array([0.5, -0.1]), np.array([0.5, 0.1]), True, math.pi / 2)
    cells = np.array([[0.5, 0.0], [0.53, 0.0], [0.534, 0.0], [0.5, 0.07], [0.5, 0.13]])
    cov = coverage(cells, [s], SPONGE, math.pi / 2)
    assert cov.swept.tolist() == [True, True, False, True, True]
    # (0.5, 0.07) is under the footprint when the stroke ends: swept, but not a whole pass
    assert cov.full.tolist() == [True, True, False, False, False]


def test_a_sideways_stroke_reaches_half_the_long_side_across():
    """With the long side across the slide the footprint sweeps 4 cm either side of the line."""
    s = Stroke(np.array([0.5, -0.1]), np.array([0.5, 0.1]), True, 0.0)  # slides along y, x axis across
    cells = np.array([[0.539, 0.0], [0.461, 0.0], [0.541, 0.0]])
    assert coverage(cells, [s], SPONGE, 0.0).full.tolist() == [True, True, False]


def test_turning_strokes_and_transits_cover_nothing():
    """A stroke that turns the sponge, and a lifted one, count for no cell."""
    a, b = np.array([0.5, -0.1]), np.array([0.5, 0.1])
    cells = np.array([[0.5, 0.0]])
    assert not coverage(cells, [Stroke(a, b, True, 1.0)], SPONGE, 0.0).swept[0]
    assert not coverage(cells, [Stroke(a, b, False, 0.0)], SPONGE, 0.0).swept[0]


def test_collinear_pieces_count_as_one_stroke():
    """A stroke split in two at a cell still gives that cell a whole pass."""
    mid = np.array([0.5, 0.0])
    h = math.pi / 2
    pieces = [Stroke(np.array([0.5, -0.1]), mid, True, h), Stroke(mid, np.array([0.5, 0.1]), True, h)]
    assert coverage(np.array([mid]), pieces, SPONGE, math.pi / 2).full[0]


def test_patch_cells_reach_the_patch_edge():
    """The cells spread over the disk, out to its rim."""
    d = DirtPatch("d", "table", 0.6, 0.1, 0.02)
    cells = patch_cells(d)
    r = np.hypot(cells[:, 0] - 0.6, cells[:, 1] - 0.1)
    assert len(cells) == 127 and abs(r.max() - 0.02) < 1e-12 and r.min() == 0.0


def test_slide_adds_up_over_strokes_and_counts_cells_wiped_clean():
    """Each pass slides the footprint's 8 cm over a cell; a stubborn patch needs the slide of several."""
    d = DirtPatch("d", "table", 0.5, 0.0, 0.01)
    there = Stroke(np.array([0.5, -0.1]), np.array([0.5, 0.1]), True, math.pi / 2)
    back = Stroke(there.end_xy, there.start_xy, True, math.pi / 2)
    cov = coverage(patch_cells(d), [there, back], SPONGE, math.pi / 2)
    assert np.allclose(cov.slide_m, 0.16)
    assert covered_share(d, [there], SPONGE, math.pi / 2, slide_needed_m=0.13) == 0.0
    assert covered_share(d, [there, back], SPONGE, math.pi / 2, slide_needed_m=0.13) == 1.0


def test_a_stroke_lifted_over_a_plate_slides_only_where_it_presses():
    """Where the footprint would touch a plate the sponge is lifted: those cells get only part of a pass."""
    s = Stroke(np.array([0.5, -0.1]), np.array([0.5, 0.1]), True, math.pi / 2)
    cells = np.array([[0.5, -0.05], [0.5, 0.05]])
    blocked = lambda p, h: np.atleast_2d(p)[:, 1] > 0.03  # noqa: E731 - the stroke's far half is off limits
    cov = line_coverage(cells, s, SPONGE, blocked)
    assert cov.full.tolist() == [True, False] and cov.slide_m[1] < 0.08 < cov.slide_m[0] + 1e-9


def test_many_strokes_at_once_equal_each_stroke_alone(monkeypatch):
    """Strokes swept together, in chunks: each cell gets the union of their sweeps and sum of slides."""
    import tamp_wipe.motion.sweep as sweep

    rng = np.random.default_rng(7)
    cells = patch_cells(DirtPatch("d", "table", 0.52, 0.03, 0.12))
    strokes = []
    for k in range(12):
        a = rng.uniform([0.45, -0.05], [0.6, 0.1])
        b = a + (np.array([rng.uniform(-0.1, 0.1), 0.0]) if k % 4 == 0 else rng.uniform(-0.1, 0.1, 2))
        heading = (0.0, math.pi / 2, math.pi, float(rng.uniform(-3, 3)))[k % 4]
        strokes.append(Stroke(a, b, True, heading))
    alone = [coverage(cells, [s], SPONGE, s.heading_rad) for s in strokes]
    monkeypatch.setattr(sweep, "SWEEP_CHUNK", 3 * len(cells))  # three strokes a chunk
    together = sweep._sweep(cells, strokes, SPONGE)
    assert together.swept.tolist() == np.any([c.swept for c in alone], axis=0).tolist()
    assert together.full.tolist() == np.any([c.full for c in alone], axis=0).tolist()
    np.testing.assert_allclose(together.slide_m, np.sum([c.slide_m for c in alone], axis=0), atol=1e-12)
    assert together.full.any() and not together.swept.all()  # the check is not vacuous
