"""``ordered`` itself: the path through every eps-disk, its certificate, the search beyond the exact limit."""

import math
from dataclasses import replace

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.wipepath import WipePathConfig
from tamp_wipe.wipepath.formulation import PathProblem
from tamp_wipe.wipepath.ordered import Ordered, plan_ordered
from tamp_wipe.wipepath.socp import DiskPathSOCP

EPS = 1e-4


def _length(wp: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(wp, axis=0), axis=1)))


def _check_path(out, dirt, start, end, eps=EPS):
    """Start and end as given, one waypoint in each dirt's disk in the order given."""
    wp = out.waypoints
    assert np.allclose(wp[0], start) and np.allclose(wp[-1], end) and len(wp) == len(dirt) + 2
    assert sorted(out.order) == list(range(len(dirt)))
    gaps = np.linalg.norm(wp[1:-1] - dirt[list(out.order)], axis=1)
    assert np.all(gaps <= math.sqrt(eps) + 1e-6)


def _best_length(dirt, start, end, order, eps=EPS):
    return DiskPathSOCP(len(dirt), math.sqrt(eps)).solve(dirt[list(order)], start, end).length_m


def test_the_exact_search_is_certified_with_its_gap_and_counts(start, end, random_dirt):
    dirt = random_dirt(12, 6)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig())
    _check_path(out, dirt, start, end)
    length = _length(out.waypoints)
    assert out.solved and out.optimal and out.status == "Solved"
    assert out.lower_bound_m <= length + 1e-9
    assert out.info["gap"] == pytest.approx(length / out.lower_bound_m - 1, abs=1e-9)
    assert out.info["certified"] and out.info["socp_solves"] >= 1 and out.info["bb_nodes"] >= 1
    assert out.solve_time_s > 0.0
    assert length == pytest.approx(_best_length(dirt, start, end, out.order), abs=1e-9)


def test_an_exhausted_budget_is_not_optimal(start, end, random_dirt):
    dirt = random_dirt(5, 7)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig(certify_max_nodes=1, certify_max_socps=1))
    _check_path(out, dirt, start, end)
    assert out.solved and not out.optimal and not out.info["certified"]


def test_a_certified_gap_above_the_tolerance_is_not_optimal(start, end, random_dirt):
    """optimality_rtol 0 and a gap of rounding size: still optimal only if the gap is exactly 0."""
    dirt = random_dirt(12, 6)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig())
    strict = plan_ordered(dirt, start, end, EPS, WipePathConfig(optimality_rtol=0.0))
    assert strict.optimal == (out.info["gap"] <= 0.0)
    assert out.info["gap"] >= 0.0


def test_beyond_the_exact_limit_the_centres_search_only_keeps_improvements(start, end, random_dirt):
    """order_search='centres': never below the exact optimum, the cone optimum for its order, counted."""
    dirt = random_dirt(3, 7)
    best = plan_ordered(dirt, start, end, EPS, WipePathConfig())
    cfg = WipePathConfig(exact_max_dirt=3, order_search="centres", local_search_rounds=5)
    out = plan_ordered(dirt, start, end, EPS, cfg)
    _check_path(out, dirt, start, end)
    length = _length(out.waypoints)
    assert length >= _length(best.waypoints) - 1e-9 and not out.optimal and math.isnan(out.lower_bound_m)
    assert length == pytest.approx(_best_length(dirt, start, end, out.order), abs=1e-9)
    info = out.info
    assert info["order_search"] == "centres" and info["tsp_solver"] == "fast-tsp" and not info["certified"]
    assert 1 <= info["socp_solves"] <= 1 + cfg.local_search_rounds
    assert 0 <= info["local_search_rounds"] <= info["socp_solves"] - 1
    assert info["first_socp_time_s"] > 0.0 and info["local_search_time_s"] >= 0.0
    assert info["tsp_time_s"] > 0.0
    assert math.isnan(info["gap"])


def test_the_centres_search_keeps_an_order_it_cannot_improve():
    """Dirt on the line from start to end: the straight path, in line order, and no round of search."""
    dirt = np.array([[0.4, 0.0], [0.5, 0.0], [0.6, 0.0], [0.7, 0.0]])
    start, end = np.array([0.3, 0.0]), np.array([0.8, 0.0])
    cfg = WipePathConfig(exact_max_dirt=2, order_search="centres")
    out = plan_ordered(dirt, start, end, EPS, cfg)
    assert out.order == (0, 1, 2, 3) and out.info["local_search_rounds"] == 0
    assert out.info["socp_solves"] == 1  # the first solve; the search found no move to try
    assert _length(out.waypoints) == pytest.approx(0.5, abs=1e-6)
    assert "fast-tsp" in out.info["order_method"]


def _clustered():
    rng = np.random.default_rng(16)
    return np.column_stack([rng.uniform(0.5, 0.7, 6), rng.uniform(-0.1, 0.1, 6)])


