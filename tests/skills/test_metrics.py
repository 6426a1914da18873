import math

import numpy as np
import pytest

from tamp_wipe.skills.metrics import SkillMetrics, Trace, summarize


def _metrics(samples, setpoint):
    empty = Trace(np.zeros(0), np.zeros(0), np.zeros((0, 3)))
    return SkillMetrics(
        skill="wipe", sim_time_s=1.0, wall_time_s=0.5, setpoint_n=setpoint,
        force_samples_n=np.asarray(samples, float), rms_error_n=0.0, rms_error_10ms_n=0.0, max_n=0.0,
        contact_loss_s=0.0, max_tilt_deg=0.5, max_tilt_contact_deg=0.5, max_tracking_error_m=0.0,
        max_orientation_error_deg=0.5, contact_length_m=0.1, free_length_m=0.0, arm_collisions=(),
        plate_displacement_m={}, final_position_error_m=0.0, final_orientation_error_deg=0.0,
        trace=empty,
    )


def test_summarize_pools_force_errors_over_skills():
    """The pooled RMS is over all samples, each against its own setpoint."""
    s = summarize([_metrics([9.0, 11.0], 10.0), _metrics([5.0, 5.0], 5.0)])
    assert s.rms_error_n == pytest.approx(math.sqrt(2 / 4))
    assert s.max_n == 11.0 and s.sim_time_s == 2.0 and s.speed_ratio == pytest.approx(2.0)
