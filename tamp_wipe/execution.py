"""Skills that execute refined actions on the simulated World: move, descend, wipe, ascend.

Every skill is a closed loop at the World's timestep: read :meth:`World.robot_state`, ask the
one :class:`~tamp_wipe.control.hybrid.HybridController` for torques (the target says per axis
what is commanded), :meth:`World.step`, and record what happened. Each returns a
:class:`SkillMetrics`; :func:`summarize` pools several.

The sponge's measured normal force of the last step is remembered on the controller
(``controller.measured_force_n``) so that the next skill starts with it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.control.so3 import hat, so3_log
from tamp_wipe.control.target import CartesianTarget, JointTarget
from tamp_wipe.core.errors import ExecutionFailed, InvalidArgument

if TYPE_CHECKING:
    from tamp_wipe.sim.world import World

_Z_UP = np.array([0.0, 0.0, 1.0])
_Z_UP.setflags(write=False)
_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


class Trace(NamedTuple):
    """A decimated record of a skill, for plots.

    Attributes:
        t_s: World time of each sample (K,) [s].
        force_n: Measured sponge normal force (K,) [N].
        tip_m: Tool-frame origin (K, 3) [m].
    """

    t_s: np.ndarray
    force_n: np.ndarray
    tip_m: np.ndarray


class SkillMetrics(NamedTuple):
    """What one skill did, measured in the simulation.

    Attributes:
        skill: ``"move_to"``, ``"follow_joint_path"``, ``"descend"``, ``"wipe"`` or ``"ascend"``.
        sim_time_s: Simulated duration [s].
        wall_time_s: Wall-clock duration of the loop, controller included [s].
        setpoint_n: Normal force commanded in contact [N] (nan for free motion).
        force_samples_n: Measured normal force at every step of the force-controlled phase [N].
        rms_error_n: RMS of ``force_samples_n - setpoint_n`` [N] (nan without samples).
        rms_error_10ms_n: The same on the 10 ms moving average of the samples (what a
            100 Hz force sensor would see; pybullet's rigid contacts add single-step
            impulses, notably on the loose plates) [N].
        max_n: Largest force sample [N] (nan without samples).
        contact_loss_s: Time of the force-controlled phase with force below 10 % of the
            setpoint [s].
        max_tilt_deg: Largest angle between the sponge's bottom normal and the vertical [deg].
        max_tilt_contact_deg: The same, only over steps with sponge contact (0 without) [deg].
        max_tracking_error_m: Largest distance between tool and its target along the way
            (in contact: in the surface plane) [m].
        max_orientation_error_deg: Largest angle between tool and target orientation along
            the way [deg].
        contact_length_m: Tool path length while the sponge touched something [m].
        free_length_m: Tool path length without sponge contact [m].
        arm_collisions: Distinct (arm link, body) contacts seen (links other than the sponge).
        plate_displacement_m: Per plate, largest distance from where it was at the start [m].
        final_position_error_m: Tool position error at the end [m].
        final_orientation_error_deg: Tool orientation error at the end [deg].
        trace: Decimated (t, force, tip position) record.
    """

    skill: str
    sim_time_s: float
    wall_time_s: float
    setpoint_n: float
    force_samples_n: np.ndarray
    rms_error_n: float
    rms_error_10ms_n: float
    max_n: float
    contact_loss_s: float
    max_tilt_deg: float
    max_tilt_contact_deg: float
    max_tracking_error_m: float
    max_orientation_error_deg: float
    contact_length_m: float
    free_length_m: float
    arm_collisions: tuple[tuple[str, str], ...]
    plate_displacement_m: dict[str, float]
    final_position_error_m: float
    final_orientation_error_deg: float
    trace: Trace

    @property
    def speed_ratio(self) -> float:
        """Simulated seconds per wall-clock second [-]."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


