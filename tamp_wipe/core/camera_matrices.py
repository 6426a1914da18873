"""OpenGL camera matrices as pybullet builds them (pure numpy), shared by sim and perception.

Both functions return 16 floats in pybullet's column-major order; tests/perception/test_camera.py
checks them against ``pybullet.computeViewMatrix`` and ``computeProjectionMatrixFOV``.
:class:`CameraMatrices` carries a camera's pair of them (what a world renders).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np


class CameraMatrices(NamedTuple):
    """View and projection of a camera, pybullet's column-major order.

    Attributes:
        view_matrix: 16 floats.
        projection_matrix: 16 floats.
        near_m: Near distance [m].
        far_m: Far distance [m].
        eye_m: Camera position in the world (3,) [m].
        fov_deg: Vertical field of view [deg].
    """

    view_matrix: tuple[float, ...]
    projection_matrix: tuple[float, ...]
    near_m: float
    far_m: float
    eye_m: tuple[float, float, float]
    fov_deg: float


def view_matrix_look_at(
    eye_m: Sequence[float] | np.ndarray,
    target_m: Sequence[float] | np.ndarray,
    up: Sequence[float] | np.ndarray,
) -> tuple[float, ...]:
    """View matrix as ``pybullet.computeViewMatrix`` builds it (gluLookAt), column-major.

    Args:
        eye_m: Camera position in the world [m].
        target_m: Point the camera looks at [m].
        up: Up direction (need not be orthogonal to the viewing direction).

    Returns:
        16 floats, column-major.
    """
    eye = np.asarray(eye_m, dtype=np.float64)
    f = np.asarray(target_m, dtype=np.float64) - eye
    f /= np.linalg.norm(f)
    u = np.asarray(up, dtype=np.float64)
    u = u / np.linalg.norm(u)
    s = np.cross(f, u)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = (-s @ eye, -u @ eye, f @ eye)
    return tuple(float(x) for x in m.T.reshape(-1))


def projection_matrix_fov(fov_deg: float, aspect: float, near_m: float, far_m: float) -> tuple[float, ...]:
    """Projection as ``pybullet.computeProjectionMatrixFOV`` builds it (gluPerspective).

    Args:
        fov_deg: Vertical field of view [deg].
        aspect: Width over height.
        near_m: Near clipping distance [m].
        far_m: Far clipping distance [m].

    Returns:
        16 floats, column-major.
    """
    y_scale = 1.0 / np.tan(np.deg2rad(fov_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = y_scale / aspect
    m[1, 1] = y_scale
    m[2, 2] = (near_m + far_m) / (near_m - far_m)
    m[2, 3] = 2.0 * far_m * near_m / (near_m - far_m)
    m[3, 2] = -1.0
    return tuple(float(x) for x in m.T.reshape(-1))
