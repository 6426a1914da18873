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


def test_camera_solve_exits_1_naming_dirt_the_arm_cannot_reach(tmp_path, capsys):
    """Camera loop: dirt seen inside the inner reach limit is named unreachable; exit 1, nothing wiped."""
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(Scene(dirt=(DirtPatch("near", "table", 0.3, 0.0, 0.01),))))
    code, r = run_json(capsys, ["solve", str(p), "--json"])
    assert code == 1 and not r["success"]
    assert len(r["unreachable"]) == 1 and r["unreachable"][0]["reason"] == "IKFailed"
    assert "(0.300, 0.000)" in r["unreachable"][0]["message"]  # the camera saw it where it is
    assert r["dirt"] == [{"name": "near", "surface": "table", "removed_pct": 0.0, "clean": False}]
    assert [a[0] for a in r["plan"]].count("wipe") == 0


def test_camera_solve_cleans_a_table_moved_and_raised(capsys):
    """wipe:moved_table (table top 0.2 m high at (0.55, 0.2), 0.6 x 0.7 m, a plate): the camera
    over it, the detector looking at its height and the wipe path's ends on it clean it all."""
    code, r = run_json(capsys, ["solve", "wipe:moved_table", "--json"])
    assert code == 0 and r["success"] and r["rounds"] == 1
    assert all(d["clean"] for d in r["dirt"]) and len(r["dirt"]) == 3
    assert r["plates_max_displacement_m"] < 1e-3


