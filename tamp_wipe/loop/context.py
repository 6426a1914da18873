"""What the operators read and update while a plan is refined: the refinement context.

The context is generic: the scene, the plan, the arm's configuration, the IK solver and
motion planner (both timed), the loop's settings, and a per-plan scratch store in which
operators keep what they share across the plan's actions (the wipe operators keep their
contact segments and contact plans there: :mod:`tamp_wipe.operators.segments`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

import numpy as np

from tamp_wipe.core.errors import NoMotionPlan
from tamp_wipe.core.operators import Action, Operator
from tamp_wipe.core.scene import Scene
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.motion.ik import IKResult, IKSolver, default_solver
from tamp_wipe.motion.planner import MotionPlanner, TimedMotion

STAGES = ("ik", "motion_planning", "wipe_path")
"""Refinement stages whose wall time :attr:`RefineContext.timing_s` adds up (report keys)."""

T = TypeVar("T")


@dataclass(frozen=True, eq=False)
class ScratchKey(Generic[T]):
    """A typed slot of the per-plan scratch store (:meth:`RefineContext.memo`).

    Keys compare by identity: an operator module defines its keys once, as module
    constants, e.g. ``SEGMENTS: ScratchKey[tuple[ContactSegment, ...]] = ScratchKey("segments")``.

    Attributes:
        name: What the slot holds (for debugging).
    """

    name: str


@dataclass
class RefineContext:
    """What the operators read and update while refining a plan.

    Attributes:
        scene: The scene planned for (the perceived one in the closed loop).
        actions: The symbolic plan.
        q: The arm's configuration before the action being refined [rad].
        operators: Action name -> operator class, for every action of the plan.
        settings: The loop's settings (wipe-path formulation, seed, sliding speed, ...).
        ik: The IK solver.
        motion: Free-space motion planner (OMPL), or None for Cartesian moves.
        index: Index of the action being refined.
        timing_s: Accumulated wall time per stage (:data:`STAGES`) [s].
        ik_times_s: Wall time of each IK call [s].
        motion_times_s: Wall time of each motion-planner call [s].
    """

    scene: Scene
    actions: tuple[Action, ...]
    q: np.ndarray
    operators: Mapping[str, type[Operator]]
    settings: SolveConfig = field(default_factory=SolveConfig)
    ik: IKSolver = field(default_factory=default_solver)
    motion: MotionPlanner | None = None
    index: int = 0
    timing_s: dict[str, float] = field(default_factory=lambda: dict.fromkeys(STAGES, 0.0))
    ik_times_s: list[float] = field(default_factory=list)
    motion_times_s: list[float] = field(default_factory=list)
    _scratch: dict[ScratchKey[Any], Any] = field(default_factory=dict, repr=False)

    def memo(self, key: ScratchKey[T], make: Callable[[], T]) -> T:
        """The plan's value under ``key``, made by ``make()`` on first use.

        The store lives as long as the context, i.e. one symbolic plan: what an operator
        keeps there is shared by every action of the plan and is gone at the next plan. A
        ``make`` that raises stores nothing.
        """
        if key not in self._scratch:
            self._scratch[key] = make()
        value: T = self._scratch[key]
        return value

    def solve_ik(
        self, position_m: np.ndarray, rotation: np.ndarray, q_init: np.ndarray | None = None
    ) -> IKResult:
        """IK for the tool at ``position_m`` with orientation ``rotation`` (timed).

        Args:
            position_m: Tool position (3,) [m].
            rotation: Tool orientation (3, 3).
            q_init: Initial guess (n_dof,) [rad] (default: :attr:`q`).

        Raises:
            IKFailed: No solution within the solver's tolerances.
        """
        with self.timed("ik", self.ik_times_s):
            return self.ik.solve(position_m, rotation, self.q if q_init is None else q_init)

    def plan_motion(self, q_start: np.ndarray, q_goal: np.ndarray) -> TimedMotion:
        """A collision-free joint path with :attr:`motion` (timed).

        Raises:
            NoMotionPlan: No path found, or no motion planner.
        """
        if self.motion is None:
            raise NoMotionPlan("no motion planner (Cartesian moves only)")
        with self.timed("motion_planning", self.motion_times_s):
            return self.motion.plan(q_start, q_goal)

    @contextmanager
    def timed(self, stage: str, log: list[float] | None = None) -> Iterator[None]:
        """Add the wall time of the ``with`` block to ``timing_s[stage]`` (and to ``log``)."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            dt = time.perf_counter() - t0
            self.timing_s[stage] = self.timing_s.get(stage, 0.0) + dt
            if log is not None:
                log.append(dt)
