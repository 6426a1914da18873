"""The wipe operators' cost hooks: geometry-derived costs in the task and in the plan's cost."""

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core import Basin, DirtPatch, Plate, Scene
from tamp_wipe.core.registry import load_operators
from tamp_wipe.operators.costs import travel_cost_mm, wipe_cost_mm
from tamp_wipe.task.planner import plan_task, planning_task_pddl
from tamp_wipe.task.problem_io import load_problem

SCENE = Scene(
    plates=(Plate("plate1", 0.5, -0.2),),
    basins=(Basin("basin1", 0.35, -0.55),),
    dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015), DirtPatch("d2", "plate1", 0.52, -0.18, 0.02)),
)


def test_approach_writes_travel_costs_between_every_two_locations():
    """home, the surfaces and the basins, every ordered pair once, in millimetres."""
    facts = load_operators()["approach"].cost_facts(SCENE)
    locations = ["home", "table", "plate1", "basin1"]
    pairs = [(a, b) for a in locations for b in locations if a != b]
    assert facts == [f"(= (travel-cost {a} {b}) {travel_cost_mm(SCENE, a, b)})" for a, b in pairs]


def test_wipe_writes_a_wipe_cost_per_dirt():
    """One wipe-cost per dirt: its diameter plus a sponge length [mm]."""
    assert load_operators()["wipe"].cost_facts(SCENE) == ["(= (wipe-cost d1) 110)", "(= (wipe-cost d2) 120)"]


def test_constant_cost_operators_write_nothing_and_cost_one():
    """descend, ascend and rinse add no cost facts; each of their actions costs 1."""
    ops = load_operators()
    for name, action in (("descend", ("descend", "table")), ("ascend", ("ascend", "table")),
                         ("rinse", ("rinse", "basin1", "l1", "l0"))):
        assert ops[name].cost_facts(SCENE) == [] and ops[name].action_cost(action, SCENE) == 1


def test_action_costs_are_the_costs_written_into_the_task():
    """An approach or wipe costs what its cost fact says."""
    ops = load_operators()
    assert ops["approach"].action_cost(("approach", "home", "plate1"), SCENE) == travel_cost_mm(
        SCENE, "home", "plate1"
    )
    assert f"(= (travel-cost home plate1) {travel_cost_mm(SCENE, 'home', 'plate1')})" in ops[
        "approach"
    ].cost_facts(SCENE)
    assert ops["wipe"].action_cost(("wipe", "d2", "plate1", "l0", "l1"), SCENE) == wipe_cost_mm(SCENE, "d2")


def test_cost_facts_close_the_initial_state_travel_first():
    """In the task, travel costs follow the given facts, then wipe costs, then the total cost."""
    lp = load_problem(DOMAINS_DIR / "wipe" / "problems" / "plate.pddl")
    text = planning_task_pddl(lp, operators=load_operators())
    init = text[text.index("(:init") : text.index("(:goal")].split("\n")
    costs = [line.strip() for line in init if "-cost" in line]
    n_loc = 1 + len(lp.scene.surfaces)
    n_travel = n_loc * (n_loc - 1)
    assert all("(travel-cost" in c for c in costs[:n_travel])
    assert all("(wipe-cost" in c for c in costs[n_travel:-1]) and costs[-1].startswith("(= (total-cost) 0)")


def test_plan_cost_is_the_sum_of_the_operators_action_costs():
    """The shipped five-dirt plan costs what it cost with the costs spelled in the planner (978 mm)."""
    lp = load_problem(DOMAINS_DIR / "wipe" / "problems" / "fig3_five_dirt.pddl")
    plan = plan_task(lp, operators=load_operators())
    expected = sum(
        travel_cost_mm(lp.scene, a[1], a[2]) if a[0] == "approach"
        else wipe_cost_mm(lp.scene, a[1]) if a[0] == "wipe" else 1
        for a in plan.actions
    )
    assert plan.cost == expected == 978
