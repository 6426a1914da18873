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


def _crumbs(n, seed=0, plates=()):
    """``n`` table dirt of 3 mm uniform over the paper's region, with the given plates' dirt."""
    import numpy as np

    rng = np.random.default_rng(seed)
    xy = zip(rng.uniform(0.45, 0.7, n), rng.uniform(-0.3, 0.3, n), strict=True)
    dirt = [DirtPatch(f"d{i + 1}", "table", float(x), float(y), 0.003) for i, (x, y) in enumerate(xy)]
    dirt = [d for d in dirt if all(abs(d.x_m - p.x_m) > 0.15 or abs(d.y_m - p.y_m) > 0.15 for p in plates)]
    dirt += [DirtPatch(f"p{i}", p.name, p.x_m, p.y_m, 0.01) for i, p in enumerate(plates)]
    return Scene(plates=tuple(plates), dirt=tuple(dirt))


def test_plan_covers_the_goals_dirt_only(tmp_path):
    """A dirt the goal does not ask for, or clean in :init, is not wiped; the rest is."""
    text = problem_to_pddl(Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015),
                                       DirtPatch("d2", "table", 0.5, 0.0, 0.01),
                                       DirtPatch("d3", "table", 0.55, -0.2, 0.01))))
    text = text.replace(" (not (dirty d2))", "").replace("(dirty d3) ", "")
    p = tmp_path / "p.pddl"
    p.write_text(text)
    lp = load_problem(p)
    assert lp.goal_dirt == ("d1",)
    assert {(x.dirt, x.reason) for x in lp.left} == {("d2", "NotInGoal"), ("d3", "CleanInInit")}
    assert [d.name for d in lp.scene.dirt] == ["d1", "d2"]  # d3 is clean: no dirt in the world
    assert [a[1] for a in plan_task(lp, operators=OPS).actions if a[0] == "wipe"] == ["d1"]


def test_other_goal_atoms_are_planned_as_such(tmp_path):
    """A goal ``(arm-at table)`` is a move there, no wiping; ``(arm-at plate1)`` ends over the plate."""
    scene = Scene(plates=(Plate("plate1", 0.5, -0.2),), dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015),))
    p = tmp_path / "p.pddl"
    p.write_text(problem_to_pddl(scene).replace("(not (dirty d1))", "(arm-at table)"))
    lp = load_problem(p)
    assert lp.goal_dirt == () and lp.goal_literals == ((True, ("arm-at", "table")),)
    assert plan_task(lp, operators=OPS).actions == (("approach", "home", "table"),)
    p.write_text(problem_to_pddl(scene).replace("(not (dirty d1))", "(not (dirty d1)) (arm-at plate1)"))
    actions = plan_task(load_problem(p), operators=OPS).actions
    assert actions[-1] == ("approach", "table", "plate1") and ("wipe", "d1", "table") in actions


def test_many_dirt_plan_over_surfaces_at_the_optimal_cost(tmp_path, monkeypatch):
    """Beyond OPTIMAL_MAX_DIRT the search runs over surfaces, at the cost of the whole-task optimal search."""
    from tamp_wipe.task import planner

    scene = _crumbs(24, seed=3, plates=(Plate("plate1", 0.5, -0.2), Plate("plate2", 0.75, 0.2)))
    lp = load(tmp_path, scene)
    assert len(scene.dirt) > planner.OPTIMAL_MAX_DIRT
    fast = plan_task(lp, operators=OPS)
    assert fast.planner == "fast-downward-opt over surfaces"
    assert sorted(a[1] for a in fast.actions if a[0] == "wipe") == sorted(d.name for d in scene.dirt)
    monkeypatch.setattr(planner, "OPTIMAL_MAX_DIRT", 10**6)
    full = plan_task(lp, operators=OPS)
    assert full.planner == "fast-downward-opt" and full.cost == fast.cost


def test_validity_of_the_surface_decomposition_comes_from_the_domain():
    """The wipe domain's dirt are interchangeable; wipe-rinse's wipe also moves the load level."""
    from tamp_wipe import DOMAINS_DIR
    from tamp_wipe.task.pddl import read_domain
    from tamp_wipe.task.sexpr import Source
    from tamp_wipe.task.surfaces import why_not_interchangeable

    def domain(name):
        path = DOMAINS_DIR / name / "domain.pddl"
        return read_domain(Source(path, path.read_text()))

    assert why_not_interchangeable(domain("wipe")) is None
    why = why_not_interchangeable(domain("wipe_rinse"))
    assert why is not None and "load" in why


def test_large_wipe_rinse_tasks_take_the_satisficing_engine(tmp_path):
    """Load levels count wipes, so 20 wipe-rinse dirt go to LAMA, which rinses between fills."""
    from dataclasses import replace

    from tamp_wipe.core import Basin, Sponge

    scene = replace(_crumbs(20, seed=1), basins=(Basin("basin1", 0.35, -0.55),),
                    sponge=Sponge(capacity=1.5e-4))
    p = tmp_path / "r.pddl"
    p.write_text(problem_to_pddl(scene, domain="wipe-rinse"))
    plan = plan_task(load_problem(p), operators=OPS)
    names = [a[0] for a in plan.actions]
    assert plan.planner == "fast-downward lama-first" and names.count("wipe") == 20 and "rinse" in names


def test_fast_downward_is_ended_at_its_time_limit_and_leaves_no_process(tmp_path):
    """A search past its time limit raises TaskPlanFailed; no Fast Downward process or folder is left."""
    import glob
    import tempfile

    import pytest

    from tamp_wipe.core.processes import descendants
    from tamp_wipe.task import planner
    from tamp_wipe.task.planner import TaskPlanFailed

    def fast_downward_children():
        out = []
        for p in descendants():
            try:
                cmd = open(f"/proc/{p.pid}/cmdline", "rb").read()
            except OSError:
                continue
            if b"fast_downward" in cmd or b"downward" in cmd:
                out.append(p.pid)
        return out

    lp = load(tmp_path, _crumbs(300, seed=2))
    before = set(glob.glob(f"{tempfile.gettempdir()}/tamp_wipe_fd_*"))
    old = planner.OPTIMAL_MAX_DIRT
    planner.OPTIMAL_MAX_DIRT = 10**6  # the full optimal search: far longer than the limit
    try:
        with pytest.raises(TaskPlanFailed, match="time limit"):
            plan_task(lp, operators=OPS, time_limit_s=1.0)
    finally:
        planner.OPTIMAL_MAX_DIRT = old
    assert fast_downward_children() == []
    assert set(glob.glob(f"{tempfile.gettempdir()}/tamp_wipe_fd_*")) <= before


def test_planning_under_a_lower_inherited_memory_limit(tmp_path):
    """A caller's hard address-space limit below ours is kept, not raised (which the OS refuses)."""
    import subprocess
    import sys

    src = tmp_path / "p.pddl"
    src.write_text(problem_to_pddl(_crumbs(3, seed=4)))
    code = (
        "import resource, sys\n"
        "lim = 3 * 1024**3\n"
        "resource.setrlimit(resource.RLIMIT_AS, (lim, lim))\n"
        "from tamp_wipe.core.registry import load_operators\n"
        "from tamp_wipe.task.planner import plan_task\n"
        "from tamp_wipe.task.problem_io import load_problem\n"
        f"plan = plan_task(load_problem({str(src)!r}), operators=load_operators())\n"
        "print(len(plan.actions))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-500:]
    assert int(out.stdout.split()[-1]) > 0
