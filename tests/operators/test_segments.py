"""Contact segments come from the operators' contact steps, not from action names."""

import pytest

from tamp_wipe.core import RefinementFailed
from tamp_wipe.core.operators import Contact, ContactStep, Operator
from tamp_wipe.core.registry import load_operators
from tamp_wipe.operators.segments import contact_segments, next_segment, segment_of

PLAN = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"), ("ascend", "table"))


def test_segments_group_consecutive_wipes():
    """Wipes between a descend and an ascend form one segment on that surface."""
    plan = PLAN[:3] + (("wipe", "d2", "table"),) + PLAN[3:]
    (seg,) = contact_segments(plan, load_operators())
    assert seg.surface == "table" and seg.dirt == ("d1", "d2")
    assert (seg.descend_index, seg.ascend_index) == (1, 4)


def test_wipe_operators_declare_their_contact_steps():
    """descend presses, wipe slides over its dirt, ascend lifts; approach has no contact step."""
    ops = load_operators()
    assert ops["descend"].contact_step(("descend", "plate1")) == ContactStep(Contact.PRESS, "plate1")
    assert ops["wipe"].contact_step(("wipe", "d3", "plate1", "l0", "l1")) == ContactStep(
        Contact.SLIDE, "plate1", "d3"
    )
    assert ops["ascend"].contact_step(("ascend", "plate1")) == ContactStep(Contact.LIFT, "plate1")
    assert ops["approach"].contact_step(("approach", "home", "plate1")) is None
    assert ops["rinse"].contact_step(("rinse", "basin1", "l2", "l0")) is None


class Lower(Operator):
    name = "lower"

    @classmethod
    def contact_step(cls, action):
        return ContactStep(Contact.PRESS, action[1])

    def candidates(self, action, context):
        yield from ()

    def execute(self, refinement, runtime):
        raise NotImplementedError


class Scrub(Lower):
    name = "scrub"

    @classmethod
    def contact_step(cls, action):
        return ContactStep(Contact.SLIDE, action[1], action[2])


class Raise(Lower):
    name = "raise"

    @classmethod
    def contact_step(cls, action):
        return ContactStep(Contact.LIFT, action[1])


def test_any_operator_declaring_contact_steps_forms_segments():
    """Actions of other names segment the same way; actions without a step are outside segments."""
    ops = {"lower": Lower, "scrub": Scrub, "raise": Raise}
    plan = (("go", "x"), ("lower", "plate1"), ("scrub", "plate1", "a"), ("scrub", "plate1", "b"),
            ("raise", "plate1"), ("go", "y"), ("lower", "table"), ("scrub", "table", "c"), ("raise", "table"))
    segs = contact_segments(plan, ops)
    assert [(s.surface, s.dirt, s.descend_index, s.ascend_index) for s in segs] == [
        ("plate1", ("a", "b"), 1, 4), ("table", ("c",), 6, 8)
    ]
    assert segment_of(segs, 3) == segs[0] and segment_of(segs, 5) is None
    assert next_segment(segs, 5) == segs[1] and next_segment(segs, 8) is None


@pytest.mark.parametrize(
    "plan",
    [
        (("wipe", "d1", "table"),),  # sliding without contact
        (("descend", "plate1"), ("wipe", "d1", "table"), ("ascend", "plate1")),  # on another surface
        (("descend", "table"), ("wipe", "d1", "table")),  # contact that never ends
    ],
)
def test_inconsistent_contact_is_a_refinement_failure(plan):
    """A slide outside contact, or a plan that ends in contact, raises RefinementFailed."""
    with pytest.raises(RefinementFailed):
        contact_segments(plan, load_operators())
