"""The execute() side of the contact operators (helper G's; the candidates() tests are beside)."""

import math

import numpy as np
import pytest

from tamp_wipe.control import HybridController
from tamp_wipe.core.operators import Refinement
from tamp_wipe.core.scene import Scene
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion import sponge_down_rotation
from tamp_wipe.operators.ascend import Ascend, AscendGrounding
from tamp_wipe.operators.descend import Descend, DescendGrounding
from tamp_wipe.robots import default_robot
from tamp_wipe.skills import move_to
from tamp_wipe.skills.headings import heading_of

Q_NOMINAL = default_robot().nominal_q

sim = pytest.importorskip("tamp_wipe.sim.world")


def test_ascend_lifts_at_the_heading_the_sponge_has_not_the_planned_one():
    """A lift planned 15 deg off the sponge's heading does not turn it on the way up (it settles)."""
    scene = Scene()
    top = scene.table.top_z_m
    with sim.World(scene, q0=Q_NOMINAL) as world:
        runtime = Runtime(world, HybridController(q_nominal=Q_NOMINAL))
        move_to(world, runtime.controller, [0.6, 0.0, top + 0.02], sponge_down_rotation(math.pi))
        down = DescendGrounding("table", top, 10.0, sponge_down_rotation(math.pi))
        assert Descend().execute(Refinement(("descend", "table"), down), runtime).ok
        h0 = heading_of(world.robot_state().tip_rotation)
        up = AscendGrounding(0.08, sponge_down_rotation(math.pi + math.radians(15.0)))
        out = Ascend().execute(Refinement(("ascend", "table"), up), runtime)
        st = world.robot_state()
    assert out.ok
    assert abs(math.degrees(math.remainder(heading_of(st.tip_rotation) - h0, 2 * math.pi))) < 1.0
    assert st.tip_position_m[2] == pytest.approx(top + 0.08, abs=3e-3)
    assert runtime.surface is None and runtime.setpoint_n is None
    assert np.isfinite(runtime.metrics[-1].max_10ms_n)
