"""How ``solve`` runs: the loop's settings, passed explicitly to every stage."""

from __future__ import annotations

from dataclasses import dataclass

from tamp_wipe.skills.guard import ForceGuard
from tamp_wipe.wipepath import WipePathConfig


@dataclass(frozen=True)
class SolveConfig:
    """How ``solve`` runs.

    Attributes:
        formulation: Wipe-path formulation (default ``ordered``).
        wipe_config: Wipe-path settings (eps, waypoints, ...).
        rounds: Most plan-execute rounds.
        seed: Seed of every randomised part.
        gui: Open pybullet's GUI.
        plan_motion: Plan free-space moves with OMPL (else straight Cartesian moves).
        max_backtracks: Refinement backtracking budget per plan.
        max_replans: Most symbolic re-plans after dropping unreachable dirt.
        wipe_speed_mps: Sliding speed of the sponge in contact [m/s] (Preston removal per
            pass does not depend on it; force tracking does).
        force_guard: The force guard of every contact skill (limit, window, lift).
        guard_replans: Most extra rounds granted after a tripped force guard: the loop
            plans again from where the arm backed off, beyond ``rounds``.
    """

    formulation: str = "ordered"
    wipe_config: WipePathConfig | None = None
    rounds: int = 1
    seed: int = 0
    gui: bool = False
    plan_motion: bool = True
    max_backtracks: int = 20
    max_replans: int = 10
    wipe_speed_mps: float = 0.1
    force_guard: ForceGuard = ForceGuard()
    guard_replans: int = 2
