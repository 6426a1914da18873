"""The closed loop every skill runs, and the one settle-or-fail loop that ends free motions.

Every skill is a closed loop at the world's timestep: read the robot state, ask the one
:class:`~tamp_wipe.control.hybrid.HybridController` for torques (the target says per axis
what is commanded), step the world, and record what happened (:class:`SkillRun`). The
sponge's measured normal force of the last step is remembered on the controller
(``controller.measured_force_n``) so that the next skill starts with it. A contact skill's
run carries a :class:`~tamp_wipe.skills.guard.ForceGuard`: when the moving mean of the
contact force exceeds its limit, the run backs off and raises
:class:`~tamp_wipe.core.errors.ForceLimit` from :meth:`SkillRun.step`.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.control.so3 import so3_log
from tamp_wipe.control.target import CartesianTarget, JointTarget
from tamp_wipe.core.errors import ExecutionFailed, ForceLimit
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.skills._vec import Z_UP, acos_deg, norm3
from tamp_wipe.skills.guard import ForceGuard, ForceWindow
from tamp_wipe.skills.metrics import SkillMetrics, Trace
from tamp_wipe.skills.plates import PlateTracker
from tamp_wipe.skills.profiles import min_jerk
from tamp_wipe.skills.rotations import flat_rotation

MEAN_WINDOW_S = 0.01
"""Length of the moving mean behind ``max_10ms_n`` when a run has no guard [s]."""


class SkillRun:
    """Steps the world with the controller and records one skill's metrics.

    Attributes:
        world: The world the arm acts in.
        ctrl: The hybrid controller.
        skill: The skill's name (``"move_to"``, ...).
        dt: The control period, a whole number of world timesteps [s].
        state: The robot state after the last control period.
        force_n: Mean measured sponge normal force over the last control period [N].
        force_filt_n: ``force_n`` low-passed with a 5 ms time constant [N].
        k: Control periods stepped so far.
        target: The last target tracked (None before the first step).
        contact_surface: The surface the sponge last pressed on (None before any contact).
        plates: Every plate's largest displacement since the start.
        window: Moving mean of the contact force over every physics step (the guard's
            window, else :data:`MEAN_WINDOW_S`).
        guard: The force guard (None: the run never trips).
        limit_n: The guard's tripping force [N] (inf without a guard).
    """

    def __init__(
        self,
        world: WorldInterface,
        controller: HybridController,
        skill: str,
        *,
        setpoint_n: float = math.nan,
        normal: np.ndarray = Z_UP,
        trace_every: int = 10,
        check_collisions: bool = True,
        guard: ForceGuard | None = None,
        guard_setpoint_n: float | None = None,
    ) -> None:
        """Start recording.

        Args:
            world: The world the arm acts in.
            controller: The hybrid controller.
            skill: The skill's name.
            setpoint_n: Normal force commanded in contact [N] (nan for free motion).
            normal: Outward unit normal of the surface (3,), for tilt and in-plane errors.
            trace_every: Keep every n-th physics step in the trace.
            check_collisions: Record arm-link contacts at every physics step.
            guard: Trip (back off, raise ForceLimit) when the moving-mean contact force
                exceeds the guard's limit for ``guard_setpoint_n``; None: never.
            guard_setpoint_n: The force the guard's limit refers to [N]; default
                ``setpoint_n`` (nan or <= 0: the guard never trips).
        """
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
        self.guard = guard
        window_s = guard.window_s if guard is not None else MEAN_WINDOW_S
        self.window = ForceWindow(int(round(window_s / self.sample_dt)), self.force_n)
        ref = setpoint_n if guard_setpoint_n is None else guard_setpoint_n
        self.limit_n = guard.limit_n(ref) if guard is not None and guard.enabled else math.inf
        self.guard_setpoint_n = ref
        self.samples: list[float] = []
        self.collisions: dict[tuple[str, str], None] = {}
        self.t0_sim = float(world.time_s)
        self.t0_wall = time.perf_counter()
        self.plates = PlateTracker(world.plate_positions())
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

    def step(self, target: CartesianTarget | JointTarget, record_force: bool = False) -> None:
        """Track ``target`` for one control period (``substeps`` physics steps, torque held).

        The controller then sees the mean contact force of the period (a force sensor
        averaging at the control rate); every physics step's force is a sample.
        Afterwards ``self.state`` is the new state.

        Args:
            target: What to track.
            record_force: Keep every physics step's force as a sample of the force phase.
        """
        world = self.world
        self.target = target
        tau = self.ctrl.torque(self.state, target, self.force_n, self.dt)
        f_sum = 0.0
        win = self.window
        peak = 0.0
        for _ in range(self.substeps):
            c = world.step(tau)
            f = float(c.normal_force_n)
            f_sum += f
            m = win.add(f)
            if m > peak:
                peak = m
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
            if self.plates.tracking:
                self.plates.update(world.plate_positions())
        if peak > self.limit_n:
            self._trip(peak)

    def _trip(self, force_n: float) -> None:
        """The guard tripped at ``force_n`` (moving mean) [N]: back off, lift, raise ForceLimit."""
        guard = self.guard
        if guard is None:  # only a guarded run has a finite limit
            return
        limit, self.limit_n = self.limit_n, math.inf  # the back-off itself never trips
        where = self.state.tip_position_m.copy()
        when = float(self.world.time_s)
        surface = self.contact_surface
        self._back_off(guard.lift_m, guard.lift_s)
        on = f" on {surface}" if surface is not None else ""
        raise ForceLimit(
            f"{self.skill}{on}: contact force {force_n:.1f} N ({1e3 * guard.window_s:g} ms mean) "
            f"over the {limit:.1f} N limit at t = {when:.3f} s, tool at "
            f"{np.round(where, 3).tolist()} m; backed off {1e3 * guard.lift_m:.0f} mm",
            info={
                "skill": self.skill,
                "metrics": self.finish(),
                "surface": surface,
                "position_m": where.tolist(),
                "time_s": when,
                "force_n": force_n,
                "limit_n": limit,
                "setpoint_n": self.guard_setpoint_n,
            },
        )

    def _back_off(self, lift_m: float, lift_s: float) -> None:
        """Drop the force control at once and raise the tool ``lift_m`` along the normal.

        The tool holds its place in the plane and its orientation (the sponge flat), follows
        a minimum-jerk lift over ``lift_s`` in free motion, then holds the top for up to
        ``lift_s`` more until it is out of contact and slow.
        """
        self.ctrl.reset()
        tgt = self.target
        rot = flat_rotation(self.state.tip_rotation, self.normal)
        post = tgt.posture_q if isinstance(tgt, CartesianTarget) else None
        p0 = self.state.tip_position_m.copy()
        dp = lift_m * self.normal
        n = max(1, int(math.ceil(lift_s / self.dt)))
        for k in range(1, n + 1):
            s, ds, dds = min_jerk(k / n)
            self.step(
                CartesianTarget.trusted(
                    p0 + s * dp, rot, velocity_mps=(ds / lift_s) * dp,
                    acceleration_mps2=(dds / lift_s**2) * dp, posture_q=post,
                )
            )
        hold = CartesianTarget.trusted(p0 + dp, rot, posture_q=post)
        for _ in range(n):
            if self.force_n == 0.0 and norm3(self.state.tip_twist[:3]) < 5e-3:
                break
            self.step(hold)

    def pose_error(self, position_m: np.ndarray, rotation: np.ndarray) -> tuple[float, float]:
        """Current (position error [m], orientation error [deg]) to a pose."""
        s = self.state
        return norm3(position_m - s.tip_position_m), math.degrees(
            norm3(so3_log(rotation @ s.tip_rotation.T))
        )

    def tip_speed(self) -> tuple[float, float]:
        """Current (linear [m/s], angular [rad/s]) tool speed."""
        tw = self.state.tip_twist
        return norm3(tw[:3]), norm3(tw[3:])

    def finish(
        self, position_m: np.ndarray | None = None, rotation: np.ndarray | None = None
    ) -> SkillMetrics:
        """Close the record and build the metrics.

        Args:
            position_m: Goal tool position (3,) for the final error [m]; default the last
                target's (in contact: the error in the surface plane).
            rotation: Goal tool orientation (3, 3) for the final error; default the last
                target's.
        """
        self.ctrl.measured_force_n = self.force_n
        world = self.world
        self.plates.update(world.plate_positions())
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
            pos_err = norm3(e - float(e @ self.normal) * self.normal)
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
            max_tilt_deg=acos_deg(self.min_cos_tilt),
            max_tilt_contact_deg=acos_deg(self.min_cos_tilt_contact),
            max_tracking_error_m=self.max_track,
            max_orientation_error_deg=acos_deg(0.5 * (self.min_trace_rot - 1.0)),
            contact_length_m=self.contact_len,
            free_length_m=self.free_len,
            arm_collisions=tuple(self.collisions),
            plate_displacement_m=self.plates.displacement_m,
            final_position_error_m=pos_err,
            final_orientation_error_deg=rot_err,
            trace=Trace(np.array(self.trace_t), np.array(self.trace_f), tp),
            max_10ms_n=self.window.peak_n,
        )

    def fail(self, message: str, **info: Any) -> ExecutionFailed:
        """An ExecutionFailed carrying the metrics so far (and ``info``), to raise."""
        return ExecutionFailed(message, info={"skill": self.skill, "metrics": self.finish(), **info})


def settle(
    run: SkillRun,
    hold: CartesianTarget | JointTarget,
    position_tol_m: float,
    orientation_tol_deg: float,
    speed_tol_mps: float,
    timeout_s: float,
    *,
    out_of_contact: bool = False,
) -> SkillMetrics:
    """Hold ``hold`` until the tool has settled at its pose, then finish the skill.

    Settled: position error < ``position_tol_m``, orientation error < ``orientation_tol_deg``,
    speed < ``speed_tol_mps`` and angular speed < ``10 * speed_tol_mps`` rad/s.

    Args:
        run: The skill's loop.
        hold: The target to hold; its pose is the goal.
        position_tol_m: Settling tolerance on position [m].
        orientation_tol_deg: Settling tolerance on orientation [deg].
        speed_tol_mps: Settling tolerance on tool speed [m/s].
        timeout_s: Longest time to hold [s].
        out_of_contact: Settled also requires no sponge force in the last control period.

    Returns:
        The skill's metrics, final errors against the goal.

    Raises:
        ExecutionFailed: Not settled within ``timeout_s``.
    """
    goal_p, goal_r = hold.position_m, hold.rotation
    for _ in range(int(math.ceil(timeout_s / run.dt)) + 1):
        if (not out_of_contact or run.force_n == 0.0) and _settled(
            run, goal_p, goal_r, position_tol_m, orientation_tol_deg, speed_tol_mps
        ):
            return run.finish(goal_p, goal_r)
        run.step(hold)
    pe, re = run.pose_error(goal_p, goal_r)
    force = f"force {run.force_n:.2f} N, " if out_of_contact else ""
    raise run.fail(
        f"{run.skill} did not settle within {timeout_s:g} s ({force}"
        f"position error {1e3 * pe:.1f} mm, orientation error {re:.2f} deg)"
    )


def _settled(
    run: SkillRun,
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
