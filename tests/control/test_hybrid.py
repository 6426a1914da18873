import math

import numpy as np
import pytest

from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.control.hybrid import (
    HybridController,
    damped_inverse_spd,
    nullspace_torque,
    operational_space_inertia,
)
from tamp_wipe.control.so3 import so3_exp
from tamp_wipe.control.target import CartesianTarget
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.state import RobotState

DOWN = np.diag([1.0, -1.0, -1.0])  # tool z pointing down


def random_state(seed: int = 0, *, dq_scale: float = 0.0) -> RobotState:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(7, 7))
    m = a @ a.T + 0.5 * np.eye(7)
    jac = rng.normal(size=(6, 7))
    rot = so3_exp(rng.normal(size=3))
    dq = dq_scale * rng.normal(size=7)
    return RobotState(
        q=rng.uniform(-1, 1, 7),
        dq=dq,
        mass_matrix=m,
        bias=rng.normal(size=7) * 10.0,
        jacobian=jac,
        tip_position_m=rng.normal(size=3),
        tip_rotation=rot,
        tip_twist=jac @ dq,
    )


def test_damped_inverse_matches_inverse_when_well_conditioned():
    """Far from singular, the damped inverse is the inverse."""
    a = np.diag([1.0, 2.0, 5.0])
    np.testing.assert_allclose(damped_inverse_spd(a, 1e-4), np.linalg.inv(a), rtol=1e-7)


def test_damped_inverse_is_bounded_at_a_singularity():
    """A zero eigenvalue gives a zero (not infinite) direction in the damped inverse."""
    out = damped_inverse_spd(np.diag([1.0, 0.0]), 1e-2)
    assert np.all(np.isfinite(out)) and abs(out[1, 1]) < 1e-9


def test_lambda_is_the_task_space_inertia():
    """Lambda inverts J M^-1 J^T for a full-rank Jacobian."""
    s = random_state(1)
    lam, minv_jt = operational_space_inertia(s.mass_matrix, s.jacobian, 1e-9)
    np.testing.assert_allclose(lam @ (s.jacobian @ minv_jt), np.eye(6), atol=1e-6)


def test_nullspace_torque_makes_no_task_force_or_acceleration():
    """N^T tau0 yields zero task acceleration J M^-1 N^T tau0 and zero task force."""
    s = random_state(2)
    lam, minv_jt = operational_space_inertia(s.mass_matrix, s.jacobian, 1e-9)
    tau0 = np.random.default_rng(3).normal(size=7) * 50.0
    tn = nullspace_torque(s.jacobian, lam, minv_jt, tau0)
    assert np.linalg.norm(tn) > 1.0
    acc = s.jacobian @ np.linalg.solve(s.mass_matrix, tn)
    np.testing.assert_allclose(acc, 0.0, atol=1e-8)
    np.testing.assert_allclose(lam @ acc, 0.0, atol=1e-7)


def test_zero_error_gives_pure_gravity_compensation():
    """Target at the current pose, at rest, posture at q: the torque is the bias."""
    s = random_state(4)
    ctrl = HybridController(ControllerGains(torque_limits_nm=(1e6,) * 7), q_nominal=s.q)
    tau = ctrl.torque(s, CartesianTarget(s.tip_position_m, s.tip_rotation))
    np.testing.assert_allclose(tau, s.bias, atol=1e-9)


def test_posture_target_does_not_change_task_acceleration():
    """Two postures give torques that differ only in the null space of J M^-1."""
    s = random_state(5, dq_scale=0.3)
    target = CartesianTarget(s.tip_position_m + 0.01, s.tip_rotation)
    big = ControllerGains(torque_limits_nm=(1e6,) * 7, singular_damping=1e-9)
    tau_a = HybridController(big, q_nominal=np.zeros(7)).torque(s, target)
    tau_b = HybridController(big, q_nominal=np.ones(7)).torque(s, target)
    assert np.linalg.norm(tau_a - tau_b) > 1.0
    acc = s.jacobian @ np.linalg.solve(s.mass_matrix, tau_a - tau_b)
    np.testing.assert_allclose(acc, 0.0, atol=1e-8)


def test_position_error_gives_the_impedance_acceleration():
    """A position error e along x gives the task acceleration K e / m along x only."""
    s = random_state(6)
    gains = ControllerGains(
        plane_stiffness_n_per_m=1000.0, apparent_mass_kg=2.0, singular_damping=1e-9,
        torque_limits_nm=(1e6,) * 7,
    )
    tau = HybridController(gains).torque(
        s, CartesianTarget(s.tip_position_m + [0.002, 0, 0], s.tip_rotation)
    )
    acc = s.jacobian @ np.linalg.solve(s.mass_matrix, tau - s.bias)
    np.testing.assert_allclose(acc, [1.0, 0, 0, 0, 0, 0], atol=1e-7)


