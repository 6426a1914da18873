from importlib.metadata import EntryPoint

import numpy as np
import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.registry import PluginLoadError
from tamp_wipe.wipepath import (
    DEFAULT_EPSILON,
    FORMULATION_CLASSES,
    FORMULATIONS,
    Formulation,
    PathProblem,
    PathSolution,
    UnknownFormulation,
    get_formulation,
    load_formulations,
    plan_wipe_path,
)
from tamp_wipe.wipepath.registry import GROUP


class Straight(Formulation):
    name = "straight"
    summary = "start to end, one segment"

    def solve(self, problem: PathProblem) -> PathSolution:
        wp = np.vstack([problem.start_xy, problem.end_xy])
        return PathSolution(wp, np.ones(1, dtype=bool), (0, 1), "drawn", True, 0.0)


class StraightAgain(Straight):
    pass


class First(Straight):
    name = "first"
    rank = 1


class Pressing(Straight):
    name = "pressing"
    reach_by_contact = True


def ep(name, target):
    return EntryPoint(name=name, value=f"{__name__}:{target}", group=GROUP)


def test_installed_formulations_keep_the_papers_order():
    """FORMULATIONS lists the shipped six in the order reports and plots use."""
    assert FORMULATIONS[:6] == ("baseline", "strict", "threshold", "objective", "ordered", "coverage")
    assert tuple(FORMULATION_CLASSES) == FORMULATIONS


def test_default_epsilon_comes_from_the_classes():
    """DEFAULT_EPSILON holds the formulations that use eps, with the paper's values."""
    assert dict(DEFAULT_EPSILON) == {"strict": 1e-4, "threshold": 5e-4, "ordered": 1e-4}


def test_every_installed_formulation_declares_itself():
    """Each registered class has its key as name and a one-line summary."""
    for name, cls in FORMULATION_CLASSES.items():
        assert cls.name == name and cls.summary and "\n" not in cls.summary


def test_loads_formulations_by_name_in_rank_order():
    """Entry points load to their classes; a lower rank comes first whatever the entry order."""
    got = load_formulations([ep("straight", "Straight"), ep("first", "First")])
    assert got == {"first": First, "straight": Straight} and list(got) == ["first", "straight"]


def test_duplicate_formulations_are_rejected():
    """Two entry points with one name raise, naming both targets."""
    with pytest.raises(PluginLoadError, match="formulation 'straight' is registered twice"):
        load_formulations([ep("straight", "Straight"), ep("straight", "StraightAgain")])


def test_key_must_equal_the_formulations_name():
    """An entry point whose key is not the class's name raises."""
    with pytest.raises(PluginLoadError, match="loads formulation named 'straight'"):
        load_formulations([ep("line", "Straight")])


def test_formulation_load_error_names_the_entry_point():
    """An import failure is re-raised with the entry point's name."""
    bad = EntryPoint(name="broken", value="no_such_module_xyz:F", group=GROUP)
    with pytest.raises(PluginLoadError, match="formulation entry point 'broken'"):
        load_formulations([bad])


def test_non_formulation_is_rejected():
    """An entry point that is not a Formulation subclass raises."""
    with pytest.raises(PluginLoadError, match="is not a Formulation class"):
        load_formulations([ep("ep", "ep")])


def test_unknown_formulation_is_an_invalid_argument_listing_the_names():
    """get_formulation of an unknown name lists the valid ones (InvalidArgument: exit 2)."""
    with pytest.raises(UnknownFormulation, match="valid: first, straight") as e:
        get_formulation("nope", load_formulations([ep("first", "First"), ep("straight", "Straight")]))
    assert isinstance(e.value, InvalidArgument)


def test_plan_wipe_path_dispatches_through_the_registry(monkeypatch, start, end):
    """plan_wipe_path solves with the registered class and measures its path itself."""
    import tamp_wipe.wipepath.planner as planner

    table = load_formulations([ep("straight", "Straight"), ep("pressing", "Pressing")])
    monkeypatch.setattr(planner, "get_formulation", lambda name: get_formulation(name, table))
    dirt = np.array([[0.7, 0.06]])  # on the segment, > 10 cm from both ends: reached by contact only
    p = plan_wipe_path("straight", dirt, start, end)
    q = plan_wipe_path("pressing", dirt, start, end)
    assert p.formulation == "straight" and p.status == "drawn" and p.epsilon is None
    assert p.length_m == pytest.approx(float(np.linalg.norm(end - start)))
    assert p.pct_reached == 0.0 and q.pct_reached == 100.0
    assert q.info["reached_rule"].startswith("waypoint or pressing segment")
