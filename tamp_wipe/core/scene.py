"""Frozen, validated scene description: table, plates, dirt, sponge, friction.

Defaults are ARCHITECTURE.md's (the reference paper's world). Units are metres, kilograms and
seconds; every position is in the world frame (robot base at the origin, z up).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import TypeVar

from tamp_wipe.core.errors import InvalidScene
from tamp_wipe.core.physics import ForceWindow, force_window, plate_slip_force_n

TABLE = "table"
"""Name of the table surface in problems and reports."""

DEFAULT_WIPE_ENDS_XY = ((0.8, 0.1), (0.55, 0.0))
"""Start and end of a table wipe path on the default table [m] (:attr:`Scene.wipe_start_xy`)."""

MAX_STUBBORNNESS = 20.0
"""Thickest dirt accepted, in fresh-patch units (20 passes at 10 N): the passes a patch needs,
hence the work of planning and wiping it, grow with it."""

MAX_PASSES = 200
"""Most strokes a patch may need (:meth:`DirtModel.passes_needed`); past it the surface's
force is too small for the dirt's stubbornness."""


def _finite(owner: str, name: str, value: float) -> float:
    """Return ``value`` as float or raise naming ``owner.name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidScene(f"{owner}: {name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InvalidScene(f"{owner}: {name} must be finite, got {value!r}")
    return v


def _positive(owner: str, name: str, value: float) -> float:
    v = _finite(owner, name, value)
    if v <= 0.0:
        raise InvalidScene(f"{owner}: {name} must be positive, got {value!r}")
    return v


_T = TypeVar("_T", "Plate", "Basin")


def _named(items: tuple[_T, ...], name: str, kind: str) -> _T:
    """The item of ``items`` called ``name``, or InvalidScene listing the names there are."""
    for item in items:
        if item.name == name:
            return item
    raise InvalidScene(f"no {kind} {name!r} ({kind}s: {', '.join(i.name for i in items) or 'none'})")


@dataclass(frozen=True, slots=True)
class Table:
    """A box table fixed in the world.

    Attributes:
        center_m: Box centre (x, y, z) [m].
        size_m: Box extents (x, y, z) [m].
    """

    center_m: tuple[float, float, float] = (0.65, 0.0, 0.07)
    size_m: tuple[float, float, float] = (0.8, 0.8, 0.15)

    def __post_init__(self) -> None:
        """Validate the fields."""
        for i, v in enumerate(self.center_m):
            _finite("table", f"center_m[{i}]", v)
        for i, v in enumerate(self.size_m):
            _positive("table", f"size_m[{i}]", v)

    @property
    def top_z_m(self) -> float:
        """Height of the table top [m]."""
        return self.center_m[2] + 0.5 * self.size_m[2]

    def contains_xy(self, x_m: float, y_m: float, margin_m: float = 0.0) -> bool:
        """Whether (x, y) lies on the top, at least ``margin_m`` inside its edge."""
        hx, hy = 0.5 * self.size_m[0] - margin_m, 0.5 * self.size_m[1] - margin_m
        return abs(x_m - self.center_m[0]) <= hx and abs(y_m - self.center_m[1]) <= hy

    @classmethod
    def from_top(cls, x_m: float, y_m: float, length_m: float, width_m: float, top_z_m: float) -> Table:
        """The table whose top, centred at (x, y) and ``top_z_m`` high, spans length x width [m].

        A slab as thick as the default table.

        Raises:
            InvalidScene: A size or height that is not positive and finite.
        """
        _positive("table", "height", top_z_m)
        thick = Table().size_m[2]
        return cls((x_m, y_m, top_z_m - 0.5 * thick), (length_m, width_m, thick))

    def wipe_ends_xy(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The default start and end of a table wipe path on this table [m].

        The default table's are (0.8, 0.1) and (0.55, 0.0): offsets from its centre, which a
        moved table keeps, scaled with its size.
        """
        d = Table()
        out = []
        for x, y in DEFAULT_WIPE_ENDS_XY:
            u = (x - d.center_m[0]) / d.size_m[0]
            v = (y - d.center_m[1]) / d.size_m[1]
            out.append((self.center_m[0] + u * self.size_m[0], self.center_m[1] + v * self.size_m[1]))
        return out[0], out[1]