def test_contact_pushes_with_the_setpoint_along_minus_normal():
    """In contact at the measured setpoint, the wrench pushes F_des along -normal only."""
    s = random_state(7)
    ctrl = HybridController()
    target = CartesianTarget(s.tip_position_m + [0, 0, 0.05], s.tip_rotation, force_n=8.0)
    ctrl.torque(s, target, measured_force_n=8.0)
    np.testing.assert_allclose(ctrl.last_wrench, [0, 0, -8.0, 0, 0, 0], atol=1e-9)


def test_torques_are_clipped_to_the_limits():
    """A huge error saturates every joint at its limit."""
    s = random_state(8)
    gains = ControllerGains(torque_limits_nm=(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0))
    tau = HybridController(gains).torque(s, CartesianTarget(s.tip_position_m + 100.0, DOWN))
    assert np.all(np.abs(tau) <= np.arange(1.0, 8.0) + 1e-12)


class CartesianRobot:
    """A point-mass tool with 6 Cartesian joints (plus one redundant joint) on a stiff floor."""

    def __init__(self, z0: float, up_disturbance_n: float = 0.0):
        self.p = np.array([0.0, 0.0, z0])
        self.rot = DOWN.copy()
        self.v = np.zeros(6)
        self.mass = np.diag([3.0, 3.0, 3.0, 0.05, 0.05, 0.05, 0.1])
        self.jac = np.hstack([np.eye(6), np.zeros((6, 1))])
        self.up_disturbance_n = up_disturbance_n
        self.floor_k, self.floor_d = 2e4, 200.0

    def state(self) -> RobotState:
        dq = np.concatenate([self.v, [0.0]])
        return RobotState(np.zeros(7), dq, self.mass, np.zeros(7), self.jac, self.p.copy(),
                          self.rot.copy(), self.v.copy())

    def contact_n(self) -> float:
        pen = -self.p[2]
        return max(0.0, self.floor_k * pen - self.floor_d * self.v[2]) if pen > 0 else 0.0

    def step(self, tau: np.ndarray, dt: float) -> float:
        f_contact = self.contact_n()
        wrench = tau[:6].copy()
        wrench[2] += f_contact + self.up_disturbance_n
        acc = wrench / np.diag(self.mass)[:6]
        self.v += acc * dt
        self.p += self.v[:3] * dt
        self.rot = so3_exp(self.v[3:] * dt) @ self.rot
        return f_contact


def run_contact(gains: ControllerGains, seconds: float = 2.0) -> list[float]:
    robot = CartesianRobot(z0=0.0, up_disturbance_n=3.0)
    ctrl = HybridController(gains)
    target = CartesianTarget([0.0, 0.0, 0.0], DOWN, force_n=10.0)
    force, forces = 0.0, []
    for _ in range(int(seconds / 1e-3)):
        tau = ctrl.torque(robot.state(), target, force, 1e-3)
        force = robot.step(tau, 1e-3)
        forces.append(force)
    return forces


def test_force_integral_removes_a_constant_disturbance():
    """With an unmodelled 3 N lift, the integral drives the contact force to the setpoint."""
    forces = run_contact(ControllerGains())
    assert abs(np.mean(forces[-200:]) - 10.0) < 0.05


def test_without_integral_the_disturbance_stays():
    """Feed-forward alone leaves the 3 N disturbance as force error (the integral is needed)."""
    forces = run_contact(ControllerGains(force_integral_per_s=0.0))
    assert np.mean(forces[-200:]) == pytest.approx(7.0, abs=0.1)


def test_free_motion_converges_to_the_target_pose():
    """In free motion the point-mass tool settles at the target position and orientation."""
    robot = CartesianRobot(z0=0.2)
    ctrl = HybridController()
    goal_rot = so3_exp(np.array([0.0, 0.0, 0.5])) @ DOWN
    target = CartesianTarget([0.05, -0.03, 0.25], goal_rot)
    for _ in range(3000):
        robot.step(ctrl.torque(robot.state(), target), 1e-3)
    np.testing.assert_allclose(robot.p, [0.05, -0.03, 0.25], atol=1e-5)
    assert np.linalg.norm(robot.rot - goal_rot) < 1e-5
    assert math.isclose(ctrl.force_integral_n, 0.0)


def test_decoupled_in_plane_error_in_contact_commands_a_pure_force():
    """With decouple_orientation_in_contact, a position error in contact gives a force and no moment."""
    s = random_state(9)
    ctrl = HybridController(
        ControllerGains(torque_limits_nm=(1e6,) * 7, decouple_orientation_in_contact=True)
    )
    target = CartesianTarget(s.tip_position_m + [0.003, -0.002, 0.0], s.tip_rotation, force_n=5.0)
    ctrl.torque(s, target, measured_force_n=5.0)
    np.testing.assert_allclose(ctrl.last_wrench[3:], 0.0, atol=1e-9)
    assert abs(ctrl.last_wrench[0]) > 0.1


