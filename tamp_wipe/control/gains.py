"""Gains of the hybrid force-position controller (one frozen config, passed explicitly)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any

from tamp_wipe.core.errors import InvalidArgument

if TYPE_CHECKING:
    from tamp_wipe.robots import RobotDescription

@dataclass(frozen=True, slots=True)
class ControllerGains:
    """Gains of :class:`tamp_wipe.control.hybrid.HybridController`.

    Motion axes follow a Cartesian impedance with inertia shaping: the tool behaves as a
    mass ``apparent_mass_kg`` (rotations: inertia ``apparent_inertia_kgm2``) on springs ``K``
    and dampers ``D``, i.e. the commanded task acceleration is ``(K e + D (v_des - v)) / m``,
    turned into a wrench by the operational-space inertia Lambda (so the gains stay stable on
    every axis however light the wrist is). Along the surface normal in contact, the pushing
    force is ``force_feedforward * F_des + force_proportional * (F_des - F) + integral``
    minus ``force_damping_ns_per_m`` times the normal velocity error, where the integral is
    ``force_integral_per_s * int (F_des - F) dt`` clamped to ``+-force_integral_limit_n``.
    The null-space posture task commands the joint acceleration
    ``posture_stiffness_per_s2 (q_nom - q) - posture_damping_per_s dq`` (times M).
    Defaults (tuned on the iiwa 14 + sponge asset in pybullet, 1 kHz physics, torque recomputed
    at 500 Hz): translation 60 rad/s and rotation 100 rad/s, critically damped; a faster
    translation loop makes the sliding sponge chatter on pybullet's rigid contact. Holding
    the torque over two physics steps halves the controller's cost per simulated second;
    force tracking is as good (the controller sees the period's mean force).

    Attributes:
        plane_stiffness_n_per_m: Position stiffness in the surface plane [N/m].
        plane_damping_ns_per_m: Velocity damping in the surface plane [N s/m].
        normal_stiffness_n_per_m: Position stiffness along the normal in free motion [N/m].
        normal_damping_ns_per_m: Velocity damping along the normal in free motion [N s/m].
        rotation_stiffness_nm_per_rad: Orientation stiffness [N m/rad].
        rotation_damping_nms_per_rad: Angular-velocity damping [N m s/rad].
        apparent_mass_kg: Desired apparent translational mass of the tool [kg].
        apparent_inertia_kgm2: Desired apparent rotational inertia of the tool [kg m^2].
        force_feedforward: Fraction of the force setpoint commanded open-loop [-].
        force_proportional: Gain on the force error [-].
        force_integral_per_s: Gain on the integral of the force error [1/s].
        force_damping_ns_per_m: Normal-velocity damping in contact [N s/m].
        force_integral_limit_n: Clamp of the integral term [N].
        force_filter_s: Time constant of the first-order low-pass on the measured force
            before it enters the force loop (0: none) [s]; the force error is also clamped
            to +-F_des, so single-step contact impulses do not kick the integral.
        joint_stiffness_per_s2: Stiffness of joint-space tracking (a
            :class:`~tamp_wipe.control.target.JointTarget`) per unit inertia [1/s^2].
        joint_damping_per_s: Damping of joint-space tracking per unit inertia [1/s].
        joint_viscous_friction_nms_per_rad: The joints' viscous friction in the robot
            model (the URDF's ``damping``), compensated feed-forward on the desired joint
            velocity in joint-space tracking, so light wrist joints do not lag [N m s/rad].
        posture_stiffness_per_s2: Null-space joint stiffness per unit inertia [1/s^2].
        posture_damping_per_s: Null-space joint damping per unit inertia [1/s].
        singular_damping: Damping of the inverse of J M^-1 J^T near singularities, in the
            units of its eigenvalues [1/kg, 1/(kg m^2)].
        decouple_orientation_in_contact: In contact, shape the feedback with the diagonal
            blocks of A = J M^-1 J^T (Lambda_pos = A_pp^-1, Lambda_ori = A_rr^-1) instead
            of the full Lambda, so that a position error balanced by friction commands a
            pure force at the tool frame (without the sliding-friction feed-forward of the
            wipe skill, the full Lambda chatters: 300-400 N peaks). Off by default: with the
            friction fed forward there is no such error to balance, and the blocks ignore
            the arm's coupling of translation and rotation, so the in-plane feedback turns
            the wrist; the sponge then hops (10 ms mean up to 3.3x the setpoint, single
            steps of 200 N) at corners, reversals and turns, worst with the elbow folded
            near the base. The trajectory's feed-forward acceleration, free motion and the
            null-space projection always use the full Lambda.
        torque_limits_nm: Symmetric joint torque limits, one per joint [N m]; empty (the
            default): the robot's (:attr:`tamp_wipe.robots.RobotDescription.effort_limits_nm`).
        control_period_s: Period at which the skills recompute the torque [s]; the torque
            is held over the physics steps in between (a zero-order hold, as a real
            robot's torque interface does). Rounded to a whole number of physics steps.
    """

    plane_stiffness_n_per_m: float = 3600.0
    plane_damping_ns_per_m: float = 120.0
    normal_stiffness_n_per_m: float = 3600.0
    normal_damping_ns_per_m: float = 120.0
    rotation_stiffness_nm_per_rad: float = 100.0
    rotation_damping_nms_per_rad: float = 2.0
    apparent_mass_kg: float = 1.0
    apparent_inertia_kgm2: float = 0.01
    force_feedforward: float = 1.0
    force_proportional: float = 0.0
    force_integral_per_s: float = 25.0
    force_damping_ns_per_m: float = 200.0
    force_integral_limit_n: float = 10.0
    force_filter_s: float = 0.005
    joint_stiffness_per_s2: float = 1600.0
    joint_damping_per_s: float = 80.0
    joint_viscous_friction_nms_per_rad: float = 0.5
    posture_stiffness_per_s2: float = 100.0
    posture_damping_per_s: float = 20.0
    singular_damping: float = 1e-3
    decouple_orientation_in_contact: bool = False
    torque_limits_nm: tuple[float, ...] = ()
    control_period_s: float = 0.002

    def __post_init__(self) -> None:
        """Check that every gain is finite and non-negative and the limits are positive."""
        for name in self.__slots__:  # type: ignore[attr-defined]
            if name in ("torque_limits_nm", "decouple_orientation_in_contact"):
                continue
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidArgument(f"ControllerGains.{name} must be finite and >= 0, got {v!r}")
        for name in ("apparent_mass_kg", "apparent_inertia_kgm2", "control_period_s"):
            if getattr(self, name) <= 0.0:
                raise InvalidArgument(f"ControllerGains.{name} must be positive")
        if not all(math.isfinite(t) and t > 0.0 for t in self.torque_limits_nm):
            raise InvalidArgument(
                f"ControllerGains.torque_limits_nm must be positive values (one per joint), "
                f"got {self.torque_limits_nm!r}"
            )

    def for_robot(self, robot: RobotDescription) -> ControllerGains:
        """These gains on ``robot``: its torque limits and gains where these are the defaults.

        The robot's gains are :attr:`~tamp_wipe.robots.RobotDescription.gains`; a field set
        to anything but its default keeps its value.

        Raises:
            InvalidArgument: The torque limits set are not one per joint of ``robot``, or the
                robot names a field that does not exist.
        """
        changes: dict[str, Any] = {}
        for name, value in robot.gains.items():
            f = _FIELDS.get(name)
            if f is None or name == "torque_limits_nm":
                raise InvalidArgument(f"robot {robot.name!r}: no controller gain {name!r}")
            if getattr(self, name) == f.default:
                changes[name] = value
        if not self.torque_limits_nm:
            changes["torque_limits_nm"] = tuple(float(v) for v in robot.effort_limits_nm)
        elif len(self.torque_limits_nm) != robot.n_dof:
            raise InvalidArgument(
                f"ControllerGains.torque_limits_nm has {len(self.torque_limits_nm)} values, "
                f"robot {robot.name!r} has {robot.n_dof} joints"
            )
        return replace(self, **changes) if changes else self


_FIELDS = {f.name: f for f in fields(ControllerGains)}
