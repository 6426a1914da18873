"""Hybrid force-position control in operational space (Khatib), one law for free motion and contact.

Each step the controller computes a task acceleration on the motion axes (impedance with
inertia shaping: stiffness K, damping D, apparent mass m; Pt projects onto the surface plane)

    a_fb = [ (Kt Pt e_p + Dt Pt e_v + normal part) / m ;  (Kr log(R_des R^T) + Dr e_w) / I ]

plus the trajectory's feed-forward acceleration a_ff, and the tool wrench (Khatib's unified
motion/force law)

    free motion (``target.force_n is None``):  F = Lambda (a_fb + a_ff), normal part a PD;
    contact:  F = Lambda Omega (a_fb + a_ff) + F_n (-n) + F_ff,

where Omega removes the normal component (with ``decouple_orientation_in_contact``, the
feedback goes through Lambda_blk = blockdiag(A_pp, A_rr)^-1, A = J M^-1 J^T, instead, so
that a position error held by friction commands a pure force at the tool frame), and F_n =
kff F_des + kp e_F + ki int e_F dt minus velocity damping is closed on the (5 ms low-passed)
measured contact force: the paper's eq. 5 made closed-loop. F_ff is an optional feed-forward
force (the expected sliding friction). With the normal constrained, motion commands do not
load the contact. The joint torque is

    tau = J^T F + N^T M qdd_posture + bias,   N^T = I - J^T Lambda J M^-1,

with Lambda = (J M^-1 J^T)^-1 (Tikhonov-damped near singularities) and ``bias`` = C dq + g,
so a zero error gives pure gravity (and Coriolis) compensation and the posture task
produces no task-space acceleration. Switching between free motion and contact changes only
the target, never the controller (the real iiwa must reboot to change its control mode).
"""

from __future__ import annotations

from typing import cast

import numpy as np
from scipy.linalg import lapack

from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.control.so3 import so3_log_xyz
from tamp_wipe.control.target import CartesianTarget, JointTarget
from tamp_wipe.core.errors import ExecutionFailed, InvalidArgument
from tamp_wipe.core.state import RobotState
from tamp_wipe.robots import RobotDescription, default_robot

_dposv = lapack.dposv


def _tikhonov3(
    b00: float, b01: float, b02: float, b11: float, b12: float, b22: float,
    v0: float, v1: float, v2: float, eps2: float,
) -> tuple[float, float, float]:
    """(B^2 + eps2 I)^-1 B v for a symmetric 3x3 B given by its upper triangle (Cramer).

    The damped inverse of one diagonal block of J M^-1 J^T applied to an acceleration, in
    Python floats (cheaper than numpy for 3x3).
    """
    u0 = b00 * v0 + b01 * v1 + b02 * v2
    u1 = b01 * v0 + b11 * v1 + b12 * v2
    u2 = b02 * v0 + b12 * v1 + b22 * v2
    c00 = b00 * b00 + b01 * b01 + b02 * b02 + eps2
    c01 = b00 * b01 + b01 * b11 + b02 * b12
    c02 = b00 * b02 + b01 * b12 + b02 * b22
    c11 = b01 * b01 + b11 * b11 + b12 * b12 + eps2
    c12 = b01 * b02 + b11 * b12 + b12 * b22
    c22 = b02 * b02 + b12 * b12 + b22 * b22 + eps2
    m00 = c11 * c22 - c12 * c12
    m01 = c02 * c12 - c01 * c22
    m02 = c01 * c12 - c02 * c11
    det = c00 * m00 + c01 * m01 + c02 * m02
    m11 = c00 * c22 - c02 * c02
    m12 = c01 * c02 - c00 * c12
    m22 = c00 * c11 - c01 * c01
    return (
        (m00 * u0 + m01 * u1 + m02 * u2) / det,
        (m01 * u0 + m11 * u1 + m12 * u2) / det,
        (m02 * u0 + m12 * u1 + m22 * u2) / det,
    )


def _spd_solve(a: np.ndarray, b: np.ndarray, what: str) -> np.ndarray:
    """Solve a x = b for symmetric positive definite ``a`` (Cholesky, LAPACK dposv)."""
    _, x, info = lapack.dposv(a, b)
    if info != 0:
        raise ExecutionFailed(f"{what} is not positive definite (LAPACK info {info})")
    return x


