"""The flat sponge's footprint on a surface: strokes, where its centre may go, what a stroke sweeps.

The geometry under the footprint reach test (:mod:`tamp_wipe.motion.footprint`) and the wipe
operators' strokes: a :class:`Stroke` of the sponge, line spans of the surface the centre
may use (inside the table's edge or a plate's rim), the plates the footprint keeps clear of
on the table, and which cells of a patch a set of strokes sweeps, gives a whole pass, and
how far it slides over each (Preston's law removes in proportion to that slide).

A cell is swept when the footprint slides over it for at least :data:`MIN_SLIDE_M`; it gets
a whole pass when it goes all the way through the footprint during one stroke, over a chord
at least the sponge's shorter side long (one pass of the dirt model's calibration,
:meth:`tamp_wipe.core.scene.DirtModel.preston_k`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.scene import TABLE, DirtPatch, Scene, Sponge


class Stroke(NamedTuple):
    """A straight move of the sponge.

    Attributes:
        start_xy: Start (2,) [m].
        end_xy: End (2,) [m].
        contact: True when pressing, False for a lifted transit.
        heading_rad: Heading of the sponge's x axis at the end of the stroke [rad]; a
            stroke whose start heading differs (a transit) turns the sponge on the way.
    """

    start_xy: np.ndarray
    end_xy: np.ndarray
    contact: bool
    heading_rad: float = math.pi

    @property
    def length_m(self) -> float:
        """Length [m]."""
        return float(np.linalg.norm(self.end_xy - self.start_xy))


LineSpan = Callable[[np.ndarray, np.ndarray], tuple[float, float]]
"""``span(point, unit_direction) -> (t_lo, t_hi)``: the stretch ``point + t u`` of a line that
the sponge centre may use on the surface (``t_lo > t_hi`` when the line misses it) [m]."""


SAMPLE_STEP_M = 0.002
"""Spacing of the checks along a stroke (footprint clearance, reach) [m]."""


PLATE_RIM_MARGIN_M = 0.015
"""The sponge centre stays this far inside a plate's rim [m]."""


TABLE_EDGE_MARGIN_M = 0.015
"""The sponge centre stays this far inside the table's edge (most of the footprint on it) [m]."""


MIN_OBSTACLE_CLEARANCE_M = 0.005
"""Smallest gap between the sponge footprint and a plate in contact [m]: a dirt stroke no
heading keeps a wider gap clear may come this close (dirt beside a plate rim is then still
covered), and anything closer is lifted over (the reach test counts it out)."""


Disk = tuple[np.ndarray, float]
"""An obstacle on the surface: centre (2,) and radius [m]."""


CELL_RINGS = 6
"""Rings of sample cells in a patch (1 + 3 K (K + 1) cells, 127 for K = 6)."""


def footprint_gaps_m(
    centres_xy: np.ndarray, heading_rad: np.ndarray | float, half_size_m: np.ndarray, disk: Disk
) -> np.ndarray:
    """Distances between sponge footprints and a disk; negative where they overlap [m].

    The footprints are rectangles of half sides ``half_size_m`` at centres (N, 2) and
    headings (N,) or one for all.
    """
    xy = np.atleast_2d(np.asarray(centres_xy, dtype=float))
    h = np.asarray(heading_rad, dtype=float)
    c, s = np.cos(h), np.sin(h)
    dx, dy = disk[0][0] - xy[:, 0], disk[0][1] - xy[:, 1]
    ox = np.maximum(np.abs(c * dx + s * dy) - half_size_m[0], 0.0)
    oy = np.maximum(np.abs(-s * dx + c * dy) - half_size_m[1], 0.0)
    return np.hypot(ox, oy) - disk[1]


def footprint_gap_m(centre_xy: np.ndarray, heading_rad: float, half_size_m: np.ndarray, disk: Disk) -> float:
    """:func:`footprint_gaps_m` of one footprint [m]."""
    return float(footprint_gaps_m(centre_xy, heading_rad, half_size_m, disk)[0])


Blocked = Callable[[np.ndarray, "np.ndarray | float"], np.ndarray]
"""``blocked(centres (N, 2), headings (N,) or one) -> (N,) bool``: footprints that may not press
there (too near an obstacle)."""


def blocked_by(disks: Sequence[Disk], half_size_m: np.ndarray, clearance_m: float) -> Blocked:
    """The :data:`Blocked` test: footprints (half sides ``half_size_m``) within ``clearance_m`` of a disk."""

    def blocked(centres_xy: np.ndarray, heading_rad: np.ndarray | float) -> np.ndarray:
        xy = np.atleast_2d(np.asarray(centres_xy, dtype=float))
        out = np.zeros(len(xy), dtype=bool)
        for d in disks:
            out |= footprint_gaps_m(xy, heading_rad, half_size_m, d) < clearance_m
        return out

    return blocked


