"""The one result type every formulation returns."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from tamp_wipe.wipepath.geometry import step_lengths_m


def _frozen(a: np.ndarray, dtype: Any) -> np.ndarray:
    out = np.array(a, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class WipePath:
    """A planned wipe path on one surface.

    Attributes:
        formulation: Formulation name (see :data:`tamp_wipe.wipepath.FORMULATIONS`).
        waypoints: (M, 2) read-only waypoints in the world, start first, end last [m].
        contact: (M-1,) read-only bool per segment: True where the sponge presses.
        length_m: Total length of the polyline, contact and lifted segments [m].
        sum_sq_steps: The paper's cost sum_i |p_i - p_{i-1}|^2 [m^2].
        pct_reached: Percentage of dirt centres reached. The paper's check: a centre
            counts when some waypoint lies within sqrt(reach_epsilon) (sqrt(1e-3) m); for
            ``ordered`` and ``coverage`` a pressing segment passing that close counts too
            (``info["reached_rule"]`` says which rule was used).
        reached: (K,) read-only bool per dirt centre, the same check.
        solve_time_s: Wall time of the optimisation proper [s] (``info`` says what it covers).
        status: Solver status string (IPOPT's return status, Clarabel's status, ...).
        solved: The solver reported success (the result satisfies its formulation).
        optimal: Certified optimal: only ``ordered`` sets it, when every visiting order was
            accounted for and the cone problem solved, within ``info["gap"]``.
        order: Visiting order of the dirt indices (first visit of each dirt along the path;
            strokes' patches for coverage).
        epsilon: Squared reach tolerance the formulation enforced [m^2], or None.
        lower_bound_m: Certified lower bound on the shortest path for this eps over all
            visiting orders [m] (``ordered`` only; NaN when none).
        info: Read-only details (attempts, timing parts, certificate, stroke counts).
    """

    formulation: str
    waypoints: np.ndarray
    contact: np.ndarray
    length_m: float
    sum_sq_steps: float
    pct_reached: float
    reached: np.ndarray
    solve_time_s: float
    status: str
    solved: bool
    optimal: bool = False
    order: tuple[int, ...] = ()
    epsilon: float | None = None
    lower_bound_m: float = math.nan
    info: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Freeze the arrays and the info mapping."""
        object.__setattr__(self, "waypoints", _frozen(self.waypoints, float).reshape(-1, 2))
        object.__setattr__(self, "contact", _frozen(self.contact, bool).reshape(-1))
        object.__setattr__(self, "reached", _frozen(self.reached, bool).reshape(-1))
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))
        if len(self.contact) != max(len(self.waypoints) - 1, 0):
            raise ValueError(
                f"contact has {len(self.contact)} flags for {len(self.waypoints)} waypoints"
            )

    @property
    def contact_length_m(self) -> float:
        """Length of the pressing segments [m]."""
        return float(step_lengths_m(self.waypoints)[self.contact].sum())

    @property
    def free_length_m(self) -> float:
        """Length of the lifted transits [m]."""
        return float(step_lengths_m(self.waypoints)[~self.contact].sum())

    @property
    def gap(self) -> float:
        """Certified relative optimality gap length / lower bound - 1 (NaN without a bound)."""
        if not math.isfinite(self.lower_bound_m) or self.lower_bound_m <= 0.0:
            return math.nan
        return max(self.length_m / self.lower_bound_m - 1.0, 0.0)

    def to_json(self) -> dict[str, Any]:
        """The ``tamp-wipe paths --json`` object (ARCHITECTURE.md keys plus extras)."""
        return {
            "formulation": self.formulation,
            "waypoints": self.waypoints.tolist(),
            "contact": self.contact.tolist(),
            "length_m": self.length_m,
            "contact_length_m": self.contact_length_m,
            "free_length_m": self.free_length_m,
            "sum_sq_steps": self.sum_sq_steps,
            "pct_reached": self.pct_reached,
            "solve_time_s": self.solve_time_s,
            "solved": self.solved,
            "optimal": self.optimal,
            "status": self.status,
            "order": list(self.order),
            "epsilon": self.epsilon,
            "lower_bound_m": self.lower_bound_m,
            "gap": self.gap,
        }
