"""The operator base class: its symbolic hooks default to nothing, a grounding is typed."""

from dataclasses import FrozenInstanceError

import pytest

from tamp_wipe.core import Scene
from tamp_wipe.core.operators import Operator, Refinement


class Wave(Operator):
    name = "wave"

    def candidates(self, action, context):
        yield Refinement(action, ("hand", 0.5))

    def execute(self, refinement, runtime):
        raise NotImplementedError


def test_hooks_default_to_no_facts_unit_cost_and_no_contact():
    """An operator that declares nothing adds no facts, costs 1 and is outside every contact segment."""
    assert Wave.task_facts(Scene()) == ({}, [])
    assert Wave.cost_facts(Scene()) == []
    assert Wave.action_cost(("wave", "a"), Scene()) == 1
    assert Wave.contact_step(("wave", "a")) is None


def test_refinements_carry_their_payload_and_are_frozen():
    """A refinement holds the operator's payload as given and cannot be changed."""
    ref = next(Wave().candidates(("wave", "a"), None))
    assert ref.payload == ("hand", 0.5) and ref.end_q is None and ref.summary == ""
    with pytest.raises(FrozenInstanceError):
        ref.payload = None
