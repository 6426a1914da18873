import itertools

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument, WipePathFailed
from tamp_wipe.wipepath import tsp


def _length(points, seq):
    return float(np.linalg.norm(np.diff(points[seq], axis=0), axis=1).sum())


def test_small_open_path_is_the_brute_force_optimum():
    """fast-tsp's start-to-end path equals the brute-force optimum on 9 nodes (ends fixed)."""
    pts = np.random.default_rng(0).uniform(0, 1, (9, 2))
    seq = tsp.open_path(pts)
    brute = min(_length(pts, [0, *p, 8]) for p in itertools.permutations(range(1, 8)))
    assert seq[0] == 0 and seq[-1] == 8 and sorted(seq) == list(range(9))
    assert _length(pts, seq) == pytest.approx(brute, abs=1e-4)


def test_ends_stay_fixed_where_a_closed_tour_would_join_them():
    """Start and end far apart on one side: the path still starts at 0 and ends at N-1."""
    rng = np.random.default_rng(1)
    pts = np.vstack([[0.0, 0.0], rng.uniform(0.4, 0.6, (80, 2)), [0.0, 1.0]])
    seq = tsp.open_path(pts, time_s=0.1)
    assert seq[0] == 0 and seq[-1] == 81 and sorted(seq) == list(range(82))


def test_forced_pairs_stay_adjacent():
    """Each forced pair (a stroke's two ends) is adjacent in the path."""
    pts = np.random.default_rng(2).uniform(0, 1, (62, 2))
    pairs = [(1 + 2 * i, 2 + 2 * i) for i in range(30)]
    seq = tsp.open_path(pts, forced_pairs=pairs, time_s=0.1)
    pos = {n: i for i, n in enumerate(seq)}
    assert sorted(seq) == list(range(62)) and all(abs(pos[a] - pos[b]) == 1 for a, b in pairs)


def test_a_tour_that_breaks_a_forced_pair_is_refused():
    """The result check catches a solver that dropped a forced edge."""
    with pytest.raises(WipePathFailed, match="forced edge"):
        tsp._as_open_path([0, 1, 3, 2, 4, 5], 6, [(1, 2)])


def test_many_points_are_ordered_in_blocks_along_a_hilbert_curve(monkeypatch):
    """Beyond MATRIX_MAX_NODES the blocks cover every node once, between the fixed ends, and
    the path is far shorter than the points in random order."""
    monkeypatch.setattr(tsp, "MATRIX_MAX_NODES", 200)
    pts = np.random.default_rng(3).uniform(0, 1, (700, 2))
    seq = tsp.open_path(pts, time_s=0.05)
    assert seq[0] == 0 and seq[-1] == 699 and sorted(seq) == list(range(700))
    assert _length(pts, seq) < 1.15 * 0.7124 * np.sqrt(700)  # the random-uniform TSP constant


def test_hilbert_order_visits_neighbours_together():
    """The Hilbert order of a grid moves one cell at a time."""
    g = np.array([(x, y) for x in range(8) for y in range(8)], dtype=float)
    steps = np.linalg.norm(np.diff(g[tsp.hilbert_order(g)], axis=0), axis=1)
    assert np.allclose(steps, 1.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_bad_budget_and_unknown_solver_are_refused(bad):
    """A non-positive budget or an unknown solver is an InvalidArgument."""
    pts = np.random.default_rng(4).uniform(0, 1, (10, 2))
    with pytest.raises(InvalidArgument):
        tsp.open_path(pts, time_s=bad)
    with pytest.raises(InvalidArgument, match="fast-tsp"):
        tsp.open_path(pts, solver="concorde")
