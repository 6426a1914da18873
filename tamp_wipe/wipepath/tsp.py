"""Open-path TSP with fixed ends and forced edges: the visiting orders of ``ordered`` and ``coverage``.

:func:`open_path` orders points from a fixed start (node 0) to a fixed end (node N-1),
keeping given pairs of nodes adjacent (the two ends of a stroke). Two solvers
(``WipePathConfig.tsp_solver``):

* ``"fast-tsp"`` (default; MIT licence): fast-tsp's local search (Or-opt and
  Lin-Kernighan moves over alpha-nearness candidates) for a wall-time budget. On the
  ``ordered`` formulation's paths it matches LKH-3 at 200 dirt and beats its coordinate
  mode at 1000 (``benchmarks/tsp_solvers.py``). Its random search is seeded from the
  clock: two runs can return different orders of the same quality.
* ``"lkh"``: LKH-3 through elkai (:mod:`tamp_wipe.wipepath.lkh`), an optional extra
  (``pip install 'tamp-wipe[lkh]'``) for academic and non-commercial use only.

fast-tsp takes a symmetric matrix of 16-bit integer weights. The path is a closed tour in
which the edge (N-1, 0) and the forced pairs weigh 0 and every other edge ``PENALTY``
plus its length (scaled to at most ``PENALTY``): dropping a forced edge for any other
then costs at least one penalty more than any length it saves, so local search keeps
them (checked on the result). Lengths resolve to 1/32767 of the points' extent (about
35 um on the table); the cone solve and local search after the order work in floating
point. The matrix takes 2 bytes per pair, so beyond ``MATRIX_MAX_NODES`` nodes (and no
forced pairs) the nodes are cut into blocks along a Hilbert curve, each solved alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from tamp_wipe.core.errors import InvalidArgument, WipePathFailed
from tamp_wipe.wipepath.config import TSP_SOLVERS

PENALTY = 32767
"""Weight added to every edge that is not forced (and the largest scaled length)."""

MATRIX_MAX_NODES = 12_000
"""Most nodes given to fast-tsp (its weight matrix: 2 bytes per pair, 288 MB here)."""


def default_time_s(n: int) -> float:
    """fast-tsp's wall-time budget for ``n`` nodes [s]: 0.05 s + 0.6 ms per node, at most 2 s."""
    return min(2.0, 0.05 + 6e-4 * n)


def open_path(
    points: np.ndarray,
    *,
    forced_pairs: Sequence[tuple[int, int]] = (),
    solver: str = "fast-tsp",
    time_s: float | None = None,
    lkh_coordinates_min: int = 500,
) -> list[int]:
    """A short path 0 -> every node -> N-1 through ``points``.

    Args:
        points: (N, 2) positions [m]: the start, the nodes to visit, the end.
        forced_pairs: Node pairs that must be adjacent (disjoint, without 0 or N-1).
        solver: ``"fast-tsp"`` or ``"lkh"`` (:data:`TSP_SOLVERS`).
        time_s: fast-tsp's budget [s] (None: :func:`default_time_s`); LKH ignores it.
        lkh_coordinates_min: With ``"lkh"`` and no forced pairs, from this many nodes LKH
            gets the coordinates instead of the distance matrix.

    Returns:
        The node sequence, 0 first and N-1 last, each node once.

    Raises:
        InvalidArgument: Unknown solver, a bad budget, or ``"lkh"`` without elkai.
        WipePathFailed: The solver's tour breaks a forced pair.
    """
    pts = np.asarray(points, dtype=float)
    n = len(pts)
    if solver not in TSP_SOLVERS:
        raise InvalidArgument(f"unknown tsp_solver {solver!r} (solvers: {', '.join(TSP_SOLVERS)})")
    if time_s is not None and not (math.isfinite(time_s) and time_s > 0.0):
        raise InvalidArgument(f"tsp time budget must be a positive number of seconds, got {time_s!r}")
    if n <= 3 and not forced_pairs:
        return list(range(n))
    if solver == "lkh":
        from tamp_wipe.wipepath.lkh import lkh_open_path, lkh_open_path_xy

        if not forced_pairs and n >= lkh_coordinates_min:
            return lkh_open_path_xy(pts)
        dist = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
        return lkh_open_path(dist, forced_pairs=forced_pairs)
    if n > MATRIX_MAX_NODES and not forced_pairs:
        return _blocked_path(pts, time_s)
    tour = _fast_tsp_tour(pts, forced_pairs, default_time_s(n) if time_s is None else time_s)
    return _as_open_path(tour, n, forced_pairs)


