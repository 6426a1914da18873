"""From a wipe path to the strokes the sponge executes.

A rigid sponge clears a cell by sliding its full length over it (Preston: removal per pass
= k p L). At a corner of the path the cells near the corner see only part of that length,
and a sponge sliding diagonally to its edges sweeps the band's edges with less than its
length. So every dirt patch the path passes gets a straight stroke through its centre along
the sponge's long (x) axis, reaching half a sponge length plus a margin beyond the patch on
both sides: each cell of a patch no wider than the sponge then sees the full sponge length
(1.23 passes' worth at the shorter-side calibration). The stroke runs across the line from
the robot's base, which keeps its ends inside the arm's reach.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.scene import DirtPatch, Sponge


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


STROKE_MARGIN_M = 0.02
"""How far a dirt stroke reaches beyond half a sponge length past the patch [m]."""


def tangential_heading(x_m: float, y_m: float, previous_rad: float) -> float:
    """Sponge heading across the line from the robot base to (x, y), nearest ``previous_rad``.

    A stroke across the radial line keeps both its ends at least as far from the base as
    its middle and closer to it than a radial stroke would: it stays inside the arm's
    reach, which is an annulus around the base. The footprint is symmetric under a half
    turn, so of ``h`` and ``h + pi`` the one nearer the previous heading is taken.
    """
    h = math.atan2(y_m, x_m) + 0.5 * math.pi
    return h + math.pi * round((previous_rad - h) / math.pi)


HEADING_OFFSETS_RAD = tuple(math.radians(a) for a in (0, 30, -30, 60, -60, 90))
"""Headings tried for a dirt stroke, relative to the tangential one, in order."""

OBSTACLE_CLEARANCE_M = 0.01
"""Gap a dirt stroke's footprint keeps to a plate while wiping the table, where it can [m]."""

MIN_OBSTACLE_CLEARANCE_M = 0.005
"""Smallest gap between the sponge footprint and a plate in contact [m]: a dirt stroke no
heading keeps ``OBSTACLE_CLEARANCE_M`` clear may come this close (dirt beside a plate rim
is then still covered), and anything closer is lifted over."""

SAMPLE_STEP_M = 0.002
"""Spacing of the footprint checks along a stroke [m]."""

Disk = tuple[np.ndarray, float]
"""An obstacle on the surface: centre (2,) and radius [m]."""

LineSpan = Callable[[np.ndarray, np.ndarray], tuple[float, float]]
"""``span(point, unit_direction) -> (t_lo, t_hi)``: the stretch ``point + t u`` of a line that
the sponge centre may use on the surface (``t_lo > t_hi`` when the line misses it) [m]."""

HEADING_SWEEP_RAD = tuple(math.radians(a) for a in range(0, 180, 15))
"""Further headings tried (relative to the tangential one) when a dirt stroke along the
:data:`HEADING_OFFSETS_RAD` would be cut short by the surface's edge."""


def footprint_gap_m(centre_xy: np.ndarray, heading_rad: float, half_size_m: np.ndarray, disk: Disk) -> float:
    """Distance between the sponge footprint (a rectangle) and a disk; negative inside [m]."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    d = disk[0] - centre_xy
    local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
    outside = np.maximum(np.abs(local) - half_size_m, 0.0)
    return float(np.hypot(outside[0], outside[1])) - disk[1]


def _blocked(p: np.ndarray, h: float, half: np.ndarray, disks: list[Disk], clearance: float) -> bool:
    return any(footprint_gap_m(p, h, half, d) < clearance for d in disks)


def _samples(s: Stroke, h0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Parameters, points and headings along a stroke (heading turning from ``h0``)."""
    n = max(2, int(math.ceil(s.length_m / SAMPLE_STEP_M)) + 1)
    t = np.linspace(0.0, 1.0, n)
    pts = s.start_xy + t[:, None] * (s.end_xy - s.start_xy)
    return t, pts, h0 + t * (s.heading_rad - h0)


