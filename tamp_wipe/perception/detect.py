"""Dirt detection in a top-down RGB-D image: surfaces from depth, dirt from colour.

Inputs are the image (RGB, metric depth, the camera's view and projection matrices) and,
optionally, the plate names with their nominal positions from the symbolic scene (only to
name the plates found, see :mod:`tamp_wipe.perception.surfaces`). Nothing else: the
detector never sees the scene's dirt, the segmentation image or where plates are.

Per surface (table top, each plate top):

1. its clean appearance is the median CIE Lab colour of its pixels (robust to dirt on up
   to half of it);
2. every pixel gets a colour distance to it: darkening in L* (brightening is ignored, so
   highlights are not dirt) combined with the a*, b* difference (quantised to 1/4 Lab
   unit, saturating at 63.75, so that the rest runs on uint8 images);
3. its texture level is the 99th percentile of the white top-hat of the distance image
   (the contrast of structures thinner than ``texture_open_px``: wood grain lines);
4. the threshold is ``max(min_contrast, noise_k * median distance, texture_k * texture)``:
   the guard ``min_contrast`` keeps a clean, flat surface free of detections, the other
   terms adapt it to noisy and textured surfaces. On a textured surface (texture at least
   ``texture_min``) seeds come from the opened distance image, so grain lines cannot seed
   a blob;
5. hysteresis: pixels above ``low_threshold_ratio`` of the threshold that are connected to
   a seed (and, on a textured surface, lie within ``texture_open_px`` of one), after a 3x3
   opening and closing, form the blobs (connected components);
6. each blob becomes a :class:`~tamp_wipe.core.DirtBlob`: centroid (its pixels' mean,
   mapped onto the surface's plane) and outline mapped with the camera model, area from its
   pixel count and the pixel footprint, thickness by inverting the blend law
   (:func:`_thickness`, :mod:`tamp_wipe.core.dirt_optics`; on a plain surface that of its
   thickest part, :data:`THICKNESS_QUANTILE`); a blob thinner than ``clean_thickness`` is
   clean, as the dirt map counts it, and is not reported.

Candidate pixels that are a scaled copy of the clean colour (a shadow) are dropped before
step 5 (:func:`_suppress_shadows`).

Limits (measured with ``eval/perception_benchmark.py`` and rendered patches): on plain
surfaces every patch from 0.05 thickness units (the dirt map's clean threshold) up is found
under the benchmark's white, coloured and shadowing lights, not under ``bright``, whose
light clips the clean surfaces to white; thickness reads within 10 % from 0.05 to 3 units
under white light (5 % under the default one), 15 to 20 % at 4 to 5 units. Light of a
colour the camera is not balanced for biases it, the more the thicker (``warm`` reads 3
units as 4.5 to 5.3, ``cool`` as 2.5), and dirt partly in a cast shadow reads thicker
(0.05 as 0.08, 3 as 3.4). On the wood-grain table the threshold has to clear the grain, so
only dirt from about 0.45 units up is found (a fresh patch is 1.0), its thickness within
about 20 %. Dirt hidden by the arm is not seen, and a partly hidden patch's centroid is
that of its visible part.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Mapping, Sequence
from typing import NamedTuple, Protocol

import cv2
import numpy as np

from tamp_wipe.core.dirt_optics import dirt_opacity, thickness_from_opacity
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import DirtBlob
from tamp_wipe.perception.camera import CameraModel
from tamp_wipe.perception.config import DetectorConfig
from tamp_wipe.perception.surfaces import Surface, find_surfaces

_KERNEL3 = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))

THICKNESS_QUANTILE = 0.9
"""On a plain surface a blob's thickness is this quantile of its pixels' estimates: its thickest
part, which the wiping must clear (a wiped patch is thinner in some places than in others).
On a textured one it is their median: there the clean colour varies from pixel to pixel
(wood grain), and so does each pixel's error (the 90th percentile read 1.0 units as 3.1)."""


@functools.lru_cache(maxsize=8)
def _ellipse(size_px: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size_px, size_px))


