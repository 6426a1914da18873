"""The skills' motion and settling settings, as the operators pass them (``SolveConfig.skills``).

Each class holds the keyword settings of one skill of :mod:`tamp_wipe.skills`, with the
skill's own defaults (``tests/test_api_settings.py`` checks that they agree with the
signatures); :meth:`kwargs` gives them to the call. What an operator decides per call (the
pose, the force setpoint, the sliding speed ``SolveConfig.wipe_speed_mps``, the guard) is
not here. The field documentation is the skill's (``help(tamp_wipe.skills.descend)``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from tamp_wipe.core.errors import InvalidArgument


class _Settings:
    """Validation and the keyword arguments shared by the settings classes below."""

    __slots__ = ()

    def __post_init__(self) -> None:
        """Every setting is a finite number >= 0 (speeds and times > 0)."""
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            zero_ok = f.name in ("slow_zone_m",)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v < 0.0 or (v == 0.0 and not zero_ok):
                kind = "finite and >= 0" if zero_ok else "finite and > 0"
                raise InvalidArgument(f"skills: {type(self).__name__}.{f.name} must be {kind}, got {v!r}")

    def kwargs(self) -> dict[str, Any]:
        """The settings as keyword arguments of the skill."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]


@dataclass(frozen=True, slots=True)
class DescendSettings(_Settings):
    """:func:`tamp_wipe.skills.descend`: speeds down to the surface, the force ramp, settling."""

    speed_mps: float = 0.2
    contact_speed_mps: float = 0.005
    slow_zone_m: float = 0.003
    touch_speed_mps: float = 0.0015
    touch_reference_n: float = 5.0
    contact_fraction: float = 0.2
    ramp_s: float = 0.05
    max_overshoot_m: float = 0.02
    settle_s: float = 0.1
    force_tol: float = 0.05
    settle_timeout_s: float = 1.0


@dataclass(frozen=True, slots=True)
class WipeSettings(_Settings):
    """:func:`tamp_wipe.skills.wipe`: acceleration, corners, turning, settling (the speed is the loop's)."""

    accel_mps2: float = 0.8
    jerk_mps3: float = 8.0
    lateral_accel_mps2: float = 2.0
    corner_radius_m: float = 0.01
    stop_turn_deg: float = 120.0
    max_angular_speed_radps: float = 0.5
    settle_tol_m: float = 5e-3
    settle_tol_deg: float = 2.0
    settle_timeout_s: float = 0.3


@dataclass(frozen=True, slots=True)
class AscendSettings(_Settings):
    """:func:`tamp_wipe.skills.ascend`: rising speed, force release, settling."""

    max_speed_mps: float = 0.4
    release_s: float = 0.1
    position_tol_m: float = 2e-3
    orientation_tol_deg: float = 1.0
    speed_tol_mps: float = 5e-3
    settle_timeout_s: float = 1.0


@dataclass(frozen=True, slots=True)
class MoveSettings(_Settings):
    """:func:`tamp_wipe.skills.move_to`: Cartesian free moves' peak speeds and settling."""

    max_speed_mps: float = 0.25
    max_angular_speed_radps: float = 1.0
    position_tol_m: float = 2e-3
    orientation_tol_deg: float = 1.0
    speed_tol_mps: float = 5e-3
    settle_timeout_s: float = 2.0


@dataclass(frozen=True, slots=True)
class JointPathSettings(_Settings):
    """:func:`tamp_wipe.skills.follow_joint_path`: settling, start tolerances, FK period."""

    position_tol_m: float = 2e-3
    orientation_tol_deg: float = 1.0
    speed_tol_mps: float = 5e-3
    settle_timeout_s: float = 2.0
    start_tol_m: float = 0.02
    start_tol_rad: float = 0.1
    fk_period_s: float = 0.005


@dataclass(frozen=True, slots=True)
class SkillsConfig:
    """The settings of every skill the wipe operators and the observer run.

    Attributes:
        descend: Pressing down onto a surface.
        wipe: Sliding pressed along the strokes.
        ascend: Lifting off.
        move_to: Cartesian free moves (approach without OMPL, transits between strokes).
        follow_joint_path: Tracking a planned joint path (approach with OMPL, parking for the camera).
    """

    descend: DescendSettings = field(default_factory=DescendSettings)
    wipe: WipeSettings = field(default_factory=WipeSettings)
    ascend: AscendSettings = field(default_factory=AscendSettings)
    move_to: MoveSettings = field(default_factory=MoveSettings)
    follow_joint_path: JointPathSettings = field(default_factory=JointPathSettings)
