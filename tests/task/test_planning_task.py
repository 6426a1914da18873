"""The task Fast Downward gets, its engine and the dirt groups, checked without running a planner."""

from dataclasses import replace
from pathlib import Path

import pytest

from tamp_wipe.core import DirtPatch, InvalidArgument, Plate, Scene
from tamp_wipe.core.errors import InvalidProblem
from tamp_wipe.core.registry import load_operators
from tamp_wipe.task import problem_to_pddl
from tamp_wipe.task.fast_downward import OPTIMAL, TaskPlanFailed
from tamp_wipe.task.pddl import read_domain
from tamp_wipe.task.pddl_problem import read_problem
from tamp_wipe.task.planner import TaskPlannerConfig, choose_engine, planning_task_pddl
from tamp_wipe.task.planning_task import (
    HOME,
    build_task,
    goal_literals_hold,
    initial_facts,
    parse_facts,
)
from tamp_wipe.task.problem_io import load_problem
from tamp_wipe.task.sexpr import Source
from tamp_wipe.task.surfaces import expand, group_dirt, representatives_task, why_not_interchangeable

OPS = load_operators()
SCENE = Scene(
    plates=(Plate("plate1", 0.5, -0.2),),
    dirt=(DirtPatch("d1", "table", 0.6, 0.2, 0.015), DirtPatch("d2", "plate1", 0.52, -0.18, 0.02),
          DirtPatch("d3", "table", 0.55, 0.0, 0.01)),
)


def _load(tmp_path: Path, text: str):
    p = tmp_path / "p.pddl"
    p.write_text(text)
    return load_problem(p)


def _reread(task):
    """The written domain and problem read back by our own PDDL reader."""
    domain = read_domain(Source(Path("<domain>"), task.domain_pddl()))
    return domain, read_problem(Source(Path("<problem>"), task.problem_pddl()), domain)


def test_the_task_holds_the_scenes_dirt_with_their_geometric_costs(tmp_path):
    """Objects, facts and goals of the scene's dirt; the operators' costs, rounded to integers."""
    lp = _load(tmp_path, problem_to_pddl(SCENE))
    task = build_task(lp, SCENE, OPS)
    assert task.objects == {"location": [HOME], "surface": ["table", "plate1"], "dirt": ["d1", "d2", "d3"]}
    assert set(task.facts) == {("on", d.name, d.surface) for d in SCENE.dirt} | {
        ("dirty", d.name) for d in SCENE.dirt} | {("arm-at", HOME), ("free",)}
    assert task.goal == [(False, ("dirty", d.name)) for d in SCENE.dirt] + [(True, ("free",))]
    for d in SCENE.dirt:
        cost = OPS["wipe"].action_cost(("wipe", d.name, d.surface), SCENE)
        assert task.numbers[("wipe-cost", d.name)] == round(cost)
    cost = OPS["approach"].action_cost(("approach", "table", "plate1"), SCENE)
    assert task.numbers[("travel-cost", "table", "plate1")] == round(cost)
    assert all(isinstance(v, int) for v in task.numbers.values())


def test_the_written_task_reads_back_as_the_same_task(tmp_path):
    """What Fast Downward reads: the same objects, facts, costs and goal; no geometry left in the domain."""
    lp = _load(tmp_path, problem_to_pddl(SCENE))
    task = build_task(lp, SCENE, OPS)
    domain, pb = _reread(task)
    assert pb.name == f"{lp.name}-task" and pb.domain_name == lp.domain.name
    assert set(pb.facts) == set(task.facts)
    assert {k: v for k, v in pb.numbers.items() if k != ("total-cost",)} == task.numbers
    assert pb.numbers[("total-cost",)] == 0
    assert list(pb.goal) == task.goal
    assert {o: t for o, t in pb.objects.items()} == task.object_type()
    assert set(domain.functions) == {"travel-cost", "wipe-cost", "total-cost"}
    assert ":numeric-fluents" not in domain.requirements and not domain.constants
    assert domain.types == {t: p for t, p in lp.domain.types.items()}
    assert set(domain.predicates) == set(lp.domain.predicates)
    assert [(a.name, a.params, repr(a.precondition), repr(a.effect)) for a in domain.actions] == [
        (a.name, a.params, repr(a.precondition), repr(a.effect)) for a in lp.domain.actions]
    assert planning_task_pddl(lp, operators=OPS) == task.problem_pddl()


