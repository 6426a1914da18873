"""Contact plans: the force they command, the settings they honour, the strokes each formulation gets."""

import math

import numpy as np
import pytest

from tamp_wipe.core import DirtPatch, ForceWindowEmpty
from tamp_wipe.core.registry import load_operators
from tamp_wipe.core.scene import Plate, Scene
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.motion.sweep import covered_share
from tamp_wipe.operators import plan_contact, plan_segments
from tamp_wipe.operators.contact_plan import build_contact_plan, plate_window
from tamp_wipe.operators.strokes import MIN_OBSTACLE_CLEARANCE_M, Stroke, footprint_gap_m, stroke_samples
from tamp_wipe.robots import default_robot
from tamp_wipe.wipepath import WipePathConfig

Q_NOMINAL = default_robot().nominal_q

TWO_TABLE_DIRT = Scene(dirt=(DirtPatch("d1", "table", 0.55, 0.15, 0.02),
                             DirtPatch("d2", "table", 0.65, -0.12, 0.02)))
ON_PLATE = Scene(plates=(Plate("plate1", 0.6, 0.0),),
                 dirt=(DirtPatch("d1", "plate1", 0.6, 0.06, 0.015),
                       DirtPatch("d2", "plate1", 0.55, -0.05, 0.012)))


def _contact(strokes):
    return [s for s in strokes if s.contact]


def test_coverage_strokes_slide_along_the_sponge_across_the_line_from_the_base():
    """Coverage: one heading for all strokes, the sponge's long axis along each lane, across the radius."""
    plan = build_contact_plan(TWO_TABLE_DIRT, "table", TWO_TABLE_DIRT.dirt, formulation="coverage")
    (heading,) = {round(s.heading_rad, 9) for s in plan.strokes}
    axis = np.array([math.cos(heading), math.sin(heading)])
    lanes = [s for s in _contact(plan.strokes) if s.length_m > 0.05]
    assert lanes
    for s in lanes:
        u = (s.end_xy - s.start_xy) / s.length_m
        assert abs(float(u @ axis)) > 0.999  # the sponge slides along its own long side
    centroid = np.mean([(d.x_m, d.y_m) for d in TWO_TABLE_DIRT.dirt], axis=0)
    radial = centroid / np.linalg.norm(centroid)
    assert abs(float(axis @ radial)) < 1e-6  # across the line from the base
    shares = [covered_share(d, plan.strokes, Scene().sponge, heading) for d in TWO_TABLE_DIRT.dirt]
    assert shares == [1.0, 1.0]


def test_coverage_on_a_plate_presses_at_the_force_its_own_strokes_allow():
    """A plate's coverage lanes set the force by their own levers, not by dirt strokes that are not run."""
    plan = build_contact_plan(ON_PLATE, "plate1", ON_PLATE.dirt, formulation="coverage")
    assert plan.window.setpoint_n == pytest.approx(plate_window(ON_PLATE, "plate1", plan.strokes).setpoint_n)


def test_a_plate_is_pressed_no_harder_than_its_strokes_keep_it_in_place():
    """Strokes off the plate's centre: the setpoint drops below the centre line's, to their lever's."""
    plan = build_contact_plan(ON_PLATE, "plate1", ON_PLATE.dirt)
    held = plate_window(ON_PLATE, "plate1", plan.strokes).setpoint_n
    assert plan.window.min_n <= plan.window.setpoint_n <= held + 1e-9
    assert plan.window.setpoint_n < ON_PLATE.force_window("plate1").setpoint_n
    assert plan.surface == "plate1" and plan.surface_z_m == pytest.approx(ON_PLATE.surface_top_z_m("plate1"))
    assert all(r for r in plan.wipe_path.reached)


def test_plan_contact_on_a_plate_keeps_the_plate_in_place_and_times_the_optimiser():
    acts = (("approach", "home", "plate1"), ("descend", "plate1"), ("wipe", "d1", "plate1"),
            ("wipe", "d2", "plate1"), ("ascend", "plate1"))
    context = RefineContext(ON_PLATE, acts, np.asarray(Q_NOMINAL, dtype=float), load_operators())
    (seg,) = plan_segments(context)
    plan = plan_contact(context, seg)
    assert plan.window.setpoint_n <= plate_window(ON_PLATE, "plate1", plan.strokes).setpoint_n + 1e-9
    assert plan.covered == (1.0, 1.0) and plan.in_reach == (1.0, 1.0)
    assert context.timing_s["wipe_path"] > 0.0
    assert plan_contact(context, seg) is plan  # cached for the segment's other operators


