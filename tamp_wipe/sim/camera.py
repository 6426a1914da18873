"""Camera placements over the scene (top-down and perspective) and their view/projection matrices.

The top-down camera hangs ``height_above_table_m`` above the centre of the table top and
looks straight down. Image "up" is world +x (the far side of the table, away from the robot
at the origin), so image right is world -y. The field of view is the smallest that shows
the whole table top plus ``margin_m`` on every side, whatever the image's aspect ratio.

Matrices follow pybullet: 16 floats, column-major (``np.reshape(m, (4, 4)).T`` is the matrix),
built exactly as ``pybullet.computeViewMatrix`` / ``computeProjectionMatrixFOV`` do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tamp_wipe.core.camera_matrices import (
    CameraMatrices,
    projection_matrix_fov,
    view_matrix_look_at,
)
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import Scene, Table
from tamp_wipe.core.state import CameraImage


@dataclass(frozen=True, slots=True)
class TopCamera:
    """Placement of the top-down camera.

    Attributes:
        height_above_table_m: Eye height over the table top [m].
        margin_m: Extra ground shown beyond each table edge [m].
        near_m: Near clipping distance [m].
        far_beyond_table_m: Far clipping plane this far below the table top [m].
    """

    height_above_table_m: float = 1.2
    margin_m: float = 0.02
    near_m: float = 0.1
    far_beyond_table_m: float = 0.5

    def __post_init__(self) -> None:
        """Validate the placement."""
        if not 0.0 < self.near_m < self.height_above_table_m:
            raise InvalidArgument(
                f"camera: need 0 < near_m < height_above_table_m, got {self.near_m!r}, "
                f"{self.height_above_table_m!r}"
            )
        if self.margin_m < 0.0 or self.far_beyond_table_m <= 0.0:
            raise InvalidArgument("camera: margin_m must be >= 0 and far_beyond_table_m > 0")


def top_camera(
    table: Table, width: int, height: int, camera: TopCamera | None = None
) -> CameraMatrices:
    """Matrices of the top-down camera over ``table`` for a ``width`` x ``height`` image.

    Raises:
        InvalidArgument: Non-positive image size.
    """
    if width <= 0 or height <= 0:
        raise InvalidArgument(f"camera: image size must be positive, got {width}x{height}")
    cam = camera or TopCamera()
    cx, cy = table.center_m[0], table.center_m[1]
    top = table.top_z_m
    h = cam.height_above_table_m
    eye = np.array([cx, cy, top + h])
    target = np.array([cx, cy, top])
    view = view_matrix_look_at(eye, target, np.array([1.0, 0.0, 0.0]))
    aspect = width / height
    half_x = 0.5 * table.size_m[0] + cam.margin_m  # along the image's vertical axis
    half_y = 0.5 * table.size_m[1] + cam.margin_m  # along the image's horizontal axis
    tan_half = max(half_x / h, half_y / (h * aspect))
    fov = math.degrees(2.0 * math.atan(tan_half))
    far = h + cam.far_beyond_table_m
    proj = projection_matrix_fov(fov, aspect, cam.near_m, far)
    return CameraMatrices(view, proj, cam.near_m, far, (float(cx), float(cy), float(top + h)), fov)


def depth_from_buffer(buffer: np.ndarray, near_m: float, far_m: float) -> np.ndarray:
    """Metric depth along the optical axis from pybullet's [0, 1] depth buffer [m]."""
    d = np.asarray(buffer, dtype=np.float64)
    return far_m * near_m / (far_m - (far_m - near_m) * d)


def project_points(points_m: np.ndarray, image: CameraImage) -> np.ndarray:
    """Pixel (u, v) (column, row; continuous, row 0 at the top) of world points (N, 3).

    Uses TinyRenderer's sampling: pixel (u, v) samples NDC x = 2u/W - 1, y = 1 - 2(v+1)/H
    (see ``tamp_wipe/perception/camera.py``). For tests and tools; perception has its own.
    """
    pts = np.atleast_2d(np.asarray(points_m, dtype=np.float64))
    view = np.asarray(image.view_matrix).reshape(4, 4).T
    proj = np.asarray(image.projection_matrix).reshape(4, 4).T
    hom = np.c_[pts, np.ones(len(pts))]
    clip = (proj @ view @ hom.T).T
    ndc = clip[:, :3] / clip[:, 3:4]
    u = 0.5 * (ndc[:, 0] + 1.0) * image.width
    v = 0.5 * (1.0 - ndc[:, 1]) * image.height - 1.0
    return np.c_[u, v]


