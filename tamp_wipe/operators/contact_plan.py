"""The contact plan of one segment: the wipe path on a surface, made executable.

The wipe-path optimiser chooses the path through the segment's dirt; this module turns it
into strokes the sponge can execute: a straight stroke along the sponge's long axis through
each dirt the path reaches (the formulation's own ``reached`` check; see
:mod:`tamp_wipe.operators.strokes`), the rest of the path as it is, kept on the surface, with
lifted transits where a table path would run over a plate. Dirt a formulation misses stays
missed. :func:`plan_contact` makes (once per plan and segment) the plan the operators of a
segment share: every dirt is checked with the footprint reach test
(:func:`tamp_wipe.motion.footprint.patch_reach`), dirt strokes near the reach's limits run
with the footprint reaching over the patch, every stroke sample is checked for reach
(:func:`~tamp_wipe.operators.reach.within_reach`) and the share of each dirt the final
strokes wipe clean is kept (``covered``: the cells they slide over far enough, by Preston's
law at the surface's force) beside its share in reach (``in_reach``): a dirt the footprint
reaches only in part is wiped where it can be and reported with the share covered.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.errors import ForceWindowEmpty, IKFailed
from tamp_wipe.core.physics import ForceWindow
from tamp_wipe.core.scene import TABLE, DirtPatch, Scene
from tamp_wipe.loop.context import RefineContext, ScratchKey
from tamp_wipe.motion.footprint import PatchReach, patch_reach
from tamp_wipe.motion.reach import ReachMap, reach_map
from tamp_wipe.motion.sweep import covered_shares, surface_bounds, surface_obstacles, surface_span
from tamp_wipe.operators.geometry import HEADING_RAD, sponge_ik
from tamp_wipe.operators.plate_strokes import PlateStroke, lever_arm_m, plate_stroke_heading
from tamp_wipe.operators.reach import TRUST_MAP_MIN_DIRT, within_reach
from tamp_wipe.operators.segments import ContactSegment
from tamp_wipe.operators.strokes import (
    Stroke,
    clip_to_disk,
    clip_to_rectangle,
    dirt_strokes,
    lift_where_blocked,
    map_points,
    strokes_from_path,
    tangential_heading,
)
from tamp_wipe.wipepath import WipePath, WipePathConfig, plan_wipe_path

FULL_SHARE = 1.0
"""A dirt whose share in the footprint's reach is below this is reachable only in part [-]."""


class ContactPlan(NamedTuple):
    """What the sponge does during one contact segment.

    Attributes:
        surface: The surface.
        dirt: The patches the segment wipes.
        surface_z_m: Height of the surface top [m].
        window: The surface's force window; ``window.setpoint_n`` is commanded.
        wipe_path: The optimiser's path (what ``tamp-wipe paths`` shows).
        strokes: Executable strokes, first and last in contact.
        plan_time_s: Wall time of the wipe-path optimiser [s].
        covered: The share of each dirt (in ``dirt``'s order) the strokes wipe clean: its
            cells they slide over at least the dirt model's slide to clear it at the
            setpoint (:meth:`~tamp_wipe.core.scene.DirtModel.slide_to_clear_m`), in all
            (:func:`~tamp_wipe.motion.footprint.covered_share`); empty until
            :func:`plan_contact` has checked the strokes' reach [0-1].
        in_reach: The share of each dirt the footprint can reach at all, by the reach test
            (:func:`~tamp_wipe.motion.footprint.patch_reach`); empty likewise [0-1].
    """

    surface: str
    dirt: tuple[DirtPatch, ...]
    surface_z_m: float
    window: ForceWindow
    wipe_path: WipePath
    strokes: tuple[Stroke, ...]
    plan_time_s: float
    covered: tuple[float, ...] = ()
    in_reach: tuple[float, ...] = ()

    @property
    def partial(self) -> dict[str, float]:
        """Dirt the footprint reaches only in part: name -> the share the strokes wipe clean.

        Those with ``in_reach`` below 1 that the path reaches, with their ``covered``. A
        dirt the strokes cover short of its reach for another cause (a plate in the way, cut
        strokes) is not partial: another round may wipe it differently.
        """
        reached = np.asarray(self.wipe_path.reached, dtype=bool)
        return {
            d.name: share
            for d, share, reach, r in zip(self.dirt, self.covered, self.in_reach, reached, strict=False)
            if r and reach < FULL_SHARE
        }

    @property
    def start_xy(self) -> np.ndarray:
        """Where the sponge touches down [m]."""
        return self.strokes[0].start_xy

    @property
    def end_xy(self) -> np.ndarray:
        """Where the sponge lifts off [m]."""
        return self.strokes[-1].end_xy


