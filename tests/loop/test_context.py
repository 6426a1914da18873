"""The refinement context: a per-plan scratch store, timed IK and motion planning."""

import numpy as np
import pytest

from tamp_wipe.core import NoMotionPlan, Scene
from tamp_wipe.loop.context import STAGES, RefineContext, ScratchKey
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q


def ctx():
    return RefineContext(scene=Scene(), actions=(), q=np.asarray(Q_NOMINAL, dtype=float), operators={})


def test_memo_makes_a_value_once_per_key():
    """A slot is made on first use and shared afterwards; another key is another slot."""
    c = ctx()
    made = []
    key, other = ScratchKey[list]("a"), ScratchKey[list]("a")
    first = c.memo(key, lambda: made.append(1) or [1])
    assert c.memo(key, lambda: made.append(2) or [2]) is first and made == [1]
    assert c.memo(other, lambda: [3]) == [3]


def test_a_failing_make_stores_nothing():
    """A value whose making raised is made again on the next use."""
    c = ctx()
    key = ScratchKey[int]("n")

    def fail() -> int:
        raise ValueError("no")

    with pytest.raises(ValueError):
        c.memo(key, fail)
    assert c.memo(key, lambda: 7) == 7


def test_ik_calls_are_timed_and_logged():
    """Each IK call adds its wall time to the ik stage and to the per-call log."""
    c = ctx()
    assert set(c.timing_s) == set(STAGES) and not any(c.timing_s.values())
    r = c.solve_ik(np.array([0.6, 0.0, 0.2]), sponge_down_rotation(np.pi))
    assert r.q.shape == (7,) and len(c.ik_times_s) == 1
    assert c.timing_s["ik"] == pytest.approx(c.ik_times_s[0]) and c.timing_s["ik"] > 0.0


def test_motion_planning_without_a_planner_raises():
    """Without a motion planner a joint path cannot be planned: a typed NoMotionPlan."""
    with pytest.raises(NoMotionPlan):
        ctx().plan_motion(np.zeros(7), np.ones(7))
