"""Coverage of dirt patches larger than the sponge: overlapping strokes ordered as one tour.

Removal model (ARCHITECTURE.md, Preston's law dh/dt = -k p v): the sponge is a rigid box pressed
flat, so the pressure p is uniform over its footprint and a surface point loses k p per
metre it slides under the footprint. For a straight stroke along the sponge's x axis
(length L along the stroke, width w across), a point at lateral offset u from the
centreline slides the same distance for every |u| <= w/2 and none beyond: the removal
profile across the footprint is a box of width w (:func:`removal_profile`). Along the
stroke, a point at s in the stroke's own coordinate slides |[0, l] & [s - L/2, s + L/2]|
(:func:`dwell_m`). A patch is clean once each of its points has slid the required dwell d
(one reference pass: the sponge's shorter side, DirtModel.preston_k).

Layout for a disk of radius R: passes spaced s = w - overlap, n = 1 if 2R + overlap <= w,
else ceil((2R + overlap - w) / s) + 1 of them, centred on the disk, so the outer passes
reach overlap/2 past the rim. Each lateral band of width s (the outer ones out to the rim)
is assigned to its pass, whose half-length H = max(d/2, h + d - L/2) + margin, with h the
band's longest half-chord, gives every point of the band a dwell of at least d. A dwell
longer than L needs several passes over the same line (an odd number, so a stroke always
leaves at the far end).

All strokes of all patches, each traversable in either direction, are ordered as one open
tour from start to end: exactly by dynamic programming over (strokes done, last stroke,
direction) up to ``exact_max`` strokes, beyond by the TSP solver
(:mod:`tamp_wipe.wipepath.tsp`) with each stroke's two ends forced adjacent.
:class:`Coverage` is the registered formulation.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.wipepath.config import CoverageConfig
from tamp_wipe.wipepath.exact_order import _masks_by_size
from tamp_wipe.wipepath.formulation import Formulation, PathProblem, PathSolution
from tamp_wipe.wipepath.tsp import open_path
from tamp_wipe.wipepath.validate import as_radii, as_sponge


class Stroke(NamedTuple):
    """One straight pressing stroke (possibly passed over several times).

    Attributes:
        patch: Index of the dirt patch it cleans.
        a: One end (2,) [m].
        b: The other end (2,) [m].
        passes: Odd number of times the stroke is slid over (a -> b -> a -> b ...).
    """

    patch: int
    a: np.ndarray
    b: np.ndarray
    passes: int


class CoveragePlan(NamedTuple):
    """Strokes and their tour.

    Attributes:
        waypoints: (M, 2) start, stroke ends, end [m].
        contact: (M-1,) bool, True on strokes (and on in-patch shifts if configured).
        strokes: The strokes, in tour order, each oriented as driven.
        order: Patch indices in order of first visit.
        exact_order: The stroke order is optimal for these strokes (dynamic programme).
        n_strokes: Number of strokes.
    """

    waypoints: np.ndarray
    contact: np.ndarray
    strokes: tuple[Stroke, ...]
    order: tuple[int, ...]
    exact_order: bool
    n_strokes: int


def removal_profile(u_m: np.ndarray, width_m: float) -> np.ndarray:
    """Fraction of one pass removed at lateral offset u from the stroke centreline.

    Args:
        u_m: Lateral offsets [m].
        width_m: Sponge width across the stroke w [m].

    Returns:
        1.0 where |u| <= w/2 (uniform pressure under a rigid flat sponge), else 0.0.
    """
    return (np.abs(np.asarray(u_m, dtype=float)) <= 0.5 * width_m + 1e-12).astype(float)


def dwell_m(points: np.ndarray, stroke: Stroke, sponge_size_m: tuple[float, float]) -> np.ndarray:
    """Distance each point slides under the footprint during ``stroke`` [m].

    Args:
        points: (P, 2) surface points [m].
        stroke: The stroke; the sponge's x axis lies along a -> b.
        sponge_size_m: (L along the stroke, w across) [m].

    Returns:
        (P,) slide distance, summed over the stroke's passes [m].
    """
    length_m, width_m = sponge_size_m
    ab = stroke.b - stroke.a
    span = float(np.linalg.norm(ab))
    t = ab / span if span > 0.0 else np.array([1.0, 0.0])
    rel = np.asarray(points, dtype=float) - stroke.a
    s = rel @ t
    u = rel @ np.array([-t[1], t[0]])
    along = np.clip(np.minimum(span, s + 0.5 * length_m) - np.maximum(0.0, s - 0.5 * length_m), 0.0, None)
    return stroke.passes * along * removal_profile(u, width_m)


def patch_strokes(
    patch: int,
    centre: np.ndarray,
    radius_m: float,
    sponge_size_m: tuple[float, float],
    config: CoverageConfig,
) -> list[Stroke]:
    """Overlapping parallel strokes that give every point of a disk the required dwell.

    Args:
        patch: Index of the patch (stored in the strokes).
        centre: Disk centre (2,) [m].
        radius_m: Disk radius R (0 for a point) [m].
        sponge_size_m: (L along the stroke, w across) [m].
        config: Overlap, dwell, margin, stroke direction.

    Returns:
        The strokes, ordered across the patch.

    Raises:
        InvalidArgument: The overlap leaves no spacing (overlap >= w).
    """
    length_m, width_m = sponge_size_m
    spacing = width_m - config.lateral_overlap_m
    if spacing <= 0.0:
        raise InvalidArgument(
            f"coverage: lateral_overlap_m {config.lateral_overlap_m:g} m must be below the "
            f"sponge width {width_m:g} m"
        )
    dwell = config.dwell_m if config.dwell_m is not None else min(length_m, width_m)
    passes = math.ceil(dwell / length_m - 1e-12)
    if passes % 2 == 0:
        passes += 1
    per_pass = dwell / passes
    r = float(radius_m)
    span = 2.0 * r + config.lateral_overlap_m
    n = 1 if span <= width_m else math.ceil((span - width_m) / spacing - 1e-12) + 1
    offsets = (np.arange(n) - 0.5 * (n - 1)) * spacing
    t = np.array([math.cos(config.stroke_yaw_rad), math.sin(config.stroke_yaw_rad)])
    nrm = np.array([-t[1], t[0]])
    out = []
    for j, u in enumerate(offsets):
        lo = -r if j == 0 else max(-r, u - 0.5 * spacing)
        hi = r if j == n - 1 else min(r, u + 0.5 * spacing)
        umin = 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))
        half_chord = math.sqrt(max(r * r - umin * umin, 0.0)) if lo <= hi else 0.0
        half = max(0.5 * per_pass, half_chord + per_pass - 0.5 * length_m) + config.end_margin_m
        mid = centre + u * nrm
        out.append(Stroke(patch, mid - half * t, mid + half * t, passes))
    return out


def _order_exact(entry: np.ndarray, exit_: np.ndarray, start: np.ndarray, end: np.ndarray):
    """Exact DP over (done set, last stroke, direction); entry/exit are (S, 2, 2)."""
    n = len(entry)
    trans = np.linalg.norm(exit_[:, :, None, None, :] - entry[None, None, :, :, :], axis=4)
    f = np.full((1 << n, n, 2), np.inf)
    parent = np.full((1 << n, n, 2), -1, dtype=np.int64)
    for j in range(n):
        f[1 << j, j, :] = np.linalg.norm(entry[j] - start, axis=1)
    layers = _masks_by_size(n)
    for size in range(2, n + 1):
        masks = layers[size]
        for k in range(n):
            bit = 1 << k
            mk = masks[(masks & bit) != 0]
            prev = f[mk ^ bit].reshape(len(mk), 2 * n)  # (m, j*2+o)
            cand = prev[:, :, None] + trans[:, :, k, :].reshape(1, 2 * n, 2)
            arg = np.argmin(cand, axis=1)
            f[mk, k, :] = np.take_along_axis(cand, arg[:, None, :], axis=1)[:, 0, :]
            parent[mk, k, :] = arg
    full = (1 << n) - 1
    last = f[full] + np.linalg.norm(exit_ - end, axis=2)
    j, o = (int(v) for v in np.unravel_index(int(np.argmin(last)), last.shape))
    seq = []
    mask = full
    while j >= 0:
        seq.append((int(j), int(o)))
        p = int(parent[mask, j, o])
        mask ^= 1 << int(j)
        if p < 0:
            break
        j, o = divmod(p, 2)
    return seq[::-1]


def _order_tsp(strokes: list[Stroke], start, end, solver: str, time_s: float | None):
    """Open TSP tour over stroke ends with each stroke's two ends forced adjacent."""
    n = len(strokes)
    pts = np.vstack([start, *[p for s in strokes for p in (s.a, s.b)], end])
    pairs = [(1 + 2 * i, 2 + 2 * i) for i in range(n)]
    tour = open_path(pts, forced_pairs=pairs, solver=solver, time_s=time_s)
    seq = []
    for node in tour[1:-1:2]:
        i, side = divmod(node - 1, 2)
        seq.append((i, side))  # side 0: enters at a; 1: enters at b
    return seq


