"""Argument checks shared by the skills: each raises InvalidArgument naming the argument."""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.core.errors import InvalidArgument


def check_rotation(rotation: np.ndarray) -> np.ndarray:
    """The rotation as a float (3, 3) array.

    Raises:
        InvalidArgument: Not a 3x3 rotation matrix (orthonormal to 1e-6).
    """
    r = np.asarray(rotation, dtype=float)
    if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-6):
        raise InvalidArgument("rotation must be a 3x3 rotation matrix")
    return r


def check_posture(posture_q: np.ndarray | None, default: np.ndarray | None, n: int) -> np.ndarray | None:
    """The null-space posture (n,) [rad]: ``posture_q``, else a copy of ``default`` (or None).

    Raises:
        InvalidArgument: ``posture_q`` is not ``n`` finite joint angles.
    """
    if posture_q is None:
        return None if default is None else np.array(default, dtype=float)
    q = np.asarray(posture_q, dtype=float)
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise InvalidArgument(f"posture_q must be {n} finite joint angles [rad], got {posture_q!r}")
    return q


def check_positive(name: str, value: float) -> float:
    """``value`` as a float.

    Raises:
        InvalidArgument: ``value`` (the argument ``name``) is not positive and finite.
    """
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidArgument(f"{name} must be positive and finite, got {value!r}")
    return v
