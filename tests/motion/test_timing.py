import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.motion.timing import TimingConfig, time_parameterize
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q
V_MAX = default_robot().velocity_limits_rad_s
A_MAX = default_robot().acceleration_limits_rad_s2


def _random_path(seed, m=5):
    rng = np.random.default_rng(seed)
    return Q_NOMINAL + np.cumsum(rng.normal(0.0, 0.4, size=(m, 7)), axis=0)


def _dist_to_polyline(p, wps):
    best = np.inf
    for a, b in zip(wps[:-1], wps[1:], strict=True):
        d = b - a
        s = np.clip((p - a) @ d / (d @ d), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(a + s * d - p)))
    return best


@pytest.mark.parametrize("deviation", [0.0, 0.05])
def test_velocities_and_accelerations_stay_within_limits(deviation):
    """Sampled |dq| and |ddq| (reported and finite-differenced) respect the iiwa limits."""
    for seed in range(3):
        tr = time_parameterize(_random_path(seed), TimingConfig(max_deviation_rad=deviation))
        assert np.all(np.abs(tr.dq) <= V_MAX + 1e-9)
        assert np.all(np.abs(tr.ddq) <= A_MAX + 1e-9)
        fd = np.diff(tr.dq, axis=0) / np.diff(tr.t_s)[:, None]
        assert np.all(np.abs(fd) <= A_MAX * 1.001)


def test_trajectory_is_consistent_and_at_rest_at_both_ends():
    """q integrates dq, starts and ends at the waypoints with zero velocity."""
    wps = _random_path(4)
    tr = time_parameterize(wps)
    np.testing.assert_allclose(tr.q[0], wps[0])
    np.testing.assert_allclose(tr.q[-1], wps[-1])
    assert np.all(tr.dq[0] == 0.0) and np.all(tr.dq[-1] == 0.0)
    mid = 0.5 * (tr.dq[1:] + tr.dq[:-1]) * np.diff(tr.t_s)[:, None]
    np.testing.assert_allclose(np.diff(tr.q, axis=0), mid, atol=1e-5)
    assert np.all(np.diff(tr.t_s) > 0) and np.max(np.diff(tr.t_s)) <= 0.001 + 1e-12


def test_exact_mode_follows_the_polyline():
    """With max_deviation 0 every sample lies on the straight segments."""
    wps = _random_path(5)
    tr = time_parameterize(wps, TimingConfig(max_deviation_rad=0.0))
    assert max(_dist_to_polyline(p, wps) for p in tr.q[::20]) < 1e-9


def test_blends_stay_within_the_deviation_and_save_time():
    """Corner blends keep within max_deviation of the path and shorten the duration."""
    wps = np.array([Q_NOMINAL, Q_NOMINAL + [0.8, 0, 0, 0, 0, 0, 0],
                    Q_NOMINAL + [0.8, 0.5, 0, 0, 0, 0, 0]])
    exact = time_parameterize(wps, TimingConfig(max_deviation_rad=0.0))
    blended = time_parameterize(wps, TimingConfig(max_deviation_rad=0.05))
    assert max(_dist_to_polyline(p, wps) for p in blended.q[::5]) <= 0.05 + 1e-6
    assert blended.duration_s < exact.duration_s


def test_single_segment_matches_trapezoid_time():
    """One joint moving 1 rad from rest to rest takes the trapezoid's time at 99 % limits."""
    wps = np.array([np.zeros(7), [1.0, 0, 0, 0, 0, 0, 0]])
    tr = time_parameterize(wps, TimingConfig(grid_step_rad=0.001))
    v, a = 0.99 * V_MAX[0], 0.99 * A_MAX[0]
    expected = 1.0 / v + v / a  # cruise reached: d > v^2 / a
    assert tr.duration_s == pytest.approx(expected, rel=0.02)


def test_coincident_waypoints_give_a_single_sample():
    """A path that does not move is one sample at rest."""
    tr = time_parameterize(np.vstack([Q_NOMINAL, Q_NOMINAL]))
    assert tr.t_s.shape == (1,) and tr.duration_s == 0.0


def test_bad_limits_are_rejected():
    """Non-positive acceleration limits raise InvalidArgument."""
    with pytest.raises(InvalidArgument, match="limits"):
        time_parameterize(_random_path(0), acceleration_limits_rad_s2=np.zeros(7))