def test_dirt_left_out_of_the_scene_is_neither_an_object_nor_a_fact_nor_a_cost(tmp_path):
    lp = _load(tmp_path, problem_to_pddl(SCENE))
    task = build_task(lp, replace(SCENE, dirt=SCENE.dirt[1:]), OPS)
    assert task.objects["dirt"] == ["d2", "d3"]
    named = [a for f in task.facts for a in f[1:]] + [a for k in task.numbers for a in k[1:]]
    named += [a for _, g in task.goal for a in g[1:]]
    assert "d1" not in named and ("wipe-cost", "d2") in task.numbers


def test_a_goal_about_dirt_no_longer_planned_for_fails_naming_it(tmp_path):
    text = problem_to_pddl(SCENE).replace("(not (dirty d1))", "(not (dirty d1)) (on d1 table)")
    lp = _load(tmp_path, text)
    with pytest.raises(TaskPlanFailed) as err:
        build_task(lp, replace(SCENE, dirt=SCENE.dirt[1:]), OPS)
    assert "the goal (on d1 table) names d1" in str(err.value)
    assert err.value.info == {"status": "UNSOLVABLE"}
    text = problem_to_pddl(SCENE).replace("(not (dirty d1))", "(not (dirty d1)) (not (on d1 table))")
    with pytest.raises(TaskPlanFailed, match=r"\(not \(on d1 table\)\)"):
        build_task(_load(tmp_path, text), replace(SCENE, dirt=SCENE.dirt[1:]), OPS)


def test_an_arm_placed_by_the_problem_is_not_parked_at_home_and_other_goals_are_kept(tmp_path):
    text = problem_to_pddl(SCENE).replace("(:init", "(:init (arm-at table) (free)")
    text = text.replace("(not (dirty d1))", "(not (dirty d1)) (arm-at plate1)")
    lp = _load(tmp_path, text)
    task = build_task(lp, SCENE, OPS)
    assert ("arm-at", "table") in task.facts and ("arm-at", HOME) not in task.facts
    assert task.facts.count(("free",)) == 1
    assert (True, ("arm-at", "plate1")) in task.goal and task.goal.count((True, ("free",))) == 1
    assert initial_facts(lp) >= {("arm-at", "table"), ("free",)} and ("arm-at", HOME) not in initial_facts(lp)
    assert not goal_literals_hold(lp)
    plain = _load(tmp_path, problem_to_pddl(SCENE))
    assert {("arm-at", HOME), ("free",), ("dirty", "d1")} <= initial_facts(plain)
    assert goal_literals_hold(plain)


def test_a_goal_of_free_is_not_written_twice(tmp_path):
    lp = _load(tmp_path, problem_to_pddl(SCENE).replace("(not (dirty d1))", "(not (dirty d1)) (free)"))
    task = build_task(lp, SCENE, OPS)
    assert task.goal.count((True, ("free",))) == 1


def _with_goal(tmp_path, extra):
    """The test scene's problem with ``extra`` goal literals beside (not (dirty d1)), loaded."""
    text = problem_to_pddl(SCENE)
    return _load(tmp_path, text.replace("(not (dirty d1))", f"(not (dirty d1)) {extra}"))


def test_goal_literals_hold_reads_equality_and_negation(tmp_path):
    assert goal_literals_hold(_with_goal(tmp_path, "(free)"))
    assert not goal_literals_hold(_with_goal(tmp_path, "(not (free))"))
    assert goal_literals_hold(_with_goal(tmp_path, "(not (arm-at table))"))


