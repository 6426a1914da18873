"""Tool orientations of the skills: the sponge held flat, and the geodesic turn between two."""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.control.so3 import hat, so3_log
from tamp_wipe.skills._vec import Z_UP, ZERO3, norm3
from tamp_wipe.skills.profiles import min_jerk, min_jerk_duration_s


def flat_rotation(rotation: np.ndarray, normal: np.ndarray = Z_UP) -> np.ndarray:
    """The orientation with the sponge bottom flat on a surface, keeping the current heading.

    Args:
        rotation: Current tool orientation (3, 3).
        normal: Outward unit surface normal (3,).

    Returns:
        Rotation (3, 3) with z = -normal and x = the current x axis projected on the plane.
    """
    z = -np.asarray(normal, dtype=float)
    x = rotation[:, 0] - float(rotation[:, 0] @ z) * z
    nx = float(np.linalg.norm(x))
    if nx < 1e-6:  # x along the normal: use y to define the heading instead
        y = rotation[:, 1] - float(rotation[:, 1] @ z) * z
        y /= np.linalg.norm(y)
        x = np.cross(y, z)
    else:
        x /= nx
    return np.column_stack((x, np.cross(z, x), z))


class Turn:
    """The rotation from r0 to r1 along the geodesic of SO(3): R(s) = exp(s w) r0, s in [0, 1].

    Follow it on a path parameter s of another motion (:meth:`rotation`,
    :meth:`angular_velocity`), or on its own minimum-jerk clock at a bounded angular speed
    (:meth:`at`).

    Attributes:
        r0: Start orientation (3, 3).
        r1: End orientation (3, 3).
        rotvec: Rotation vector w of r1 r0^T (axis times angle) (3,) [rad].
        angle_rad: Angle turned, |w| [rad].
        axis: Unit rotation axis (3,) (zero for a turn of at most 1e-9 rad).
        duration_s: Length of the turn on its own clock [s] (0 for a turn of at most 1e-6
            rad or an unbounded angular speed).
    """

    def __init__(
        self, r0: np.ndarray, r1: np.ndarray, max_angular_speed_radps: float = math.inf
    ) -> None:
        """Prepare the turn.

        Args:
            r0: Start orientation (3, 3).
            r1: End orientation (3, 3).
            max_angular_speed_radps: Peak angular speed on the turn's own clock [rad/s] (> 0).
        """
        w = so3_log(r1 @ r0.T)
        self.r0, self.r1, self.rotvec = r0, r1, w
        self.angle_rad = angle = norm3(w)
        if angle > 1e-6:
            self.duration_s = min_jerk_duration_s(angle, max_angular_speed_radps)
        else:
            self.duration_s = 0.0
        # exp(s w) r0 = r0 + sin(s angle) K r0 + (1 - cos(s angle)) K^2 r0, K = hat(w / angle).
        if angle > 1e-9:
            self.axis = w / angle
            k = hat(self.axis)
        else:
            self.axis, k = np.zeros(3), np.zeros((3, 3))
        self._k_r0, self._k2_r0 = k @ r0, k @ (k @ r0)

    def rotation(self, s: float) -> np.ndarray:
        """The orientation at the fraction ``s`` of the turn (3, 3)."""
        a = s * self.angle_rad
        return self.r0 + math.sin(a) * self._k_r0 + (1.0 - math.cos(a)) * self._k2_r0

    def angular_velocity(self, ds_dt: float) -> np.ndarray:
        """The angular velocity when the fraction moves at ``ds_dt`` [1/s] (3,) [rad/s]."""
        return ds_dt * self.rotvec

    def at(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(rotation, angular velocity [rad/s]) at time ``t_s`` [s] after the start, own clock."""
        if t_s >= self.duration_s:
            return self.r1, ZERO3
        s, ds, _ = min_jerk(t_s / self.duration_s)
        return self.rotation(s), (ds * self.angle_rad / self.duration_s) * self.axis