def test_plan_contact_uses_the_loops_formulation_and_wipe_path_settings():
    settings = SolveConfig(formulation="strict", wipe_path=WipePathConfig(n_waypoints=7))
    acts = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"),
            ("wipe", "d2", "table"), ("ascend", "table"))
    context = RefineContext(TWO_TABLE_DIRT, acts, np.asarray(Q_NOMINAL, dtype=float), load_operators(),
                            settings=settings)
    (seg,) = plan_segments(context)
    plan = plan_contact(context, seg)
    assert len(plan.wipe_path.waypoints) == 7


def test_the_wipe_path_settings_and_seed_reach_the_optimiser():
    """The caller's waypoint count is used; one seed gives one path, another seed another start."""
    sc, dirt = TWO_TABLE_DIRT, TWO_TABLE_DIRT.dirt
    plan = build_contact_plan(sc, "table", dirt, formulation="strict", config=WipePathConfig(n_waypoints=7))
    assert len(plan.wipe_path.waypoints) == 7
    a = build_contact_plan(sc, "table", dirt, formulation="strict", seed=3).wipe_path.waypoints
    b = build_contact_plan(sc, "table", dirt, formulation="strict", seed=3).wipe_path.waypoints
    c = build_contact_plan(sc, "table", dirt, formulation="strict", seed=4).wipe_path.waypoints
    assert np.array_equal(a, b) and not np.allclose(a, c, atol=1e-3)


def test_the_ordered_path_only_touches_each_dirt_disk():
    """With the dirt's radii the path is shorter than one through the centres in the same order."""
    plan = build_contact_plan(TWO_TABLE_DIRT, "table", TWO_TABLE_DIRT.dirt)
    w = plan.wipe_path.waypoints
    length = float(np.sum(np.linalg.norm(np.diff(w, axis=0), axis=1)))
    centres = {(d.x_m, d.y_m) for d in TWO_TABLE_DIRT.dirt}
    order = sorted(centres, key=lambda c: int(np.argmin(np.linalg.norm(w - np.array(c), axis=1))))
    through = np.vstack([TWO_TABLE_DIRT.wipe_start_xy, *order, TWO_TABLE_DIRT.wipe_end_xy])
    assert length < float(np.sum(np.linalg.norm(np.diff(through, axis=0), axis=1))) - 0.01
    assert plan.plan_time_s > 0.0


def test_dirt_the_formulation_misses_gets_no_stroke_of_its_own():
    """'objective' does not reach these patches: no dirt stroke wipes them clean behind its back."""
    sc = Scene(dirt=(DirtPatch("d1", "table", 0.55, 0.15, 0.02), DirtPatch("d2", "table", 0.65, -0.12, 0.02),
                     DirtPatch("d3", "table", 0.5, -0.2, 0.02)))
    plan = build_contact_plan(sc, "table", sc.dirt, formulation="objective")
    missed = [d for d, r in zip(sc.dirt, plan.wipe_path.reached, strict=True) if not r]
    assert missed
    assert all(covered_share(d, plan.strokes, sc.sponge, plan.strokes[0].heading_rad) < 1.0 for d in missed)


def test_strokes_start_at_the_heading_nearest_the_touch_down_heading():
    """The footprint is symmetric under a half turn: of a stroke's two headings the nearer is taken."""
    sc = Scene(dirt=(DirtPatch("d1", "table", 0.55, 0.15, 0.02),))
    for start in (0.0, math.pi):
        plan = build_contact_plan(sc, "table", sc.dirt, start_heading_rad=start)
        assert all(abs(math.remainder(s.heading_rad - start, 2 * math.pi)) < 0.5 * math.pi
                   for s in _contact(plan.strokes))