def test_switching_to_contact_changes_only_the_normal_axis_law():
    """At zero error, free and contact targets differ only by the pushed force along -n."""
    s = random_state(10)
    ctrl = HybridController(ControllerGains(torque_limits_nm=(1e6,) * 7), q_nominal=s.q)
    tau_free = ctrl.torque(s, CartesianTarget(s.tip_position_m, s.tip_rotation), 6.0)
    tau_contact = ctrl.torque(s, CartesianTarget(s.tip_position_m, s.tip_rotation, force_n=6.0), 6.0)
    np.testing.assert_allclose(tau_contact - tau_free, s.jacobian.T @ [0, 0, -6.0, 0, 0, 0], atol=1e-8)


def test_force_loop_settles_fast_without_overshoot():
    """The default gains settle on the setpoint within 0.2 N in 0.15 s, peaking under 1.25x."""
    forces = np.array(run_contact(ControllerGains(), seconds=0.5))
    assert forces.max() < 1.25 * 10.0
    assert np.all(np.abs(forces[150:] - 10.0) < 0.2)


def _contact_target(s: RobotState, force_n: float = 10.0) -> CartesianTarget:
    return CartesianTarget(s.tip_position_m, s.tip_rotation, force_n=force_n)


def test_force_integral_grows_by_gain_times_error():
    """One step with the force 4 N short adds force_integral_per_s * 4 N * dt to the integral."""
    s = random_state(11)
    gains = ControllerGains(force_filter_s=0.0)
    ctrl = HybridController(gains)
    ctrl.torque(s, _contact_target(s), measured_force_n=6.0, dt_s=2e-3)
    assert ctrl.force_integral_n == pytest.approx(gains.force_integral_per_s * 4.0 * 2e-3, rel=1e-12)


def test_force_integral_is_clamped_while_contact_is_missing():
    """Pressing into nothing for seconds winds the integral only up to its limit (anti-windup)."""
    s = random_state(12)
    gains = ControllerGains()
    ctrl = HybridController(gains)
    for _ in range(3000):
        ctrl.torque(s, _contact_target(s), measured_force_n=0.0, dt_s=1e-3)
    assert ctrl.force_integral_n == pytest.approx(gains.force_integral_limit_n)
    assert ctrl.normal_push_n == pytest.approx(gains.force_feedforward * 10.0 + gains.force_integral_limit_n)


def test_force_impulse_kicks_the_integral_no_more_than_a_full_setpoint_error():
    """A single-step 1000 N contact impulse moves the integral by at most ki * F_des * dt."""
    s = random_state(13)
    gains = ControllerGains()
    ctrl = HybridController(gains)
    ctrl.torque(s, _contact_target(s), measured_force_n=1000.0, dt_s=1e-3)
    assert ctrl.force_integral_n == pytest.approx(-gains.force_integral_per_s * 10.0 * 1e-3, rel=1e-12)


def test_leaving_contact_clears_the_force_integral():
    """After a free-motion step the integral is zero and the next contact starts from the setpoint."""
    s = random_state(14)
    ctrl = HybridController(ControllerGains(force_filter_s=0.0))
    for _ in range(200):
        ctrl.torque(s, _contact_target(s), measured_force_n=2.0, dt_s=1e-3)
    assert ctrl.force_integral_n > 1.0
    ctrl.torque(s, CartesianTarget(s.tip_position_m, s.tip_rotation), measured_force_n=0.0)
    assert ctrl.force_integral_n == 0.0
    ctrl.torque(s, _contact_target(s, 8.0), measured_force_n=8.0)
    np.testing.assert_allclose(ctrl.last_wrench, [0, 0, -8.0, 0, 0, 0], atol=1e-9)


def test_joint_target_also_clears_the_force_integral():
    """Tracking a joint target leaves contact too: the integral is cleared."""
    from tamp_wipe.control.target import JointTarget

    s = random_state(15)
    ctrl = HybridController()
    for _ in range(50):
        ctrl.torque(s, _contact_target(s), measured_force_n=0.0, dt_s=1e-3)
    assert ctrl.force_integral_n > 0.0
    ctrl.torque(s, JointTarget(s.q, np.zeros(7), np.zeros(7), s.tip_position_m, s.tip_rotation))
    assert ctrl.force_integral_n == 0.0


@pytest.mark.parametrize("field", ["posture_q", "posture_dq"])
def test_a_posture_of_another_arm_is_refused_by_name(field):
    """A posture with more or fewer entries than the robot's joints raises, naming the field."""
    target = CartesianTarget(position_m=np.zeros(3), rotation=DOWN, **{field: np.zeros(6)})
    with pytest.raises(InvalidArgument, match=rf"CartesianTarget\.{field} must have 7 entries"):
        HybridController(q_nominal=np.zeros(7)).torque(random_state(), target)
