"""The loop plans the goal: only its dirt, its other atoms as such, and names what it leaves and why."""

import json

import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.cli import main
from tamp_wipe.core import DirtPatch, Plate, Scene
from tamp_wipe.core.registry import load_operators
from tamp_wipe.loop.observe import screen_goal
from tamp_wipe.loop.refine import Failure, PlanRefinementFailed
from tamp_wipe.loop.solve import _culprit, screen_unworkable
from tamp_wipe.task import load_problem, problem_to_pddl

RINSE = DOMAINS_DIR / "wipe_rinse" / "problems" / "four_dirt_rinse.pddl"

THREE = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015), DirtPatch("d2", "table", 0.5, 0.0, 0.01),
                    DirtPatch("d3", "table", 0.55, -0.2, 0.01)))


def run_json(capsys, argv):
    code = main(argv)
    return code, json.loads(capsys.readouterr().out)


def test_plan_leaves_dirt_the_goal_does_not_ask_for_and_says_why(tmp_path, capsys):
    """d2 is not in the goal, d3 is clean in :init: neither is wiped, both are in ``left``; exit 0."""
    text = problem_to_pddl(THREE).replace(" (not (dirty d2))", "").replace("(dirty d3) ", "")
    p = tmp_path / "p.pddl"
    p.write_text(text)
    code, r = run_json(capsys, ["plan", str(p), "--json", "--no-motion-planning"])
    assert code == 0
    assert [a[1] for a in r["plan"] if a[0] == "wipe"] == ["d1"]
    assert {(x["dirt"], x["reason"]) for x in r["left"]} == {("d2", "NotInGoal"), ("d3", "CleanInInit")}


def test_a_goal_without_dirt_is_planned_as_such(tmp_path, capsys):
    """The goal (arm-at table) moves the arm over the table and wipes nothing (every dirt was wiped)."""
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(THREE).replace(
        "(:goal (and (not (dirty d1)) (not (dirty d2)) (not (dirty d3))))", "(:goal (arm-at table))"))
    code, r = run_json(capsys, ["plan", str(p), "--json", "--no-motion-planning"])
    assert code == 0 and r["plan"] == [["approach", "home", "table"]]
    assert len(r["refinements"]) == 1 and {x["reason"] for x in r["left"]} == {"NotInGoal"}


def test_camera_blobs_of_patches_outside_the_goal_are_not_planned():
    """A blob matching a patch outside the goal (and no goal patch) is left out; an unknown one stays."""
    truth = THREE
    blobs = Scene(dirt=(DirtPatch("r1b1", "table", 0.602, 0.201, 0.014),   # d1, in the goal
                        DirtPatch("r1b2", "table", 0.501, 0.002, 0.009),   # d2, outside
                        DirtPatch("r1b3", "table", 0.7, 0.3, 0.01)))       # no patch
    kept, left = screen_goal(blobs, truth, ("d1", "d3"))
    assert [d.name for d in kept.dirt] == ["r1b1", "r1b3"] and left == {"r1b2": "d2"}
    oracle, left = screen_goal(truth, truth, ("d1",))
    assert [d.name for d in oracle.dirt] == ["d1"] and left == {"d2": "d2", "d3": "d3"}


def test_a_basin_out_of_reach_is_blamed_not_the_dirt_near_it():
    """An approach to the basin that fails drops the basin: it named the nearest dirt before."""
    scene = load_problem(RINSE).scene
    failure = Failure(5, ("approach", "table", "basin1"), "IKFailed", "no hover pose above basin1",
                      {"surface": "basin1", "target_position_m": [0.35, -0.55, 0.33]})
    assert _culprit(PlanRefinementFailed("x", [failure]), scene) == ("basin", "basin1")
    on_table = Failure(1, ("descend", "table"), "IKFailed", "no",
                       {"surface": "table", "target_position_m": [0.6, 0.19, 0.145]})
    assert _culprit(PlanRefinementFailed("x", [on_table]), scene) == ("dirt", "d1")


def test_a_patch_that_fills_the_sponge_alone_is_named_with_why():
    """With a sponge smaller than one patch rinsing cannot help: each such patch is named, with why."""
    from dataclasses import replace

    lp = load_problem(RINSE)
    small = replace(lp.scene, sponge=replace(lp.scene.sponge, capacity=0.001),
                    dirt=lp.scene.dirt + (DirtPatch("tiny", "table", 0.5, 0.1, 0.005),))
    kept, why = screen_unworkable(lp, small, load_operators())
    assert [d.name for d in kept.dirt] == ["tiny"]
    assert set(why) == {"d1", "d2", "d3", "d4"} and all(f.reason == "SpongeOverfilled" for f in why.values())
    assert "more than the 0.0008 the sponge takes" in why["d1"].message
    assert screen_unworkable(lp, lp.scene, load_operators())[1] == {}


@pytest.mark.slow
def test_solve_wipes_the_goal_and_succeeds_without_the_rest(tmp_path, capsys):
    """solve --oracle with d2 outside the goal: d1 and d3 are clean, success, d2 in ``left``."""
    scene = Scene(plates=(Plate("plate1", 0.5, -0.2),),
                  dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015),
                        DirtPatch("d2", "table", 0.65, -0.05, 0.01)))
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(scene).replace(" (not (dirty d2))", ""))
    code, r = run_json(capsys, ["solve", str(p), "--oracle", "--json"])
    assert code == 0 and r["success"]
    assert [a[1] for a in r["plan"] if a[0] == "wipe"] == ["d1"]
    assert [x["dirt"] for x in r["left"]] == ["d2"]
    clean = {d["name"]: d["clean"] for d in r["dirt"]}
    assert clean["d1"] and not clean["d2"]
