"""The loop's operators: :class:`~tamp_wipe.core.operators.Operator` with the loop's context and runtime.

An operator of the loop grounds its action from a :class:`RefineContext` and executes its
grounding on a :class:`Runtime`; only its payload type is its own::

    @dataclass(frozen=True)
    class PolishGrounding:
        pose_m: np.ndarray
        ...

    class Polish(LoopOperator[PolishGrounding]):
        name = "polish"

        def candidates(self, action, context: RefineContext) -> Iterator[Refinement[PolishGrounding]]: ...
        def execute(self, refinement: Refinement[PolishGrounding], runtime: Runtime) -> Outcome: ...

(the README's "Adding an operator" walks through a real one).
"""

from __future__ import annotations

from typing import TypeAlias, TypeVar

from tamp_wipe.core.operators import Operator
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.runtime import Runtime

P = TypeVar("P")

LoopOperator: TypeAlias = Operator[P, RefineContext, Runtime]
"""An operator grounding from a :class:`RefineContext` and executing on a :class:`Runtime`;
``LoopOperator[P]`` for payload type ``P``."""
