import numpy as np
import pytest

from tamp_wipe.skills.profiles import hermite, min_jerk, min_jerk_duration_s, min_jerk_ramp, trapezoid


def test_min_jerk_starts_and_ends_at_rest():
    """s goes 0 -> 1 with zero velocity and acceleration at both ends."""
    assert min_jerk(0.0) == (0.0, 0.0, 0.0)
    s, ds, dds = min_jerk(1.0)
    assert s == pytest.approx(1.0) and abs(ds) < 1e-12 and abs(dds) < 1e-12
    assert min_jerk(0.5)[1] == pytest.approx(1.875)


def test_min_jerk_duration_gives_the_peak_speed():
    """A motion timed by min_jerk_duration_s peaks at exactly the speed asked for."""
    duration = min_jerk_duration_s(0.3, 0.2)
    peak = max(min_jerk(t)[1] for t in np.linspace(0.0, 1.0, 1001)) * 0.3 / duration
    assert peak == pytest.approx(0.2)


def test_min_jerk_ramp_rises_to_one_once_per_period():
    """A 0.05 s ramp at 10 ms has 5 increasing values ending at 1; a short one still has one."""
    s = list(min_jerk_ramp(0.05, 0.01))
    assert len(s) == 5 and s[-1] == pytest.approx(1.0) and np.all(np.diff(s) > 0)
    assert list(min_jerk_ramp(0.0, 0.01)) == [pytest.approx(1.0)]


def test_trapezoid_covers_the_distance_within_the_speed_limit():
    """The profile ends at the distance and never exceeds the cruise speed."""
    prof = trapezoid(0.1, 0.05, 0.5)
    ts = np.linspace(0.0, prof.duration_s + 0.1, 500)
    samples = np.array([prof(t) for t in ts])
    assert samples[-1, 0] == pytest.approx(0.1)
    assert samples[:, 1].max() <= 0.05 + 1e-12
    assert prof.duration_s == pytest.approx(0.1 / 0.05 + 0.05 / 0.5)


def test_trapezoid_is_triangular_for_short_distances():
    """A distance too short to reach cruise speed peaks below it and still ends there."""
    prof = trapezoid(0.001, 0.05, 0.5)
    peak = max(prof(t)[1] for t in np.linspace(0, prof.duration_s, 200))
    assert peak < 0.05 and prof(prof.duration_s)[0] == pytest.approx(0.001)


def test_hermite_passes_through_the_samples_and_rests_after_the_end():
    """At a sample time it gives the sample's position and velocity; after the end, zero acceleration."""
    t = np.array([0.0, 0.5, 1.5])
    q = np.array([[0.0, 1.0], [0.5, 0.0], [2.0, -1.0]])
    dq = np.array([[0.0, 0.0], [1.0, -1.0], [0.0, 0.0]])
    qi, dqi, _, i = hermite(t, q, dq, 0.5, 0)
    np.testing.assert_allclose(qi, q[1], atol=1e-12)
    np.testing.assert_allclose(dqi, dq[1], atol=1e-12)
    assert i == 1
    qe, dqe, ddqe, _ = hermite(t, q, dq, 2.0, i)
    np.testing.assert_array_equal(qe, q[-1])
    np.testing.assert_array_equal(ddqe, np.zeros(2))
