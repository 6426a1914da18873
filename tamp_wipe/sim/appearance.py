"""How the simulated world looks: light, surface colours, and dirt maps drawn as textures.

Pure numpy. A dirt map becomes an RGB texture by blending the clean surface colour towards
the dirt colour with opacity ``a = h / (h + dirt_opacity_scale)`` for thickness ``h``
(darker = thicker; :mod:`tamp_wipe.core.dirt_optics`, whose inverse a detector uses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tamp_wipe.core.dirt_optics import DEFAULT_OPACITY_SCALE, dirt_opacity
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.sim.dirt_map import DirtMap

RGB = tuple[float, float, float]


def _check_rgb(name: str, rgb: RGB) -> None:
    if len(rgb) != 3 or not all(0.0 <= float(c) <= 1.0 for c in rgb):
        raise InvalidArgument(f"appearance: {name} must be three values in [0, 1], got {rgb!r}")


@dataclass(frozen=True, slots=True)
class Appearance:
    """Lighting and colours of the rendered world (for perception robustness tests).

    The light parameters are TinyRenderer's (``pybullet.getCameraImage``); the defaults are
    its own defaults.

    Attributes:
        light_direction: Direction towards the light in the world (need not be unit).
        light_color: Light colour, RGB in [0, 1].
        light_distance_m: Light distance (TinyRenderer's shadow-map distance) [m].
        ambient: Ambient coefficient.
        diffuse: Diffuse coefficient.
        specular: Specular coefficient.
        shadow: Cast shadows.
        table_rgb: Clean table colour, RGB in [0, 1].
        plate_rgb: Clean plate colour, RGB in [0, 1].
        dirt_rgb: Colour of thick dirt, RGB in [0, 1].
        dirt_opacity_scale: Thickness at which dirt covers half of the surface colour.
        floor_rgb: Floor colour around the table (None: no floor, white background).
        wood: Draw the table top with a procedural wood grain instead of ``table_rgb``.
        wood_seed: Seed of the wood grain.
        wood_light_rgb: Lightest wood colour.
        wood_dark_rgb: Darkest (grain) wood colour.
        basin_rgb: Colour of the rinsing basins' walls and bottom.
        water_rgb: Colour of the water in the basins.
    """

    light_direction: tuple[float, float, float] = (-50.0, 30.0, 100.0)
    light_color: RGB = (1.0, 1.0, 1.0)
    light_distance_m: float = 2.0
    ambient: float = 0.6
    diffuse: float = 0.35
    specular: float = 0.05
    shadow: bool = False
    table_rgb: RGB = (0.86, 0.85, 0.82)
    plate_rgb: RGB = (0.97, 0.97, 0.99)
    dirt_rgb: RGB = (0.30, 0.19, 0.09)
    dirt_opacity_scale: float = DEFAULT_OPACITY_SCALE
    floor_rgb: RGB | None = (0.42, 0.43, 0.45)
    wood: bool = False
    wood_seed: int = 0
    wood_light_rgb: RGB = (0.80, 0.62, 0.42)
    wood_dark_rgb: RGB = (0.58, 0.40, 0.24)
    basin_rgb: RGB = (0.80, 0.82, 0.85)
    water_rgb: RGB = (0.22, 0.52, 0.86)

    def __post_init__(self) -> None:
        """Validate colours and coefficients."""
        for name in ("light_color", "table_rgb", "plate_rgb", "dirt_rgb", "wood_light_rgb",
                     "wood_dark_rgb", "basin_rgb", "water_rgb"):
            _check_rgb(name, getattr(self, name))
        if self.floor_rgb is not None:
            _check_rgb("floor_rgb", self.floor_rgb)
        d = [float(v) for v in self.light_direction]
        if len(d) != 3 or not all(math.isfinite(v) for v in d) or math.hypot(*d) == 0.0:
            raise InvalidArgument(
                f"appearance: light_direction must be a non-zero 3-vector, got "
                f"{self.light_direction!r}"
            )
        if not self.dirt_opacity_scale > 0.0:
            raise InvalidArgument(
                f"appearance: dirt_opacity_scale must be positive, got {self.dirt_opacity_scale!r}"
            )
        for name in ("light_distance_m", "ambient", "diffuse", "specular"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidArgument(f"appearance: {name} must be >= 0, got {v!r}")

    def dirt_opacity(self, thickness: np.ndarray) -> np.ndarray:
        """Opacity in [0, 1) of dirt of the given thickness [units] (``core.dirt_optics.dirt_opacity``)."""
        return dirt_opacity(thickness, self.dirt_opacity_scale)


def wood_grain(shape: tuple[int, int], appearance: Appearance, cell_m: float) -> np.ndarray:
    """A procedural wood-grain image (rows, cols, 3) float in [0, 1], grain along +x.

    Args:
        shape: (rows, cols) of the image.
        appearance: Colours and seed.
        cell_m: Size of one pixel on the surface [m] (keeps the grain scale physical).

    Returns:
        The image, row index along +y, column along +x.
    """
    rows, cols = shape
    rng = np.random.default_rng(appearance.wood_seed)
    x = (np.arange(cols) + 0.5) * cell_m
    y = (np.arange(rows) + 0.5) * cell_m
    # Ring coordinate across the boards (y), warped by a few smooth waves along x and y.
    warp = np.zeros((rows, cols))
    for _ in range(4):
        fx, fy = rng.uniform(0.5, 4.0, size=2)
        ph = rng.uniform(0.0, 2 * np.pi, size=2)
        amp = rng.uniform(0.002, 0.008)
        warp += amp * np.sin(2 * np.pi * fx * x[None, :] + ph[0]) * np.cos(
            2 * np.pi * fy * y[:, None] + ph[1]
        )
    period_m = rng.uniform(0.008, 0.014)
    ring = 0.5 + 0.5 * np.sin(2 * np.pi * (y[:, None] + warp) / period_m)
    fine = rng.normal(0.0, 1.0, size=(rows, 1)) * 0.08 + rng.normal(0.0, 1.0, size=(rows, cols)) * 0.02
    t = np.clip(ring**3 + fine, 0.0, 1.0)
    light = np.asarray(appearance.wood_light_rgb)
    dark = np.asarray(appearance.wood_dark_rgb)
    return light[None, None, :] + (dark - light)[None, None, :] * t[:, :, None]


def clean_image(dirt_map: DirtMap, base_rgb: RGB | np.ndarray) -> np.ndarray:
    """The clean surface image for a map: a colour or an image (rows, cols, 3) in [0, 1]."""
    base = np.asarray(base_rgb, dtype=np.float64)
    rows, cols = dirt_map.shape
    if base.ndim == 1:
        return np.broadcast_to(base, (rows, cols, 3)).copy()
    if base.shape != (rows, cols, 3):
        raise InvalidArgument(f"clean image has shape {base.shape}, expected {(rows, cols, 3)}")
    return base.copy()


def texture_rgb(
    dirt_map: DirtMap, clean: np.ndarray, appearance: Appearance, outside_rgb: RGB
) -> np.ndarray:
    """Draw a dirt map as a texture image, ready to write to a file.

    Args:
        dirt_map: The map.
        clean: The clean surface image (rows, cols, 3) in [0, 1] (see :func:`clean_image`).
        appearance: Dirt colour and opacity law.
        outside_rgb: Colour of cells that are not on the surface (a plate's square corners,
            which the plate mesh maps onto its rim and bottom).

    Returns:
        uint8 (rows, cols, 3), image row 0 = the map's last row (texture v = 1 is +y).
    """
    valid = None if dirt_map.valid.all() else dirt_map.valid
    return texture_image(dirt_map.thickness, clean, appearance, valid, outside_rgb)


def texture_image(
    thickness: np.ndarray,
    clean: np.ndarray,
    appearance: Appearance,
    valid: np.ndarray | None = None,
    outside_rgb: RGB = (1.0, 1.0, 1.0),
) -> np.ndarray:
    """:func:`texture_rgb` of any window of a map: thickness and clean image given directly.

    Args:
        thickness: Thickness per cell (rows, cols) [units].
        clean: Clean surface image of the same cells (rows, cols, 3) in [0, 1].
        appearance: Dirt colour and opacity law.
        valid: Cells on the surface (rows, cols); None: all.
        outside_rgb: Colour of the other cells.

    Returns:
        uint8 (rows, cols, 3), image row 0 = the window's last row.
    """
    a = appearance.dirt_opacity(thickness)[:, :, None]
    dirt = np.asarray(appearance.dirt_rgb)[None, None, :]
    img = clean * (1.0 - a) + dirt * a
    if valid is not None:
        img[~valid] = np.asarray(outside_rgb)
    return np.ascontiguousarray((np.clip(img, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)[::-1])