def test_costs_the_operators_derive_may_not_be_given_and_given_costs_must_be_integers(tmp_path):
    """The problem's own numbers: derived costs refused, non-integer or negative ones refused, others kept."""
    base = problem_to_pddl(SCENE)
    lp = _load(tmp_path, base.replace("(:init", "(:init (= (wipe-cost d1) 5)"))
    with pytest.raises(InvalidProblem, match=r"\(wipe-cost d1\) is derived from geometry"):
        build_task(lp, SCENE, OPS)
    lp = _load(tmp_path, base.replace("(:init", "(:init (= (wipe-cost d1) 5)"))
    task = build_task(lp, SCENE, {k: v for k, v in OPS.items() if k != "wipe"})
    assert task.numbers[("wipe-cost", "d1")] == 5 and isinstance(task.numbers[("wipe-cost", "d1")], int)
    assert ("wipe-cost", "d2") not in task.numbers
    for bad in ("2.5", "-3"):
        lp = _load(tmp_path, base.replace("(:init", f"(:init (= (wipe-cost d1) {bad})"))
        with pytest.raises(InvalidProblem, match="integer costs >= 0") as err:
            build_task(lp, SCENE, {k: v for k, v in OPS.items() if k != "wipe"})
        assert "(wipe-cost d1)" in str(err.value)
    lp = _load(tmp_path, base.replace("(:init", "(:init (= (total-cost) 0)"))
    task = build_task(lp, SCENE, OPS)
    assert ("total-cost",) not in task.numbers and task.problem_pddl().count("(total-cost) 0") == 1


def test_operator_facts_are_checked_against_the_domain():
    domain = _load_domain()
    facts, numbers = parse_facts(["(on d1 table)", "(= (wipe-cost d1) 12.5)"], domain, "ops")
    assert facts == [("on", "d1", "table")] and numbers == {("wipe-cost", "d1"): 12.5}
    for text, why in (["(spin d1)", "predicate 'spin' is not in domain 'wipe'"],
                      ["(= (speed d1) 2)", "function 'speed' is not in domain 'wipe'"],
                      ["(= (wipe-cost d1) fast)", r"expected \(= \(FUNCTION ARGS\) NUMBER\)"],
                      ["d1", "expected a fact"], ["()", "expected a fact"]):
        with pytest.raises(InvalidProblem, match=why) as err:
            parse_facts([text], domain, "ops")
        assert str(err.value).startswith("<ops>:1:")


def _load_domain():
    from tamp_wipe import DOMAINS_DIR

    path = DOMAINS_DIR / "wipe" / "domain.pddl"
    return read_domain(Source(path, path.read_text()))


def test_dirt_on_one_surface_are_one_group_and_the_plan_is_expanded_in_group_order(tmp_path):
    task = build_task(_load(tmp_path, problem_to_pddl(SCENE)), SCENE, OPS)
    groups = group_dirt(task)
    assert groups == {"d1": ["d1", "d3"], "d2": ["d2"]}
    reps = representatives_task(task, groups)
    assert reps.objects["dirt"] == ["d1", "d2"] and "location" in reps.objects
    named = [a for f in reps.facts for a in f[1:]] + [a for k in reps.numbers for a in k[1:]]
    assert "d3" not in named and all("d3" not in g[1] for g in reps.goal)
    assert ("wipe-cost", "d1") in reps.numbers and len(reps.goal) == len(task.goal) - 1
    plan = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"), ("ascend", "table"))
    assert expand(plan, groups) == plan[:3] + (("wipe", "d3", "table"),) + plan[3:]


def test_dirt_named_together_in_a_fact_or_a_goal_cannot_be_grouped(tmp_path):
    task = build_task(_load(tmp_path, problem_to_pddl(SCENE)), SCENE, OPS)
    task.facts.append(("on", "d1", "d3"))
    assert group_dirt(task) is None
    task = build_task(_load(tmp_path, problem_to_pddl(SCENE)), SCENE, OPS)
    task.goal.append((True, ("on", "d1", "d3")))
    assert group_dirt(task) is None
    task = build_task(_load(tmp_path, problem_to_pddl(SCENE)), SCENE, OPS)
    task.goal.append((False, ("on", "d3", "plate1")))  # d3 is now said something d1 is not
    assert group_dirt(task) == {"d1": ["d1"], "d2": ["d2"], "d3": ["d3"]}


