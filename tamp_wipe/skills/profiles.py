"""Time profiles of the skills: minimum-jerk, trapezoidal speed, cubic Hermite joint paths."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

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
class Trapezoid:
    """A trapezoidal (or triangular) velocity profile over a distance; call it with a time.

    Attributes:
        s_total: Distance covered [m].
        a_max: Acceleration and deceleration [m/s^2].
        t_acc: Duration of the acceleration (and of the deceleration) [s].
        t_cruise: Duration at cruise speed (0 for a triangle) [s].
        v_peak: Cruise (or peak) speed [m/s].
        s_acc: Distance covered while accelerating [m].
        duration_s: The profile's length [s].
    """

    s_total: float
    a_max: float
    t_acc: float
    t_cruise: float
    v_peak: float
    s_acc: float
    duration_s: float

    def __call__(self, t: float) -> tuple[float, float, float]:
        """``(s [m], ds/dt [m/s], d2s/dt2 [m/s^2])`` at time ``t`` [s]; s_total after the end."""
        a_max, t_acc = self.a_max, self.t_acc
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t < t_acc:
            return 0.5 * a_max * t * t, a_max * t, a_max
        if t < t_acc + self.t_cruise:
            return self.s_acc + self.v_peak * (t - t_acc), self.v_peak, 0.0
        if t < self.duration_s:
            r = self.duration_s - t
            return self.s_total - 0.5 * a_max * r * r, a_max * r, -a_max
        return self.s_total, 0.0, 0.0


def trapezoid(s_total: float, v_max: float, a_max: float) -> Trapezoid:
    """Trapezoidal (or triangular) velocity profile over a distance.

    Args:
        s_total: Distance to cover (>= 0) [m].
        v_max: Cruise speed (> 0) [m/s].
        a_max: Acceleration and deceleration (> 0) [m/s^2].

    Returns:
        The profile: a function of time t [s] giving (s, ds/dt, d2s/dt2); it holds s_total
        after the end. Its ``duration_s`` attribute is the profile's length [s].
    """
    t_acc = v_max / a_max
    if a_max * t_acc * t_acc >= s_total:  # triangular
        t_acc = math.sqrt(s_total / a_max)
        v_peak, t_cruise = a_max * t_acc, 0.0
    else:
        v_peak, t_cruise = v_max, (s_total - a_max * t_acc * t_acc) / v_max
    return Trapezoid(
        s_total=s_total,
        a_max=a_max,
        t_acc=t_acc,
        t_cruise=t_cruise,
        v_peak=v_peak,
        s_acc=0.5 * a_max * t_acc * t_acc,
        duration_s=2.0 * t_acc + t_cruise,
    )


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
