"""so3, targets and the joint-space law checked against scipy and direct transcriptions."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tamp_wipe.control.gains import ControllerGains
from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.control.so3 import hat, rotation_angle_rad, so3_exp, so3_log_xyz, tilt_deg
from tamp_wipe.control.target import CartesianTarget, JointTarget
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.state import RobotState


@pytest.mark.parametrize("angle", [1e-7, 1e-5, 0.3, 2.0, math.pi - 1e-3, math.pi - 1e-7])
def test_exp_and_log_match_scipy_about_any_axis(angle):
    """so3_exp and so3_log_xyz agree with scipy's rotation vectors, small angles and near pi included."""
    rng = np.random.default_rng(int(angle * 1e7) % 1000)
    for _ in range(5):
        axis = rng.normal(size=3)
        w = angle * axis / np.linalg.norm(axis)
        np.testing.assert_allclose(so3_exp(w), Rotation.from_rotvec(w).as_matrix(), atol=1e-12)
        r = Rotation.from_rotvec(w).as_matrix()
        np.testing.assert_allclose(so3_log_xyz(r), w, atol=1e-6 if angle > 3.0 else 1e-10)


def test_hat_is_the_cross_product():
    """hat(w) v = w x v."""
    w, v = np.array([0.3, -1.2, 2.0]), np.array([-0.7, 0.4, 1.1])
    np.testing.assert_allclose(hat(w) @ v, np.cross(w, v), atol=1e-15)


