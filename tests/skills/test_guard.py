import math

import numpy as np
import pytest

from tamp_wipe.control import HybridController
from tamp_wipe.core.errors import ExecutionFailed, ForceLimit, InvalidArgument
from tamp_wipe.core.scene import Scene
from tamp_wipe.core.state import SpongeContact
from tamp_wipe.motion import sponge_down_rotation
from tamp_wipe.robots import default_robot
from tamp_wipe.skills import descend, move_to, wipe
from tamp_wipe.skills.guard import ForceGuard, ForceWindow

Q_NOMINAL = default_robot().nominal_q

DOWN = sponge_down_rotation(math.pi)


def test_force_window_is_the_moving_mean_of_the_last_samples():
    """The window's mean is the mean of the last n samples, and its peak the largest such mean."""
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 20.0, 200)
    w = ForceWindow(10, initial_n=5.0)
    means = [w.add(float(v)) for v in x]
    padded = np.concatenate((np.full(9, 5.0), x))
    expected = np.convolve(padded, np.full(10, 0.1), mode="valid")
    assert np.allclose(means, expected)
    assert w.peak_n == pytest.approx(max(5.0, expected.max()))


def test_one_step_impulse_is_diluted_by_the_window():
    """A single 100 N step in a 10-step window adds 10 N to the mean, not 100 N."""
    w = ForceWindow(10, initial_n=10.0)
    w.add(100.0)
    assert w.mean_n == pytest.approx(19.0)


@pytest.mark.parametrize("kw", [{"limit_factor": 1.0}, {"limit_factor": math.nan},
                                {"window_s": 0.0}, {"lift_m": -0.01}])
def test_force_guard_rejects_bad_settings(kw):
    """A limit at or below the setpoint, or a non-positive window or lift, is an InvalidArgument."""
    with pytest.raises(InvalidArgument):
        ForceGuard(**kw)


def test_force_guard_limit_scales_with_the_setpoint():
    """The limit is limit_factor x setpoint; no setpoint, no limit."""
    assert ForceGuard(limit_factor=2.5).limit_n(4.0) == pytest.approx(10.0)
    assert ForceGuard().limit_n(math.nan) == math.inf


def test_force_limit_is_an_execution_failure():
    """The loop treats a tripped guard as an execution failure of the action."""
    assert issubclass(ForceLimit, ExecutionFailed)


sim = pytest.importorskip("tamp_wipe.sim.world")


class _Spike(sim.World):
    """A world whose force sensor reads ``spike_n`` for ``n`` steps once armed (a hard bump)."""

    spike_n, n, armed = 0.0, 0, False

    def step(self, tau):
        c = super().step(tau)
        if self.armed and self.n > 0 and c.normal_force_n > 0.0:
            self.n -= 1
            return SpongeContact(self.spike_n, c.surface, c.slide_speed_mps, c.point_m)
        return c


def test_wipe_backs_off_and_reports_where_and_when_the_force_exceeded_the_limit():
    """A 10 ms bump of 40 N at a 10 N setpoint trips the guard: the tool lifts, ForceLimit says where."""
    scene = Scene()
    top = scene.table.top_z_m
    with _Spike(scene, q0=Q_NOMINAL) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.6, 0.0, top + 0.02], DOWN)
        descend(world, ctrl, top, 10.0)
        world.spike_n, world.n, world.armed = 40.0, 12, True
        with pytest.raises(ForceLimit) as exc:
            wipe(world, ctrl, [[0.68, 0.0]], 10.0)
        tip = world.robot_state().tip_position_m
        assert tip[2] - top > 0.025  # lifted by the guard's 30 mm
        assert world.step(world.robot_state().bias).normal_force_n == 0.0
    info = exc.value.info
    assert info["skill"] == "wipe" and info["surface"] == "table"
    assert info["force_n"] > info["limit_n"] == pytest.approx(20.0)
    assert 0.59 < info["position_m"][0] < 0.68 and abs(info["position_m"][2] - top) < 0.005
    assert info["time_s"] > 0.0
    assert info["metrics"].max_10ms_n > 20.0


def test_a_disabled_guard_watches_but_never_trips():
    """With enabled=False the same bump is only measured (max_10ms_n), the wipe goes on."""
    scene = Scene()
    top = scene.table.top_z_m
    with _Spike(scene, q0=Q_NOMINAL) as world:
        ctrl = HybridController(q_nominal=Q_NOMINAL)
        move_to(world, ctrl, [0.6, 0.0, top + 0.02], DOWN)
        descend(world, ctrl, top, 10.0)
        world.spike_n, world.n, world.armed = 40.0, 12, True
        m = wipe(world, ctrl, [[0.64, 0.0]], 10.0, guard=ForceGuard(enabled=False))
    assert m.max_10ms_n > 30.0
    assert m.final_position_error_m < 5e-3


def test_force_window_of_one_sample_follows_the_force_even_below_one_newton():
    """n = 1 is the raw force; an empty window starts at 0 N (or at the force given), never below 0."""
    w = ForceWindow(1)
    assert w.mean_n == 0.0
    assert [w.add(v) for v in (7.0, 0.5, 3.0)] == [7.0, 0.5, 3.0]
    assert ForceWindow(4, initial_n=0.5).mean_n == 0.5
    assert ForceWindow(4, initial_n=-2.0).mean_n == 0.0


def test_force_window_mean_is_zero_not_negative_once_the_force_is_gone():
    """The running sum's round-off after 0.7, 0.7, 3.3 N would leave -3e-16 N: the mean reads 0."""
    w = ForceWindow(3)
    for v in (0.7, 0.7, 3.3, 0.0, 0.0, 0.0):
        m = w.add(v)
    assert m == 0.0 and w.mean_n == 0.0


def test_force_window_peak_restarts_at_the_current_mean():
    w = ForceWindow(2)
    for v in (10.0, 10.0, 2.0, 2.0):
        w.add(v)
    assert w.peak_n == 10.0
    w.reset_peak()
    assert w.peak_n == 2.0
    w.add(4.0)
    assert w.peak_n == 3.0


def test_force_guard_has_no_limit_without_a_positive_setpoint_and_scales_small_ones():
    g = ForceGuard(limit_factor=2.0)
    assert g.limit_n(0.0) == math.inf and g.limit_n(-1.0) == math.inf
    assert g.limit_n(0.5) == pytest.approx(1.0)


@pytest.mark.parametrize(("kw", "name"), [({"limit_factor": 0.5}, "limit_factor"),
                                          ({"window_s": 0.0}, "window_s"), ({"lift_s": math.inf}, "lift_s")])
def test_force_guard_names_the_bad_setting(kw, name):
    with pytest.raises(InvalidArgument, match=name):
        ForceGuard(**kw)
