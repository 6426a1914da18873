"""What a wipe-path formulation is: a small class that declares what it supports and solves.

A formulation is registered under the entry-point group ``tamp_wipe.formulations`` (see
:mod:`tamp_wipe.wipepath.registry`); :func:`tamp_wipe.wipepath.plan_wipe_path` checks the
input, asks the formulation whether it can take the problem (:meth:`Formulation.check`),
calls :meth:`Formulation.solve` and turns its :class:`PathSolution` into a
:class:`~tamp_wipe.wipepath.result.WipePath` (reach check, lengths). A formulation module
imports its solver's heavy dependencies inside ``solve``, so listing the formulations
(``--help``) stays cheap.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from tamp_wipe.wipepath.config import WipePathConfig


@dataclass(frozen=True, eq=False)
class PathProblem:
    """One checked wipe-path problem, as a formulation's ``solve`` receives it.

    Attributes:
        dirt_xy: (K, 2) dirt centres in the world [m], K >= 1, every one on the surface.
        start_xy: (2,) path start [m], on the surface.
        end_xy: (2,) path end [m], on the surface.
        epsilon: Squared reach tolerance the formulation enforces [m^2] (from
            :meth:`Formulation.epsilon`), or None if it uses none.
        config: Settings of the run.
        dirt_radii_m: (K,) patch radii [m] exactly as the caller gave them (None: point
            dirt); a formulation that reads them checks them.
        sponge_size_m: Sponge footprint (along the stroke, across it) [m], as given.
        seed: Seed of the formulation's random choices.
    """

    dirt_xy: np.ndarray
    start_xy: np.ndarray
    end_xy: np.ndarray
    epsilon: float | None
    config: WipePathConfig
    dirt_radii_m: np.ndarray | None = None
    sponge_size_m: tuple[float, float] = (0.08, 0.065)
    seed: int = 0


@dataclass(frozen=True, eq=False)
class PathSolution:
    """What a formulation's ``solve`` returns (the planner adds lengths and the reach check).

    Attributes:
        waypoints: (M, 2) waypoints, start first, end last [m].
        contact: (M-1,) bool per segment: True where the sponge presses.
        order: Visiting order of the dirt indices.
        status: Solver status string.
        solved: The solver reported success.
        solve_time_s: Wall time of the optimisation proper [s].
        optimal: Certified optimal (see :attr:`WipePath.optimal`).
        lower_bound_m: Certified lower bound over all visiting orders [m] (NaN if none).
        info: Details for :attr:`WipePath.info` (attempts, timing parts, certificate).
    """

    waypoints: np.ndarray
    contact: np.ndarray
    order: tuple[int, ...]
    status: str
    solved: bool
    solve_time_s: float
    optimal: bool = False
    lower_bound_m: float = math.nan
    info: Mapping[str, Any] = field(default_factory=dict)


class Formulation(ABC):
    """One way of planning a wipe path over the dirt of one surface.

    Attributes:
        name: The registered name (``--formulation NAME``); the entry point's key.
        summary: One line saying what it is.
        default_epsilon: Squared reach tolerance eps [m^2] used when
            :attr:`WipePathConfig.epsilon` is None; None when the formulation uses no eps
            (``--epsilon`` is then ignored).
        reach_by_contact: The reach check also counts a pressing segment passing within
            sqrt(reach_epsilon) of a dirt centre, not only a waypoint.
        rank: Position in listings (``FORMULATIONS``, ``--help``, reports, plots): lower
            first, ties by name.
    """

    name: ClassVar[str]
    summary: ClassVar[str]
    default_epsilon: ClassVar[float | None] = None
    reach_by_contact: ClassVar[bool] = False
    rank: ClassVar[int] = 100

    def epsilon(self, config: WipePathConfig) -> float | None:
        """The squared reach tolerance [m^2] this formulation enforces under ``config`` (None: none)."""
        if self.default_epsilon is None:
            return None
        return config.epsilon if config.epsilon is not None else self.default_epsilon

    def check(self, n_dirt: int, config: WipePathConfig) -> None:
        """Refuse a problem this formulation cannot take (default: it takes every one).

        Args:
            n_dirt: Dirt count K >= 1.
            config: Settings of the run.

        Raises:
            InvalidArgument: The problem is outside what the formulation supports.
        """
        return None

    @abstractmethod
    def solve(self, problem: PathProblem) -> PathSolution:
        """Plan the path for a checked problem."""
