"""Plan refinement backs up to the previous action's next candidate and reports typed failures."""

import numpy as np
import pytest

from tamp_wipe.core import IKFailed, Scene
from tamp_wipe.core.operators import Operator, Refinement
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.refine import PlanRefinementFailed, refine_plan

PLAN = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"), ("ascend", "table"))


class TwoWays(Operator):
    """Two candidates ending in q = 1 and q = 2 (all joints)."""

    name = "approach"

    def candidates(self, action, context):
        for v in (1.0, 2.0):
            yield Refinement(action, {"v": v}, end_q=np.full(7, v))

    def execute(self, refinement, runtime):
        raise NotImplementedError


class NeedsTwo(Operator):
    """Grounds only when the arm starts at q = 2 (so candidate 1 of the approach must be undone)."""

    name = "descend"

    def candidates(self, action, context):
        if context.q[0] != 2.0:
            raise IKFailed("not from here", info={"q0": float(context.q[0])})
        yield Refinement(action, None)

    def execute(self, refinement, runtime):
        raise NotImplementedError


class Pass(Operator):
    name = "wipe"

    def candidates(self, action, context):
        yield Refinement(action, None)

    def execute(self, refinement, runtime):
        raise NotImplementedError


class PassAscend(Pass):
    name = "ascend"


class Never(Pass):
    name = "descend"

    def candidates(self, action, context):
        raise IKFailed("out of reach", info={"dirt": "d1"})
        yield  # pragma: no cover


def ops(**over):
    base = {"approach": TwoWays, "descend": NeedsTwo, "wipe": Pass, "ascend": PassAscend}
    return {**base, **over}


def ctx(operators):
    return RefineContext(scene=Scene(), actions=PLAN, q=np.zeros(7), operators=operators)


def test_backtracks_to_previous_action_next_candidate():
    """A failure at descend makes approach try its second candidate."""
    refs = refine_plan(ctx(ops()))
    assert refs[0].payload["v"] == 2.0 and len(refs) == 4


def test_exhausted_candidates_raise_with_typed_failures():
    """When nothing grounds, the error lists each failure with its type."""
    with pytest.raises(PlanRefinementFailed) as e:
        refine_plan(ctx(ops(descend=Never)))
    assert e.value.deepest.reason == "IKFailed" and e.value.deepest.info["dirt"] == "d1"
    first = {"index": 1, "action": ("descend", "table"), "reason": "IKFailed", "message": "out of reach",
             "info": {"dirt": "d1"}}
    assert e.value.info["failures"][0] == first


def test_the_arm_ends_where_the_last_refinement_leaves_it():
    """After refinement the context's configuration is the last end configuration."""
    context = ctx(ops())
    refine_plan(context)
    assert np.array_equal(context.q, np.full(7, 2.0))

