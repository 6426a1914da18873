"""What a skill measured (:class:`SkillMetrics`) and several skills pooled (:func:`summarize`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np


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
        max_10ms_n: Largest 10 ms moving mean of the sponge's normal force over every
            physics step of the skill (touch-down and release included), what the force
            guard watches [N].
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
    max_10ms_n: float = math.nan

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