def dirt_strokes(
    waypoints_xy: np.ndarray,
    dirt: tuple[DirtPatch, ...],
    sponge: Sponge,
    *,
    start_heading_rad: float = math.pi,
    margin_m: float = STROKE_MARGIN_M,
    obstacles: list[Disk] | None = None,
    clearance_m: float = OBSTACLE_CLEARANCE_M,
    min_clearance_m: float = MIN_OBSTACLE_CLEARANCE_M,
    span: LineSpan | None = None,
    reached: np.ndarray | None = None,
    passes: np.ndarray | None = None,
) -> list[Stroke]:
    """The contact strokes of a wipe path, with a straight stroke through every dirt.

    The waypoint nearest each dirt centre is replaced by a stroke through the centre along
    the sponge's x axis, reaching ``r + L/2 + margin`` before and after it (``L`` the sponge
    length), at the dirt's tangential heading (:func:`tangential_heading`), in the direction
    nearer the incoming travel. Where that stroke's footprint would come closer than
    ``clearance_m`` to an obstacle (a plate, when wiping the table), the headings of
    :data:`HEADING_OFFSETS_RAD` are tried in turn, then again with ``min_clearance_m``
    (:func:`lift_where_blocked` lifts what is still too close). Between dirt strokes the sponge slides on
    (in contact) and turns to the next heading. The first waypoint (start) and last (end)
    stay.

    Args:
        waypoints_xy: Path (M, 2) [m], M >= 2.
        dirt: The patches the path is meant to wipe.
        sponge: The sponge (its length along x).
        start_heading_rad: Heading at the start [rad].
        margin_m: Extra reach beyond the footprint [m].
        obstacles: Disks the footprint keeps clear of (plates on the table).
        clearance_m: Gap kept to the obstacles where a heading allows it [m].
        min_clearance_m: Smaller gap accepted when no heading keeps ``clearance_m`` [m].
        span: Where the sponge centre may go on the surface, per line (default anywhere):
            dirt strokes are cut along their own line at the surface's edge (so they still
            run through the dirt), and prefer a heading that leaves them long enough.
        reached: (K,) which dirt the path reaches (the wipe path's own check); only those
            get a stroke, so a formulation that misses dirt misses it in execution too.
            Default: all.
        passes: (K,) strokes over each dirt (back and forth along the same line, for
            stubborn dirt or a light press). Default: one each.

    Returns:
        Strokes, all in contact.
    """
    disks = obstacles or []
    half = 0.5 * np.array(sponge.size_m[:2])
    pts = [np.asarray(p, dtype=float) for p in np.asarray(waypoints_xy, dtype=float)]
    centres = np.array([(d.x_m, d.y_m) for d in dirt]) if dirt else np.zeros((0, 2))
    assigned: dict[int, list[int]] = {}
    for j, c in enumerate(centres):
        if reached is not None and not reached[j]:
            continue
        i = int(np.argmin([np.linalg.norm(p - c) for p in pts]))
        assigned.setdefault(i, []).append(j)
    strokes: list[Stroke] = []
    here, heading = pts[0], start_heading_rad

    def go(to: np.ndarray, h: float) -> None:
        nonlocal here, heading
        if np.linalg.norm(to - here) > 1e-6 or abs(h - heading) > 1e-9:
            strokes.append(Stroke(here, to, True, h))
        here, heading = to, h

    for i, p in enumerate(pts):
        for j in assigned.get(i, []):
            c, d = centres[j], dirt[j]
            reach = d.radius_m + 0.5 * sponge.size_m[0] + margin_m
            need = d.radius_m + 0.5 * sponge.size_m[0]
            h0 = tangential_heading(c[0], c[1], heading)
            h = _stroke_heading(c, reach, need, h0, half, disks, (clearance_m, min_clearance_m), span)
            h += math.pi * round((heading - h) / math.pi)
            axis = np.array([math.cos(h), math.sin(h)])
            u = axis if float(axis @ (c - here)) >= 0.0 else -axis
            lo, hi = _clipped(c, u, reach, span)
            go(c + lo * u, h)
            for k in range(1 if passes is None else int(passes[j])):
                go(c + (hi if k % 2 == 0 else lo) * u, h)
        if 0 < i < len(pts) - 1 and i not in assigned:
            go(p, heading)
    go(pts[-1], heading)
    return strokes


def _clipped(c: np.ndarray, u: np.ndarray, reach: float, span: LineSpan | None) -> tuple[float, float]:
    """The stroke's stretch (t_lo, t_hi) along ``c + t u``: +-reach, cut where the surface ends.

    A dirt centre the sponge centre may not reach keeps +-reach (the surface clamp then
    pulls the end points in).
    """
    if span is None:
        return -reach, reach
    lo, hi = span(c, u)
    if not lo <= 0.0 <= hi:
        return -reach, reach
    return max(-reach, lo), min(reach, hi)


