"""The plan-refine-execute(-observe) loop behind ``tamp-wipe solve`` and ``tamp-wipe plan``."""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from tamp_wipe.core.errors import ExecutionFailed, ForceLimit, RefinementFailed
from tamp_wipe.core.operators import Operator, Refinement
from tamp_wipe.core.registry import get_operator, load_operators
from tamp_wipe.core.scene import Scene
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.refine import Failure, PlanRefinementFailed, refine_plan
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.ik import IKConfig, IKSolver, default_solver
from tamp_wipe.motion.planner import MotionPlanner
from tamp_wipe.robots import RobotDescription, default_robot
from tamp_wipe.skills import SkillMetrics
from tamp_wipe.task.planner import TaskPlan, TaskPlanFailed, plan_task
from tamp_wipe.task.problem_io import LoadedProblem


@dataclass
class RefinedPlan:
    """A symbolic plan with a grounding per action, and what could not be planned.

    Attributes:
        task_plan: Fast Downward's plan over the reachable dirt.
        refinements: One grounding per action.
        context: The refinement context (timing, motion planner, the operators' scratch).
        unreachable: Dirt name -> the failure that made it unreachable.
        partially_covered: Dirt name -> the share of it the plan covers, for the dirt the
            refinements work on only in part (their ``partial``) [0-1).
        failures: Every refinement failure met on the way.
        task_planning_s: Wall time of the symbolic planning [s].
    """

    task_plan: TaskPlan | None
    refinements: list[Refinement[Any]]
    context: RefineContext | None
    unreachable: dict[str, Failure] = field(default_factory=dict)
    failures: list[Failure] = field(default_factory=list)
    task_planning_s: float = 0.0
    partially_covered: dict[str, float] = field(default_factory=dict)


def _culprit(exc: PlanRefinementFailed, scene: Scene) -> tuple[str, str] | None:
    """What to drop after a refinement failure: ``("dirt", name)`` or ``("basin", name)``.

    The dirt named in the failure; else, when the failing move is to a basin, that basin
    (the dirt near it is not to blame); else the dirt nearest the failing target on its
    surface. None when nothing can be blamed.
    """
    f = exc.deepest
    if "dirt" in f.info:
        return "dirt", str(f.info["dirt"])
    surface = f.info.get("surface")
    if surface in {b.name for b in scene.basins}:
        return "basin", str(surface)
    target = f.info.get("target_position_m")
    if target is not None and scene.dirt:
        cands = [d for d in scene.dirt if surface is None or d.surface == surface]
        if surface is not None and not cands:
            return None
        cands = cands or list(scene.dirt)
        return "dirt", min(cands, key=lambda d: math.hypot(d.x_m - target[0], d.y_m - target[1])).name
    return None


def screen_unworkable(
    problem: LoadedProblem,
    scene: Scene,
    operators: Mapping[str, type[Operator]],
    robot: RobotDescription | None = None,
) -> tuple[Scene, dict[str, Failure]]:
    """The scene without the dirt an operator of the domain's actions says no plan can clean.

    ``robot`` is the arm the operators judge for (default: the default robot).

    Returns:
        (the scene, dirt name -> why it went: the operators'
        :meth:`~tamp_wipe.core.operators.Operator.unworkable`).
    """
    names = [a.name for a in problem.domain.actions]
    why: dict[str, Failure] = {}
    for name in names:
        op = operators.get(name)
        if op is None:
            continue
        for dirt, exc in op.unworkable(scene, robot).items():
            info = {**exc.info, "dirt": dirt}
            why.setdefault(dirt, Failure(-1, (name, dirt), type(exc).__name__, str(exc), info))
    if not why:
        return scene, why
    return replace(scene, dirt=tuple(d for d in scene.dirt if d.name not in why)), why


