"""Dirt maps at their edges: a corner over the grid's edge, a plate's rim, thin patches, defaults."""

import math

import numpy as np
import pytest

from tamp_wipe.core import CLEAN_THRESHOLD, DirtPatch, Plate, Scene
from tamp_wipe.core.physics import force_window, plate_slip_force_n
from tamp_wipe.sim.dirt_map import DirtMap, build_dirt_maps, total_removed_pct

SX, SY = 0.08, 0.065


def _footprint(cx, cy, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    local = ((-SX / 2, -SY / 2), (SX / 2, -SY / 2), (SX / 2, SY / 2), (-SX / 2, SY / 2))
    return [(cx + c * x - s * y, cy + s * x + c * y) for x, y in local]


@pytest.mark.parametrize("side", ["left", "right", "bottom", "top"])
@pytest.mark.parametrize("yaw_deg", [30.0, 120.0, 210.0, 300.0])
def test_one_corner_over_the_grids_edge_still_wears_with_the_whole_force(side, yaw_deg):
    """A corner 3 cm over an edge (a fifth of the footprint off): the force presses on the rest.

    Preston's wear summed over the map is k F |v| dt whatever share of the footprint is on
    it; each heading puts another corner outermost.
    """
    yaw = math.radians(yaw_deg)
    local = np.array(_footprint(0.0, 0.0, yaw))
    out = 0.03
    cx = {"left": -local[:, 0].min() - out, "right": 0.2 - local[:, 0].max() + out}.get(side, 0.1)
    cy = {"bottom": -local[:, 1].min() - out, "top": 0.2 - local[:, 1].max() + out}.get(side, 0.1)
    corners = np.array(_footprint(cx, cy, yaw))
    assert np.sum((corners < 0.0) | (corners > 0.2)) == 1  # exactly one corner off the 20 cm grid
    m = DirtMap("table", (0.0, 0.0), (100, 100), 0.002)
    m.add_patch("d", (0.1, 0.1), 0.3, 10.0)
    k, force, v, dt = 1.0, 10.0, (0.03, 0.04), 1e-3
    m.wipe([tuple(c) for c in corners], force, v, 0.0, dt, k)
    worn = float((10.0 - m.thickness).sum()) * 0.002**2
    assert worn == pytest.approx(k * force * 0.05 * dt, rel=0.05)


def test_a_plates_footprint_mask_is_the_footprint_on_the_plate_only():
    """Over a plate's rim the mask holds the cells inside both the footprint and the disk."""
    scene = Scene(plates=(Plate("plate1", 0.6, 0.0),))
    (m,) = [mm for mm in build_dirt_maps(scene).values() if mm.surface == "plate1"]
    corners = _footprint(0.09, 0.0, 0.4)  # centre 9 cm off a 10 cm plate's centre
    rows, cols, mask = m.footprint_mask(corners)
    xs, ys = m.cell_centers_m()
    gx, gy = np.meshgrid(xs[cols], ys[rows])
    lx = (gx - 0.09) * math.cos(0.4) + gy * math.sin(0.4)
    ly = -(gx - 0.09) * math.sin(0.4) + gy * math.cos(0.4)
    expected = (np.abs(lx) <= SX / 2) & (np.abs(ly) <= SY / 2) & (np.hypot(gx, gy) <= 0.1)
    assert mask.any() and np.array_equal(mask, expected)


def test_a_plates_valid_cells_are_the_cells_whose_centre_is_on_the_plate():
    plate = Plate("plate1", 0.6, 0.0)
    scene = Scene(plates=(plate,))
    (m,) = [mm for mm in build_dirt_maps(scene).values() if mm.surface == "plate1"]
    xs, ys = m.cell_centers_m()
    gx, gy = np.meshgrid(xs, ys)
    assert np.array_equal(m.valid, np.hypot(gx, gy) <= plate.radius_m)
    assert abs(xs.min() + xs.max()) < 1e-12 and abs(ys.min() + ys.max()) < 1e-12  # centred
    assert m.valid.sum() * m.cell_m**2 == pytest.approx(math.pi * plate.radius_m**2, rel=0.03)


def test_a_thin_small_patch_left_alone_is_not_counted_as_wiped():
    """A 1 cm patch a hundredth of a unit thick: its dirt sums to under one unit cell, still 0 % removed."""
    scene = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.0, 0.01, stubbornness=0.01),))
    maps = build_dirt_maps(scene)
    assert sum(m.initial_total() for m in maps.values()) < 1.0
    assert total_removed_pct(maps) == 0.0
    (table,) = [m for m in maps.values() if m.surface == "table"]
    assert table.patch_removed_pct("d1") == 0.0


def test_a_patch_at_exactly_the_clean_threshold_is_not_clean():
    m = DirtMap("table", (0.0, 0.0), (50, 50), 0.002)
    m.add_patch("d", (0.05, 0.05), 0.02, CLEAN_THRESHOLD)
    assert not m.patch_is_clean("d")
    m.add_patch("e", (0.02, 0.02), 0.01, 0.5 * CLEAN_THRESHOLD)
    assert m.patch_is_clean("e")


def test_the_defaults_are_the_shipped_plate_and_the_dirt_models_reference_force():
    """force_window's nominal force is the dirt model's reference; the slip's radius the default plate's."""
    assert force_window(math.inf).setpoint_n == Scene().dirt_model.reference_force_n
    r = Plate("p", 0.5, 0.0).radius_m
    assert plate_slip_force_n(0.5, 0.5, 0.3, lever_arm_m=0.05) == plate_slip_force_n(
        0.5, 0.5, 0.3, lever_arm_m=0.05, radius_m=r)


def test_a_patch_with_nothing_on_it_counts_as_wiped():
    m = DirtMap("table", (0.0, 0.0), (50, 50), 0.002)
    m.add_patch("z", (0.05, 0.05), 0.01, 0.0)
    assert m.patch_removed_pct("z") == 100.0
