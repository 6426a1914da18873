"""Layout of the simulated world: the robot's file and link indices, park pose, constants, friction.

pybullet-free (importing it does not load the simulator).

Friction. Bullet combines two bodies' lateral friction coefficients by multiplying them
(``btManifoldResult::calculateCombinedFriction``; measured in ``tests/sim/test_friction.py``).
Three bodies and three pairs, with sponge-table = sponge-plate = ``mu_s`` and plate-table
= ``mu_p``: ``s t = s p = mu_s`` forces ``t = p``, then ``p t = mu_p`` gives
``t = p = sqrt(mu_p)`` and ``s = mu_s / sqrt(mu_p)``. For the defaults (0.5, 0.3): table and
plates 0.5477, sponge 0.9129.
"""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe import ASSETS_DIR

ROBOT_URDF = ASSETS_DIR / "iiwa_sponge.urdf"
"""The iiwa 14 with the welded sponge."""

ARM_JOINTS = tuple(range(7))
"""pybullet joint indices of the seven revolute joints."""

SPONGE_LINK = 7
"""Link index of the sponge box (the only arm link meant to touch surfaces)."""

TIP_LINK = 8
"""Link index of ``sponge_tip``, the tool frame (centre of the sponge's bottom face)."""

STICTION_SPEED_MPS = 1e-3
"""Sliding slower than this (anywhere under the footprint) counts as stuck: no wear [m/s].

Bullet's friction lets a pressed, nominally static sponge creep at 0.1-0.4 mm/s (measured at
10 N with an impedance-held tool); true Coulomb sticking has no slip, so no Preston wear."""

TABLE_TILE_CELLS = 50
"""Side of the square tiles the table top's texture is split into [cells]."""

RINSE_MARGIN_M = 0.005
"""The tool frame must be this far inside a basin's walls (and below its rim) to rinse [m]."""

WATER_BELOW_RIM_M = 0.02
"""The drawn water surface lies this far below a basin's rim [m] (visual only)."""

PARK_Q = np.array([0.0, -0.35, 0.0, 1.9, 0.0, -1.0, 0.0])
"""Arm folded back over its base, out of the top camera's view [rad]."""
PARK_Q.setflags(write=False)


def friction_coefficients(mu_sponge_surface: float, mu_plate_table: float) -> dict[str, float]:
    """Per-body lateral friction whose pairwise products give the wanted pairs.

    Args:
        mu_sponge_surface: Sponge against table and against plates.
        mu_plate_table: Plate against table.

    Returns:
        ``{"sponge": s, "table": t, "plate": p}`` with s t = s p = mu_sponge_surface and
        p t = mu_plate_table.
    """
    t = math.sqrt(mu_plate_table)
    return {"sponge": mu_sponge_surface / t, "table": t, "plate": t}
