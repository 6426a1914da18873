"""``tamp-wipe eval e2e``: the whole closed loop in simulation on random scenes with plates.

A trial samples a scene (``--dirt`` table dirt and ``--plates`` plates, counts drawn
uniformly from the given ranges, ``--dirt-per-plate`` dirt on each plate), writes it as a
PDDL problem, reads it back with :func:`tamp_wipe.task.load_problem` and runs
:func:`tamp_wipe.loop.run.run_solve`, exactly what ``tamp-wipe solve`` does with that
problem; its JSON report is flattened into one CSV row. A trial that raises is recorded
with its error (and counts as not achieved), so one failure does not end the run. Each
scene also takes the planner's footprint reach test
(:func:`tamp_wipe.motion.footprint.scene_reach`): whether the planner's strokes can cover
every patch whole from poses this arm reaches, and per patch the share they can cover;
beside it the pose-wise geometric bound (:func:`tamp_wipe.motion.footprint.pose_bound_share`:
every cell under some flat footprint pose in reach), which no stroke plan can exceed.
"""
from __future__ import annotations

import argparse
import math
import tempfile
import traceback
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments.base import Experiment, RunInfo, TrialResult, TrialSpec, get_option
from tamp_wipe.experiments.e2e_report import STAGES, write_run_report
from tamp_wipe.experiments.report import doc_body, json_ready
from tamp_wipe.experiments.runner import derive_seed
from tamp_wipe.robots import DEFAULT_ROBOT, RobotConfig, RobotDescription, check_robot_name, get_robot
from tamp_wipe.sim.sensor import DEFAULT_PRESET, sensor_preset

if TYPE_CHECKING:
    from tamp_wipe.loop.run import Observer

TRACE_POINTS = 2000
"""Force-trace samples kept per trial for plotting."""

def int_range(text: str | Sequence[int]) -> tuple[int, int]:
    """``3`` -> (3, 3), ``1-5`` -> (1, 5) (argparse ``type``; also takes a pair).

    Raises:
        argparse.ArgumentTypeError: Not ``N`` or ``LO-HI`` with 0 <= LO <= HI.
    """
    try:
        if isinstance(text, str):
            lo_s, _, hi_s = text.partition("-")
            lo, hi = int(lo_s), int(hi_s or lo_s)
        else:
            lo, hi = (int(v) for v in text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"expected N or LO-HI, got {text!r}") from None
    if not 0 <= lo <= hi:
        raise argparse.ArgumentTypeError(f"expected 0 <= LO <= HI, got {text!r}")
    return lo, hi


def make_observer(oracle: bool) -> tuple[Observer, str]:
    """The observer ``run_solve`` gets, and its name for the report.

    The ground truth's with ``oracle``, else the camera's
    (:func:`tamp_wipe.loop.observe.camera_observer`).
    """
    from tamp_wipe.loop.observe import camera_observer, oracle_observer

    return (oracle_observer, "oracle") if oracle else (camera_observer, "camera")


