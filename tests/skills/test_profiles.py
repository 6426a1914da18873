import numpy as np
import pytest

from tamp_wipe.skills.profiles import hermite, min_jerk, min_jerk_duration_s, min_jerk_ramp, path_profile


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


def _sampled(prof, dt=0.002):
    """(t, s, ds, dds) of a profile every ``dt`` from start to end."""
    t = np.arange(0.0, prof.duration_s + dt, dt)
    return t, np.array([prof(x) for x in t])


def test_path_profile_stays_under_every_limit_and_ends_at_rest():
    """Sampled in time, the speed never exceeds the limit at the arc length it is at, the
    acceleration never exceeds a_max, and the profile covers the path from rest to rest."""
    s = np.linspace(0.0, 0.3, 301)
    limit = np.where((s > 0.1) & (s < 0.12), 0.03, 0.25)  # a slow stretch in the middle
    prof = path_profile(s, limit, 0.8)
    t, x = _sampled(prof)
    assert x[0, 1] == 0.0 and x[-1, 1] == 0.0 and x[-1, 0] == pytest.approx(0.3)
    assert np.all(np.abs(x[:, 2]) <= 0.8 + 1e-9)
    lim_at = np.interp(x[:, 0], s, limit)
    lim_next = limit[np.minimum(np.searchsorted(s, x[:, 0]), len(s) - 1)]
    assert np.all(x[:, 1] <= np.maximum(lim_at, lim_next) + 1e-9)
    assert x[np.argmin(np.abs(x[:, 0] - 0.11)), 1] <= 0.03 + 1e-9
    assert np.all(np.diff(x[:, 0]) >= -1e-12)
    assert x[:, 1].max() == pytest.approx(0.25)  # fast again on the straights


def test_path_profile_brakes_for_a_slow_stretch_only_where_needed():
    """A slow stretch slows the profile near it only: it takes far less time than sliding the
    whole path at the slow speed, and more than the path without the stretch."""
    s = np.linspace(0.0, 0.4, 401)
    fast = path_profile(s, np.full(len(s), 0.25), 0.8)
    slow_bit = path_profile(s, np.where((s > 0.2) & (s < 0.21), 0.05, 0.25), 0.8)
    assert fast.duration_s < slow_bit.duration_s < 0.4 / 0.1
    assert slow_bit.speed_at(0.05) == pytest.approx(0.25)


def test_path_profile_starts_with_limited_jerk():
    """With a jerk limit the acceleration builds up at the start in steps of a tenth of a_max."""
    s = np.linspace(0.0, 0.2, 201)
    prof = path_profile(s, np.full(len(s), 0.25), 0.8, jerk_mps3=8.0)
    t, x = _sampled(prof, 0.001)
    early = t < 0.02
    assert np.all(x[early, 2] <= 8.0 * t[early] + 0.08 + 1e-9)
    assert x[:, 2].max() == pytest.approx(0.8)
    assert path_profile(s, np.full(len(s), 0.25), 0.8).duration_s < prof.duration_s


def test_path_profile_of_a_short_stroke_is_a_triangle():
    """Two grid points 1 mm apart: up and down again, ending at the distance."""
    prof = path_profile(np.array([0.0, 0.001]), np.array([0.25, 0.25]), 0.8)
    t, x = _sampled(prof, 1e-4)
    assert 0.0 < x[:, 1].max() < 0.25 and x[-1, 0] == pytest.approx(0.001)
    assert prof.duration_s == pytest.approx(2.0 * np.sqrt(0.001 / 0.8), rel=1e-6)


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
