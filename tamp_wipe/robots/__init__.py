"""Robots as data: descriptions (URDF, links, postures, limits, gains) registered as plugins.

``get_robot("iiwa14")`` is the default arm's :class:`RobotDescription`; other robots are
entry points of ``tamp_wipe.robots`` (ARCHITECTURE.md, "A robot").
"""

from tamp_wipe.robots.config import RobotConfig
from tamp_wipe.robots.description import Robot, RobotDescription
from tamp_wipe.robots.registry import (
    DEFAULT_ROBOT,
    check_robot_name,
    default_robot,
    get_robot,
    load_robots,
    robot_names,
)

__all__ = [
    "DEFAULT_ROBOT",
    "Robot",
    "RobotConfig",
    "RobotDescription",
    "check_robot_name",
    "default_robot",
    "get_robot",
    "load_robots",
    "robot_names",
]
