"""Exact visiting order for the shortest path through eps-disks: Held-Karp + branch and bound.

Nodes: 0 = start, 1..K = dirt centres, K+1 = end. For an order pi, write q_0..q_{K+1} for
start, the centres in order, end, and e_k for the unit direction of q_k -> q_{k+1}. Any
path with p_k = q_k + u_k, |u_k| <= r, satisfies (|v| >= e.v for |e| <= 1)

    length >= sum_k |q_{k+1} - q_k| - r * sum_{k=1..K} |e_{k-1} - e_k|  =: LB(pi),

the centre-path length minus what a disk of radius r can save at each turn. LB is a sum
of terms over consecutive triples, so a Held-Karp dynamic programme over (visited set,
previous, last) minimises it over all orders exactly; with r = 0 it is the open-path TSP
on the centres. A best-first branch and bound then enumerates orders in increasing LB,
solves the cone problem (:mod:`tamp_wipe.wipepath.socp`) for each, and stops when the
smallest remaining bound reaches the best length found: that length is then the optimum
over all orders, up to the reported gap.
"""

from __future__ import annotations

import heapq
from functools import cache
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from tamp_wipe.wipepath.socp import DiskPathSOCP, DiskPathSolution


class ExactOrderResult(NamedTuple):
    """Outcome of the exact order search.

    Attributes:
        order: Best visiting order found (dirt indices 0..K-1).
        solution: Its cone-problem solution.
        lower_bound_m: Certified lower bound on the optimum over all orders [m].
        certified: The search finished within its budgets (the bound covers every order).
        n_nodes: Branch-and-bound nodes expanded.
        n_socp: Cone problems solved.
    """

    order: tuple[int, ...]
    solution: DiskPathSolution
    lower_bound_m: float
    certified: bool
    n_nodes: int
    n_socp: int


@cache
def _masks_by_size(k: int) -> tuple[np.ndarray, ...]:
    masks = np.arange(1 << k, dtype=np.int64)
    pop = np.zeros(1 << k, dtype=np.int64)
    for i in range(k):
        pop += (masks >> i) & 1
    return tuple(masks[pop == s] for s in range(k + 1))


