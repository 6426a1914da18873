import argparse
import copy
import csv
import json
import math

import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments import e2e_report
from tamp_wipe.experiments.base import RunInfo, TrialResult
from tamp_wipe.experiments.e2e import _COLUMNS, E2EExperiment, _flatten, _reach, int_range, make_observer
from tamp_wipe.experiments.e2e_report import STAGES
from tamp_wipe.loop.memory import NO_PROGRESS


@pytest.fixture(scope="module")
def real_report(tmp_path_factory):
    """The report of a real e2e trial's solve (one table dirt, oracle), as run_solve returns it."""
    from tamp_wipe.experiments.e2e import _solve
    from tamp_wipe.loop.observe import oracle_observer
    from tamp_wipe.task import RandomSceneConfig, load_problem, problem_to_pddl, random_scene

    exp = E2EExperiment()
    spec = exp.specs(exp.options({"oracle": True, "dirt": "1", "plates": "0"}), 1, 5)[0]
    config = RandomSceneConfig(stubbornness=(1.0, 1.0))
    scene = random_scene(1, 0, seed=spec.params["scene_seed"], config=config)
    path = tmp_path_factory.mktemp("e2e") / "trial.pddl"
    path.write_text(problem_to_pddl(scene))
    return _solve(load_problem(path), spec.params, spec.seed, oracle_observer)


def test_int_range_parses_single_values_and_ranges():
    """`3` is (3, 3), `1-5` is (1, 5), `5-1` is rejected."""
    assert int_range("3") == (3, 3) and int_range("1-5") == (1, 5)
    with pytest.raises(argparse.ArgumentTypeError):
        int_range("5-1")


def test_specs_are_seeded_and_within_the_ranges():
    """The same seed gives the same scenes; counts stay in the requested ranges."""
    exp = E2EExperiment()
    opts = exp.options({"dirt": "2-4", "plates": "0-1", "oracle": True})
    a, b = exp.specs(opts, 20, 5), exp.specs(opts, 20, 5)
    assert [s.params for s in a] == [s.params for s in b]
    assert all(2 <= s.params["n_table_dirt"] <= 4 and 0 <= s.params["n_plates"] <= 1 for s in a)
    assert opts["rounds"] == 1 and exp.options({})["rounds"] == 5


def test_all_clean_scenes_are_rejected():
    """Ranges that can only give clean scenes are an InvalidArgument."""
    with pytest.raises(InvalidArgument, match="clean"):
        E2EExperiment().options({"dirt": "0", "plates": "0"})


def test_flatten_reads_a_real_solve_report(real_report):
    """A real solve report becomes one row whose values are the report's own, key by key."""
    r = real_report
    row = _flatten(r)
    assert list(row) == [*_COLUMNS, *(f"t_{s}_s" for s in (*STAGES, "total"))]
    assert row["success"] is r["success"] is True and row["rounds"] == r["rounds"] == 1
    assert row["dirt_removed_pct"] == r["dirt_removed_pct"] == 100.0
    assert row["dirt_clean"] == sum(d["clean"] for d in r["dirt"]) == 1
    assert row["plan_actions"] == len(r["plan"]) and row["failures"] == len(r["failures"])
    assert row["contact_length_m"] == r["path"]["contact_length_m"] > 0.0
    assert row["free_length_m"] == r["path"]["free_length_m"] > 0.0
    f = r["force"]
    assert row["force_max_n"] == f["max_n"] and row["force_rms_error_n"] == f["rms_error_n"]
    assert row["force_max_10ms_n"] == f["max_10ms_n"] and row["contact_loss_s"] == f["contact_loss_s"]
    table = f["per_surface"]["table"]
    assert row["force_max_10ms_ratio"] == pytest.approx(table["max_10ms_n"] / table["setpoint_n"])
    assert math.isnan(row["plate_force_max_n"]) and math.isnan(row["force_window_min_n"])  # no plate
    assert math.isnan(row["plate_force_max_10ms_n"])
    assert row["sim_time_s"] == r["sim_time_s"] > 0.0 and row["sim_speed_ratio"] == r["sim_speed_ratio"]
    for stage in (*STAGES, "total"):
        assert row[f"t_{stage}_s"] == r["timing_s"][stage]


@pytest.mark.parametrize("path", [("rounds",), ("force", "max_n"), ("timing_s", "simulation"),
                                  ("path", "contact_length_m"), ("dirt_removed_pct",)])
def test_flatten_fails_loudly_on_a_renamed_key(real_report, path):
    """A report key renamed (or gone) raises InvalidArgument naming it instead of a silent default."""
    rep = copy.deepcopy(real_report)
    where = rep
    for key in path[:-1]:
        where = where[key]
    where[path[-1] + "_renamed"] = where.pop(path[-1])
    with pytest.raises(InvalidArgument, match=path[-1]):
        _flatten(rep)


