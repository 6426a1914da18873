"""Contact plans keep the sponge footprint clear of plates where it descends and slides."""

import math

import numpy as np

from tamp_wipe.core.scene import Plate, Scene
from tamp_wipe.operators.contact_plan import clear_of_obstacles
from tamp_wipe.operators.strokes import MIN_OBSTACLE_CLEARANCE_M, Stroke, footprint_gap_m

HALF = np.array([0.04, 0.0325])


def test_start_is_checked_at_the_heading_the_sponge_descends_with():
    """The sponge descends at the first stroke's own heading: its start must be clear at it.

    Here the long side points at the plate: at the stroke's heading the footprint reaches
    over the rim, though at another heading (the plan's start heading) it would be 6.5 mm
    clear.
    """
    scene = Scene(plates=(Plate("plate1", 0.6, 0.0),))
    plate = (np.array([0.6, 0.0]), 0.1)
    s = Stroke(np.array([0.6, 0.139]), np.array([0.6, 0.30]), True, math.pi / 2)
    assert footprint_gap_m(s.start_xy, math.pi, HALF, plate) > MIN_OBSTACLE_CLEARANCE_M
    assert footprint_gap_m(s.start_xy, s.heading_rad, HALF, plate) < 0.0
    out = clear_of_obstacles([s], scene, "table")
    assert out and out[0].contact and out[-1].contact
    gap = footprint_gap_m(out[0].start_xy, out[0].heading_rad, HALF, plate)
    assert gap >= MIN_OBSTACLE_CLEARANCE_M - 0.002
    assert abs(out[-1].end_xy[1] - 0.30) < 1e-9


def test_plates_are_no_obstacle_on_a_plate():
    scene = Scene(plates=(Plate("plate1", 0.6, 0.0),))
    s = Stroke(np.array([0.6, 0.0]), np.array([0.6, 0.05]), True, math.pi / 2)
    assert clear_of_obstacles([s], scene, "plate1") == [s]
