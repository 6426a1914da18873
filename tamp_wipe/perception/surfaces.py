"""Find the table top and the plate tops in a depth image.

Every wipeable surface is a horizontal plane: the table top at a known-ish height and each
plate's top a few millimetres above it. The depth image is turned into a height map with
the camera model; the table is the dominant height level near its prior, plates are raised
levels whose connected pixels form discs. Plates are named by matching each found disc to
the nearest plate position of the symbolic scene (the problem file's ``(x plate1)``,
``(y plate1)``), which is what the planner calls them; that input only names plates, it
never places them. Found discs without a match are called ``unknown_plate1``, ... ; without
any names given, plates are ``plate1``, ``plate2``, ... in order of x, then y.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import cv2
import numpy as np

from tamp_wipe.core.scene import TABLE
from tamp_wipe.perception.camera import CameraModel
from tamp_wipe.perception.config import DetectorConfig

_BIN_M = 0.0005
_KERNEL5 = cv2.getStructuringElement(cv2.MORPH_RECT, (5, 5))
_KERNEL7 = cv2.getStructuringElement(cv2.MORPH_RECT, (7, 7))


class Surface(NamedTuple):
    """One horizontal surface found in the image.

    Attributes:
        name: ``"table"`` or a plate's name.
        z_m: Height of the surface plane in the world [m].
        mask: (H, W) bool, pixels that show this surface.
        center_xy_m: Plates: centre of the fitted disc (x, y) [m]; table: None.
        radius_m: Plates: radius of the fitted disc [m]; table: None.
    """

    name: str
    z_m: float
    mask: np.ndarray
    center_xy_m: tuple[float, float] | None
    radius_m: float | None


def _level(z: np.ndarray, lo: float, hi: float, tol: float, min_px: int) -> tuple[float, int] | None:
    """Most populated height of ``z`` in [lo, hi] and its pixel count within ``tol``.

    Returns None when fewer than ``min_px`` values lie in [lo, hi] at all.
    """
    sel = z[(z >= lo) & (z <= hi)]
    if sel.size < min_px:
        return None
    counts = np.bincount(((sel - lo) * (1.0 / _BIN_M)).astype(np.int32))
    peak = lo + (int(np.argmax(counts)) + 0.5) * _BIN_M
    near = sel[np.abs(sel - peak) <= tol]
    return (float(np.median(near)) if near.size else peak), int(near.size)


def _fit_circle(xy: np.ndarray) -> tuple[tuple[float, float], float, float]:
    """Least-squares (algebraic) circle through points (N, 2): centre, radius, RMS residual."""
    mean = xy.mean(axis=0)
    p = xy - mean
    a = np.column_stack([p, np.ones(len(p))])
    sol, *_ = np.linalg.lstsq(a, -(p * p).sum(axis=1), rcond=None)
    c = -0.5 * sol[:2]
    r = float(np.sqrt(max(c @ c - sol[2], 0.0)))
    rms = float(np.sqrt(np.mean((np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - r) ** 2)))
    return (float(c[0] + mean[0]), float(c[1] + mean[1])), r, rms


def _fit_plate(
    camera: CameraModel,
    comp: np.ndarray,
    offset_px: tuple[int, int],
    near_table: np.ndarray,
    z_m: float,
    cfg: DetectorConfig,
) -> tuple[tuple[float, float], float] | None:
    """Disc (centre (x, y) [m], radius [m]) of a raised component, or None if it is no disc.

    ``comp`` is a uint8 mask of a window whose top-left pixel is ``offset_px`` (u, v). The
    circle is fitted to the rim only: outline points next to table-level pixels. Where
    something higher hides part of the plate, that part of the outline borders the
    occluder, not the table, and is left out, so a partly hidden plate keeps its centre.
    """
    cs, _ = cv2.findContours(comp, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not cs:
        return None
    outline = np.concatenate([c.reshape(-1, 2) for c in cs]) + np.asarray(offset_px)
    rim = outline[near_table[outline[:, 1], outline[:, 0]] > 0]
    if len(rim) < cfg.min_rim_points:
        return None
    world = camera.pixel_to_plane(rim[:, 0].astype(np.float64), rim[:, 1].astype(np.float64), z_m)
    centre, r, rms = _fit_circle(world[:, :2])
    if rms > cfg.plate_fit_tolerance_m or not cfg.plate_radius_m[0] <= r <= cfg.plate_radius_m[1]:
        return None
    return centre, r


def _name_plates(
    found: list[tuple[float, float]], hints: Mapping[str, tuple[float, float]] | None, max_m: float
) -> list[str]:
    """Names for found plate centres: nearest named position first (greedy), gated."""
    if hints is None:
        order = sorted(range(len(found)), key=lambda i: (found[i][0], found[i][1]))
        names = [""] * len(found)
        for rank, i in enumerate(order):
            names[i] = f"plate{rank + 1}"
        return names
    pairs = sorted(
        (float(np.hypot(fx - hx, fy - hy)), i, name)
        for i, (fx, fy) in enumerate(found)
        for name, (hx, hy) in hints.items()
    )
    names_of: dict[int, str] = {}
    used: set[str] = set()
    for dist, i, name in pairs:
        if dist > max_m or i in names_of or name in used:
            continue
        names_of[i] = name
        used.add(name)
    unknown = 0
    out = []
    for i in range(len(found)):
        if i not in names_of:
            unknown += 1
            names_of[i] = f"unknown_plate{unknown}"
        out.append(names_of[i])
    return out


def find_surfaces(
    camera: CameraModel,
    depth_m: np.ndarray,
    *,
    plate_hints: Mapping[str, tuple[float, float]] | None = None,
    config: DetectorConfig | None = None,
) -> tuple[Surface, ...]:
    """Segment the table top and the plate tops from a depth image.

    Args:
        camera: The camera that took the image.
        depth_m: (H, W) optical-axis depth [m].
        plate_hints: Plate name -> nominal centre (x, y) [m] from the symbolic scene, used
            only to name the plates found (module docstring); None names them in x order.
        config: Detector parameters (default ``DetectorConfig()``).

    Returns:
        The table first (omitted when no table level is visible), then the plates.
    """
    cfg = config or DetectorConfig()
    z = camera.depth_to_height(depth_m)
    zh = np.ascontiguousarray(z[::2, ::2])  # levels and plate candidates at half resolution
    px_area = float(
        camera.pixel_area_on_plane_m2(camera.width / 2.0, camera.height / 2.0, cfg.table_top_z_prior_m)
    )
    min_px = max(20, int(cfg.min_plate_area_m2 / max(px_area, 1e-12) * 0.25))
    min_px_h = max(5, min_px // 4)
    prior = cfg.table_top_z_prior_m
    tol = cfg.level_tolerance_m
    table_level = _level(zh, prior - cfg.table_search_m, prior + cfg.table_search_m, tol, min_px_h)
    if table_level is None or table_level[1] < min_px_h:
        return ()
    z_table = table_level[0]
    at_table = (np.abs(z - z_table) <= tol).astype(np.uint8)
    near_table = cv2.dilate(at_table, _KERNEL7)
    raised = np.zeros(z.shape, dtype=np.uint8)
    lo, hi = z_table + cfg.plate_rise_min_m, z_table + cfg.plate_rise_max_m
    found: list[tuple[tuple[slice, slice], np.ndarray, float, tuple[float, float], float]] = []
    remaining = zh.copy()
    h, w = z.shape
    for _ in range(16):  # one horizontal level per round, most populated first
        level = _level(remaining, lo, hi, tol, min_px_h)
        if level is None:
            break
        z_level, count = level
        at_level = np.abs(remaining - z_level) <= tol
        remaining[at_level] = np.nan
        if count < min_px_h:  # a sloped surface crossing the band, not a plane
            continue
        n, labels, stats, _ = cv2.connectedComponentsWithStats(at_level.astype(np.uint8), connectivity=8)
        for k in range(1, n):
            if stats[k, cv2.CC_STAT_AREA] < min_px_h:
                continue
            # Back to full resolution inside the component's box (two pixels of margin).
            xh, yh, wh, hh = (int(v) for v in stats[k, :4])
            r0, r1 = max(0, 2 * yh - 2), min(h, 2 * (yh + hh) + 2)
            c0, c1 = max(0, 2 * xh - 2), min(w, 2 * (xh + wh) + 2)
            coarse = np.zeros((r1 - r0, c1 - c0), dtype=np.uint8)
            rows_h = slice(2 * yh - r0, 2 * (yh + hh - 1) - r0 + 1, 2)
            cols_h = slice(2 * xh - c0, 2 * (xh + wh - 1) - c0 + 1, 2)
            coarse[rows_h, cols_h] = labels[yh : yh + hh, xh : xh + wh] == k
            box: np.ndarray = cv2.dilate(coarse, _KERNEL5)
            box &= (np.abs(z[r0:r1, c0:c1] - z_level) <= tol).astype(np.uint8)
            fit = _fit_plate(camera, box, (c0, r0), near_table, z_level, cfg)
            if fit is None:
                continue
            (cx, cy), r = fit
            px_here = camera.pixel_area_on_plane_m2(c0 + 0.5 * (c1 - c0), r0 + 0.5 * (r1 - r0), z_level)
            area = int(np.count_nonzero(box)) * float(px_here)
            if area < cfg.min_plate_area_m2 or area < cfg.min_plate_fill * np.pi * r * r:
                continue
            found.append(((slice(r0, r1), slice(c0, c1)), box, z_level, (float(cx), float(cy)), float(r)))
            raised[r0:r1, c0:c1] |= box
    table_mask = (at_table & ~raised).astype(bool)
    surfaces = [Surface(TABLE, z_table, table_mask, None, None)]
    names = _name_plates([f[3] for f in found], plate_hints, cfg.plate_match_max_m)
    for name, (box_slices, box, z_level, centre, r) in sorted(
        zip(names, found, strict=True), key=lambda t: t[0]
    ):
        mask = np.zeros((h, w), dtype=bool)
        mask[box_slices] = box.astype(bool)
        surfaces.append(Surface(name, z_level, mask, centre, r))
    return tuple(surfaces)