def plan_coverage(
    dirt_xy: np.ndarray,
    radii_m: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    sponge_size_m: tuple[float, float],
    config: CoverageConfig,
    *,
    exact_max: int = 12,
    tsp_solver: str = "fast-tsp",
    tsp_time_s: float | None = None,
) -> CoveragePlan:
    """Strokes over every patch and one tour through them.

    Args:
        dirt_xy: (K, 2) patch centres [m].
        radii_m: (K,) patch radii [m] (0 for point dirt).
        start: Path start (2,) [m].
        end: Path end (2,) [m].
        sponge_size_m: (L along the stroke, w across) [m].
        config: Stroke layout.
        exact_max: Largest stroke count ordered exactly.
        tsp_solver: Orders the strokes beyond that (:data:`~tamp_wipe.wipepath.config.TSP_SOLVERS`).
        tsp_time_s: fast-tsp's budget [s] (None: by size).

    Returns:
        The plan.
    """
    strokes: list[Stroke] = []
    for k, (c, r) in enumerate(zip(dirt_xy, radii_m, strict=True)):
        strokes.extend(patch_strokes(k, c, float(r), sponge_size_m, config))
    n = len(strokes)
    a = np.array([s.a for s in strokes])
    b = np.array([s.b for s in strokes])
    entry = np.stack([a, b], axis=1)  # orientation 0 enters at a, 1 at b
    exit_ = np.stack([b, a], axis=1)  # odd passes leave at the far end
    exact = n <= exact_max
    if exact:
        seq = _order_exact(entry, exit_, start, end)
    else:
        seq = _order_tsp(strokes, start, end, tsp_solver, tsp_time_s)
    points = [np.asarray(start, dtype=float)]
    contact: list[bool] = []
    driven: list[Stroke] = []
    prev_patch = -1
    for i, o in seq:
        s = strokes[i]
        p, q = (s.a, s.b) if o == 0 else (s.b, s.a)
        driven.append(Stroke(s.patch, p, q, s.passes))
        contact.append(bool(config.contact_within_patch and s.patch == prev_patch))
        points.append(p)
        for k in range(s.passes):
            points.append(q if k % 2 == 0 else p)
            contact.append(True)
        prev_patch = s.patch
    contact.append(False)
    points.append(np.asarray(end, dtype=float))
    wp = np.array(points)
    flags = np.array(contact, dtype=bool)
    keep = np.linalg.norm(np.diff(wp, axis=0), axis=1) > 1e-12  # drop zero-length moves
    wp = np.vstack([wp[0], wp[1:][keep]])
    flags = flags[keep]
    order: list[int] = []
    for s in driven:
        if s.patch not in order:
            order.append(s.patch)
    return CoveragePlan(wp, flags, tuple(driven), tuple(order), exact, n)