def test_contact_strokes_on_the_table_keep_clear_of_a_plate_between_two_dirts():
    sc = Scene(plates=(Plate("plate1", 0.6, 0.0),),
               dirt=(DirtPatch("d1", "table", 0.6, 0.17, 0.015), DirtPatch("d2", "table", 0.6, -0.17, 0.015)))
    plan = build_contact_plan(sc, "table", sc.dirt)
    half, plate = 0.5 * np.array(sc.sponge.size_m[:2]), (np.array([0.6, 0.0]), 0.1)
    h, gaps = plan.strokes[0].heading_rad, []
    for s in plan.strokes:
        _, pts, heads = stroke_samples(s, h)
        h = s.heading_rad
        if s.contact:
            gaps += [footprint_gap_m(q, hh, half, plate) for q, hh in zip(pts, heads, strict=True)]
    assert min(gaps) >= MIN_OBSTACLE_CLEARANCE_M - 1e-6
    assert plan.strokes[0].contact and plan.strokes[-1].contact


def test_plate_window_at_the_strokes_lever_and_its_refusal():
    """Strokes 50 mm off a plate's centre lower its slip force; on a light plate none is left, said in mm."""
    off = [Stroke(np.array([0.55, 0.05]), np.array([0.65, 0.05]), True, 0.0)]
    centre = [Stroke(np.array([0.55, 0.0]), np.array([0.65, 0.0]), True, 0.0)]
    sc = Scene(plates=(Plate("plate1", 0.6, 0.0),))
    w = plate_window(sc, "plate1", off)
    assert w == sc.force_window("plate1", lever_arm_m=0.05)
    assert w.setpoint_n < plate_window(sc, "plate1", centre).setpoint_n
    light = Scene(plates=(Plate("plate1", 0.6, 0.0, mass_kg=0.2),))
    with pytest.raises(ForceWindowEmpty) as err:
        plate_window(light, "plate1", off)
    limit = light.force_window("plate1", lever_arm_m=0.05)
    assert err.value.info == {"surface": "plate1", "max_n": pytest.approx(limit.max_n),
                              "min_n": limit.min_n, "lever_arm_m": pytest.approx(0.05)}
    assert "50 mm" in str(err.value) and f"{limit.max_n:.2f} N" in str(err.value)


def test_plate_window_presses_at_the_least_wiping_force_when_half_the_slip_force_is_below_it():
    """A 250 g plate slips at 3.7 N: half of it is under the least wiping force, which is then commanded."""
    sc = Scene(plates=(Plate("plate1", 0.6, 0.0, mass_kg=0.25),))
    w = plate_window(sc, "plate1", [Stroke(np.array([0.55, 0.0]), np.array([0.65, 0.0]), True, 0.0)])
    assert 0.5 * w.max_n < w.min_n < w.max_n
    assert w.setpoint_n == w.min_n


def test_a_too_light_plate_is_refused_with_its_forces_in_the_info():
    scene = Scene(plates=(Plate("plate1", 0.5, -0.2, mass_kg=0.1),),
                  dirt=(DirtPatch("d1", "plate1", 0.52, -0.18, 0.02),))
    with pytest.raises(ForceWindowEmpty) as err:
        build_contact_plan(scene, "plate1", scene.dirt_on("plate1"))
    w = scene.force_window("plate1")
    assert err.value.info == {"surface": "plate1", "max_n": w.max_n, "min_n": w.min_n}
    assert f"{w.max_n:.2f} N" in str(err.value) and f"{w.min_n:.2f} N" in str(err.value)


def test_strokes_that_twist_the_plate_more_than_the_dirt_lines_lower_the_force_again():
    """Two dirt on a plate: the connector runs farther off the centre than either dirt's line."""
    sc = Scene(plates=(Plate("plate1", 0.6, 0.0),),
               dirt=(DirtPatch("d1", "plate1", 0.543, 0.007, 0.011, stubbornness=1.7),
                     DirtPatch("d2", "plate1", 0.593, 0.064, 0.014, stubbornness=1.16)))
    plan = build_contact_plan(sc, "plate1", sc.dirt)
    assert plan.window.setpoint_n <= plate_window(sc, "plate1", plan.strokes).setpoint_n + 1e-9
    assert plan.window.setpoint_n >= plan.window.min_n