def build_contact_plan(
    scene: Scene,
    surface: str,
    dirt: tuple[DirtPatch, ...],
    *,
    formulation: str = "ordered",
    config: WipePathConfig | None = None,
    start_heading_rad: float = math.pi,
    seed: int = 0,
    reach: ReachMap | None = None,
) -> ContactPlan:
    """Plan the wipe path for ``dirt`` on ``surface`` and turn it into strokes.

    Args:
        scene: The scene (surfaces, plates, sponge).
        surface: ``"table"`` or a plate name.
        dirt: The patches to wipe, at least one, all on ``surface``.
        formulation: Wipe-path formulation (see :data:`tamp_wipe.wipepath.FORMULATIONS`).
        config: Wipe-path settings.
        start_heading_rad: Sponge heading when touching down [rad]; each dirt's stroke
            then takes its own heading (:func:`tangential_heading`).
        seed: Seed for the randomised formulations.
        reach: The arm's reach at the surface's height: dirt strokes near its limits run
            inside it (default: no limit; :func:`plan_contact` passes the arm's).

    Raises:
        ForceWindowEmpty: No force both removes dirt and keeps the surface in place.
        WipePathFailed / InvalidArgument: From the optimiser.
    """
    window = scene.force_window(surface)
    if window.setpoint_n < window.min_n:
        raise ForceWindowEmpty(
            f"{surface}: slides above {window.max_n:.2f} N, below the {window.min_n:.2f} N "
            "needed to wipe",
            info={"surface": surface, "max_n": window.max_n, "min_n": window.min_n},
        )
    xy = np.array([(d.x_m, d.y_m) for d in dirt])
    radii = np.array([d.radius_m for d in dirt])
    if surface == TABLE:
        start, end = np.array(scene.wipe_start_xy), np.array(scene.wipe_end_xy)
    else:
        p = scene.plate(surface)
        start = end = np.array([p.x_m, p.y_m])
    cfg = config or WipePathConfig()
    centroid = np.mean(xy, axis=0)
    coverage_heading = tangential_heading(centroid[0], centroid[1], start_heading_rad)
    if formulation == "coverage":
        cfg = replace(cfg, coverage=replace(cfg.coverage, stroke_yaw_rad=coverage_heading))
    path = plan_wipe_path(
        formulation,
        xy,
        start,
        end,
        config=cfg,
        dirt_radii_m=radii,
        sponge_size_m=(scene.sponge.size_m[0], scene.sponge.size_m[1]),
        seed=seed,
    )
    obstacles = surface_obstacles(scene, surface)
    clamp = _surface_clamp(scene, surface)
    # On a plate each dirt's stroke takes the heading that wipes it soonest at the force its
    # line's lever about the plate's centre allows; the segment presses at the least of those.
    chosen: dict[int, PlateStroke | None] = {}
    if surface != TABLE and formulation != "coverage":
        chosen = {k: plate_stroke_heading(scene, d, tangential_heading(d.x_m, d.y_m, start_heading_rad))
                  for k, d in enumerate(dirt)}
        levers = [c.lever_arm_m for c in chosen.values() if c is not None]
        window = scene.force_window(surface, lever_arm_m=max(levers, default=0.0))

    def passes(k: int, slide_m: float) -> int:
        model, d, c = scene.dirt_model, dirt[k], chosen.get(k)
        slide = slide_m if c is None else min(slide_m, c.slide_m)
        return model.passes_needed(d.stubbornness, window.setpoint_n, scene.sponge, slide_m=slide)

    def heading_of(k: int) -> float | None:
        c = chosen.get(k)
        return None if c is None else c.heading_rad

    def plan_strokes() -> list[Stroke]:
        if formulation == "coverage":
            out = strokes_from_path(path.waypoints, path.contact, coverage_heading)
        else:
            out = dirt_strokes(
                path.waypoints,
                dirt,
                scene.sponge,
                start_heading_rad=start_heading_rad,
                obstacles=obstacles,
                span=surface_span(scene, surface),
                reach=reach,
                reached=np.asarray(path.reached),
                passes=passes,
                headings=heading_of,
            )
        return clear_of_obstacles(map_points(out, clamp), scene, surface)

    strokes = plan_strokes()
    for _ in range(2):  # the strokes' own levers (connectors, reach) may ask for less force
        if surface == TABLE:
            break
        lower = plate_window(scene, surface, strokes)
        if not lower.setpoint_n < window.setpoint_n - 1e-9:
            break
        window = lower
        strokes = plan_strokes()
    if not strokes:
        start_xy = xy[0]
        strokes = [Stroke(start_xy, start_xy, True, start_heading_rad)]
    return ContactPlan(
        surface=surface,
        dirt=dirt,
        surface_z_m=scene.surface_top_z_m(surface),
        window=window,
        wipe_path=path,
        strokes=tuple(strokes),
        plan_time_s=path.solve_time_s,
    )