def surface_obstacles(scene: Scene, surface: str) -> list[Disk]:
    """What the sponge footprint keeps clear of on a surface: the plates, on the table."""
    return [(np.array([p.x_m, p.y_m]), p.radius_m) for p in scene.plates] if surface == TABLE else []


def obstacle_check(
    scene: Scene, surface: str, clearance_m: float = MIN_OBSTACLE_CLEARANCE_M
) -> Blocked | None:
    """The :data:`Blocked` test of the sponge's footprint nearer than ``clearance_m`` to a plate.

    None on a surface without obstacles (a plate's own top).
    """
    disks = surface_obstacles(scene, surface)
    if not disks:
        return None
    return blocked_by(disks, 0.5 * np.array(scene.sponge.size_m[:2]), clearance_m)


def tangential_heading(x_m: float, y_m: float, previous_rad: float) -> float:
    """Sponge heading across the line from the robot base to (x, y), nearest ``previous_rad``.

    A stroke across the radial line keeps both its ends at least as far from the base as
    its middle and closer to it than a radial stroke would: it stays inside the arm's
    reach, which is an annulus around the base. The footprint is symmetric under a half
    turn, so of ``h`` and ``h + pi`` the one nearer the previous heading is taken.
    """
    h = math.atan2(y_m, x_m) + 0.5 * math.pi
    return h + math.pi * round((previous_rad - h) / math.pi)