def damped_inverse_spd(a: np.ndarray, damping: float) -> np.ndarray:
    """Inverse of a symmetric positive semi-definite matrix, damped at small eigenvalues.

    Computes (a^2 + damping^2 I)^-1 a: each eigenvalue s becomes s / (s^2 + damping^2),
    i.e. 1/s where s >> damping and bounded (at most 1 / (2 damping)) near a singularity.

    Args:
        a: Symmetric positive semi-definite matrix (n, n).
        damping: Eigenvalue damping (> 0), same units as the eigenvalues of ``a``.

    Returns:
        The damped inverse (n, n).
    """
    a2 = a @ a
    a2.flat[:: a.shape[0] + 1] += damping * damping
    return _spd_solve(a2, a, "damped J M^-1 J^T")


def operational_space_inertia(
    mass_matrix: np.ndarray, jacobian: np.ndarray, damping: float = 1e-3
) -> tuple[np.ndarray, np.ndarray]:
    """Task-space inertia Lambda = (J M^-1 J^T)^-1 and M^-1 J^T.

    Args:
        mass_matrix: Joint-space inertia M (n, n) [kg m^2].
        jacobian: Task Jacobian J (6, n), linear rows first.
        damping: Eigenvalue damping of the inverse (see :func:`damped_inverse_spd`).

    Returns:
        ``(Lambda (6, 6), M^-1 J^T (n, 6))``.

    Raises:
        ExecutionFailed: The mass matrix is not positive definite.
    """
    minv_jt = _spd_solve(mass_matrix, jacobian.T, "mass matrix")
    return damped_inverse_spd(jacobian @ minv_jt, damping), minv_jt


