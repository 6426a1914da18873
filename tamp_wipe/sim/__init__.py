"""Simulation: the pybullet wiping world, dirt maps with Preston removal, cameras, recording.

The only package that imports pybullet. :mod:`tamp_wipe.sim.dirt_map`,
:mod:`tamp_wipe.sim.appearance`, :mod:`tamp_wipe.sim.camera` and :mod:`tamp_wipe.sim.layout`
are pybullet-free; importing :class:`World` (lazily, on first use) loads pybullet.
:class:`Recorder` (also lazy) writes a run to a GIF or MP4 through a World step hook. The
types a world returns (``SpongeContact``, ``RinseEvent``, ``CameraImage``) live in
:mod:`tamp_wipe.core.state`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tamp_wipe.sim.appearance import Appearance
from tamp_wipe.sim.camera import (
    PerspectiveView,
    TopCamera,
    perspective_camera,
    project_points,
    top_camera,
)
from tamp_wipe.sim.dirt_map import DirtMap, build_dirt_maps, total_removed_pct
from tamp_wipe.sim.layout import friction_coefficients

if TYPE_CHECKING:
    from tamp_wipe.sim.recorder import Recorder
    from tamp_wipe.sim.world import World

__all__ = [
    "Appearance",
    "DirtMap",
    "PerspectiveView",
    "Recorder",
    "TopCamera",
    "World",
    "build_dirt_maps",
    "friction_coefficients",
    "perspective_camera",
    "project_points",
    "top_camera",
    "total_removed_pct",
]


def __getattr__(name: str) -> Any:
    """Import the pybullet world (or the recorder) on first use of its names."""
    if name == "World":
        from tamp_wipe.sim.world import World

        return World
    if name == "Recorder":
        from tamp_wipe.sim.recorder import Recorder

        return Recorder
    raise AttributeError(f"module 'tamp_wipe.sim' has no attribute {name!r}")