def test_the_engine_follows_the_dirt_count_and_the_groups(tmp_path):
    task = build_task(_load(tmp_path, problem_to_pddl(SCENE)), SCENE, OPS)
    engine, planned, groups, why = choose_engine(task)
    assert engine == OPTIMAL and planned is task and groups is None and "3 dirt" in why
    engine, planned, groups, why = choose_engine(task, optimal_max_dirt=3)
    assert engine == OPTIMAL and groups is None
    engine, planned, groups, why = choose_engine(task, optimal_max_dirt=2)
    assert engine.optimal and engine.search == OPTIMAL.search
    assert engine.name == f"{OPTIMAL.name} over surfaces"
    assert groups == {"d1": ["d1", "d3"], "d2": ["d2"]} and planned.objects["dirt"] == ["d1", "d2"]
    assert "2 group(s)" in why
    engine, planned, groups, why = choose_engine(task, optimal_max_dirt=1)
    assert not engine.optimal and planned is task and groups is None
    assert "2 groups of interchangeable dirt, more than 1" in why
    engine, planned, groups, why = choose_engine(task, optimal=False)
    assert not engine.optimal and planned is task and groups is None
    task.facts.append(("on", "d1", "d3"))
    engine, _, groups, why = choose_engine(task, optimal_max_dirt=1)
    assert not engine.optimal and groups is None and "names two dirt" in why


def test_the_default_optimal_limit_takes_a_dozen_dirt_whole():
    """12 table dirt go to the whole-task optimal search, 13 over surfaces (one group)."""
    from tamp_wipe.task.planner import OPTIMAL_MAX_DIRT

    def task_of(n, tmp):
        sc = Scene(dirt=tuple(DirtPatch(f"d{i}", "table", 0.5 + 0.01 * i, 0.0, 0.003) for i in range(n)))
        p = tmp / f"p{n}.pddl"
        p.write_text(problem_to_pddl(sc))
        return build_task(load_problem(p), sc, OPS)

    import tempfile

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        assert choose_engine(task_of(OPTIMAL_MAX_DIRT, tmp))[2] is None
        assert choose_engine(task_of(OPTIMAL_MAX_DIRT + 1, tmp))[2] is not None


def test_why_dirt_are_not_interchangeable_names_the_cause():
    domain = _load_domain()
    assert why_not_interchangeable(domain) is None

    def with_action(text):
        src = domain.source.text.replace("  (:action ascend", text + "\n  (:action ascend")
        return read_domain(Source(Path("<d>"), src))

    two = with_action("  (:action swap :parameters (?a - dirt ?b - dirt) :precondition (and (dirty ?a))"
                      " :effect (and (not (dirty ?b))))")
    assert "swap takes two dirt" in why_not_interchangeable(two)
    other = with_action("  (:action smear :parameters (?a - dirt ?s - surface) :precondition (and (dirty ?a))"
                        " :effect (and (in-contact ?s)))")
    assert "smear changes" in why_not_interchangeable(other)
    wide = with_action("  (:action poke :parameters (?o - object) :precondition (and (free))"
                       " :effect (and (free)))")
    assert "poke's parameter ?o can be a dirt" in why_not_interchangeable(wide)
    quant = with_action("  (:action all :parameters (?s - surface) :precondition (and (free))"
                        " :effect (forall (?d - dirt) (not (dirty ?d))))")
    assert "all has quantified" in why_not_interchangeable(quant)
    nodirt = read_domain(Source(Path("<d>"), domain.source.text.replace("dirt", "crumb")))
    assert "no type 'dirt'" in why_not_interchangeable(nodirt)
    const = read_domain(Source(Path("<d>"), domain.source.text.replace(
        "(:constants home - location)", "(:constants home - location spot - dirt)")))
    assert "dirt constants" in why_not_interchangeable(const)


@pytest.mark.parametrize(("kw", "name"), [({"optimal_max_dirt": -1}, "optimal_max_dirt"),
                                          ({"optimal_max_dirt": True}, "optimal_max_dirt"),
                                          ({"optimal_max_dirt": 2.0}, "optimal_max_dirt"),
                                          ({"time_limit_s": 0.0}, "time_limit_s"),
                                          ({"time_limit_s": float("inf")}, "time_limit_s"),
                                          ({"planner": " "}, "planner"), ({"planner": 3}, "planner")])
def test_task_planner_settings_are_checked_naming_the_setting(kw, name):
    with pytest.raises(InvalidArgument, match=f"task_planner.{name}"):
        TaskPlannerConfig(**kw)
    assert TaskPlannerConfig(optimal_max_dirt=0).optimal_max_dirt == 0
    assert TaskPlannerConfig(time_limit_s=0.5).time_limit_s == 0.5


def _wipe_rinse(tmp_path):
    from tamp_wipe.core import Basin, Sponge

    scene = replace(SCENE, basins=(Basin("basin1", 0.35, -0.55),), sponge=Sponge(capacity=1.5e-4))
    return scene, _load(tmp_path, problem_to_pddl(scene, domain="wipe-rinse"))


