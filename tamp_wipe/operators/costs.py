"""The wipe domain's action costs, derived from geometry (nobody writes costs into problems).

Fast Downward takes integer costs only, so every cost is in millimetres of sponge travel:
``travel-cost`` of ``approach`` (:meth:`tamp_wipe.operators.approach.Approach.cost_facts`)
and ``wipe-cost`` of ``wipe`` (:meth:`tamp_wipe.operators.wipe.Wipe.cost_facts`).
"""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.core.scene import TABLE, Scene
from tamp_wipe.operators.geometry import HOVER_HEIGHT_M
from tamp_wipe.task.planner import HOME

HOME_XYZ_M = (0.35, 0.0, 0.55)
"""Where the sponge is, roughly, when the arm is parked [m]."""


def surface_anchor_xy(scene: Scene, surface: str) -> tuple[float, float]:
    """Where the arm goes first over ``surface``: the centroid of its dirt, else its centre [m]."""
    dirt = scene.dirt_on(surface)
    if dirt:
        xy = np.mean([(d.x_m, d.y_m) for d in dirt], axis=0)
        return float(xy[0]), float(xy[1])
    if surface == TABLE:
        return scene.table.center_m[0], scene.table.center_m[1]
    p = scene.plate(surface)
    return p.x_m, p.y_m


def location_xyz(scene: Scene, location: str) -> tuple[float, float, float]:
    """The hover point of a location (``home`` or a surface) [m]."""
    if location == HOME:
        return HOME_XYZ_M
    if location in {b.name for b in scene.basins}:
        b = scene.basin(location)
        return b.x_m, b.y_m, b.rim_z_m + HOVER_HEIGHT_M
    x, y = surface_anchor_xy(scene, location)
    return x, y, scene.surface_top_z_m(location) + HOVER_HEIGHT_M


def travel_cost_mm(scene: Scene, a: str, b: str) -> int:
    """Free-space travel between two locations: straight-line distance of hover points [mm]."""
    pa, pb = location_xyz(scene, a), location_xyz(scene, b)
    return max(1, round(1000.0 * math.dist(pa, pb)))


def wipe_cost_mm(scene: Scene, dirt: str) -> int:
    """Contact travel to wipe one dirt patch: its diameter plus one sponge length [mm]."""
    d = next(p for p in scene.dirt if p.name == dirt)
    return max(1, round(1000.0 * (2.0 * d.radius_m + scene.sponge.size_m[0])))


def travel_cost_facts(scene: Scene) -> list[str]:
    """``(= (travel-cost a b) mm)`` between every two locations: home, the surfaces, the basins."""
    locations = [HOME] + list(scene.surfaces) + [b.name for b in scene.basins]
    return [
        f"(= (travel-cost {a} {b}) {travel_cost_mm(scene, a, b)})"
        for a in locations
        for b in locations
        if a != b
    ]


def wipe_cost_facts(scene: Scene) -> list[str]:
    """``(= (wipe-cost d) mm)`` of every dirt patch."""
    return [f"(= (wipe-cost {d.name}) {wipe_cost_mm(scene, d.name)})" for d in scene.dirt]
