"""Operators: a PDDL action's symbolic model plus a refiner and an executor.

An operator grounds one action of a symbolic plan. Its class says what the action means
symbolically, from geometry: the objects and facts it needs (:meth:`Operator.task_facts`),
what it costs (:meth:`Operator.cost_facts`, :meth:`Operator.action_cost`) and what it does
to contact (:meth:`Operator.contact_step`). ``candidates`` yields the possible groundings
one at a time (a generator, so the plan-refinement loop can backtrack to the next one),
raising or yielding nothing when none exists; ``execute`` runs one grounding. Operators are
registered under the entry-point group ``tamp_wipe.operators`` (see
:mod:`tamp_wipe.core.registry`).

The operator is generic over its grounding payload ``P`` (a small frozen dataclass of its
own), the refinement context ``C`` it reads and the runtime ``R`` it acts on; the loop
fixes the last two (:data:`tamp_wipe.loop.operator.LoopOperator`), so an operator of the
loop is declared as ``class Rinse(LoopOperator[RinseGrounding])``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, ClassVar, Generic, NamedTuple, TypeVar

import numpy as np

from tamp_wipe.core.errors import RefinementFailed
from tamp_wipe.core.scene import Scene

Action = tuple[str, ...]
"""A ground action: its name, then its argument names."""

TaskFacts = tuple[dict[str, list[str]], list[str]]
"""(PDDL type name -> object names, facts as PDDL strings)."""

P = TypeVar("P")
"""An operator's grounding payload."""

C = TypeVar("C", contravariant=True)
"""What an operator's ``candidates`` reads (the loop's refinement context)."""

R = TypeVar("R", contravariant=True)
"""What an operator's ``execute`` acts on (the loop's runtime)."""


class Contact(Enum):
    """What an action does to the tool's contact with a surface."""

    PRESS = "press"
    """Starts contact with the surface."""

    SLIDE = "slide"
    """Works on one dirt patch while in contact with the surface."""

    LIFT = "lift"
    """Ends the contact."""


class ContactStep(NamedTuple):
    """An action's part in a contact segment (press, slide..., lift on one surface).

    Attributes:
        kind: Press, slide or lift.
        surface: The surface the action is in contact with.
        dirt: The dirt patch a sliding action works on (None otherwise).
    """

    kind: Contact
    surface: str
    dirt: str | None = None


@dataclass(frozen=True)
class Refinement(Generic[P]):
    """One grounding of a symbolic action.

    Attributes:
        action: The ground action it refines.
        payload: The operator's own grounding (joint path, contact path, force setpoint, ...).
        end_q: Joint configuration the arm is in afterwards (n_dof,) [rad], or None if unchanged.
        summary: A short human-readable description for reports.
        partial: The objects (dirt) the grounding works on only in part, by name, with the
            share of each it covers [0-1) (the loop reports them beside the unreachable).
    """

    action: Action
    payload: P
    end_q: np.ndarray | None = None
    summary: str = ""
    partial: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Outcome:
    """What executing a refinement did.

    Attributes:
        action: The ground action executed.
        ok: Whether the action's effect was achieved.
        metrics: Operator-specific measurements (sim time, sponge load, ...), JSON-ready.
        reason: Why not, when ``ok`` is False.
    """

    action: Action
    ok: bool
    metrics: dict[str, object] = field(default_factory=dict)
    reason: str = ""


class Operator(ABC, Generic[P, C, R]):
    """Grounds and executes one PDDL action.

    The classmethods are the action's symbolic model, read by the task planner and the
    loop without naming the action; each has a default that adds nothing.

    Attributes:
        name: The PDDL action this operator grounds (class attribute).
    """

    name: ClassVar[str]

    @classmethod
    def task_facts(cls, scene: Scene) -> TaskFacts:
        """Objects (by PDDL type) and initial facts the action needs, derived from geometry.

        The planner adds them to the task it gives Fast Downward; problems never spell them
        out. The default adds nothing.

        Args:
            scene: The scene being planned for.

        Returns:
            (type name -> object names, facts as PDDL strings).
        """
        return {}, []

    @classmethod
    def cost_facts(cls, scene: Scene) -> list[str]:
        """The values of the cost function the action's effect increases ``total-cost`` by.

        Fast Downward takes integer costs only; they are written at the end of the task's
        initial state, e.g. ``(= (travel-cost home table) 412)``. The default (an action of
        constant cost) writes none.

        Args:
            scene: The scene being planned for.

        Returns:
            Numeric facts as PDDL strings.
        """
        return []

    @classmethod
    def action_cost(cls, action: Action, scene: Scene) -> int:
        """What the ground action adds to the plan's cost (the value its effect adds).

        Args:
            action: The ground action.
            scene: The scene planned for.

        Returns:
            The cost in the domain's unit (default 1).
        """
        return 1

    @classmethod
    def unworkable(cls, scene: Scene, robot: Any = None) -> dict[str, RefinementFailed]:
        """Dirt of ``scene`` that no plan can clean because of this action, each with why.

        The loop leaves such dirt out of the task before planning and reports it as
        unreachable (the error's type is the reason, its message the message): one cheap
        screen instead of a failed refinement and a re-plan per dirt. The default names none.

        Args:
            scene: The scene being planned for.
            robot: The run's arm (a :class:`tamp_wipe.robots.RobotDescription`; None: the
                default robot).

        Returns:
            Dirt name -> a typed failure saying why.
        """
        return {}

    @classmethod
    def contact_step(cls, action: Action) -> ContactStep | None:
        """The action's part in a contact segment, or None (the default) for none.

        Args:
            action: The ground action.
        """
        return None

    @abstractmethod
    def candidates(self, action: Action, context: C) -> Iterator[Refinement[P]]:
        """Yield groundings of ``action`` in order of preference.

        Args:
            action: The ground action.
            context: The refinement context (scene, the arm's configuration before the
                action, IK and motion planners, per-plan scratch store).

        Yields:
            Refinements; the loop takes the next one when a later action cannot be grounded.

        Raises:
            RefinementFailed: A typed reason (IKFailed, NoMotionPlan, ...) when none exists.
        """

    @abstractmethod
    def execute(self, refinement: Refinement[P], runtime: R) -> Outcome:
        """Run a grounding on the world held by ``runtime`` and measure it."""