def test_a_wipe_rinse_task_holds_the_basins_and_the_rinse_operators_load_levels(tmp_path):
    from tamp_wipe.domains.wipe_rinse.operators import wipes_per_fill

    scene, lp = _wipe_rinse(tmp_path)
    task = build_task(lp, scene, OPS)
    assert task.objects["basin"] == ["basin1"]
    n = wipes_per_fill(scene)
    assert task.objects["level"] == [f"l{i}" for i in range(n + 1)]
    assert {("load", "l0"), ("empty-level", "l0")} <= set(task.facts)
    assert sum(f[0] == "next-level" for f in task.facts) == n
    assert len(task.facts) == len(set(task.facts))
    engine, _, groups, why = choose_engine(task, optimal_max_dirt=1)
    assert not engine.optimal and groups is None and why_not_interchangeable(lp.domain) in why


def test_the_scenes_dirt_replaces_the_problems_where_it_moved(tmp_path):
    """Perceived dirt elsewhere than the problem says: its facts are the scene's, each once."""
    lp = _load(tmp_path, problem_to_pddl(SCENE))
    d1 = replace(SCENE.dirt[0], surface="plate1", x_m=0.5, y_m=-0.2)
    moved = replace(SCENE, dirt=(d1, *SCENE.dirt[1:]))
    task = build_task(lp, moved, OPS)
    assert ("on", "d1", "plate1") in task.facts and ("on", "d1", "table") not in task.facts
    assert len(task.facts) == len(set(task.facts))
    assert planning_task_pddl(lp, moved, operators=OPS) == task.problem_pddl()


def test_facts_and_costs_about_objects_the_scene_no_longer_holds_are_left_out(tmp_path):
    """A plate gone from the scene: the arm's place over it and a cost given for its dirt go too."""
    text = problem_to_pddl(SCENE).replace("(:init", "(:init (arm-at plate1) (free) (= (wipe-cost d2) 4)")
    lp = _load(tmp_path, text)
    scene = Scene(dirt=(SCENE.dirt[0], SCENE.dirt[2]))
    task = build_task(lp, scene, {k: v for k, v in OPS.items() if k != "wipe"})
    named = {a for f in task.facts for a in f[1:]} | {a for k in task.numbers for a in k[1:]}
    assert not named & {"plate1", "d2"}
    assert ("free",) in task.facts and ("dirty", "d3") in task.facts and ("on", "d3", "table") in task.facts


def test_a_cost_for_a_function_the_operators_derive_is_refused_at_its_line(tmp_path):
    """Even for arguments the operators do not derive it for ((travel-cost table table))."""
    text = problem_to_pddl(SCENE).replace("(:init", "(:init\n    (= (travel-cost table table) 3)")
    lp = _load(tmp_path, text)
    with pytest.raises(InvalidProblem, match=r"p.pddl:5:\d+: \(travel-cost table table\) is derived"):
        build_task(lp, SCENE, OPS)
    text = problem_to_pddl(SCENE).replace("(:init", "(:init\n    (= (wipe-cost d1) 2.5)")
    with pytest.raises(InvalidProblem, match=r"p.pddl:5:\d+: \(wipe-cost d1\) = 2.5"):
        build_task(_load(tmp_path, text), SCENE, {k: v for k, v in OPS.items() if k != "wipe"})
    text = problem_to_pddl(SCENE).replace("(:init", "(:init (= (wipe-cost d1) 0)")
    task = build_task(_load(tmp_path, text), SCENE, {k: v for k, v in OPS.items() if k != "wipe"})
    assert task.numbers[("wipe-cost", "d1")] == 0


def test_extra_objects_of_the_problem_are_kept_with_their_type(tmp_path):
    text = problem_to_pddl(SCENE).replace("- dirt)", "- dirt shelf - location)")
    task = build_task(_load(tmp_path, text), SCENE, OPS)
    assert task.objects["location"] == [HOME, "shelf"]


def test_equality_goals_hold_as_equality(tmp_path):
    assert goal_literals_hold(_with_goal(tmp_path, "(not (= table plate1))"))
    assert not goal_literals_hold(_with_goal(tmp_path, "(= table plate1)"))
    assert goal_literals_hold(_with_goal(tmp_path, "(= table table)"))


