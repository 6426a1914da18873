"""Input checks shared by the formulations: one-line InvalidArgument messages."""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.wipepath.config import WipePathConfig


def as_dirt(dirt_xy: object) -> np.ndarray:
    """Dirt centres as a finite (K, 2) float array, K >= 1 [m].

    Raises:
        InvalidArgument: Empty, wrong shape or not finite.
    """
    try:
        arr = np.asarray(dirt_xy, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgument(f"dirt_xy must be (K, 2) numbers, got {dirt_xy!r:.60}") from None
    if arr.size == 0:
        raise InvalidArgument("empty dirt list: nothing to wipe")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidArgument(f"dirt_xy must have shape (K, 2), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgument("dirt_xy contains NaN or inf")
    return arr


def as_point(name: str, xy: object) -> np.ndarray:
    """A finite (2,) point [m].

    Raises:
        InvalidArgument: Wrong shape or not finite.
    """
    try:
        arr = np.asarray(xy, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidArgument(f"{name} must be two numbers X,Y, got {xy!r}") from None
    if arr.shape != (2,):
        raise InvalidArgument(f"{name} must be two numbers X,Y, got {xy!r}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgument(f"{name} must be finite, got ({arr[0]:g}, {arr[1]:g})")
    return arr


def check_on_surface(name: str, xy: np.ndarray, config: WipePathConfig) -> None:
    """Raise when a point lies off the surface box (or outside the solver's bounds).

    Raises:
        InvalidArgument: The point is off the surface.
    """
    boxes = [("the table", config.surface_bounds_m)] if config.surface_bounds_m else []
    boxes.append(("the waypoint bounds", (config.x_bounds_m, config.y_bounds_m)))
    for label, ((x0, x1), (y0, y1)) in boxes:
        pts = np.atleast_2d(xy)
        bad = (pts[:, 0] < x0) | (pts[:, 0] > x1) | (pts[:, 1] < y0) | (pts[:, 1] > y1)
        if np.any(bad):
            x, y = pts[int(np.argmax(bad))]
            raise InvalidArgument(
                f"{name} ({x:g}, {y:g}) is off {label} "
                f"(x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}])"
            )


def as_radii(radii: object, k: int) -> np.ndarray:
    """Dirt radii as a finite non-negative (K,) array [m].

    Raises:
        InvalidArgument: Wrong length, negative or not finite.
    """
    try:
        arr = np.asarray(radii, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidArgument(f"dirt_radii_m must be {k} numbers") from None
    if arr.shape != (k,):
        raise InvalidArgument(f"dirt_radii_m must have {k} entries, got {arr.size}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
        raise InvalidArgument("dirt_radii_m must be finite and >= 0")
    return arr


def as_sponge(size: object) -> tuple[float, float]:
    """Sponge footprint (along, across) as two positive floats [m].

    Raises:
        InvalidArgument: Not two positive finite numbers.
    """
    try:
        a, b = (float(v) for v in size)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise InvalidArgument(f"sponge_size_m must be two numbers, got {size!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and a > 0.0 and b > 0.0):
        raise InvalidArgument(f"sponge_size_m must be positive, got ({a:g}, {b:g})")
    return a, b
