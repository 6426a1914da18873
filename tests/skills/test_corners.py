import math

import numpy as np
import pytest

from tamp_wipe.skills.corners import split_at_corners


def test_corners_are_rounded_within_the_radius():
    """A 90 deg corner becomes an arc; the path cuts it by (sqrt2 - 1) r at most."""
    pts = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]])
    (piece,) = split_at_corners(pts, 0.01, 120.0)
    np.testing.assert_allclose(piece[0], pts[0])
    np.testing.assert_allclose(piece[-1], pts[-1])
    gap = np.min(np.linalg.norm(piece - pts[1], axis=1))
    assert gap == pytest.approx((math.sqrt(2) - 1) * 0.01, rel=0.02)
    steps = np.diff(piece, axis=0)
    heading = np.degrees(np.arctan2(steps[:, 1], steps[:, 0]))
    assert np.max(np.abs(np.diff(heading))) <= 3.0 + 1e-9


def test_reversal_splits_the_path():
    """A 180 deg turn splits the polyline into two pieces meeting at the waypoint."""
    pts = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.0]])
    a, b = split_at_corners(pts, 0.01, 120.0)
    np.testing.assert_allclose(a[-1], [0.1, 0.0])
    np.testing.assert_allclose(b[0], [0.1, 0.0])


def test_curvature_of_a_rounded_corner_is_one_over_its_radius():
    """Along the arc of a left-hand corner rounded at 1 cm the curvature is +100 1/m, a
    right-hand one -100 1/m, and the straight parts' vertices and the ends 0."""
    from tamp_wipe.skills.corners import vertex_curvature

    left = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]])
    (piece,) = split_at_corners(left, 0.01, 120.0)
    k = vertex_curvature(piece)
    assert k[0] == 0.0 and k[-1] == 0.0
    inner = k[2:-2]
    np.testing.assert_allclose(inner, 100.0, rtol=0.01)
    (mirror,) = split_at_corners(left * np.array([1.0, -1.0]), 0.01, 120.0)
    np.testing.assert_allclose(vertex_curvature(mirror)[2:-2], -100.0, rtol=0.01)
