"""Draw what the detector saw onto the camera image (RGB in, RGB out)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import TABLE
from tamp_wipe.perception.detect import DetectionResult

_TABLE_RGB = (255, 220, 0)
_PLATE_RGB = (0, 200, 255)
_BLOB_RGB = (255, 0, 200)
_TEXT_RGB = (255, 255, 255)


def _poly(points_px: npt.ArrayLike, scale: float) -> np.ndarray:
    return np.round((np.asarray(points_px) + 0.5) * scale - 0.5).astype(np.int32).reshape(-1, 1, 2)


def _label(img: np.ndarray, text: str, org: tuple[int, int], rgb: tuple[int, int, int], size: float) -> None:
    """Text at ``org`` (bottom-left) on a dark box so it reads on any background."""
    (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, size, 1)
    x, y = org
    cv2.rectangle(img, (x - 1, y - th - 2), (x + tw + 1, y + base), (0, 0, 0), -1)
    cv2.putText(img, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, size, rgb, 1, cv2.LINE_AA)


def _axes(img: np.ndarray, result: DetectionResult, scale: float, size: float) -> None:
    """World x and y arrows (5 cm) near the bottom-left image corner, on the table plane."""
    cam = result.camera
    z = next((s.z_m for s in result.surfaces if s.name == TABLE), 0.0)
    origin = cam.pixel_to_plane(40.0, cam.height - 40.0, z)
    if not np.all(np.isfinite(origin)):
        return
    for axis, name in ((0, "x"), (1, "y")):
        tip = origin.copy()
        tip[axis] += 0.05
        (a, b), _ = cam.world_to_pixel(np.stack([origin, tip]))
        pa, pb = tuple(_poly(a, scale).ravel()), tuple(_poly(b, scale).ravel())
        cv2.arrowedLine(img, pa, pb, _TEXT_RGB, 1, cv2.LINE_AA, tipLength=0.2)
        _label(img, name, (pb[0] + 3, pb[1] + 3), _TEXT_RGB, size)


def draw_overlay(rgb: np.ndarray, result: DetectionResult, *, scale: float = 2.0) -> np.ndarray:
    """The image with surfaces, blob outlines, centroids and labels drawn on it.

    Surfaces: the table's outline in yellow, each plate's outline in cyan, its fitted disc
    dotted, its centre as an x and its name below it. Blobs: outline in magenta, a cross at
    the centroid and ``#i`` next to it (the index in ``result.blobs``). A line at the top
    gives the blob count and timing; arrows at the bottom left show world x and y.

    Args:
        rgb: (H, W, 3) uint8 camera image.
        result: The detector's output for that image.
        scale: Up-sampling factor so thin outlines and labels stay readable.

    Returns:
        (round(H * scale), round(W * scale), 3) uint8 RGB.
    """
    base = np.ascontiguousarray(np.asarray(rgb)[..., :3])
    h, w = base.shape[:2]
    img = cv2.resize(base, (round(w * scale), round(h * scale)), interpolation=cv2.INTER_NEAREST)
    size = 0.35 * scale
    for surface in result.surfaces:
        colour = _TABLE_RGB if surface.name == TABLE else _PLATE_RGB
        cs, _ = cv2.findContours(surface.mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        polys = [_poly(c.reshape(-1, 2), scale) for c in cs if len(c) >= 3]
        cv2.polylines(img, polys, True, colour, 1, cv2.LINE_AA)
        if surface.center_xy_m is None or surface.radius_m is None:
            continue
        # The fitted disc (dotted), and the name under its centre.
        cx, cy = surface.center_xy_m
        t = np.linspace(0.0, 2.0 * np.pi, 96, endpoint=False)
        ring = np.column_stack(
            [
                cx + surface.radius_m * np.cos(t),
                cy + surface.radius_m * np.sin(t),
                np.full_like(t, surface.z_m),
            ]
        )
        uv, _ = result.camera.world_to_pixel(ring)
        for a, b in zip(uv[0::2], uv[1::2], strict=True):
            cv2.line(img, tuple(_poly(a, scale).ravel()), tuple(_poly(b, scale).ravel()), _PLATE_RGB, 1)
        (cu, cv_), _ = result.camera.world_to_pixel(np.array([cx, cy, surface.z_m]))
        c = tuple(_poly((cu, cv_), scale).ravel())
        cv2.drawMarker(img, c, _PLATE_RGB, cv2.MARKER_TILTED_CROSS, int(5 * scale), 1)
        _label(img, surface.name, (c[0] - int(10 * scale), c[1] + int(12 * scale)), _PLATE_RGB, size)
    for i, px in enumerate(result.blob_pixels):
        cv2.polylines(img, [_poly(px.contour_px, scale)], True, _BLOB_RGB, 1, cv2.LINE_AA)
        cu, cv_ = px.centroid_px
        c = (int(round((cu + 0.5) * scale - 0.5)), int(round((cv_ + 0.5) * scale - 0.5)))
        cv2.drawMarker(img, c, _BLOB_RGB, cv2.MARKER_CROSS, int(6 * scale), 1)
        _label(img, f"#{i}", (c[0] + int(4 * scale), c[1] - int(4 * scale)), _BLOB_RGB, size)
    _axes(img, result, scale, size)
    n_plates = sum(1 for s in result.surfaces if s.name != TABLE)
    head = f"{len(result.blobs)} blob(s), {n_plates} plate(s), detect {1e3 * result.timing_s:.1f} ms"
    _label(img, head, (int(4 * scale), int(12 * scale)), _TEXT_RGB, size)
    return img


def save_overlay(path: Path | str, rgb: np.ndarray, result: DetectionResult, *, scale: float = 2.0) -> Path:
    """Write :func:`draw_overlay` to an image file (format from the suffix, e.g. ``.png``)."""
    path = Path(path)
    img = draw_overlay(rgb, result, scale=scale)
    if not cv2.imwrite(str(path), cv2.cvtColor(img, cv2.COLOR_RGB2BGR)):
        raise InvalidArgument(f"{path}: cannot write the overlay image")
    return path
