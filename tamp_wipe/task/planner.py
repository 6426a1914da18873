"""Symbolic planning: the wipe task with geometry-derived costs, solved by Fast Downward.

Fast Downward reads no fractional numbers, so the planning task is written afresh from the
parsed problem: its objects, its boolean facts, the objects, facts and integer costs the
domain's operators derive from geometry (:meth:`~tamp_wipe.core.operators.Operator.task_facts`,
:meth:`~tamp_wipe.core.operators.Operator.cost_facts`), the goal plus ``(free)`` (the
sponge ends lifted), and ``(:metric minimize (total-cost))``.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any, NamedTuple

from tamp_wipe.core.errors import TampWipeError
from tamp_wipe.core.operators import Action, Operator
from tamp_wipe.core.scene import Scene
from tamp_wipe.task.problem_io import GEOMETRY_FLUENTS, LoadedProblem

HOME = "home"
"""The parking location of the arm (a constant of the wipe domains): where a problem that
does not say where the arm is starts."""


class TaskPlanFailed(TampWipeError):
    """Fast Downward found no plan (the goal is unreachable symbolically)."""


class TaskPlan(NamedTuple):
    """A symbolic plan.

    Attributes:
        actions: Ground actions in order.
        cost: Total cost [mm of sponge travel].
        planning_time_s: Wall time of writing, parsing and solving [s].
        planner: Engine name.
    """

    actions: tuple[Action, ...]
    cost: int
    planning_time_s: float
    planner: str


def _pddl(e: Any) -> str:
    """A unified-planning boolean expression as PDDL."""
    if e.is_and():
        return "(and " + " ".join(_pddl(a) for a in e.args) + ")"
    if e.is_or():
        return "(or " + " ".join(_pddl(a) for a in e.args) + ")"
    if e.is_not():
        return f"(not {_pddl(e.arg(0))})"
    if e.is_equals():
        return f"(= {_pddl(e.arg(0))} {_pddl(e.arg(1))})"
    if e.is_object_exp():
        return e.object().name
    if e.is_fluent_exp():
        args = "".join(" " + a.object().name for a in e.args)
        return f"({e.fluent().name}{args})"
    if e.is_true():
        return "(and)"
    raise TaskPlanFailed(f"goal expression {e} is not supported")


def planning_task_pddl(
    problem: LoadedProblem,
    scene: Scene | None = None,
    *,
    operators: Mapping[str, type[Operator]],
) -> str:
    """The problem Fast Downward gets: boolean facts, integer costs, goal and metric.

    The dirt (objects, ``on`` and ``dirty`` facts, ``(not (dirty d))`` goals) comes from
    ``scene``, so the task can be planned over perceived dirt or without unreachable dirt;
    every other object, fact and goal comes from the parsed problem.

    Args:
        problem: The parsed problem (its objects, facts and goal).
        scene: Geometry and dirt to plan for (default: the problem's own).
        operators: Operators of the domain's actions (in the domain's order): their
            :meth:`Operator.task_facts` add derived objects and facts, their
            :meth:`Operator.cost_facts` the values of the cost functions.
    """
    pb = problem.up_problem
    scene = scene or problem.scene
    given_dirt = {o.name for o in pb.all_objects if o.type.name == "dirt"}
    by_type: dict[str, list[str]] = {"surface": list(scene.surfaces), "dirt": [d.name for d in scene.dirt]}
    for obj in pb.all_objects:
        if obj.name != HOME and obj.type.name not in ("surface", "dirt"):
            by_type.setdefault(obj.type.name, []).append(obj.name)
    extra_facts: list[str] = []
    ops = [operators[a.name] for a in pb.actions if a.name in operators]
    for op in ops:
        objs, facts_ = op.task_facts(scene)
        for t, names in objs.items():
            by_type.setdefault(t, []).extend(names)
        extra_facts += facts_
    objects = " ".join(f"{' '.join(names)} - {t}" for t, names in by_type.items() if names)

    def mentions_dirt(fexp: Any) -> bool:
        return any(a.is_object_exp() and a.object().name in given_dirt for a in fexp.args)

    facts = [f"(on {d.name} {d.surface})" for d in scene.dirt] + extra_facts
    facts += [f"(dirty {d.name})" for d in scene.dirt]
    for fexp, value in pb.explicit_initial_values.items():
        f = fexp.fluent()
        if mentions_dirt(fexp) or f.name in GEOMETRY_FLUENTS:
            continue
        if f.type.is_bool_type() and value.is_true():
            facts.append(_pddl(fexp))
        elif not f.type.is_bool_type():
            facts.append(f"(= {_pddl(fexp)} {int(round(float(value.constant_value())))})")
    given = {fexp.fluent().name for fexp in pb.explicit_initial_values}
    if "arm-at" not in given:
        facts += [f"(arm-at {HOME})", "(free)"]
    for op in ops:
        facts += op.cost_facts(scene)
    facts.append("(= (total-cost) 0)")
    goals = [g for g in _conjuncts(pb.goals) if not _is_clean_goal(g, given_dirt)]
    goal_text = " ".join([_pddl(g) for g in goals] + [f"(not (dirty {d.name}))" for d in scene.dirt])
    init = "\n    ".join(facts)
    return (
        f"(define (problem {pb.name}-task)\n  (:domain {problem.domain_name})\n"
        f"  (:objects {objects})\n  (:init\n    {init})\n"
        f"  (:goal (and {goal_text} (free)))\n  (:metric minimize (total-cost)))\n"
    )


def _conjuncts(goals: Any) -> list[Any]:
    out: list[Any] = []
    for g in goals:
        out.extend(_conjuncts(g.args) if g.is_and() else [g])
    return out


def _is_clean_goal(g: Any, dirt: set[str]) -> bool:
    """Whether ``g`` is ``(not (dirty d))`` for one of ``dirt``."""
    return (
        g.is_not()
        and g.arg(0).is_fluent_exp()
        and g.arg(0).fluent().name == "dirty"
        and g.arg(0).args[0].object().name in dirt
    )


@contextmanager
def _private_cwd() -> Iterator[None]:
    """Run inside a fresh temporary working directory, then return to the old one.

    Fast Downward's driver writes its translation (``output.sas``) into the working
    directory: two planners in one directory (``eval --workers 2``) read each other's task,
    and a user's own ``output.sas`` would be overwritten.
    """
    old = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="tamp_wipe_fd_") as tmp:
        os.chdir(tmp)
        try:
            yield
        finally:
            os.chdir(old)


def plan_task(
    problem: LoadedProblem,
    scene: Scene | None = None,
    *,
    operators: Mapping[str, type[Operator]],
    optimal: bool = True,
) -> TaskPlan:
    """Plan the wipe task with Fast Downward through unified-planning.

    Args:
        problem: The parsed problem.
        scene: Geometry for the costs (default: the problem's).
        operators: Operators whose derived facts and costs join the task (see
            :func:`planning_task_pddl`) and give the plan's cost.
        optimal: A* with an admissible heuristic (``fast-downward-opt``) when True, else
            Fast Downward's satisficing default.

    Returns:
        The plan.

    Raises:
        TaskPlanFailed: No plan exists or the planner failed.
    """
    t0 = time.perf_counter()
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    get_environment().credits_stream = None
    text = planning_task_pddl(problem, scene, operators=operators)
    up_task = PDDLReader().parse_problem_string(
        problem.domain_path.read_text(encoding="utf-8"), text
    )
    engine = "fast-downward-opt" if optimal else "fast-downward"
    import warnings

    with warnings.catch_warnings(), _private_cwd():
        warnings.simplefilter("ignore")
        with OneshotPlanner(name=engine) as planner:
            result = planner.solve(up_task)
    if result.plan is None:
        raise TaskPlanFailed(
            f"{engine} found no plan for {problem.name} ({result.status.name.lower()})",
            info={"status": result.status.name, "task": text},
        )
    actions = tuple(
        (a.action.name,) + tuple(p.object().name for p in a.actual_parameters)
        for a in result.plan.actions
    )
    scene = scene or problem.scene
    cost = _plan_cost(actions, scene, operators)
    return TaskPlan(actions, cost, time.perf_counter() - t0, engine)


def _plan_cost(actions: tuple[Action, ...], scene: Scene, operators: Mapping[str, type[Operator]]) -> int:
    """The plan's cost: each action's :meth:`Operator.action_cost` (1 for an action without operator)."""
    return sum(operators[a[0]].action_cost(a, scene) if a[0] in operators else 1 for a in actions)