class Coverage(Formulation):
    """Overlapping sponge strokes over each patch of radius ``dirt_radii_m``, one tour, lifted transits."""

    name = "coverage"
    summary = "overlapping sponge strokes over patches larger than the footprint, one tour, lifted transits"
    reach_by_contact = True
    rank = 60

    def solve(self, problem: PathProblem) -> PathSolution:
        """Lay the strokes (:func:`patch_strokes`) and order them (:func:`plan_coverage`).

        Raises:
            InvalidArgument: Patch radii or the sponge size are not valid.
        """
        cfg = problem.config
        k = len(problem.dirt_xy)
        radii = np.zeros(k) if problem.dirt_radii_m is None else as_radii(problem.dirt_radii_m, k)
        sponge = as_sponge(problem.sponge_size_m)
        t0 = time.perf_counter()
        plan = plan_coverage(
            problem.dirt_xy, radii, problem.start_xy, problem.end_xy, sponge, cfg.coverage,
            exact_max=cfg.exact_max_dirt, tsp_solver=cfg.tsp_solver, tsp_time_s=cfg.tsp_time_s,
        )
        solve_time = time.perf_counter() - t0
        how = "exact DP" if plan.exact_order else ("LKH-3" if cfg.tsp_solver == "lkh" else cfg.tsp_solver)
        ends = np.array([p for s in plan.strokes for p in (s.a, s.b)])
        off = 0
        if cfg.surface_bounds_m is not None:
            (x0, x1), (y0, y1) = cfg.surface_bounds_m
            off = int(np.sum((ends[:, 0] < x0) | (ends[:, 0] > x1)
                             | (ends[:, 1] < y0) | (ends[:, 1] > y1)))
        return PathSolution(
            waypoints=plan.waypoints,
            contact=plan.contact,
            order=plan.order,
            status=f"{plan.n_strokes} strokes, order by {how}",
            solved=True,
            solve_time_s=solve_time,
            info={"n_strokes": plan.n_strokes, "stroke_order_exact": plan.exact_order,
                  "stroke_ends_off_surface": off,
                  "strokes": [(s.patch, s.a.tolist(), s.b.tolist(), s.passes) for s in plan.strokes],
                  "solve_time_covers": "stroke layout and tour"},
        )
