"""The footprint reach test: how much of a dirt patch the flat sponge can wipe where the arm reaches.

One reach test for the whole project (the planner, ``tamp-wipe plan`` and ``paths``, random
scenes, the evaluation's reports): a patch is *reachable* when a straight stroke of the
flat sponge, its centre inside the arm's reach (:mod:`tamp_wipe.motion.reach`) and on the
surface, sweeps the footprint over every cell of the patch; *partially* reachable with the
share of its cells the best such stroke sweeps; *unreachable* when none touches it. On the
table the footprint presses nowhere within :data:`~tamp_wipe.motion.sweep.MIN_OBSTACLE_CLEARANCE_M`
of a plate (the sponge lifts over those stretches).

Which cells a stroke sweeps, and which get a whole pass, is :mod:`tamp_wipe.motion.sweep`'s;
among strokes that sweep as much, the one that gives more cells a whole pass is preferred.
Strokes run along the sponge's long axis (8 cm of slide per cell) or sideways to it with
the long side across the stroke: near the inner and outer limits of the reach the sponge's
centre stays inside them while the long side reaches half a sponge length (4 cm) beyond,
over the patch. The stroke's line runs across the radial line through the patch (along the
reach's edge) and is shifted toward the reach as far as needed (:func:`reach_line`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.scene import DirtPatch, Scene, Sponge
from tamp_wipe.motion.reach import REACH_MARGIN_M, ReachMap, reach_map
from tamp_wipe.motion.sweep import (
    MIN_OBSTACLE_CLEARANCE_M,
    SAMPLE_STEP_M,
    Blocked,
    LineSpan,
    Stroke,
    line_coverage,
    obstacle_check,
    patch_cells,
    surface_bounds,
    surface_obstacles,
    surface_span,
    tangential_heading,
)
from tamp_wipe.robots import RobotDescription

STROKE_MARGIN_M = 0.02
"""How far a dirt stroke reaches beyond the footprint's pass over the patch [m]."""


OFFSET_STEP_M = 0.002
"""Step of the search for a stroke line shifted toward the reach [m]."""


@dataclass(frozen=True)
class CentreRegion:
    """Where the sponge centre may slide: on the surface (a span) and inside the arm's reach.

    Attributes:
        span: The surface's :data:`LineSpan`, or None for no edge.
        reach: The reach map at the surface's height, or None for no reach limit.
        margin_m: How far inside the reach the centre stays [m].
    """

    span: LineSpan | None = None
    reach: ReachMap | None = None
    margin_m: float = REACH_MARGIN_M

    def stretch(self, p: np.ndarray, u: np.ndarray, heading_rad: float, t_lo: float, t_hi: float
                ) -> tuple[float, float] | None:
        """The stretch ``[lo, hi]`` of ``p + t u`` (in ``[t_lo, t_hi]``, around 0) the centre may use.

        Returns:
            None when ``p`` itself is off the surface or out of reach.
        """
        lo, hi = t_lo, t_hi
        if self.span is not None:
            s_lo, s_hi = self.span(p, u)
            if not s_lo <= 0.0 <= s_hi:
                return None
            lo, hi = max(lo, s_lo), min(hi, s_hi)
        if self.reach is None:
            return lo, hi
        if not self.reach.contains(p, heading_rad, self.margin_m)[0]:
            return None
        n_lo = int(math.ceil(-lo / SAMPLE_STEP_M))
        n_hi = int(math.ceil(hi / SAMPLE_STEP_M))
        t = np.concatenate((-np.minimum(np.arange(n_lo + 1) * SAMPLE_STEP_M, -lo)[::-1],
                            np.minimum(np.arange(1, n_hi + 1) * SAMPLE_STEP_M, hi)))
        ok = self.reach.contains(p + t[:, None] * u, heading_rad, self.margin_m)
        i0 = n_lo  # the sample at t = 0
        if not ok[i0]:
            return None
        a = i0
        while a > 0 and ok[a - 1]:
            a -= 1
        b = i0
        while b < len(t) - 1 and ok[b + 1]:
            b += 1
        return float(t[a]), float(t[b])


