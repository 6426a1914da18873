"""``descend ?s``: straight down onto the surface until the measured force reaches the setpoint."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from tamp_wipe.core.errors import RefinementFailed
from tamp_wipe.core.operators import Action, Contact, ContactStep, Outcome, Refinement
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.operator import LoopOperator
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.operators.contact_plan import plan_contact
from tamp_wipe.operators.geometry import sponge_ik
from tamp_wipe.operators.segments import segment_here
from tamp_wipe.skills import descend


@dataclass(frozen=True)
class DescendGrounding:
    """The touch-down on a surface.

    Attributes:
        surface: The surface pressed on.
        surface_z_m: Height of its top [m].
        force_n: Normal force setpoint (the surface's force window) [N].
        rotation: Sponge orientation (3, 3).
    """

    surface: str
    surface_z_m: float
    force_n: float
    rotation: np.ndarray


class Descend(LoopOperator[DescendGrounding]):
    """Lower the sponge at the contact start; the force setpoint comes from the force window."""

    name = "descend"

    @classmethod
    def contact_step(cls, action: Action) -> ContactStep:
        """Starts contact with ``action[1]``."""
        return ContactStep(Contact.PRESS, action[1])

    def candidates(self, action: Action, context: RefineContext) -> Iterator[Refinement[DescendGrounding]]:
        """Yield the touch-down pose with the surface's force setpoint."""
        seg = segment_here(context)
        if seg is None or seg.surface != action[1]:
            raise RefinementFailed(f"{' '.join(action)} starts no contact segment")
        plan = plan_contact(context, seg)
        xy, heading = plan.start_xy, plan.strokes[0].heading_rad
        ik = sponge_ik(context, np.array([xy[0], xy[1], plan.surface_z_m]), heading)
        yield Refinement(
            action,
            DescendGrounding(
                action[1], plan.surface_z_m, plan.window.setpoint_n, sponge_down_rotation(heading)
            ),
            end_q=ik.q,
            summary=f"press {plan.window.setpoint_n:.2f} N on {plan.surface}",
        )

    def execute(self, refinement: Refinement[DescendGrounding], runtime: Runtime) -> Outcome:
        """Descend until the measured force reaches the setpoint."""
        g = refinement.payload
        runtime.surface, runtime.setpoint_n = g.surface, g.force_n
        m = runtime.log(
            descend(
                runtime.world, runtime.controller, g.surface_z_m, g.force_n,
                rotation=g.rotation, surface=g.surface, guard=runtime.guard,
                **runtime.settings.skills.descend.kwargs(),
            )
        )
        return Outcome(refinement.action, True, {"sim_time_s": m.sim_time_s})