class ExecutionSummary(NamedTuple):
    """Several skills pooled (e.g. one wipe action or a whole plan).

    Attributes:
        sim_time_s: Total simulated time [s].
        wall_time_s: Total wall-clock time [s].
        rms_error_n: RMS force error over every force sample, each against its setpoint [N].
        rms_error_pct: ``rms_error_n`` relative to the RMS of the setpoints [%].
        max_n: Largest force sample [N].
        contact_loss_s: Total time of force-controlled phases below 10 % of setpoint [s].
        max_tilt_deg: Largest tilt [deg].
        max_tilt_contact_deg: Largest tilt while the sponge touched a surface [deg].
        max_orientation_error_deg: Largest orientation tracking error [deg].
        contact_length_m: Tool path length in contact [m].
        free_length_m: Tool path length in free motion [m].
        arm_collisions: Distinct arm-link contacts seen.
        plate_displacement_m: Per plate, largest displacement within any skill [m].
    """

    sim_time_s: float
    wall_time_s: float
    rms_error_n: float
    rms_error_pct: float
    max_n: float
    contact_loss_s: float
    max_tilt_deg: float
    max_tilt_contact_deg: float
    max_orientation_error_deg: float
    contact_length_m: float
    free_length_m: float
    arm_collisions: tuple[tuple[str, str], ...]
    plate_displacement_m: dict[str, float]

    @property
    def speed_ratio(self) -> float:
        """Simulated seconds per wall-clock second [-]."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf


def summarize(metrics: Sequence[SkillMetrics]) -> ExecutionSummary:
    """Pool the metrics of several skills.

    Args:
        metrics: Skill metrics, in execution order.

    Returns:
        The pooled summary (nan force statistics when no skill had a force phase).
    """
    sq, set_sq, count, max_n = 0.0, 0.0, 0, -math.inf
    plates: dict[str, float] = {}
    collisions: dict[tuple[str, str], None] = {}
    for m in metrics:
        if m.force_samples_n.size:
            sq += float(np.sum((m.force_samples_n - m.setpoint_n) ** 2))
            set_sq += m.setpoint_n**2 * m.force_samples_n.size
            count += m.force_samples_n.size
            max_n = max(max_n, float(np.max(m.force_samples_n)))
        for name, d in m.plate_displacement_m.items():
            plates[name] = max(plates.get(name, 0.0), d)
        collisions.update(dict.fromkeys(m.arm_collisions))
    rms = math.sqrt(sq / count) if count else math.nan
    rms_pct = 100.0 * rms / math.sqrt(set_sq / count) if count and set_sq > 0 else math.nan
    return ExecutionSummary(
        sim_time_s=sum(m.sim_time_s for m in metrics),
        wall_time_s=sum(m.wall_time_s for m in metrics),
        rms_error_n=rms,
        rms_error_pct=rms_pct,
        max_n=max_n if count else math.nan,
        contact_loss_s=sum(m.contact_loss_s for m in metrics),
        max_tilt_deg=max((m.max_tilt_deg for m in metrics), default=0.0),
        max_tilt_contact_deg=max((m.max_tilt_contact_deg for m in metrics), default=0.0),
        max_orientation_error_deg=max((m.max_orientation_error_deg for m in metrics), default=0.0),
        contact_length_m=sum(m.contact_length_m for m in metrics),
        free_length_m=sum(m.free_length_m for m in metrics),
        arm_collisions=tuple(collisions),
        plate_displacement_m=plates,
    )


# ----------------------------------------------------------------------------- helpers


def min_jerk(tau: float) -> tuple[float, float, float]:
    """Minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its derivatives.

    Args:
        tau: Normalised time, clipped to [0, 1].

    Returns:
        ``(s, ds/dtau, d2s/dtau2)``.
    """
    t = 0.0 if tau < 0.0 else (1.0 if tau > 1.0 else tau)
    t2 = t * t
    return (
        t2 * t * (10.0 - 15.0 * t + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * t + t2),
        60.0 * t * (1.0 - 3.0 * t + 2.0 * t2),
    )


def trapezoid(s_total: float, v_max: float, a_max: float) -> Callable[[float], tuple[float, float, float]]:
    """Trapezoidal (or triangular) velocity profile over a distance.

    Args:
        s_total: Distance to cover (>= 0) [m].
        v_max: Cruise speed (> 0) [m/s].
        a_max: Acceleration and deceleration (> 0) [m/s^2].

    Returns:
        A function of time t [s] giving (s, ds/dt, d2s/dt2); it holds s_total after the end.
        Its ``duration_s`` attribute is the profile's length [s].
    """
    t_acc = v_max / a_max
    if a_max * t_acc * t_acc >= s_total:  # triangular
        t_acc = math.sqrt(s_total / a_max)
        v_peak, t_cruise = a_max * t_acc, 0.0
    else:
        v_peak, t_cruise = v_max, (s_total - a_max * t_acc * t_acc) / v_max
    total = 2.0 * t_acc + t_cruise
    s_acc = 0.5 * a_max * t_acc * t_acc

    def profile(t: float) -> tuple[float, float, float]:
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t < t_acc:
            return 0.5 * a_max * t * t, a_max * t, a_max
        if t < t_acc + t_cruise:
            return s_acc + v_peak * (t - t_acc), v_peak, 0.0
        if t < total:
            r = total - t
            return s_total - 0.5 * a_max * r * r, a_max * r, -a_max
        return s_total, 0.0, 0.0

    profile.duration_s = total  # type: ignore[attr-defined]
    return profile


def flat_rotation(rotation: np.ndarray, normal: np.ndarray = _Z_UP) -> np.ndarray:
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


def _acos_deg(c: float) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def _norm3(v: np.ndarray) -> float:
    x, y, z = v.tolist()
    return math.sqrt(x * x + y * y + z * z)


class _Turn:
    """Minimum-jerk rotation from r0 to r1 at a bounded angular speed (geodesic on SO(3))."""

    def __init__(self, r0: np.ndarray, r1: np.ndarray, max_angular_speed_radps: float) -> None:
        w = so3_log(r1 @ r0.T)
        self.angle = _norm3(w)
        self.duration_s = 1.875 * self.angle / max_angular_speed_radps if self.angle > 1e-6 else 0.0
        self.r0, self.r1 = r0, r1
        self.axis = w / self.angle if self.angle > 1e-6 else np.zeros(3)
        k = hat(self.axis)
        self.k_r0, self.k2_r0 = k @ r0, k @ (k @ r0)

    def at(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(rotation, angular velocity [rad/s]) at time t_s [s] after the start."""
        if t_s >= self.duration_s:
            return self.r1, _ZERO3
        s, ds, _ = min_jerk(t_s / self.duration_s)
        a = s * self.angle
        rot = self.r0 + math.sin(a) * self.k_r0 + (1.0 - math.cos(a)) * self.k2_r0
        return rot, (ds * self.angle / self.duration_s) * self.axis