@dataclass(frozen=True, slots=True)
class Plate:
    """A loose flat cylinder resting on the table.

    Attributes:
        name: Object name in the problem.
        x_m: Centre x [m].
        y_m: Centre y [m].
        radius_m: Radius [m].
        height_m: Thickness [m].
        mass_kg: Mass [kg].
    """

    name: str
    x_m: float
    y_m: float
    radius_m: float = 0.1
    height_m: float = 0.01
    mass_kg: float = 0.5

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not self.name or self.name == TABLE:
            raise InvalidScene(f"plate: invalid name {self.name!r}")
        _finite(self.name, "x", self.x_m)
        _finite(self.name, "y", self.y_m)
        _positive(self.name, "radius", self.radius_m)
        _positive(self.name, "height", self.height_m)
        _positive(self.name, "mass", self.mass_kg)

    def contains_xy(self, x_m: float, y_m: float, margin_m: float = 0.0) -> bool:
        """Whether (x, y) lies on the plate top, at least ``margin_m`` inside its rim."""
        return math.hypot(x_m - self.x_m, y_m - self.y_m) <= self.radius_m - margin_m + 1e-12


@dataclass(frozen=True, slots=True)
class DirtPatch:
    """A round patch of dirt on one surface.

    Attributes:
        name: Object name in the problem.
        surface: ``"table"`` or a plate's name.
        x_m: Centre x in the world [m].
        y_m: Centre y in the world [m].
        radius_m: Radius [m].
        stubbornness: Initial thickness in units of a fresh patch (1 = one 10 N pass).
    """

    name: str
    surface: str
    x_m: float
    y_m: float
    radius_m: float
    stubbornness: float = 1.0

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not self.name:
            raise InvalidScene("dirt: empty name")
        _finite(self.name, "x", self.x_m)
        _finite(self.name, "y", self.y_m)
        _positive(self.name, "radius", self.radius_m)
        _positive(self.name, "stubbornness", self.stubbornness)
        if self.stubbornness > MAX_STUBBORNNESS:
            raise InvalidScene(
                f"{self.name}: stubbornness {self.stubbornness:g} is more than {MAX_STUBBORNNESS:g} "
                "(fresh-patch units; the passes to wipe it grow with it)"
            )


@dataclass(frozen=True, slots=True)
class DirtBlob:
    """Dirt seen by the camera (perception's output, never ground truth).

    Attributes:
        surface: ``"table"`` or a plate's name.
        x_m: Centroid x in the world [m].
        y_m: Centroid y in the world [m].
        area_m2: Area on the surface [m^2].
        polygon: Outline as ((x, y), ...) in the world [m].
        thickness: Estimated thickness from darkness [units of a fresh patch].
    """

    surface: str
    x_m: float
    y_m: float
    area_m2: float
    polygon: tuple[tuple[float, float], ...] = ()
    thickness: float = 1.0

    @property
    def radius_m(self) -> float:
        """Radius of the disk with the blob's area [m]."""
        return math.sqrt(max(self.area_m2, 0.0) / math.pi)


