"""Shared fixtures for the motion tests: the default chain and a pybullet twin of it."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from tamp_wipe.motion.chain import KinematicChain, robot_chain
from tamp_wipe.robots import default_robot


@pytest.fixture(scope="session")
def chain() -> KinematicChain:
    return robot_chain()


@pytest.fixture(scope="module")
def bullet():
    """(client, body) of the same URDF in a DIRECT pybullet client."""
    cid = pb.connect(pb.DIRECT)
    body = pb.loadURDF(
        str(default_robot().urdf_path), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE,
        physicsClientId=cid,
    )
    yield cid, body
    pb.disconnect(cid)


@pytest.fixture(scope="session")
def random_configs(chain):
    """random_configs(n, seed): n configurations uniform within the joint limits."""

    def make(n: int, seed: int) -> np.ndarray:
        rng = np.random.default_rng(seed)
        return rng.uniform(chain.lower_rad, chain.upper_rad, size=(n, chain.n_dof))

    return make
