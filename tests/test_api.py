"""The public API: names importable from ``tamp_wipe``, CLI defaults, the typed report and its JSON."""

from __future__ import annotations

import ast
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import tamp_wipe
from tamp_wipe import DOMAINS_DIR
from tamp_wipe.cli import main
from tamp_wipe.commands._common import _clean
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.report import SCHEMA_VERSION, SolveReport
from tamp_wipe.task import problem_to_pddl

PROBLEMS = DOMAINS_DIR / "wipe" / "problems"
NOT_IN_GOAL = """(define (problem nothing-asked) (:domain wipe)
  (:objects table - surface d1 - dirt)
  (:init (on d1 table) (dirty d1) (= (x d1) 0.6) (= (y d1) 0.1) (= (radius d1) 0.02))
  (:goal (and)))
"""


@pytest.fixture(scope="module")
def quick_report() -> dict:
    """``run_solve``'s JSON object for a problem whose goal asks nothing (a real world, no plan)."""
    from tamp_wipe.loop.run import run_solve
    from tamp_wipe.task.problem_io import parse_problem

    problem = parse_problem(NOT_IN_GOAL, "nothing.pddl")
    return run_solve(problem, SolveConfig(observer="oracle", rounds=1))


def test_every_public_name_imports_from_the_package_and_the_stub_lists_the_same():
    """``tamp_wipe.solve`` & co. resolve lazily; ``__init__.pyi`` names exactly the API's names."""
    from tamp_wipe import api

    for name in api.__all__:
        assert getattr(tamp_wipe, name) is getattr(api, name)
        assert name in tamp_wipe.__all__
    stub = ast.parse((Path(tamp_wipe.__file__).parent / "__init__.pyi").read_text(encoding="utf-8"))
    imported = {a.asname for n in ast.walk(stub)
                if isinstance(n, ast.ImportFrom) and n.module == "tamp_wipe.api" for a in n.names}
    assert imported == set(api.__all__)
    with pytest.raises(AttributeError):
        tamp_wipe.no_such_name  # noqa: B018


def test_solve_config_defaults_are_the_clis():
    """SolveConfig() is the camera observer with 5 rounds, as `tamp-wipe solve` without options."""
    from tamp_wipe.cli import build_parser
    from tamp_wipe.commands.solve import solve_config

    config = SolveConfig()
    assert (config.observer, config.rounds) == ("camera", 5)
    args = build_parser().parse_args(["solve", "p.pddl"])
    assert solve_config(args) == config
    oracle = solve_config(build_parser().parse_args(["solve", "p.pddl", "--oracle"]))
    assert (oracle.observer, oracle.rounds) == ("oracle", 1)
    given = solve_config(build_parser().parse_args(
        ["solve", "p.pddl", "--oracle", "--rounds", "3", "--seed", "7", "--force-limit", "3",
         "--epsilon", "2e-4", "--wipe-speed", "0.05", "--no-motion-planning", "--formulation", "strict"]))
    assert (given.rounds, given.seed, given.force_guard.limit_factor, given.wipe_path.epsilon,
            given.wipe_speed_mps, given.plan_motion, given.formulation) == (
        3, 7, 3.0, 2e-4, 0.05, False, "strict")


@pytest.mark.parametrize("bad", [{"observer": "eyes"}, {"rounds": 0}, {"formulation": "zigzag"},
                                 {"seed": -1}, {"wipe_speed_mps": 0.0}])
def test_solve_config_refuses_bad_values(bad):
    """Each bad loop setting is an InvalidArgument naming the field."""
    with pytest.raises(InvalidArgument, match=next(iter(bad))):
        SolveConfig(**bad)


def test_report_json_is_run_solves_object_with_a_schema_version(quick_report):
    """to_json() gives back run_solve's object, key for key and in order, plus schema_version."""
    report = SolveReport.from_json(quick_report)
    out = report.to_json()
    assert out.pop("schema_version") == SCHEMA_VERSION
    assert list(out) == list(quick_report)
    assert json.dumps(out, allow_nan=False) == json.dumps(_clean(quick_report), allow_nan=False)
    assert report.left[0].reason == "NotInGoal" and report.rounds == 0
    assert math.isnan(report.force.rms_error_n) and out["force"]["rms_error_n"] is None


def test_report_reads_its_own_json_back(quick_report):
    """A saved report (NaN as null) reads back to the same JSON; the parts are typed."""
    first = SolveReport.from_json(quick_report).to_json()
    again = SolveReport.from_json(json.loads(json.dumps(first)))
    assert again.to_json() == first
    assert isinstance(again.timing_s.total, float) and isinstance(again.dirt, tuple)
    with pytest.raises(dataclasses.FrozenInstanceError):
        again.success = True  # type: ignore[misc]


