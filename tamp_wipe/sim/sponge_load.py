"""The dirt the sponge carries, how well it still wipes, and rinsing it in a basin.

The sponge carries a load of dirt (thickness units x m^2): exactly the thickness the dirt
maps lose to wiping, times the cell area. A sponge of finite capacity C holding load L wipes
with efficiency :func:`~tamp_wipe.core.physics.sponge_efficiency` (full until 0.8 C, then
down to 0 at C; it multiplies Preston's coefficient); with ``C = inf`` the efficiency is
always 1. The maps apply batched steps lazily, so the load seen by the next steps'
efficiency lags by at most one batch (a few ms of sliding); the load itself is exact, the
batches being counted as soon as they are applied.

Rinsing. When the tool frame (the centre of the sponge's bottom face) is below a basin's rim
and over its opening (at least :attr:`SpongeLoad.rinse_margin_m` inside the walls) after a
step, the sponge is rinsed: the load drops to 0 and a
:class:`~tamp_wipe.core.state.RinseEvent` is recorded when it enters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.physics import sponge_efficiency
from tamp_wipe.core.scene import Basin
from tamp_wipe.core.state import RinseEvent
from tamp_wipe.sim.dirt_map import DirtMap
from tamp_wipe.sim.layout import RINSE_MARGIN_M


class SpongeLoad:
    """The sponge's load, read from the dirt maps' removal, and its rinses.

    pybullet-free: it reads the maps and the tool frame's position it is given.

    Attributes:
        capacity: The sponge's capacity [thickness units x m^2] (inf: never fills).
        finite_capacity: Whether ``capacity`` is finite (else the efficiency is always 1).
        rinse_margin_m: See :data:`~tamp_wipe.sim.layout.RINSE_MARGIN_M` [m].
    """

    def __init__(
        self, maps: Mapping[str, DirtMap], capacity: float, basins: Sequence[Basin]
    ) -> None:
        """Start empty.

        Args:
            maps: Surface name -> its dirt map (read, never modified).
            capacity: The sponge's capacity [thickness units x m^2] (inf allowed).
            basins: The basins the sponge can be rinsed in.
        """
        self._maps = maps
        self._cell_area = {n: m.cell_m * m.cell_m for n, m in maps.items()}
        self.capacity = float(capacity)
        self.finite_capacity = math.isfinite(self.capacity)
        self._load_base = dict.fromkeys(maps, 0.0)  # removed_applied at the last reset
        self._load_offset = 0.0
        self._basins = tuple(basins)
        self.rinse_margin_m = RINSE_MARGIN_M
        self._in_basin: str | None = None
        self._rinses: list[RinseEvent] = []

    @property
    def has_basins(self) -> bool:
        """Whether there is any basin to rinse in."""
        return bool(self._basins)

    def applied(self) -> float:
        """The load counting only applied map batches [units x m^2] (cheap)."""
        load = self._load_offset
        base, area = self._load_base, self._cell_area
        for name, m in self._maps.items():
            load += (m.removed_applied - base[name]) * area[name]
        return load

    def efficiency_applied(self) -> float:
        """The efficiency at :meth:`applied`'s load (what the next steps wipe with)."""
        return sponge_efficiency(self.applied(), self.capacity)

    def _reset(self, load: float) -> None:
        for name, m in self._maps.items():
            self._load_base[name] = m.removed_total()
        self._load_offset = load

    @property
    def load(self) -> float:
        """Dirt the sponge holds [thickness units x m^2] (what it removed since last rinsed)."""
        for m in self._maps.values():
            m.flush()
        return self.applied()

    def set_load(self, load: float) -> None:
        """Make the sponge hold ``load`` [thickness units x m^2]; removal adds to it.

        Raises:
            InvalidArgument: A negative or non-finite load.
        """
        v = float(load)
        if not (math.isfinite(v) and v >= 0.0):
            raise InvalidArgument(f"sponge_load must be finite and >= 0, got {load!r}")
        self._reset(v)

    @property
    def efficiency(self) -> float:
        """Fraction of Preston's removal the sponge achieves now."""
        if not self.finite_capacity:
            return 1.0
        return sponge_efficiency(self.load, self.capacity)

    @property
    def events(self) -> tuple[RinseEvent, ...]:
        """Every entry of the sponge into a basin, in order."""
        return tuple(self._rinses)

    def basin_at(self, tip_m: Sequence[float]) -> str | None:
        """The basin whose water the tool frame at ``tip_m`` (3,) [m] is in (None: none)."""
        margin = self.rinse_margin_m
        for b in self._basins:
            if tip_m[2] < b.rim_z_m and b.contains_xy(tip_m[0], tip_m[1], margin):
                return b.name
        return None

    def check_rinse(self, tip_m: Sequence[float], time_s: float) -> None:
        """Rinse the sponge if the tool frame is in a basin; record an event when it enters.

        Args:
            tip_m: Tool-frame position after the step (3,) [m].
            time_s: World time after the step [s].
        """
        name = self.basin_at(tip_m)
        if name is None:
            self._in_basin = None
            return
        if self._in_basin != name:
            self._in_basin = name
            self._rinses.append(RinseEvent(time_s, name, self.load))
            self._reset(0.0)
        elif self.applied() != 0.0:
            self._reset(0.0)
