from dataclasses import replace

import pytest

from tamp_wipe.core import InvalidArgument
from tamp_wipe.task import RandomSceneConfig, random_scene


def test_same_seed_same_scene():
    """Seeded sampling is reproducible and seeds differ."""
    assert random_scene(5, 2, seed=7) == random_scene(5, 2, seed=7)
    assert random_scene(5, 2, seed=7) != random_scene(5, 2, seed=8)


def test_table_dirt_follows_paper_distribution():
    """Table dirt centres lie in x [0.35, 0.75], y [-0.35, 0.35]."""
    s = random_scene(40, 0, seed=1)
    assert all(0.35 <= d.x_m <= 0.75 and -0.35 <= d.y_m <= 0.35 for d in s.dirt)


def test_plates_carry_their_dirt():
    """Each plate gets one dirt by default, lying on it."""
    s = random_scene(2, 3, seed=2)
    for p in s.plates:
        (d,) = s.dirt_on(p.name)
        assert p.contains_xy(d.x_m, d.y_m, margin_m=d.radius_m)


def test_overcrowded_request_fails_cleanly():
    """Too many objects raise InvalidArgument instead of looping."""
    with pytest.raises(InvalidArgument):
        random_scene(0, 12, seed=0, max_tries=200)


def test_in_reach_only_draws_again_the_patches_the_footprint_cannot_cover():
    """With ``in_reach_only`` every patch passes the reach test; without, near the base some do not."""
    from tamp_wipe.motion.footprint import scene_reach

    cfg = RandomSceneConfig(dirt_x_m=(0.33, 0.42), dirt_y_m=(-0.1, 0.1))  # near the inner limit
    plain = [random_scene(3, seed=s, config=cfg) for s in range(4)]
    assert any(not r.full for sc in plain for r in scene_reach(sc).values())
    kept = [random_scene(3, seed=s, config=replace(cfg, in_reach_only=True)) for s in range(4)]
    assert all(r.full for sc in kept for r in scene_reach(sc).values())
