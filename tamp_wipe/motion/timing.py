"""Time parameterization of a joint path within joint velocity and acceleration limits.

1. Path: the waypoints joined by straight segments, each interior corner replaced by a
   circular arc tangent to both segments whose distance from the corner is at most
   ``max_deviation_rad`` (the blend of Kunz & Stilman, "Time-optimal trajectory generation
   for path following with bounded acceleration and velocity", RSS 2012). With
   ``max_deviation_rad = 0`` the path is followed exactly and the arm stops at each corner.
   The path is parameterized by its joint-space arc length s.
2. Timing: time-optimal s(t) on a grid of s (a discretized TOPP, as in TOPP-RA): a
   backward pass computes, per grid point, the largest squared path speed x = (ds/dt)^2
   from which the end can still be reached at rest; a forward pass then accelerates as hard
   as the joint limits and that bound allow. Path acceleration u = d^2s/dt^2 is constant
   per grid interval, and every joint's |dq| <= v_max and |ddq| <= a_max are imposed at
   both ends of each interval (they are linear in u there), so they hold exactly at the
   grid points and to O(grid step) on arcs between them.
3. Sampling at ``dt_s``: (t, q, dq, ddq), starting and ending at rest.

Limits default to the robot's (:attr:`~tamp_wipe.robots.RobotDescription.velocity_limits_rad_s`
and :attr:`~tamp_wipe.robots.RobotDescription.acceleration_limits_rad_s2`), scaled by
``velocity_scale`` and ``acceleration_scale``; the planner works with 99 % of them so that
sampling never rounds past a limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.robots import RobotDescription, default_robot

_MARGIN = 0.99
_EPS = 1e-12
_ARC_STEP_RAD = 0.02


@dataclass(frozen=True, slots=True)
class TimingConfig:
    """Time-parameterization settings.

    Attributes:
        velocity_scale: Fraction of the joint velocity limits to use.
        acceleration_scale: Fraction of the joint acceleration limits to use.
        max_deviation_rad: Largest distance of a corner blend from its corner [rad].
            0 (default) follows the path exactly, stopping at each corner: the planner
            checked the straight segments only, and a blend leaves them (by up to
            L * max_deviation_rad in the workspace, L = the collision world's
            ``max_point_speed_m_per_rad``); check the samples when you blend.
        grid_step_rad: Largest arc-length step of the timing grid on straight segments
            [rad] (arcs get a finer grid: the tangent turns at most 0.02 rad per step).
        dt_s: Sampling period of the output [s].
    """

    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    max_deviation_rad: float = 0.0
    grid_step_rad: float = 0.01
    dt_s: float = 0.001

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in ("velocity_scale", "acceleration_scale", "grid_step_rad", "dt_s"):
            v = getattr(self, name)
            if not (v > 0.0 and math.isfinite(v)):
                raise InvalidArgument(f"TimingConfig: {name} must be positive, got {v!r}")
        if not (self.max_deviation_rad >= 0.0 and math.isfinite(self.max_deviation_rad)):
            raise InvalidArgument(
                f"TimingConfig: max_deviation_rad must be >= 0, got {self.max_deviation_rad!r}"
            )


class JointTrajectory(NamedTuple):
    """A timed joint trajectory sampled at a fixed period.

    Attributes:
        t_s: Sample times (T,) from 0 to the duration [s].
        q: Joint positions (T, n) [rad].
        dq: Joint velocities (T, n) [rad/s].
        ddq: Joint accelerations (T, n) [rad/s^2].
    """

    t_s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray

    @property
    def duration_s(self) -> float:
        """Time from start to end [s]."""
        return float(self.t_s[-1])


class _Segment(NamedTuple):
    """A line (r = 0: q = a + s * x) or an arc (q = a + r (cos(s/r) x + sin(s/r) y))."""

    a: np.ndarray
    x: np.ndarray
    y: np.ndarray
    r: float
    length: float

    def eval(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q', q'' at local arc lengths ``s`` (m,), each (m, n)."""
        s = s[:, None]
        if self.r == 0.0:
            tangent = np.broadcast_to(self.x, (s.shape[0], self.x.size))
            return self.a + s * self.x, tangent, np.zeros((s.shape[0], self.x.size))
        c, sn = np.cos(s / self.r), np.sin(s / self.r)
        radial = c * self.x + sn * self.y
        return self.a + self.r * radial, -sn * self.x + c * self.y, -radial / self.r


