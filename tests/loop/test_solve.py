import json

import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.cli import main
from tamp_wipe.core import DirtPatch, Scene
from tamp_wipe.task import problem_to_pddl

PROBLEMS = DOMAINS_DIR / "wipe" / "problems"

REPORT_KEYS = {
    "success", "dirt_removed_pct", "rounds", "plan", "dirt", "timing_s", "sim_time_s", "path",
    "force", "orientation_max_err_deg", "plates_max_displacement_m", "arm_collisions",
}
STAGES = {"task_planning", "motion_planning", "ik", "wipe_path", "perception", "simulation", "total"}


def run_json(capsys, argv):
    code = main(argv)
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_oracle_solve_wipes_one_dirt_and_reports_every_key(capsys):
    """One table dirt is wiped clean in simulation; the report has ARCHITECTURE.md's keys."""
    code, r = run_json(capsys, ["solve", str(PROBLEMS / "one_dirt.pddl"), "--oracle", "--json"])
    assert code == 0 and r["success"]
    assert REPORT_KEYS <= set(r) and STAGES <= set(r["timing_s"])
    assert r["dirt"][0]["removed_pct"] >= 99.0
    assert r["arm_collisions"] == []
    assert [a[0] for a in r["plan"]] == ["approach", "descend", "wipe", "ascend"]
    assert r["force"]["setpoint_n"] == {"table": 10.0}


def test_unreachable_dirt_is_named_and_the_rest_planned(tmp_path, capsys):
    """Dirt inside the arm's inner reach limit is reported by name; plan exits 1."""
    near, ok = DirtPatch("near", "table", 0.3, 0.0, 0.01), DirtPatch("ok", "table", 0.6, 0.1, 0.01)
    scene = Scene(dirt=(near, ok))
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(scene))
    code, r = run_json(capsys, ["plan", str(p), "--json", "--no-motion-planning"])
    assert code == 1
    assert [u["dirt"] for u in r["unreachable"]] == ["near"]
    assert r["unreachable"][0]["reason"] == "IKFailed"
    assert [a[1] for a in r["plan"] if a[0] == "wipe"] == ["ok"]


@pytest.mark.parametrize("text", ["(define (problem", "not pddl at all"])
def test_solve_rejects_malformed_pddl_with_exit_2(tmp_path, capsys, text):
    """Malformed PDDL gives one line on stderr and exit 2."""
    p = tmp_path / "bad.pddl"
    p.write_text(text)
    assert main(["solve", str(p), "--oracle"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.pddl" in err[0]
