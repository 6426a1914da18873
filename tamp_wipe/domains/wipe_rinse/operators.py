"""``rinse ?b ?lo ?empty``: dip the sponge into a basin of water, which empties it.

The symbolic side counts the sponge's load in levels: each wipe raises it one level and at
the top level no wipe is possible until a rinse. :meth:`Rinse.task_facts` derives the levels
from the sponge's capacity and the dirt (a patch of radius r and stubbornness s brings
``pi r^2 s``; the sponge wipes at full strength until ``1 - SPONGE_SATURATION_BAND`` full;
the number of wipes per fill counts the largest patch against that, so the symbolic model
never asks a saturating sponge to wipe). The physical side is in the
simulator: the sponge's load grows with the dirt it removes, a loaded sponge removes less,
and a sponge below a basin's rim inside its walls is rinsed.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp_wipe.core.errors import RefinementFailed
from tamp_wipe.core.operators import Action, Outcome, Refinement, TaskFacts
from tamp_wipe.core.physics import SPONGE_SATURATION_BAND
from tamp_wipe.core.scene import Scene
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.operator import LoopOperator
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.operators.geometry import HEADING_RAD, HOVER_HEIGHT_M, sponge_ik
from tamp_wipe.skills import move_to

DIP_DEPTH_M = 0.08
"""How far below the rim the sponge's bottom goes to rinse [m]."""

DWELL_S = 0.3
"""Time the sponge stays in the water [s]."""


class SpongeOverfilled(RefinementFailed):
    """A patch brings more dirt than the sponge takes before it saturates."""


def wipes_per_fill(scene: Scene) -> int:
    """How many patches the sponge can take between rinses (at least 1, at most all)."""
    if not scene.dirt or math.isinf(scene.sponge.capacity):
        return max(1, len(scene.dirt))
    biggest = max(math.pi * d.radius_m**2 * d.stubbornness for d in scene.dirt)
    usable = (1.0 - SPONGE_SATURATION_BAND) * scene.sponge.capacity
    return int(min(len(scene.dirt), max(1, math.floor(usable / biggest))))


@dataclass(frozen=True)
class RinseGrounding:
    """The dip into a basin.

    Attributes:
        top_m: Sponge position at the hover pose above the basin (3,) [m].
        bottom_m: Sponge position in the water (3,) [m].
        rotation: Sponge orientation (3, 3).
    """

    top_m: np.ndarray
    bottom_m: np.ndarray
    rotation: np.ndarray


class Rinse(LoopOperator[RinseGrounding]):
    """Lower the sponge into the basin, hold it in the water, and lift it back to the hover pose.

    Its cost is the domain's constant 1 (the default :meth:`action_cost`).
    """

    name = "rinse"

    @classmethod
    def task_facts(cls, scene: Scene) -> TaskFacts:
        """Load levels l0..ln (n = :func:`wipes_per_fill`), their order, and an empty sponge."""
        n = wipes_per_fill(scene)
        levels = [f"l{i}" for i in range(n + 1)]
        facts = [f"(next-level {a} {b})" for a, b in zip(levels, levels[1:], strict=False)]
        facts += ["(load l0)", "(empty-level l0)"]
        return {"level": levels}, facts

    @classmethod
    def unworkable(cls, scene: Scene, robot: Any = None) -> dict[str, RefinementFailed]:
        """Patches that bring more dirt than the sponge takes at full strength (whatever the arm).

        No rinse helps within one wipe (:func:`wipes_per_fill` counts on one patch per fill
        at least).
        """
        usable = (1.0 - SPONGE_SATURATION_BAND) * scene.sponge.capacity
        out: dict[str, RefinementFailed] = {}
        for d in scene.dirt:
            load = math.pi * d.radius_m**2 * d.stubbornness
            if load > usable:
                out[d.name] = SpongeOverfilled(
                    f"{d.name} brings {load:.3g} of dirt (pi r^2 x stubbornness), more than the "
                    f"{usable:.3g} the sponge takes at full strength (capacity {scene.sponge.capacity:g}): "
                    "one wipe would fill it before the patch is clean",
                    info={"dirt": d.name, "load": load, "usable_capacity": usable},
                )
        return out

    def candidates(self, action: Action, context: RefineContext) -> Iterator[Refinement[RinseGrounding]]:
        """Yield the dip into the basin with the configurations at the bottom and back on top."""
        try:
            basin = context.scene.basin(action[1])
        except Exception as exc:
            raise RefinementFailed(f"{' '.join(action)}: {exc}") from None
        top = np.array([basin.x_m, basin.y_m, basin.rim_z_m + HOVER_HEIGHT_M])
        bottom = np.array([basin.x_m, basin.y_m, basin.rim_z_m - DIP_DEPTH_M])
        q_bottom = sponge_ik(context, bottom, HEADING_RAD).q
        q_top = sponge_ik(context, top, HEADING_RAD, q_init=q_bottom).q
        yield Refinement(
            action,
            RinseGrounding(top, bottom, sponge_down_rotation(HEADING_RAD)),
            end_q=q_top,
            summary=f"dip {DIP_DEPTH_M * 100:.0f} cm into {basin.name}",
        )

    def execute(self, refinement: Refinement[RinseGrounding], runtime: Runtime) -> Outcome:
        """Down into the water, dwell, back up; the world empties the sponge."""
        g = refinement.payload
        w, c, rot = runtime.world, runtime.controller, g.rotation
        runtime.log(move_to(w, c, g.bottom_m, rot, max_speed_mps=0.1))
        runtime.log(move_to(w, c, g.bottom_m, rot, duration_s=DWELL_S))
        runtime.log(move_to(w, c, g.top_m, rot, max_speed_mps=0.1))
        load = w.sponge_load
        ok = load <= 1e-12
        return Outcome(refinement.action, ok, {"sponge_load": load}, "" if ok else "sponge still loaded")