def _stroke_heading(
    c: np.ndarray, reach: float, need: float, h0: float, half: np.ndarray, disks: list[Disk],
    clearances: tuple[float, ...], span: LineSpan | None,
) -> float:
    """The heading of the stroke through dirt centre ``c``.

    The first of :data:`HEADING_OFFSETS_RAD` (then :data:`HEADING_SWEEP_RAD`) from ``h0``
    whose stroke keeps the footprint a clearance from the obstacles (clearances tried in
    order) and, on the surface's ``span``, runs at least ``need`` past the centre both ways
    (each dirt cell then sees the whole sponge length slide over it). If none runs that far,
    the clear heading that runs farthest; ``h0`` when none keeps clear.
    """
    if not disks and span is None:
        return h0
    best, best_run = None, -math.inf
    for clearance in clearances:
        for off in HEADING_OFFSETS_RAD + (HEADING_SWEEP_RAD if span is not None else ()):
            cand = h0 + off
            axis = np.array([math.cos(cand), math.sin(cand)])
            lo, hi = _clipped(c, axis, reach, span)
            _, pts, heads = _samples(Stroke(c + lo * axis, c + hi * axis, True, cand), cand)
            if any(_blocked(p, hh, half, disks, clearance) for p, hh in zip(pts, heads, strict=True)):
                continue
            run = min(-lo, hi)
            if run >= need - 1e-9:
                return cand
            if run > best_run:
                best, best_run = cand, run
        if best is not None:
            return best
    return h0


def strokes_from_path(
    waypoints_xy: np.ndarray, contact: np.ndarray | None = None, heading_rad: float = math.pi
) -> list[Stroke]:
    """Consecutive waypoint pairs as strokes at one heading (in contact unless ``contact`` says)."""
    w = np.asarray(waypoints_xy, dtype=float)
    flags = np.ones(len(w) - 1, dtype=bool) if contact is None else np.asarray(contact, dtype=bool)
    return [Stroke(w[i], w[i + 1], bool(flags[i]), heading_rad) for i in range(len(w) - 1)]


def lift_where_blocked(
    strokes: list[Stroke],
    sponge: Sponge,
    disks: list[Disk],
    *,
    start_heading_rad: float,
    clearance_m: float = MIN_OBSTACLE_CLEARANCE_M,
) -> list[Stroke]:
    """Turn the parts of contact strokes where the footprint nears an obstacle into transits.

    The footprint (turning along transits) is checked every :data:`SAMPLE_STEP_M`; each
    blocked stretch becomes a lifted stroke, so the sponge never presses next to a plate.

    Args:
        strokes: The strokes, in order.
        sponge: The sponge (its footprint).
        disks: Obstacles (plates on the table).
        start_heading_rad: Heading before the first stroke [rad].
        clearance_m: Gap kept to the obstacles [m].
    """
    half = 0.5 * np.array(sponge.size_m[:2])
    out: list[Stroke] = []
    h_prev = start_heading_rad
    for s in strokes:
        if not s.contact or not disks:
            out.append(s)
            h_prev = s.heading_rad
            continue
        t, pts, heads = _samples(s, h_prev)
        bad = np.array([_blocked(p, h, half, disks, clearance_m) for p, h in zip(pts, heads, strict=True)])
        seg_bad = bad[:-1] | bad[1:]
        i = 0
        while i < len(seg_bad):
            j = i
            while j + 1 < len(seg_bad) and seg_bad[j + 1] == seg_bad[i]:
                j += 1
            out.append(Stroke(pts[i], pts[j + 1], not bool(seg_bad[i]), float(heads[j + 1])))
            i = j + 1
        h_prev = s.heading_rad
    return [s for s in out if s.length_m > 1e-6]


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


def clip_to_disk(xy: np.ndarray, centre_xy: np.ndarray, radius_m: float) -> np.ndarray:
    """The point ``xy`` pulled radially into the disk (centre, radius) [m]."""
    d = np.asarray(xy, dtype=float) - centre_xy
    n = float(np.linalg.norm(d))
    return centre_xy + d * (radius_m / n) if n > radius_m else np.asarray(xy, dtype=float)


def clip_to_rectangle(xy: np.ndarray, lo_xy: np.ndarray, hi_xy: np.ndarray) -> np.ndarray:
    """The point ``xy`` clamped into the axis-aligned rectangle [lo, hi] [m]."""
    return np.clip(np.asarray(xy, dtype=float), lo_xy, hi_xy)


def map_points(strokes: list[Stroke], f: Callable[[np.ndarray], np.ndarray]) -> list[Stroke]:
    """Strokes with ``f`` applied to every end point; strokes that vanish are dropped."""
    out = [s._replace(start_xy=f(s.start_xy), end_xy=f(s.end_xy)) for s in strokes]
    return [s for s in out if s.length_m > 1e-6 or s is out[0]]