def test_flatten_takes_the_plates_peak_the_tightest_window_and_the_failure_reasons(real_report):
    """Plate peaks and windows come from the plates only; reasons and lists become sorted names and counts."""
    rep = copy.deepcopy(real_report)
    table = rep["force"]["per_surface"]["table"]
    rep["force"]["per_surface"]["plate1"] = {**table, "max_n": 6.5, "setpoint_n": 3.0, "max_10ms_n": 4.5}
    rep["force"]["per_surface"]["plate2"] = {**table, "max_n": 5.0, "max_10ms_n": 4.8}
    rep["force"]["window_max_n"] = {"table": None, "plate1": 7.3, "plate2": 9.0}
    rep["failures"] = [{"action": ["wipe", "d1"], "reason": r, "message": "m"}
                       for r in ("NoMotionPlan", "IKFailed")]
    rep["unreachable"] = [{"dirt": "d1", "action": ["wipe", "d1"], "reason": reason, "message": "m"}
                          for reason in ("IKFailed", NO_PROGRESS, NO_PROGRESS)]
    rep["partially_covered"] = [{"dirt": "d1", "surface": "table", "covered_pct": 60.0,
                                 "uncovered_pct": 40.0}]
    row = _flatten(rep)
    assert row["plate_force_max_n"] == 6.5 and row["force_window_min_n"] == 7.3
    assert row["plate_force_max_10ms_n"] == 4.8  # the plates' largest sustained force, not the table's
    assert row["force_max_10ms_ratio"] == pytest.approx(1.5)
    assert row["failures"] == 2 and row["failure_reasons"] == "IKFailed;NoMotionPlan"
    assert row["unreachable"] == 1 and row["no_progress"] == 2 and row["partially_covered"] == 1
    assert _flatten(real_report)["partially_covered"] == 0


def test_flatten_of_a_failed_trial_is_not_a_success():
    """No report (the trial raised) gives success False, zero counts and NaN metrics, same columns."""
    row = _flatten(None)
    assert list(row) == [*_COLUMNS, *(f"t_{s}_s" for s in (*STAGES, "total"))]
    assert row["success"] is False and math.isnan(row["dirt_removed_pct"]) and math.isnan(row["t_total_s"])
    assert row["rounds"] == 0 and row["failures"] == 0 and row["failure_reasons"] == ""


def test_every_scene_takes_the_footprint_reach_test():
    """A trial row says whether the footprint covers every patch, and counts the others."""
    from tamp_wipe.core import DirtPatch, Scene
    from tamp_wipe.robots import default_robot

    scene = Scene(dirt=(DirtPatch("a", "table", 0.40, -0.05, 0.015),
                        DirtPatch("b", "table", 0.38, 0.0, 0.015), DirtPatch("c", "table", 0.3, 0.0, 0.015)))
    extra: dict = {}
    robot = default_robot()
    assert _reach(scene, extra, robot) == {"footprint_reachable": False, "reach_partial": 1, "reach_none": 1,
                                    "pose_bound_full": False}
    assert [p["reach"] for p in extra["reach"]] == ["full", "partial", "none"]
    assert all(p["pose_bound_pct"] >= p["covered_pct"] for p in extra["reach"])
    assert extra["reach"][1]["pose_bound_pct"] > extra["reach"][1]["covered_pct"]  # a footprint corner
    alone = _reach(Scene(dirt=scene.dirt[:1]), {}, robot)
    assert alone["footprint_reachable"] and alone["pose_bound_full"]


def test_oracle_observer_on_request():
    """--oracle gives the ground-truth observer."""
    _, name = make_observer(True)
    assert name == "oracle"


def test_report_writes_tables_csv_and_plots(tmp_path, monkeypatch, real_report):
    """The report from two trials has the outcome, the per-trial table and every CSV column."""
    monkeypatch.setattr(e2e_report, "REACH_PLOT_STEP_DEG", 30.0)
    exp = E2EExperiment()
    opts = exp.options({"oracle": True})
    results = []
    reach = [{"dirt": "d1", "surface": "table", "x_m": 0.38, "y_m": 0.0, "radius_m": 0.015,
              "covered_pct": 70.0, "reach": "partial"}]
    for i, rep in enumerate((real_report, None)):
        row = {"trial": i, "seed": i, "scene_seed": i, "n_table_dirt": 1, "n_plates": 0, "observer": "oracle",
               "n_dirt": 1, **_flatten(rep), "error": "" if rep else "RuntimeError: boom",
               "footprint_reachable": i == 0, "reach_partial": i, "reach_none": 0}
        extra = {"pddl": "(define)", "report": rep, "reach": reach if i else []}
        results.append(TrialResult(i, (row,), extra, 1.0))
    run = RunInfo("e2e", 2, 0, 1, "local", "tamp-wipe eval e2e", 2.0, opts)
    summary = exp.report(tmp_path, results, run)
    text = (tmp_path / "report.md").read_text()
    assert "1 of 2" in text and "RuntimeError: boom" in text and "## Time per stage" in text
    with (tmp_path / "trials.csv").open() as fh:
        header = next(csv.reader(fh))
    for col in ("dirt_removed_pct", "rounds", "success", "force_rms_error_n", "force_max_n",
                "plates_max_displacement_m", "arm_collisions", "sim_speed_ratio", "t_simulation_s"):
        assert col in header
    assert summary["success_rate_pct"] == 50.0 and summary["errors"] == 1
    assert summary["footprint_reachable_pct"] == 50.0
    assert summary["success_rate_footprint_reachable_pct"] == 100.0
    assert summary["patches_partly_in_reach"] == 1 and summary["partially_covered_patches"] == 0
    assert "footprint can cover whole" in text and "1 of 2 (50 %)" in text
    assert summary["pose_bound_trials"] == 0 and "geometric bound" in text
    assert (tmp_path / "reach.png").stat().st_size > 10_000
    assert (tmp_path / "e2e.png").exists() and (tmp_path / "problems" / "trial_001.pddl").exists()
    assert len((tmp_path / "trials.jsonl").read_text().splitlines()) == 2


@pytest.mark.slow
def test_one_real_trial_in_simulation(tmp_path, capsys):
    """`eval e2e` runs one oracle trial in simulation and reports it."""
    from tamp_wipe.cli import main

    args = ["eval", "e2e", "--trials", "1", "--dirt", "1", "--plates", "0", "--oracle",
            "--out", str(tmp_path), "--json"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["trials"] == 1 and summary["errors"] == 0
    assert summary["metrics"]["dirt_removed_pct"]["n"] == 1
