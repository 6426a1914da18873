"""How far each loose plate moved during a skill: its largest displacement from the start."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt


class PlateTracker:
    """Per plate, the largest distance from where it was when the tracker was made.

    Attributes:
        displacement_m: Plate name -> largest displacement seen so far [m].
    """

    def __init__(self, positions_m: Mapping[str, npt.ArrayLike]) -> None:
        """Start tracking.

        Args:
            positions_m: Plate name -> centre (3,) at the start [m].
        """
        self._start_m = {k: np.array(v, dtype=float) for k, v in positions_m.items()}
        self.displacement_m: dict[str, float] = dict.fromkeys(self._start_m, 0.0)

    @property
    def tracking(self) -> bool:
        """Whether there is any plate to track."""
        return bool(self._start_m)

    def update(self, positions_m: Mapping[str, npt.ArrayLike]) -> None:
        """Take the plates' current centres (3,) [m] into account (unknown names are ignored)."""
        for name, pos in positions_m.items():
            if name in self._start_m:
                dp = float(np.linalg.norm(np.asarray(pos) - self._start_m[name]))
                self.displacement_m[name] = max(self.displacement_m[name], dp)