def _build_path(waypoints: np.ndarray, max_dev: float) -> tuple[list[_Segment], list[bool]]:
    """Segments (lines and blends) through the waypoints; per segment end, whether to stop."""
    # drop repeated points and interior points on a straight line
    pts = [waypoints[0]]
    for p in waypoints[1:]:
        if np.linalg.norm(p - pts[-1]) > 1e-9:
            pts.append(p)
    keep = [pts[0]]
    for k in range(1, len(pts) - 1):
        d1 = pts[k] - keep[-1]
        d2 = pts[k + 1] - pts[k]
        cosang = float(d1 @ d2) / (np.linalg.norm(d1) * np.linalg.norm(d2))
        if cosang < 1.0 - 1e-10:
            keep.append(pts[k])
    if len(pts) > 1:
        keep.append(pts[-1])
    pts = keep
    if len(pts) < 2:
        return [], []
    seg_len = [float(np.linalg.norm(b - a)) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    dirs = [(b - a) / n for a, b, n in zip(pts[:-1], pts[1:], seg_len, strict=True)]
    # blend length l_k at each interior corner k (1..len-2)
    blends: dict[int, tuple[float, float]] = {}
    for k in range(1, len(pts) - 1):
        d1, d2 = dirs[k - 1], dirs[k]
        alpha = math.acos(max(-1.0, min(1.0, float(d1 @ d2))))
        if max_dev <= 0.0 or alpha > math.pi - 1e-6:
            continue
        half = 0.5 * alpha
        ell = min(
            0.5 * seg_len[k - 1],
            0.5 * seg_len[k],
            max_dev * math.sin(half) / (1.0 - math.cos(half)),
        )
        blends[k] = (ell, alpha)
    segs: list[_Segment] = []
    stops: list[bool] = []
    start = pts[0]
    for k in range(1, len(pts)):
        end = pts[k]
        if k in blends:
            ell, alpha = blends[k]
            d1, d2 = dirs[k - 1], dirs[k]
            arc_start, arc_end = end - ell * d1, end + ell * d2
            line = float(np.linalg.norm(arc_start - start))
            if line > 1e-12:
                segs.append(_Segment(start, dirs[k - 1], dirs[k - 1], 0.0, line))
                stops.append(False)
            r = ell / math.tan(0.5 * alpha)
            bis = (d2 - d1) / np.linalg.norm(d2 - d1)
            center = end + bis * (r / math.cos(0.5 * alpha))
            x = (arc_start - center) / r
            segs.append(_Segment(center, x, d1, r, r * alpha))
            stops.append(False)
            start = arc_end
        else:
            line = float(np.linalg.norm(end - start))
            if line > 1e-12:
                segs.append(_Segment(start, dirs[k - 1], dirs[k - 1], 0.0, line))
                stops.append(True)
            start = end
    stops[-1] = True
    return segs, stops


def time_parameterize(
    waypoints: np.ndarray,
    config: TimingConfig | None = None,
    *,
    velocity_limits_rad_s: np.ndarray | None = None,
    acceleration_limits_rad_s2: np.ndarray | None = None,
    robot: RobotDescription | None = None,
) -> JointTrajectory:
    """Time a joint path from rest to rest within joint velocity and acceleration limits.

    Args:
        waypoints: (M, n) joint positions to pass [rad] (e.g. ``MotionPlan.waypoints``).
        config: Blending, grid and sampling settings.
        velocity_limits_rad_s: Per-joint speed limits (n,) [rad/s]; default the robot's.
        acceleration_limits_rad_s2: Per-joint acceleration limits (n,) [rad/s^2]; default
            the robot's.
        robot: Whose limits are the defaults (default :func:`~tamp_wipe.robots.default_robot`).

    Returns:
        The sampled trajectory; a single sample at t = 0 if all waypoints coincide.

    Raises:
        InvalidArgument: Waypoints or limits of the wrong shape, or non-positive limits.
    """
    cfg = config if config is not None else TimingConfig()
    wps = np.asarray(waypoints, dtype=float)
    if wps.ndim != 2 or wps.shape[0] < 1 or not np.all(np.isfinite(wps)):
        raise InvalidArgument(f"waypoints must be a finite (M, n) array, got shape {wps.shape}")
    n = wps.shape[1]
    rb = robot if robot is not None else default_robot()
    v_lim = _limits(velocity_limits_rad_s, rb.velocity_limits_rad_s, n, "velocity")
    a_lim = _limits(acceleration_limits_rad_s2, rb.acceleration_limits_rad_s2, n, "accel")
    v_lim = v_lim * cfg.velocity_scale * _MARGIN
    a_lim = a_lim * cfg.acceleration_scale * _MARGIN

    segs, stops = _build_path(wps, cfg.max_deviation_rad)
    if not segs:
        z = np.zeros((1, n))
        return JointTrajectory(np.zeros(1), wps[:1].copy(), z, z.copy())

    # grid: per segment, equal steps no longer than grid_step_rad (>= 4 on arcs)
    seg_id, s_loc0, s_loc1, ds, stop_after = [], [], [], [], []
    for m, (sg, stop) in enumerate(zip(segs, stops, strict=True)):
        k = math.ceil(sg.length / cfg.grid_step_rad)
        if sg.r > 0.0:  # the tangent turns by at most _ARC_STEP_RAD per interval
            k = max(k, 4, math.ceil(sg.length / sg.r / _ARC_STEP_RAD))
        k = max(k, 1)
        edges = np.linspace(0.0, sg.length, k + 1)
        seg_id += [m] * k
        s_loc0 += list(edges[:-1])
        s_loc1 += list(edges[1:])
        ds += list(np.diff(edges))
        stop_after += [False] * (k - 1) + [stop]
    seg_id_a = np.array(seg_id)
    s0, s1, h = np.array(s_loc0), np.array(s_loc1), np.array(ds)
    K = len(h)  # intervals; grid points 0..K
    dqL = np.empty((K, n))
    ddqL = np.empty((K, n))
    dqR = np.empty((K, n))
    ddqR = np.empty((K, n))
    for m, sg in enumerate(segs):
        idx = np.nonzero(seg_id_a == m)[0]
        _, dqL[idx], ddqL[idx] = sg.eval(s0[idx])
        _, dqR[idx], ddqR[idx] = sg.eval(s1[idx])

    # velocity bound on x = sdot^2 at each grid point (both sides of it)
    def x_vel(dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        with np.errstate(divide="ignore"):
            xv = np.min((v_lim / np.maximum(np.abs(dq), _EPS)) ** 2, axis=1)
            # where q' = 0 the acceleration bound |q'' x| <= a gives x <= a / |q''|
            xa = np.min(a_lim / np.maximum(np.abs(ddq), _EPS), axis=1)
        return np.minimum(xv, xa)

    xmax = np.full(K + 1, np.inf)
    xmax[:-1] = np.minimum(xmax[:-1], x_vel(dqL, ddqL))
    xmax[1:] = np.minimum(xmax[1:], x_vel(dqR, ddqR))
    xmax[0] = xmax[-1] = 0.0
    xmax[1:][np.array(stop_after)] = 0.0

    # constraints of interval k on (u, x_k): -a <= A u + B x_k <= a, rows L and R
    A = np.concatenate((dqL, dqR + 2.0 * h[:, None] * ddqR), axis=1)  # (K, 2n)
    B = np.concatenate((ddqL, ddqR), axis=1)
    a2 = np.concatenate((a_lim, a_lim))

    def u_bounds(k: int, x: float, x_next_max: float) -> tuple[float, float]:
        Ak, Bk = A[k], B[k]
        big = np.abs(Ak) > _EPS
        lo1 = (-a2[big] - Bk[big] * x) / Ak[big]
        hi1 = (a2[big] - Bk[big] * x) / Ak[big]
        lo = np.minimum(lo1, hi1)
        hi = np.maximum(lo1, hi1)
        u_lo = max(float(lo.max()) if lo.size else -np.inf, -x / (2.0 * h[k]))
        u_hi = min(float(hi.min()) if hi.size else np.inf, (x_next_max - x) / (2.0 * h[k]))
        return u_lo, u_hi

    def x_controllable(k: int, x_next_max: float) -> float:
        """Largest x at grid point k with an admissible u reaching [0, x_next_max]."""
        Ak, Bk = A[k], B[k]
        big = np.abs(Ak) > _EPS
        # u >= alpha + beta x  and  u <= gamma + delta x
        inv = 1.0 / Ak[big]
        l_a = np.where(inv > 0, -a2[big] * inv, a2[big] * inv)
        u_a = np.where(inv > 0, a2[big] * inv, -a2[big] * inv)
        bx = -Bk[big] * inv
        alpha = np.concatenate((l_a, [0.0]))
        beta = np.concatenate((bx, [-1.0 / (2.0 * h[k])]))
        gamma = np.concatenate((u_a, [x_next_max / (2.0 * h[k])]))
        delta = np.concatenate((bx, [-1.0 / (2.0 * h[k])]))
        coef = beta[:, None] - delta[None, :]
        rhs = gamma[None, :] - alpha[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            cand = np.where(coef > _EPS, rhs / coef, np.inf)
        x = min(float(xmax[k]), float(cand.min()))
        small = ~big  # rows with A = 0 bound x directly
        if np.any(small & (np.abs(Bk) > _EPS)):
            x = min(x, float(np.min(a2[small] / np.maximum(np.abs(Bk[small]), _EPS))))
        return max(x, 0.0)

    X = np.zeros(K + 1)
    for k in range(K - 1, -1, -1):
        X[k] = x_controllable(k, X[k + 1])

    x = np.zeros(K + 1)
    u = np.zeros(K)
    for k in range(K):
        u_lo, u_hi = u_bounds(k, x[k], X[k + 1])
        uk = u_hi if u_hi >= u_lo else u_lo  # u_hi < u_lo only from rounding
        x[k + 1] = min(max(x[k] + 2.0 * h[k] * uk, 0.0), X[k + 1])
        u[k] = (x[k + 1] - x[k]) / (2.0 * h[k])
    sd = np.sqrt(x)
    dt_int = 2.0 * h / np.maximum(sd[:-1] + sd[1:], _EPS)
    T = np.concatenate(([0.0], np.cumsum(dt_int)))

    n_samples = int(math.floor(T[-1] / cfg.dt_s)) + 1
    t = np.arange(n_samples) * cfg.dt_s
    if t[-1] < T[-1] - 1e-12:
        t = np.append(t, T[-1])
    ks = np.clip(np.searchsorted(T, t, side="right") - 1, 0, K - 1)
    tau = t - T[ks]
    sdot = np.maximum(sd[ks] + u[ks] * tau, 0.0)
    s_in = np.minimum(s0[ks] + sd[ks] * tau + 0.5 * u[ks] * tau**2, s1[ks])
    q = np.empty((len(t), n))
    dq = np.empty((len(t), n))
    ddq = np.empty((len(t), n))
    seg_k = seg_id_a[ks]
    for m, sg in enumerate(segs):
        idx = np.nonzero(seg_k == m)[0]
        if idx.size == 0:
            continue
        qm, d1, d2 = sg.eval(s_in[idx])
        q[idx] = qm
        dq[idx] = d1 * sdot[idx, None]
        ddq[idx] = d1 * u[ks[idx], None] + d2 * (sdot[idx] ** 2)[:, None]
    q[-1] = wps[-1]
    dq[-1] = 0.0
    ddq[-1] = 0.0
    return JointTrajectory(t, q, dq, ddq)


def _limits(value: np.ndarray | None, default: np.ndarray, n: int, what: str) -> np.ndarray:
    v = np.asarray(default if value is None else value, dtype=float).reshape(-1)
    if v.shape != (n,) or not np.all(v > 0.0) or not np.all(np.isfinite(v)):
        raise InvalidArgument(f"{what} limits must be {n} positive numbers, got {v!r}")
    return v