class CameraImageLike(Protocol):
    """What the detector reads from an image (``tamp_wipe.core.state.CameraImage`` has it).

    Read-only members, so that NamedTuple images (whose fields cannot be set) qualify.
    """

    @property
    def rgb(self) -> np.ndarray:
        """Colour image (H, W, 3) uint8."""
        ...

    @property
    def depth_m(self) -> np.ndarray:
        """Metric depth along the optical axis (H, W) [m]."""
        ...

    @property
    def view_matrix(self) -> Sequence[float]:
        """World-to-camera matrix, 16 floats column-major."""
        ...

    @property
    def projection_matrix(self) -> Sequence[float]:
        """Camera-to-clip matrix, 16 floats column-major."""
        ...

    @property
    def width(self) -> int:
        """W [px]."""
        ...

    @property
    def height(self) -> int:
        """H [px]."""
        ...


class BlobPixels(NamedTuple):
    """Image-space facts about one detected blob (for overlays and debugging).

    Attributes:
        surface: Surface the blob lies on.
        contour_px: Outline (N, 2) in pixel coordinates (u, v).
        centroid_px: Centroid (u, v) [px].
        n_pixels: Number of pixels.
        contrast: Median colour distance to the clean surface inside the blob [Lab units].
    """

    surface: str
    contour_px: np.ndarray
    centroid_px: tuple[float, float]
    n_pixels: int
    contrast: float


class SurfaceAppearance(NamedTuple):
    """The clean-surface model and threshold that one surface was judged with.

    Attributes:
        surface: Surface name.
        background_lab: Median (L*, a*, b*) of its pixels.
        noise: Median colour distance of its pixels to ``background_lab`` [Lab units].
        texture: 99th percentile of the contrast of thin structures (grain) [Lab units].
        threshold: Colour distance above which a pixel seeds a blob [Lab units].
    """

    surface: str
    background_lab: tuple[float, float, float]
    noise: float
    texture: float
    threshold: float


class DetectionResult(NamedTuple):
    """What the detector saw.

    Attributes:
        blobs: Detected dirt, ordered by surface then x, y.
        blob_pixels: Image-space data of each blob, same order as ``blobs``.
        surfaces: Surfaces found (table first, then plates by name).
        appearance: Per-surface clean model and threshold, same order as ``surfaces``.
        dirt_mask: (H, W) bool, pixels in a kept blob.
        timing_s: Wall time of the detection, surfaces included [s].
        camera: The camera model built from the image's matrices.
    """

    blobs: tuple[DirtBlob, ...]
    blob_pixels: tuple[BlobPixels, ...]
    surfaces: tuple[Surface, ...]
    appearance: tuple[SurfaceAppearance, ...]
    dirt_mask: np.ndarray
    timing_s: float
    camera: CameraModel


@functools.lru_cache(maxsize=8)
def _camera(view: tuple[float, ...], proj: tuple[float, ...], width: int, height: int) -> CameraModel:
    return CameraModel.from_matrices(view, proj, width, height)


def warm_up(image: CameraImageLike) -> None:
    """Pay one-off costs before timing: run the detector once on ``image`` and drop it.

    The first call in a process builds OpenCV's Lab tables and the camera's ray grid and
    loads lazily imported numpy code (about 0.1 to 0.2 s together).
    """
    detect_dirt(image)


def camera_of(image: CameraImageLike) -> CameraModel:
    """The camera model of an image (cached per set of matrices)."""
    view = tuple(float(x) for x in image.view_matrix)
    proj = tuple(float(x) for x in image.projection_matrix)
    return _camera(view, proj, int(image.width), int(image.height))