@dataclass(frozen=True, slots=True)
class Basin:
    """An open box of water beside the table, where the sponge is rinsed.

    Attributes:
        name: Object name in the problem.
        x_m: Centre x [m].
        y_m: Centre y [m].
        size_m: Outer extents (x, y, z); it stands on the floor (z = 0) [m].
        wall_m: Wall and bottom thickness [m].
    """

    name: str
    x_m: float
    y_m: float
    size_m: tuple[float, float, float] = (0.2, 0.2, 0.25)
    wall_m: float = 0.01

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not self.name or self.name == TABLE:
            raise InvalidScene(f"basin: invalid name {self.name!r}")
        _finite(self.name, "x", self.x_m)
        _finite(self.name, "y", self.y_m)
        for i, v in enumerate(self.size_m):
            _positive(self.name, f"size_m[{i}]", v)
        _positive(self.name, "wall", self.wall_m)
        if 2 * self.wall_m >= min(self.size_m[:2]):
            raise InvalidScene(f"{self.name}: walls of {self.wall_m} m leave no opening")

    @property
    def rim_z_m(self) -> float:
        """Height of the rim [m]."""
        return self.size_m[2]

    def contains_xy(self, x_m: float, y_m: float, margin_m: float = 0.0) -> bool:
        """Whether (x, y) lies over the opening, at least ``margin_m`` inside the walls."""
        hx = 0.5 * self.size_m[0] - self.wall_m - margin_m
        hy = 0.5 * self.size_m[1] - self.wall_m - margin_m
        return abs(x_m - self.x_m) <= hx and abs(y_m - self.y_m) <= hy


@dataclass(frozen=True, slots=True)
class Sponge:
    """Rigid box sponge welded beyond the flange of iiwa link 7.

    Attributes:
        size_m: Extents (x, y, z) in the sponge frame; z is the thickness [m].
        mass_kg: Mass [kg].
        offset_m: Distance of the box centre along link 7's z axis [m].
        capacity: Dirt the sponge holds before it stops picking dirt up, in thickness
            units times area [m^2] (a fresh patch of radius r holds pi r^2); ``inf`` for a
            sponge that never fills. A sponge holding ``load`` wipes with efficiency
            :func:`tamp_wipe.core.physics.sponge_efficiency` (full until 80 % full, nothing
            when full); rinsing empties it.
    """

    size_m: tuple[float, float, float] = (0.08, 0.065, 0.065)
    mass_kg: float = 0.2
    offset_m: float = 0.068
    capacity: float = math.inf

    def __post_init__(self) -> None:
        """Validate the fields."""
        for i, v in enumerate(self.size_m):
            _positive("sponge", f"size_m[{i}]", v)
        _positive("sponge", "mass", self.mass_kg)
        if not (self.capacity > 0):
            raise InvalidScene(f"sponge: capacity must be positive, got {self.capacity!r}")

    @property
    def footprint_area_m2(self) -> float:
        """Area of the bottom face [m^2]."""
        return self.size_m[0] * self.size_m[1]


@dataclass(frozen=True, slots=True)
class Friction:
    """Pairwise friction coefficients (what Bullet's product of per-body values must give).

    Attributes:
        sponge_surface: Sponge against table or plate.
        plate_table: Plate against table.
    """

    sponge_surface: float = 0.5
    plate_table: float = 0.3

    def __post_init__(self) -> None:
        """Validate the fields."""
        _positive("friction", "sponge_surface", self.sponge_surface)
        _positive("friction", "plate_table", self.plate_table)


