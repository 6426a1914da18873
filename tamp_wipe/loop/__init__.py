"""The observe-plan-refine-execute loop, generic over the operators that ground the plan.

:func:`run_solve` observes (:mod:`~tamp_wipe.loop.observe`), plans and refines
(:func:`refine`: Fast Downward, then :func:`refine_plan` with backtracking over the
operators' candidates, reading a :class:`RefineContext`), executes (:func:`execute`, each
operator on the :class:`Runtime`) and remembers across rounds (:class:`DirtMemory`). No
action is named here: what an action means comes from its operator
(:class:`LoopOperator`, :mod:`tamp_wipe.core.operators`).
"""

from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.context import STAGES, RefineContext, ScratchKey
from tamp_wipe.loop.memory import NO_PROGRESS, DirtMemory, wiping_actions
from tamp_wipe.loop.observe import camera_observer, oracle_observer
from tamp_wipe.loop.operator import LoopOperator
from tamp_wipe.loop.refine import Failure, PlanRefinementFailed, refine_plan
from tamp_wipe.loop.run import Observer, run_solve
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.loop.solve import RefinedPlan, execute, refine

__all__ = [
    "NO_PROGRESS",
    "STAGES",
    "DirtMemory",
    "Failure",
    "LoopOperator",
    "Observer",
    "PlanRefinementFailed",
    "RefineContext",
    "RefinedPlan",
    "Runtime",
    "ScratchKey",
    "SolveConfig",
    "camera_observer",
    "execute",
    "oracle_observer",
    "refine",
    "refine_plan",
    "run_solve",
    "wiping_actions",
]