def test_the_centres_search_shortens_the_tsp_order_on_large_disks(start, end):
    """5 cm disks: the centres' tour is not the best order for the disks; one round shortens it."""
    dirt, eps = _clustered(), 2.5e-3

    def run(rounds):
        cfg = WipePathConfig(exact_max_dirt=2, order_search="centres", local_search_rounds=rounds)
        return plan_ordered(dirt, start, end, eps, cfg)

    plain, one, many = run(0), run(1), run(5)
    best = plan_ordered(dirt, start, end, eps, WipePathConfig())
    for out in (plain, one, many):
        _check_path(out, dirt, start, end, eps)
        best_for_order = _best_length(dirt, start, end, out.order, eps)
        assert _length(out.waypoints) == pytest.approx(best_for_order, abs=1e-9)
    assert plain.info["socp_solves"] == 1 and plain.info["local_search_rounds"] == 0
    assert one.info["local_search_rounds"] == 1 and one.info["socp_solves"] == 2
    assert _length(one.waypoints) < _length(plain.waypoints) - 1e-6
    assert _length(best.waypoints) - 1e-9 <= _length(many.waypoints) <= _length(one.waypoints) + 1e-12
    r = many.info["local_search_rounds"]
    assert r >= 1 and many.info["socp_solves"] in (1 + r, 2 + r)


def test_the_disk_lower_bound_beyond_the_exact_limit_gives_the_gap(start, end, random_dirt):
    dirt = random_dirt(7, 4)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig(exact_max_dirt=2, disk_lower_bound=True))
    _check_path(out, dirt, start, end)
    length = _length(out.waypoints)
    exact = plan_ordered(dirt, start, end, EPS, WipePathConfig())
    assert 0.0 < out.lower_bound_m <= _length(exact.waypoints) + 1e-9
    assert out.info["gap"] == pytest.approx(length / out.lower_bound_m - 1.0)
    assert not out.optimal and out.info["order_search"] == "disks" and out.info["disk_rounds"] >= 1


def test_the_formulation_reports_the_outcome_with_every_step_in_contact(start, end, random_dirt):
    dirt = random_dirt(12, 5)
    problem = PathProblem(dirt_xy=dirt, start_xy=start, end_xy=end, epsilon=EPS, config=WipePathConfig())
    sol = Ordered().solve(problem)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig())
    assert np.allclose(sol.waypoints, out.waypoints) and sol.order == out.order
    assert sol.contact.dtype == bool and sol.contact.shape == (len(dirt) + 1,) and sol.contact.all()
    assert sol.solved and sol.optimal and sol.status == "Solved"
    assert sol.lower_bound_m == pytest.approx(out.lower_bound_m) and sol.solve_time_s > 0.0
    assert sol.info["gap"] == out.info["gap"] and isinstance(sol.info["solve_time_covers"], str)
    with pytest.raises(InvalidArgument, match="eps"):
        Ordered().solve(replace(problem, epsilon=None))


def test_a_short_path_is_certified_too():
    """A 10 cm problem (its bound below 1 m): certified optimal, and the disk bound's gap finite."""
    dirt = np.array([[0.52, 0.03], [0.58, -0.03], [0.55, 0.05]])
    start, end = np.array([0.5, 0.0]), np.array([0.6, 0.0])
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig())
    assert out.lower_bound_m < 1.0 and out.optimal and math.isfinite(out.info["gap"])
    bound = plan_ordered(dirt, start, end, EPS, WipePathConfig(exact_max_dirt=2, disk_lower_bound=True))
    assert 0.0 < bound.lower_bound_m < 1.0 and 0.0 <= bound.info["gap"] < 0.5


@pytest.mark.parametrize("budget", [{"certify_max_nodes": 1}, {"certify_max_socps": 1}])
def test_each_budget_of_the_exact_search_is_honoured(start, end, random_dirt, budget):
    dirt = random_dirt(5, 7)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig(**budget))
    assert not out.optimal and out.info["certified"] is False


def test_exactly_exact_max_dirt_dirt_are_ordered_exactly(start, end, random_dirt):
    dirt = random_dirt(4, 4)
    out = plan_ordered(dirt, start, end, EPS, WipePathConfig(exact_max_dirt=4))
    assert out.info["certified"] is True and "bb_nodes" in out.info and "exact" in out.info["order_method"]


def test_the_times_reported_add_up_within_the_wall_time(start, end, random_dirt, caplog):
    """Each part's time is within the whole solve's, which is within the caller's wall time."""
    import logging
    import time

    dirt = random_dirt(3, 7)
    for cfg in (WipePathConfig(exact_max_dirt=3), WipePathConfig(exact_max_dirt=3, order_search="centres")):
        t0 = time.perf_counter()
        with caplog.at_level(logging.INFO, logger="tamp_wipe.wipepath.ordered"):
            out = plan_ordered(dirt, start, end, EPS, cfg)
        wall = time.perf_counter() - t0
        info = out.info
        assert 0.0 < out.solve_time_s <= wall
        keys = ("first_socp_time_s", "local_search_time_s") if cfg.order_search == "centres" else (
            "disk_search_time_s",)
        parts = [info["tsp_time_s"]] + [info[k] for k in keys]
        assert all(0.0 <= p for p in parts) and sum(parts) <= out.solve_time_s + 1e-9
        assert info["certified"] is False and not out.optimal
        assert any("7 dirt" in r.getMessage() and "fast-tsp" in r.getMessage() for r in caplog.records)
        caplog.clear()
    assert isinstance(info["socp_solves"], int)


def test_the_disk_search_reports_its_rounds_kicks_and_solves(start, end, random_dirt):
    out = plan_ordered(random_dirt(3, 7), start, end, EPS, WipePathConfig(exact_max_dirt=3))
    info = out.info
    assert info["disk_rounds"] >= 1 and info["disk_kicks"] >= 0 and info["socp_solves"] >= 1
    assert isinstance(info["disk_kicks"], int) and "fast-tsp" in info["order_method"]
