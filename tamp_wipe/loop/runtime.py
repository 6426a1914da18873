"""What an operator's ``execute`` acts on: the world, the controller, the motion planner, the metrics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.motion.planner import MotionPlanner
from tamp_wipe.skills import SkillMetrics
from tamp_wipe.skills.guard import ForceGuard


@dataclass
class Runtime:
    """The execution side of the loop.

    Attributes:
        world: The world the skills run on (the simulated one: :class:`tamp_wipe.sim.World`).
        controller: The torque controller used by every skill.
        motion: The free-space motion planner of the plan being executed (the very planner
            that refined it, set by :func:`tamp_wipe.loop.solve.execute`), or None for
            Cartesian moves; operators re-plan with it when the arm is not where the
            refinement expected.
        metrics: Every skill's metrics, in execution order.
        surface: The surface the tool is pressed on (set and cleared by the operators that
            start and end contact).
        by_surface: Per surface, the metrics of the skills run while pressed on it.
        guard: The force guard every contact skill runs with.
        setpoint_n: The force setpoint of the contact in progress (set and cleared with
            ``surface``) [N].
        guard_events: One record per tripped guard (where, when, the force), in order.
        settings: The loop's settings (the observer reads the camera's and the detector's).
    """

    world: WorldInterface
    controller: HybridController
    motion: MotionPlanner | None = None
    metrics: list[SkillMetrics] = field(default_factory=list)
    surface: str | None = None
    by_surface: dict[str, list[SkillMetrics]] = field(default_factory=dict)
    guard: ForceGuard = field(default_factory=ForceGuard)
    setpoint_n: float | None = None
    guard_events: list[dict[str, Any]] = field(default_factory=list)
    settings: SolveConfig = field(default_factory=SolveConfig)

    def log(self, m: SkillMetrics) -> SkillMetrics:
        """Keep a skill's metrics (also under the current surface) and return them."""
        self.metrics.append(m)
        if self.surface is not None:
            self.by_surface.setdefault(self.surface, []).append(m)
        return m
