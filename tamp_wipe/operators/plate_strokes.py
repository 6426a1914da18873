"""Strokes on a loose plate that neither drag nor twist it.

The sponge pulls a plate along its stroke with its sliding friction. Through the plate's
centre that pull only drags; along a line ``d`` from the centre (a stroke across the radius
near the rim) it also twists the plate, and the table holds the two together less than either
alone (:func:`~tamp_wipe.core.physics.plate_slip_force_n`): a stroke 69 mm off the centre
dragged a 0.5 kg plate 2.7 mm at the force that is safe through the centre. So a plate's
force window depends on where its strokes run, and where they run decides how far each pass
slides over the dirt (the plate's rim cuts a stroke short). :func:`plate_stroke_heading`
takes, for one patch, the heading that wipes it soonest at the force its line allows;
:func:`lever_arm_m` is the largest lever of a set of strokes, which sets the segment's window.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.errors import InvalidScene
from tamp_wipe.core.scene import DirtPatch, Scene
from tamp_wipe.motion.footprint import STROKE_MARGIN_M
from tamp_wipe.motion.sweep import Stroke, surface_span

HEADING_STEP_DEG = 15.0
"""Headings tried for a plate stroke, every this many degrees over a half turn [deg]."""

REVERSAL_M = 0.0125
"""Sliding distance one reversal costs in time (stop and restart at 0.05 m/s and 0.2 m/s^2:
v^2 / a) [m]; it weighs many short passes against fewer long ones."""


class PlateStroke(NamedTuple):
    """The stroke chosen for one patch on a plate.

    Attributes:
        heading_rad: Heading of the stroke (and of the sponge's long axis) [rad].
        setpoint_n: The force its line allows (the window's setpoint at its lever) [N].
        slide_m: The least any of the patch's cells slides per pass (the stroke cut at the
            plate's edge slides its outer cells less than the sponge's length) [m].
        lever_arm_m: Distance of its line from the plate's centre [m].
    """

    heading_rad: float
    setpoint_n: float
    slide_m: float
    lever_arm_m: float


def plate_stroke_heading(scene: Scene, dirt: DirtPatch, start_heading_rad: float) -> PlateStroke | None:
    """The stroke through ``dirt`` (on a plate) that wipes it soonest without moving the plate.

    Every heading :data:`HEADING_STEP_DEG` apart is tried, ``start_heading_rad`` first: its
    line through the patch's centre, cut where the sponge centre leaves the plate's top
    (:func:`~tamp_wipe.motion.sweep.surface_span`), gives the least slide per pass over
    the patch's cells; its lever about the plate's centre gives the force window
    (:meth:`~tamp_wipe.core.scene.Scene.force_window`); the passes that clear the patch's
    stubbornness at that setpoint (:meth:`~tamp_wipe.core.scene.DirtModel.passes_needed`)
    times the stroke's length (plus :data:`REVERSAL_M` a pass) is its cost. Ties keep the
    earlier heading.

    Args:
        scene: The scene.
        dirt: A patch on a plate.
        start_heading_rad: The heading tried first [rad].

    Returns:
        The cheapest stroke; None where no heading has a usable force window or a stroke
        that slides over every cell.
    """
    plate = scene.plate(dirt.surface)
    centre = np.array([plate.x_m, plate.y_m])
    c = np.array([dirt.x_m, dirt.y_m])
    span = surface_span(scene, dirt.surface)
    length, r = scene.sponge.size_m[0], dirt.radius_m
    reach = r + 0.5 * length + STROKE_MARGIN_M
    best: tuple[float, PlateStroke] | None = None
    for k in range(round(180.0 / HEADING_STEP_DEG)):
        h = start_heading_rad + math.radians(HEADING_STEP_DEG) * k
        u = np.array([math.cos(h), math.sin(h)])
        lo, hi = span(c, u)
        lo, hi = max(-reach, lo), min(reach, hi)
        # A cell s along the line is under the footprint while the centre is within L/2 of it.
        slide = min(min(hi, s + 0.5 * length) - max(lo, s - 0.5 * length) for s in (-r, r))
        if not slide > 1e-3:
            continue
        d = abs(float(u[0] * (c[1] - centre[1]) - u[1] * (c[0] - centre[0])))
        window = scene.force_window(dirt.surface, lever_arm_m=d)
        if window.setpoint_n < window.min_n:
            continue
        try:
            n = scene.dirt_model.passes_needed(
                dirt.stubbornness, window.setpoint_n, scene.sponge, slide_m=slide
            )
        except InvalidScene:
            continue
        cost = n * (hi - lo + REVERSAL_M)
        if best is None or cost < best[0] - 1e-9:
            best = (cost, PlateStroke(h, window.setpoint_n, slide, d))
    return None if best is None else best[1]


def lever_arm_m(strokes: tuple[Stroke, ...] | list[Stroke], centre_xy: np.ndarray) -> float:
    """The largest distance of a contact stroke's line from ``centre_xy`` (0 without any) [m]."""
    out = 0.0
    for s in strokes:
        if not s.contact or s.length_m < 1e-9:
            continue
        u = (s.end_xy - s.start_xy) / s.length_m
        w = np.asarray(s.start_xy) - centre_xy
        out = max(out, abs(float(u[0] * w[1] - u[1] * w[0])))
    return out
