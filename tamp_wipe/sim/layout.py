"""Layout of the simulated world: constants and friction (the robot is a description: tamp_wipe.robots).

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
