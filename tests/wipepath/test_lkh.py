import itertools
import sys

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.wipepath.local_search import improve_open_path

elkai = pytest.importorskip("elkai")

from tamp_wipe.wipepath.lkh import lkh_open_path, lkh_open_path_xy  # noqa: E402


def _length(points, seq):
    return float(np.linalg.norm(np.diff(points[seq], axis=0), axis=1).sum())


def test_open_path_is_optimal_on_a_small_instance():
    """LKH's start-to-end path equals the brute-force open-path TSP on 8 nodes."""
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 1, (8, 2))
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    seq = lkh_open_path(dist)
    brute = min(_length(pts, [0, *p, 7]) for p in itertools.permutations(range(1, 7)))
    assert seq[0] == 0 and seq[-1] == 7 and sorted(seq) == list(range(8))
    assert abs(_length(pts, seq) - brute) < 1e-5


def test_forced_pairs_stay_adjacent():
    """Each forced pair appears next to each other in the path."""
    rng = np.random.default_rng(1)
    pts = rng.uniform(0, 1, (22, 2))
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    pairs = [(1 + 2 * i, 2 + 2 * i) for i in range(10)]
    seq = lkh_open_path(dist, forced_pairs=pairs)
    pos = {n: i for i, n in enumerate(seq)}
    assert all(abs(pos[a] - pos[b]) == 1 for a, b in pairs)


def test_coordinates_path_visits_every_point_between_the_fixed_ends():
    """The coordinate mode (public Coordinates2D) returns 0 ... N-1 with every point once."""
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, (60, 2))
    seq = lkh_open_path_xy(pts)
    assert seq[0] == 0 and seq[-1] == 59 and sorted(seq) == list(range(60))


def test_only_elkais_public_api_is_called(monkeypatch):
    """No call reaches elkai's private ``_elkai`` module (both modes called it directly before)."""
    calls = []
    for cls in (elkai.DistanceMatrix, elkai.Coordinates2D):
        real = cls.solve_tsp

        def spy(self, runs=10, _real=real, _name=cls.__name__):
            calls.append((_name, runs))
            return _real(self, runs)

        monkeypatch.setattr(cls, "solve_tsp", spy)
    private, callers = elkai._elkai.solve_problem, []

    def who_calls(*args):
        callers.append(sys._getframe(1).f_globals["__name__"])
        return private(*args)

    monkeypatch.setattr(elkai._elkai, "solve_problem", who_calls)
    rng = np.random.default_rng(4)
    pts = rng.uniform(0, 1, (12, 2))
    assert sorted(lkh_open_path(np.linalg.norm(pts[:, None] - pts[None], axis=2))) == list(range(12))
    assert sorted(lkh_open_path_xy(pts)) == list(range(12))
    assert calls == [("DistanceMatrix", 1), ("Coordinates2D", 1)]
    assert set(callers) == {"elkai.types"}  # only elkai's own public classes reach the C module


def test_lkh_without_elkai_is_a_clear_error(monkeypatch):
    """Choosing 'lkh' without the extra installed names the extra and the default solver."""
    from tamp_wipe.wipepath.tsp import open_path

    monkeypatch.setitem(sys.modules, "elkai", None)
    with pytest.raises(InvalidArgument, match=r"tamp-wipe\[lkh\].*fast-tsp"):
        open_path(np.random.default_rng(5).uniform(0, 1, (10, 2)), solver="lkh")


def test_local_search_shortens_a_random_order_and_keeps_the_ends():
    """2-opt/or-opt shortens a shuffled path a lot and leaves the ends in place."""
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 1, (60, 2))
    seq = np.concatenate([[0], rng.permutation(np.arange(1, 59)), [59]])
    new = improve_open_path(pts, seq)
    assert new[0] == 0 and new[-1] == 59 and sorted(new) == list(range(60))
    assert _length(pts, new) < 0.5 * _length(pts, seq)
