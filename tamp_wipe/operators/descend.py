"""``descend ?s``: straight down onto the surface until the measured force reaches the setpoint."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from tamp_wipe.core.errors import RefinementFailed
from tamp_wipe.core.operators import Action, Operator, Outcome, Refinement
from tamp_wipe.execution import descend
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.operators.runtime import Runtime


class Descend(Operator):
    """Lower the sponge at the contact start; the force setpoint comes from the force window."""

    name = "descend"

    def candidates(self, action: Action, context: RefineContext) -> Iterator[Refinement]:
        """Yield the touch-down pose with the surface's force setpoint."""
        seg = context.segment_here()
        if seg is None or seg.surface != action[1]:
            raise RefinementFailed(f"{' '.join(action)} starts no contact segment")
        plan = context.contact_plan(seg)
        xy, heading = plan.start_xy, plan.strokes[0].heading_rad
        ik = context.solve_ik(np.array([xy[0], xy[1], plan.surface_z_m]), heading_rad=heading)
        yield Refinement(
            action,
            {
                "surface_z_m": plan.surface_z_m,
                "force_n": plan.window.setpoint_n,
                "rotation": context.rotation(heading),
            },
            end_q=ik.q,
            summary=f"press {plan.window.setpoint_n:.2f} N on {plan.surface}",
        )

    def execute(self, refinement: Refinement, runtime: Runtime) -> Outcome:
        """Descend until the measured force reaches the setpoint."""
        d = refinement.data
        runtime.surface = refinement.action[1]
        m = runtime.log(
            descend(
                runtime.world, runtime.controller, d["surface_z_m"], d["force_n"],
                rotation=d["rotation"], surface=refinement.action[1],
            )
        )
        return Outcome(refinement.action, True, {"sim_time_s": m.sim_time_s})