def test_a_positive_and_a_negative_goal_on_otherwise_alike_dirt_keep_them_apart(tmp_path):
    task = build_task(_load(tmp_path, problem_to_pddl(SCENE)), SCENE, OPS)
    task.goal = [g for g in task.goal if g != (False, ("dirty", "d3"))] + [(True, ("dirty", "d3"))]
    groups = group_dirt(task)
    assert groups == {"d1": ["d1"], "d2": ["d2"], "d3": ["d3"]}


def test_the_representatives_task_is_written_like_the_whole_one(tmp_path):
    lp = _load(tmp_path, problem_to_pddl(SCENE))
    task = build_task(lp, SCENE, OPS)
    reps = representatives_task(task, group_dirt(task))
    domain, pb = _reread(reps)
    assert pb.name == f"{lp.name}-task" and reps.domain_pddl() == task.domain_pddl()
    assert set(pb.facts) == set(reps.facts) and "d3" not in pb.objects


def test_a_parameter_of_a_supertype_of_dirt_blocks_the_grouping():
    domain = _load_domain()
    text = domain.source.text.replace("dirt - object)", "dirt - thing\n          thing - object)")
    poke = "  (:action poke :parameters (?t - thing) :precondition (and (free)) :effect (and (free)))"
    text = text.replace("  (:action ascend", poke + "\n  (:action ascend")
    why = why_not_interchangeable(read_domain(Source(Path("<d>"), text)))
    assert "poke's parameter ?t can be a dirt" in why


def test_fast_downwards_plan_costs_what_its_actions_cost_and_its_failure_names_the_problem(tmp_path):
    """One planner run per case (about a second each): whole task, over surfaces, no plan."""
    from tamp_wipe.task.planner import plan_task

    lp = _load(tmp_path, problem_to_pddl(SCENE))
    plan = plan_task(lp, operators=OPS)
    assert plan.planner == OPTIMAL.name and plan.planning_time_s > 0.0
    assert plan.cost == sum(OPS[a[0]].action_cost(a, SCENE) for a in plan.actions)
    assert sorted(a[1] for a in plan.actions if a[0] == "wipe") == ["d1", "d2", "d3"]
    grouped = plan_task(lp, operators=OPS, optimal_max_dirt=2)
    assert grouped.planner == f"{OPTIMAL.name} over surfaces" and grouped.cost == plan.cost
    wipes = [a[1] for a in grouped.actions if a[0] == "wipe"]
    assert sorted(wipes) == ["d1", "d2", "d3"] and abs(wipes.index("d1") - wipes.index("d3")) == 1
    no_descend = {k: v for k, v in OPS.items() if k not in ("descend", "ascend")}
    cost = plan_task(lp, operators=no_descend).cost
    n_moves = sum(a[0] in ("descend", "ascend") for a in plan.actions)
    assert cost == sum(OPS[a[0]].action_cost(a, SCENE) for a in plan.actions if a[0] in no_descend) + n_moves
    text = problem_to_pddl(SCENE).replace("(not (dirty d1))", "(not (dirty d1)) (in-contact table)")
    bad = _load(tmp_path, text)
    with pytest.raises(TaskPlanFailed) as err:
        plan_task(bad, operators=OPS)
    assert str(err.value).startswith(f"{OPTIMAL.name} found no plan for {bad.name}: ")
    assert err.value.info["task"] == build_task(bad, SCENE, OPS).problem_pddl()


def test_a_unified_planning_engine_gets_the_same_representatives_and_is_named_so(tmp_path):
    pytest.importorskip("unified_planning")
    from tamp_wipe.task.planner import plan_task

    lp = _load(tmp_path, problem_to_pddl(SCENE))
    whole = plan_task(lp, operators=OPS)
    plan = plan_task(lp, operators=OPS, optimal_max_dirt=2, planner="fast-downward-opt")
    assert plan.planner == "fast-downward-opt (unified-planning) over surfaces" and plan.cost == whole.cost
    assert sorted(a[1] for a in plan.actions if a[0] == "wipe") == ["d1", "d2", "d3"]
    assert plan_task(lp, operators=OPS, planner="fast-downward-opt").planner == \
        "fast-downward-opt (unified-planning)"