def test_rotation_angle_between_frames():
    """The relative angle of two frames is that of scipy's relative rotation, clipped into [0, pi]."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        a, b = Rotation.random(random_state=rng), Rotation.random(random_state=rng)
        got = rotation_angle_rad(a.as_matrix(), b.as_matrix())
        assert got == pytest.approx((a * b.inv()).magnitude(), abs=1e-9)
    assert rotation_angle_rad(np.eye(3), np.eye(3)) == 0.0
    flip = Rotation.from_rotvec([0, 0, math.pi]).as_matrix()
    assert rotation_angle_rad(flip, np.eye(3)) == pytest.approx(math.pi)


def test_tilt_against_a_tilted_surface_normal():
    """A sponge tilted 20 degrees off a surface normal tilted the same way has no tilt."""
    down = np.diag([1.0, -1.0, -1.0])
    tilt = Rotation.from_rotvec([math.radians(20.0), 0.0, 0.0]).as_matrix()
    assert tilt_deg(tilt @ down) == pytest.approx(20.0)
    assert tilt_deg(tilt @ down, tilt @ np.array([0.0, 0.0, 1.0])) == pytest.approx(0.0, abs=1e-5)
    assert tilt_deg(np.eye(3)) == pytest.approx(180.0)


VALID = {"position_m": np.zeros(3), "rotation": np.eye(3)}


@pytest.mark.parametrize("field,value", [
    ("position_m", [0.0, 1.0]), ("position_m", [0.0, math.nan, 1.0]),
    ("velocity_mps", [0.0, 0.0, math.inf]), ("angular_velocity_radps", np.zeros(4)),
    ("acceleration_mps2", [math.nan, 0, 0]), ("rotation", np.eye(2)), ("rotation", np.full((3, 3), math.nan)),
    ("normal", [0.0, 0.0, 0.0]), ("normal", [0.0, math.nan, 1.0]), ("force_n", -0.1), ("force_n", math.nan),
    ("posture_q", np.zeros((7, 1))), ("posture_q", np.full(7, math.inf)), ("posture_dq", np.zeros((2, 4))),
    ("posture_dq", np.full(7, math.nan)), ("force_ff_n", [1.0, 2.0]),
])
def test_cartesian_target_rejects_each_bad_field_by_name(field, value):
    """A malformed field raises InvalidArgument naming that field."""
    with pytest.raises(InvalidArgument, match=rf"^CartesianTarget\.{field} must"):
        CartesianTarget(**{**VALID, field: value})


def test_cartesian_target_converts_and_normalises():
    """Lists become float arrays, the normal a unit vector, the force a float."""
    t = CartesianTarget([1, 2, 3], np.eye(3).tolist(), velocity_mps=[1, 0, 0], normal=[0, 0, 2], force_n=3,
                        posture_q=[0] * 7, posture_dq=[1] * 7, force_ff_n=[1, 2, 3])
    assert t.position_m.dtype == float and t.rotation.shape == (3, 3)
    np.testing.assert_allclose(t.normal, [0, 0, 1])
    assert isinstance(t.force_n, float) and t.in_contact
    assert t.posture_q.shape == (7,) and t.posture_dq.dtype == float and t.force_ff_n.dtype == float
    assert not CartesianTarget(**VALID).in_contact
    assert CartesianTarget(**VALID, force_n=0.0).in_contact


def test_trusted_target_keeps_every_field_as_given():
    """CartesianTarget.trusted stores exactly the arrays passed, field by field."""
    args = [np.arange(3.0), np.eye(3), np.ones(3), 2 * np.ones(3), 3 * np.ones(3), 4.0,
            np.array([0.0, 1.0, 0.0]), np.zeros(7), np.ones(7), np.full(3, 5.0)]
    names = ["position_m", "rotation", "velocity_mps", "angular_velocity_radps", "acceleration_mps2",
             "force_n", "normal", "posture_q", "posture_dq", "force_ff_n"]
    t = CartesianTarget.trusted(*args)
    for n, a in zip(names, args, strict=True):
        assert getattr(t, n) is a
    d = CartesianTarget.trusted(np.zeros(3), np.eye(3))
    ref = CartesianTarget(np.zeros(3), np.eye(3))
    for n in names[2:]:
        want, got = getattr(ref, n), getattr(d, n)
        assert got is None if want is None else np.array_equal(got, want)


@pytest.mark.parametrize("field,value", [
    ("q", np.zeros(6)), ("dq", np.full(7, math.nan)), ("ddq", np.zeros(8)),
    ("position_m", np.zeros(2)), ("rotation", np.eye(4)), ("q", np.full(7, math.inf)),
])
def test_joint_target_rejects_each_bad_field_by_name(field, value):
    """A malformed joint target raises InvalidArgument naming the field."""
    good = {"q": np.zeros(7), "dq": np.zeros(7), "ddq": np.zeros(7), "position_m": np.zeros(3),
            "rotation": np.eye(3)}
    with pytest.raises(InvalidArgument, match=field):
        JointTarget(**{**good, field: value})


def test_trusted_joint_target_keeps_the_arrays():
    """JointTarget.trusted stores what it is given, like the validating constructor would."""
    arrays = [np.arange(7.0), np.ones(7), 2 * np.ones(7), np.ones(3), np.eye(3)]
    t = JointTarget.trusted(*arrays)
    v = JointTarget(*[a.tolist() for a in arrays])
    for n, a in zip(("q", "dq", "ddq", "position_m", "rotation"), arrays, strict=True):
        assert getattr(t, n) is a
        np.testing.assert_array_equal(getattr(v, n), a)
        assert getattr(v, n).dtype == float


def test_joint_target_gives_the_computed_torque_clipped():
    """tau = M (ddq + Kp e + Kd de) + bias + viscous friction * dq_des, within the torque limits."""
    rng = np.random.default_rng(4)
    a = rng.normal(size=(7, 7))
    m = a @ a.T + 0.5 * np.eye(7)
    s = RobotState(rng.normal(size=7), rng.normal(size=7), m, rng.normal(size=7), rng.normal(size=(6, 7)),
                   np.zeros(3), np.eye(3), np.zeros(6))
    t = JointTarget(rng.normal(size=7), rng.normal(size=7), rng.normal(size=7), np.zeros(3), np.eye(3))
    g = ControllerGains(joint_stiffness_per_s2=400.0, joint_damping_per_s=30.0,
                        joint_viscous_friction_nms_per_rad=0.7, torque_limits_nm=(1e6,) * 7)
    ctrl = HybridController(g)
    tau = ctrl.torque(s, t, measured_force_n=3.0)
    qdd = 400.0 * (t.q - s.q) + 30.0 * (t.dq - s.dq) + t.ddq
    np.testing.assert_allclose(tau, m @ qdd + s.bias + 0.7 * t.dq, rtol=1e-12, atol=1e-9)
    assert ctrl.normal_push_n == 0.0 and ctrl.measured_force_n == 3.0
    lim = np.array([5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0])
    clipped = HybridController(ControllerGains(torque_limits_nm=tuple(lim))).torque(
        s, JointTarget(s.q + 10.0, np.zeros(7), np.zeros(7), np.zeros(3), np.eye(3)))
    assert np.all(np.abs(clipped) <= lim) and np.any(np.isclose(np.abs(clipped), lim))


@pytest.mark.parametrize("field", ["plane_stiffness_n_per_m", "force_integral_per_s", "singular_damping",
                                   "control_period_s", "force_filter_s"])
def test_gains_reject_negative_or_non_finite_values(field):
    """Every gain must be finite and >= 0, named in the message."""
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(InvalidArgument, match=field):
            ControllerGains(**{field: bad})


@pytest.mark.parametrize("field", ["apparent_mass_kg", "apparent_inertia_kgm2", "control_period_s"])
def test_gains_reject_zero_mass_inertia_and_period(field):
    """Apparent mass, inertia and control period must be positive."""
    with pytest.raises(InvalidArgument, match=field):
        ControllerGains(**{field: 0.0})
    assert getattr(ControllerGains(**{field: 1e-6}), field) == 1e-6


@pytest.mark.parametrize("limits", [(1.0,) * 6 + (0.0,), (1.0,) * 6 + (math.inf,)])
def test_gains_reject_bad_torque_limits(limits):
    """Torque limits: positive finite values."""
    with pytest.raises(InvalidArgument, match="torque_limits_nm"):
        ControllerGains(torque_limits_nm=limits)
    assert ControllerGains(force_proportional=0.0).force_proportional == 0.0


def test_torque_limits_of_another_arm_are_refused_on_this_one():
    """Six torque limits on the seven-joint iiwa: the controller names both counts."""
    with pytest.raises(InvalidArgument, match="6 values, robot 'iiwa14' has 7 joints"):
        HybridController(ControllerGains(torque_limits_nm=(1.0,) * 6))


def test_default_torque_limits_are_the_robots():
    """Without limits set, the controller clips to the robot's effort limits."""
    from tamp_wipe.robots import default_robot

    robot = default_robot()
    c = HybridController()
    assert c.gains.torque_limits_nm == tuple(robot.effort_limits_nm)
