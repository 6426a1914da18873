"""``approach ?from ?to``: move in free space to the hover pose above a surface's contact start."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from tamp_wipe.core.errors import IKFailed, NoMotionPlan, RefinementFailed
from tamp_wipe.core.operators import Action, Outcome, Refinement
from tamp_wipe.core.scene import Scene
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.operator import LoopOperator
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.motion.planner import TimedMotion
from tamp_wipe.operators.contact_plan import plan_contact
from tamp_wipe.operators.costs import location_xyz, travel_cost_facts, travel_cost_mm
from tamp_wipe.operators.geometry import HEADING_RAD, HOVER_HEIGHT_M, sponge_ik
from tamp_wipe.operators.segments import segment_ahead
from tamp_wipe.skills import follow_joint_path, move_to
from tamp_wipe.task.planner import HOME

REPLAN_TOL_RAD = 0.02
"""A joint path whose start differs from the arm's joints by more than this is planned again [rad]."""


@dataclass(frozen=True)
class ApproachGrounding:
    """A hover pose and how to get there.

    Attributes:
        position_m: Sponge position at the hover pose (3,) [m].
        rotation: Sponge orientation there (3, 3).
        q_goal: The arm's configuration there (n_dof,) [rad].
        joint_path: Collision-free joint path to ``q_goal``, or None for a Cartesian move.
    """

    position_m: np.ndarray
    rotation: np.ndarray
    q_goal: np.ndarray
    joint_path: TimedMotion | None = None


class Approach(LoopOperator[ApproachGrounding]):
    """Free-space move to ``HOVER_HEIGHT_M`` above the next contact start or a basin's rim.

    Candidates: IK goals started from the nominal (elbow-up) configuration, then from the
    current one (possibly another arm posture); with a motion planner each goal gets a
    collision-free joint path. Its cost is the straight-line travel between the hover
    points (``travel-cost``, :mod:`tamp_wipe.operators.costs`).
    """

    name = "approach"

    @classmethod
    def cost_facts(cls, scene: Scene) -> list[str]:
        """``travel-cost`` between every two locations [mm]."""
        return travel_cost_facts(scene)

    @classmethod
    def action_cost(cls, action: Action, scene: Scene) -> int:
        """The travel between ``action[1]`` and ``action[2]`` [mm]."""
        return travel_cost_mm(scene, action[1], action[2])

    def candidates(self, action: Action, context: RefineContext) -> Iterator[Refinement[ApproachGrounding]]:
        """Yield hover poses with their IK goal (and joint path when planning motion)."""
        target, heading = self._hover(action, context)
        failures: list[str] = []
        seen: list[np.ndarray] = []
        for q_init in (context.ik.robot.nominal_q, context.q):
            try:
                ik = sponge_ik(context, target, heading, q_init=q_init)
            except IKFailed as exc:
                failures.append(str(exc))
                continue
            if any(np.allclose(ik.q, s, atol=1e-3) for s in seen):
                continue
            seen.append(ik.q)
            path = None
            if context.motion is not None:
                try:
                    path = context.plan_motion(context.q, ik.q)
                except NoMotionPlan as exc:
                    failures.append(str(exc))
                    continue
            grounding = ApproachGrounding(target, sponge_down_rotation(heading), ik.q, path)
            summary = f"hover at {np.round(target, 3).tolist()}"
            yield Refinement(action, grounding, end_q=ik.q, summary=summary)
        if not seen:
            raise IKFailed(
                f"no hover pose above {action[2]}: {failures[0]}",
                info={"surface": action[2], "target_position_m": target.tolist()},
            )

    @staticmethod
    def _hover(action: Action, context: RefineContext) -> tuple[np.ndarray, float]:
        """Hover position [m] and sponge heading [rad] over a basin or a contact start."""
        basins = {b.name: b for b in context.scene.basins}
        if action[2] in basins:
            b = basins[action[2]]
            return np.array([b.x_m, b.y_m, b.rim_z_m + HOVER_HEIGHT_M]), HEADING_RAD
        seg = segment_ahead(context)
        if seg is None and (action[2] in context.scene.surfaces or action[2] == HOME):
            # No contact follows: a move the goal asks for, e.g. (arm-at table). Hover above
            # the surface's anchor (its dirt's centroid, else its centre), or at home.
            return np.array(location_xyz(context.scene, action[2])), HEADING_RAD
        if seg is None or seg.surface != action[2]:
            raise RefinementFailed(f"{' '.join(action)} leads to no contact with {action[2]}")
        plan = plan_contact(context, seg)
        xy = plan.start_xy
        return np.array([xy[0], xy[1], plan.surface_z_m + HOVER_HEIGHT_M]), plan.strokes[0].heading_rad

    def execute(self, refinement: Refinement[ApproachGrounding], runtime: Runtime) -> Outcome:
        """Track the joint path (or a Cartesian min-jerk move) to the hover pose."""
        g = refinement.payload
        if g.joint_path is not None:
            path = g.joint_path
            q_now = runtime.world.robot_state().q
            if float(np.max(np.abs(q_now - path.q[0]))) > REPLAN_TOL_RAD:
                # The arm ended the last skill in another posture than refinement predicted
                # (the same tool pose, another elbow): plan the move again from where it is.
                if runtime.motion is None:
                    return Outcome(refinement.action, False, {}, reason="no motion planner to re-plan with")
                try:
                    path = runtime.motion.plan(q_now, g.q_goal)
                except NoMotionPlan as exc:
                    return Outcome(refinement.action, False, {}, reason=f"re-planning from the arm: {exc}")
            m = follow_joint_path(runtime.world, runtime.controller, path.t_s, path.q, path.dq,
                                  **runtime.settings.skills.follow_joint_path.kwargs())
        else:
            m = move_to(runtime.world, runtime.controller, g.position_m, g.rotation,
                        **runtime.settings.skills.move_to.kwargs())
        runtime.log(m)
        return Outcome(refinement.action, True, {"sim_time_s": m.sim_time_s})
