"""Small vector helpers of the skills: read-only constants, a fast 3-vector norm, safe acos."""

from __future__ import annotations

import math

import numpy as np

Z_UP = np.array([0.0, 0.0, 1.0])
"""The world's vertical, the outward normal of the table and the plates (read-only)."""
Z_UP.setflags(write=False)

ZERO3 = np.zeros(3)
"""A read-only zero 3-vector (no feed-forward)."""
ZERO3.setflags(write=False)


def norm3(v: np.ndarray) -> float:
    """Euclidean norm of a 3-vector, faster than ``np.linalg.norm`` for one small vector."""
    x, y, z = v.tolist()
    return math.sqrt(x * x + y * y + z * z)


def acos_deg(c: float) -> float:
    """Angle whose cosine is ``c`` (clipped to [-1, 1]) [deg]."""
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))