class ReachLine(NamedTuple):
    """A straight stroke over one patch.

    Attributes:
        foot_xy: A point of the line (2,) [m]; the stroke runs over ``foot + t u``, t in [lo, hi].
        direction: Unit direction u of the slide (2,).
        heading_rad: Heading of the sponge's x axis [rad].
        lo_m: Start of the stroke along u [m].
        hi_m: End of the stroke along u [m].
        sideways: The slide runs along the sponge's short side (the long side across it).
        share: The share of the patch the stroke sweeps [0-1].
        full_share: The share that gets a whole pass [0-1].
    """

    foot_xy: np.ndarray
    direction: np.ndarray
    heading_rad: float
    lo_m: float
    hi_m: float
    sideways: bool
    share: float
    full_share: float = 0.0

    def stroke(self) -> Stroke:
        """The stroke from ``lo`` to ``hi``, in contact."""
        a, b = self.foot_xy + self.lo_m * self.direction, self.foot_xy + self.hi_m * self.direction
        return Stroke(a, b, True, self.heading_rad)


def reach_line(
    patch: DirtPatch,
    sponge: Sponge,
    region: CentreRegion,
    heading_hint_rad: float = math.pi,
    *,
    margin_m: float = STROKE_MARGIN_M,
    blocked: Blocked | None = None,
    cells: np.ndarray | None = None,
    first: bool = False,
) -> ReachLine | None:
    """The stroke across the radial line that covers most of the patch inside the region.

    Two kinds of stroke run across the radial line through the patch: along the long axis
    (heading tangential) and sideways (heading radial, the long side pointing at the base).
    Each line is shifted toward the reach in :data:`OFFSET_STEP_M` steps, as far as the
    footprint still touches the patch; the stroke reaches ``margin_m`` beyond the
    footprint's pass over the patch both ways, cut where the region ends. The stroke
    covering the largest share wins; on a tie, along the long axis, then the smaller shift.

    Args:
        patch: The patch.
        sponge: The sponge (its footprint).
        region: Where the centre may go.
        heading_hint_rad: The heading of the two representatives (``h``, ``h + pi``) nearer this [rad].
        margin_m: Extra stroke length beyond the footprint's pass [m].
        blocked: The poses the footprint may not press at
            (obstacles): the sponge lifts over those stretches, which cover nothing.
        cells: The patch's cells (default :func:`patch_cells`).
        first: Return the first line that covers any of the patch (a yes/no reach test).

    Returns:
        The best line, or None when no line covers any of the patch.
    """
    cells = patch_cells(patch) if cells is None else cells
    c = np.array([patch.x_m, patch.y_m])
    rho = float(np.hypot(*c))
    e_r = c / rho if rho > 1e-9 else np.array([1.0, 0.0])
    u = np.array([-e_r[1], e_r[0]])
    h_t = tangential_heading(c[0], c[1], heading_hint_rad)
    half = 0.5 * np.array(sponge.size_m[:2])

    def line_at(shift: float, h: float, sideways: bool) -> ReachLine | None:
        along = half[1] if sideways else half[0]
        reach = patch.radius_m + along + margin_m
        foot = c + shift * e_r
        stretch = region.stretch(foot, u, h, -reach, reach)
        if stretch is None or stretch[1] - stretch[0] < 2 * along:
            return None
        s = Stroke(foot + stretch[0] * u, foot + stretch[1] * u, True, h)
        cov = line_coverage(cells, s, sponge, blocked)
        share = float(np.mean(cov.swept))
        line = ReachLine(foot, u, h, stretch[0], stretch[1], sideways, share, float(np.mean(cov.full)))
        return line if share > 0.0 else None

    best: tuple[tuple[float, float, int, float], ReachLine] | None = None
    for kind, sideways in enumerate((False, True)):
        h = h_t + (0.5 * math.pi if sideways else 0.0)
        h += math.pi * round((heading_hint_rad - h) / math.pi)
        across = half[0] if sideways else half[1]
        n_max = int(math.ceil((patch.radius_m + across) / OFFSET_STEP_M))
        for k in range(n_max + 1):
            for sign in ((1.0, -1.0) if k else (1.0,)):
                line = line_at(sign * k * OFFSET_STEP_M, h, sideways)
                if line is not None and first:
                    return line
                if line is None or (best is not None and _key(line, kind, k * OFFSET_STEP_M) <= best[0]):
                    continue
                # The first feasible shift is up to a step too far: bisect toward the patch.
                far, near = sign * k * OFFSET_STEP_M, sign * max(k - 1, 0) * OFFSET_STEP_M
                for _ in range(4 if k else 0):
                    mid = 0.5 * (far + near)
                    cand = line_at(mid, h, sideways)
                    if cand is not None and (cand.share, cand.full_share) >= (line.share, line.full_share):
                        line, far = cand, mid
                    else:
                        near = mid
                best = (_key(line, kind, abs(far)), line)
            if best is not None and best[1].share >= 1.0 and best[1].full_share >= 1.0:
                return best[1]  # a larger shift or a sideways stroke covers no more
    return best[1] if best is not None else None


