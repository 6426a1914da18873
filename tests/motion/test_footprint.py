"""The footprint reach test: the stroke near the reach's limits, the verdict, the reach's edge."""

import math

import numpy as np

from tamp_wipe.core import DirtPatch, Plate, Scene, Sponge
from tamp_wipe.motion.footprint import CentreRegion, footprint_limits, patch_reach, reach_line, scene_reach
from tamp_wipe.motion.reach import REACH_MARGIN_M, ReachMap, reach_map

SPONGE = Sponge()  # 8 x 6.5 cm
ANNULUS = CentreRegion(reach=ReachMap(0.145, np.full((24, 8), 0.41), np.full((24, 8), 0.82)))


def test_inside_the_reach_the_line_runs_through_the_centre_along_the_long_axis():
    """A patch well inside the reach: a tangential stroke through its centre covers it whole."""
    line = reach_line(DirtPatch("d", "table", 0.6, 0.0, 0.02), SPONGE, ANNULUS)
    assert line is not None and not line.sideways and line.share == 1.0 and line.full_share == 1.0
    assert np.allclose(line.foot_xy, [0.6, 0.0])


def test_near_the_inner_limit_the_long_side_reaches_over_the_patch():
    """A patch whose centre the sponge centre cannot reach: a sideways stroke at the limit covers it."""
    d = DirtPatch("d", "table", 0.39, 0.0, 0.012)  # centre 2 cm inside the inner radius
    line = reach_line(d, SPONGE, ANNULUS)
    assert line is not None and line.sideways and line.share == 1.0
    assert abs(abs(math.cos(line.heading_rad)) - 1.0) < 1e-9  # long side along the radial line
    assert 0.41 + REACH_MARGIN_M - 1e-9 <= line.foot_xy[0] <= 0.41 + REACH_MARGIN_M + 0.002
    s = line.stroke()
    assert ANNULUS.reach is not None
    assert ANNULUS.reach.contains(np.array([s.start_xy, s.end_xy]), line.heading_rad).all()


def test_a_patch_half_beyond_the_reach_is_covered_in_part_and_one_out_of_it_not_at_all():
    """The share falls to zero as the patch moves in past the footprint's reach."""
    shares = []
    for x in (0.39, 0.38, 0.37, 0.33):
        line = reach_line(DirtPatch("d", "table", x, 0.0, 0.015), SPONGE, ANNULUS)
        shares.append(0.0 if line is None else line.share)
    assert shares[0] == 1.0 and 0.0 < shares[2] < shares[1] < 1.0 and shares[3] == 0.0


def test_the_reach_test_with_the_arm_s_map():
    """The issue's patch at (0.40, -0.05) is in reach; one at (0.3, 0) is not; one at 0.38 in part."""
    scene = Scene(dirt=(DirtPatch("a", "table", 0.40, -0.05, 0.015), DirtPatch("b", "table", 0.3, 0.0, 0.015),
                        DirtPatch("c", "table", 0.38, 0.0, 0.015)))
    r = scene_reach(scene)
    assert r["a"].full and r["b"].none and r["b"].line is None
    assert 0.3 < r["c"].share < 1.0 and r["c"].kind == "partial"
    assert r["c"].to_json() == {"dirt": "c", "covered_pct": 100.0 * r["c"].share, "reach": "partial"}


def test_plate_dirt_uses_the_plate_s_height_and_rim():
    """Dirt on a plate in the middle of the reach is covered whole (the rim margin, not reach, limits it)."""
    scene = Scene(plates=(Plate("plate1", 0.6, 0.0),), dirt=(DirtPatch("d", "plate1", 0.62, 0.02, 0.015),))
    assert patch_reach(scene, scene.dirt[0]).full
    assert reach_map(scene.surface_top_z_m("plate1")).z_m == round(scene.surface_top_z_m("plate1"), 4)


def test_footprint_limits_lie_half_a_sponge_length_beyond_the_centre_s():
    """On rays across the table the footprint reaches 4 cm nearer the base than the sponge centre."""
    az = np.radians([-20.0, 0.0, 20.0])
    inner, outer = footprint_limits(Scene(), "table", az, tol_m=0.001)
    m = reach_map(0.145)
    centre_in = m.limits(np.column_stack((np.cos(az), np.sin(az))), az + math.pi / 2)[0] + REACH_MARGIN_M
    assert np.all(np.abs(inner - (centre_in - 0.04)) < 0.004)
    assert np.all(outer > 0.84)


def test_a_plate_in_the_way_limits_the_reach_test():
    """At the inner limit beside a plate the footprint may not press onto the plate: less is in reach."""
    d = DirtPatch("d", "table", 0.40, 0.0, 0.012)
    alone = patch_reach(Scene(dirt=(d,)), d)
    beside = Scene(plates=(Plate("plate1", 0.55, 0.0),), dirt=(d,))  # rim 3.8 cm beyond the patch
    assert alone.full and patch_reach(beside, d).share < alone.share


def test_the_pose_bound_holds_the_reach_test_and_counts_what_only_a_corner_reaches():
    """No stroke plan covers more than some footprint pose in reach does; near the inner limit the
    bound also counts cells only a corner of the footprint reaches; beyond any pose it is zero."""
    from tamp_wipe.motion.footprint import pose_bound_share

    dirt = (DirtPatch("in", "table", 0.6, -0.1, 0.02), DirtPatch("edge", "table", 0.38, 0.0, 0.015),
            DirtPatch("far", "table", 0.27, 0.0, 0.015), DirtPatch("p", "plate1", 0.64, 0.21, 0.015),
            DirtPatch("rim", "table", 0.62 + 0.1 + 0.0025, 0.2, 0.002))
    scene = Scene(plates=(Plate("plate1", 0.62, 0.2),), dirt=dirt)
    bound = {d.name: pose_bound_share(scene, d) for d in scene.dirt}
    reach = scene_reach(scene)
    assert all(bound[n] >= reach[n].share for n in bound)
    assert bound["in"] == 1.0 and bound["p"] == 1.0 and bound["far"] == 0.0
    assert reach["edge"].share < bound["edge"] < 1.0
    assert bound["rim"] == 0.0  # every pose over it comes within 5 mm of the plate
