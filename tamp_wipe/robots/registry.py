"""The robot plugins: entry-point group ``tamp_wipe.robots``, loaded by the one plugin loader.

:func:`get_robot` returns a robot's :class:`~tamp_wipe.robots.description.RobotDescription`,
built once per process (so identity comparisons and caches keyed on it hold); an unknown
name is an :class:`~tamp_wipe.core.errors.InvalidArgument` listing the installed robots.
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import cache
from importlib.metadata import EntryPoint

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.registry import PluginGroup, load_plugins, ranked
from tamp_wipe.robots.description import Robot, RobotDescription

GROUP = "tamp_wipe.robots"
"""Entry-point group of robot plugins."""

DEFAULT_ROBOT = "iiwa14"
"""The robot used when none is named."""

ROBOTS: PluginGroup[Robot] = PluginGroup(GROUP, Robot, "robot")
"""The robot plugins."""


def load_robots(eps: Iterable[EntryPoint] | None = None) -> dict[str, type[Robot]]:
    """Every installed robot class by name, in rank order.

    Args:
        eps: Entry points to load (default: the installed ``tamp_wipe.robots`` group).
    """
    return ranked(load_plugins(ROBOTS, eps))


def robot_names() -> tuple[str, ...]:
    """The installed robots' names, in rank order."""
    return tuple(_installed())


@cache
def _installed() -> dict[str, type[Robot]]:
    return load_robots()


def check_robot_name(name: str) -> str:
    """``name`` if a robot of that name is installed.

    Raises:
        InvalidArgument: It is not; the message lists the installed robots.
    """
    names = robot_names()
    if name not in names:
        raise InvalidArgument(f"unknown robot {name!r} (installed: {', '.join(names)})")
    return name


@cache
def get_robot(name: str = DEFAULT_ROBOT) -> RobotDescription:
    """The description of the installed robot ``name`` (built once per process).

    Raises:
        InvalidArgument: No robot of that name is installed (the message lists them).
    """
    check_robot_name(name)
    description = _installed()[name]().describe()
    if description.name != name:
        raise InvalidArgument(f"robot {name!r} describes itself as {description.name!r}")
    return description


def default_robot() -> RobotDescription:
    """The default robot's description (:data:`DEFAULT_ROBOT`)."""
    return get_robot(DEFAULT_ROBOT)
