"""``approach ?from ?to``: move in free space to the hover pose above a surface's contact start."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from tamp_wipe.core.errors import IKFailed, NoMotionPlan, RefinementFailed
from tamp_wipe.core.operators import Action, Operator, Outcome, Refinement
from tamp_wipe.execution import follow_joint_path, move_to
from tamp_wipe.loop.context import HEADING_RAD, RefineContext
from tamp_wipe.motion.ik import Q_NOMINAL
from tamp_wipe.operators.runtime import Runtime
from tamp_wipe.task.costs import HOVER_HEIGHT_M

REPLAN_TOL_RAD = 0.02
"""A joint path whose start differs from the arm's joints by more than this is planned again [rad]."""


class Approach(Operator):
    """Free-space move to ``HOVER_HEIGHT_M`` above the next contact start or a basin's rim.

    Candidates: IK goals started from the nominal (elbow-up) configuration, then from the
    current one (possibly another arm posture); with a motion planner each goal gets a
    collision-free joint path.
    """

    name = "approach"

    def candidates(self, action: Action, context: RefineContext) -> Iterator[Refinement]:
        """Yield hover poses with their IK goal (and joint path when planning motion)."""
        target, heading = self._hover(action, context)
        failures: list[str] = []
        seen: list[np.ndarray] = []
        for q_init in (Q_NOMINAL, context.q):
            try:
                ik = context.solve_ik(target, q_init=q_init, heading_rad=heading)
            except IKFailed as exc:
                failures.append(str(exc))
                continue
            if any(np.allclose(ik.q, s, atol=1e-3) for s in seen):
                continue
            seen.append(ik.q)
            data = {"position_m": target, "rotation": context.rotation(heading), "q_goal": ik.q}
            if context.motion is not None:
                data["motion"] = context.motion
                try:
                    with context.timed_motion():
                        data["joint_path"] = context.motion.plan(context.q, ik.q)
                except NoMotionPlan as exc:
                    failures.append(str(exc))
                    continue
            yield Refinement(action, data, end_q=ik.q, summary=f"hover at {np.round(target, 3).tolist()}")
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
        seg = context.segment_ahead()
        if seg is None or seg.surface != action[2]:
            raise RefinementFailed(f"{' '.join(action)} leads to no contact with {action[2]}")
        plan = context.contact_plan(seg)
        xy = plan.start_xy
        return np.array([xy[0], xy[1], plan.surface_z_m + HOVER_HEIGHT_M]), plan.strokes[0].heading_rad

    def execute(self, refinement: Refinement, runtime: Runtime) -> Outcome:
        """Track the joint path (or a Cartesian min-jerk move) to the hover pose."""
        d = refinement.data
        if "joint_path" in d:
            path = d["joint_path"]
            q_now = runtime.world.robot_state().q
            if float(np.max(np.abs(q_now - path.q[0]))) > REPLAN_TOL_RAD:
                # The arm ended the last skill in another posture than refinement predicted
                # (the same tool pose, another elbow): plan the move again from where it is.
                try:
                    path = d["motion"].plan(q_now, d["q_goal"])
                except NoMotionPlan as exc:
                    return Outcome(refinement.action, False, {}, reason=f"re-planning from the arm: {exc}")
            m = follow_joint_path(runtime.world, runtime.controller, path.t_s, path.q, path.dq)
        else:
            m = move_to(runtime.world, runtime.controller, d["position_m"], d["rotation"])
        runtime.log(m)
        return Outcome(refinement.action, True, {"sim_time_s": m.sim_time_s})
