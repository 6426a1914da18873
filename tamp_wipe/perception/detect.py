"""Dirt detection in a top-down RGB-D image: surfaces from depth, dirt from colour.

Inputs are the image (RGB, metric depth, the camera's view and projection matrices) and,
optionally, the plate names with their nominal positions from the symbolic scene (only to
name the plates found, see :mod:`tamp_wipe.perception.surfaces`). Nothing else: the
detector never sees the scene's dirt, the segmentation image or where plates are.

First the frame's own noise is estimated (:mod:`tamp_wipe.perception.noise`): impulse
pixels (salt and pepper) go through a 3x3 median, white noise above a grey level (shot
and read noise) through a Gaussian sized to it; a clean frame passes untouched. The depth
image is filtered by the same rule and surfaces are cut from it with a band that grows
with its noise (:mod:`tamp_wipe.perception.surfaces`).

Per surface (table top, each plate top):

1. its clean appearance is the median CIE Lab colour of its pixels (robust to dirt on up
   to half of it);
2. every pixel gets a colour distance to it: darkening in L* (brightening is ignored, so
   highlights are not dirt) combined with the a*, b* difference, as a float image (no
   ceiling: noise can raise the threshold as far as it needs);
3. its texture level is the 99th percentile of the white top-hat of the distance image
   (the contrast of structures thinner than ``texture_open_px``: wood grain lines);
4. the threshold is ``max(floor, noise_k * median distance, texture_k * texture)``: the
   floor is ``min_contrast`` in a frame of ordinary contrast and shrinks with the frame's
   L* range in a low-contrast or hazy one (:func:`~tamp_wipe.perception.colour.contrast_scale`, never below
   ``min_contrast_floor``); the other terms adapt it to noisy and textured surfaces. On a
   textured surface (texture at least ``texture_min``) seeds come from the opened distance
   image, so grain lines cannot seed a blob;
5. the band along the surface's outline that its edge still colours (blur, JPEG ringing,
   a colour image a pixel off the depth image) is measured ring by ring and left out
   (:func:`~tamp_wipe.perception.colour.edge_band_px`), so rims and table borders do not become dirt;
6. hysteresis: pixels above ``low_threshold_ratio`` of the threshold that are connected to
   a seed (and, on a textured surface, lie within ``texture_open_px`` of one), after a 3x3
   opening and closing, form the blobs; each blob loses its pixels fainter than
   ``blob_relative_floor`` of its own peak (the fringes blur and JPEG leave, and the
   bridges they make between neighbouring patches,
   :func:`~tamp_wipe.perception.colour.cut_faint_fringes`), and the rest is labelled again;
7. each blob becomes a :class:`~tamp_wipe.core.DirtBlob`: centroid (its pixels' mean,
   mapped onto the surface's plane) and outline mapped with the camera model, area from its
   pixel count and the pixel footprint, thickness by inverting the blend law
   (:func:`_thickness`, :mod:`tamp_wipe.core.dirt_optics`) on colours averaged over
   ``thickness_smooth_px`` squares inside the blob (the frame without its blur filter, so
   small patches keep their colour); on a plain surface that of its thickest part
   (:data:`THICKNESS_QUANTILE`); a blob thinner than ``clean_thickness`` is clean, as the
   dirt map counts it, and is not reported (in a low-contrast frame, whose estimates read
   low, the limit shrinks with the contrast).

Candidate pixels that are a scaled copy of the clean colour (a shadow) are dropped before
step 6 (:func:`_suppress_shadows`).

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

Through a camera (``tamp_wipe.sim.sensor``; ``tamp-wipe eval perception --robustness 24``,
seeds 7 and 31: 24 scenes with plates each): every effect of the table (read and shot noise
up to 8 grey levels and 1000 e-, 0.5 % impulse pixels, defocus up to 2 px, motion blur up to
9 px, JPEG from quality 50, contrast 50 % and 20 % in linear light, haze up to 0.6,
brightness x0.5 to x1.3, white balance, 6 bit, depth noise up to 3 mm at the table, both
presets) keeps recall and precision at 98 % or more, the median centroid error below
0.6 mm and every plate. 0.05 units stay visible (0.03 stays clean) under the
``realsense-like`` preset and up to about 6 grey levels of noise (at 8, one 0.03 patch in
eight reads dirty). JPEG's chroma subsampling greys patches of 5 mm radius from quality 70
down (a grey spot passes the shadow test's colour rule; only its size keeps it dirt); a
3 px defocus reads small patches thin. Reduced contrast and haze shift every colour towards
grey, so thickness reads low (haze 0.3: fresh dirt about 0.35; contrast 0.2: about 0.05)
and the floor for thin dirt rises (0.08 units at haze 0.3). The ``webcam-like`` preset
(exposure and white balance off, JPEG) reads thickness about 40 % low, and on the
wood-grain table it breaks patches into fragments (precision 30 to 60 %).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple, Protocol

import cv2
import numpy as np

from tamp_wipe.core.dirt_optics import dirt_opacity, thickness_from_opacity
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import DirtBlob
from tamp_wipe.perception.camera import CameraModel
from tamp_wipe.perception.colour import (
    STAT_SCALE,
    contrast_scale,
    cut_faint_fringes,
    edge_band_px,
    ellipse,
    local_mean,
    quantile8,
    rgb_to_lab8,
    surface_statistics,
)
from tamp_wipe.perception.config import DetectorConfig
from tamp_wipe.perception.noise import ImageNoise, denoise
from tamp_wipe.perception.surfaces import DepthNoise, Surface, find_surfaces_with_noise

_KERNEL3 = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))

THICKNESS_QUANTILE = 0.9
"""On a plain surface a blob's thickness is this quantile of its pixels' estimates: its thickest
part, which the wiping must clear (a wiped patch is thinner in some places than in others).
On a textured one it is their median: there the clean colour varies from pixel to pixel
(wood grain), and so does each pixel's error (the 90th percentile read 1.0 units as 3.1)."""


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
        margin_px: How far in from the surface's outline dirt was looked for [px] (the
            edge band its own outline colours included,
            :func:`~tamp_wipe.perception.colour.edge_band_px`).
    """

    surface: str
    background_lab: tuple[float, float, float]
    noise: float
    texture: float
    threshold: float
    margin_px: int = 0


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
        image_noise: The colour image's noise as estimated, and the filters it took.
        depth_noise: The depth image's noise as estimated, and the band it gave surfaces.
    """

    blobs: tuple[DirtBlob, ...]
    blob_pixels: tuple[BlobPixels, ...]
    surfaces: tuple[Surface, ...]
    appearance: tuple[SurfaceAppearance, ...]
    dirt_mask: np.ndarray
    timing_s: float
    camera: CameraModel
    image_noise: ImageNoise
    depth_noise: DepthNoise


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
    rgb: np.ndarray, ref_rgb: np.ndarray, weak: np.ndarray, strong: np.ndarray, cfg: DetectorConfig,
    max_sine: float, min_area_px: float = 0.0,
) -> None:
    """Clear candidate pixels that look like the clean surface in less light (in place).

    A shadow scales the surface colour, ``c = k C``; dirt blends it towards another colour,
    which moves ``c`` off the line through ``C``. A candidate is taken for shadow when ``k``
    is at least ``shadow_min_ratio`` and its change ``c - C`` points along ``-C``: its
    distance from the line ``|c - k C|`` is below ``max_sine`` of ``|c - C|``, or
    below ``shadow_max_residual`` of ``|C|`` (a change of about one grey level, whose
    direction quantisation blurs). Thin dirt darkens little but changes the hue as much as
    thick dirt, so the first test keeps it (a relative distance from the line alone took
    dirt below 0.06 units on a white plate for shadow). Dirt of the surface's own hue would
    be taken for shadow too. ``max_sine`` is ``shadow_max_sine`` times the frame's contrast
    (:func:`~tamp_wipe.perception.colour.contrast_scale`): reduced contrast and haze pull
    every colour towards grey, which turns dirt's change towards ``-C`` as well (a fresh
    patch on the grey table: sine 0.13 in a clean frame, 0.05 at a linear-light contrast of
    0.2, whose frame scale is 0.29). Shadow-like regions (8-connected) of fewer than
    ``min_area_px`` pixels stay candidates (``shadow_min_area_m2``).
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
    along = (off_line < max_sine * change) | (off_line < cfg.shadow_max_residual * np.sqrt(norm2))
    shadow = along & (k >= cfg.shadow_min_ratio) & (k < 1.0)
    if min_area_px > 0.0 and shadow.any():
        region = np.zeros_like(weak)
        region[vs[shadow], us[shadow]] = 1
        _, labels, stats, _ = cv2.connectedComponentsWithStats(region, connectivity=8)
        labels = np.asarray(labels, dtype=np.intp)
        small = stats[:, cv2.CC_STAT_AREA] < min_area_px
        shadow &= ~small[labels[vs, us]]
    weak[vs[shadow], us[shadow]] = 0
    strong[vs[shadow], us[shadow]] = 0


def _detect_on_surface(
    camera: CameraModel,
    rgb: np.ndarray,
    rgb_sharp: np.ndarray,
    lab: np.ndarray,
    lab_sharp: Callable[[], np.ndarray] | None,
    surface: Surface,
    cfg: DetectorConfig,
    dirt_mask: np.ndarray,
    floor: float,
    margin_px: int,
    clean_below: float,
    contrast: float,
) -> tuple[list[DirtBlob], list[BlobPixels], SurfaceAppearance | None]:
    box = _bbox(surface.mask)
    if box is None:
        return [], [], None
    rows, cols = box
    mask: np.ndarray = surface.mask[rows, cols].astype(np.uint8)
    if margin_px > 0:
        mask = np.asarray(cv2.erode(mask, _KERNEL3, iterations=margin_px, borderValue=0))
    if int(np.count_nonzero(mask)) < 10:
        return [], [], None
    # Statistics on every second pixel in each direction (a quarter of them).
    mask2 = np.ascontiguousarray(mask[::2, ::2])
    roi_rgb = rgb_sharp[rows, cols]
    rgb2 = np.ascontiguousarray(roi_rgb[::2, ::2, :3])
    ref_rgb = np.array([quantile8(rgb2, mask2, 0.5, c) for c in range(3)])
    look_at = surface_statistics(lab[rows, cols], mask2, cfg)
    # The shadow test judges a pixel's colour direction, which the noise left after the
    # filters still turns: in a filtered frame it sees 5x5 means.
    shade_rgb = rgb[rows, cols] if rgb is rgb_sharp else cv2.blur(rgb[rows, cols], (5, 5))
    if look_at.texture >= cfg.texture_min and lab_sharp is not None:
        # Wood grain: the blur filter would widen its lines past the opening that keeps them
        # from seeding; judge a textured surface on the frame without it.
        look_at = surface_statistics(lab_sharp()[rows, cols], mask2, cfg)
        shade_rgb = roi_rgb
    ref, dist, dist8h, opened8, noise, texture = look_at
    textured = texture >= cfg.texture_min
    threshold = max(floor, cfg.noise_k * noise, cfg.texture_k * texture)
    level = quantile8(dist8h, mask2, 0.75) / STAT_SCALE
    level += cfg.low_threshold_ratio * threshold * cfg.edge_band_ratio
    band = edge_band_px(mask, dist, level, cfg)
    if band > 0:
        mask = np.asarray(cv2.erode(mask, _KERNEL3, iterations=band, borderValue=0))
    ref_lab = (float(ref[0]), float(ref[1]), float(ref[2]))
    look = SurfaceAppearance(surface.name, ref_lab, noise, texture, threshold, margin_px + band)
    high = threshold
    low = cfg.low_threshold_ratio * threshold
    # Seeds above the threshold (from the opened image on a textured surface, so grain
    # lines cannot seed); blobs extend over connected pixels above the low threshold.
    if textured:
        strong: np.ndarray = (opened8 > high * STAT_SCALE).view(np.uint8)
    else:
        strong = (dist > high).view(np.uint8)
    strong &= mask
    if not strong.any():
        return [], [], look
    weak: np.ndarray = (dist > low).view(np.uint8)
    weak &= mask
    if textured:
        weak &= cv2.dilate(strong, ellipse(cfg.texture_open_px))
    if cfg.shadow_max_residual > 0.0:
        v_mid, u_mid = (rows.start + rows.stop) / 2.0, (cols.start + cols.stop) / 2.0
        px_m2 = float(camera.pixel_area_on_plane_m2(u_mid, v_mid, surface.z_m))
        _suppress_shadows(shade_rgb, ref_rgb, weak, strong, cfg, cfg.shadow_max_sine * contrast,
                          cfg.shadow_min_area_m2 / px_m2)
        if not strong.any():
            return [], [], look
    weak = cv2.morphologyEx(weak, cv2.MORPH_OPEN, _KERNEL3)
    weak = cv2.morphologyEx(weak, cv2.MORPH_CLOSE, _KERNEL3) & mask
    if cfg.blob_relative_floor > 0.0:
        weak = cut_faint_fringes(weak, strong, dist, cfg.blob_relative_floor)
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
        window = rgb_sharp[v0 + y : v0 + y + h, u0 + x : u0 + x + w]
        patch = local_mean(window, core, 1 if textured else cfg.thickness_smooth_px)
        thickness = float(np.quantile(_thickness(patch, ref_rgb, cfg), quantile))
        dirty.append(thickness >= clean_below)
        if not dirty[-1]:  # as clean as the dirt map counts it
            continue
        cs, _ = cv2.findContours(comp8, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        contour = max(cs, key=cv2.contourArea)
        if cfg.polygon_tolerance_px > 0 and len(contour) > 4:
            contour = cv2.approxPolyDP(contour, cfg.polygon_tolerance_px, True)
        outlines.append(contour.reshape(-1, 2).astype(np.float64) + (u0 + x, v0 + y))
        blob_contrast = float(np.median(dist[y : y + h, x : x + w][comp]))
        extras.append((thickness, blob_contrast, count))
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
        thickness, blob_contrast, count = extras[i]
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
        pixels.append(BlobPixels(surface.name, outline, (float(cu[i]), float(cv_[i])), count, blob_contrast))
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
    surfaces, depth_noise = find_surfaces_with_noise(camera, depth, plate_hints=plate_hints, config=cfg)
    cleaned = denoise(rgb, sigma_min_grey=cfg.denoise_above_grey, impulse_min=cfg.impulse_min)
    rgb, image_noise = cleaned.smooth, cleaned.noise
    lab = rgb_to_lab8(rgb)
    sharp_cache: list[np.ndarray] = []

    def sharp_lab() -> np.ndarray:
        if not sharp_cache:
            sharp_cache.append(rgb_to_lab8(cleaned.sharp))
        return sharp_cache[0]

    contrast = contrast_scale(lab, cfg)
    floor = max(cfg.min_contrast_floor, cfg.min_contrast * contrast)
    clean_below = cfg.clean_thickness * contrast
    margin = cfg.edge_margin_px + (1 if image_noise.filters else 0)  # the filters spread edges a pixel
    dirt_mask = np.zeros((h, w), dtype=bool)
    found: list[tuple[DirtBlob, BlobPixels]] = []
    looks: list[SurfaceAppearance] = []
    for surface in surfaces:
        blobs, pixels, look = _detect_on_surface(
            camera, rgb, cleaned.sharp, lab, None if cleaned.sharp is rgb else sharp_lab,
            surface, cfg, dirt_mask, floor, margin, clean_below, contrast,
        )
        found.extend(zip(blobs, pixels, strict=True))
        looks.append(look or SurfaceAppearance(surface.name, (np.nan,) * 3, np.nan, np.nan, np.nan, 0))
    found.sort(key=lambda bp: (bp[0].surface != "table", bp[0].surface, bp[0].x_m, bp[0].y_m))
    return DetectionResult(
        blobs=tuple(b for b, _ in found),
        blob_pixels=tuple(p for _, p in found),
        surfaces=surfaces,
        appearance=tuple(looks),
        dirt_mask=dirt_mask,
        timing_s=time.perf_counter() - t0,
        camera=camera,
        image_noise=image_noise,
        depth_noise=depth_noise,
    )
