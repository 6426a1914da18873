"""The wipe operators' groundings: typed payloads from one shared, cached contact plan."""

import numpy as np
import pytest

from tamp_wipe.core import DirtPatch, RefinementFailed, Scene
from tamp_wipe.loop.refine import refine_plan
from tamp_wipe.motion.planner import MotionPlanner
from tamp_wipe.operators import (
    HOVER_HEIGHT_M,
    ApproachGrounding,
    AscendGrounding,
    CoveredWipe,
    DescendGrounding,
    WipeGrounding,
    plan_contact,
    plan_segments,
)
from tamp_wipe.operators.approach import Approach

TWO_WIPES = (
    ("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"), ("wipe", "d2", "table"),
    ("ascend", "table"),
)
SCENE = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02), DirtPatch("d2", "table", 0.55, -0.1, 0.02)))


def test_one_segment_grounds_from_its_contact_plan(make_context):
    """Hover over the touch-down point, press at the setpoint, wipe the strokes, lift: all from one plan."""
    context = make_context(SCENE, TWO_WIPES)
    refs = refine_plan(context)
    (seg,) = plan_segments(context)
    plan = plan_contact(context, seg)
    approach, descend, wipe, covered, ascend = (r.payload for r in refs)
    assert isinstance(approach, ApproachGrounding) and approach.joint_path is None  # no motion planner
    assert np.allclose(approach.position_m, [*plan.start_xy, plan.surface_z_m + HOVER_HEIGHT_M])
    assert descend == DescendGrounding("table", plan.surface_z_m, plan.window.setpoint_n, descend.rotation)
    assert isinstance(wipe, WipeGrounding) and wipe.strokes is plan.strokes
    assert wipe.speed_mps == context.settings.wipe_speed_mps and wipe.force_n == plan.window.setpoint_n
    assert covered == CoveredWipe("d1")
    assert ascend == AscendGrounding(HOVER_HEIGHT_M, ascend.rotation)
    assert refs[1].summary == "press 10.00 N on table"


def test_the_contact_plan_is_made_once_per_plan(make_context):
    """Every operator of a segment reads the same cached plan; the wipe-path stage is timed."""
    context = make_context(SCENE, TWO_WIPES)
    refine_plan(context)
    (seg,) = plan_segments(context)
    assert plan_contact(context, seg) is plan_contact(context, seg)
    assert context.timing_s["wipe_path"] > 0.0


def test_approach_plans_a_joint_path_with_a_motion_planner(make_context):
    """With a planner the approach carries a joint path to its IK goal, and the call is timed."""
    context = make_context(SCENE, TWO_WIPES)
    context.motion = MotionPlanner.for_scene(SCENE, seed=0)
    g = next(Approach().candidates(TWO_WIPES[0], context)).payload
    assert g.joint_path is not None and np.allclose(g.joint_path.q[-1], g.q_goal, atol=1e-6)
    assert len(context.motion_times_s) == 1 and context.timing_s["motion_planning"] > 0.0


def test_an_approach_that_leads_to_no_contact_fails(make_context):
    """Approaching a surface the next segment is not on raises a RefinementFailed."""
    context = make_context(SCENE, (("approach", "home", "plate1"),) + TWO_WIPES[1:])
    with pytest.raises(RefinementFailed, match="leads to no contact"):
        next(Approach().candidates(context.actions[0], context))


def test_a_plate_is_wiped_at_the_plate_speed_and_the_table_at_the_loop_speed():
    """On a loose plate the wipe's top speed is the lower plate speed; on the table the loop's;
    a plate speed above the loop's does not raise it."""
    from dataclasses import replace

    from tamp_wipe.loop.config import SolveConfig
    from tamp_wipe.operators.wipe import wipe_speed_mps

    cfg = SolveConfig(wipe_speed_mps=0.25, plate_wipe_speed_mps=0.1)
    assert wipe_speed_mps(cfg, "table") == 0.25
    assert wipe_speed_mps(cfg, "plate1") == 0.1
    assert wipe_speed_mps(replace(cfg, plate_wipe_speed_mps=0.4), "plate1") == 0.25
