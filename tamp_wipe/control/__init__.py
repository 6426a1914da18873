"""Torque-level control of the arm (pure numpy on state arrays).

The state it reads is :class:`tamp_wipe.core.state.RobotState`.
"""

from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.control.hybrid import (
    HybridController,
    damped_inverse_spd,
    nullspace_torque,
    operational_space_inertia,
)
from tamp_wipe.control.so3 import orientation_error, so3_exp, so3_log, tilt_deg
from tamp_wipe.control.target import CartesianTarget, JointTarget

__all__ = [
    "CartesianTarget",
    "ControllerGains",
    "HybridController",
    "JointTarget",
    "damped_inverse_spd",
    "nullspace_torque",
    "operational_space_inertia",
    "orientation_error",
    "so3_exp",
    "so3_log",
    "tilt_deg",
]
