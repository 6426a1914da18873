"""Strokes on and beside loose plates: a plate is neither twisted off its place nor in the way."""

import math

import numpy as np
import pytest

from tamp_wipe.core.physics import plate_slip_force_n
from tamp_wipe.core.scene import DirtPatch, Plate, Scene
from tamp_wipe.motion.sweep import covered_shares
from tamp_wipe.operators.contact_plan import build_contact_plan
from tamp_wipe.operators.plate_strokes import lever_arm_m
from tamp_wipe.operators.wipe import contact_pieces

# e2e seed 23 trial 91: a stubborn patch 69 mm from the centre of a plate (10 cm radius).
RIM_PLATE = Plate("plate1", 0.5684, 0.2847)
RIM_DIRT = DirtPatch("d2", "plate1", 0.6326, 0.2594, 0.0248, 2.599)


def test_a_pull_off_the_plate_centre_holds_the_plate_with_less_force():
    """Through the centre the threshold is eq. 2-4's; 69 mm off it (a stroke across the radius
    near the rim, which dragged a plate 2.7 mm in e2e) less than half of it."""
    centre = plate_slip_force_n(0.5, 0.5, 0.3)
    assert plate_slip_force_n(0.5, 0.5, 0.3, lever_arm_m=0.0) == pytest.approx(0.3 * 0.5 * 9.81 / 0.2)
    levers = [0.0, 0.02, 0.035, 0.069, 0.09]
    values = [plate_slip_force_n(0.5, 0.5, 0.3, lever_arm_m=d, radius_m=0.1) for d in levers]
    assert values == sorted(values, reverse=True) and values[0] == centre
    assert values[3] < 0.5 * centre


def test_a_patch_near_a_plates_rim_is_wiped_along_a_line_near_the_centre_at_a_safe_force():
    """The strokes over a patch near the rim run through the plate's centre, not across the radius,
    and the setpoint is at most half of what holds the plate at their lever; the patch is covered."""
    scene = Scene(plates=(RIM_PLATE,), dirt=(RIM_DIRT,))
    plan = build_contact_plan(scene, "plate1", (RIM_DIRT,))
    lever = lever_arm_m(plan.strokes, np.array([RIM_PLATE.x_m, RIM_PLATE.y_m]))
    assert lever < 0.015
    slip = plate_slip_force_n(RIM_PLATE.mass_kg, 0.5, 0.3, lever_arm_m=lever, radius_m=RIM_PLATE.radius_m)
    assert plan.window.setpoint_n <= 0.5 * slip + 1e-9
    need = [scene.dirt_model.slide_to_clear_m(RIM_DIRT.stubbornness, plan.window.setpoint_n, scene.sponge)]
    covered = covered_shares((RIM_DIRT,), plan.strokes, scene.sponge, plan.strokes[0].heading_rad, need)
    assert covered == (1.0,)


def test_a_table_patch_between_two_plates_gets_a_stroke_that_fits_between_them():
    """e2e seed 23 trial 55: a patch 53 mm from one plate's rim and 100 mm from another's took four
    rounds: its stroke ran into a plate, was lifted there, and wiped none of it whole. A heading whose
    stroke, cut where it nears a plate, still runs the sponge's length past every cell covers it."""
    plates = (Plate("plate1", 0.4866, -0.2473), Plate("plate2", 0.5730, -0.0124),
              Plate("plate3", 0.5625, 0.2147))
    dirt = DirtPatch("d1", "table", 0.633, -0.203, 0.0139, 1.785)
    scene = Scene(plates=plates, dirt=(dirt,))
    plan = build_contact_plan(scene, "table", (dirt,))
    need = [scene.dirt_model.slide_to_clear_m(dirt.stubbornness, plan.window.setpoint_n, scene.sponge)]
    assert covered_shares((dirt,), plan.strokes, scene.sponge, plan.strokes[0].heading_rad, need) == (1.0,)


@pytest.mark.slow
def test_the_planned_strokes_near_a_rim_keep_the_plate_in_place_with_a_force_margin():
    """Pressing 1.4x the planned setpoint (the 10 ms mean peaks at reversals) along the planned
    strokes moves the plate less than 1 mm (the strokes across the radius moved it 1.8 mm)."""
    from tamp_wipe.control import HybridController
    from tamp_wipe.motion import sponge_down_rotation
    from tamp_wipe.robots import default_robot

    Q_NOMINAL = default_robot().nominal_q
    from tamp_wipe.skills import descend, move_to, summarize, wipe

    sim = pytest.importorskip("tamp_wipe.sim.world")
    scene = Scene(plates=(RIM_PLATE,), dirt=(RIM_DIRT,))
    plan = build_contact_plan(scene, "plate1", (RIM_DIRT,))
    assert all(s.contact for s in plan.strokes)
    z, force = plan.surface_z_m, 1.4 * plan.window.setpoint_n
    first = plan.strokes[0]
    with sim.World(scene, q0=Q_NOMINAL) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        rot = sponge_down_rotation(first.heading_rad)
        ms = [move_to(world, ctrl, [*first.start_xy, z + 0.03], rot)]
        ms.append(descend(world, ctrl, z, force, rotation=rot))
        for headings, poly in contact_pieces(list(plan.strokes), first.heading_rad, 0.05, 0.5):
            ms.append(wipe(world, ctrl, poly, force, rotations=[sponge_down_rotation(h) for h in headings]))
    assert summarize(ms).plate_displacement_m["plate1"] < 1e-3
    assert math.isfinite(force)
