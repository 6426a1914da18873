"""The plan-refine-execute(-observe) loop behind ``tamp-wipe solve`` and ``tamp-wipe plan``."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from tamp_wipe.core.errors import ExecutionFailed, RefinementFailed
from tamp_wipe.core.operators import Operator, Refinement
from tamp_wipe.core.registry import get_operator, load_operators
from tamp_wipe.core.scene import Scene
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.refine import Failure, PlanRefinementFailed, refine_plan
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.planner import MotionPlanner
from tamp_wipe.task.planner import TaskPlan, plan_task
from tamp_wipe.task.problem_io import LoadedProblem


@dataclass
class RefinedPlan:
    """A symbolic plan with a grounding per action, and what could not be planned.

    Attributes:
        task_plan: Fast Downward's plan over the reachable dirt.
        refinements: One grounding per action.
        context: The refinement context (timing, motion planner, the operators' scratch).
        unreachable: Dirt name -> the failure that made it unreachable.
        failures: Every refinement failure met on the way.
        task_planning_s: Wall time of the symbolic planning [s].
    """

    task_plan: TaskPlan | None
    refinements: list[Refinement[Any]]
    context: RefineContext | None
    unreachable: dict[str, Failure] = field(default_factory=dict)
    failures: list[Failure] = field(default_factory=list)
    task_planning_s: float = 0.0


def _culprit(exc: PlanRefinementFailed, scene: Scene) -> str | None:
    """The dirt to drop after a refinement failure: named in the failure, else nearest to it."""
    f = exc.deepest
    if "dirt" in f.info:
        return str(f.info["dirt"])
    target = f.info.get("target_position_m")
    if target is not None and scene.dirt:
        surface = f.info.get("surface")
        cands = [d for d in scene.dirt if surface is None or d.surface == surface] or list(scene.dirt)
        return min(cands, key=lambda d: math.hypot(d.x_m - target[0], d.y_m - target[1])).name
    return None


def refine(
    problem: LoadedProblem,
    scene: Scene,
    q_start: np.ndarray,
    config: SolveConfig,
    operators: Mapping[str, type[Operator]] | None = None,
) -> RefinedPlan:
    """Plan symbolically and ground the plan; drop dirt that no grounding reaches, and re-plan.

    Args:
        problem: The parsed problem (objects, facts, goal).
        scene: The scene to plan for (the problem's, or the perceived one).
        q_start: The arm's configuration now [rad].
        config: Loop settings.
        operators: Action name -> operator class (default: the registered ones).

    Returns:
        The refined plan; ``refinements`` is empty when no dirt is reachable.
    """
    operators = load_operators() if operators is None else operators
    motion = MotionPlanner.for_scene(scene, seed=config.seed) if config.plan_motion else None
    unreachable: dict[str, Failure] = {}
    failures: list[Failure] = []
    t_task = 0.0
    current = scene
    for _ in range(config.max_replans + 1):
        if not current.dirt:
            return RefinedPlan(None, [], None, unreachable, failures, t_task)
        task = plan_task(problem, current, operators=operators)
        t_task += task.planning_time_s
        ctx = RefineContext(
            scene=current,
            actions=task.actions,
            q=np.asarray(q_start, dtype=float),
            operators=operators,
            settings=config,
            motion=motion,
        )
        try:
            refs = refine_plan(ctx, max_backtracks=config.max_backtracks)
        except PlanRefinementFailed as exc:
            failures.extend(exc.failures)
            name = _culprit(exc, current)
            if name is None:
                raise
            unreachable[name] = exc.deepest
            current = replace(current, dirt=tuple(d for d in current.dirt if d.name != name))
            continue
        return RefinedPlan(task, refs, ctx, unreachable, failures, t_task)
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
    move planned again at execution continues that planner's random stream.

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
            return [Failure(i, ref.action, type(exc).__name__, str(exc), dict(exc.info))]
        if not outcome.ok:
            return [Failure(i, ref.action, "ExecutionFailed", outcome.reason, dict(outcome.metrics))]
    return []


def now() -> float:
    """Wall clock for stage timing [s]."""
    return time.perf_counter()