class E2EExperiment(Experiment):
    """The closed loop (observe, plan, refine, execute) on random scenes in simulation."""

    name = "e2e"
    uses_robot = True
    summary = "the closed loop in simulation on random scenes with plates"
    default_trials = 10
    trial_unit = "random scenes"
    timing_columns = frozenset({f"t_{s}_s" for s in (*STAGES, "total")} | {"sim_speed_ratio", "wall_s"})
    rank = 20

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Scene ranges, observer, rounds, formulation, motion planning."""
        parser.add_argument("--dirt", type=int_range, default=None,
                            help="table dirt per scene, N or LO-HI (default 1-5)")
        parser.add_argument("--plates", type=int_range, default=None,
                            help="plates per scene, N or LO-HI (default 0-2)")
        parser.add_argument("--dirt-per-plate", type=int, default=None, help="dirt on each plate (default 1)")
        parser.add_argument("--stubbornness-max", type=float, default=None,
                            help="stubbornness drawn from [1, this] (default 1)")
        parser.add_argument("--oracle", action="store_true",
                            help="plan from the problem's dirt (ground truth), not the camera")
        parser.add_argument("--rounds", type=int, default=None,
                            help="most observe-plan-wipe rounds (default as solve: 1 oracle, 5 camera)")
        parser.add_argument("--formulation", default=None, help="wipe-path formulation (default ordered)")
        parser.add_argument("--no-motion-planning", action="store_true",
                            help="straight Cartesian free moves instead of OMPL")
        parser.add_argument("--camera-noise", default=None, metavar="PRESET",
                            help="sensor model of the camera (as solve's; default "
                                 f"{DEFAULT_PRESET}); trial seed S draws the noise of camera seed S")

    def options(self, args: argparse.Namespace | Mapping[str, Any]) -> dict[str, Any]:
        """dirt, plates, dirt_per_plate, stubbornness_max, oracle, rounds, formulation, plan_motion.

        Also camera_noise, unless ``ideal`` (absent in runs made before the option).
        """
        from tamp_wipe.wipepath import FORMULATIONS

        try:
            dirt = int_range(get_option(args, "dirt", (1, 5)))
            plates = int_range(get_option(args, "plates", (0, 2)))
        except argparse.ArgumentTypeError as exc:
            raise InvalidArgument(f"--dirt/--plates: {exc}") from None
        oracle = bool(get_option(args, "oracle", False))
        no_motion = bool(get_option(args, "no_motion_planning", False))
        opts: dict[str, Any] = {
            "dirt": list(dirt),
            "plates": list(plates),
            "dirt_per_plate": int(get_option(args, "dirt_per_plate", 1)),
            "stubbornness_max": float(get_option(args, "stubbornness_max", 1.0)),
            "oracle": oracle,
            "rounds": int(get_option(args, "rounds", 1 if oracle else 5)),
            "formulation": str(get_option(args, "formulation", "ordered")),
            "plan_motion": bool(get_option(args, "plan_motion", not no_motion)),
        }
        robot = get_option(args, "robot", None) or DEFAULT_ROBOT
        check_robot_name(robot)
        if robot != DEFAULT_ROBOT:  # absent means the default, as in runs made before the option
            opts["robot"] = robot
        noise = str(get_option(args, "camera_noise", DEFAULT_PRESET))
        sensor_preset(noise)  # an unknown name lists the known ones
        if noise != "ideal":  # absent means ideal, as in runs made before the option
            opts["camera_noise"] = noise
        if opts["formulation"] not in FORMULATIONS:
            valid = ", ".join(FORMULATIONS)
            raise InvalidArgument(f"unknown formulation {opts['formulation']!r}; valid: {valid}")
        if opts["rounds"] < 1:
            raise InvalidArgument(f"--rounds must be >= 1, got {opts['rounds']}")
        if opts["dirt_per_plate"] < 0:
            raise InvalidArgument(f"--dirt-per-plate must be >= 0, got {opts['dirt_per_plate']}")
        if not (math.isfinite(opts["stubbornness_max"]) and opts["stubbornness_max"] >= 1.0):
            raise InvalidArgument(f"--stubbornness-max must be >= 1, got {opts['stubbornness_max']}")
        if dirt[1] + plates[1] * opts["dirt_per_plate"] == 0:
            raise InvalidArgument("every scene would be clean: raise --dirt, --plates or --dirt-per-plate")
        return opts

    def specs(self, options: Mapping[str, Any], trials: int, seed: int) -> list[TrialSpec]:
        """Trial i: counts and scene seed drawn from its own seed; a scene with no dirt is redrawn."""
        out = []
        for i in range(trials):
            s = derive_seed(seed, i)
            rng = np.random.default_rng(s)
            while True:
                n_dirt = int(rng.integers(options["dirt"][0], options["dirt"][1] + 1))
                n_plates = int(rng.integers(options["plates"][0], options["plates"][1] + 1))
                if n_dirt + n_plates * options["dirt_per_plate"] > 0:
                    break
            params = {**options, "n_table_dirt": n_dirt, "n_plates": n_plates,
                      "scene_seed": int(rng.integers(2**31))}
            out.append(TrialSpec(self.name, i, s, params))
        return out

    def trial(self, spec: TrialSpec) -> tuple[list[dict[str, Any]], dict[str, Any]]:
        """Sample the scene, solve it in simulation, flatten the report into a row."""
        from tamp_wipe.task import RandomSceneConfig, load_problem, problem_to_pddl, random_scene

        p = spec.params
        row: dict[str, Any] = {"trial": spec.index, "seed": spec.seed, "scene_seed": p["scene_seed"],
                               "n_table_dirt": p["n_table_dirt"], "n_plates": p["n_plates"],
                               "footprint_reachable": False, "reach_partial": 0, "reach_none": 0,
                               "pose_bound_full": False}
        extra: dict[str, Any] = {}
        report: dict[str, Any] | None = None
        error = ""
        try:
            observer, row["observer"] = make_observer(p["oracle"])
            cfg = RandomSceneConfig(
                dirt_per_plate=p["dirt_per_plate"], stubbornness=(1.0, p["stubbornness_max"]),
                robot=p.get("robot", DEFAULT_ROBOT),
            )
            scene = random_scene(p["n_table_dirt"], p["n_plates"], seed=p["scene_seed"], config=cfg)
            pddl = problem_to_pddl(scene, f"e2e-trial-{spec.index:03d}")
            extra["pddl"] = pddl
            row["n_dirt"] = len(scene.dirt)
            row.update(_reach(scene, extra, get_robot(p.get("robot", DEFAULT_ROBOT))))
            with tempfile.TemporaryDirectory(prefix="tamp_wipe_e2e_") as tmp:
                path = Path(tmp) / "problem.pddl"
                path.write_text(pddl, encoding="utf-8")
                problem = load_problem(path)
            report = _solve(problem, p, spec.seed, observer)
        except Exception as exc:  # record any failure of the loop; the run goes on
            error = " ".join(f"{type(exc).__name__}: {exc}".split())[:300]
            extra["traceback"] = traceback.format_exc()
        row.update(_flatten(report))
        row["error"] = error
        if report is not None:
            trace = report.pop("force_trace", None)
            if trace is not None:
                extra["force_trace"] = _downsample(trace)
            extra["report"] = json_ready(report)
        return [row], extra
    def report(self, out_dir: Path, results: Sequence[TrialResult], run: RunInfo) -> dict[str, Any]:
        """report.md, trials.csv, trials.jsonl, problems/, e2e.png, force_traces.png (if traced)."""
        return write_run_report(out_dir, results, run, description=doc_body(__doc__))


def _solve(problem: Any, p: Mapping[str, Any], seed: int, observer: Observer) -> dict[str, Any]:
    from tamp_wipe.loop.config import CameraConfig, SolveConfig
    from tamp_wipe.loop.run import run_solve

    config = SolveConfig(
        formulation=p["formulation"], rounds=p["rounds"], seed=seed, plan_motion=p["plan_motion"],
        camera=CameraConfig(noise=p.get("camera_noise", "ideal"), noise_seed=seed),
        robot=RobotConfig(name=p.get("robot", DEFAULT_ROBOT)),
    )
    return run_solve(problem, config, observer=observer)


def _reach(scene: Any, extra: dict[str, Any], robot: RobotDescription) -> dict[str, Any]:
    """The scene's footprint reach test and its pose-wise bound: row counts; shares in ``extra["reach"]``.

    ``pose_bound_full``: every cell of every patch lies under the footprint of some flat pose
    the arm reaches (:func:`~tamp_wipe.motion.footprint.pose_bound_share`), what no stroke
    plan can exceed.
    """
    from tamp_wipe.motion.footprint import pose_bound_share, scene_reach

    reach = scene_reach(scene, robot)
    bound = {d.name: pose_bound_share(scene, d, robot) for d in scene.dirt}
    extra["reach"] = [
        {"dirt": d.name, "surface": d.surface, "x_m": d.x_m, "y_m": d.y_m, "radius_m": d.radius_m,
         "covered_pct": 100.0 * reach[d.name].share, "reach": reach[d.name].kind,
         "pose_bound_pct": 100.0 * bound[d.name]}
        for d in scene.dirt
    ]
    kinds = [r.kind for r in reach.values()]
    return {"footprint_reachable": all(k == "full" for k in kinds), "reach_partial": kinds.count("partial"),
            "reach_none": kinds.count("none"), "pose_bound_full": all(b >= 1.0 for b in bound.values())}


def _num(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _flatten(report: Mapping[str, Any] | None) -> dict[str, Any]:
    """One CSV row from a solve report (``None``, a trial that raised: not a success, NaN metrics).

    The report is read as a :class:`~tamp_wipe.loop.report.SolveReport`, so a key missing or
    renamed fails loudly (InvalidArgument) rather than becoming a silent default.
    """
    from tamp_wipe.loop.memory import NO_PROGRESS  # the loop's (heavy) package: import late
    from tamp_wipe.loop.report import SolveReport

    if report is None:
        return _failed_row()
    r = SolveReport.from_json(report)
    force = r.force
    windows = [v for v in force.window_max_n.values() if _finite(v)]
    plates = [v for k, v in force.per_surface.items() if k != "table"]
    plate_peaks = [v.max_n for v in plates if _finite(v.max_n)]
    plate_10ms = [v.max_10ms_n for v in plates if _finite(v.max_10ms_n)]
    ratios = [v.max_10ms_n / v.setpoint_n for v in force.per_surface.values()
              if _finite(v.max_10ms_n) and _finite(v.setpoint_n) and v.setpoint_n > 0.0]
    row: dict[str, Any] = {
        "success": r.success,
        "dirt_removed_pct": _num(r.dirt_removed_pct),
        "dirt_clean": sum(d.clean for d in r.dirt),
        "rounds": r.rounds,
        "plan_actions": len(r.plan),
        "unreachable": sum(u.reason != NO_PROGRESS for u in r.unreachable),
        "no_progress": sum(u.reason == NO_PROGRESS for u in r.unreachable),
        "partially_covered": len(r.partially_covered),
        "failures": len(r.failures),
        "failure_reasons": ";".join(sorted({f.reason for f in r.failures})),
        "contact_length_m": _num(r.path.contact_length_m),
        "free_length_m": _num(r.path.free_length_m),
        "force_rms_error_n": _num(force.rms_error_n),
        "force_rms_error_pct": _num(force.rms_error_pct),
        "force_max_n": _num(force.max_n),
        "plate_force_max_n": max(plate_peaks) if plate_peaks else math.nan,
        "plate_force_max_10ms_n": max(plate_10ms) if plate_10ms else math.nan,
        "force_max_10ms_n": _num(force.max_10ms_n),
        "force_max_10ms_ratio": max(ratios) if ratios else math.nan,
        "force_guard_events": len(r.force_guard_events),
        "force_window_min_n": min(windows) if windows else math.nan,
        "contact_loss_s": _num(force.contact_loss_s),
        "orientation_max_err_deg": _num(r.orientation_max_err_deg),
        "plates_max_displacement_m": _num(r.plates_max_displacement_m),
        "arm_collisions": len(r.arm_collisions),
        "sim_time_s": _num(r.sim_time_s),
        "sim_speed_ratio": _num(r.sim_speed_ratio),
    }
    for stage in (*STAGES, "total"):
        row[f"t_{stage}_s"] = _num(getattr(r.timing_s, stage))
    return row


_COLUMNS = (
    "success", "dirt_removed_pct", "dirt_clean", "rounds", "plan_actions", "unreachable", "no_progress",
    "partially_covered", "failures", "failure_reasons", "contact_length_m", "free_length_m",
    "force_rms_error_n", "force_rms_error_pct", "force_max_n", "plate_force_max_n", "plate_force_max_10ms_n",
    "force_max_10ms_n", "force_max_10ms_ratio", "force_guard_events", "force_window_min_n", "contact_loss_s",
    "orientation_max_err_deg", "plates_max_displacement_m", "arm_collisions", "sim_time_s", "sim_speed_ratio",
)
"""The report columns of a trial row, in order (the stage timings ``t_STAGE_s`` follow)."""

_COUNTS = frozenset({"dirt_clean", "rounds", "plan_actions", "unreachable", "no_progress",
                     "partially_covered", "failures", "force_guard_events", "arm_collisions"})


def _failed_row() -> dict[str, Any]:
    """The row of a trial without a report, with a report's columns: counts 0, metrics NaN."""
    empty: dict[str, Any] = {"success": False, "failure_reasons": ""}
    keys = [*_COLUMNS, *(f"t_{stage}_s" for stage in (*STAGES, "total"))]
    return {k: empty.get(k, 0 if k in _COUNTS else math.nan) for k in keys}


