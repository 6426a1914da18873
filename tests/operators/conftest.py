"""A refinement context over the wipe operators, without a motion planner (Cartesian moves)."""

import numpy as np
import pytest

from tamp_wipe.core import DirtPatch, Scene
from tamp_wipe.core.registry import load_operators
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.robots import default_robot

Q_NOMINAL = default_robot().nominal_q


ONE_WIPE = (("approach", "home", "table"), ("descend", "table"), ("wipe", "d1", "table"), ("ascend", "table"))
"""The plan of one table dirt."""


@pytest.fixture
def make_context():
    """``make_context(scene, actions)``: a context at the nominal configuration."""

    def make(scene: Scene | None = None, actions=ONE_WIPE) -> RefineContext:
        scene = scene or Scene(dirt=(DirtPatch("d1", "table", 0.6, 0.1, 0.02),))
        return RefineContext(scene, actions, np.asarray(Q_NOMINAL, dtype=float), load_operators())

    return make