def nullspace_torque(
    jacobian: np.ndarray, lam: np.ndarray, minv_jt: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """Dynamically consistent null-space projection N^T tau = tau - J^T Lambda J M^-1 tau.

    The result produces no tool acceleration: J M^-1 N^T tau = 0 (and no task-space force
    Lambda J M^-1 N^T tau = 0).

    Args:
        jacobian: Task Jacobian J (6, n).
        lam: Task-space inertia Lambda (6, 6).
        minv_jt: M^-1 J^T (n, 6).
        tau: Joint torque to project (n,) [N m].

    Returns:
        The projected torque (n,) [N m].
    """
    return tau - jacobian.T @ (lam @ (minv_jt.T @ tau))


class HybridController:
    """Operational-space hybrid force-position controller with a null-space posture task.

    Stateful only through the integral of the normal-force error, which is cleared whenever
    a free-motion target is tracked (and by :meth:`reset`).

    Args:
        gains: Controller gains (:meth:`ControllerGains.for_robot` is applied: the robot's
            torque limits and gains where these leave the defaults).
        q_nominal: Null-space posture (n_dof,) [rad]; None damps null-space motion only.
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).

    Raises:
        InvalidArgument: ``q_nominal`` is not one finite angle per joint of the robot.
    """

    def __init__(
        self,
        gains: ControllerGains | None = None,
        q_nominal: np.ndarray | None = None,
        robot: RobotDescription | None = None,
    ):
        self.robot = robot if robot is not None else default_robot()
        self.gains = (gains if gains is not None else ControllerGains()).for_robot(self.robot)
        n = self.robot.n_dof
        if q_nominal is not None:
            q_nominal = np.array(q_nominal, dtype=float)
            if q_nominal.shape != (n,) or not np.all(np.isfinite(q_nominal)):
                raise InvalidArgument(f"q_nominal must be {n} finite angles, got {q_nominal!r}")
            q_nominal.setflags(write=False)
        self.q_nominal: np.ndarray | None = q_nominal
        g = self.gains
        self._hi = np.asarray(g.torque_limits_nm, dtype=float)
        self._lo = -self._hi
        self._eps2 = g.singular_damping * g.singular_damping
        self._eps2_eye = self._eps2 * np.eye(6)
        self._kp_lin = g.plane_stiffness_n_per_m / g.apparent_mass_kg
        self._kd_lin = g.plane_damping_ns_per_m / g.apparent_mass_kg
        self._kp_n = g.normal_stiffness_n_per_m / g.apparent_mass_kg
        self._kd_n = g.normal_damping_ns_per_m / g.apparent_mass_kg
        self._kp_rot = g.rotation_stiffness_nm_per_rad / g.apparent_inertia_kgm2
        self._kd_rot = g.rotation_damping_nms_per_rad / g.apparent_inertia_kgm2
        self._rhs = np.empty((6, 2))
        self._integral_n = 0.0
        self._force_filt_n = 0.0
        self._filter_primed = False
        self._last_push_n = 0.0
        self.measured_force_n = 0.0
        """The last measured normal contact force given to (or stored on) the controller [N]."""
        self.last_wrench = np.zeros(6)
        """The tool wrench commanded at the last step (force [N], moment [N m])."""

    @property
    def force_integral_n(self) -> float:
        """Current integral term of the normal-force loop [N]."""
        return self._integral_n

    @property
    def normal_push_n(self) -> float:
        """Force the last command pushed into the surface along -normal [N] (free motion too)."""
        return self._last_push_n

    def _force_alpha(self, dt_s: float) -> float:
        tau = self.gains.force_filter_s
        return 1.0 if tau <= 0.0 else dt_s / (tau + dt_s)

    def reset(self, force_integral_n: float = 0.0) -> None:
        """Set the force-error integral (default: clear it) [N]; restart the force filter."""
        self._filter_primed = False
        lim = self.gains.force_integral_limit_n
        self._integral_n = min(lim, max(-lim, float(force_integral_n)))

    def _leave_contact(self, measured_force_n: float) -> None:
        """Free motion: clear the force integral and restart the force filter at the measurement."""
        self._integral_n = 0.0
        self._force_filt_n = measured_force_n
        self._filter_primed = True

    def _joint_torque(self, state: RobotState, target: JointTarget) -> np.ndarray:
        """Computed torque M (ddq + Kp e + Kd de) + bias + friction (clipped), for a joint target."""
        g = self.gains
        self._leave_contact(self.measured_force_n)
        self._last_push_n = 0.0
        qdd = g.joint_stiffness_per_s2 * (target.q - state.q)
        qdd += g.joint_damping_per_s * (target.dq - state.dq)
        qdd += target.ddq
        tau = state.mass_matrix @ qdd
        tau += state.bias
        tau += g.joint_viscous_friction_nms_per_rad * target.dq
        np.minimum(tau, self._hi, out=tau)
        return np.maximum(tau, self._lo, out=tau)

    def torque(
        self,
        state: RobotState,
        target: CartesianTarget | JointTarget,
        measured_force_n: float = 0.0,
        dt_s: float = 1e-3,
    ) -> np.ndarray:
        """Joint torques for one control step.

        Args:
            state: Current robot state (world frame, tool frame at the sponge bottom).
            target: What to track this step: a tool motion (and force), or a joint motion.
            measured_force_n: Measured normal contact force on the surface [N] (>= 0).
            dt_s: Control period, for the force integral [s].

        Returns:
            Joint torques (n_dof,) [N m], clipped to the gains' torque limits.

        Raises:
            ExecutionFailed: The state's mass matrix is not positive definite.
        """
        g = self.gains
        self.measured_force_n = measured_force_n
        if type(target) is JointTarget:
            return self._joint_torque(state, target)
        target = cast(CartesianTarget, target)
        jac = state.jacobian
        mass = state.mass_matrix
        # A = J M^-1 J^T; Lambda v = (A^2 + eps^2 I)^-1 A v (damped near singularities).
        _, minv_jt, info = _dposv(mass, jac.T)
        if info != 0:
            raise ExecutionFailed(f"mass matrix is not positive definite (LAPACK info {info})")
        a = jac @ minv_jt
        a2 = a @ a
        a2 += self._eps2_eye

        # Task acceleration on the motion axes (3-vectors as Python floats: faster than numpy).
        nx, ny, nz = target.normal.tolist()
        px, py, pz = (target.position_m - state.tip_position_m).tolist()
        tvx, tvy, tvz, twx, twy, twz = state.tip_twist.tolist()
        vx, vy, vz = target.velocity_mps.tolist()
        vx -= tvx
        vy -= tvy
        vz -= tvz
        e_pn = nx * px + ny * py + nz * pz
        e_vn = nx * vx + ny * vy + nz * vz
        kp, kd = self._kp_lin, self._kd_lin
        fx, fy, fz = target.acceleration_mps2.tolist()
        ax, ay, az = kp * px + kd * vx, kp * py + kd * vy, kp * pz + kd * vz
        force_des_n = target.force_n
        contact = force_des_n is not None
        decouple = contact and g.decouple_orientation_in_contact
        if contact:
            k = -(nx * ax + ny * ay + nz * az)
            kf = -(nx * fx + ny * fy + nz * fz)
            fx, fy, fz = fx + kf * nx, fy + kf * ny, fz + kf * nz
        else:
            k = (self._kp_n - kp) * e_pn + (self._kd_n - kd) * e_vn
        if not decouple:
            ax, ay, az = ax + fx, ay + fy, az + fz
        wx, wy, wz = target.angular_velocity_radps.tolist()
        rx, ry, rz = so3_log_xyz(target.rotation @ state.tip_rotation.T)
        kp, kd = self._kp_rot, self._kd_rot
        rhs = self._rhs
        acc_fb = (
            ax + k * nx,
            ay + k * ny,
            az + k * nz,
            kp * rx + kd * (wx - twx),
            kp * ry + kd * (wy - twy),
            kp * rz + kd * (wz - twz),
        )

        # Null-space posture: joint acceleration qdd0, torque M qdd0; its task part J qdd0.
        q_post = target.posture_q if target.posture_q is not None else self.q_nominal
        for name in ("posture_q", "posture_dq"):
            v = getattr(target, name)
            if v is not None and v.shape != state.q.shape:
                raise InvalidArgument(
                    f"CartesianTarget.{name} must have {state.q.size} entries, got {v.size}"
                )
        dq_err = state.dq if target.posture_dq is None else state.dq - target.posture_dq
        if q_post is None:
            qdd0 = -g.posture_damping_per_s * dq_err
        else:
            qdd0 = g.posture_stiffness_per_s2 * (q_post - state.q)
            qdd0 -= g.posture_damping_per_s * dq_err
        rhs[:, 1] = jac @ qdd0
        if decouple:
            # Feedback through Lambda_pos, Lambda_ori (the diagonal blocks of A): a position
            # error held by friction then commands a pure force at the tool frame, an
            # orientation error a pure moment, so the sponge is not tilted onto an edge. The
            # trajectory's feed-forward acceleration goes through the full Lambda, which
            # supplies the moments that keep the tool from pitching while it speeds up.
            rhs[:, 0] = (fx, fy, fz, 0.0, 0.0, 0.0)
            _, lam_rhs, info = _dposv(a2, a @ rhs)
            al = a.tolist()
            eps2 = self._eps2
            f_lin = _tikhonov3(al[0][0], al[0][1], al[0][2], al[1][1], al[1][2], al[2][2],
                               acc_fb[0], acc_fb[1], acc_fb[2], eps2)
            f_rot = _tikhonov3(al[3][3], al[3][4], al[3][5], al[4][4], al[4][5], al[5][5],
                               acc_fb[3], acc_fb[4], acc_fb[5], eps2)
            wrench = lam_rhs[:, 0]
            wrench += f_lin + f_rot
            lam_y = lam_rhs[:, 1]
        else:
            rhs[:, 0] = acc_fb
            _, lam_rhs, info = _dposv(a2, a @ rhs)
            wrench, lam_y = lam_rhs[:, 0], lam_rhs[:, 1]
        if info != 0:
            raise ExecutionFailed(f"damped J M^-1 J^T is not positive definite (LAPACK info {info})")
        if force_des_n is not None:
            # First-order low-pass on the measured force (pybullet's rigid contact reports
            # single-step impulses), and the error clamped to +-F_des, before integrating.
            f_meas = self._force_filt_n if self._filter_primed else measured_force_n
            f_meas += self._force_alpha(dt_s) * (measured_force_n - f_meas)
            self._filter_primed = True
            self._force_filt_n = f_meas
            err = force_des_n - f_meas
            clamp = force_des_n if force_des_n > 0.0 else 1.0
            err = clamp if err > clamp else (-clamp if err < -clamp else err)
            lim = g.force_integral_limit_n
            integral = self._integral_n + g.force_integral_per_s * err * dt_s
            self._integral_n = integral = lim if integral > lim else max(-lim, integral)
            push = g.force_feedforward * force_des_n + g.force_proportional * err + integral
            f_n = g.force_damping_ns_per_m * e_vn - push
            self._last_push_n = -f_n
            wrench[0] += f_n * nx
            wrench[1] += f_n * ny
            wrench[2] += f_n * nz
        else:
            self._leave_contact(measured_force_n)
            fx, fy, fz = wrench[:3].tolist()
            self._last_push_n = -(nx * fx + ny * fy + nz * fz)
        if target.force_ff_n is not None:
            wrench[:3] += target.force_ff_n
        self.last_wrench = wrench
        # tau = J^T F + N^T M qdd0 + bias,  N^T M qdd0 = M qdd0 - J^T Lambda J qdd0.
        wrench = wrench - lam_y
        tau = jac.T @ wrench
        tau += mass @ qdd0
        tau += state.bias
        np.minimum(tau, self._hi, out=tau)
        return np.maximum(tau, self._lo, out=tau)