def refine(
    problem: LoadedProblem,
    scene: Scene,
    q_start: np.ndarray,
    config: SolveConfig,
    operators: Mapping[str, type[Operator]] | None = None,
) -> RefinedPlan:
    """Plan symbolically and ground the plan; drop what no grounding reaches, and re-plan.

    The task's dirt is ``scene``'s (the caller leaves out what the goal does not ask for:
    :attr:`LoadedProblem.goal_scene`, :func:`tamp_wipe.loop.observe.screen_goal`), less the
    dirt an operator calls unworkable; the goal's other literals are planned even without
    dirt. A grounding failure drops the dirt it names (or the one nearest its target) or,
    for a move to a basin, the basin, and plans again.

    Args:
        problem: The parsed problem (objects, facts, goal).
        scene: The scene to plan for (the problem's goal dirt, or the perceived one).
        q_start: The arm's configuration now [rad].
        config: Loop settings.
        operators: Action name -> operator class (default: the registered ones).

    Returns:
        The refined plan; ``refinements`` is empty when nothing is left to do.

    Raises:
        TaskPlanFailed: No symbolic plan (after what was dropped, which the message names).
        PlanRefinementFailed: A failure nothing can be blamed for.
    """
    operators = load_operators() if operators is None else operators
    mc = config.motion
    motion = (
        MotionPlanner.for_scene(scene, seed=config.seed, collision=mc.collision, config=mc.planner,
                                timing=mc.timing, robot=config.robot.description)
        if config.plan_motion else None
    )
    ik = ik_solver(config.ik, config.robot.description)
    tp = config.task_planner
    current, unreachable = screen_unworkable(problem, scene, operators, config.robot.description)
    failures: list[Failure] = list(unreachable.values())
    dropped: list[str] = []
    t_task = 0.0
    for _ in range(config.max_replans + 1):
        if not current.dirt and not problem.goal_literals:
            return RefinedPlan(None, [], None, unreachable, failures, t_task)
        try:
            task = plan_task(problem, current, operators=operators, optimal=tp.optimal,
                             time_limit_s=tp.time_limit_s, optimal_max_dirt=tp.optimal_max_dirt,
                             planner=tp.planner)
        except TaskPlanFailed as exc:
            if not dropped:
                raise
            why = f"{exc} once {'; '.join(dropped)} was left out"
            if not current.dirt:
                raise TaskPlanFailed(why, info=exc.info) from None
            # What was left out (a basin out of reach, say) makes the rest impossible too.
            for d in current.dirt:
                unreachable[d.name] = Failure(-1, ("plan",), "TaskPlanFailed", why, {"dirt": d.name})
            return RefinedPlan(None, [], None, unreachable, failures, t_task)
        t_task += task.planning_time_s
        if not task.actions:  # the goal holds already
            return RefinedPlan(task, [], None, unreachable, failures, t_task)
        ctx = RefineContext(
            scene=current,
            actions=task.actions,
            q=np.asarray(q_start, dtype=float),
            operators=operators,
            settings=config,
            ik=ik,
            motion=motion,
        )
        try:
            refs = refine_plan(ctx, max_backtracks=config.max_backtracks)
        except PlanRefinementFailed as exc:
            failures.extend(exc.failures)
            culprit = _culprit(exc, current)
            if culprit is None:
                raise
            kind, name = culprit
            dropped.append(f"{name} ({exc.deepest.message})")
            if kind == "basin":
                current = replace(current, basins=tuple(b for b in current.basins if b.name != name))
            else:
                unreachable[name] = exc.deepest
                current = replace(current, dirt=tuple(d for d in current.dirt if d.name != name))
            continue
        partial = {name: share for ref in refs for name, share in ref.partial.items()}
        return RefinedPlan(task, refs, ctx, unreachable, failures, t_task, partial)
    raise RefinementFailed(
        f"gave up after {config.max_replans} re-plans", info={"unreachable": list(unreachable)}
    )


def execute(
    plan: RefinedPlan,
    runtime: Runtime,
    operators: Mapping[str, type[Operator]],
    on_action: Callable[[int, Refinement[Any]], None] | None = None,
) -> list[Failure]:
    """Run every refinement on the runtime's world; stop at the first execution failure.

    The runtime's motion planner becomes the plan's own (the one that refined it), so a
    move planned again at execution continues that planner's random stream. A failing
    skill's metrics are logged like any other's (its force samples count in the report).
    A tripped force guard (:class:`~tamp_wipe.core.errors.ForceLimit`: the skill has backed
    off and lifted) ends the plan's execution too and is recorded in
    ``runtime.guard_events``; the caller plans again from where the arm is.

    Returns:
        The execution failures (at most one).
    """
    runtime.motion = plan.context.motion if plan.context is not None else None
    ops: dict[str, Operator] = {}
    for i, ref in enumerate(plan.refinements):
        name = ref.action[0]
        op = ops.setdefault(name, get_operator(name, operators)())
        if on_action is not None:
            on_action(i, ref)
        try:
            outcome = op.execute(ref, runtime)
        except ExecutionFailed as exc:
            metrics = exc.info.get("metrics")
            if isinstance(metrics, SkillMetrics):
                runtime.log(metrics)
            if isinstance(exc, ForceLimit):
                runtime.guard_events.append(_guard_event(i, ref.action, exc))
            runtime.surface, runtime.setpoint_n = None, None
            return [Failure(i, ref.action, type(exc).__name__, str(exc), dict(exc.info))]
        if not outcome.ok:
            return [Failure(i, ref.action, "ExecutionFailed", outcome.reason, dict(outcome.metrics))]
    return []


def _guard_event(index: int, action: tuple[str, ...], exc: ForceLimit) -> dict[str, Any]:
    """The JSON record of a tripped force guard: the action, where and when, the force."""
    info = exc.info
    return {
        "action_index": index,
        "action": list(action),
        "skill": info.get("skill"),
        "surface": info.get("surface"),
        "time_s": info.get("time_s"),
        "position_m": info.get("position_m"),
        "force_10ms_n": info.get("force_n"),
        "limit_n": info.get("limit_n"),
        "setpoint_n": info.get("setpoint_n"),
    }


@functools.lru_cache(maxsize=4)
def _ik_solver(config: IKConfig, robot: RobotDescription) -> IKSolver:
    return IKSolver(robot, config)


def ik_solver(config: IKConfig, robot: RobotDescription | None = None) -> IKSolver:
    """The IK solver of ``config`` on ``robot`` (default: the default robot).

    The shared default one, or one kept per config and robot (NLPs built once).
    """
    robot = robot if robot is not None else default_robot()
    if config == IKConfig() and robot is default_robot():
        return default_solver()
    return _ik_solver(config, robot)


def now() -> float:
    """Wall clock for stage timing [s]."""
    return time.perf_counter()