def _lab(rgb: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 Lab of an RGB uint8 image (OpenCV scaling: L* x 255/100, a*, b* + 128)."""
    return cv2.cvtColor(np.ascontiguousarray(rgb[..., :3]), cv2.COLOR_RGB2LAB)


def _to_lab(lab8: np.ndarray) -> np.ndarray:
    """Float CIE Lab (L* in [0, 100]) of OpenCV uint8 Lab values (..., 3)."""
    out = lab8.astype(np.float32)
    out[..., 0] *= np.float32(100.0 / 255.0)
    out[..., 1:] -= np.float32(128.0)
    return out


_DIST_SCALE = 4.0
"""Distance images are uint8 in units of 1 / _DIST_SCALE Lab units."""


@functools.lru_cache(maxsize=8)
def _square_lut(chroma_weight: float) -> np.ndarray:
    """(1, 256, 3) float32: squared Lab differences of uint8 Lab channel differences."""
    v = np.arange(256, dtype=np.float64)
    lut = np.empty((1, 256, 3), dtype=np.float32)
    lut[0, :, 0] = (v * 100.0 / 255.0) ** 2
    lut[0, :, 1] = lut[0, :, 2] = (chroma_weight * v) ** 2
    return lut


_ONES3 = np.ones((1, 3), dtype=np.float32)


def _distance8(lab8: np.ndarray, ref: np.ndarray, chroma_weight: float) -> np.ndarray:
    """Colour distance of each pixel to ``ref``, uint8 in 1/4 Lab units (saturating).

    The distance is ``sqrt(max(L_ref - L, 0)^2 + w^2 ((a - a_ref)^2 + (b - b_ref)^2))``.

    Args:
        lab8: (H, W, 3) OpenCV uint8 Lab.
        ref: Reference (L*, a*, b*) in CIE units.
        chroma_weight: Weight ``w`` of the a*, b* difference.
    """
    ref8 = (
        float(np.clip(round(float(ref[0]) * 255.0 / 100.0), 0, 255)),
        float(np.clip(round(float(ref[1]) + 128.0), 0, 255)),
        float(np.clip(round(float(ref[2]) + 128.0), 0, 255)),
        0.0,
    )
    # A 4-tuple is OpenCV's per-channel scalar (the stubs only know arrays).
    squares = cv2.LUT(cv2.absdiff(lab8, ref8), _square_lut(float(chroma_weight)))  # type: ignore[call-overload]
    squares[..., 0][lab8[..., 0] > ref8[0]] = 0.0  # brighter than the surface: not dirt
    total = cv2.transform(squares, _ONES3)
    return cv2.convertScaleAbs(cv2.sqrt(total), alpha=_DIST_SCALE)


def _quantile8(img8: np.ndarray, mask8: np.ndarray, q: float, channel: int = 0) -> float:
    """The ``q`` quantile (0..1) of one channel of a uint8 image under a mask (histogram)."""
    hist = cv2.calcHist([img8], [channel], mask8, [256], [0, 256]).ravel()
    total = hist.sum()
    if total <= 0:
        return 0.0
    return float(np.searchsorted(np.cumsum(hist), q * total))


def _bbox(mask: np.ndarray) -> tuple[slice, slice] | None:
    x, y, w, h = cv2.boundingRect(mask.astype(np.uint8))
    if w == 0 or h == 0:
        return None
    return slice(y, y + h), slice(x, x + w)


def _thickness(rgb: np.ndarray, ref_rgb: np.ndarray, cfg: DetectorConfig) -> np.ndarray:
    """Thickness per pixel from its colour, inverting the blend law.

    Dirt of opacity ``a`` over a surface of colour ``C``, under light that scales colours by
    ``k``, shows ``k ((1 - a) C + a D) = (1 - a) C' + (a k) D``: a combination of the clean
    surface as seen (``C' = k C``, ``ref_rgb``) and the dirt's colour ``D``
    (``cfg.dirt_rgb``, of which only the direction counts). The least-squares weights over
    the three channels give ``1 - a`` whatever ``k`` is, and :func:`thickness_from_opacity`
    gives the thickness (:mod:`tamp_wipe.core.dirt_optics`).

    Args:
        rgb: Pixel colours (N, 3), 0..255.
        ref_rgb: The clean surface's colour (3,), 0..255.
        cfg: Dirt colour, opacity scale, thickness cap.

    Returns:
        (N,) thickness [units], in [0, ``cfg.max_thickness``].
    """
    c = np.asarray(rgb, dtype=np.float64)[..., :3]
    ref = np.asarray(ref_rgb, dtype=np.float64)
    dirt = np.asarray(cfg.dirt_rgb, dtype=np.float64)
    cc, cd, dd = float(ref @ ref), float(ref @ dirt), float(dirt @ dirt)
    det = cc * dd - cd * cd
    if not det > 1e-9 * cc * dd:  # the surface has the dirt's hue: no way to tell them apart
        return np.zeros(c.shape[:-1])
    clean_weight = (dd * (c @ ref) - cd * (c @ dirt)) / det
    a_max = float(dirt_opacity(cfg.max_thickness, cfg.dirt_opacity_scale))
    a = np.clip(1.0 - clean_weight, 0.0, a_max)
    return thickness_from_opacity(a, cfg.dirt_opacity_scale)


def _suppress_shadows(
    rgb: np.ndarray, ref_rgb: np.ndarray, weak: np.ndarray, strong: np.ndarray, cfg: DetectorConfig
) -> None:
    """Clear candidate pixels that look like the clean surface in less light (in place).

    A shadow scales the surface colour, ``c = k C``; dirt blends it towards another colour,
    which moves ``c`` off the line through ``C``. A candidate is taken for shadow when ``k``
    is at least ``shadow_min_ratio`` and its change ``c - C`` points along ``-C``: its
    distance from the line ``|c - k C|`` is below ``shadow_max_sine`` of ``|c - C|``, or
    below ``shadow_max_residual`` of ``|C|`` (a change of about one grey level, whose
    direction quantisation blurs). Thin dirt darkens little but changes the hue as much as
    thick dirt, so the first test keeps it (a relative distance from the line alone took
    dirt below 0.06 units on a white plate for shadow). Dirt of the surface's own hue would
    be taken for shadow too.
    """
    vs, us = np.nonzero(weak)
    if len(vs) == 0:
        return
    c = rgb[vs, us, :3].astype(np.float64)
    ref = np.asarray(ref_rgb, dtype=np.float64)
    norm2 = max(float(ref @ ref), 1e-9)
    k = (c @ ref) / norm2
    off_line = np.sqrt(np.maximum((c * c).sum(axis=1) - k * k * norm2, 0.0))
    change = np.sqrt(((c - ref) ** 2).sum(axis=1))
    along = (off_line < cfg.shadow_max_sine * change) | (off_line < cfg.shadow_max_residual * np.sqrt(norm2))
    shadow = along & (k >= cfg.shadow_min_ratio) & (k < 1.0)
    weak[vs[shadow], us[shadow]] = 0
    strong[vs[shadow], us[shadow]] = 0


def _detect_on_surface(
    camera: CameraModel,
    rgb: np.ndarray,
    lab: np.ndarray,
    surface: Surface,
    cfg: DetectorConfig,
    dirt_mask: np.ndarray,
) -> tuple[list[DirtBlob], list[BlobPixels], SurfaceAppearance | None]:
    box = _bbox(surface.mask)
    if box is None:
        return [], [], None
    rows, cols = box
    mask: np.ndarray = surface.mask[rows, cols].astype(np.uint8)
    if cfg.edge_margin_px > 0:
        mask = np.asarray(cv2.erode(mask, _KERNEL3, iterations=cfg.edge_margin_px, borderValue=0))
    if int(np.count_nonzero(mask)) < 10:
        return [], [], None
    sub = lab[rows, cols]
    # Statistics on every second pixel in each direction (a quarter of them).
    mask2 = np.ascontiguousarray(mask[::2, ::2])
    sub2 = np.ascontiguousarray(sub[::2, ::2])
    ref8 = [_quantile8(sub2, mask2, 0.5, c) for c in range(3)]
    ref = _to_lab(np.array(ref8, dtype=np.float32))
    roi_rgb = rgb[rows, cols]
    rgb2 = np.ascontiguousarray(roi_rgb[::2, ::2, :3])
    ref_rgb = np.array([_quantile8(rgb2, mask2, 0.5, c) for c in range(3)])
    dist = _distance8(sub, ref, cfg.chroma_weight)
    noise = _quantile8(np.ascontiguousarray(dist[::2, ::2]), mask2, 0.5) / _DIST_SCALE
    k = cfg.texture_open_px
    if k > 1:
        opened = cv2.morphologyEx(dist, cv2.MORPH_OPEN, _ellipse(k))
        tophat = cv2.subtract(dist, opened)[::2, ::2]
        texture = _quantile8(np.ascontiguousarray(tophat), mask2, 0.99) / _DIST_SCALE
    else:
        opened, texture = dist, 0.0
    textured = texture >= cfg.texture_min
    threshold = max(cfg.min_contrast, cfg.noise_k * noise, cfg.texture_k * texture)
    look = SurfaceAppearance(
        surface.name, (float(ref[0]), float(ref[1]), float(ref[2])), noise, texture, threshold
    )
    high = min(255, int(np.floor(threshold * _DIST_SCALE)))
    low = min(high, int(np.floor(cfg.low_threshold_ratio * threshold * _DIST_SCALE)))
    # Seeds above the threshold (from the opened image on a textured surface, so grain
    # lines cannot seed); blobs extend over connected pixels above the low threshold.
    seeds_in = opened if textured else dist
    strong: np.ndarray = np.asarray(cv2.threshold(seeds_in, high, 1, cv2.THRESH_BINARY)[1])
    strong &= mask
    if not strong.any():
        return [], [], look
    weak: np.ndarray = np.asarray(cv2.threshold(dist, low, 1, cv2.THRESH_BINARY)[1])
    weak &= mask
    if textured:
        weak &= cv2.dilate(strong, _ellipse(k))
    if cfg.shadow_max_residual > 0.0:
        _suppress_shadows(rgb[rows, cols], ref_rgb, weak, strong, cfg)
        if not strong.any():
            return [], [], look
    weak = cv2.morphologyEx(weak, cv2.MORPH_OPEN, _KERNEL3)
    weak = cv2.morphologyEx(weak, cv2.MORPH_CLOSE, _KERNEL3) & mask
    n, labels, stats, cents = cv2.connectedComponentsWithStats(weak, connectivity=8)
    keep = np.unique(labels[(strong & weak).astype(bool)])
    keep = keep[keep > 0]
    u0, v0 = cols.start, rows.start
    # Centroid: the pixels' mean mapped onto the plane (exact for a camera looking straight
    # down, whose image is a scaled copy of the plane); area: count x pixel footprint there.
    cu, cv_ = cents[keep, 0] + u0, cents[keep, 1] + v0
    areas = stats[keep, cv2.CC_STAT_AREA] * camera.pixel_area_on_plane_m2(cu, cv_, surface.z_m)
    big = areas >= cfg.min_blob_area_m2
    keep, cu, cv_, areas = keep[big], cu[big], cv_[big], areas[big]
    if len(keep) == 0:
        return [], [], look
    outlines, extras, dirty = [], [], []
    quantile = 0.5 if textured else THICKNESS_QUANTILE
    for lbl in keep:
        x, y, w, h, count = (int(v) for v in stats[lbl])
        comp = labels[y : y + h, x : x + w] == lbl
        comp8 = comp.astype(np.uint8)
        core = cv2.erode(comp8, _KERNEL3).astype(bool)
        if core.sum() < 0.25 * count:
            core = comp
        patch = rgb[v0 + y : v0 + y + h, u0 + x : u0 + x + w][core]
        thickness = float(np.quantile(_thickness(patch, ref_rgb, cfg), quantile))
        dirty.append(thickness >= cfg.clean_thickness)
        if not dirty[-1]:  # as clean as the dirt map counts it
            continue
        cs, _ = cv2.findContours(comp8, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        contour = max(cs, key=cv2.contourArea)
        if cfg.polygon_tolerance_px > 0 and len(contour) > 4:
            contour = cv2.approxPolyDP(contour, cfg.polygon_tolerance_px, True)
        outlines.append(contour.reshape(-1, 2).astype(np.float64) + (u0 + x, v0 + y))
        contrast = float(np.median(dist[y : y + h, x : x + w][comp])) / _DIST_SCALE
        extras.append((thickness, contrast, count))
        dirt_mask[v0 + y : v0 + y + h, u0 + x : u0 + x + w] |= comp
    if not outlines:
        return [], [], look
    sel = np.asarray(dirty)
    cu, cv_, areas = cu[sel], cv_[sel], areas[sel]
    centres = camera.pixel_to_plane(cu, cv_, surface.z_m)
    all_px = np.concatenate(outlines)
    all_world = camera.pixel_to_plane(all_px[:, 0], all_px[:, 1], surface.z_m)[:, :2]
    splits = np.cumsum([len(o) for o in outlines])[:-1]
    blobs: list[DirtBlob] = []
    pixels: list[BlobPixels] = []
    for i, (world, outline) in enumerate(zip(np.split(all_world, splits), outlines, strict=True)):
        thickness, contrast, count = extras[i]
        polygon = tuple((float(px), float(py)) for px, py in world)
        blobs.append(
            DirtBlob(
                surface=surface.name,
                x_m=float(centres[i, 0]),
                y_m=float(centres[i, 1]),
                area_m2=float(areas[i]),
                polygon=polygon,
                thickness=thickness,
            )
        )
        pixels.append(BlobPixels(surface.name, outline, (float(cu[i]), float(cv_[i])), count, contrast))
    return blobs, pixels, look


def detect_dirt(
    image: CameraImageLike,
    *,
    plate_hints: Mapping[str, tuple[float, float]] | None = None,
    config: DetectorConfig | None = None,
) -> DetectionResult:
    """Find dirt on the table and plates in a top-down RGB-D image.

    Args:
        image: RGB (H, W, 3) uint8, metric depth (H, W) [m] and the camera's matrices.
        plate_hints: Plate name -> nominal centre (x, y) [m] from the symbolic scene, used
            only to name the plates found; None names them ``plate1``... in x order.
        config: Detector parameters (default ``DetectorConfig()``).

    Returns:
        The blobs, surfaces, per-surface thresholds, the dirt mask and the timing.

    Raises:
        InvalidArgument: Image arrays of the wrong shape or type.
    """
    t0 = time.perf_counter()
    cfg = config or DetectorConfig()
    rgb = np.asarray(image.rgb)
    depth = np.asarray(image.depth_m)
    h, w = int(image.height), int(image.width)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[:2] != (h, w) or rgb.shape[2] < 3:
        raise InvalidArgument(f"detect: rgb must be ({h}, {w}, 3) uint8, got {rgb.shape} {rgb.dtype}")
    if depth.shape != (h, w):
        raise InvalidArgument(f"detect: depth must be ({h}, {w}), got {depth.shape}")
    camera = camera_of(image)
    surfaces = find_surfaces(camera, depth, plate_hints=plate_hints, config=cfg)
    lab = _lab(rgb)
    dirt_mask = np.zeros((h, w), dtype=bool)
    found: list[tuple[DirtBlob, BlobPixels]] = []
    looks: list[SurfaceAppearance] = []
    for surface in surfaces:
        blobs, pixels, look = _detect_on_surface(camera, rgb, lab, surface, cfg, dirt_mask)
        found.extend(zip(blobs, pixels, strict=True))
        looks.append(look or SurfaceAppearance(surface.name, (np.nan,) * 3, np.nan, np.nan, np.nan))
    found.sort(key=lambda bp: (bp[0].surface != "table", bp[0].surface, bp[0].x_m, bp[0].y_m))
    return DetectionResult(
        blobs=tuple(b for b, _ in found),
        blob_pixels=tuple(p for _, p in found),
        surfaces=surfaces,
        appearance=tuple(looks),
        dirt_mask=dirt_mask,
        timing_s=time.perf_counter() - t0,
        camera=camera,
    )
