import math

import numpy as np
import pytest

from tamp_wipe.motion import sponge_down_rotation
from tamp_wipe.skills.rotations import Turn, flat_rotation

DOWN = sponge_down_rotation(math.pi)  # sponge long side (tool x) along world x


def test_flat_rotation_points_the_sponge_down_and_keeps_the_heading():
    """flat_rotation of a tilted tool has z = -world z and the same heading."""
    c, s = math.cos(0.05), math.sin(0.05)
    tilt = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    r = flat_rotation(tilt @ DOWN)
    np.testing.assert_allclose(r[:, 2], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(r[:, 0], DOWN[:, 0], atol=1e-12)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)


def test_turn_goes_from_start_to_end_within_its_angular_speed():
    """A 0.5 rad turn at 0.5 rad/s: R(0) = r0, R(1) = r1, its own clock peaks at 0.5 rad/s."""
    r1 = sponge_down_rotation(math.pi + 0.5)
    turn = Turn(DOWN, r1, max_angular_speed_radps=0.5)
    assert turn.angle_rad == pytest.approx(0.5)
    np.testing.assert_allclose(turn.rotation(0.0), DOWN, atol=1e-12)
    np.testing.assert_allclose(turn.rotation(1.0), r1, atol=1e-12)
    speeds = [np.linalg.norm(turn.at(t)[1]) for t in np.linspace(0.0, turn.duration_s, 401)]
    assert max(speeds) == pytest.approx(0.5, rel=1e-4)
    assert turn.at(turn.duration_s)[0] is r1
    np.testing.assert_allclose(turn.angular_velocity(2.0), 2.0 * 0.5 * turn.axis, atol=1e-12)


def test_a_turn_to_the_same_orientation_takes_no_time():
    """No rotation: zero duration, the end orientation at once, no angular velocity."""
    turn = Turn(DOWN, DOWN.copy(), max_angular_speed_radps=1.0)
    assert turn.duration_s == 0.0
    rot, w = turn.at(0.0)
    np.testing.assert_array_equal(rot, DOWN)
    np.testing.assert_array_equal(w, np.zeros(3))
