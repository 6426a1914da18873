"""Strokes into the arm's reach: every vertex and every sample of every stroke checked.

The reach map (:mod:`tamp_wipe.motion.reach`, at the surface's height for contact strokes
and at the transit height for lifted ones) screens every sample of a stroke; samples near
its edge, where the map's interpolation could be wrong, are checked with exact IK too. A
vertex out of reach moves toward the nearest dirt (or radially into the reach) by
bisection, so a stroke out to a far point gets shorter along its line. A stretch between
two reachable vertices that leaves the reach (a straight connector between two patches
near the inner limit cuts through the circle the arm cannot reach) becomes a detour along
the reach's edge.
"""

from __future__ import annotations

import numpy as np

from tamp_wipe.core.errors import IKFailed
from tamp_wipe.core.scene import DirtPatch
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.motion.reach import REACH_MARGIN_M, ReachMap, reach_map
from tamp_wipe.motion.sweep import Stroke, stroke_samples, true_runs
from tamp_wipe.operators.geometry import TRANSIT_HEIGHT_M, sponge_ik

REACH_BISECTIONS = 8
"""Bisection steps when pulling a stroke end back into the arm's reach."""

CHECK_BAND_M = 0.01
"""Samples less than this inside the map's margin are checked with exact IK too [m]."""

TRUST_MAP_MIN_DIRT = 50
"""From this many dirt in a contact segment (a crumb field), a vertex deep inside the reach
map (beyond :data:`CHECK_BAND_M` of its margin) is taken as reachable without exact IK, as
every sample is, and of each run of a stroke's samples in the band only the one nearest the
edge gets exact IK: the map lies inside what the IK solves, and a thousand crumbs would
otherwise take ten thousand IK calls (about 90 s of the 1000-crumb ``plan``). Smaller
segments check every vertex and every sample in the band with exact IK."""

DETOUR_STEP_M = 0.02
"""Spacing of the vertices of a detour along the reach's edge [m] (a 2 cm chord of the inner
circle sags 0.1 mm)."""

DETOUR_DEPTHS_M = (REACH_MARGIN_M + CHECK_BAND_M + 0.005, REACH_MARGIN_M + CHECK_BAND_M + 0.015)
"""How far inside the map's radii a detour runs [m]: beyond the band where samples need exact
IK, and deeper when IK refuses a vertex there."""


class _Reach:
    """The reach checks of one set of strokes: maps per height, exact IK memoised per pose."""

    def __init__(self, context: RefineContext, surface_z_m: float, trust_map: bool = False) -> None:
        self.context = context
        self.trust_map = trust_map
        self.z = {True: surface_z_m, False: surface_z_m + TRANSIT_HEIGHT_M}
        robot = context.ik.robot
        self.maps: dict[bool, ReachMap] = {c: reach_map(z, robot) for c, z in self.z.items()}
        self.q = np.asarray(context.q, dtype=float)
        self._seen: dict[tuple[int, int, int, bool], bool] = {}

    def ik(self, xy: np.ndarray, heading: float, contact: bool) -> bool:
        """Whether exact IK holds the sponge flat there (warm-started from the last solution)."""
        key = (round(float(xy[0]) * 1e4), round(float(xy[1]) * 1e4), round(heading * 1e4), contact)
        if key in self._seen:
            return self._seen[key]
        try:
            target = np.array([xy[0], xy[1], self.z[contact]])
            self.q = sponge_ik(self.context, target, heading, q_init=self.q).q
            ok = True
        except IKFailed:
            ok = False
        self._seen[key] = ok
        return ok

    def holds(self, xy: np.ndarray, heading: float, contact: bool) -> bool:
        """Inside the map's margin and confirmed by IK (deep inside, by the map alone with ``trust_map``)."""
        clear = float(self.maps[contact].clearance_m(xy, heading)[0]) - REACH_MARGIN_M
        if not clear >= 0.0:
            return False
        if self.trust_map and clear >= CHECK_BAND_M:
            return True
        return self.ik(xy, heading, contact)


def within_reach(
    context: RefineContext,
    strokes: tuple[Stroke, ...],
    surface_z_m: float,
    dirt: tuple[DirtPatch, ...],
) -> tuple[Stroke, ...]:
    """The strokes with every vertex and every sample brought into the arm's reach.

    A vertex the arm cannot reach (sponge flat at the vertex's heading, on the surface or
    :data:`~tamp_wipe.operators.geometry.TRANSIT_HEIGHT_M` above it on a lifted stroke)
    moves toward the nearest reachable dirt centre (else radially into the reach) by
    bisection. Then every :data:`~tamp_wipe.operators.strokes.SAMPLE_STEP_M` of every
    stroke (the heading turning along it as the sponge turns) is checked against the reach
    map, those near its edge also with exact IK; a stretch out of reach is replaced by a
    detour along the edge (vertices every :data:`DETOUR_STEP_M`, each confirmed by IK).
    IK runs from the context's configuration, each call from the last solution.

    Args:
        context: The refinement context (IK, the arm's configuration).
        strokes: The contact plan's strokes, at least one.
        surface_z_m: Height of the surface top [m].
        dirt: The patches the strokes wipe (the anchors), at least one.

    Returns:
        The strokes, those that shrink to nothing dropped (the first kept if all do).

    Raises:
        IKFailed: A vertex or a detour with no reachable point near it.
    """
    reach = _Reach(context, surface_z_m, trust_map=len(dirt) >= TRUST_MAP_MIN_DIRT)
    strokes_ = list(strokes)
    verts = [strokes_[0].start_xy] + [s.end_xy for s in strokes_]
    heads = [strokes_[0].heading_rad] + [s.heading_rad for s in strokes_]
    contact = [strokes_[0].contact] + [s.contact for s in strokes_]
    centres = np.array([(d.x_m, d.y_m) for d in dirt])
    for k, (v, h) in enumerate(zip(verts, heads, strict=True)):
        if not reach.holds(v, h, contact[k]):
            verts[k] = _pulled_in(reach, v, h, contact[k], centres)
    out: list[Stroke] = []
    for i, s in enumerate(strokes_):
        moved = s._replace(start_xy=verts[i], end_xy=verts[i + 1])
        out += _sampled(reach, moved, heads[i]) if moved.length_m > 1e-6 else [moved]
    return tuple(s for s in out if s.length_m > 1e-6) or (out[0],)