def test_coverage_lanes_cover_a_patch_wider_than_the_sponge_at_the_sponges_width():
    """A 12 cm patch under a 5 cm wide sponge: covered whole, by lanes no closer than its width needs."""
    from tamp_wipe.core import Sponge

    sponge = Sponge(size_m=(0.1, 0.05, 0.03))
    sc = Scene(sponge=sponge, dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.06),))
    plan = build_contact_plan(sc, "table", sc.dirt, formulation="coverage")
    assert covered_share(sc.dirt[0], plan.strokes, sponge, plan.strokes[0].heading_rad) == 1.0
    lanes = [s for s in _contact(plan.strokes) if s.length_m > 0.05]
    assert len(lanes) <= math.ceil(2 * 0.06 / 0.05) + 1


def test_a_stubborn_dirt_on_a_plate_gets_the_passes_its_slower_stroke_needs():
    sc = Scene(plates=(Plate("plate1", 0.6, 0.0),),
               dirt=(DirtPatch("d1", "plate1", 0.6, 0.06, 0.015, stubbornness=2.5),))
    acts = (("approach", "home", "plate1"), ("descend", "plate1"), ("wipe", "d1", "plate1"),
            ("ascend", "plate1"))
    context = RefineContext(sc, acts, np.asarray(Q_NOMINAL, dtype=float), load_operators())
    (seg,) = plan_segments(context)
    assert plan_contact(context, seg).covered == (1.0,)


def test_plan_contact_uses_the_loops_seed():
    acts = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"),
            ("wipe", "d2", "table"), ("ascend", "table"))

    def waypoints(seed):
        context = RefineContext(TWO_TABLE_DIRT, acts, np.asarray(Q_NOMINAL, dtype=float), load_operators(),
                                settings=SolveConfig(formulation="strict", seed=seed))
        (seg,) = plan_segments(context)
        return plan_contact(context, seg).wipe_path.waypoints

    direct = build_contact_plan(TWO_TABLE_DIRT, "table", TWO_TABLE_DIRT.dirt, formulation="strict", seed=4)
    assert np.array_equal(waypoints(4), direct.wipe_path.waypoints)
    assert not np.allclose(waypoints(3), waypoints(4), atol=1e-3)


def test_dirt_out_of_the_footprints_reach_is_named_with_where_it_is():
    from tamp_wipe.core import IKFailed
    from tamp_wipe.operators.contact_plan import check_reach

    d = DirtPatch("d1", "table", 0.3, 0.0, 0.015)
    acts = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"), ("ascend", "table"))
    context = RefineContext(Scene(dirt=(d,)), acts, np.asarray(Q_NOMINAL, dtype=float), load_operators())
    z = context.scene.surface_top_z_m("table")
    with pytest.raises(IKFailed) as err:
        check_reach(context, d, z)
    assert err.value.info == {"dirt": "d1", "target_position_m": [0.3, 0.0, z], "covered_pct": 0.0}
    assert "d1 at (0.300, 0.000)" in str(err.value)


def test_the_lever_in_the_refusal_is_rounded_to_the_millimetre():
    light = Scene(plates=(Plate("plate1", 0.6, 0.0, mass_kg=0.2),))
    off = [Stroke(np.array([0.55, 0.09045]), np.array([0.65, 0.09045]), True, 0.0)]
    with pytest.raises(ForceWindowEmpty, match="strokes 90 mm off its centre"):
        plate_window(light, "plate1", off)


@pytest.mark.parametrize(("x", "y", "formulation"), [(0.5, 0.38, "coverage"), (0.3, 0.2, "ordered"),
                                                     (0.3, 0.2, "coverage")])
def test_strokes_near_the_tables_edge_keep_the_sponge_on_the_table(x, y, formulation):
    from tamp_wipe.motion.sweep import surface_bounds

    sc = Scene(dirt=(DirtPatch("d1", "table", x, y, 0.015),))
    _, lo, hi = surface_bounds(sc, "table")
    plan = build_contact_plan(sc, "table", sc.dirt, formulation=formulation)
    pts = np.array([p for s in plan.strokes for p in (s.start_xy, s.end_xy)])
    assert np.all(pts >= np.asarray(lo) - 1e-9) and np.all(pts <= np.asarray(hi) + 1e-9)