@dataclass(frozen=True, slots=True)
class DirtModel:
    """Dirt-map resolution and Preston removal, dh/dt = -k p v.

    Attributes:
        cell_m: Grid cell size [m].
        reference_force_n: One pass at this force clears a unit patch [N].
    """

    cell_m: float = 0.002
    reference_force_n: float = 10.0

    def preston_k(self, sponge: Sponge) -> float:
        """Preston coefficient k [1/Pa] (thickness units per pascal per metre slid).

        One pass slides each cell under the footprint over the sponge's shorter side L, so it
        removes k * (F / A) * L; k makes that 1.0 at ``reference_force_n``.
        """
        pressure_pa = self.reference_force_n / sponge.footprint_area_m2
        return 1.0 / (pressure_pa * min(sponge.size_m[0], sponge.size_m[1]))

    def slide_to_clear_m(self, stubbornness: float, force_n: float, sponge: Sponge) -> float:
        """How far the footprint must slide over a cell, in all, to clear dirt of this stubbornness [m].

        Preston's law removes in proportion to force and slide: one slide of the sponge's
        short side at ``reference_force_n`` removes one unit (:meth:`preston_k`).
        """
        return stubbornness * min(sponge.size_m[:2]) * self.reference_force_n / force_n

    def passes_needed(
        self, stubbornness: float, force_n: float, sponge: Sponge, margin: float = 1.15,
        slide_m: float | None = None,
    ) -> int:
        """Strokes that clear a patch of this stubbornness.

        One stroke at ``force_n`` removes ``(force_n / reference_force_n) * (L / l)`` units
        (L the length slid over each cell: ``slide_m``, by default the sponge's long side for
        a stroke along it; l the short side of the calibration); ``margin`` covers force and
        tracking errors and the camera's thickness estimate.

        Why a wiped patch ends below the clean threshold (0.05): the camera reads a patch's
        thickness ``h`` as ``h_est >= (1 - e) h`` with ``e <= 0.1`` from 0.05 to 3 units under
        white light (``tests/perception/test_thickness.py``), so the ``n = ceil(margin h_est /
        r)`` strokes of nominal removal ``r`` remove ``n r >= margin (1 - e) h >= 1.035 h``:
        the patch is cleared while execution delivers at least 1 / 1.035 of the nominal
        removal (the force a few percent under its setpoint). What it leaves above the
        threshold anyway (a stroke cut short by the force guard, a patch only partly covered)
        the camera sees, since it reports everything from ``DetectorConfig.clean_thickness``
        (0.04) up, and the next round wipes it.
        """
        slide = sponge.size_m[0] if slide_m is None else slide_m
        per_pass = (force_n / self.reference_force_n) * (slide / min(sponge.size_m[:2]))
        passes = margin * stubbornness / per_pass if per_pass > 0 else math.inf
        if not passes <= MAX_PASSES:
            raise InvalidScene(
                f"stubbornness {stubbornness:g} at {force_n:.3g} N needs {passes:.3g} passes, more than "
                f"{MAX_PASSES}"
            )
        return max(1, math.ceil(passes))


