"""Random wipe scenes: the reference paper's dirt distribution, with optional plates."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.scene import TABLE, DirtPatch, Plate, Scene
from tamp_wipe.robots import DEFAULT_ROBOT, check_robot_name, get_robot


@dataclass(frozen=True, slots=True)
class RandomSceneConfig:
    """Distribution of random scenes.

    Attributes:
        dirt_x_m: Range of table-dirt centre x [m] (the paper's: 0.35 to 0.75).
        dirt_y_m: Range of table-dirt centre y [m] (the paper's: -0.35 to 0.35).
        radius_m: Range of dirt radii [m].
        plate_x_m: Range of plate centre x [m].
        plate_y_m: Range of plate centre y [m].
        plate_reach_m: Range of a plate centre's distance from the robot base [m]: the
            sponge's centre, flat, reaches about 0.41 to 0.82 m from the base axis
            (:mod:`tamp_wipe.motion.reach`), and a plate's dirt lies up to 9 cm from its centre.
        dirt_per_plate: Dirt patches on each plate.
        stubbornness: Range of stubbornness (1 = one 10 N pass).
        min_gap_m: Smallest gap between two dirt patches [m].
        plate_gap_m: Smallest gap between table dirt and a plate's rim [m] (the sponge,
            8 cm long, needs room to pass over the dirt without touching the plate).
        in_reach_only: Draw again every patch the sponge's footprint cannot cover whole
            (the reach test, :func:`tamp_wipe.motion.footprint.patch_reach`), so that every
            scene is one this arm can clean; the default keeps the paper's distribution.
        robot: The installed robot whose reach ``in_reach_only`` tests (default ``iiwa14``).
    """

    dirt_x_m: tuple[float, float] = (0.35, 0.75)
    dirt_y_m: tuple[float, float] = (-0.35, 0.35)
    radius_m: tuple[float, float] = (0.01, 0.025)
    plate_x_m: tuple[float, float] = (0.4, 0.8)
    plate_y_m: tuple[float, float] = (-0.3, 0.3)
    plate_reach_m: tuple[float, float] = (0.52, 0.72)
    dirt_per_plate: int = 1
    stubbornness: tuple[float, float] = (1.0, 1.0)
    min_gap_m: float = 0.01
    plate_gap_m: float = 0.03
    in_reach_only: bool = False
    robot: str = DEFAULT_ROBOT

    def __post_init__(self) -> None:
        """Check that every range is ordered and finite."""
        for name in (
            "dirt_x_m", "dirt_y_m", "radius_m", "plate_x_m", "plate_y_m", "plate_reach_m", "stubbornness"
        ):
            lo, hi = getattr(self, name)
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise InvalidArgument(f"{name}: need a finite range lo <= hi, got ({lo}, {hi})")
        if self.radius_m[0] <= 0:
            raise InvalidArgument(f"radius_m: radii must be positive, got {self.radius_m}")
        check_robot_name(self.robot)
        if self.dirt_per_plate < 0:
            raise InvalidArgument(f"dirt_per_plate must be >= 0, got {self.dirt_per_plate}")


def random_scene(
    n_dirt: int,
    n_plates: int = 0,
    *,
    seed: int = 0,
    config: RandomSceneConfig | None = None,
    max_tries: int = 10_000,
) -> Scene:
    """Sample a scene: ``n_dirt`` patches on the table and ``config.dirt_per_plate`` per plate.

    Args:
        n_dirt: Dirt patches on the table.
        n_plates: Plates on the table.
        seed: Seed of ``np.random.default_rng``.
        config: The distribution (default: the paper's).
        max_tries: Rejection-sampling budget per object.

    Returns:
        A validated Scene; the same seed gives the same scene.

    Raises:
        InvalidArgument: Negative counts, or the objects do not fit.
    """
    cfg = config or RandomSceneConfig()
    if n_dirt < 0 or n_plates < 0:
        raise InvalidArgument(f"counts must be >= 0, got dirt={n_dirt} plates={n_plates}")
    rng = np.random.default_rng(seed)
    base = Scene()

    def uniform(r: tuple[float, float]) -> float:
        return float(rng.uniform(r[0], r[1]))

    plates: list[Plate] = []
    for i in range(n_plates):
        for _ in range(max_tries):
            p = Plate(name=f"plate{i + 1}", x_m=uniform(cfg.plate_x_m), y_m=uniform(cfg.plate_y_m))
            fits = base.table.contains_xy(p.x_m, p.y_m, margin_m=p.radius_m)
            fits = fits and cfg.plate_reach_m[0] <= math.hypot(p.x_m, p.y_m) <= cfg.plate_reach_m[1]
            apart = all(
                math.hypot(p.x_m - q.x_m, p.y_m - q.y_m) > p.radius_m + q.radius_m + cfg.min_gap_m
                for q in plates
            )
            if fits and apart:
                plates.append(p)
                break
        else:
            raise InvalidArgument(f"{n_plates} plates do not fit in {cfg.plate_x_m} x {cfg.plate_y_m}")

    dirt: list[DirtPatch] = []
    surfaces = Scene(plates=tuple(plates))

    def place(surface: str, sample_xy) -> None:  # type: ignore[no-untyped-def]
        for _ in range(max_tries):
            r = uniform(cfg.radius_m)
            x, y = sample_xy(r)
            if surface == TABLE:
                ok = base.table.contains_xy(x, y, margin_m=r) and all(
                    math.hypot(x - p.x_m, y - p.y_m) > p.radius_m + r + cfg.plate_gap_m for p in plates
                )
            else:
                ok = True
            ok = ok and all(
                math.hypot(x - d.x_m, y - d.y_m) > d.radius_m + r + cfg.min_gap_m for d in dirt
            )
            if ok:
                patch = DirtPatch(
                    name=f"d{len(dirt) + 1}",
                    surface=surface,
                    x_m=x,
                    y_m=y,
                    radius_m=r,
                    stubbornness=round(uniform(cfg.stubbornness), 3),
                )
                if cfg.in_reach_only:
                    from tamp_wipe.motion.footprint import patch_reach  # casadi: only when asked

                    if not patch_reach(surfaces, patch, get_robot(cfg.robot)).full:
                        continue
                dirt.append(patch)
                return
        raise InvalidArgument(f"could not place dirt on {surface}: too crowded")

    for _ in range(n_dirt):
        place(TABLE, lambda r: (uniform(cfg.dirt_x_m), uniform(cfg.dirt_y_m)))
    for p in plates:
        for _ in range(cfg.dirt_per_plate):

            def on_plate(r: float, p: Plate = p) -> tuple[float, float]:
                rho = math.sqrt(rng.uniform()) * (p.radius_m - r - 0.005)
                phi = rng.uniform(0, 2 * math.pi)
                return p.x_m + rho * math.cos(phi), p.y_m + rho * math.sin(phi)

            place(p.name, on_plate)
    return Scene(plates=tuple(plates), dirt=tuple(dirt))
