"""Self-collision pairs derived from the robot model: no adjacent pairs, every pair seen touching."""

import itertools

from tamp_wipe.core.scene import Sponge
from tamp_wipe.motion import self_collision as sc
from tamp_wipe.robots import default_robot

ROBOT = default_robot()
SPONGE = Sponge().size_m


def test_adjacent_bodies_are_never_checked():
    """No pair of bodies one joint apart (or welded together) is among the checked pairs."""
    pairs = set(sc.self_collision_pairs(ROBOT, SPONGE))
    bodies = set(sc.body_names(ROBOT))
    welded_to = {j.child: j.parent for j in ROBOT.chain_joints if j.kind == "fixed"}
    for j in ROBOT.chain_joints:
        parent = welded_to.get(j.parent, j.parent)
        for a, b in ((j.parent, j.child), (parent, j.child)):
            if a in bodies and b in bodies:
                assert (a, b) not in pairs and (b, a) not in pairs


def test_every_pair_whose_meshes_touch_somewhere_is_checked():
    """In another sample than the derivation's, every non-adjacent pair whose meshes touch is checked."""
    pairs = set(sc.self_collision_pairs(ROBOT, SPONGE))
    touching = [p for p, (_, mesh) in sc.pair_contacts(ROBOT, SPONGE, 600, seed=11).items() if mesh]
    assert touching and all(p in pairs for p in touching)


def test_a_pair_left_out_is_one_whose_hulls_touch_but_meshes_never():
    """A non-adjacent pair not checked has hull contacts and no mesh contact (a hull artefact)."""
    pairs = set(sc.self_collision_pairs(ROBOT, SPONGE))
    counts = sc.pair_contacts(ROBOT, SPONGE, ROBOT.self_collision_samples)
    left_out = [p for p in counts if p not in pairs]
    assert left_out and all(counts[p][0] > 0 and counts[p][1] == 0 for p in left_out)


def test_the_iiwa_checks_at_least_the_pairs_three_apart():
    """A safe superset of the former rule: every body pair at least 3 apart along the chain."""
    names = sc.body_names(ROBOT)
    pairs = set(sc.self_collision_pairs(ROBOT, SPONGE))
    assert all((names[i], names[j]) in pairs
               for i, j in itertools.combinations(range(len(names)), 2) if j - i >= 3)


def test_the_pairs_are_kept_on_disk_and_read_back(tmp_path, monkeypatch):
    """A fresh process (cleared memory cache) reads the file instead of sampling again."""
    monkeypatch.setenv("TAMP_WIPE_CACHE_DIR", str(tmp_path))
    sc._cached_pairs.cache_clear()
    first = sc.self_collision_pairs(ROBOT, SPONGE)
    assert list(tmp_path.glob("selfpairs-iiwa14-*.json"))
    sc._cached_pairs.cache_clear()

    def no_sampling(*_a, **_k):
        raise AssertionError("sampled again")

    monkeypatch.setattr(sc, "pair_contacts", no_sampling)
    assert sc.self_collision_pairs(ROBOT, SPONGE) == first
    sc._cached_pairs.cache_clear()
