"""Polylines made slidable: corners rounded with arcs, the path split at reversals; their curvature."""

from __future__ import annotations

import math

import numpy as np


def split_at_corners(
    pts: np.ndarray, corner_radius_m: float, stop_turn_deg: float
) -> list[np.ndarray]:
    """Polyline pieces to slide through without stopping: corners rounded, cusps split.

    Every turn is replaced by a circular arc of radius ``corner_radius_m`` tangent to both
    segments (smaller where the segments are short), sampled every 3 deg, so the sponge
    keeps sliding through it; turns sharper than ``stop_turn_deg`` (reversals) split the
    polyline, and the sponge stops there.

    Args:
        pts: Waypoints (M, 2) [m].
        corner_radius_m: Arc radius at corners [m] (0 keeps sharp corners).
        stop_turn_deg: Turn angle above which the sponge stops instead [deg].

    Returns:
        Densified pieces, each (K, 2) with K >= 2.
    """
    seg = np.diff(pts, axis=0)
    keep = np.hypot(seg[:, 0], seg[:, 1]) > 1e-9
    pts = np.vstack((pts[:1], pts[1:][keep]))
    if len(pts) < 2:
        return []
    pieces: list[np.ndarray] = []
    cur: list[np.ndarray] = [pts[0]]
    for i in range(1, len(pts) - 1):
        u, v = pts[i] - pts[i - 1], pts[i + 1] - pts[i]
        lu, lv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
        u, v = u / lu, v / lv
        turn = math.atan2(u[0] * v[1] - u[1] * v[0], float(u @ v))
        if abs(turn) > math.radians(stop_turn_deg):
            cur.append(pts[i])
            pieces.append(np.array(cur))
            cur = [pts[i]]
            continue
        half_tan = math.tan(0.5 * abs(turn))
        d = min(corner_radius_m * half_tan, 0.5 * lu, 0.5 * lv)
        if d < 1e-6:
            cur.append(pts[i])
            continue
        r = d / half_tan
        a, sign = pts[i] - d * u, 1.0 if turn > 0 else -1.0
        centre = a + sign * r * np.array((-u[1], u[0]))
        phi0 = math.atan2(a[1] - centre[1], a[0] - centre[0])
        n_arc = max(1, int(math.ceil(math.degrees(abs(turn)) / 3.0)))
        for k in range(n_arc + 1):
            phi = phi0 + sign * abs(turn) * k / n_arc
            cur.append(centre + r * np.array((math.cos(phi), math.sin(phi))))
    cur.append(pts[-1])
    pieces.append(np.array(cur))
    return pieces


def vertex_curvature(pts: np.ndarray) -> np.ndarray:
    """Signed curvature of a polyline at each vertex (M,) [1/m]; 0 at both ends.

    At an inner vertex turning by angle a (left positive) between segments of lengths l0 and
    l1 it is a / ((l0 + l1) / 2): 1 / r along a corner rounded by :func:`split_at_corners`.

    Args:
        pts: Vertices (M, 2) [m], no two consecutive ones equal.
    """
    k = np.zeros(len(pts))
    if len(pts) > 2:
        seg = np.diff(pts, axis=0)
        seg_len = np.hypot(seg[:, 0], seg[:, 1])
        u = seg / seg_len[:, None]
        turn = np.arctan2(u[:-1, 0] * u[1:, 1] - u[:-1, 1] * u[1:, 0], np.sum(u[:-1] * u[1:], axis=1))
        k[1:-1] = turn / (0.5 * (seg_len[:-1] + seg_len[1:]))
    return k
