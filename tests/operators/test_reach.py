"""Strokes into reach: ends the arm cannot reach move toward the nearest dirt; every sample is checked."""

import math

import numpy as np

from tamp_wipe.core import DirtPatch
from tamp_wipe.motion.reach import reach_map
from tamp_wipe.motion.sweep import stroke_samples
from tamp_wipe.operators.geometry import TRANSIT_HEIGHT_M, sponge_ik
from tamp_wipe.operators.reach import within_reach
from tamp_wipe.operators.strokes import Stroke

DIRT = (DirtPatch("d1", "table", 0.6, 0.1, 0.02),)
Z = 0.145  # the table top [m]


def test_reachable_strokes_stay_as_they_are(make_context):
    """Strokes whose every vertex the arm reaches come back unchanged."""
    s = (Stroke(np.array([0.55, 0.1]), np.array([0.65, 0.1]), True, math.pi / 2),)
    out = within_reach(make_context(), s, Z, DIRT)
    assert len(out) == 1
    assert np.array_equal(out[0].start_xy, s[0].start_xy) and np.array_equal(out[0].end_xy, s[0].end_xy)


def test_an_end_out_of_reach_is_pulled_back_toward_the_dirt(make_context):
    """A stroke running 1.3 m out ends short of that, on its line, where the arm reaches."""
    far = np.array([1.3, 0.1])
    s = (Stroke(np.array([0.6, 0.1]), far, True, 0.0),)
    context = make_context()
    (out,) = within_reach(context, s, Z, DIRT)
    end = out.end_xy
    assert np.array_equal(out.start_xy, s[0].start_xy)
    assert 0.6 < end[0] < 1.3 and abs(end[1] - 0.1) < 1e-12  # on the line toward the dirt
    sponge_ik(context, np.array([end[0], end[1], Z]), 0.0)  # reachable: raises IKFailed if not


def test_every_vertex_is_pulled_and_strokes_keep_heading_and_contact(make_context):
    """Both ends of a lifted stroke beyond reach come back; headings and contact flags stay."""
    strokes = (
        Stroke(np.array([0.6, 0.1]), np.array([0.62, 0.1]), True, 0.0),
        Stroke(np.array([0.62, 0.1]), np.array([1.4, 0.1]), False, 0.3),
        Stroke(np.array([1.4, 0.1]), np.array([1.5, 0.1]), True, 0.3),
    )
    out = within_reach(make_context(), strokes, Z, DIRT)
    assert [(o.contact, o.heading_rad) for o in out] == [(s.contact, s.heading_rad) for s in strokes]
    assert all(0.6 <= o.end_xy[0] < 1.3 for o in out)


def _every_sample_reached(context, strokes, z=Z):
    """Exact IK holds the sponge flat at every centimetre of every stroke."""
    q = context.q
    h_prev = strokes[0].heading_rad
    for s in strokes:
        _, pts, heads = stroke_samples(s, h_prev, step_m=0.01)
        for p, h in zip(pts, heads, strict=True):
            q = sponge_ik(context, np.array([p[0], p[1], z + (0.0 if s.contact else TRANSIT_HEIGHT_M)]), h,
                          q_init=q).q
        h_prev = s.heading_rad


def test_a_connector_through_the_circle_the_arm_cannot_reach_is_bent_around_it(make_context):
    """Both ends reachable, the middle 3 cm inside the inner limit: a detour along the reach's edge.

    The old pull-back checked the vertices only and kept the straight stroke.
    """
    a, b = np.array([0.395, 0.17]), np.array([0.395, -0.17])  # 0.430 m from the base; the middle at 0.395
    s = (Stroke(a, b, True, math.pi / 2),)
    context = make_context()
    out = within_reach(context, s, Z, DIRT)
    assert len(out) > 2 and np.allclose(out[0].start_xy, a) and np.allclose(out[-1].end_xy, b)
    assert all(o.contact for o in out)
    m = reach_map(Z)
    assert all(m.contains(o.end_xy, o.heading_rad)[0] for o in out)
    _every_sample_reached(context, out)


def test_a_lifted_transit_is_checked_at_transit_height(make_context):
    """A lifted stroke's detour holds at the transit height, its vertices confirmed by IK there."""
    a, b = np.array([0.385, 0.17]), np.array([0.385, -0.17])
    strokes = (Stroke(np.array([0.42, 0.17]), a, True, math.pi / 2), Stroke(a, b, False, math.pi / 2),
               Stroke(b, np.array([0.42, -0.17]), True, math.pi / 2))
    context = make_context()
    out = within_reach(context, strokes, Z, DIRT)
    lifted = [o for o in out if not o.contact]
    assert len(lifted) > 1
    m = reach_map(Z + TRANSIT_HEIGHT_M)
    assert all(m.contains(o.end_xy, o.heading_rad)[0] for o in lifted)
    _every_sample_reached(context, out)


def test_the_screen_before_planning_is_the_reach_test_with_plates_in_the_way():
    """Dirt hugging a plate's rim, that no footprint 5 mm clear of the plate touches, is screened out
    before planning, as the refinement's reach test (:func:`patch_reach`) would name it."""
    from tamp_wipe.core import Plate, Scene
    from tamp_wipe.motion.footprint import patch_reach
    from tamp_wipe.operators.wipe import Wipe

    plate = Plate("plate1", 0.6, 0.0)
    hugging = DirtPatch("d1", "table", 0.6 + plate.radius_m + 0.0025, 0.0, 0.002)
    beside = DirtPatch("d2", "table", 0.6 + plate.radius_m + 0.012, 0.0, 0.002)
    scene = Scene(dirt=(hugging, beside, DirtPatch("d3", "table", 0.6, -0.25, 0.01)), plates=(plate,))
    assert {d.name: patch_reach(scene, d).none for d in scene.dirt} == {"d1": True, "d2": False, "d3": False}
    why = Wipe.unworkable(scene)
    assert list(why) == ["d1"] and "out of reach" in str(why["d1"])
