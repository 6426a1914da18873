"""What a world reports: the arm's state, the sponge's contact, rinse events, camera frames.

Small read-only value types returned by a :class:`~tamp_wipe.core.world.WorldInterface`
(the pybullet world in :mod:`tamp_wipe.sim`, or another simulator or robot driver), read by
the controller, the skills, the operators and perception.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class RobotState(NamedTuple):
    """One sample of the arm, as the simulator (or a real robot driver) reports it.

    All vectors are in the world frame; the tool frame is the centre of the sponge's bottom
    face (``sponge_tip`` in ``assets/iiwa_sponge.urdf``).

    Attributes:
        q: Joint positions (n_dof,) [rad].
        dq: Joint velocities (n_dof,) [rad/s].
        mass_matrix: Joint-space inertia M(q) (n_dof, n_dof) [kg m^2].
        bias: Coriolis, centrifugal and gravity torques C(q, dq) dq + g(q) (n_dof,) [N m].
        jacobian: Tool-frame geometric Jacobian (6, n_dof), linear rows first [m/rad; 1].
        tip_position_m: Tool-frame origin (3,) [m].
        tip_rotation: Tool-frame orientation as a rotation matrix (3, 3).
        tip_twist: Tool-frame linear and angular velocity (6,) [m/s; rad/s].
    """

    q: np.ndarray
    dq: np.ndarray
    mass_matrix: np.ndarray
    bias: np.ndarray
    jacobian: np.ndarray
    tip_position_m: np.ndarray
    tip_rotation: np.ndarray
    tip_twist: np.ndarray


class SpongeContact(NamedTuple):
    """The sponge's contact with the surfaces during one step.

    Attributes:
        normal_force_n: Total normal force of the sponge on table and plates [N] (0 without
            contact).
        surface: ``"table"`` or the plate carrying most of the force; None without contact.
        slide_speed_mps: Sponge speed relative to that surface, tangential part, at the
            force-weighted contact point [m/s].
        point_m: Force-weighted mean contact point (3,) [m] (nan without contact).
    """

    normal_force_n: float
    surface: str | None
    slide_speed_mps: float
    point_m: np.ndarray


class RinseEvent(NamedTuple):
    """The sponge entering a basin's water.

    Attributes:
        time_s: World time of the step it entered [s].
        basin: The basin's name.
        load: Load it carried in and lost [thickness units x m^2].
    """

    time_s: float
    basin: str
    load: float


class CameraImage(NamedTuple):
    """One rendered camera frame.

    Attributes:
        rgb: Colour image (H, W, 3) uint8.
        depth_m: Metric depth along the optical axis (H, W) float [m].
        segmentation: pybullet body id per pixel, -1 for background (H, W) int. For tests and
            evaluation only; perception must not use it.
        view_matrix: World-to-camera matrix, 16 floats column-major (pybullet's order).
        projection_matrix: Camera-to-clip matrix, 16 floats column-major.
        width: W [px].
        height: H [px].
        near_m: Near clipping distance [m].
        far_m: Far clipping distance [m].
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    segmentation: np.ndarray
    view_matrix: tuple[float, ...]
    projection_matrix: tuple[float, ...]
    width: int
    height: int
    near_m: float
    far_m: float