@dataclass(frozen=True, slots=True)
class Scene:
    """Everything the simulator and planners need to know about the world.

    Attributes:
        table: The table.
        plates: Loose plates on the table.
        dirt: True dirt patches (the oracle's view; perception estimates them).
        basins: Rinsing basins beside the table.
        sponge: The sponge on the arm.
        friction: Friction pairs.
        dirt_model: Dirt-map resolution and removal law.
        wipe_start_xy: Start of the wipe path on the table [m].
        wipe_end_xy: End of the wipe path on the table [m].
    """

    table: Table = field(default_factory=Table)
    plates: tuple[Plate, ...] = ()
    dirt: tuple[DirtPatch, ...] = ()
    basins: tuple[Basin, ...] = ()
    sponge: Sponge = field(default_factory=Sponge)
    friction: Friction = field(default_factory=Friction)
    dirt_model: DirtModel = field(default_factory=DirtModel)
    wipe_start_xy: tuple[float, float] = DEFAULT_WIPE_ENDS_XY[0]
    wipe_end_xy: tuple[float, float] = DEFAULT_WIPE_ENDS_XY[1]

    def __post_init__(self) -> None:
        """Check that plates lie on the table and each dirt lies on its surface."""
        names = [TABLE] + [p.name for p in self.plates] + [d.name for d in self.dirt]
        names += [b.name for b in self.basins]
        dup = sorted(n for n, count in Counter(names).items() if count > 1)
        if dup:
            raise InvalidScene(f"duplicate object name(s): {', '.join(dup)}")
        for p in self.plates:
            if not self.table.contains_xy(p.x_m, p.y_m, margin_m=p.radius_m):
                raise InvalidScene(
                    f"{p.name} at ({p.x_m:g}, {p.y_m:g}) with radius {p.radius_m:g} m "
                    "is not fully on the table"
                )
        for i, a in enumerate(self.plates):
            for other in self.plates[i + 1 :]:
                if math.hypot(a.x_m - other.x_m, a.y_m - other.y_m) < a.radius_m + other.radius_m:
                    raise InvalidScene(f"plates {a.name} and {other.name} overlap")
        plates = {p.name: p for p in self.plates}
        min_radius_m = 0.5 * self.dirt_model.cell_m
        for d in self.dirt:
            if d.radius_m < min_radius_m:
                raise InvalidScene(
                    f"{d.name}: radius {d.radius_m:g} m is below {min_radius_m:g} m, half a cell of "
                    f"the {1000 * self.dirt_model.cell_m:g} mm dirt map (the smallest patch it resolves)"
                )
            if d.surface == TABLE:
                if not self.table.contains_xy(d.x_m, d.y_m, margin_m=d.radius_m):
                    raise InvalidScene(
                        f"{d.name} at ({d.x_m:g}, {d.y_m:g}) with radius {d.radius_m:g} m "
                        "is off the table"
                    )
                for p in self.plates:
                    if p.contains_xy(d.x_m, d.y_m):
                        raise InvalidScene(f"{d.name} is on the table but under {p.name}")
            elif d.surface in plates:
                p = plates[d.surface]
                if not p.contains_xy(d.x_m, d.y_m, margin_m=d.radius_m):
                    raise InvalidScene(
                        f"{d.name} at ({d.x_m:g}, {d.y_m:g}) with radius {d.radius_m:g} m "
                        f"is not on {p.name} (centre ({p.x_m:g}, {p.y_m:g}), "
                        f"radius {p.radius_m:g} m)"
                    )
            else:
                known = ", ".join([TABLE] + list(plates))
                raise InvalidScene(f"{d.name} is on unknown surface {d.surface!r} (known: {known})")
        t = self.table
        for b in self.basins:
            if (
                abs(b.x_m - t.center_m[0]) < 0.5 * (t.size_m[0] + b.size_m[0])
                and abs(b.y_m - t.center_m[1]) < 0.5 * (t.size_m[1] + b.size_m[1])
            ):
                raise InvalidScene(f"{b.name} at ({b.x_m:g}, {b.y_m:g}) overlaps the table")
        for name, (x, y) in (("wipe start", self.wipe_start_xy), ("wipe end", self.wipe_end_xy)):
            if not self.table.contains_xy(_finite("scene", name, x), _finite("scene", name, y)):
                raise InvalidScene(f"{name} ({x:g}, {y:g}) is off the table")

    @property
    def surfaces(self) -> tuple[str, ...]:
        """Names of all wipeable surfaces: the table first, then the plates."""
        return (TABLE,) + tuple(p.name for p in self.plates)

    def plate(self, name: str) -> Plate:
        """The plate called ``name``.

        Raises:
            InvalidScene: No plate has that name.
        """
        return _named(self.plates, name, "plate")

    def basin(self, name: str) -> Basin:
        """The basin called ``name``.

        Raises:
            InvalidScene: No basin has that name.
        """
        return _named(self.basins, name, "basin")

    def surface_top_z_m(self, surface: str) -> float:
        """Height of a surface's top [m]."""
        if surface == TABLE:
            return self.table.top_z_m
        return self.table.top_z_m + self.plate(surface).height_m

    def force_window(self, surface: str, lever_arm_m: float = 0.0) -> ForceWindow:
        """Admissible normal force on ``surface`` (the paper's eq. 2-4).

        Args:
            surface: ``"table"`` or a plate.
            lever_arm_m: On a plate, the largest distance of a stroke's line from the plate's
                centre (its pull twists the plate too:
                :func:`~tamp_wipe.core.physics.plate_slip_force_n`) [m].
        """
        if surface == TABLE:
            return force_window(float("inf"), nominal_n=self.dirt_model.reference_force_n)
        p = self.plate(surface)
        max_n = plate_slip_force_n(p.mass_kg, self.friction.sponge_surface, self.friction.plate_table,
                                   lever_arm_m=lever_arm_m, radius_m=p.radius_m)
        return force_window(max_n, nominal_n=self.dirt_model.reference_force_n)

    def dirt_on(self, surface: str) -> tuple[DirtPatch, ...]:
        """The dirt patches on ``surface``, in problem order."""
        return tuple(d for d in self.dirt if d.surface == surface)
