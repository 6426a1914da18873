"""``ascend ?s``: release the force and lift straight up to the hover height."""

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
from tamp_wipe.operators.geometry import HOVER_HEIGHT_M, sponge_ik
from tamp_wipe.operators.segments import segment_here
from tamp_wipe.skills import ascend


@dataclass(frozen=True)
class AscendGrounding:
    """The lift-off.

    Attributes:
        height_m: How far to lift [m].
        rotation: The planned sponge orientation at the top (3, 3), that of ``end_q``;
            execution lifts at the heading the sponge actually has.
    """

    height_m: float
    rotation: np.ndarray


class Ascend(LoopOperator[AscendGrounding]):
    """Lift from the end of the contact segment to ``HOVER_HEIGHT_M`` above the surface."""

    name = "ascend"

    @classmethod
    def contact_step(cls, action: Action) -> ContactStep:
        """Ends the contact (with ``action[1]``)."""
        return ContactStep(Contact.LIFT, action[1])

    def candidates(self, action: Action, context: RefineContext) -> Iterator[Refinement[AscendGrounding]]:
        """Yield the lift with its end configuration."""
        seg = segment_here(context)
        if seg is None:
            raise RefinementFailed(f"{' '.join(action)} ends no contact segment")
        plan = plan_contact(context, seg)
        xy, heading = plan.end_xy, plan.strokes[-1].heading_rad
        top = np.array([xy[0], xy[1], plan.surface_z_m + HOVER_HEIGHT_M])
        ik = sponge_ik(context, top, heading)
        yield Refinement(action, AscendGrounding(HOVER_HEIGHT_M, sponge_down_rotation(heading)), end_q=ik.q)

    def execute(self, refinement: Refinement[AscendGrounding], runtime: Runtime) -> Outcome:
        """Lift straight up at the heading the sponge has (turning while lifting does not settle).

        The wipe may have ended at the planned heading's equal half a turn away, or short of
        it; the approach that follows plans from wherever the arm is.
        """
        g = refinement.payload
        m = runtime.log(
            ascend(
                runtime.world, runtime.controller, g.height_m,
                force_n=runtime.setpoint_n, guard=runtime.guard,
                **runtime.settings.skills.ascend.kwargs(),
            )
        )
        runtime.surface, runtime.setpoint_n = None, None
        return Outcome(refinement.action, True, {"sim_time_s": m.sim_time_s})