class _Run:
    """Steps the World with the controller and records one skill's metrics."""

    def __init__(
        self,
        world: World,
        controller: HybridController,
        skill: str,
        *,
        setpoint_n: float = math.nan,
        normal: np.ndarray = _Z_UP,
        trace_every: int = 10,
        check_collisions: bool = True,
    ) -> None:
        self.world, self.ctrl, self.skill = world, controller, skill
        self.sample_dt = float(world.timestep_s)
        self.substeps = max(1, int(round(controller.gains.control_period_s / self.sample_dt)))
        self.dt = self.substeps * self.sample_dt  # the control period [s]
        self.setpoint_n = setpoint_n
        self.normal = np.asarray(normal, dtype=float)
        self.trace_every = max(1, int(round(int(trace_every) / self.substeps)))
        self.check_collisions = check_collisions
        self.force_n = float(controller.measured_force_n)
        self.force_filt_n = self.force_n
        self._alpha = min(1.0, self.dt / 0.005)
        self.samples: list[float] = []
        self.collisions: dict[tuple[str, str], None] = {}
        self.t0_sim = float(world.time_s)
        self.t0_wall = time.perf_counter()
        self.plates0 = {k: np.array(v, dtype=float) for k, v in world.plate_positions().items()}
        self.plate_disp = dict.fromkeys(self.plates0, 0.0)
        self.trace_t: list[float] = []
        self.trace_f: list[float] = []
        self.trace_p: list[tuple[float, float, float]] = []
        self.k = 0
        self.contact_len = 0.0
        self.free_len = 0.0
        self.min_cos_tilt = 1.0
        self.min_cos_tilt_contact = 1.0
        self.max_track = 0.0
        self.min_trace_rot = 3.0
        self.state = world.robot_state()
        self._prev_xyz = tuple(self.state.tip_position_m.tolist())
        self._n = tuple(self.normal.tolist())
        self.target: CartesianTarget | JointTarget | None = None
        self.contact_surface: str | None = None
        """The surface the sponge last pressed on (None before any contact)."""

    def step(self, target: CartesianTarget | JointTarget, record_force: bool = False) -> None:
        """Track ``target`` for one control period (``substeps`` physics steps, torque held).

        The controller then sees the mean contact force of the period (a force sensor
        averaging at the control rate); every physics step's force is a sample.
        Afterwards ``self.state`` is the new state.
        """
        world = self.world
        self.target = target
        tau = self.ctrl.torque(self.state, target, self.force_n, self.dt)
        f_sum = 0.0
        for _ in range(self.substeps):
            c = world.step(tau)
            f = float(c.normal_force_n)
            f_sum += f
            if f > 0.0:
                self.contact_surface = c.surface
            if record_force:
                self.samples.append(f)
            if self.check_collisions:
                hits = world.arm_collisions()
                if hits:
                    for link, body in hits:
                        self.collisions[(str(link), str(body))] = None
        f = f_sum / self.substeps
        self.force_n = f
        self.force_filt_n += self._alpha * (f - self.force_filt_n)
        self.state = s = world.robot_state()
        p = s.tip_position_m
        x, y, z = p.tolist()
        x0, y0, z0 = self._prev_xyz
        d = math.sqrt((x - x0) ** 2 + (y - y0) ** 2 + (z - z0) ** 2)
        if f > 0.0:
            self.contact_len += d
        else:
            self.free_len += d
        self._prev_xyz = (x, y, z)
        nx, ny, nz = self._n
        r = s.tip_rotation
        cos_tilt = -(r[0, 2] * nx + r[1, 2] * ny + r[2, 2] * nz)
        if cos_tilt < self.min_cos_tilt:
            self.min_cos_tilt = float(cos_tilt)
        if f > 0.0 and cos_tilt < self.min_cos_tilt_contact:
            self.min_cos_tilt_contact = float(cos_tilt)
        tr = float(np.vdot(target.rotation, r))  # trace(R_des R^T) = 1 + 2 cos(angle)
        if tr < self.min_trace_rot:
            self.min_trace_rot = tr
        tx, ty, tz = target.position_m.tolist()
        ex, ey, ez = tx - x, ty - y, tz - z
        if target.force_n is not None:
            en = ex * nx + ey * ny + ez * nz
            ex, ey, ez = ex - en * nx, ey - en * ny, ez - en * nz
        err = math.sqrt(ex * ex + ey * ey + ez * ez)
        if err > self.max_track:
            self.max_track = err
        self.k += 1
        if self.k % self.trace_every == 0:
            self.trace_t.append(float(world.time_s))
            self.trace_f.append(f)
            self.trace_p.append((x, y, z))
            if self.plates0:
                for name, pos in world.plate_positions().items():
                    if name in self.plates0:
                        dp = float(np.linalg.norm(np.asarray(pos) - self.plates0[name]))
                        self.plate_disp[name] = max(self.plate_disp[name], dp)

    def pose_error(self, position_m: np.ndarray, rotation: np.ndarray) -> tuple[float, float]:
        """Current (position error [m], orientation error [deg]) to a pose."""
        s = self.state
        return _norm3(position_m - s.tip_position_m), math.degrees(
            _norm3(so3_log(rotation @ s.tip_rotation.T))
        )

    def tip_speed(self) -> tuple[float, float]:
        """Current (linear [m/s], angular [rad/s]) tool speed."""
        tw = self.state.tip_twist
        return _norm3(tw[:3]), _norm3(tw[3:])

    def finish(
        self, position_m: np.ndarray | None = None, rotation: np.ndarray | None = None
    ) -> SkillMetrics:
        """Close the record and build the metrics (final errors against the given pose)."""
        self.ctrl.measured_force_n = self.force_n
        world = self.world
        for name, pos in world.plate_positions().items():
            if name in self.plates0:
                dp = float(np.linalg.norm(np.asarray(pos) - self.plates0[name]))
                self.plate_disp[name] = max(self.plate_disp[name], dp)
        samples = np.asarray(self.samples, dtype=float)
        if samples.size:
            sp = self.setpoint_n
            rms = float(np.sqrt(np.mean((samples - sp) ** 2)))
            win = max(1, min(samples.size, int(round(0.01 / self.sample_dt))))
            smooth = np.convolve(samples, np.full(win, 1.0 / win), mode="valid")
            rms_10ms = float(np.sqrt(np.mean((smooth - sp) ** 2)))
            max_n = float(np.max(samples))
            loss = float(np.count_nonzero(samples < 0.1 * sp)) * self.sample_dt
        else:
            rms = rms_10ms = max_n = math.nan
            loss = 0.0
        if position_m is None or rotation is None:
            tgt = self.target
            position_m = tgt.position_m if tgt is not None else self.state.tip_position_m
            rotation = tgt.rotation if tgt is not None else self.state.tip_rotation
        pos_err, rot_err = self.pose_error(position_m, rotation)
        if self.target is not None and self.target.force_n is not None:
            e = position_m - self.state.tip_position_m
            pos_err = _norm3(e - float(e @ self.normal) * self.normal)
        tp = np.array(self.trace_p, dtype=float).reshape(-1, 3)
        return SkillMetrics(
            skill=self.skill,
            sim_time_s=float(world.time_s) - self.t0_sim,
            wall_time_s=time.perf_counter() - self.t0_wall,
            setpoint_n=self.setpoint_n,
            force_samples_n=samples,
            rms_error_n=rms,
            rms_error_10ms_n=rms_10ms,
            max_n=max_n,
            contact_loss_s=loss,
            max_tilt_deg=_acos_deg(self.min_cos_tilt),
            max_tilt_contact_deg=_acos_deg(self.min_cos_tilt_contact),
            max_tracking_error_m=self.max_track,
            max_orientation_error_deg=_acos_deg(0.5 * (self.min_trace_rot - 1.0)),
            contact_length_m=self.contact_len,
            free_length_m=self.free_len,
            arm_collisions=tuple(self.collisions),
            plate_displacement_m=self.plate_disp,
            final_position_error_m=pos_err,
            final_orientation_error_deg=rot_err,
            trace=Trace(np.array(self.trace_t), np.array(self.trace_f), tp),
        )

    def fail(self, message: str, **info: Any) -> ExecutionFailed:
        """An ExecutionFailed carrying the metrics so far."""
        return ExecutionFailed(message, info={"skill": self.skill, "metrics": self.finish(), **info})