@pytest.mark.parametrize("text", ["(define (problem", "not pddl at all"])
def test_solve_rejects_malformed_pddl_with_exit_2(tmp_path, capsys, text):
    """Malformed PDDL gives one line on stderr and exit 2."""
    p = tmp_path / "bad.pddl"
    p.write_text(text)
    assert main(["solve", str(p), "--oracle"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.pddl" in err[0]


def test_plan_reaches_dirt_by_the_footprint_and_names_what_it_covers_in_part(tmp_path, capsys):
    """The patch at (0.40, -0.05) is planned (the old centre test dropped it); one at 0.38 m is
    planned in part and named with its covered share; plan exits 1 for it."""
    edge = DirtPatch("edge", "table", 0.40, -0.05, 0.015)
    p = tmp_path / "edge.pddl"
    p.write_text(problem_to_pddl(Scene(dirt=(edge,))))
    code, r = run_json(capsys, ["plan", str(p), "--json", "--no-motion-planning"])
    assert code == 0 and r["unreachable"] == [] and r["partially_covered"] == []
    assert r["contact_segments"][0]["covered_pct"] == {"edge": 100.0}
    half = DirtPatch("half", "table", 0.38, 0.0, 0.015)
    p.write_text(problem_to_pddl(Scene(dirt=(half, DirtPatch("ok", "table", 0.6, 0.1, 0.01)))))
    code, r = run_json(capsys, ["plan", str(p), "--json", "--no-motion-planning"])
    assert code == 1 and r["unreachable"] == []
    (part,) = r["partially_covered"]
    assert part["dirt"] == "half" and 20.0 < part["covered_pct"] < 100.0
    assert abs(part["covered_pct"] + part["uncovered_pct"] - 100.0) < 1e-9
    code, r = run_json(capsys, ["paths", str(p), "-f", "ordered", "--json"])
    reach = {x["dirt"]: x for x in r["footprint_reach"]}
    assert reach["ok"]["reach"] == "full" and reach["half"]["reach"] == "partial"
    assert abs(reach["half"]["covered_pct"] - part["covered_pct"]) < 1e-9  # the same reach test


@pytest.mark.slow
def test_solve_wipes_dirt_by_the_footprint_and_the_reachable_part_of_a_patch(tmp_path, capsys):
    """In simulation the patch at (0.40, -0.05) is cleaned; of one at 0.38 m the covered share is
    wiped and the rest reported (``partially_covered``); the report says why it is not a success."""
    edge, half = DirtPatch("edge", "table", 0.40, -0.05, 0.015), DirtPatch("half", "table", 0.38, 0.0, 0.015)
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(Scene(dirt=(edge,))))
    code, r = run_json(capsys, ["solve", str(p), "--oracle", "--json"])
    assert code == 0 and r["success"] and r["dirt"][0]["clean"] and r["partially_covered"] == []
    p.write_text(problem_to_pddl(Scene(dirt=(half,))))
    code, r = run_json(capsys, ["solve", str(p), "--oracle", "--json"])
    (part,) = r["partially_covered"]
    assert code == 1 and part["dirt"] == "half" and r["unreachable"] == []
    assert abs(r["dirt"][0]["removed_pct"] - part["covered_pct"]) < 10.0  # what was in reach is wiped



def solve_e2e_scene(tmp_path, capsys, n_table_dirt, n_plates, scene_seed, seed):
    """``tamp-wipe solve --json`` (camera loop) on the scene an e2e trial draws from these seeds."""
    from tamp_wipe.task import RandomSceneConfig, random_scene

    config = RandomSceneConfig(dirt_per_plate=1, stubbornness=(1.0, 3.0))
    p = tmp_path / "trial.pddl"
    p.write_text(problem_to_pddl(random_scene(n_table_dirt, n_plates, seed=scene_seed, config=config)))
    return run_json(capsys, ["solve", str(p), "--seed", str(seed), "--json"])


def test_a_contact_run_with_a_repeated_vertex_is_wiped(capsys):
    """e2e seed 0, trial 65 (7 dirt, 2 plates, camera loop): a 138-vertex contact run held one
    vertex twice; the speed profile's grid refused it ('s_m must increase'), then NaN torques.
    Now it slides; exit 1 names the two patches the footprint covers only in part."""
    from pathlib import Path

    problem = Path(__file__).parent / "data" / "e2e_seed0_trial065.pddl"
    code, r = run_json(capsys, ["solve", str(problem), "--seed", "525523564", "--camera-seed", "525523564",
                                "--json"])
    assert code == 1 and r["failures"] == []
    assert {p["dirt"] for p in r["partially_covered"]} and r["dirt_removed_pct"] > 90.0


def test_a_lifted_transit_near_the_inner_reach_settles(tmp_path, capsys):
    """e2e seed 57, trial 143 (3 table dirt, 1 plate, camera loop): the lifted transit between two
    strokes near the inner reach did not settle (the wrist's roll joint at its stop), a round lost."""
    code, r = solve_e2e_scene(tmp_path, capsys, 3, 1, scene_seed=727794881, seed=567584200)
    assert code == 0 and r["failures"] == [] and r["rounds"] == 1


def test_a_flipped_heading_is_turned_to_in_the_air_not_over_the_dirt(tmp_path, capsys):
    """e2e seed 57, trial 86 (5 table dirt, camera loop): the wipe of one patch was given the other of
    its two equal headings (for the wrist's roll joint) and spun the sponge half a turn during its three
    passes; one side of the patch got 22 % less and kept a 2-mm cell above the clean threshold."""
    code, r = solve_e2e_scene(tmp_path, capsys, 5, 0, scene_seed=1402400071, seed=603725116)
    assert code == 0 and r["dirt_removed_pct"] == 100.0 and r["rounds"] == 1


def test_the_half_turn_in_the_air_turns_the_way_the_roll_joint_allows(tmp_path, capsys):
    """e2e seed 57, trial 87 (3 table dirt, 1 plate): the half turn to the other equal heading, made in
    one move in the air, had no well-defined way round and did not settle (31 mm, 142 deg off)."""
    code, r = solve_e2e_scene(tmp_path, capsys, 3, 1, scene_seed=1938859965, seed=1353979623)
    assert code == 0 and r["failures"] == [] and r["rounds"] == 1