@dataclass(frozen=True, slots=True)
class PerspectiveView:
    """A 3/4 perspective view that frames the arm, the table and the basins.

    The camera looks at the centre of the box around them from direction (azimuth,
    elevation) and backs off until every corner of that box is in the image.

    Attributes:
        azimuth_deg: Direction from the target to the eye, about world z from +x [deg]
            (-75: to the robot's right, a little in front).
        elevation_deg: Angle of the eye above the horizontal [deg].
        fov_deg: Vertical field of view [deg].
        margin: Fraction of the half image kept free around the framed box.
        arm_height_m: Height of the arm's envelope over its base, framed too [m] (the box
            from 0.3 m behind the base to 0.15 m in front, 0.15 m to either side).
    """

    azimuth_deg: float = -75.0
    elevation_deg: float = 38.0
    fov_deg: float = 40.0
    margin: float = 0.04
    arm_height_m: float = 0.8

    def __post_init__(self) -> None:
        """Validate the view."""
        if not (-89.0 <= self.elevation_deg <= 89.0):
            raise InvalidArgument(f"view: elevation_deg must be in [-89, 89], got {self.elevation_deg!r}")
        if not (1.0 <= self.fov_deg <= 150.0):
            raise InvalidArgument(f"view: fov_deg must be in [1, 150], got {self.fov_deg!r}")
        if not (0.0 <= self.margin < 0.5) or not self.arm_height_m > 0.0:
            raise InvalidArgument("view: need 0 <= margin < 0.5 and arm_height_m > 0")


def framed_points(scene: Scene, arm_height_m: float = 0.95) -> np.ndarray:
    """Corners of the table, the arm's envelope over its base and the basins (N, 3) [m]."""
    pts = []
    t = scene.table
    for sx in (-0.5, 0.5):
        for sy in (-0.5, 0.5):
            for z in (0.0, t.top_z_m):
                pts.append((t.center_m[0] + sx * t.size_m[0], t.center_m[1] + sy * t.size_m[1], z))
    for x, y in ((-0.3, -0.15), (-0.3, 0.15), (0.15, -0.15), (0.15, 0.15)):
        pts += [(x, y, 0.0), (x, y, arm_height_m)]
    for b in scene.basins:
        for sx in (-0.5, 0.5):
            for sy in (-0.5, 0.5):
                for z in (0.0, b.rim_z_m):
                    pts.append((b.x_m + sx * b.size_m[0], b.y_m + sy * b.size_m[1], z))
    return np.asarray(pts, dtype=np.float64)


def perspective_camera(
    scene: Scene, width: int, height: int, view: PerspectiveView | None = None
) -> CameraMatrices:
    """Matrices of a 3/4 view framing the arm, table and basins, for a given image size.

    The eye looks along the view's direction; the target and the distance are chosen so
    that the framed points (:func:`framed_points`) fill the image up to the margin, centred.

    Raises:
        InvalidArgument: Non-positive image size.
    """
    if width <= 0 or height <= 0:
        raise InvalidArgument(f"camera: image size must be positive, got {width}x{height}")
    v = view or PerspectiveView()
    pts = framed_points(scene, v.arm_height_m)
    hom = np.c_[pts, np.ones(len(pts))]
    az, el = math.radians(v.azimuth_deg), math.radians(v.elevation_deg)
    direction = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    aspect = width / height
    up = np.array([0.0, 0.0, 1.0])
    limit = 1.0 - 2.0 * v.margin
    near = 0.05
    proj = np.asarray(projection_matrix_fov(v.fov_deg, aspect, near, 100.0)).reshape(4, 4).T

    def ndc(target: np.ndarray, dist: float) -> np.ndarray | None:
        view_m: np.ndarray = np.asarray(
            view_matrix_look_at(target + dist * direction, target, up)
        ).reshape(4, 4).T
        clip = (proj @ view_m @ hom.T).T
        if np.any(clip[:, 3] <= near):
            return None
        return clip[:, :2] / clip[:, 3:4]

    def fit(target: np.ndarray) -> float:
        def fits(dist: float) -> bool:
            q = ndc(target, dist)
            return q is not None and bool(np.all(np.abs(q) <= limit))

        lo, hi = 0.1, 1.0
        while not fits(hi):
            lo, hi = hi, 2.0 * hi
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if fits(mid) else (mid, hi)
        return hi

    # Centre the framed points in the image: shift the target in the image plane by the
    # offset of their projected box, then refit the distance.
    right = np.cross(-direction, up)
    right /= np.linalg.norm(right)
    cam_up = np.cross(right, -direction)
    tan_v = math.tan(math.radians(v.fov_deg) / 2.0)
    target = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    dist = fit(target)
    for _ in range(4):
        q = ndc(target, dist)
        if q is None:
            break
        cx = 0.5 * (q[:, 0].min() + q[:, 0].max())
        cy = 0.5 * (q[:, 1].min() + q[:, 1].max())
        target = target + dist * tan_v * (cx * aspect * right + cy * cam_up)
        dist = fit(target)
    eye = target + dist * direction
    radius = float(np.max(np.linalg.norm(pts - target, axis=1)))
    near_m = max(0.05, dist - radius - 0.1)
    far_m = dist + radius + 0.5
    return CameraMatrices(
        view_matrix_look_at(eye, target, up),
        projection_matrix_fov(v.fov_deg, aspect, near_m, far_m),
        near_m,
        far_m,
        (float(eye[0]), float(eye[1]), float(eye[2])),
        v.fov_deg,
    )
