"""Refine a symbolic plan action by action, backtracking to earlier candidates on failure."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from tamp_wipe.core.errors import RefinementFailed
from tamp_wipe.core.operators import Action, Operator, Refinement
from tamp_wipe.core.registry import get_operator
from tamp_wipe.loop.context import RefineContext


@dataclass(frozen=True)
class Failure:
    """Why one action could not be grounded.

    Attributes:
        index: Action index in the plan.
        action: The action.
        reason: The failure's type name (``IKFailed``, ``NoMotionPlan``, ...).
        message: Its one-line message.
        info: Its payload.
    """

    index: int
    action: Action
    reason: str
    message: str
    info: dict[str, Any] = field(default_factory=dict)


class PlanRefinementFailed(RefinementFailed):
    """No combination of candidates grounds the whole plan; ``failures`` lists the attempts."""

    def __init__(self, message: str, failures: list[Failure]) -> None:
        super().__init__(message, info={"failures": [asdict(f) for f in failures]})
        self.failures = failures

    @property
    def deepest(self) -> Failure:
        """The failure furthest into the plan (the likeliest culprit)."""
        return max(self.failures, key=lambda f: f.index)


def refine_plan(context: RefineContext, *, max_backtracks: int = 20) -> list[Refinement[Any]]:
    """Ground every action of ``context.actions``; on failure take the action's next candidate, else back up.

    Args:
        context: Refinement context (its ``q`` is the arm's start configuration, its
            ``operators`` ground the actions).
        max_backtracks: Backtracking budget before giving up.

    Returns:
        One refinement per action.

    Raises:
        PlanRefinementFailed: The budget ran out or the first action has no candidate left.
        OperatorNotFound: An action has no operator.
    """
    actions = context.actions
    ops: dict[str, Operator] = {
        name: get_operator(name, context.operators)() for name in {a[0] for a in actions}
    }
    n = len(actions)
    q_before: list[np.ndarray] = [np.asarray(context.q)] + [np.asarray(context.q)] * n
    gens: list[Iterator[Refinement[Any]] | None] = [None] * n
    chosen: list[Refinement[Any] | None] = [None] * n
    failures: list[Failure] = []
    backtracks = 0
    i = 0
    while i < n:
        context.index, context.q = i, q_before[i]
        gen = gens[i]
        if gen is None:
            gen = gens[i] = iter(ops[actions[i][0]].candidates(actions[i], context))
        try:
            ref = next(gen)
        except StopIteration:
            failures.append(Failure(i, actions[i], "NoCandidateLeft", "no candidate left", {}))
            ok = False
        except RefinementFailed as exc:
            failures.append(Failure(i, actions[i], type(exc).__name__, str(exc), dict(exc.info)))
            ok = False
        else:
            ok = True
        if ok:
            chosen[i] = ref
            q_before[i + 1] = np.asarray(ref.end_q) if ref.end_q is not None else q_before[i]
            i += 1
            continue
        gens[i] = None
        backtracks += 1
        i -= 1
        if i < 0 or backtracks > max_backtracks:
            worst = max(failures, key=lambda f: f.index)
            raise PlanRefinementFailed(
                f"cannot ground {' '.join(worst.action)}: {worst.message}", failures
            )
    context.q = q_before[n]
    return [r for r in chosen if r is not None]
