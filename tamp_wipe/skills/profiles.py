"""Time profiles of the skills: minimum-jerk, speed along a path within limits, cubic Hermite joint paths."""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from tamp_wipe.core.errors import InvalidArgument

MIN_JERK_PEAK_RATE = 1.875
"""Peak of ds/dtau of the minimum-jerk profile (at tau = 0.5) [-]."""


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


def min_jerk_duration_s(distance: float, peak_speed: float) -> float:
    """Duration of a minimum-jerk motion over ``distance`` that peaks at ``peak_speed`` [s].

    Args:
        distance: Distance to cover [m] or angle to turn [rad].
        peak_speed: Highest speed on the way [m/s] or [rad/s] (> 0).
    """
    return MIN_JERK_PEAK_RATE * distance / peak_speed


def min_jerk_ramp(duration_s: float, period_s: float) -> Iterator[float]:
    """The minimum-jerk fraction s at the end of each control period of a ramp, rising to 1.

    Args:
        duration_s: Length of the ramp [s] (at least one period is taken).
        period_s: Control period [s] (> 0).

    Yields:
        s in (0, 1], one value per period; the last is 1.
    """
    n = max(1, int(math.ceil(duration_s / period_s)))
    for k in range(1, n + 1):
        yield min_jerk(k / n)[0]


@dataclass(frozen=True, slots=True)
class PathProfile:
    """A speed profile along a path from rest to rest; call it with a time.

    The speed is given at arc lengths ``s_m``; between two of them the acceleration is
    constant (the speed squared is linear in arc length), so the profile is exact at the
    grid points and covers every interval in the time its end speeds imply.

    Attributes:
        s_m: Arc lengths of the grid (N,), increasing from 0 [m].
        v_mps: Speed at each grid point (N,), 0 at both ends [m/s].
        t_s: Time at each grid point (N,), from 0 [s].
        duration_s: The profile's length [s].
    """

    s_m: tuple[float, ...]
    v_mps: tuple[float, ...]
    t_s: tuple[float, ...]
    duration_s: float

    def __call__(self, t: float) -> tuple[float, float, float]:
        """``(s [m], ds/dt [m/s], d2s/dt2 [m/s^2])`` at time ``t`` [s]; the end after it."""
        t_s = self.t_s
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t >= self.duration_s:
            return self.s_m[-1], 0.0, 0.0
        k = min(bisect_right(t_s, t) - 1, len(t_s) - 2)
        v0, v1 = self.v_mps[k], self.v_mps[k + 1]
        h = t_s[k + 1] - t_s[k]
        a = (v1 - v0) / h
        tau = t - t_s[k]
        return self.s_m[k] + v0 * tau + 0.5 * a * tau * tau, v0 + a * tau, a

    def speed_at(self, s_m: float) -> float:
        """The profile's speed where it has slid ``s_m`` [m/s]."""
        s = self.s_m
        if s_m <= 0.0 or s_m >= s[-1]:
            return 0.0
        k = min(bisect_right(s, s_m) - 1, len(s) - 2)
        v0, v1 = self.v_mps[k], self.v_mps[k + 1]
        u = (s_m - s[k]) / (s[k + 1] - s[k])
        return math.sqrt(max(0.0, v0 * v0 + u * (v1 * v1 - v0 * v0)))


JERK_STEPS = 10
"""Grid points :func:`path_profile` adds along a jerk-limited start and stop (each side)."""


def path_profile(
    s_m: np.ndarray, v_limit_mps: np.ndarray, a_max_mps2: float, jerk_mps3: float = math.inf
) -> PathProfile:
    """The fastest speed profile along a path within per-point speed limits, from rest to rest.

    A forward pass accelerates at ``a_max_mps2`` until a limit is met, a backward pass
    brakes at ``a_max_mps2`` into every limit ahead (the speed squared changes by at most
    ``2 a_max ds`` per interval), so the speed never exceeds ``v_limit_mps`` at a grid point
    and the tangential acceleration never exceeds ``a_max_mps2``. With a finite
    ``jerk_mps3`` the speed near both ends also stays below that of a constant-jerk start
    from rest, ``v = (J / 2) (6 s / J)^(2/3)``, on :data:`JERK_STEPS` grid points added
    along it, so the sponge breaks away and comes to rest with the acceleration built up in
    steps of a tenth (not in one step).

    Args:
        s_m: Arc lengths of the grid (N,), increasing, from 0 [m] (N >= 2; two points get
            their midpoint, with the larger of their limits).
        v_limit_mps: Speed limit at each grid point (N,) (> 0 inside; the ends are 0) [m/s].
        a_max_mps2: Tangential acceleration and deceleration limit (> 0) [m/s^2].
        jerk_mps3: Jerk of the start from rest and of the stop (> 0) [m/s^3].

    Returns:
        The profile.

    Raises:
        InvalidArgument: ``s_m`` does not increase from 0.
    """
    s = np.asarray(s_m, dtype=float)
    if s.ndim != 1 or len(s) < 2 or s[0] != 0.0 or not np.all(np.diff(s) > 0.0):
        raise InvalidArgument("s_m must increase from 0, with at least two points")
    v = np.asarray(v_limit_mps, dtype=float).copy()
    if len(s) == 2:  # from rest to rest needs a point to turn from speeding up to braking
        s, v = np.array((s[0], 0.5 * (s[0] + s[1]), s[1])), np.array((v[0], max(v[0], v[1]), v[1]))
    v[0] = v[-1] = 0.0
    if math.isfinite(jerk_mps3):
        # Grid points along the constant-jerk start (and stop) up to full acceleration, so
        # the acceleration builds up in ten steps instead of one.
        t_ramp = (a_max_mps2 / jerk_mps3) * np.arange(1, JERK_STEPS + 1) / JERK_STEPS
        near = jerk_mps3 * t_ramp**3 / 6.0
        near = near[near < 0.5 * s[-1]]
        extra = np.concatenate((near, s[-1] - near))
        grid = np.union1d(s, extra)
        v = np.interp(grid, s, v)
        v[0] = v[-1] = 0.0
        s = grid
        from_end = np.minimum(s, s[-1] - s)
        v = np.minimum(v, 0.5 * jerk_mps3 * np.cbrt(6.0 * from_end / jerk_mps3) ** 2)
    ds2 = 2.0 * a_max_mps2 * np.diff(s)
    v2 = v * v
    for k in range(len(s) - 1):
        v2[k + 1] = min(v2[k + 1], v2[k] + ds2[k])
    for k in range(len(s) - 2, -1, -1):
        v2[k] = min(v2[k], v2[k + 1] + ds2[k])
    v = np.sqrt(v2)
    dt = 2.0 * np.diff(s) / np.maximum(v[:-1] + v[1:], 1e-12)
    t = np.concatenate(([0.0], np.cumsum(dt)))
    return PathProfile(tuple(s.tolist()), tuple(v.tolist()), tuple(t.tolist()), float(t[-1]))


def hermite(
    t_s: np.ndarray, q: np.ndarray, dq: np.ndarray, t: float, i: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Cubic Hermite interpolation of a sampled path at one time.

    Args:
        t_s: Sample times (K,), increasing [s].
        q: Positions at the samples (K, n).
        dq: Velocities at the samples (K, n) [1/s].
        t: Time to interpolate at [s]; after ``t_s[-1]`` the last sample (at rest).
        i: Search hint: index of a sample at or before ``t`` (0 to search from the start).

    Returns:
        ``(q(t), dq(t), ddq(t), i)`` with ``i`` the sample the interval starts at, the hint
        for a later time.
    """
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
