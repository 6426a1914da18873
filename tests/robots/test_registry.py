"""The robot registry: installed robots by name, the default, unknown names, bad entry points."""

from importlib.metadata import EntryPoint

import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.registry import PluginLoadError
from tamp_wipe.robots import DEFAULT_ROBOT, RobotConfig, default_robot, get_robot, load_robots, robot_names


def test_the_registry_lists_the_iiwa_as_default():
    """iiwa14 is installed, is the default, and describes itself under its name."""
    assert "iiwa14" in robot_names() and DEFAULT_ROBOT == "iiwa14"
    assert default_robot().name == "iiwa14" and get_robot("iiwa14") is default_robot()


def test_an_unknown_robot_lists_the_installed_ones():
    """get_robot and RobotConfig refuse an unknown name with the installed names in the message."""
    for make in (get_robot, lambda n: RobotConfig(name=n)):
        with pytest.raises(InvalidArgument, match=r"unknown robot 'ur5' \(installed: .*iiwa14"):
            make("ur5")


def test_an_entry_point_whose_key_is_not_its_name_is_refused():
    """A robot registered under another name than its own is a load error naming the entry point."""
    ep = EntryPoint("kuka", "tamp_wipe.robots.iiwa14:Iiwa14", "tamp_wipe.robots")
    with pytest.raises(PluginLoadError, match="'kuka'.*named 'iiwa14'"):
        load_robots([ep])


def test_an_entry_point_that_is_no_robot_is_refused():
    """An entry point naming a class that is not a Robot is a load error."""
    ep = EntryPoint("iiwa14", "tamp_wipe.robots.description:RobotDescription", "tamp_wipe.robots")
    with pytest.raises(PluginLoadError, match="is not a Robot class"):
        load_robots([ep])
