"""A numpy ray-caster for perception tests: table, plates and dirt discs, no pybullet.

Produces images with the same fields as ``tamp_wipe.core.state.CameraImage`` (rgb, depth_m,
matrices) from the same camera conventions (TinyRenderer's pixel sampling), so detection
can be tested without a simulator. Plate side walls and shadows are not modelled.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.camera_matrices import projection_matrix_fov, view_matrix_look_at
from tamp_wipe.perception.camera import CameraModel


class SynthImage(NamedTuple):
    rgb: np.ndarray
    depth_m: np.ndarray
    view_matrix: tuple[float, ...]
    projection_matrix: tuple[float, ...]
    width: int
    height: int
    near_m: float
    far_m: float
    surface_id: np.ndarray  # 0 floor, 1 table, 2+i plate i (for tests only)


@dataclass(frozen=True)
class SynthDirt:
    x_m: float
    y_m: float
    radius_m: float
    thickness: float = 1.0


@dataclass(frozen=True)
class SynthScene:
    table_center_xy: tuple[float, float] = (0.65, 0.0)
    table_half_m: float = 0.4
    table_top_z_m: float = 0.145
    plates: tuple[tuple[float, float, float], ...] = ()  # (x, y, radius)
    plate_height_m: float = 0.01
    dirt: tuple[SynthDirt, ...] = ()
    table_rgb: tuple[float, float, float] = (0.72, 0.62, 0.50)
    plate_rgb: tuple[float, float, float] = (0.93, 0.93, 0.90)
    dirt_rgb: tuple[float, float, float] = (0.30, 0.22, 0.12)
    wood: bool = False
    light: float = 1.0
    light_rgb: tuple[float, float, float] = (1.0, 1.0, 1.0)
    occluder: tuple[float, float, float, float] | None = None  # (x0, y0, x1, y1) box at z=0.4
    extra: dict = field(default_factory=dict)


def top_camera(width: int = 640, height: int = 480) -> tuple[tuple[float, ...], tuple[float, ...]]:
    view = view_matrix_look_at((0.65, 0.0, 1.05), (0.65, 0.0, 0.145), (-1.0, 0.0, 0.0))
    proj = projection_matrix_fov(52.0, width / height, 0.05, 3.0)
    return view, proj


def render(scene: SynthScene, width: int = 640, height: int = 480, seed: int = 0) -> SynthImage:
    view, proj = top_camera(width, height)
    cam = CameraModel.from_matrices(view, proj, width, height)
    grid = cam.direction_grid()
    eye = cam.eye_m
    depth = np.full((height, width), 3.0)
    sid = np.zeros((height, width), dtype=np.int32)
    xy = np.zeros((height, width, 2))

    def hit(z: float) -> tuple[np.ndarray, np.ndarray]:
        t = (z - eye[2]) / grid[..., 2]
        return t, eye[:2] + t[..., None] * grid[..., :2]

    # floor
    t, p = hit(0.0)
    depth[:] = t
    xy[:] = p
    t, p = hit(scene.table_top_z_m)
    cx, cy = scene.table_center_xy
    on = (np.abs(p[..., 0] - cx) <= scene.table_half_m) & (np.abs(p[..., 1] - cy) <= scene.table_half_m)
    depth[on], xy[on], sid[on] = t[on], p[on], 1
    t, p = hit(scene.table_top_z_m + scene.plate_height_m)
    for i, (px, py, r) in enumerate(scene.plates):
        on = np.hypot(p[..., 0] - px, p[..., 1] - py) <= r
        depth[on], xy[on], sid[on] = t[on], p[on], 2 + i
    base = np.zeros((height, width, 3))
    base[sid == 0] = (0.3, 0.3, 0.3)
    tab = sid == 1
    base[tab] = scene.table_rgb
    if scene.wood:
        rng = np.random.default_rng(seed)
        phase = rng.uniform(0, 2 * np.pi)
        y = xy[..., 1]
        x = xy[..., 0]
        grain = 1.0 + 0.07 * np.sin(2 * np.pi * y / 0.011 + 0.8 * np.sin(2 * np.pi * x / 0.23) + phase)
        grain += 0.03 * np.sin(2 * np.pi * y / 0.0037 + phase)
        base[tab] *= grain[tab, None]
    base[sid >= 2] = scene.plate_rgb
    # dirt (drawn on whatever surface the pixel shows; soft 1 mm edge)
    h = np.zeros((height, width))
    for d in scene.dirt:
        r = np.hypot(xy[..., 0] - d.x_m, xy[..., 1] - d.y_m)
        cover = np.clip((d.radius_m - r) / 0.002 + 0.5, 0.0, 1.0)
        h = np.maximum(h, d.thickness * cover * (sid >= 1))
    alpha = np.clip(0.55 * h, 0.0, 0.9)[..., None]
    col = base * (1 - alpha) + np.asarray(scene.dirt_rgb) * alpha
    col = col * scene.light * np.asarray(scene.light_rgb)
    if scene.occluder is not None:
        x0, y0, x1, y1 = scene.occluder
        t, p = hit(0.4)
        on = (p[..., 0] >= x0) & (p[..., 0] <= x1) & (p[..., 1] >= y0) & (p[..., 1] <= y1)
        depth[on] = t[on]
        col[on] = (0.9, 0.5, 0.1)
        sid[on] = -1
    rgb = np.clip(np.round(col * 255), 0, 255).astype(np.uint8)
    return SynthImage(rgb, depth, view, proj, width, height, 0.05, 3.0, sid)
