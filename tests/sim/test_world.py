"""The World facade: dirt reports, construction checks, step hooks."""

import numpy as np
import pytest
from sim_drive import DOWN, push_torque

from tamp_wipe.core import Scene
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.sim import World


def test_reports_cover_every_patch(world):
    """dirt_removed_pct lists every patch, 0 % before any wiping; total is 0 %."""
    assert world.dirt_removed_pct() == {"d1": 0.0, "d2": 0.0}
    assert world.total_dirt_removed_pct() == 0.0
    assert world.dirt_clean() == {"d1": False, "d2": False}


def test_world_rejects_bad_construction_arguments():
    """A zero time step or a malformed q0 raise InvalidArgument."""
    with pytest.raises(InvalidArgument):
        World(Scene(), timestep_s=0.0)
    with pytest.raises(InvalidArgument):
        World(Scene(), q0=np.zeros(3))


def test_down_orientation_of_the_test_driver():
    """The tests' DOWN orientation points the tool z axis at the table."""
    assert np.allclose(DOWN @ np.array([0, 0, 1.0]), [0, 0, -1.0])
    assert callable(push_torque)


def test_step_hooks_run_after_every_step_until_removed(world):
    """A hook sees each step's world time; removed, it is no longer called."""
    seen = []

    def hook(w):
        seen.append(w.time_s)

    world.add_step_hook(hook)
    for _ in range(3):
        world.step(world.robot_state().bias)
    world.remove_step_hook(hook)
    world.step(world.robot_state().bias)
    assert seen == pytest.approx([0.001, 0.002, 0.003])


def test_step_hooks_reject_duplicates_and_unknown_hooks(world):
    """Adding a hook twice, a non-callable, or removing an unknown hook raise InvalidArgument."""

    def hook(w):
        pass

    world.add_step_hook(hook)
    with pytest.raises(InvalidArgument):
        world.add_step_hook(hook)
    with pytest.raises(InvalidArgument):
        world.add_step_hook(3)
    world.remove_step_hook(hook)
    with pytest.raises(InvalidArgument):
        world.remove_step_hook(hook)
