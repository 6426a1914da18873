"""The reach pull-back: stroke vertices the arm cannot reach move toward the dirt (strokes get shorter)."""

from __future__ import annotations

import numpy as np

from tamp_wipe.core.errors import IKFailed
from tamp_wipe.core.scene import DirtPatch
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.operators.geometry import TRANSIT_HEIGHT_M, sponge_ik
from tamp_wipe.operators.strokes import Stroke

REACH_BISECTIONS = 8
"""Bisection steps when pulling a stroke end back into the arm's reach."""


def within_reach(
    context: RefineContext,
    strokes: tuple[Stroke, ...],
    surface_z_m: float,
    dirt: tuple[DirtPatch, ...],
) -> tuple[Stroke, ...]:
    """The strokes with every unreachable vertex pulled back into reach.

    A vertex the arm cannot reach (sponge flat at the vertex's heading, on the surface or
    :data:`~tamp_wipe.operators.geometry.TRANSIT_HEIGHT_M` above it on a lifted stroke)
    moves toward the nearest dirt centre by bisection. IK runs vertex after vertex from the
    context's configuration, each from the last solution.

    Args:
        context: The refinement context (IK, the arm's configuration).
        strokes: The contact plan's strokes, at least one.
        surface_z_m: Height of the surface top [m].
        dirt: The patches the strokes wipe (the anchors), at least one.

    Returns:
        The strokes, those that shrink to nothing dropped (the first kept if all do).
    """
    strokes_ = list(strokes)
    verts = [strokes_[0].start_xy] + [s.end_xy for s in strokes_]
    heads = [strokes_[0].heading_rad] + [s.heading_rad for s in strokes_]
    lift = [strokes_[0].contact] + [s.contact for s in strokes_]
    centres = np.array([(d.x_m, d.y_m) for d in dirt])
    q = context.q
    for k, (v, h) in enumerate(zip(verts, heads, strict=True)):
        z = surface_z_m + (0.0 if lift[k] else TRANSIT_HEIGHT_M)
        try:
            q = sponge_ik(context, np.array([v[0], v[1], z]), h, q_init=q).q
            continue
        except IKFailed:
            pass
        anchor = centres[int(np.argmin(np.linalg.norm(centres - v, axis=1)))]
        good, bad = anchor, v
        q_good = sponge_ik(context, np.array([*anchor, z]), h, q_init=q).q
        for _ in range(REACH_BISECTIONS):
            mid = 0.5 * (good + bad)
            try:
                q_good = sponge_ik(context, np.array([*mid, z]), h, q_init=q_good).q
                good = mid
            except IKFailed:
                bad = mid
        verts[k], q = good, q_good
    out = [s._replace(start_xy=verts[i], end_xy=verts[i + 1]) for i, s in enumerate(strokes_)]
    return tuple(s for s in out if s.length_m > 1e-6) or (out[0],)