def turn_costs(points: np.ndarray, radius_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Edge lengths D[a, b] [m] and turn savings T[a, b, c] = r |e_ab - e_bc| [m].

    Args:
        points: (K+2, 2) start, dirt centres, end [m].
        radius_m: Disk radius r [m].

    Returns:
        D (K+2, K+2) and T (K+2, K+2, K+2). A zero-length edge gets direction 0, which
        keeps the bound valid (|v| >= e.v for any |e| <= 1).
    """
    diff = points[None, :, :] - points[:, None, :]
    dist = np.linalg.norm(diff, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(dist[..., None] > 0.0, diff / dist[..., None], 0.0)
    turn = radius_m * np.linalg.norm(unit[:, :, None, :] - unit[None, :, :, :], axis=3)
    return dist, turn


def held_karp_turn(dist: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """Forward table f[S, a, b]: cheapest LB prefix from the start over set S ending a -> b.

    Args:
        dist: (K+2, K+2) edge lengths [m].
        turn: (K+2, K+2, K+2) turn savings [m].

    Returns:
        f with shape (2^K, K+1, K+1): S a bitmask over dirt (bit i = node i+1), a the node
        before the last (0 = start), b the last node (1..K). It counts every edge of the
        prefix and the saving at every vertex before b; inf where undefined.
    """
    k = dist.shape[0] - 2
    f = np.full((1 << k, k + 1, k + 1), np.inf)
    for b in range(1, k + 1):
        f[1 << (b - 1), 0, b] = dist[0, b]
    layers = _masks_by_size(k)
    for size in range(2, k + 1):
        masks = layers[size]
        for c in range(1, k + 1):
            bit = 1 << (c - 1)
            mc = masks[(masks & bit) != 0]
            prev = f[mc ^ bit]  # (m, a, b)
            cand = (prev - turn[None, : k + 1, : k + 1, c]).min(axis=1)
            f[mc, :, c] = cand + dist[None, : k + 1, c]
    return f


def exact_order(
    centres: np.ndarray,
    start: np.ndarray,
    end: np.ndarray,
    radius_m: float,
    *,
    max_nodes: int = 20000,
    max_socps: int = 2000,
    prune_rtol: float = 1e-9,
    socp: DiskPathSOCP | None = None,
) -> ExactOrderResult:
    """Shortest path through disks over all visiting orders (K <= 16; practical to ~12).

    Args:
        centres: (K, 2) dirt centres [m].
        start: Path start (2,) [m].
        end: Path end (2,) [m].
        radius_m: Disk radius r = sqrt(eps) [m].
        max_nodes: Branch-and-bound expansion budget.
        max_socps: Cone-problem budget.
        prune_rtol: Orders whose bound is within this relative margin of the best length
            are not solved (they cannot improve it by more than that).
        socp: A :class:`DiskPathSOCP` for K disks and this radius to reuse.

    Returns:
        The best order, its solution and a certified lower bound over all orders.
    """
    centres = np.asarray(centres, dtype=float)
    k = len(centres)
    points = np.vstack([start, centres, end])
    dist, turn = turn_costs(points, radius_m)
    f = held_karp_turn(dist, turn)
    full = (1 << k) - 1
    end_node = k + 1
    if socp is None:
        from tamp_wipe.wipepath.socp import DiskPathSOCP  # Clarabel and SciPy: on first use

        socp = DiskPathSOCP(k, radius_m)

    # Heap entries: (bound, tie, cost_suffix, remaining_mask, suffix) with suffix a tuple of
    # node indices (first, second, ...); "second" is the end node for a one-node suffix.
    heap: list[tuple[float, int, float, int, tuple[int, ...]]] = []
    tie = 0
    for b in range(1, k + 1):
        rem = full & ~(1 << (b - 1))
        cost = float(dist[b, end_node])
        bound = cost + float(np.min(f[full, :, b] - turn[: k + 1, b, end_node]))
        heapq.heappush(heap, (bound, tie, cost, rem, (b,)))
        tie += 1

    best_len = np.inf
    best: tuple[tuple[int, ...], DiskPathSolution] | None = None
    socp_lbs: list[float] = []
    failed_bounds: list[float] = []
    n_nodes = n_socp = 0
    certified = True
    nodes_idx = np.arange(1, k + 1)
    while heap:
        bound, _, cost, rem, suffix = heap[0]
        if bound >= best_len * (1.0 - prune_rtol):
            break
        if n_nodes >= max_nodes or n_socp >= max_socps:
            certified = False
            break
        heapq.heappop(heap)
        n_nodes += 1
        b = suffix[0]
        c = suffix[1] if len(suffix) > 1 else end_node
        if rem == 0:
            order = tuple(node - 1 for node in suffix)
            sol = socp.solve(centres[list(order)], start, end)
            n_socp += 1
            if not sol.solved:
                certified = False
                failed_bounds.append(bound)
                continue
            socp_lbs.append(sol.lower_bound_m)
            if sol.length_m < best_len:
                best_len = sol.length_m
                best = (order, sol)
            continue
        members = nodes_idx[((rem >> (nodes_idx - 1)) & 1) == 1]
        # Children: a new first node a in rem, placed before b. The child's prefix runs
        # from the start over all of rem and ends at a (f[rem, ., a]).
        child_cost = cost + dist[members, b] - turn[members, b, c]
        tail = np.min(f[rem][:, members] - turn[: k + 1, members, b], axis=0)
        child_bound = child_cost + tail
        limit = best_len * (1.0 - prune_rtol)
        for a, cc, cb in zip(members.tolist(), child_cost.tolist(), child_bound.tolist(), strict=True):
            if cb < limit:
                heapq.heappush(heap, (cb, tie, cc, rem & ~(1 << (a - 1)), (a, *suffix)))
                tie += 1

    if best is None:  # every solve failed or no budget: fall back to the given order
        certified = False
        order = tuple(range(k))
        sol = socp.solve(centres[list(order)], start, end)
        n_socp += 1
        best = (order, sol)
    remaining = heap[0][0] if heap else np.inf
    lower = min([remaining, *failed_bounds, *socp_lbs, best[1].length_m])
    return ExactOrderResult(best[0], best[1], float(lower), certified, n_nodes, n_socp)
