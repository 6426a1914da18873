"""The wipe operators' poses: sponge headings, hover and transit heights, IK for the sponge flat.

The sponge is held bottom down; its heading is the angle of its long (x) axis in the
table plane. Every IK goal of the wipe operators is such a pose.
"""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.loop.context import RefineContext
from tamp_wipe.motion.ik import IKResult, sponge_down_rotation

HEADING_RAD = math.pi
"""Sponge heading a segment starts from: its x axis along world -x, as in the nominal posture."""

HOVER_HEIGHT_M = 0.08
"""Height of the approach pose above a surface or a basin's rim [m]."""

TRANSIT_HEIGHT_M = 0.03
"""Lift of the sponge for a transit within a contact segment (over a plate rim) [m]."""


def sponge_ik(
    context: RefineContext,
    position_m: np.ndarray,
    heading_rad: float = HEADING_RAD,
    q_init: np.ndarray | None = None,
) -> IKResult:
    """IK for the sponge at ``position_m``, flat, x axis at ``heading_rad`` (timed by the context).

    Args:
        context: The refinement context (its IK solver; ``q_init`` defaults to its ``q``).
        position_m: Sponge bottom centre (3,) [m].
        heading_rad: Heading of the sponge's x axis [rad].
        q_init: Initial guess (n_dof,) [rad].

    Raises:
        IKFailed: No solution within the solver's tolerances.
    """
    return context.solve_ik(position_m, sponge_down_rotation(heading_rad), q_init)
