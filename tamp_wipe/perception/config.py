"""Detector configuration (one frozen dataclass; every field has a unit or a scale)."""

from __future__ import annotations

from dataclasses import dataclass

from tamp_wipe.core.dirt_optics import DEFAULT_OPACITY_SCALE
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.physics import CLEAN_THRESHOLD


@dataclass(frozen=True, slots=True)
class DetectorConfig:
    """Parameters of surface segmentation and dirt detection.

    Surfaces come from the depth image: the table top is the horizontal level nearest
    ``table_top_z_prior_m`` (searched within ``table_search_m``), plates are raised discs
    whose tops lie between ``plate_rise_min_m`` and ``plate_rise_max_m`` above it. These
    priors play the role of a calibration input, like the camera matrices; the detector
    never sees where plates or dirt are.

    Attributes:
        table_top_z_prior_m: Expected height of the table top [m].
        table_search_m: Half-width of the window searched for the table level [m].
        plate_rise_min_m: Lowest plate-top height above the table top [m].
        plate_rise_max_m: Highest plate-top height above the table top [m].
        level_tolerance_m: Pixels within this height of a level belong to it [m] (at least:
            the band widens with the depth noise, see ``level_noise_k``).
        depth_smooth_above_m: A height map whose noise (estimated from the image) exceeds
            this is median-filtered before surfaces are cut from it [m].
        level_noise_k: The band around a level is at least this many times the height
            noise left after filtering.
        min_plate_area_m2: Smallest visible plate area kept as a plate [m^2].
        min_plate_fill: Smallest visible fraction of a plate's fitted disc (lower values
            keep plates that something above hides more of).
        min_rim_points: Fewest outline pixels next to the table for a plate's circle fit.
        plate_fit_tolerance_m: Largest RMS distance of the rim from the fitted circle [m].
        plate_radius_m: Range of plausible plate radii (min, max) [m].
        plate_match_max_m: Largest distance between a found plate and the named plate
            position it is matched to [m].
        edge_margin_px: Surface masks are eroded by this many pixels before detection [px].
        min_contrast: Smallest colour distance (CIE Lab units) counted as dirt; a clean
            surface never reaches it, dirt of 0.05 units (the clean threshold) does under
            every lighting of the benchmark but the clipped ``bright`` one.
        min_contrast_floor: In an image of low contrast (L* range below
            ``reference_l_range``) ``min_contrast`` shrinks with the range, down to this
            [Lab units].
        reference_l_range: L* range (2nd to 98th percentile) of an image of ordinary
            contrast [L* units]; the simulator's frames span about 45.
        denoise_above_grey: Images whose pixel noise (estimated from the image) exceeds
            this are smoothed before differencing [grey levels].
        impulse_min: Images with more than this share of impulse pixels (salt and pepper)
            go through a 3x3 median first.
        edge_band_ratio: A ring of pixels along a surface's outline is edge band (not
            searched for dirt) while its colour distance (75th percentile over the ring)
            exceeds the surface's own by this fraction of the low hysteresis threshold.
        max_edge_band_px: Widest edge band [px] (0: none measured).
        blob_relative_floor: A blob's pixels fainter than this fraction of its peak colour
            distance are fringe (blur, JPEG ringing), not dirt (0: keep them).
        noise_k: The threshold is at least ``noise_k`` times the surface's median colour
            distance.
        texture_open_px: Structures thinner than this (wood grain lines) do not seed blobs
            on a textured surface: seeds come from the distance image opened with a disc of
            this diameter [px]; 1 switches texture handling off.
        texture_k: The threshold is at least ``texture_k`` times the surface's texture
            contrast (99th percentile of distance minus its opening).
        texture_min: A surface whose texture contrast reaches this is textured (seeds
            from the opened distance image) [Lab units].
        low_threshold_ratio: Hysteresis: pixels above this fraction of the threshold join a
            blob when connected to a pixel above the threshold.
        chroma_weight: Weight of the a*, b* difference against the darkening in L*.
        min_blob_area_m2: Blobs smaller than this are dropped [m^2].
        shadow_max_sine: Candidate pixels whose change from the clean colour ``C`` points
            along ``-C`` within this sine (a scaled copy of ``C``) are shadow, not dirt
            (:func:`~tamp_wipe.perception.detect._suppress_shadows`); thin dirt of the
            simulator's colour changes at about 0.1, shadows at 0.03.
        shadow_max_residual: ... or whose colour is within this relative distance of a scaled
            copy of ``C`` (changes of a grey level or so; 0 switches the shadow test off).
        shadow_min_ratio: ... and at least this bright relative to the clean surface.
        shadow_min_area_m2: ... and in a shadow-like region at least this large [m^2]: a
            small patch whose hue JPEG's chroma subsampling took (5 mm radius at quality 50)
            is a grey spot, a scaled copy of ``C`` too, but no cast shadow is that small.
        dirt_rgb: Colour of thick dirt, RGB (only its direction counts: the light's
            brightness cancels); calibrates the thickness estimate, like the camera
            matrices (the simulator's dirt is (0.30, 0.19, 0.09)).
        dirt_opacity_scale: Thickness at which dirt covers half of the surface colour
            (:mod:`tamp_wipe.core.dirt_optics`) [thickness units].
        thickness_smooth_px: A blob's pixel colours are averaged over squares of this side
            (inside the blob) before its thickness is read from them [px] (1: none).
        max_thickness: Thickness estimates are capped here [thickness units].
        clean_thickness: Blobs whose thickness estimate (on a plain surface, that of their
            thickest part) is below this are clean and not reported: the dirt map's clean
            threshold (:data:`~tamp_wipe.core.physics.CLEAN_THRESHOLD`, 0.05) less a margin
            for the estimate's error there, so that the camera calls clean what the dirt
            calls clean [thickness units]. In an image of reduced contrast (haze), whose
            thickness estimates read low, it shrinks with the contrast as the floor does:
            such dirt is reported rather than missed.
        polygon_tolerance_px: Douglas-Peucker tolerance for blob outlines [px].
    """

    table_top_z_prior_m: float = 0.145
    table_search_m: float = 0.03
    plate_rise_min_m: float = 0.003
    plate_rise_max_m: float = 0.03
    level_tolerance_m: float = 0.002
    depth_smooth_above_m: float = 0.0003
    level_noise_k: float = 3.5
    min_plate_area_m2: float = 0.004
    min_plate_fill: float = 0.15
    min_rim_points: int = 20
    plate_fit_tolerance_m: float = 0.002
    plate_radius_m: tuple[float, float] = (0.03, 0.3)
    plate_match_max_m: float = 0.12
    edge_margin_px: int = 1
    min_contrast: float = 2.5
    min_contrast_floor: float = 0.8
    reference_l_range: float = 30.0
    denoise_above_grey: float = 1.0
    impulse_min: float = 3e-5
    edge_band_ratio: float = 1.0
    max_edge_band_px: int = 6
    blob_relative_floor: float = 0.15
    noise_k: float = 4.0
    texture_open_px: int = 5
    texture_k: float = 1.3
    texture_min: float = 2.25
    low_threshold_ratio: float = 0.6
    chroma_weight: float = 1.0
    min_blob_area_m2: float = 1.5e-5
    shadow_max_sine: float = 0.05
    shadow_max_residual: float = 0.003
    shadow_min_ratio: float = 0.4
    shadow_min_area_m2: float = 6e-4
    dirt_rgb: tuple[float, float, float] = (0.30, 0.19, 0.09)
    dirt_opacity_scale: float = DEFAULT_OPACITY_SCALE
    thickness_smooth_px: int = 5
    max_thickness: float = 8.0
    clean_thickness: float = 0.8 * CLEAN_THRESHOLD
    polygon_tolerance_px: float = 0.7

    def __post_init__(self) -> None:
        """Validate the fields."""
        positive = (
            "table_search_m",
            "plate_rise_max_m",
            "level_tolerance_m",
            "min_plate_area_m2",
            "plate_match_max_m",
            "min_contrast",
            "noise_k",
            "min_blob_area_m2",
            "dirt_opacity_scale",
            "max_thickness",
        )
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise InvalidArgument(f"detector config: {name} must be positive")
        if not 0.0 <= self.plate_rise_min_m < self.plate_rise_max_m:
            raise InvalidArgument("detector config: need 0 <= plate_rise_min_m < plate_rise_max_m")
        if not 0.0 < self.low_threshold_ratio <= 1.0:
            raise InvalidArgument("detector config: low_threshold_ratio must be in (0, 1]")
        if not 0.0 < self.plate_radius_m[0] < self.plate_radius_m[1]:
            raise InvalidArgument("detector config: plate_radius_m must be 0 < min < max")
        if self.min_rim_points < 3 or not self.plate_fit_tolerance_m > 0.0:
            raise InvalidArgument("detector config: need min_rim_points >= 3, fit tolerance > 0")
        if not 0.0 <= self.min_plate_fill <= 1.0:
            raise InvalidArgument("detector config: min_plate_fill must be in [0, 1]")
        if self.edge_margin_px < 0:
            raise InvalidArgument("detector config: edge_margin_px must be >= 0")
        if self.texture_open_px < 1 or self.texture_k < 0.0 or self.texture_min < 0.0:
            raise InvalidArgument("detector config: texture_open_px >= 1, texture_k >= 0, texture_min >= 0")
        if not 0.0 <= self.clean_thickness < self.max_thickness:
            raise InvalidArgument("detector config: need 0 <= clean_thickness < max_thickness")
        rgb = self.dirt_rgb
        if len(rgb) != 3 or not all(0.0 <= float(c) for c in rgb) or not any(rgb):
            raise InvalidArgument(f"detector config: dirt_rgb must be three values >= 0, not all 0: {rgb!r}")
        if self.chroma_weight < 0.0 or self.polygon_tolerance_px < 0.0 or self.shadow_max_sine < 0.0:
            raise InvalidArgument("detector config: weights and tolerances must be >= 0")
        for name in ("level_noise_k", "min_contrast_floor", "reference_l_range"):
            if not getattr(self, name) > 0.0:
                raise InvalidArgument(f"detector config: {name} must be positive")
        for name in ("depth_smooth_above_m", "denoise_above_grey", "impulse_min", "edge_band_ratio"):
            if not getattr(self, name) >= 0.0:
                raise InvalidArgument(f"detector config: {name} must be >= 0")
        if self.max_edge_band_px < 0 or self.thickness_smooth_px < 1:
            raise InvalidArgument("detector config: need max_edge_band_px >= 0, thickness_smooth_px >= 1")
        if not 0.0 <= self.blob_relative_floor < 1.0:
            raise InvalidArgument("detector config: blob_relative_floor must be in [0, 1)")