def _check_rotation(rotation: np.ndarray) -> np.ndarray:
    r = np.asarray(rotation, dtype=float)
    if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-6):
        raise InvalidArgument("rotation must be a 3x3 rotation matrix")
    return r


def _posture(posture_q: np.ndarray | None, default: np.ndarray | None) -> np.ndarray | None:
    if posture_q is None:
        return None if default is None else np.array(default, dtype=float)
    q = np.asarray(posture_q, dtype=float)
    if q.shape != (7,) or not np.all(np.isfinite(q)):
        raise InvalidArgument(f"posture_q must be 7 finite joint angles [rad], got {posture_q!r}")
    return q


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidArgument(f"{name} must be positive and finite, got {value!r}")
    return v


# ----------------------------------------------------------------------------- free motion


def move_to(
    world: World,
    controller: HybridController,
    position_m: np.ndarray,
    rotation: np.ndarray,
    *,
    duration_s: float | None = None,
    max_speed_mps: float = 0.25,
    max_angular_speed_radps: float = 1.0,
    position_tol_m: float = 2e-3,
    orientation_tol_deg: float = 1.0,
    speed_tol_mps: float = 5e-3,
    settle_timeout_s: float = 2.0,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
) -> SkillMetrics:
    """Move the tool along a minimum-jerk Cartesian path to a pose in free space.

    Position and orientation (geodesic on SO(3)) follow the same minimum-jerk profile. The
    skill ends once the tool is settled: position error < ``position_tol_m``, orientation
    error < ``orientation_tol_deg`` and speed < ``speed_tol_mps`` (angular speed below
    ``10 * speed_tol_mps`` rad/s).

    Args:
        world: The simulated world.
        controller: The hybrid controller.
        position_m: Goal tool position (3,) [m].
        rotation: Goal tool orientation (3, 3).
        duration_s: Path duration [s]; default from the speed limits (at least 0.3 s).
        max_speed_mps: Peak linear speed when ``duration_s`` is None [m/s].
        max_angular_speed_radps: Peak angular speed when ``duration_s`` is None [rad/s].
        position_tol_m: Settling tolerance on position [m].
        orientation_tol_deg: Settling tolerance on orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        settle_timeout_s: Time allowed after the path to settle [s].
        posture_q: Null-space posture (7,) [rad]; default the controller's nominal one.
        trace_every: Keep every n-th step in the trace.

    Returns:
        The skill's metrics.

    Raises:
        InvalidArgument: Bad goal or limits.
        ExecutionFailed: Not settled within ``settle_timeout_s`` after the path.
    """
    goal_p = np.asarray(position_m, dtype=float).reshape(3)
    if not np.all(np.isfinite(goal_p)):
        raise InvalidArgument(f"position_m must be finite, got {position_m!r}")
    goal_r = _check_rotation(rotation)
    run = _Run(world, controller, "move_to", trace_every=trace_every)
    p0 = run.state.tip_position_m.copy()
    r0 = run.state.tip_rotation.copy()
    dp = goal_p - p0
    w = so3_log(goal_r @ r0.T)
    length, angle = _norm3(dp), _norm3(w)
    if duration_s is None:
        duration_s = max(
            1.875 * length / _positive("max_speed_mps", max_speed_mps),
            1.875 * angle / _positive("max_angular_speed_radps", max_angular_speed_radps),
            0.3,
        )
    duration = _positive("duration_s", duration_s)
    post = _posture(posture_q, None)
    n_path = int(math.ceil(duration / run.dt))
    # R(s) = exp(s w) r0 = r0 + sin(s angle) K r0 + (1 - cos(s angle)) K^2 r0, K = hat(w/angle).
    k_mat = hat(w / angle) if angle > 1e-9 else np.zeros((3, 3))
    k_r0, k2_r0 = k_mat @ r0, k_mat @ (k_mat @ r0)
    px, py, pz = p0.tolist()
    dx, dy, dz = dp.tolist()
    for k in range(1, n_path + 1):
        s, ds, dds = min_jerk(k * run.dt / duration)
        ds, dds = ds / duration, dds / (duration * duration)
        run.step(
            CartesianTarget.trusted(
                np.array((px + s * dx, py + s * dy, pz + s * dz)),
                r0 + math.sin(s * angle) * k_r0 + (1.0 - math.cos(s * angle)) * k2_r0,
                velocity_mps=np.array((ds * dx, ds * dy, ds * dz)),
                angular_velocity_radps=ds * w,
                acceleration_mps2=np.array((dds * dx, dds * dy, dds * dz)),
                posture_q=post,
            )
        )
    hold = CartesianTarget(goal_p, goal_r, posture_q=post)
    return _settle(run, hold, position_tol_m, orientation_tol_deg, speed_tol_mps, settle_timeout_s)


def _settle(
    run: _Run,
    hold: CartesianTarget | JointTarget,
    position_tol_m: float,
    orientation_tol_deg: float,
    speed_tol_mps: float,
    timeout_s: float,
) -> SkillMetrics:
    """Hold ``hold`` until settled at its pose and finish, or raise ExecutionFailed on timeout."""
    goal_p, goal_r = hold.position_m, hold.rotation
    for _ in range(int(math.ceil(timeout_s / run.dt)) + 1):
        if _settled(run, goal_p, goal_r, position_tol_m, orientation_tol_deg, speed_tol_mps):
            return run.finish(goal_p, goal_r)
        run.step(hold)
    pe, re = run.pose_error(goal_p, goal_r)
    raise run.fail(
        f"{run.skill} did not settle within {timeout_s:g} s "
        f"(position error {1e3 * pe:.1f} mm, orientation error {re:.2f} deg)"
    )


