"""``iiwa14``: the KUKA LBR iiwa 14 R820 of ``pybullet_data`` with the welded sponge (default)."""

from __future__ import annotations

import numpy as np

from tamp_wipe import ASSETS_DIR
from tamp_wipe.robots.description import Robot, RobotDescription

# NOMINAL_Q was made with tamp_wipe.motion.ik: solve(position (0.6, 0.0, 0.30) m, rotation
# sponge_down_rotation(pi), q_init = q_nom = (0, 0.6, 0, -1.5, 0, 1.0, 0) (a hand-picked
# elbow-up posture), pos_tol 1e-6 m, rot_tol 0.001 deg), rounded to 6 decimals. The sponge
# tip is then 0.155 m above the middle of the table's near half (table top z = 0.145 m),
# bottom face down, sponge x axis along -x (toward the robot), with every joint at least
# 0.63 rad inside its limits. tests/motion/test_ik.py checks that FK(nominal_q) is there.
NOMINAL_Q = (0.0, 0.664546, 0.0, -1.456388, 0.0, 1.020642, 0.0)

NOMINAL_TIP_POSITION_M = (0.6, 0.0, 0.30)
"""Where FK(NOMINAL_Q) puts the sponge tip [m]."""

PARK_Q = (0.0, -0.35, 0.0, 1.9, 0.0, -1.0, 0.0)
"""Arm folded back over its base, out of the top camera's view [rad]."""

VELOCITY_LIMITS_RAD_S = tuple(np.deg2rad([85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0]))
"""Rated joint speeds (KUKA data sheet: 85, 85, 100, 75, 130, 135, 135 deg/s) [rad/s]."""

EFFORT_LIMITS_NM = (320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0)
"""Rated joint torques (KUKA data sheet) [N m]."""

ACCELERATION_LIMITS_RAD_S2 = (5.0, 5.0, 6.0, 6.0, 8.0, 10.0, 10.0)
"""Joint accelerations for trajectory timing [rad/s^2].

KUKA publishes no joint acceleration limits for the iiwa 14 and the URDF has none, so these
are our own conservative choice: about the speed a joint reaches in a quarter of a second
(0.25 s to full rated speed on axes 1-4, a bit quicker on the light wrist). At these values
the inertial torque of the stretched-out arm (proximal axes, roughly 3-5 kg m^2) stays at a
few tens of N m, far below the rated torques, which leaves the torque controller headroom
for gravity and tracking. Scale them in the timing config if needed.
"""


class Iiwa14(Robot):
    """KUKA LBR iiwa 14 R820, sponge 0.068 m beyond link 7's flange (``assets/iiwa_sponge.urdf``)."""

    name = "iiwa14"
    summary = "KUKA LBR iiwa 14 R820 with a welded sponge (pybullet_data's kuka_iiwa)"
    rank = 0

    def describe(self) -> RobotDescription:
        """The iiwa 14; speeds and torques from KUKA's data sheet, the URDF being wrong there."""
        return RobotDescription(
            name=self.name,
            urdf_path=ASSETS_DIR / "iiwa_sponge.urdf",
            tool_link="sponge_tip",
            sponge_link="sponge",
            nominal_q=np.array(NOMINAL_Q),
            park_q=np.array(PARK_Q),
            acceleration_limits_rad_s2=np.array(ACCELERATION_LIMITS_RAD_S2),
            velocity_limits_override_rad_s=np.array(VELOCITY_LIMITS_RAD_S),
            effort_limits_override_nm=np.array(EFFORT_LIMITS_NM),
            limit_notes=(
                "The URDF says 10 rad/s and 300 N m for every joint, which the real arm "
                "cannot do (speeds) or does differently (torques); speeds and torques are "
                "the LBR iiwa 14 R820 data sheet's."
            ),
        )