def _key(line: ReachLine, kind: int, shift_m: float) -> tuple[float, float, int, float]:
    """Order of preference: swept share, whole-pass share, along before sideways, smaller shift."""
    return (line.share, line.full_share, -kind, -shift_m)


class PatchReach(NamedTuple):
    """What the footprint reach test says about one patch.

    Attributes:
        name: The patch.
        share: The share of it a stroke inside the reach covers [0-1].
        line: That stroke's line, or None when no stroke touches the patch.
    """

    name: str
    share: float
    line: ReachLine | None

    @property
    def full(self) -> bool:
        """Every cell of the patch can be covered."""
        return self.share >= 1.0

    @property
    def none(self) -> bool:
        """No cell of the patch can be covered."""
        return self.share <= 0.0

    @property
    def kind(self) -> str:
        """``"full"``, ``"partial"`` or ``"none"``."""
        return "full" if self.full else "none" if self.none else "partial"

    def to_json(self) -> dict[str, object]:
        """``dirt``, ``covered_pct``, ``reach`` (:attr:`kind`)."""
        return {"dirt": self.name, "covered_pct": 100.0 * self.share, "reach": self.kind}


def centre_region(scene: Scene, surface: str, robot: RobotDescription | None = None) -> CentreRegion:
    """The region the sponge centre may use on ``surface``: its span and the reach at its top."""
    return CentreRegion(surface_span(scene, surface), reach_map(scene.surface_top_z_m(surface), robot))


def patch_reach(scene: Scene, patch: DirtPatch, robot: RobotDescription | None = None) -> PatchReach:
    """The reach test of one patch: the best line through the reach and its covered share.

    :func:`reach_line` in the arm's reach on the patch's surface; on the table the
    footprint presses nowhere nearer a plate than :data:`MIN_OBSTACLE_CLEARANCE_M`.

    Args:
        scene: The scene (surfaces, plates, sponge).
        patch: The patch.
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
    """
    region = centre_region(scene, patch.surface, robot)
    line = reach_line(patch, scene.sponge, region, blocked=obstacle_check(scene, patch.surface))
    return PatchReach(patch.name, line.share if line is not None else 0.0, line)


BOUND_HEADINGS = 48
"""Sponge headings sampled over a full turn by :func:`pose_bound_share`."""


BOUND_OFFSETS = (9, 7)
"""Footprint offsets sampled along the sponge's long and short side by :func:`pose_bound_share`."""


def pose_bound_share(scene: Scene, patch: DirtPatch, robot: RobotDescription | None = None) -> float:
    """The share of a patch's cells that some flat sponge pose in reach has under its footprint [0-1].

    An upper bound on what any wiping strategy can cover, whatever its strokes (the reach
    test asks one straight stroke to cover each cell): a cell counts when, of
    :data:`BOUND_HEADINGS` headings and a grid of :data:`BOUND_OFFSETS` footprint offsets
    (the cell anywhere under the footprint, its edge included), one centre lies
    inside the arm's reach (its map's margin), on the surface inside its edge margin, and,
    on the table, with the footprint :data:`~tamp_wipe.motion.sweep.MIN_OBSTACLE_CLEARANCE_M`
    clear of every plate. Sampled, so it approaches the bound from below. Cells that only a
    corner of the footprint reaches, at the edge of the arm's reach, count, though any stroke
    there slides over them only briefly: the bound is geometric, not what wipes them clean.
    """
    region = centre_region(scene, patch.surface, robot)
    half = 0.5 * np.array(scene.sponge.size_m[:2])
    cells = patch_cells(patch)
    ox, oy = (np.linspace(-a, a, n) for a, n in zip(half, BOUND_OFFSETS, strict=True))
    off = np.stack(np.meshgrid(ox, oy, indexing="ij"), axis=-1).reshape(-1, 2)  # (O, 2), sponge frame
    disks = surface_obstacles(scene, patch.surface)
    found = np.zeros(len(cells), dtype=bool)
    for h in np.arange(BOUND_HEADINGS) * (2 * math.pi / BOUND_HEADINGS):
        todo = np.flatnonzero(~found)
        if not len(todo):
            break
        c, s = math.cos(h), math.sin(h)
        centres = cells[todo, None, :] - (off @ np.array([[c, s], [-s, c]]))[None]  # (m, O, 2)
        ok = _on_surface(scene, patch.surface, centres)
        if region.reach is not None:
            ok &= region.reach.contains(centres.reshape(-1, 2), h, region.margin_m).reshape(ok.shape)
        for centre_xy, radius in disks:
            d = centre_xy - centres
            local = np.stack((c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]), axis=-1)
            gap = np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=-1) - radius
            ok &= gap >= MIN_OBSTACLE_CLEARANCE_M
        found[todo] = ok.any(axis=1)
    return float(np.mean(found))


