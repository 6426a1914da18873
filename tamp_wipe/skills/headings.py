"""Which of the sponge's two equal headings to turn to: the one that keeps the wrist off its stops.

The sponge is a box: turned by half a turn about its bottom normal, it covers the same
footprint. A stroke planned at heading ``h`` can therefore be wiped at ``h`` or ``h + pi``.
The wrist's roll joint (the chain's last; the iiwa's J7, +-175 deg) turns with the heading, and the arm's own
motion along a stroke turns it further (up to 35 deg seen over a 28 cm stroke toward the
base, more than IK or a kinematic roll-out of the path predicted: the controller's
null-space motion differs); the nearer of the two headings can drive it into its stop (the
sponge then lags its heading, the stop kicks the tool, and the lift that follows cannot
settle). :func:`reachable_heading` takes the nearer heading unless the turn alone would
leave the roll joint within :data:`ROLL_ALLOWANCE_RAD` of a stop, and then the other one.
"""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.core.state import RobotState
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.robots import RobotDescription, default_robot

ROLL_ALLOWANCE_RAD = math.radians(45.0)
"""How far from its stops the roll joint must stay after a turn, for the arm's own motion [rad]."""



def heading_of(rotation: np.ndarray) -> float:
    """Heading of the tool x axis in the world xy plane [rad]."""
    return math.atan2(float(rotation[1, 0]), float(rotation[0, 0]))


def nearest_equal_heading(heading_rad: float, current_rad: float) -> float:
    """``heading_rad`` plus the multiple of pi nearest to ``current_rad`` [rad]."""
    return heading_rad + math.pi * round((current_rad - heading_rad) / math.pi)


def roll_limit_rad(robot: RobotDescription) -> float:
    """The roll joint's (the chain's last) limit, the nearer stop from zero [rad]."""
    return float(min(-robot.lower_rad[-1], robot.upper_rad[-1]))


def roll_after_turn(state: RobotState, turn_rad: float) -> float:
    """The roll joint (the chain's last) after the tool turns by ``turn_rad`` about the vertical [rad].

    The roll joint's axis is the tool's z axis, vertical for the sponge held flat: it turns
    by ``turn_rad`` over the Jacobian's yaw-per-roll entry (+-1), the rest of the arm still.
    """
    yaw_per_roll = float(state.jacobian[5, -1])
    if abs(yaw_per_roll) < 0.5:  # the roll axis far from vertical: not a sponge-down pose
        return float(state.q[-1])
    return float(state.q[-1]) + turn_rad / yaw_per_roll


def reachable_heading(
    state: RobotState,
    heading_rad: float,
    *,
    allowance_rad: float = ROLL_ALLOWANCE_RAD,
    limit_rad: float | None = None,
    allow_flip: bool = True,
) -> float:
    """The heading to turn to, ``h`` or ``h + pi``, from the arm's state now.

    The equal heading nearest to the sponge's heading now (a turn of at most 90 deg), unless
    that turn leaves the roll joint within ``allowance_rad`` of a stop and the turn the other
    way round (to the other heading) leaves it nearer the middle of its range.

    Args:
        state: The arm now (sponge held flat).
        heading_rad: The planned heading [rad].
        allowance_rad: Clearance from the roll joint's stops kept for the arm's motion [rad].
        limit_rad: The roll joint's (symmetric) limit [rad]; default :func:`roll_limit_rad`
            of the default robot.
        allow_flip: Whether the longer turn may be taken (false where the sponge's corners
            could sweep into something while it turns further than planned).

    Returns:
        The heading [rad], reached from the heading now by the geodesic turn.
    """
    if limit_rad is None:
        limit_rad = roll_limit_rad(default_robot())
    current = heading_of(state.tip_rotation)
    near = nearest_equal_heading(heading_rad, current)
    roll_near = roll_after_turn(state, near - current)
    if not allow_flip or abs(roll_near) <= limit_rad - allowance_rad:
        return near
    far = current + math.remainder(near + math.pi - current, 2.0 * math.pi)
    return far if abs(roll_after_turn(state, far - current)) < abs(roll_near) else near


def clear_to_turn(
    path_xy: np.ndarray, half_diagonal_m: float, obstacles: list[tuple[float, float, float]],
    clearance_m: float = 0.005,
) -> bool:
    """Whether the sponge can turn freely anywhere along a path: its corners' circle misses the obstacles.

    Args:
        path_xy: Sponge centres (M, 2) [m] (a polyline; its vertices are checked).
        half_diagonal_m: Half the sponge's footprint diagonal [m].
        obstacles: Discs (x, y, radius) [m] the footprint must not reach.
        clearance_m: Extra gap [m].
    """
    pts = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    for x, y, r in obstacles:
        if np.min(np.hypot(pts[:, 0] - x, pts[:, 1] - y)) < r + half_diagonal_m + clearance_m:
            return False
    return True


def move_rotation(
    world: WorldInterface,
    path_xy: np.ndarray,
    planned_rad: float,
    *,
    pressed_on: str | None = None,
    limit_rad: float | None = None,
) -> np.ndarray:
    """The sponge-down orientation to give a move along ``path_xy`` planned at ``planned_rad``.

    :func:`reachable_heading` from the arm's state now; while pressed on a surface the longer
    turn is allowed only where the sponge's corners cannot sweep into a plate other than the
    one pressed on (:func:`clear_to_turn`; the planner checked the footprint at the planned
    headings only).

    Args:
        world: The world (the arm's state, the plates and the sponge).
        path_xy: The move's sponge centres (M, 2) or its end (2,) [m].
        planned_rad: The planned heading [rad].
        pressed_on: The surface pressed on during the move (None: in the air).
        limit_rad: The roll joint's limit (:func:`reachable_heading`) [rad].

    Returns:
        The rotation (3, 3).
    """
    st = world.robot_state()
    allow = True
    if pressed_on is not None:
        xy = np.asarray(path_xy, dtype=float).reshape(-1, 2)
        sx, sy = world.scene.sponge.size_m[0], world.scene.sponge.size_m[1]
        where = world.plate_positions()
        others = [(float(where[p.name][0]), float(where[p.name][1]), p.radius_m)
                  for p in world.scene.plates if p.name != pressed_on and p.name in where]
        allow = clear_to_turn(np.vstack((st.tip_position_m[:2], xy)), 0.5 * math.hypot(sx, sy), others)
    return sponge_down_rotation(reachable_heading(st, planned_rad, limit_rad=limit_rad, allow_flip=allow))
