"""The reference paper's evaluation scenes (ARCHITECTURE.md): dirt box, path start and end, Fig. 3.

Dirt centres uniform in x in [0.35, 0.75], y in [-0.35, 0.35], path from (0.8, 0.1) to
(0.55, 0.0); shared by the ``formulations`` and ``scaling`` experiments.
"""

from __future__ import annotations

import numpy as np

PAPER_DIRT_X_M = (0.35, 0.75)
PAPER_DIRT_Y_M = (-0.35, 0.35)
PAPER_START_XY = (0.8, 0.1)
PAPER_END_XY = (0.55, 0.0)
FIG3_DIRT_XY = ((0.6, 0.2), (0.4, -0.2), (0.7, 0.0), (0.6, -0.2), (0.4, 0.2))
"""The five dirt of the paper's Fig. 3."""


def sample_dirt(rng: np.random.Generator, n_dirt: int) -> np.ndarray:
    """Dirt centres from the paper's distribution, (n_dirt, 2) [m]."""
    return np.column_stack([rng.uniform(*PAPER_DIRT_X_M, n_dirt), rng.uniform(*PAPER_DIRT_Y_M, n_dirt)])
