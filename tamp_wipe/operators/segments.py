"""Split a symbolic plan into contact segments: press, slide..., lift on one surface.

What each action does to contact is its operator's declaration
(:meth:`~tamp_wipe.core.operators.Operator.contact_step`), so no action is named here. The
segments of the plan being refined are kept in the context's scratch store.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

from tamp_wipe.core.errors import RefinementFailed
from tamp_wipe.core.operators import Action, Contact, Operator
from tamp_wipe.loop.context import RefineContext, ScratchKey


class ContactSegment(NamedTuple):
    """Consecutive slides on one surface between a press and a lift.

    Attributes:
        surface: The surface pressed on.
        dirt: Dirt names in the order the plan wipes them.
        descend_index: Index of the action that starts the contact (presses) in the plan.
        ascend_index: Index of the action that ends it (lifts) in the plan.
    """

    surface: str
    dirt: tuple[str, ...]
    descend_index: int
    ascend_index: int


SEGMENTS: ScratchKey[tuple[ContactSegment, ...]] = ScratchKey("contact segments")
"""The plan's contact segments, in the refinement context's scratch store."""


def contact_segments(
    actions: tuple[Action, ...], operators: Mapping[str, type[Operator]]
) -> tuple[ContactSegment, ...]:
    """The plan's contact segments, in order, from the operators' contact steps.

    Actions without an operator or without a contact step are outside every segment.

    Raises:
        RefinementFailed: A slide outside contact, or contact that never ends.
    """
    segments: list[ContactSegment] = []
    surface: str | None = None
    start = -1
    dirt: list[str] = []
    for i, a in enumerate(actions):
        op = operators.get(a[0])
        step = op.contact_step(a) if op is not None else None
        if step is None:
            continue
        if step.kind is Contact.PRESS:
            surface, start, dirt = step.surface, i, []
        elif step.kind is Contact.SLIDE:
            if surface is None or step.surface != surface:
                raise RefinementFailed(f"action {i} {a} slides outside contact with {step.surface}")
            if step.dirt is not None:
                dirt.append(step.dirt)
        elif step.kind is Contact.LIFT and surface is not None:
            segments.append(ContactSegment(surface, tuple(dirt), start, i))
            surface = None
    if surface is not None:
        raise RefinementFailed(f"the plan ends in contact with {surface}")
    return tuple(segments)


def segment_of(segments: tuple[ContactSegment, ...], index: int) -> ContactSegment | None:
    """The segment whose press..lift span holds action ``index``, else None."""
    for s in segments:
        if s.descend_index <= index <= s.ascend_index:
            return s
    return None


def next_segment(segments: tuple[ContactSegment, ...], index: int) -> ContactSegment | None:
    """The first segment starting after action ``index`` (what an approach leads to)."""
    for s in segments:
        if s.descend_index > index:
            return s
    return None


def plan_segments(context: RefineContext) -> tuple[ContactSegment, ...]:
    """The contact segments of the plan being refined (computed once per plan).

    Raises:
        RefinementFailed: From :func:`contact_segments`.
    """
    return context.memo(SEGMENTS, lambda: contact_segments(context.actions, context.operators))


def segment_here(context: RefineContext) -> ContactSegment | None:
    """The segment the action being refined belongs to (press, slide or lift)."""
    return segment_of(plan_segments(context), context.index)


def segment_ahead(context: RefineContext) -> ContactSegment | None:
    """The segment the action being refined (an approach) leads to."""
    return next_segment(plan_segments(context), context.index)