def _settled(
    run: _Run,
    position_m: np.ndarray,
    rotation: np.ndarray,
    position_tol_m: float,
    orientation_tol_deg: float,
    speed_tol_mps: float,
) -> bool:
    pe, re = run.pose_error(position_m, rotation)
    v, om = run.tip_speed()
    return (
        pe < position_tol_m
        and re < orientation_tol_deg
        and v < speed_tol_mps
        and om < 10.0 * speed_tol_mps
    )


def _hermite(
    t_s: np.ndarray, q: np.ndarray, dq: np.ndarray, t: float, i: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Cubic Hermite interpolation (q, dq, ddq) at time t; i is a search hint (returned updated)."""
    last = len(t_s) - 1
    if t >= t_s[last]:
        return q[last], dq[last], np.zeros(q.shape[1]), last
    while i < last - 1 and t >= t_s[i + 1]:
        i += 1
    h = float(t_s[i + 1] - t_s[i])
    u = (t - float(t_s[i])) / h
    u2, u3 = u * u, u * u * u
    h00, h10, h01, h11 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2
    d00, d10, d01, d11 = 6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u
    q0, q1, v0, v1 = q[i], q[i + 1], dq[i], dq[i + 1]
    qi = h00 * q0 + (h10 * h) * v0 + h01 * q1 + (h11 * h) * v1
    dqi = (d00 / h) * q0 + d10 * v0 + (d01 / h) * q1 + d11 * v1
    a00, a10, a01, a11 = 12 * u - 6, 6 * u - 4, 6 - 12 * u, 6 * u - 2
    ddqi = (a00 / (h * h)) * q0 + (a10 / h) * v0 + (a01 / (h * h)) * q1 + (a11 / h) * v1
    return qi, dqi, ddqi, i


def follow_joint_path(
    world: World,
    controller: HybridController,
    t_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray | None = None,
    *,
    chain: Any = None,
    position_tol_m: float = 2e-3,
    orientation_tol_deg: float = 1.0,
    speed_tol_mps: float = 5e-3,
    settle_timeout_s: float = 2.0,
    start_tol_m: float = 0.02,
    start_tol_rad: float = 0.1,
    fk_period_s: float = 0.005,
    trace_every: int = 10,
) -> SkillMetrics:
    """Track a time-parameterized joint trajectory with the same torque controller.

    The whole arm tracks q(t), dq(t), ddq(t) (cubic Hermite between samples) as a
    :class:`~tamp_wipe.control.target.JointTarget`, so it stays on the configurations the
    motion planner checked for collisions (a tool-frame task could let the redundant arm
    change branch near a singularity). Forward kinematics of q(t) gives the tool pose
    that tracking and settling are measured against. At the end the arm holds q[-1] until
    the tool has settled at FK(q[-1]).

    Args:
        world: The simulated world.
        controller: The hybrid controller.
        t_s: Sample times (K,), increasing [s]; ``t_s[0]`` is the start.
        q: Joint positions (K, 7) [rad].
        dq: Joint velocities (K, 7) [rad/s]; default finite differences of q.
        chain: A :class:`tamp_wipe.motion.chain.KinematicChain` to the tool frame; default
            :func:`tamp_wipe.motion.chain.default_chain`.
        position_tol_m: Settling tolerance on the final tool position [m].
        orientation_tol_deg: Settling tolerance on the final tool orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        settle_timeout_s: Time allowed after the path to settle [s].
        start_tol_m: Largest allowed distance between the tool and FK(q[0]) at the start [m].
        start_tol_rad: Largest allowed joint difference between the arm and q[0] at the
            start [rad]: the same tool pose in another arm posture is another path (joint
            tracking would swing the arm over to it).
        fk_period_s: Forward kinematics of q(t) (the monitored tool pose) is evaluated this
            often; in between it moves on with the last twist [s].
        trace_every: Keep every n-th step in the trace.

    Returns:
        The skill's metrics.

    Raises:
        InvalidArgument: Inconsistent shapes or non-increasing times.
        ExecutionFailed: The path starts away from the tool or from the arm's joints, or the
            tool does not settle.
    """
    t_arr = np.asarray(t_s, dtype=float).reshape(-1)
    q_arr = np.asarray(q, dtype=float)
    if q_arr.ndim != 2 or q_arr.shape[1] != 7 or q_arr.shape[0] != t_arr.size or t_arr.size < 2:
        raise InvalidArgument(f"q must be (K, 7) with K = len(t_s) >= 2, got {q_arr.shape}")
    if not np.all(np.diff(t_arr) > 0):
        raise InvalidArgument("t_s must be strictly increasing")
    if dq is None:
        dq_arr = np.gradient(q_arr, t_arr, axis=0)
    else:
        dq_arr = np.asarray(dq, dtype=float)
        if dq_arr.shape != q_arr.shape:
            raise InvalidArgument(f"dq must have the shape of q {q_arr.shape}, got {dq_arr.shape}")
    if chain is None:
        from tamp_wipe.motion.chain import default_chain

        chain = default_chain()
    run = _Run(world, controller, "follow_joint_path", trace_every=trace_every)
    start = chain.fk(q_arr[0])
    gap = _norm3(start[:3, 3] - run.state.tip_position_m)
    if gap > start_tol_m:
        raise run.fail(f"joint path starts {1e3 * gap:.0f} mm away from the tool")
    dq0 = float(np.max(np.abs(q_arr[0] - run.state.q)))
    if dq0 > start_tol_rad:
        raise run.fail(f"joint path starts {dq0:.2f} rad away from the arm's configuration")
    t_rel = t_arr - t_arr[0]
    n_steps = int(math.ceil(t_rel[-1] / run.dt))
    i = 0
    fk_every = max(1, int(round(fk_period_s / run.dt)))
    for k in range(1, n_steps + 1):
        qd, dqd, ddqd, i = _hermite(t_rel, q_arr, dq_arr, k * run.dt, i)
        if (k - 1) % fk_every == 0:  # FK + Jacobian (~80 us) every fk_period_s only
            poses = chain.link_poses(qd)
            v = (chain.jacobian_from_poses(poses) @ dqd)[:3]
            tool_p, tool_r, k_fk = poses[-1][:3, 3].copy(), poses[-1][:3, :3].copy(), k
        run.step(JointTarget.trusted(qd, dqd, ddqd, tool_p + ((k - k_fk) * run.dt) * v, tool_r))
    goal = chain.fk(q_arr[-1])
    hold = JointTarget(q_arr[-1], np.zeros(7), np.zeros(7), goal[:3, 3], goal[:3, :3])
    return _settle(run, hold, position_tol_m, orientation_tol_deg, speed_tol_mps, settle_timeout_s)


# ----------------------------------------------------------------------------- contact


def descend(
    world: World,
    controller: HybridController,
    surface_z_m: float,
    force_n: float,
    *,
    speed_mps: float = 0.08,
    contact_speed_mps: float = 0.005,
    slow_zone_m: float = 0.003,
    contact_fraction: float = 0.2,
    ramp_s: float = 0.05,
    rotation: np.ndarray | None = None,
    max_overshoot_m: float = 0.02,
    settle_s: float = 0.1,
    force_tol: float = 0.05,
    settle_timeout_s: float = 1.0,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
    surface: str | None = None,
) -> SkillMetrics:
    """Lower the sponge straight down until it presses with the setpoint force, then settle.

    A guarded move: the target goes down at ``speed_mps`` and, within ``slow_zone_m`` of the
    surface, at ``contact_speed_mps`` (a slow touch keeps the impact small), at most
    ``max_overshoot_m`` below the surface. Once the measured contact force (5 ms low-pass)
    reaches ``contact_fraction * force_n``, the normal axis is force-controlled, the
    setpoint ramping to ``force_n`` over ``ramp_s`` while the tool holds its place in the
    plane. The skill ends when the force has stayed within ``force_tol * force_n`` for
    50 ms, at least ``settle_s`` after the ramp: it ends on the measured force, never on
    position.

    Args:
        world: The simulated world.
        controller: The hybrid controller.
        surface_z_m: Height of the surface below the sponge [m].
        force_n: Normal force setpoint [N] (> 0).
        speed_mps: Descent speed above the slow zone [m/s].
        contact_speed_mps: Descent speed within ``slow_zone_m`` of the surface [m/s].
        slow_zone_m: Height above the surface where the slow descent starts [m].
        contact_fraction: Fraction of ``force_n`` that counts as contact [-].
        ramp_s: Duration of the force ramp after contact [s].
        rotation: Tool orientation to hold; default the current heading, sponge flat.
        max_overshoot_m: How far below the surface the moving target may go [m].
        settle_s: Shortest time at the setpoint [s].
        force_tol: Relative force tolerance for settling [-].
        settle_timeout_s: Longest time at the setpoint [s].
        posture_q: Null-space posture (7,) [rad]; default the joints at the start.
        trace_every: Keep every n-th step in the trace.
        surface: The surface meant to be touched (``"table"`` or a plate); touching another
            one first fails the skill. None: any.

    Returns:
        The skill's metrics; ``force_samples_n`` covers the time at the setpoint (after
        the ramp).

    Raises:
        InvalidArgument: Bad setpoint or speeds.
        ExecutionFailed: No contact down to ``max_overshoot_m`` below the surface, contact
            with another surface than ``surface``, or the force did not settle.
    """
    f_set = _positive("force_n", force_n)
    v_fast = _positive("speed_mps", speed_mps)
    v_slow = _positive("contact_speed_mps", contact_speed_mps)
    run = _Run(world, controller, "descend", setpoint_n=f_set, trace_every=trace_every)
    post = _posture(posture_q, run.state.q)
    p = run.state.tip_position_m.copy()
    rot = flat_rotation(run.state.tip_rotation) if rotation is None else _check_rotation(rotation)
    z_slow = float(surface_z_m) + float(slow_zone_m)
    z_floor = float(surface_z_m) - float(max_overshoot_m)
    z = float(p[2])
    dv = 0.5 * run.dt  # speed changes at 0.5 m/s^2 at most (braking into the slow zone too)
    timeout = max(0.0, z - z_slow) / v_fast + (z_slow - z_floor) / v_slow + 1.0
    t, v = 0.0, 0.0
    down = np.zeros(3)
    while run.force_filt_n < contact_fraction * f_set:
        if t > timeout:
            raise run.fail(
                f"descend found no contact down to z = {z_floor:.3f} m "
                f"(force {run.force_n:.2f} N, tip z {run.state.tip_position_m[2]:.4f} m)"
            )
        t += run.dt
        v_goal = v_fast if z - z_slow > 0.5 * (v * v - v_slow * v_slow) / 0.5 else v_slow
        v = min(v + dv, v_goal) if v < v_goal else max(v - dv, v_goal)
        if z > z_floor:
            z = max(z_floor, z - v * run.dt)
            down[2] = -v
        else:
            down[2] = 0.0
        p[2] = z
        run.step(CartesianTarget.trusted(p.copy(), rot, velocity_mps=down.copy(), posture_q=post))
    if surface is not None and run.contact_surface != surface:
        raise run.fail(
            f"descend onto {surface} touched {run.contact_surface} first "
            f"(tip at {np.round(run.state.tip_position_m, 3).tolist()} m)"
        )
    controller.reset()
    hold_p = run.state.tip_position_m.copy()
    f0 = min(run.force_filt_n, f_set)
    n_ramp = max(1, int(math.ceil(ramp_s / run.dt)))
    for k in range(1, n_ramp + 1):
        s, _, _ = min_jerk(k / n_ramp)
        run.step(
            CartesianTarget.trusted(hold_p, rot, force_n=f0 + s * (f_set - f0), posture_q=post)
        )
    hold = CartesianTarget(hold_p, rot, force_n=f_set, posture_q=post)
    need_ok = max(1, int(round(0.05 / run.dt)))
    ok, t_set = 0, 0.0
    while t_set < settle_timeout_s:
        run.step(hold, record_force=True)
        t_set += run.dt
        ok = ok + 1 if abs(run.force_filt_n - f_set) <= force_tol * f_set else 0
        if ok >= need_ok and t_set >= settle_s:
            return run.finish(hold_p, rot)
    raise run.fail(
        f"descend: force did not settle at {f_set:g} N within {settle_timeout_s:g} s "
        f"(filtered force {run.force_filt_n:.2f} N)"
    )


def wipe(
    world: World,
    controller: HybridController,
    waypoints_xy: np.ndarray,
    force_n: float,
    *,
    speed_mps: float = 0.05,
    accel_mps2: float = 0.2,
    rotation: np.ndarray | None = None,
    corner_radius_m: float = 0.01,
    stop_turn_deg: float = 120.0,
    friction_coefficient: float | None = None,
    max_angular_speed_radps: float = 0.5,
    settle_tol_m: float = 5e-3,
    settle_timeout_s: float = 0.3,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
) -> SkillMetrics:
    """Slide the sponge along a polyline on the surface while pressing with a constant force.

    The in-plane position follows the polyline (from the current tool position, corners
    rounded) at ``speed_mps`` with gentle trapezoidal start and stop (fast ramps make the
    rigid sponge rock on pybullet's contact), with the expected sliding friction fed forward;
    the normal axis is force-controlled at ``force_n`` on the measured contact force; the
    orientation is held (sponge flat, fixed heading). The skill ends at the last waypoint
    once within ``settle_tol_m`` in the plane (or ``settle_timeout_s`` after the profile).

    Args:
        world: The simulated world.
        controller: The hybrid controller.
        waypoints_xy: Polyline (M, 2) in the world [m].
        force_n: Normal force setpoint [N] (> 0).
        speed_mps: Sliding speed [m/s].
        accel_mps2: Acceleration at start and stop [m/s^2].
        rotation: Tool orientation to reach and hold; default the current heading, sponge
            flat.
        corner_radius_m: Corners are rounded with arcs of this radius (at most half the
            adjacent segments), so the sponge keeps sliding through them; sticking and
            restarting on pybullet's rigid contact makes the force chatter [m].
        stop_turn_deg: Turns sharper than this (reversals) stop the sponge at the
            waypoint, and the speed profile restarts there [deg].
        friction_coefficient: Expected sponge-surface friction coefficient; the expected
            sliding friction ``mu * force_n`` along the path direction is fed forward (faded
            in over the first 5 mm/s), so the sponge breaks away without first building up a
            lag it then releases in a lurch. Default the scene's nominal
            ``world.scene.friction.sponge_surface``; 0 disables it.
        max_angular_speed_radps: If ``rotation`` differs from the sponge's current
            (flattened) orientation, the sponge turns to it along a minimum-jerk rotation
            with this peak angular speed while it slides, instead of a step [rad/s].
        settle_tol_m: In-plane position tolerance at the end [m].
        settle_timeout_s: Time allowed after the profile to reach it [s].
        posture_q: Null-space posture (7,) [rad]; default the joints at the start.
        trace_every: Keep every n-th step in the trace.

    Returns:
        The skill's metrics; ``force_samples_n`` covers the whole skill.

    Raises:
        InvalidArgument: Bad waypoints, setpoint or speeds.
    """
    f_set = _positive("force_n", force_n)
    speed = _positive("speed_mps", speed_mps)
    accel = _positive("accel_mps2", accel_mps2)
    pts = np.asarray(waypoints_xy, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 1 or not np.all(np.isfinite(pts)):
        raise InvalidArgument(f"waypoints_xy must be (M, 2) finite [m], got shape {pts.shape}")
    run = _Run(world, controller, "wipe", setpoint_n=f_set, trace_every=trace_every)
    post = _posture(posture_q, run.state.q)
    tip = run.state.tip_position_m
    r_start = flat_rotation(run.state.tip_rotation)
    rot = r_start if rotation is None else _check_rotation(rotation)
    turn = _Turn(r_start, rot, _positive("max_angular_speed_radps", max_angular_speed_radps))
    if math.hypot(*(pts[0] - tip[:2])) > 1e-3:
        pts = np.vstack((tip[:2], pts))
    z = float(tip[2])
    if friction_coefficient is None:
        scene = getattr(world, "scene", None)
        friction_coefficient = scene.friction.sponge_surface if scene is not None else 0.0
    f_fric = float(friction_coefficient) * f_set
    for piece in _split_at_corners(pts, corner_radius_m, stop_turn_deg):
        _wipe_piece(run, piece, z, turn, f_set, speed, accel, post, f_fric)
    goal = np.array((pts[-1][0], pts[-1][1], z))
    n_hold = int(math.ceil(settle_timeout_s / run.dt)) + int(math.ceil(turn.duration_s / run.dt))
    for _ in range(n_hold):
        t_turn = run.k * run.dt
        if t_turn >= turn.duration_s and (
            math.hypot(*(goal[:2] - run.state.tip_position_m[:2])) < settle_tol_m
        ):
            break
        r_t, w_t = turn.at(t_turn)
        run.step(
            CartesianTarget.trusted(
                goal, r_t, angular_velocity_radps=w_t, force_n=f_set, posture_q=post
            ),
            record_force=True,
        )
    return run.finish(goal, rot)


def _split_at_corners(
    pts: np.ndarray, corner_radius_m: float, stop_turn_deg: float
) -> list[np.ndarray]:
    """Polyline pieces to slide through without stopping: corners rounded, cusps split.

    Every turn is replaced by a circular arc of radius ``corner_radius_m`` tangent to both
    segments (smaller where the segments are short), sampled every 3 deg, so the sponge
    keeps sliding through it; turns sharper than ``stop_turn_deg`` (reversals) split the
    polyline, and the sponge stops there.

    Args:
        pts: Waypoints (M, 2) [m].
        corner_radius_m: Arc radius at corners [m] (0 keeps sharp corners).
        stop_turn_deg: Turn angle above which the sponge stops instead [deg].

    Returns:
        Densified pieces, each (K, 2) with K >= 2.
    """
    seg = np.diff(pts, axis=0)
    keep = np.hypot(seg[:, 0], seg[:, 1]) > 1e-9
    pts = np.vstack((pts[:1], pts[1:][keep]))
    if len(pts) < 2:
        return []
    pieces: list[np.ndarray] = []
    cur: list[np.ndarray] = [pts[0]]
    for i in range(1, len(pts) - 1):
        u, v = pts[i] - pts[i - 1], pts[i + 1] - pts[i]
        lu, lv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
        u, v = u / lu, v / lv
        turn = math.atan2(u[0] * v[1] - u[1] * v[0], float(u @ v))
        if abs(turn) > math.radians(stop_turn_deg):
            cur.append(pts[i])
            pieces.append(np.array(cur))
            cur = [pts[i]]
            continue
        half_tan = math.tan(0.5 * abs(turn))
        d = min(corner_radius_m * half_tan, 0.5 * lu, 0.5 * lv)
        if d < 1e-6:
            cur.append(pts[i])
            continue
        r = d / half_tan
        a, sign = pts[i] - d * u, 1.0 if turn > 0 else -1.0
        centre = a + sign * r * np.array((-u[1], u[0]))
        phi0 = math.atan2(a[1] - centre[1], a[0] - centre[0])
        n_arc = max(1, int(math.ceil(math.degrees(abs(turn)) / 3.0)))
        for k in range(n_arc + 1):
            phi = phi0 + sign * abs(turn) * k / n_arc
            cur.append(centre + r * np.array((math.cos(phi), math.sin(phi))))
    cur.append(pts[-1])
    pieces.append(np.array(cur))
    return pieces


def _wipe_piece(
    run: _Run,
    pts: np.ndarray,
    z: float,
    turn: _Turn,
    f_set: float,
    speed: float,
    accel: float,
    post: np.ndarray | None,
    f_fric: float,
) -> None:
    """Slide along one polyline piece with a trapezoidal speed profile, pressing ``f_set``.

    ``f_fric`` [N] is the expected sliding friction, fed forward along the path direction.
    """
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate(([0.0], np.cumsum(seg_len)))
    units = (seg / seg_len[:, None]).tolist()
    starts = pts[:-1].tolist()
    profile = trapezoid(float(cum[-1]), speed, accel)
    n_steps = int(math.ceil(profile.duration_s / run.dt))  # type: ignore[attr-defined]
    last = len(seg_len) - 1
    i = 0
    for k in range(1, n_steps + 1):
        s, ds, dds = profile(k * run.dt)
        while i < last and s > cum[i + 1]:
            i += 1
        ux, uy = units[i]
        r = s - float(cum[i])
        ff = f_fric * min(1.0, ds / 0.005)
        rot, w_rot = turn.at(run.k * run.dt)
        run.step(
            CartesianTarget.trusted(
                np.array((starts[i][0] + r * ux, starts[i][1] + r * uy, z)),
                rot,
                velocity_mps=np.array((ds * ux, ds * uy, 0.0)),
                angular_velocity_radps=w_rot,
                acceleration_mps2=np.array((dds * ux, dds * uy, 0.0)),
                force_n=f_set,
                posture_q=post,
                force_ff_n=np.array((ff * ux, ff * uy, 0.0)),
            ),
            record_force=True,
        )


def ascend(
    world: World,
    controller: HybridController,
    height_m: float,
    *,
    max_speed_mps: float = 0.2,
    release_s: float = 0.1,
    rotation: np.ndarray | None = None,
    position_tol_m: float = 2e-3,
    orientation_tol_deg: float = 1.0,
    speed_tol_mps: float = 5e-3,
    settle_timeout_s: float = 1.0,
    posture_q: np.ndarray | None = None,
    trace_every: int = 10,
) -> SkillMetrics:
    """Lift the sponge straight up by ``height_m``, leaving contact.

    If the sponge presses on a surface, the force setpoint first ramps from the measured
    force to zero over ``release_s`` (so leaving contact does not kick the arm); then the
    tool rises along a minimum-jerk path and settles like :func:`move_to`.

    Args:
        world: The simulated world.
        controller: The hybrid controller.
        height_m: How far to rise above the current tool position [m] (> 0).
        max_speed_mps: Peak rising speed [m/s].
        release_s: Duration of the force ramp-down [s].
        rotation: Tool orientation to hold; default the current heading, sponge flat.
        position_tol_m: Settling tolerance on position [m].
        orientation_tol_deg: Settling tolerance on orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        settle_timeout_s: Time allowed after the path to settle [s].
        posture_q: Null-space posture (7,) [rad]; default the joints at the start.
        trace_every: Keep every n-th step in the trace.

    Returns:
        The skill's metrics.

    Raises:
        InvalidArgument: Bad height or speed.
        ExecutionFailed: Still in contact at the top, or not settled in time.
    """
    h = _positive("height_m", height_m)
    v_max = _positive("max_speed_mps", max_speed_mps)
    run = _Run(world, controller, "ascend", trace_every=trace_every)
    post = _posture(posture_q, run.state.q)
    rot = flat_rotation(run.state.tip_rotation) if rotation is None else _check_rotation(rotation)
    start = run.state.tip_position_m.copy()
    f0 = run.force_n
    if f0 > 0.0 and release_s > 0.0:
        controller.reset()
        n_rel = max(1, int(math.ceil(release_s / run.dt)))
        for k in range(1, n_rel + 1):
            s, _, _ = min_jerk(k / n_rel)
            run.step(CartesianTarget.trusted(start, rot, force_n=f0 * (1.0 - s), posture_q=post))
    p0 = run.state.tip_position_m.copy()
    goal = start + np.array((0.0, 0.0, h))
    goal[:2] = start[:2]
    dp = goal - p0
    duration = max(1.875 * _norm3(dp) / v_max, 0.3)
    for k in range(1, int(math.ceil(duration / run.dt)) + 1):
        s, ds, dds = min_jerk(k * run.dt / duration)
        run.step(
            CartesianTarget.trusted(
                p0 + s * dp, rot, velocity_mps=(ds / duration) * dp,
                acceleration_mps2=(dds / duration**2) * dp, posture_q=post,
            )
        )
    hold = CartesianTarget(goal, rot, posture_q=post)
    for _ in range(int(math.ceil(settle_timeout_s / run.dt)) + 1):
        if run.force_n == 0.0 and _settled(
            run, goal, rot, position_tol_m, orientation_tol_deg, speed_tol_mps
        ):
            return run.finish(goal, rot)
        run.step(hold)
    pe, re = run.pose_error(goal, rot)
    raise run.fail(
        f"ascend did not settle within {settle_timeout_s:g} s (force {run.force_n:.2f} N, "
        f"position error {1e3 * pe:.1f} mm, orientation error {re:.2f} deg)"
    )
