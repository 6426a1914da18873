import argparse
import csv
import json
import math

import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments import e2e_report
from tamp_wipe.experiments.base import RunInfo, TrialResult
from tamp_wipe.experiments.e2e import E2EExperiment, _flatten, _reach, int_range, make_observer

REPORT = {
    "success": True, "dirt_removed_pct": 97.5, "rounds": 2, "plan": [["approach", "table", "d1"]] * 3,
    "dirt": [{"name": "d1", "surface": "table", "removed_pct": 97.5, "clean": True}],
    "timing_s": {"task_planning": 0.5, "motion_planning": 0.2, "ik": 0.3, "wipe_path": 0.01,
                 "perception": 0.1, "simulation": 9.0, "total": 10.2},
    "sim_time_s": 30.0, "sim_speed_ratio": 3.3, "path": {"contact_length_m": 1.0, "free_length_m": 2.0},
    "force": {"setpoint_n": {"table": 10.0, "plate1": 5.0},
              "window_max_n": {"table": math.inf, "plate1": 7.3},
              "rms_error_n": 0.4, "rms_error_pct": 4.0, "max_n": 12.0, "contact_loss_s": 0.01,
              "per_surface": {"table": {"max_n": 12.0}, "plate1": {"max_n": 6.5}}},
    "orientation_max_err_deg": 2.0, "plates_max_displacement_m": 0.001,
    "arm_collisions": [["link5", "table"]],
    "unreachable": [], "failures": [{"action": ["wipe"], "reason": "IKFailed", "message": "m"}],
}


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


def test_flatten_reads_the_solve_report():
    """A solve report becomes one row: counts, force, timing per stage."""
    row = _flatten(REPORT)
    assert row["success"] and row["rounds"] == 2 and row["plan_actions"] == 3
    assert row["arm_collisions"] == 1 and row["failure_reasons"] == "IKFailed"
    assert row["force_window_min_n"] == 7.3 and row["t_simulation_s"] == 9.0
    assert row["force_max_n"] == 12.0 and row["plate_force_max_n"] == 6.5  # the plates' own peak


def test_flatten_of_a_failed_trial_is_not_a_success():
    """No report (the trial raised) gives success False and NaN metrics."""
    row = _flatten(None)
    assert row["success"] is False and math.isnan(row["dirt_removed_pct"])


def test_every_scene_takes_the_footprint_reach_test():
    """A trial row says whether the footprint covers every patch, and counts the others."""
    from tamp_wipe.core import DirtPatch, Scene

    scene = Scene(dirt=(DirtPatch("a", "table", 0.40, -0.05, 0.015),
                        DirtPatch("b", "table", 0.38, 0.0, 0.015), DirtPatch("c", "table", 0.3, 0.0, 0.015)))
    extra: dict = {}
    assert _reach(scene, extra) == {"footprint_reachable": False, "reach_partial": 1, "reach_none": 1,
                                    "pose_bound_full": False}
    assert [p["reach"] for p in extra["reach"]] == ["full", "partial", "none"]
    assert all(p["pose_bound_pct"] >= p["covered_pct"] for p in extra["reach"])
    assert extra["reach"][1]["pose_bound_pct"] > extra["reach"][1]["covered_pct"]  # a footprint corner
    alone = _reach(Scene(dirt=scene.dirt[:1]), {})
    assert alone["footprint_reachable"] and alone["pose_bound_full"]


def test_flatten_counts_partially_covered_dirt():
    """The report's partially_covered list becomes a count."""
    rep = {**REPORT, "partially_covered": [{"dirt": "d1", "covered_pct": 60.0, "uncovered_pct": 40.0}]}
    assert _flatten(rep)["partially_covered"] == 1 and _flatten(REPORT)["partially_covered"] == 0


def test_oracle_observer_on_request():
    """--oracle gives the ground-truth observer."""
    _, name = make_observer(True)
    assert name == "oracle"


def test_report_writes_tables_csv_and_plots(tmp_path, monkeypatch):
    """The report from two trials has the outcome, the per-trial table and every CSV column."""
    monkeypatch.setattr(e2e_report, "REACH_PLOT_STEP_DEG", 30.0)
    exp = E2EExperiment()
    opts = exp.options({"oracle": True})
    results = []
    reach = [{"dirt": "d1", "surface": "table", "x_m": 0.38, "y_m": 0.0, "radius_m": 0.015,
              "covered_pct": 70.0, "reach": "partial"}]
    for i, rep in enumerate((REPORT, None)):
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