def _pulled_in(reach: _Reach, v: np.ndarray, h: float, contact: bool, centres: np.ndarray) -> np.ndarray:
    """The point nearest ``v`` toward a reachable anchor that the arm reaches (bisection)."""
    m = reach.maps[contact]
    nearest = centres[int(np.argmin(np.linalg.norm(centres - v, axis=1)))]
    anchors = [nearest] + [m.project(v, h, depth)[0] for depth in DETOUR_DEPTHS_M]
    good = next((a for a in anchors if reach.holds(a, h, contact)), None)
    if good is None:
        z = reach.z[contact]
        raise IKFailed(
            f"no reachable point near ({v[0]:.3f}, {v[1]:.3f}) with the sponge flat at "
            f"{np.degrees(h):.0f} deg",
            info={"target_position_m": [float(v[0]), float(v[1]), z]},
        )
    bad = v
    for _ in range(REACH_BISECTIONS):
        mid = 0.5 * (good + bad)
        if reach.holds(mid, h, contact):
            good = mid
        else:
            bad = mid
    return np.asarray(good, dtype=float)


def _sampled(reach: _Reach, s: Stroke, h0: float, again: bool = True) -> list[Stroke]:
    """The stroke, or the pieces of its detour where samples between its ends leave the reach.

    The detour's own samples are checked once more (``again``).
    """
    m = reach.maps[s.contact]
    q_start = reach.q  # the arm at the stroke's start: the detour's IK starts there again
    _, pts, heads = stroke_samples(s, h0)
    clear = m.clearance_m(pts, heads) - REACH_MARGIN_M
    bad = clear < 0.0
    band = ~bad & (clear < CHECK_BAND_M)
    if reach.trust_map:  # a crumb field: only the sample nearest the edge of each run in the band
        band &= _run_minima(np.where(band, clear, np.inf))
    for idx in np.flatnonzero(band):
        bad[idx] = not reach.ik(pts[idx], float(heads[idx]), s.contact)
    bad[0] = bad[-1] = False  # the ends are reachable (pulled in before)
    if not bad.any():
        return [s]
    keep: list[int] = [0]
    i = 1
    while i < len(pts):
        if not bad[i]:
            i += 1
            continue
        j = i
        while bool(bad[j + 1]):
            j += 1
        step = max(1, int(round(DETOUR_STEP_M / max(s.length_m / (len(pts) - 1), 1e-9))))
        keep += sorted({i - 1, *range(i, j + 1, step), j, j + 1})
        i = j + 1
    keep = sorted(set(keep) | {len(pts) - 1})
    vertices = [pts[k] for k in keep]
    reach.q = q_start
    for n, k in enumerate(keep):
        if bad[k]:
            vertices[n] = _detour_point(reach, pts[k], float(heads[k]), s.contact)
    pieces = [
        Stroke(vertices[n - 1], vertices[n], s.contact, float(heads[keep[n]])) for n in range(1, len(keep))
    ]
    if not again:
        return pieces
    out: list[Stroke] = []
    h = h0
    for piece in pieces:
        out += _sampled(reach, piece, h, again=False)
        h = piece.heading_rad
    return out


def _run_minima(values: np.ndarray) -> np.ndarray:
    """True at the smallest finite value of each run of finite values (one per run)."""
    out = np.zeros(len(values), dtype=bool)
    for i, j in true_runs(np.isfinite(values)):
        out[i + int(np.argmin(values[i : j + 1]))] = True
    return out


def _detour_point(reach: _Reach, p: np.ndarray, h: float, contact: bool) -> np.ndarray:
    """``p`` moved radially into the reach, as shallow as exact IK allows."""
    m = reach.maps[contact]
    for depth in DETOUR_DEPTHS_M:
        q = m.project(p, h, depth)[0]
        if reach.ik(q, h, contact):
            return np.asarray(q, dtype=float)
    raise IKFailed(
        f"a stroke passes ({p[0]:.3f}, {p[1]:.3f}) out of reach and no detour holds the sponge flat",
        info={"target_position_m": [float(p[0]), float(p[1]), reach.z[contact]]},
    )
