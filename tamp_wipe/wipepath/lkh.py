"""Open-path TSP with fixed ends (and optionally forced edges) solved by LKH-3 via elkai.

Optional: ``pip install 'tamp-wipe[lkh]'``, chosen with ``WipePathConfig(tsp_solver="lkh")``
(the default solver is fast-tsp, :mod:`tamp_wipe.wipepath.tsp`). LKH-3 (K. Helsgaun) is
distributed through the ``elkai`` wheel. Licence: LKH is free for academic and
non-commercial use only; commercial use needs the author's permission, and elkai's own
licence applies the same restriction. See tamp_wipe/wipepath/README.md.

Only elkai's public API is called (``DistanceMatrix.solve_tsp`` and
``Coordinates2D.solve_tsp``, one run each), so LKH runs with its own defaults (MAX_TRIALS
= N, a subgradient ascent of N/2 periods): slower than tuned, the same or shorter tours.

The open path 0 -> ... -> N-1 is a closed tour in which the edge (N-1, 0) is forced;
forcing is done by giving forced edges a weight so negative that any tour without one
costs more than any tour with all of them. LKH works on integer weights, so distances are
scaled to integers: LKH multiplies them by its PRECISION (100) into C ints, so the forced
weight, which must exceed N times the longest edge, stays below 1e7 and an edge's
resolution is 1e-7 * (N + 2) of the longest edge (about 0.1 mm for 1000 nodes on the
table); the cone solve and local search after it work in floating point.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument, WipePathFailed

LICENCE_NOTE = (
    "LKH-3 via elkai: free for academic and non-commercial use only "
    "(commercial use needs K. Helsgaun's permission; elkai carries the same restriction)."
)


def _elkai() -> Any:
    """The ``elkai`` module.

    Raises:
        InvalidArgument: elkai is not installed (``pip install 'tamp-wipe[lkh]'``).
    """
    try:
        import elkai
    except ImportError:
        raise InvalidArgument(
            "tsp_solver 'lkh' needs elkai (LKH-3, non-commercial use only): "
            "pip install 'tamp-wipe[lkh]', or use the default tsp_solver 'fast-tsp'"
        ) from None
    return elkai


def _solve_lkh(weights: np.ndarray) -> list[int]:
    """Closed tour (0-based node list, each node once) of the integer weight matrix."""
    tour = _elkai().DistanceMatrix(weights.tolist()).solve_tsp(runs=1)
    return [int(t) for t in tour[:-1]]  # the public call repeats the first node at the end


def lkh_open_path(
    dist: np.ndarray,
    *,
    forced_pairs: Sequence[tuple[int, int]] = (),
) -> list[int]:
    """Shortest-found path 0 -> all nodes -> N-1 over a symmetric distance matrix.

    Args:
        dist: (N, N) symmetric non-negative distances [m]; node 0 is the start and
            node N-1 the end.
        forced_pairs: Node pairs that must be adjacent in the path (e.g. the two ends of a
            wiping stroke); pairs must be disjoint and not contain 0 or N-1.

    Returns:
        The node sequence, 0 first and N-1 last.

    Raises:
        WipePathFailed: LKH returned a tour that breaks a forced edge.
        InvalidArgument: elkai is not installed.
    """
    n = len(dist)
    if n <= 3 and not forced_pairs:
        return list(range(n))
    longest = float(np.max(dist)) or 1.0
    # LKH multiplies weights by PRECISION (100) into C ints: keep |weight| <= 1e7.
    scale = min(1e6, 1e7 / (n + 2)) / longest
    weights = np.rint(dist * scale).astype(np.int64)
    big = int(weights.max()) * (n + 1) + 1
    forced = [(0, n - 1), *forced_pairs]
    for a, b in forced:
        weights[a, b] = weights[b, a] = -big
    np.fill_diagonal(weights, 0)
    tour = _solve_lkh(weights)
    i = tour.index(0)
    tour = tour[i:] + tour[:i]
    if tour[1] == n - 1:
        tour = [0] + tour[1:][::-1]
    pos = {node: j for j, node in enumerate(tour)}
    if len(pos) != n or tour[-1] != n - 1:
        raise WipePathFailed(f"LKH returned an invalid tour for {n} nodes")
    for a, b in forced_pairs:
        if abs(pos[a] - pos[b]) != 1:
            raise WipePathFailed(f"LKH tour broke forced edge ({a}, {b})")
    return tour


def _cut_closed_tour(points: np.ndarray, cycle: list[int]) -> list[int]:
    """The open path 0 -> cycle (cut at one edge, either way round) -> N-1 that is shortest."""
    n = len(points)
    c = np.asarray(cycle)
    nxt = np.roll(c, -1)
    p, s, e = points[c], points[0], points[n - 1]
    gain = np.linalg.norm(points[nxt] - p, axis=1)  # the edge (c[i], c[i+1]) dropped
    # forward: start -> c[i+1] ... c[i] -> end; backward: start -> c[i] ... c[i+1] -> end
    fwd = np.linalg.norm(points[nxt] - s, axis=1) + np.linalg.norm(p - e, axis=1) - gain
    bwd = np.linalg.norm(p - s, axis=1) + np.linalg.norm(points[nxt] - e, axis=1) - gain
    i = int(np.argmin(np.minimum(fwd, bwd)))
    if fwd[i] <= bwd[i]:
        body = np.concatenate([c[i + 1:], c[: i + 1]])
    else:
        body = np.concatenate([c[: i + 1][::-1], c[i + 1:][::-1]])
    return [0, *body.tolist(), n - 1]


def lkh_open_path_xy(points: np.ndarray) -> list[int]:
    """Open path 0 -> all points -> N-1 for many points: LKH-3 on coordinates.

    The explicit matrix of :func:`lkh_open_path` grows with N^2 (25 million weights at 5000
    dirt); on coordinates (``EUC_2D``) it does not. elkai's LKH cannot fix an edge on
    coordinates, so the closed tour of the inner points is cut where joining its ends to
    the fixed start and end costs least (the local search after it polishes the seam).

    Args:
        points: (N, 2) positions [m]: the start, the points to visit, the end.

    Returns:
        The node sequence, 0 first and N-1 last.

    Raises:
        WipePathFailed: LKH returned an invalid tour.
        InvalidArgument: elkai is not installed.
    """
    n = len(points)
    inner = np.asarray(points[1 : n - 1], dtype=float)
    if len(inner) <= 3:
        return list(range(n))
    um = np.rint(inner * 1e6)  # EUC_2D rounds distances to integers: micrometres
    coords = {str(i + 1): (float(x), float(y)) for i, (x, y) in enumerate(um)}
    names = _elkai().Coordinates2D(coords).solve_tsp(runs=1)[:-1]
    cycle = [int(t) for t in names]  # 1-based: node i+1 of points
    if sorted(cycle) != list(range(1, n - 1)):
        raise WipePathFailed(f"LKH returned an invalid tour for {len(inner)} points")
    return _cut_closed_tour(np.asarray(points, dtype=float), cycle)
