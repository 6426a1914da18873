"""The reach map: radii from an NLP over the joints, checked by exact IK; queries; its cache."""

import math

import numpy as np
import pytest

from tamp_wipe.core.errors import IKFailed
from tamp_wipe.motion import reach as reach_mod
from tamp_wipe.motion.ik import default_solver, sponge_down_rotation
from tamp_wipe.motion.reach import JOINT_MARGIN_RAD, REACH_MARGIN_M, ReachMap, reach_map
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q

TABLE_Z = 0.145  # the table top [m]


def _annulus(inner=0.4, outer=0.8, shape=(24, 8)):
    return ReachMap(TABLE_Z, np.full(shape, inner), np.full(shape, outer))


def _joint_margin_rad(q):
    chain = default_solver().chain
    return float(np.min(np.minimum(q - chain.lower_rad, chain.upper_rad - q)))


@pytest.mark.parametrize(("azimuth_deg", "rel_deg"), [(0.0, 90.0), (-35.0, 45.0), (50.0, 135.0)])
def test_the_map_radii_are_where_exact_ik_starts_and_stops_reaching(azimuth_deg, rel_deg):
    """IK holds the sponge flat just inside both radii, every joint 2 deg inside its limits; 5 mm
    beyond them it fails, or (at the inner radius, the elbow's stop) needs a joint nearer its limit."""
    m = reach_map(TABLE_Z)
    phi = math.radians(azimuth_deg)
    heading = phi + math.radians(rel_deg)
    ray = np.array([math.cos(phi), math.sin(phi)])
    inner, outer = (float(v[0]) for v in m.limits(ray, heading))
    assert 0.38 < inner < 0.44 and 0.78 < outer < 0.85  # the iiwa's annulus
    rot = sponge_down_rotation(heading)
    for rho in (inner + REACH_MARGIN_M, outer - REACH_MARGIN_M):
        q = default_solver().solve(np.array([*(rho * ray), TABLE_Z]), rot, Q_NOMINAL).q
        assert _joint_margin_rad(q) >= math.radians(2.0) - 1e-3
    with pytest.raises(IKFailed):
        default_solver().solve(np.array([*((outer + 0.005) * ray), TABLE_Z]), rot, Q_NOMINAL)
    try:
        q = default_solver().solve(np.array([*((inner - 0.005) * ray), TABLE_Z]), rot, Q_NOMINAL).q
    except IKFailed:
        return
    assert _joint_margin_rad(q) < JOINT_MARGIN_RAD


def test_a_changed_joint_margin_is_a_new_map(tmp_path, monkeypatch):
    """The disk cache is keyed by the joint margin: another margin builds (and keeps) its own map."""
    monkeypatch.setenv("TAMP_WIPE_CACHE_DIR", str(tmp_path))
    margins = []

    def fake_build(z_m, robot=None, *, joint_margin_rad=None, **_):
        margins.append(joint_margin_rad)
        return _annulus()

    monkeypatch.setattr(reach_mod, "build_reach_map", fake_build)
    reach_mod._cached_map.cache_clear()
    try:
        reach_map(0.2502)
        monkeypatch.setattr(reach_mod, "JOINT_MARGIN_RAD", math.radians(3.0))
        reach_map(0.2502)
        assert margins == [math.radians(2.0), math.radians(3.0)]
        assert len(list(tmp_path.glob("reach-*.npz"))) == 2
    finally:
        reach_mod._cached_map.cache_clear()


def test_contains_clearance_and_project_on_an_annulus():
    """Inside means the margin inside both radii; projection moves points along their ray."""
    m = _annulus()
    pts = np.array([[0.3, 0.0], [0.0, 0.6], [0.9, 0.0], [0.402, 0.0]])
    assert m.contains(pts, 0.0).tolist() == [False, True, False, False]
    assert np.allclose(m.clearance_m(pts, 0.0), [-0.1, 0.2, -0.1, 0.002])
    proj = m.project(pts, 0.0, margin_m=0.01)
    assert np.allclose(proj, [[0.41, 0.0], [0.0, 0.6], [0.79, 0.0], [0.41, 0.0]])
    one = m.clearance_m(np.array([0.0, 0.6]), 1.0)  # the one-point path gives the same
    assert one.shape == (1,) and abs(one[0] - 0.2) < 1e-12


def test_nodes_without_reach_make_their_neighbourhood_unreachable():
    """A NaN node (no flat pose on that ray) is never inside, and projection leaves such points."""
    inner, outer = np.full((24, 8), 0.4), np.full((24, 8), 0.8)
    inner[12, :] = outer[12, :] = np.nan  # azimuth 0
    m = ReachMap(TABLE_Z, inner, outer)
    assert not m.contains(np.array([0.6, 0.0]), 0.0)[0]
    assert m.contains(np.array([0.0, 0.6]), 0.0)[0]
    assert np.allclose(m.project(np.array([0.3, 0.0]), 0.0), [0.3, 0.0])


def test_the_map_is_kept_on_disk_and_read_back(tmp_path, monkeypatch):
    """A second process (a cleared memory cache) reads the file instead of building again."""
    monkeypatch.setenv("TAMP_WIPE_CACHE_DIR", str(tmp_path))
    builds = []

    def fake_build(z_m, robot=None, **_):
        builds.append(z_m)
        return _annulus(0.41, 0.81)

    monkeypatch.setattr(reach_mod, "build_reach_map", fake_build)
    reach_mod._cached_map.cache_clear()
    try:
        a = reach_map(0.2501)
        reach_mod._cached_map.cache_clear()
        b = reach_map(0.2501)
        assert builds == [0.2501] and len(list(tmp_path.glob("reach-*.npz"))) == 1
        assert np.array_equal(a.inner_m, b.inner_m) and b.outer_m[0, 0] == 0.81
        (path,) = tmp_path.glob("reach-*.npz")
        path.write_bytes(b"damaged")
        reach_mod._cached_map.cache_clear()
        reach_map(0.2501)
        assert builds == [0.2501, 0.2501]  # a damaged file is built again
    finally:
        reach_mod._cached_map.cache_clear()


def test_an_empty_cache_dir_setting_keeps_maps_in_memory_only(tmp_path, monkeypatch):
    """``TAMP_WIPE_CACHE_DIR=""`` disables the disk cache."""
    monkeypatch.setenv("TAMP_WIPE_CACHE_DIR", "")
    assert reach_mod.cache_dir() is None
    monkeypatch.setenv("TAMP_WIPE_CACHE_DIR", str(tmp_path / "c"))
    assert reach_mod.cache_dir() == tmp_path / "c"