def plate_window(scene: Scene, surface: str, strokes: tuple[Stroke, ...] | list[Stroke]) -> ForceWindow:
    """The force window of a plate for these strokes: at the largest lever of their lines.

    Where half the slip threshold is below the window's least force but the threshold is
    above it, the setpoint is that least force (less margin to the threshold, still inside).

    Raises:
        ForceWindowEmpty: The strokes twist the plate so that no force both wipes and keeps
            it in place.
    """
    p = scene.plate(surface)
    lever = lever_arm_m(strokes, np.array([p.x_m, p.y_m]))
    window = scene.force_window(surface, lever_arm_m=lever)
    if window.setpoint_n < window.min_n < window.max_n:
        window = window._replace(setpoint_n=window.min_n)
    if window.setpoint_n < window.min_n:
        raise ForceWindowEmpty(
            f"{surface}: strokes {1e3 * lever:.0f} mm off its centre twist it above {window.max_n:.2f} N, "
            f"below the {window.min_n:.2f} N needed to wipe",
            info={"surface": surface, "max_n": window.max_n, "min_n": window.min_n, "lever_arm_m": lever},
        )
    return window


def clear_of_obstacles(strokes: list[Stroke], scene: Scene, surface: str) -> list[Stroke]:
    """Strokes with every stretch near an obstacle lifted, starting and ending in contact.

    The sponge descends at the first stroke's start with that stroke's heading, so the
    check starts from that heading; dropping a lifted start changes it, hence the repeat.
    """
    obstacles = surface_obstacles(scene, surface)
    strokes = list(strokes)
    if not obstacles:
        return strokes
    for _ in range(8):
        if not strokes:
            return strokes
        n = len(strokes)
        strokes = lift_where_blocked(
            strokes, scene.sponge, obstacles, start_heading_rad=strokes[0].heading_rad
        )
        while strokes and not strokes[0].contact:
            strokes.pop(0)
        while strokes and not strokes[-1].contact:
            strokes.pop()
        if len(strokes) == n:  # nothing lifted or dropped: the start heading is settled
            break
    return strokes


def _surface_clamp(scene: Scene, surface: str) -> Callable[[np.ndarray], np.ndarray]:
    """A point clamp into where the sponge centre may go on the table or plate.

    The region is :func:`~tamp_wipe.motion.footprint.surface_bounds`.
    """
    kind, a, b = surface_bounds(scene, surface)
    if kind == "rectangle":
        hi = np.asarray(b)
        return lambda xy: clip_to_rectangle(xy, a, hi)
    return lambda xy: clip_to_disk(xy, a, float(b))


CONTACT_PLANS: ScratchKey[dict[int, ContactPlan]] = ScratchKey("contact plans")
"""The plan's contact plans by the index of their segment's first action, in the scratch store."""


