import pytest

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core.state import SpongeContact
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.observe import oracle_observer
from tamp_wipe.loop.run import run_solve
from tamp_wipe.task import load_problem

sim = pytest.importorskip("tamp_wipe.sim.world")


class _BumpOnce(sim.World):
    """The force sensor reads 60 N for 15 ms once, after 1.5 s of sponge contact (a hard bump)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.contact_steps, self.bump_t0 = 0, None

    def step(self, tau):
        c = super().step(tau)
        if c.normal_force_n > 0.0:
            self.contact_steps += 1
            if self.contact_steps > 1500 and self.bump_t0 is None:
                self.bump_t0 = self.time_s
            if self.bump_t0 is not None and self.time_s - self.bump_t0 < 0.015:
                return SpongeContact(60.0, c.surface, c.slide_speed_mps, c.point_m)
        return c


@pytest.mark.slow
def test_a_tripped_force_guard_ends_the_plan_and_the_loop_plans_again_from_the_arm():
    """A bump mid-wipe trips the guard: ForceLimit reported with where and when; the next plan cleans."""
    problem = load_problem(DOMAINS_DIR / "wipe" / "problems" / "one_dirt.pddl")
    report = run_solve(problem, SolveConfig(rounds=1, seed=0), observer=oracle_observer,
                       world_factory=lambda scene: _BumpOnce(scene))
    events = report["force_guard_events"]
    assert len(events) == 1
    e = events[0]
    assert e["surface"] == "table" and e["force_10ms_n"] > e["limit_n"] == pytest.approx(20.0)
    assert e["action"][0] in ("descend", "wipe") and e["time_s"] > 0.0 and len(e["position_m"]) == 3
    assert [f["reason"] for f in report["failures"]] == ["ForceLimit"]
    assert report["rounds"] == 2  # one granted round beyond --rounds 1
    assert report["success"] and report["dirt"][0]["clean"]
    assert report["force"]["per_surface"]["table"]["max_10ms_n"] > 20.0


@pytest.mark.parametrize("factor", ["1.0", "0.5", "nan", "inf"])
def test_solve_rejects_a_force_limit_at_or_below_the_setpoint(capsys, factor):
    """--force-limit must be a finite factor > 1: one line on stderr naming it, exit 2."""
    from tamp_wipe.cli import main

    problem = DOMAINS_DIR / "wipe" / "problems" / "one_dirt.pddl"
    assert main(["solve", str(problem), "--oracle", "--force-limit", factor]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--force-limit" in err[0]
