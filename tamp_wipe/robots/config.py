"""Which robot a run uses: the ``[robot]`` table of a settings file, ``--robot NAME``."""

from __future__ import annotations

from dataclasses import dataclass

from tamp_wipe.robots.description import RobotDescription
from tamp_wipe.robots.registry import DEFAULT_ROBOT, check_robot_name, get_robot


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """The robot of a run.

    Attributes:
        name: An installed robot (entry point of ``tamp_wipe.robots``; default ``iiwa14``).
    """

    name: str = DEFAULT_ROBOT

    def __post_init__(self) -> None:
        """Check that the robot is installed (the message lists the installed ones)."""
        if not isinstance(self.name, str):
            raise TypeError(f"robot.name must be a string, got {self.name!r}")
        check_robot_name(self.name)

    @property
    def description(self) -> RobotDescription:
        """The robot's description."""
        return get_robot(self.name)