def stroke_samples(
    s: Stroke, h0: float, step_m: float = SAMPLE_STEP_M
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Parameters (0..1), points (N, 2) and headings along a stroke (turning from ``h0``)."""
    n = max(2, int(math.ceil(s.length_m / step_m)) + 1)
    t = np.linspace(0.0, 1.0, n)
    pts = s.start_xy + t[:, None] * (s.end_xy - s.start_xy)
    return t, pts, h0 + t * (s.heading_rad - h0)


def disk_span(centre_xy: np.ndarray, radius_m: float) -> LineSpan:
    """The :data:`LineSpan` of a disk (centre, radius) [m]."""
    o = np.asarray(centre_xy, dtype=float)

    def span(p: np.ndarray, u: np.ndarray) -> tuple[float, float]:
        w = p - o
        b = float(u @ w)
        disc = b * b - float(w @ w) + radius_m * radius_m
        if disc < 0.0:
            return 1.0, -1.0
        r = math.sqrt(disc)
        return -b - r, -b + r

    return span


def rectangle_span(lo_xy: np.ndarray, hi_xy: np.ndarray) -> LineSpan:
    """The :data:`LineSpan` of the axis-aligned rectangle [lo, hi] [m]."""
    lo_a, hi_a = np.asarray(lo_xy, dtype=float), np.asarray(hi_xy, dtype=float)

    def span(p: np.ndarray, u: np.ndarray) -> tuple[float, float]:
        t_lo, t_hi = -math.inf, math.inf
        for k in range(2):
            if abs(u[k]) < 1e-12:
                if not lo_a[k] <= p[k] <= hi_a[k]:
                    return 1.0, -1.0
                continue
            a, b = (lo_a[k] - p[k]) / u[k], (hi_a[k] - p[k]) / u[k]
            t_lo, t_hi = max(t_lo, min(a, b)), min(t_hi, max(a, b))
        return t_lo, t_hi

    return span


def surface_bounds(scene: Scene, surface: str) -> tuple[str, np.ndarray, np.ndarray | float]:
    """Where the sponge centre may go on a surface, inside its edge margin.

    Returns:
        ``("rectangle", lo (2,), hi (2,))`` for the table, ``("disk", centre (2,), radius)``
        for a plate [m].
    """
    if surface == TABLE:
        t = scene.table
        half = np.array(t.size_m[:2]) / 2 - TABLE_EDGE_MARGIN_M
        c = np.array(t.center_m[:2])
        return "rectangle", c - half, c + half
    p = scene.plate(surface)
    return "disk", np.array([p.x_m, p.y_m]), p.radius_m - PLATE_RIM_MARGIN_M


def surface_span(scene: Scene, surface: str) -> LineSpan:
    """The :data:`LineSpan` of :func:`surface_bounds`."""
    kind, a, b = surface_bounds(scene, surface)
    return rectangle_span(a, np.asarray(b)) if kind == "rectangle" else disk_span(a, float(b))


def patch_cells(patch: DirtPatch, rings: int = CELL_RINGS) -> np.ndarray:
    """Sample cells of a patch (M, 2): its centre and ``rings`` rings out to its edge, evenly spread [m]."""
    pts = [np.array([patch.x_m, patch.y_m])]
    for k in range(1, rings + 1):
        rho = patch.radius_m * k / rings
        a = np.arange(6 * k) * (2 * math.pi / (6 * k)) + (0.5 * math.pi / (6 * k)) * (k % 2)
        pts.extend(np.column_stack((patch.x_m + rho * np.cos(a), patch.y_m + rho * np.sin(a))))
    return np.array(pts)


def _merged(strokes: Iterable[Stroke], start_heading_rad: float) -> list[Stroke]:
    """The contact strokes that keep their heading, consecutive collinear ones joined."""
    out: list[Stroke] = []
    h_prev = start_heading_rad
    joinable = False
    for s in strokes:
        steady = s.contact and abs(s.heading_rad - h_prev) < 1e-9 and s.length_m > 1e-9
        if steady and joinable and out:
            last = out[-1]
            u0 = (last.end_xy - last.start_xy) / last.length_m
            u1 = (s.end_xy - s.start_xy) / s.length_m
            if (np.allclose(last.end_xy, s.start_xy, atol=1e-9) and float(u0 @ u1) > 1 - 1e-9
                    and abs(u0[0] * u1[1] - u0[1] * u1[0]) < 1e-9):
                out[-1] = last._replace(end_xy=s.end_xy)
                h_prev = s.heading_rad
                continue
        if steady:
            out.append(s)
        joinable = steady
        h_prev = s.heading_rad
    return out


class Coverage(NamedTuple):
    """Which cells strokes cover.

    Attributes:
        swept: (M,) the footprint slides over the cell (at least :data:`MIN_SLIDE_M`).
        full: (M,) the cell passes all the way through the footprint during one stroke,
            over a chord at least the sponge's shorter side long (a whole pass of the
            dirt model's calibration).
        slide_m: (M,) how far the footprint slides over each cell, summed over the
            strokes (Preston's law removes in proportion to it) [m].
    """

    swept: np.ndarray
    full: np.ndarray
    slide_m: np.ndarray


MIN_SLIDE_M = 0.001
"""Slide under the footprint below which a cell does not count as swept [m]."""


def coverage(
    cells: np.ndarray, strokes: Iterable[Stroke], sponge: Sponge, start_heading_rad: float
) -> Coverage:
    """Which cells (M, 2) the contact strokes sweep, and which get a whole pass.

    Strokes that turn the sponge count for nothing; consecutive collinear strokes at one
    heading count as one.

    Args:
        cells: Points [m].
        strokes: The strokes in order.
        sponge: The sponge (its footprint).
        start_heading_rad: Heading before the first stroke [rad].
    """
    return _sweep(cells, _merged(strokes, start_heading_rad), sponge)


SWEEP_CHUNK = 200_000
"""Stroke-cell pairs evaluated at once by :func:`_sweep` (bounds its memory)."""


def _sweep(cells: np.ndarray, merged: Sequence[Stroke], sponge: Sponge) -> Coverage:
    """:func:`coverage` of strokes already merged (:func:`_merged`), all strokes at once.

    For each stroke, the stretch ``[t1, t2]`` of its length over which a cell lies under the
    footprint is the intersection of the slabs of the footprint's two axes (a cell beside a
    stroke parallel to an axis is never under it); arrays are (strokes, cells).
    """
    swept = np.zeros(len(cells), dtype=bool)
    full = np.zeros(len(cells), dtype=bool)
    slide = np.zeros(len(cells))
    if not merged or not len(cells):
        return Coverage(swept, full, slide)
    half = 0.5 * np.array(sponge.size_m[:2])
    chord_min = 2.0 * float(min(half)) - 1e-9
    step = max(1, SWEEP_CHUNK // len(cells))
    for i in range(0, len(merged), step):
        group = merged[i:i + step]
        a = np.array([s.start_xy for s in group], dtype=float)
        ab = np.array([s.end_xy for s in group], dtype=float) - a
        length = np.linalg.norm(ab, axis=1)
        u = ab / length[:, None]
        h = np.array([s.heading_rad for s in group])
        d = cells[None, :, :] - a[:, None, :]
        t1 = np.full(d.shape[:2], -np.inf)
        t2 = np.full(d.shape[:2], np.inf)
        for e, hw in zip((np.column_stack((np.cos(h), np.sin(h))),
                          np.column_stack((-np.sin(h), np.cos(h)))), half, strict=True):
            de = d[:, :, 0] * e[:, None, 0] + d[:, :, 1] * e[:, None, 1]
            ue = u[:, 0] * e[:, 0] + u[:, 1] * e[:, 1]
            par = (np.abs(ue) < 1e-12)[:, None]
            ue_safe = np.where(par[:, 0], 1.0, ue)[:, None]
            lo, hi = (de - hw) / ue_safe, (de + hw) / ue_safe
            inside = np.where(np.abs(de) <= hw + 1e-9, t1, np.inf)
            t1 = np.where(par, inside, np.maximum(t1, np.minimum(lo, hi)))
            t2 = np.where(par, t2, np.minimum(t2, np.maximum(lo, hi)))
        slid = np.maximum(np.minimum(t2, length[:, None]) - np.maximum(t1, 0.0), 0.0)
        slide += slid.sum(axis=0)
        swept |= (slid >= MIN_SLIDE_M).any(axis=0)
        full |= ((t2 - t1 >= chord_min) & (t1 >= -1e-9) & (t2 <= length[:, None] + 1e-9)).any(axis=0)
    return Coverage(swept, full, slide)


def _share(cov: Coverage, slide_needed_m: float | None) -> float:
    """The share of swept cells, or of those slid over at least ``slide_needed_m`` [0-1]."""
    hit = cov.swept if slide_needed_m is None else cov.swept & (cov.slide_m >= slide_needed_m - 1e-9)
    return float(np.mean(hit))


def covered_share(
    patch: DirtPatch, strokes: Sequence[Stroke], sponge: Sponge, start_heading_rad: float,
    slide_needed_m: float | None = None,
) -> float:
    """The share of a patch's cells the strokes sweep (:func:`coverage`) [0-1].

    With ``slide_needed_m`` only the cells the footprint slides over at least that far in
    all count (what the strokes wipe clean: :meth:`~tamp_wipe.core.scene.DirtModel.slide_to_clear_m`).
    """
    return _share(coverage(patch_cells(patch), strokes, sponge, start_heading_rad), slide_needed_m)


def covered_shares(
    patches: Sequence[DirtPatch], strokes: Sequence[Stroke], sponge: Sponge, start_heading_rad: float,
    slides_needed_m: Sequence[float] | None = None,
) -> tuple[float, ...]:
    """:func:`covered_share` of each patch (with its ``slides_needed_m``), in time near linear in the strokes.

    The strokes are merged once and each patch is swept only by those that pass within the
    footprint's half-diagonal of it: the same shares as :func:`covered_share` (the others
    sweep none of its cells), without the product of patches and strokes (1000 crumbs).
    """
    merged = _merged(strokes, start_heading_rad)
    if not merged:
        return tuple(0.0 for _ in patches)
    a = np.array([s.start_xy for s in merged])
    b = np.array([s.end_xy for s in merged])
    ab = b - a
    ab2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-24)
    reach = 0.5 * math.hypot(*sponge.size_m[:2]) + 1e-6  # a cell the footprint sweeps is this near the stroke
    out = []
    for k, p in enumerate(patches):
        need = None if slides_needed_m is None else slides_needed_m[k]
        c = np.array([p.x_m, p.y_m])
        t = np.clip(np.einsum("ij,ij->i", c - a, ab) / ab2, 0.0, 1.0)
        near = np.flatnonzero(np.linalg.norm(a + t[:, None] * ab - c, axis=1) <= p.radius_m + reach)
        chosen = [merged[j] for j in near]
        out.append(_share(_sweep(patch_cells(p), chosen, sponge), need) if chosen else 0.0)
    return tuple(out)


def true_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each maximal run of True in a boolean sequence, in order."""
    runs: list[tuple[int, int]] = []
    i, n = 0, len(mask)
    while i < n:
        if not mask[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and mask[j + 1]:
            j += 1
        runs.append((i, j))
        i = j + 1
    return runs


def line_coverage(
    cells: np.ndarray,
    stroke: Stroke,
    sponge: Sponge,
    blocked: Blocked | None = None,
) -> Coverage:
    """Which cells a stroke at one heading covers, pressing only where the footprint is not ``blocked``.

    Where ``blocked`` (a plate too near) the sponge is lifted over, so only
    the stretches between blocked samples slide on the surface.
    """
    if blocked is None:
        return coverage(cells, (stroke,), sponge, stroke.heading_rad)
    _, pts, _ = stroke_samples(stroke, stroke.heading_rad)
    free = ~blocked(pts, stroke.heading_rad)
    pieces = [Stroke(pts[i], pts[j], True, stroke.heading_rad) for i, j in true_runs(free) if j > i]
    swept = np.zeros(len(cells), dtype=bool)
    full = np.zeros(len(cells), dtype=bool)
    slide = np.zeros(len(cells))
    for piece in pieces:  # separate pieces: each its own pass
        cov = coverage(cells, (piece,), sponge, stroke.heading_rad)
        swept |= cov.swept
        full |= cov.full
        slide += cov.slide_m
    return Coverage(swept, full, slide)


def slide_per_pass_m(sponge: Sponge, sideways: bool) -> float:
    """The footprint's extent along the slide: its long side, or its short side sideways [m]."""
    return float(sponge.size_m[1] if sideways else sponge.size_m[0])