def plan_contact(context: RefineContext, segment: ContactSegment) -> ContactPlan:
    """The (cached) contact plan of a segment of the plan being refined.

    Every dirt first takes the footprint reach test (the arm's reach map at the surface's
    height, then exact IK where the best stroke passes nearest the dirt); the strokes are then
    planned with the dirt strokes inside the reach, every sample of every stroke checked
    for reach (:func:`~tamp_wipe.operators.reach.within_reach`), cleared of plates again,
    and the share of each dirt they wipe clean kept in ``covered``.

    Raises:
        IKFailed: No flat pose of the footprint covers any of a dirt (``info["dirt"]``
            names it).
        ForceWindowEmpty, WipePathFailed: From :func:`build_contact_plan`.
    """
    plans = context.memo(CONTACT_PLANS, dict)
    if segment.descend_index in plans:
        return plans[segment.descend_index]
    scene = context.scene
    dirt = tuple(next(d for d in scene.dirt if d.name == n) for n in segment.dirt)
    z = scene.surface_top_z_m(segment.surface)
    trust = len(dirt) >= TRUST_MAP_MIN_DIRT
    in_reach = tuple(check_reach(context, d, z, trust_map=trust).share for d in dirt)
    settings = context.settings
    with context.timed("wipe_path"):
        plan = build_contact_plan(
            scene,
            segment.surface,
            dirt,
            formulation=settings.formulation,
            config=settings.wipe_path,
            start_heading_rad=HEADING_RAD,
            seed=settings.seed,
            reach=reach_map_of(context, z),
        )
    # Pulling vertices into reach can move the sponge near a plate: check clearance again.
    reachable = within_reach(context, plan.strokes, plan.surface_z_m, dirt)
    strokes = tuple(clear_of_obstacles(list(reachable), scene, segment.surface)) or plan.strokes[:1]
    if segment.surface != TABLE:  # strokes pulled into reach may run farther off the plate's centre
        lower = plate_window(scene, segment.surface, strokes)
        if lower.setpoint_n < plan.window.setpoint_n:
            plan = plan._replace(window=lower)
    model, force_n = scene.dirt_model, plan.window.setpoint_n
    needed = [model.slide_to_clear_m(d.stubbornness, force_n, scene.sponge) for d in dirt]
    covered = covered_shares(dirt, strokes, scene.sponge, strokes[0].heading_rad, needed)
    plan = plan._replace(strokes=strokes, covered=covered, in_reach=in_reach)
    plans[segment.descend_index] = plan
    return plan


def reach_map_of(context: RefineContext, z_m: float) -> ReachMap:
    """The reach map of the context's arm (its IK solver's robot) at height ``z_m``."""
    return reach_map(z_m, context.ik.robot)


def check_reach(
    context: RefineContext, dirt: DirtPatch, surface_z_m: float, trust_map: bool = False
) -> PatchReach:
    """The footprint reach test of one dirt, confirmed by exact IK where its stroke passes nearest it.

    With ``trust_map`` (a segment of at least
    :data:`~tamp_wipe.operators.reach.TRUST_MAP_MIN_DIRT` dirt) the reach map's word is taken
    without the IK: the strokes' samples nearest the reach's edge get exact IK in
    :func:`~tamp_wipe.operators.reach.within_reach`.

    Raises:
        IKFailed: No stroke inside the reach touches the dirt, or the IK finds no pose at
            that point (``info["dirt"]`` names the dirt).
    """
    at = f"({dirt.x_m:.3f}, {dirt.y_m:.3f})"
    pr = patch_reach(context.scene, dirt, context.ik.robot)
    if pr.line is None:
        raise IKFailed(
            f"{dirt.name} at {at} is out of reach: no flat pose of the sponge's footprint covers any of it",
            info={"dirt": dirt.name, "target_position_m": [dirt.x_m, dirt.y_m, surface_z_m],
                  "covered_pct": 0.0},
        )
    foot = pr.line.foot_xy  # the stroke's point nearest the dirt: nearest the reach's limit
    if trust_map:
        return pr
    try:
        sponge_ik(context, np.array([foot[0], foot[1], surface_z_m]), pr.line.heading_rad)
    except IKFailed as exc:
        raise IKFailed(
            f"{dirt.name} at {at} is out of reach: {exc}", info={**exc.info, "dirt": dirt.name}
        ) from None
    return pr