def _on_surface(scene: Scene, surface: str, xy: np.ndarray) -> np.ndarray:
    """Whether sponge centres (..., 2) lie on the surface inside its edge margin."""
    kind, a, b = surface_bounds(scene, surface)
    if kind == "rectangle":
        return np.all((xy >= a) & (xy <= np.asarray(b)), axis=-1)
    return np.linalg.norm(xy - a, axis=-1) <= float(b)


def scene_reach(scene: Scene, robot: RobotDescription | None = None) -> dict[str, PatchReach]:
    """:func:`patch_reach` of every patch of the scene, by name."""
    return {d.name: patch_reach(scene, d, robot) for d in scene.dirt}


def footprint_limits(
    scene: Scene, surface: str, azimuths_rad: np.ndarray, *, radius_m: float = 0.001,
    robot: RobotDescription | None = None, tol_m: float = 0.001,
) -> tuple[np.ndarray, np.ndarray]:
    """Along rays from the base, the nearest and farthest radius at which a small patch is in reach.

    The edge of the region the sponge's footprint reaches on the surface (a patch of
    ``radius_m`` passes the reach test there, :func:`patch_reach`), found by bisection from
    the middle of the ray's stretch the sponge centre reaches to a footprint's diagonal
    beyond it. NaN on a ray where the centre reaches no part of the surface.

    Args:
        scene: The scene (the surface, the sponge).
        surface: The surface.
        azimuths_rad: Ray directions (K,) [rad].
        radius_m: The test patch's radius [m].
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
        tol_m: Bisection tolerance [m].

    Returns:
        (inner (K,), outer (K,)) [m].
    """
    region = centre_region(scene, surface, robot)
    if region.reach is None:  # pragma: no cover - centre_region always has a map
        raise ValueError("no reach map")
    reach_len = float(np.hypot(*scene.sponge.size_m[:2]))

    def inside(rho: float, phi: float) -> bool:
        patch = DirtPatch("probe", surface, rho * math.cos(phi), rho * math.sin(phi), radius_m)
        return reach_line(patch, scene.sponge, region, first=True) is not None

    inner = np.full(len(azimuths_rad), np.nan)
    outer = np.full(len(azimuths_rad), np.nan)
    origin = np.zeros(2)
    for k, phi in enumerate(np.asarray(azimuths_rad, dtype=float)):
        ray = np.array([math.cos(phi), math.sin(phi)])
        lims = region.reach.limits(ray, phi + 0.5 * math.pi)
        lo, hi = float(lims[0][0]), float(lims[1][0])
        if region.span is not None:
            s_lo, s_hi = region.span(origin, ray)
            lo, hi = max(lo, s_lo), min(hi, s_hi)
        start = 0.5 * (lo + hi)
        if not lo < hi or not inside(start, phi):
            continue
        for grid, bad in ((inner, max(start - reach_len - (start - lo), 0.0)), (outer, hi + reach_len)):
            good = start
            if inside(bad, phi):
                grid[k] = bad
                continue
            while abs(good - bad) > tol_m:
                mid = 0.5 * (good + bad)
                good, bad = (mid, bad) if inside(mid, phi) else (good, mid)
            grid[k] = good
    return inner, outer
