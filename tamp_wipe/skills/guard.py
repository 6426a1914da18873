"""The force guard of the contact skills: a moving mean of the contact force against a limit.

Every contact skill (descend, wipe, ascend) watches the sponge's normal force at every
physics step through a :class:`ForceWindow` (the mean over the last ``window_s``, what a
100 Hz force sensor would report). When that mean exceeds ``limit_factor`` times the
skill's setpoint, the skill backs off at once: the force control is dropped, the tool
rises ``lift_m`` straight up, and the skill raises
:class:`~tamp_wipe.core.errors.ForceLimit` saying where and when.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tamp_wipe.core.errors import InvalidArgument


@dataclass(frozen=True, slots=True)
class ForceGuard:
    """When a contact skill gives up pressing, and how it backs off.

    Attributes:
        limit_factor: The limit on the moving-mean contact force, as a multiple of the
            skill's force setpoint [-] (> 1).
        window_s: Length of the moving mean [s] (> 0; at least one physics step).
        lift_m: How far the tool rises when the guard trips [m] (> 0).
        lift_s: Duration of that lift (minimum-jerk) [s] (> 0).
        enabled: False watches and reports the moving mean but never trips.
    """

    limit_factor: float = 2.0
    window_s: float = 0.01
    lift_m: float = 0.03
    lift_s: float = 0.25
    enabled: bool = True

    def __post_init__(self) -> None:
        """Check the limits."""
        if not (math.isfinite(self.limit_factor) and self.limit_factor > 1.0):
            raise InvalidArgument(f"ForceGuard.limit_factor must be > 1, got {self.limit_factor!r}")
        for name in ("window_s", "lift_m", "lift_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidArgument(f"ForceGuard.{name} must be positive and finite, got {v!r}")

    def limit_n(self, setpoint_n: float) -> float:
        """The tripping force for a setpoint [N] (inf for a non-positive or nan setpoint)."""
        if not (setpoint_n > 0.0):
            return math.inf
        return self.limit_factor * float(setpoint_n)


class ForceWindow:
    """Moving mean of the last ``n`` force samples (a ring buffer with a running sum).

    Attributes:
        n: Samples in the window.
        mean_n: Mean of the last ``n`` samples [N].
        peak_n: Largest ``mean_n`` since the start (or the last :meth:`reset_peak`) [N].
    """

    __slots__ = ("n", "_buf", "_i", "_sum", "mean_n", "peak_n")

    def __init__(self, n: int, initial_n: float = 0.0) -> None:
        """An ``n``-sample window, full of ``initial_n`` [N] (the force before the start)."""
        self.n = max(1, int(n))
        f = max(0.0, float(initial_n))
        self._buf = [f] * self.n
        self._i = 0
        self._sum = f * self.n
        self.mean_n = f
        self.peak_n = f

    def add(self, force_n: float) -> float:
        """Take one sample [N]; return the new mean [N]."""
        i = self._i
        self._sum += force_n - self._buf[i]
        self._buf[i] = force_n
        self._i = i + 1 if i + 1 < self.n else 0
        m = self._sum / self.n
        if m < 0.0:  # round-off of the running sum
            m = 0.0
        self.mean_n = m
        if m > self.peak_n:
            self.peak_n = m
        return m

    def reset_peak(self) -> None:
        """Start the peak anew at the current mean."""
        self.peak_n = self.mean_n
