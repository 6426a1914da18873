"""``solve`` end to end: observe, plan, refine, execute in simulation, repeat; the JSON report."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.control.hybrid import HybridController
from tamp_wipe.core.errors import ForceLimit
from tamp_wipe.core.registry import load_operators
from tamp_wipe.core.scene import Scene
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.memory import NO_PROGRESS, DirtMemory, wiping_actions
from tamp_wipe.loop.observe import camera_observer, oracle_observer, screen_goal
from tamp_wipe.loop.refine import Failure
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.loop.solve import RefinedPlan, execute, now, refine
from tamp_wipe.skills import SkillMetrics, summarize
from tamp_wipe.task.planner import TaskPlanFailed
from tamp_wipe.task.planning_task import goal_literals_hold
from tamp_wipe.task.problem_io import LoadedProblem

Observer = Callable[[Runtime, Scene, int], tuple[Scene, dict[str, Any]]]
"""``observer(runtime, scene, round) -> (believed scene, info)``: what the robot thinks is dirty."""


def _failure_json(f: Failure) -> dict[str, Any]:
    return {"action": list(f.action), "reason": f.reason, "message": f.message}


def _partial_json(scene: Scene, shares: dict[str, float]) -> dict[str, dict[str, Any]]:
    """The ``partially_covered`` records of a plan: dirt, surface, covered and uncovered share [%]."""
    surface = {d.name: d.surface for d in scene.dirt}
    return {
        k: {"dirt": k, "surface": surface.get(k), "covered_pct": 100.0 * v,
            "uncovered_pct": 100.0 * (1.0 - v)}
        for k, v in shares.items()
    }


def run_solve(
    problem: LoadedProblem,
    config: SolveConfig,
    *,
    observer: Observer | None = None,
    progress: Callable[[str], None] | None = None,
    world_factory: Callable[[Scene], WorldInterface] | None = None,
    record: Path | None = None,
) -> dict[str, Any]:
    """Run the loop in simulation and return the report (ARCHITECTURE.md's ``solve --json`` keys).

    Args:
        problem: The parsed problem; its scene is the simulated truth.
        config: Loop settings.
        observer: How the dirt is seen each round (default: ``config.observer``'s,
            :func:`~tamp_wipe.loop.observe.camera_observer` or
            :func:`~tamp_wipe.loop.observe.oracle_observer`).
        progress: Called with a short line as the loop advances.
        world_factory: Builds the World (default :class:`tamp_wipe.sim.world.World`).
        record: Record the run to this ``.gif`` or ``.mp4`` (one frame per 0.1 s simulated).

    Returns:
        The report's JSON object (typed by :class:`tamp_wipe.loop.report.SolveReport`).
    """
    from tamp_wipe.sim.recorder import Recorder
    from tamp_wipe.sim.world import World

    t_start = now()
    if observer is None:
        observer = camera_observer if config.observer == "camera" else oracle_observer
    say = progress or (lambda _msg: None)
    operators = load_operators()
    truth = problem.scene
    robot = config.robot.description
    world = (world_factory or (
        lambda s: World(s, gui=config.gui, camera=config.camera.placement, robot=robot)))(truth)
    try:
        recorder = Recorder(world, record) if record is not None else None
    except BaseException:
        world.close()
        raise
    plates0 = {k: v.copy() for k, v in world.plate_positions().items()}
    controller = HybridController(config.control, q_nominal=robot.nominal_q, robot=robot)
    runtime = Runtime(world, controller, guard=config.force_guard, settings=config)
    timing = dict.fromkeys(
        ("task_planning", "motion_planning", "ik", "wipe_path", "perception", "simulation"), 0.0
    )
    plan_actions: list[list[str]] = []
    unreachable: dict[str, Failure] = {}
    partial: dict[str, dict[str, Any]] = {}
    failures: list[Failure] = []
    ik_times: list[float] = []
    motion_times: list[float] = []
    observations: list[dict[str, Any]] = []
    memory = DirtMemory()
    literals_met = goal_literals_hold(problem)  # the goal's literals other than dirt
    rounds = 0
    budget, r = config.rounds, -1  # a tripped force guard grants a round (guard_replans at most)
    try:
        while r + 1 < budget:
            r += 1
            t0 = now()
            believed, info = observer(runtime, truth, r)
            timing["perception"] += info.get("perception_s", now() - t0)
            observations.append({"round": r + 1, "dirt_seen": len(believed.dirt), **info})
            believed, outside = screen_goal(believed, truth, problem.goal_dirt)
            if outside:  # seen, but part of a patch the goal does not ask to clean
                observations[-1]["outside_goal"] = outside
            if not believed.dirt and literals_met:
                say(f"round {r + 1}: nothing dirty seen that the goal asks to clean")
                break
            believed, known = memory.screen(believed)
            for name, why in known.items():
                say(f"round {r + 1}: {name} left: {why.reason}")
                if why.reason == NO_PROGRESS:  # out-of-reach dirt is reported once already
                    unreachable[name] = why
            observations[-1]["given_up"] = {k: v.message for k, v in known.items()}
            if not believed.dirt and literals_met:
                break
            rounds += 1
            say(f"round {r + 1}: planning for {len(believed.dirt)} dirt")
            q_now = world.robot_state().q
            try:
                rp: RefinedPlan = refine(problem, believed, q_now, config, operators)
            except TaskPlanFailed as exc:
                if r == 0:  # the problem as given has no plan: the user's to fix
                    raise
                seen = ", ".join(f"{d.name} on {d.surface}" for d in believed.dirt)
                failures.append(Failure(-1, ("plan",), "TaskPlanFailed", f"{exc} (seen: {seen})", {}))
                say(f"round {r + 1}: no task plan for what the camera saw; stopping")
                break
            timing["task_planning"] += rp.task_planning_s
            if rp.context is not None:
                for k in ("motion_planning", "ik", "wipe_path"):
                    timing[k] += rp.context.timing_s[k]
                ik_times += rp.context.ik_times_s
                motion_times += rp.context.motion_times_s
            unreachable.update(rp.unreachable)
            memory.remember_unreachable(believed, rp.unreachable)
            partial.update(_partial_json(believed, rp.partially_covered))
            failures += rp.failures
            plan_actions += [list(ref.action) for ref in rp.refinements]
            if not rp.refinements:
                break
            t0 = now()
            failed = execute(
                rp, runtime, operators, on_action=lambda i, ref: say(f"  {' '.join(ref.action)}")
            )
            timing["simulation"] += now() - t0
            failures += failed
            if problem.goal_literals:  # a plan that ran to its end achieved them
                literals_met = not failed
            if any(f.reason == ForceLimit.__name__ for f in failed) and (
                budget - config.rounds < config.guard_replans
            ):
                budget += 1
                say(f"round {r + 1}: force guard tripped; planning again from where the arm is")
            # Progress is judged only against a plan that ran to its end.
            wiped_by = wiping_actions(tuple(ref.action for ref in rp.refinements), operators)
            memory.remember_wiped(believed, rp.unreachable if not failed else None, wiped_by)
            if not failed:  # the part the plan covered is wiped; the rest stays out of reach
                memory.remember_partial(believed, rp.partially_covered)
    finally:
        try:
            report = _report(problem, world, runtime, plates0, timing, t_start)
            if recorder is not None:
                recorder.close()
                report["recording"] = {"path": str(record), "frames": recorder.frame_count}
        finally:  # also when the report fails or a stop lands in it: no simulator, no temp folder left
            world.close()
    report.update(
        rounds=rounds,
        plan=plan_actions,
        unreachable=[{"dirt": k, **_failure_json(v)} for k, v in unreachable.items()],
        left=[item._asdict() for item in problem.left],
        partially_covered=list(partial.values()),
        failures=[_failure_json(f) for f in failures],
        observations=observations,
        formulation=config.formulation,
        ik_time_median_s=float(np.median(ik_times)) if ik_times else None,
        motion_planning_time_median_s=float(np.median(motion_times)) if motion_times else None,
    )
    report["success"] = bool(report["success"] and not unreachable and literals_met)
    return report


TRACE_POINTS = 2000
"""Most samples of the force trace kept in the report."""


def _force_trace(runtime: Runtime) -> dict[str, list[float]]:
    """Measured sponge force against simulated time over the whole run, decimated."""
    t = np.concatenate([m.trace.t_s for m in runtime.metrics]) if runtime.metrics else np.zeros(0)
    f = np.concatenate([m.trace.force_n for m in runtime.metrics]) if runtime.metrics else np.zeros(0)
    step = max(1, int(np.ceil(t.size / TRACE_POINTS)))
    return {"t_s": t[::step].round(4).tolist(), "force_n": f[::step].round(3).tolist()}


def _force_stats(metrics: list[SkillMetrics]) -> dict[str, float]:
    """Force statistics of the skills run pressed on one surface."""
    s = summarize(metrics)
    samples = [m for m in metrics if m.force_samples_n.size]
    n = sum(m.force_samples_n.size for m in samples)
    rms10 = (
        math.sqrt(sum(m.rms_error_10ms_n**2 * m.force_samples_n.size for m in samples) / n) if n else math.nan
    )
    return {
        "setpoint_n": samples[0].setpoint_n if samples else math.nan,
        "rms_error_n": s.rms_error_n,
        "rms_error_pct": s.rms_error_pct,
        "rms_error_10ms_n": rms10,
        "max_n": s.max_n,
        "max_10ms_n": max((m.max_10ms_n for m in metrics), default=math.nan),
    }


def _sim_time_by_skill(metrics: list[SkillMetrics]) -> dict[str, float]:
    """Simulated seconds spent in each execution skill (by its name, e.g. ``move_to``) over the run."""
    out: dict[str, float] = {}
    for m in metrics:
        out[m.skill] = out.get(m.skill, 0.0) + m.sim_time_s
    return out


def _report(
    problem: LoadedProblem,
    world: WorldInterface,
    runtime: Runtime,
    plates0: dict[str, np.ndarray],
    timing: dict[str, float],
    t_start: float,
) -> dict[str, Any]:
    s = summarize(runtime.metrics) if runtime.metrics else None
    scene = problem.scene
    removed = world.dirt_removed_pct()
    clean = world.dirt_clean()
    plates = world.plate_positions()
    disp = {k: float(np.linalg.norm((plates[k] - plates0[k])[:2])) for k in plates0}
    if s is not None:
        for k, v in s.plate_displacement_m.items():
            disp[k] = max(disp.get(k, 0.0), v)
    setpoints = {k: scene.force_window(k).setpoint_n for k in scene.surfaces if scene.dirt_on(k)}
    timing = {**timing, "total": now() - t_start}
    nan = math.nan
    return {
        "problem": problem.name,
        "success": all(clean[n] for n in problem.goal_dirt) and not any(clean[n] for n in problem.keep_dirty),
        "dirt_removed_pct": world.total_dirt_removed_pct(),
        "dirt": [
            {"name": d.name, "surface": d.surface, "removed_pct": removed[d.name], "clean": clean[d.name]}
            for d in scene.dirt
        ],
        "timing_s": timing,
        "sim_time_s": world.time_s,
        "sim_time_by_skill_s": _sim_time_by_skill(runtime.metrics),
        "sim_speed_ratio": world.time_s / timing["simulation"] if timing["simulation"] > 0 else None,
        "path": {
            "contact_length_m": s.contact_length_m if s else 0.0,
            "free_length_m": s.free_length_m if s else 0.0,
        },
        "force": {
            "setpoint_n": setpoints,
            "window_max_n": {k: scene.force_window(k).max_n for k in setpoints},
            "per_surface": {k: _force_stats(v) for k, v in runtime.by_surface.items()},
            "rms_error_n": s.rms_error_n if s else nan,
            "rms_error_pct": s.rms_error_pct if s else nan,
            "max_n": s.max_n if s else nan,
            "max_10ms_n": max((m.max_10ms_n for m in runtime.metrics), default=nan),
            "contact_loss_s": s.contact_loss_s if s else 0.0,
        },
        "orientation_max_err_deg": s.max_tilt_contact_deg if s else 0.0,
        "orientation_tracking_max_err_deg": s.max_orientation_error_deg if s else 0.0,
        "force_guard_events": list(runtime.guard_events),
        "force_trace": _force_trace(runtime),
        "plates_max_displacement_m": max(disp.values(), default=0.0),
        "plates_displacement_m": disp,
        "arm_collisions": [list(c) for c in s.arm_collisions] if s else [],
    }
