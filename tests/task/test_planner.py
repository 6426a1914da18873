from tamp_wipe.core import DirtPatch, Plate, Scene
from tamp_wipe.core.registry import load_operators
from tamp_wipe.operators.costs import travel_cost_mm
from tamp_wipe.task import problem_to_pddl
from tamp_wipe.task.planner import plan_task, planning_task_pddl
from tamp_wipe.task.problem_io import load_problem

OPS = load_operators()


def load(tmp_path, scene):
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(scene))
    return load_problem(p)


def test_plan_wipes_every_goal_dirt_and_ends_lifted(tmp_path):
    """Fast Downward's plan wipes each dirt while in contact with its surface and ends free."""
    scene = Scene(
        plates=(Plate("plate1", 0.5, -0.2),),
        dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015), DirtPatch("d2", "plate1", 0.52, -0.18, 0.02)),
    )
    plan = plan_task(load(tmp_path, scene), operators=OPS)
    wiped = {a[1]: a[2] for a in plan.actions if a[0] == "wipe"}
    assert wiped == {"d1": "table", "d2": "plate1"}
    contact = None
    for a in plan.actions:
        if a[0] == "descend":
            contact = a[1]
        elif a[0] == "ascend":
            contact = None
        elif a[0] == "wipe":
            assert contact == a[2]
    assert contact is None


def test_costs_come_from_geometry_and_order_surfaces(tmp_path):
    """The far plate is visited last: the optimal plan minimises travel."""
    scene = Scene(
        plates=(Plate("near", 0.45, 0.0), Plate("far", 0.9, 0.25)),
        dirt=(DirtPatch("d1", "far", 0.9, 0.25, 0.01), DirtPatch("d2", "near", 0.45, 0.0, 0.01)),
    )
    lp = load(tmp_path, scene)
    assert travel_cost_mm(scene, "home", "near") < travel_cost_mm(scene, "home", "far")
    approaches = [a[2] for a in plan_task(lp, operators=OPS).actions if a[0] == "approach"]
    assert approaches[0] == "near" and approaches[-1] == "far"
    assert "(travel-cost home far)" in planning_task_pddl(lp, operators=OPS)


def test_planning_follows_the_given_scene_dirt(tmp_path):
    """Dirt left out of the scene (unreachable or unseen) is neither an object nor a goal."""
    from dataclasses import replace

    scene = Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015), DirtPatch("d2", "table", 0.5, 0.0, 0.01)))
    lp = load(tmp_path, scene)
    plan = plan_task(lp, replace(scene, dirt=scene.dirt[1:]), operators=OPS)
    assert [a[1] for a in plan.actions if a[0] == "wipe"] == ["d2"]


def test_planning_leaves_the_working_directory_alone(tmp_path, monkeypatch):
    """Fast Downward's translation file goes to a private directory, not the user's.

    Two planners sharing a directory (``eval --workers 2``) read each other's task; a
    user's own ``output.sas`` was deleted.
    """
    work = tmp_path / "work"
    work.mkdir()
    mine = work / "output.sas"
    mine.write_text("the user's file\n")
    problem = load(tmp_path, Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02),)))
    monkeypatch.chdir(work)
    plan_task(problem, operators=OPS)
    assert mine.read_text() == "the user's file\n"
    assert sorted(p.name for p in work.iterdir()) == ["output.sas"]


def test_operator_facts_follow_the_domain_not_the_registry(tmp_path):
    """Operators add facts in the domain's action order, and only for the domain's actions."""
    lp = load(tmp_path, Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02),)))
    text = planning_task_pddl(lp, operators=OPS)
    assert planning_task_pddl(lp, operators=dict(reversed(list(OPS.items())))) == text
    assert "next-level" not in text  # rinse's levels: not an action of the wipe domain