def _finite(v: Any) -> bool:
    """Whether ``v`` is a finite number."""
    return isinstance(v, (int, float)) and math.isfinite(v)


def _trace_xy(trace: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """(t [s] or sample index, force [N]) from a force trace of a few plausible shapes."""
    try:
        if isinstance(trace, Mapping):
            arrays = {k: np.asarray(v, float).ravel() for k, v in trace.items()
                      if isinstance(v, (list, tuple, np.ndarray))}
            t = next((arrays[k] for k in arrays if k.startswith("t")), None)
            f = next((arrays[k] for k in arrays if "force" in k or k.endswith("_n")), None)
            if f is None:
                return None
            return (t if t is not None and len(t) == len(f) else np.arange(len(f), dtype=float)), f
        a = np.asarray(trace, float)
        if a.ndim == 1:
            return np.arange(len(a), dtype=float), a
        if a.ndim == 2 and a.shape[1] >= 2:
            return a[:, 0], a[:, 1]
    except (TypeError, ValueError):
        return None
    return None


def _downsample(trace: Any) -> dict[str, list[float]] | None:
    xy = _trace_xy(trace)
    if xy is None:
        return None
    t, f = xy
    step = max(1, len(f) // TRACE_POINTS)
    return {"t_s": t[::step].tolist(), "force_n": f[::step].tolist()}

