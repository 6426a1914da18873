"""The contact plan of one segment: the wipe path on a surface, made executable.

The wipe-path optimiser chooses the path through the segment's dirt; this module turns it
into strokes the sponge can execute: a straight stroke along the sponge's long axis through
each dirt the path reaches (the formulation's own ``reached`` check; see
:mod:`tamp_wipe.operators.strokes`), the rest of the path as it is, kept on the surface, with
lifted transits where a table path would run over a plate. Dirt a formulation misses stays
missed. :func:`plan_contact` makes (once per plan and segment) the plan the operators of a
segment share, with every dirt checked for reach and the strokes pulled into reach.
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
from tamp_wipe.operators.geometry import HEADING_RAD, sponge_ik
from tamp_wipe.operators.reach import within_reach
from tamp_wipe.operators.segments import ContactSegment
from tamp_wipe.operators.strokes import (
    Disk,
    LineSpan,
    Stroke,
    clip_to_disk,
    clip_to_rectangle,
    dirt_strokes,
    disk_span,
    lift_where_blocked,
    map_points,
    rectangle_span,
    strokes_from_path,
    tangential_heading,
)
from tamp_wipe.wipepath import WipePath, WipePathConfig, plan_wipe_path

PLATE_RIM_MARGIN_M = 0.015
"""The sponge centre stays this far inside a plate's rim [m]."""

TABLE_EDGE_MARGIN_M = 0.015
"""The sponge centre stays this far inside the table's edge (most of the footprint on it) [m]."""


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
    """

    surface: str
    dirt: tuple[DirtPatch, ...]
    surface_z_m: float
    window: ForceWindow
    wipe_path: WipePath
    strokes: tuple[Stroke, ...]
    plan_time_s: float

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
    passes = scene.dirt_model.passes_needed
    clamp, span = _surface_clamp(scene, surface)
    if formulation == "coverage":
        strokes = strokes_from_path(path.waypoints, path.contact, coverage_heading)
    else:
        strokes = dirt_strokes(
            path.waypoints,
            dirt,
            scene.sponge,
            start_heading_rad=start_heading_rad,
            obstacles=obstacles,
            span=span,
            reached=np.asarray(path.reached),
            passes=np.array([passes(d.stubbornness, window.setpoint_n, scene.sponge) for d in dirt]),
        )
    strokes = clear_of_obstacles(map_points(strokes, clamp), scene, surface)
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


def surface_obstacles(scene: Scene, surface: str) -> list[Disk]:
    """What the sponge footprint keeps clear of on a surface: the plates, on the table."""
    return [(np.array([p.x_m, p.y_m]), p.radius_m) for p in scene.plates] if surface == TABLE else []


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


def _surface_clamp(scene: Scene, surface: str) -> tuple[Callable[[np.ndarray], np.ndarray], LineSpan]:
    """Where the sponge centre may go on the table or plate (inside its margin).

    Returns:
        (a point clamp into that region, its :data:`~tamp_wipe.operators.strokes.LineSpan`).
    """
    if surface == TABLE:
        t = scene.table
        half = np.array(t.size_m[:2]) / 2 - TABLE_EDGE_MARGIN_M
        c = np.array(t.center_m[:2])
        return (lambda xy: clip_to_rectangle(xy, c - half, c + half)), rectangle_span(c - half, c + half)
    p = scene.plate(surface)
    centre, r = np.array([p.x_m, p.y_m]), p.radius_m - PLATE_RIM_MARGIN_M
    return (lambda xy: clip_to_disk(xy, centre, r)), disk_span(centre, r)


CONTACT_PLANS: ScratchKey[dict[int, ContactPlan]] = ScratchKey("contact plans")
"""The plan's contact plans by the index of their segment's first action, in the scratch store."""


def plan_contact(context: RefineContext, segment: ContactSegment) -> ContactPlan:
    """The (cached) contact plan of a segment of the plan being refined.

    Every dirt is first checked for reach (IK from the context's configuration, sponge flat
    at the dirt's tangential heading); the strokes are then pulled into reach
    (:func:`~tamp_wipe.operators.reach.within_reach`) and cleared of plates again.

    Raises:
        IKFailed: A dirt centre cannot be reached with the sponge flat on the surface
            (``info["dirt"]`` names it).
        ForceWindowEmpty, WipePathFailed: From :func:`build_contact_plan`.
    """
    plans = context.memo(CONTACT_PLANS, dict)
    if segment.descend_index in plans:
        return plans[segment.descend_index]
    scene = context.scene
    dirt = tuple(next(d for d in scene.dirt if d.name == n) for n in segment.dirt)
    z = scene.surface_top_z_m(segment.surface)
    for d in dirt:
        try:
            heading = tangential_heading(d.x_m, d.y_m, HEADING_RAD)
            sponge_ik(context, np.array([d.x_m, d.y_m, z]), heading)
        except IKFailed as exc:
            raise IKFailed(
                f"{d.name} at ({d.x_m:.3f}, {d.y_m:.3f}) is out of reach: {exc}",
                info={**exc.info, "dirt": d.name},
            ) from None
    settings = context.settings
    with context.timed("wipe_path"):
        plan = build_contact_plan(
            scene,
            segment.surface,
            dirt,
            formulation=settings.formulation,
            config=settings.wipe_config,
            start_heading_rad=HEADING_RAD,
            seed=settings.seed,
        )
    # Pulling vertices into reach can move the sponge near a plate: check clearance again.
    reachable = within_reach(context, plan.strokes, plan.surface_z_m, dirt)
    strokes = clear_of_obstacles(list(reachable), scene, segment.surface)
    plan = plan._replace(strokes=tuple(strokes) or plan.strokes[:1])
    plans[segment.descend_index] = plan
    return plan