def test_report_refuses_unknown_keys_other_versions_and_wrong_types(quick_report):
    """from_json names an unknown key, a newer schema version and a mistyped value."""
    with pytest.raises(InvalidArgument, match="unknown key 'extra'"):
        SolveReport.from_json({**quick_report, "extra": 1})
    with pytest.raises(InvalidArgument, match="schema_version"):
        SolveReport.from_json({**quick_report, "schema_version": SCHEMA_VERSION + 1})
    with pytest.raises(InvalidArgument, match="report.rounds"):
        SolveReport.from_json({**quick_report, "rounds": "two"})
    missing = dict(quick_report)
    del missing["plan"]
    with pytest.raises(InvalidArgument, match="missing key 'plan'"):
        SolveReport.from_json(missing)


def test_load_problem_takes_a_path_a_string_a_name_a_scene_and_a_loaded_problem(tmp_path):
    """Five spellings of one problem give the same scene; a loaded problem passes through."""
    path = PROBLEMS / "one_dirt.pddl"
    loaded = tamp_wipe.load_problem(path)
    assert tamp_wipe.load_problem(str(path)).scene == loaded.scene
    assert tamp_wipe.load_problem("wipe:one_dirt").scene == loaded.scene
    with pytest.raises(InvalidArgument, match="no shipped problem"):
        tamp_wipe.load_problem("wipe:no_such_problem")
    assert tamp_wipe.load_problem(loaded) is loaded
    from_scene = tamp_wipe.load_problem(loaded.scene)
    assert from_scene.scene == loaded.scene and from_scene.goal_dirt == ("d1",)


def test_wipe_path_is_what_paths_prints(capsys):
    """api.wipe_path and `tamp-wipe paths --json` give one path."""
    problem = PROBLEMS / "fig3_five_dirt.pddl"
    path = tamp_wipe.wipe_path(tamp_wipe.load_problem(problem).scene, "table", "ordered")
    assert main(["paths", str(problem), "-f", "ordered", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["waypoints"] == path.waypoints.tolist() and out["length_m"] == path.length_m
    with pytest.raises(InvalidArgument, match="unknown surface"):
        tamp_wipe.wipe_path(tamp_wipe.load_problem(problem), "plate9", "ordered")


def test_plan_is_what_plan_prints(capsys):
    """api.plan(...).to_json() and `tamp-wipe plan --json` agree but for wall times."""
    problem = PROBLEMS / "one_dirt.pddl"
    report = tamp_wipe.plan(problem, SolveConfig(plan_motion=False))
    assert main(["plan", str(problem), "--json", "--no-motion-planning"]) == 0
    out = json.loads(capsys.readouterr().out)
    mine = json.loads(json.dumps(_clean(report.to_json())))
    for r in (out, mine):
        r.pop("timing_s")
    assert out == mine
    assert report.complete and [a[0] for a in report.plan] == ["approach", "descend", "wipe", "ascend"]


def test_random_scene_solves_as_a_problem():
    """A random scene is a problem to plan for: every dirt gets a wipe action."""
    scene = tamp_wipe.random_scene(3, seed=11, config=None)
    report = tamp_wipe.plan(scene, SolveConfig(plan_motion=False))
    assert sorted(a[1] for a in report.plan if a[0] == "wipe") == sorted(d.name for d in scene.dirt)
    assert problem_to_pddl(scene).count("(not (dirty ") == 3


def test_detect_reads_the_rendered_pixels():
    """render + detect find the five dirt of fig3 in the camera image, none when the threshold is absurd."""
    from tamp_wipe.perception.config import DetectorConfig

    problem = tamp_wipe.load_problem(PROBLEMS / "fig3_five_dirt.pddl")
    image = tamp_wipe.render(problem)
    assert image.rgb.shape == (480, 640, 3)
    found = tamp_wipe.detect(image)
    assert len(found.blobs) == len(problem.scene.dirt)
    centres = np.array([(b.x_m, b.y_m) for b in found.blobs])
    truth = np.array([(d.x_m, d.y_m) for d in problem.scene.dirt])
    assert all(np.min(np.hypot(*(centres - t).T)) < 0.01 for t in truth)
    assert tamp_wipe.detect(image, config=DetectorConfig(min_blob_area_m2=1.0)).blobs == ()