def weights(points: np.ndarray, forced_pairs: Sequence[tuple[int, int]] = ()) -> np.ndarray:
    """fast-tsp's (N, N) uint16 weights: forced edges and (0, N-1) 0, others PENALTY + length."""
    n = len(points)
    extent = float(np.hypot(*np.ptp(points, axis=0))) or 1.0  # >= every distance
    scale = PENALTY / extent
    w = np.empty((n, n), dtype=np.uint16)
    for i in range(0, n, 1024):  # in blocks: a float matrix of 12000 nodes would take 1 GB
        d = np.linalg.norm(points[i : i + 1024, None, :] - points[None, :, :], axis=2)
        w[i : i + 1024] = np.minimum(np.rint(d * scale), PENALTY) + PENALTY
    for a, b in [(0, n - 1), *forced_pairs]:
        w[a, b] = w[b, a] = 0
    np.fill_diagonal(w, 0)
    return w


def _fast_tsp_tour(points: np.ndarray, forced_pairs: Sequence[tuple[int, int]], time_s: float) -> list[int]:
    import fast_tsp

    return [int(t) for t in fast_tsp.find_tour(weights(points, forced_pairs), duration_seconds=time_s)]


def _as_open_path(tour: list[int], n: int, forced_pairs: Sequence[tuple[int, int]]) -> list[int]:
    """The closed tour cut at its edge (N-1, 0), from 0 to N-1; checked.

    Raises:
        WipePathFailed: Not a tour of the N nodes, or one that breaks a forced edge.
    """
    if sorted(tour) != list(range(n)):
        raise WipePathFailed(f"the TSP solver returned an invalid tour for {n} nodes")
    i = tour.index(0)
    path = tour[i:] + tour[:i]
    if path[1] == n - 1:
        path = [0] + path[1:][::-1]
    if path[-1] != n - 1:
        raise WipePathFailed(f"the TSP solver's tour of {n} nodes does not end at node {n - 1}")
    pos = {node: j for j, node in enumerate(path)}
    for a, b in forced_pairs:
        if abs(pos[a] - pos[b]) != 1:
            raise WipePathFailed(f"the TSP solver's tour broke the forced edge ({a}, {b})")
    return path


def _blocked_path(points: np.ndarray, time_s: float | None) -> list[int]:
    """Many nodes: blocks along a Hilbert curve, each block's open path solved by fast-tsp.

    The inner nodes, sorted along the curve, are cut into blocks of ``MATRIX_MAX_NODES // 2``;
    a block's path runs from where the previous one ended to its last node on the curve
    (the last block's to N-1).
    """
    n = len(points)
    curve = 1 + hilbert_order(points[1 : n - 1])
    size = MATRIX_MAX_NODES // 2
    path = [0]
    for k in range(0, len(curve), size):
        block = curve[k : k + size]
        last = k + size >= len(curve)
        nodes = np.concatenate([[path[-1]], block[:-1] if not last else block,
                                [block[-1] if not last else n - 1]])
        sub = _fast_tsp_tour(points[nodes], (), default_time_s(len(nodes)) if time_s is None else time_s)
        path += [int(nodes[j]) for j in _as_open_path(sub, len(nodes), ())[1:]]
    return path


def hilbert_order(points: np.ndarray, order: int = 16) -> np.ndarray:
    """Indices of ``points`` (M, 2) sorted along a Hilbert curve over their bounding box."""
    lo = points.min(axis=0)
    span = float(np.max(np.ptp(points, axis=0))) or 1.0
    side = 1 << order
    xy = np.minimum(((points - lo) / span * (side - 1)).astype(np.int64), side - 1)
    x, y = xy[:, 0].copy(), xy[:, 1].copy()
    d = np.zeros(len(points), dtype=np.int64)
    s = side >> 1
    while s > 0:  # the classic xy -> d conversion, vectorised
        rx = ((x & s) > 0).astype(np.int64)
        ry = ((y & s) > 0).astype(np.int64)
        d += s * s * ((3 * rx) ^ ry)
        turn = ry == 0
        flip = turn & (rx == 1)
        x, y = np.where(flip, s - 1 - x, x), np.where(flip, s - 1 - y, y)
        x, y = np.where(turn, y, x), np.where(turn, x, y)
        s >>= 1
    return np.argsort(d, kind="stable")
