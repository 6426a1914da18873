import math

import numpy as np
import pytest

from tamp_wipe.core.state import RobotState
from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.robots import default_robot
from tamp_wipe.skills.headings import (
    ROLL_ALLOWANCE_RAD,
    clear_to_turn,
    heading_of,
    nearest_equal_heading,
    reachable_heading,
    roll_after_turn,
)

Q_NOMINAL = default_robot().nominal_q


def test_nearest_equal_heading_is_within_a_quarter_turn():
    """Of h + k pi, the one nearest the current heading is taken."""
    for h, cur in [(0.1, 3.0), (-2.9, 0.2), (1.0, 1.2), (4.0, -4.0)]:
        out = nearest_equal_heading(h, cur)
        assert abs(out - cur) <= math.pi / 2 + 1e-12
        assert math.isclose(math.remainder(out - h, math.pi), 0.0, abs_tol=1e-12)


def _state(roll_rad: float) -> RobotState:
    chain = robot_chain()
    q = np.array(Q_NOMINAL)
    q[6] = roll_rad
    pose = chain.fk(q)
    z = np.zeros(7)
    return RobotState(q, z, np.eye(7), z, chain.jacobian(q), pose[:3, 3], pose[:3, :3], np.zeros(6))


def test_the_roll_joint_turns_against_the_heading_of_the_flat_sponge():
    """The roll axis points down: turning the sponge by +a about the vertical turns the roll joint by -a."""
    assert roll_after_turn(_state(0.3), 0.5) == pytest.approx(0.3 - 0.5, abs=1e-6)


@pytest.mark.parametrize("turn_deg", [40.0, -40.0])
def test_a_turn_toward_the_roll_stop_goes_the_other_way_round(turn_deg):
    """Roll joint at -150 deg: either way the planned 40 deg turn goes, the roll ends clear of its stop."""
    st = _state(math.radians(-150.0))
    h0 = heading_of(st.tip_rotation)
    h = reachable_heading(st, h0 + math.radians(turn_deg))
    assert math.isclose(math.remainder(h - h0 - math.radians(turn_deg), math.pi), 0.0, abs_tol=1e-9)
    assert abs(roll_after_turn(st, h - h0)) <= math.radians(175.0) - ROLL_ALLOWANCE_RAD


def test_a_turn_clear_of_the_stops_takes_the_nearer_heading():
    """With the roll joint mid-range the planned heading's nearest equal one is kept."""
    st = _state(0.0)
    h0 = heading_of(st.tip_rotation)
    assert reachable_heading(st, h0 + 0.5 + math.pi) == pytest.approx(h0 + 0.5)


def test_no_longer_turn_where_a_corner_could_sweep_into_a_plate():
    """The corners' circle (half diagonal) must miss every other plate's rim by the clearance."""
    plate = [(0.5, 0.2, 0.1)]
    assert not clear_to_turn(np.array([[0.5, 0.05]]), 0.0515, plate)
    assert clear_to_turn(np.array([[0.5, -0.02]]), 0.0515, plate)
    st = _state(math.radians(-150.0))
    h0 = heading_of(st.tip_rotation)
    assert reachable_heading(st, h0 + math.radians(40.0), allow_flip=False) == pytest.approx(
        h0 + math.radians(40.0)
    )
