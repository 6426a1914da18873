"""``tamp-wipe eval e2e``: the whole closed loop in simulation on random scenes with plates.

A trial samples a scene (``--dirt`` table dirt and ``--plates`` plates, counts drawn
uniformly from the given ranges, ``--dirt-per-plate`` dirt on each plate), writes it as a
PDDL problem, reads it back with :func:`tamp_wipe.task.load_problem` and runs
:func:`tamp_wipe.loop.run.run_solve`, exactly what ``tamp-wipe solve`` does with that
problem; its JSON report is flattened into one CSV row. A trial that raises is recorded
with its error (and counts as not achieved), so one failure does not end the run.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import traceback
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.experiments.registry import Experiment, get_option
from tamp_wipe.experiments.report import (
    all_rows,
    describe,
    doc_body,
    fmt,
    json_ready,
    markdown_table,
    pyplot,
    run_section,
    write_rows_csv,
)
from tamp_wipe.experiments.runner import RunInfo, TrialResult, TrialSpec, derive_seed

STAGES = ("task_planning", "motion_planning", "ik", "wipe_path", "perception", "simulation")
"""Stages of ``timing_s`` in the solve report (``total`` besides)."""

METRICS = (
    ("dirt_removed_pct", "dirt removed [%]"),
    ("rounds", "rounds"),
    ("force_rms_error_n", "force RMS error [N]"),
    ("force_rms_error_pct", "force RMS error [% of setpoint]"),
    ("force_max_n", "max normal force [N]"),
    ("contact_loss_s", "contact lost while wiping [s]"),
    ("orientation_max_err_deg", "max tilt in contact [deg]"),
    ("plates_max_displacement_m", "max plate displacement [m]"),
    ("arm_collisions", "arm collisions (contacts)"),
    ("contact_length_m", "wiped path length [m]"),
    ("sim_time_s", "simulated time [s]"),
    ("sim_speed_ratio", "simulation speed [x real time]"),
    ("t_total_s", "wall time per solve [s]"),
)
"""(CSV column, label) of the aggregate table."""

PAPER_NOTE = (
    "The paper reports no closed-loop numbers: its footnote 1 says simulating the full "
    "trajectories was prohibitively slow, and its '% wiped' (Tables 1-3) is a waypoint "
    "distance check (see `tamp-wipe eval formulations`). There is nothing of the paper's to "
    "put beside these numbers."
)

TRACE_POINTS = 2000
"""Force-trace samples kept per trial for plotting."""

Observer = Callable[[Any, Any, int], tuple[Any, dict[str, Any]]]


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

    ``oracle`` gives the ground-truth observer. Otherwise the camera observer, where the loop
    has one (``tamp_wipe.loop.observe.camera_observer``, or ``tamp_wipe.loop.run``'s); the
    oracle otherwise, named so in the report.
    """
    import importlib

    from tamp_wipe.loop.run import oracle_observer

    if oracle:
        return oracle_observer, "oracle"
    for module in ("tamp_wipe.loop.observe", "tamp_wipe.loop.run"):
        try:
            cam = getattr(importlib.import_module(module), "camera_observer", None)
        except ImportError:
            cam = None
        if callable(cam):
            return cam, "camera"
    return oracle_observer, "oracle (no camera observer in tamp_wipe.loop yet)"


class E2EExperiment(Experiment):
    """The closed loop (observe, plan, refine, execute) on random scenes in simulation."""

    name = "e2e"
    summary = "the closed loop in simulation on random scenes with plates"
    default_trials = 10
    trial_unit = "random scenes"
    timing_columns = frozenset({f"t_{s}_s" for s in (*STAGES, "total")} | {"sim_speed_ratio", "wall_s"})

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

    def options(self, args: argparse.Namespace | Mapping[str, Any]) -> dict[str, Any]:
        """dirt, plates, dirt_per_plate, stubbornness_max, oracle, rounds, formulation, plan_motion."""
        from tamp_wipe.wipepath import FORMULATIONS

        try:
            dirt = int_range(get_option(args, "dirt", (1, 5)))
            plates = int_range(get_option(args, "plates", (0, 2)))
        except argparse.ArgumentTypeError as exc:
            raise InvalidArgument(f"--dirt/--plates: {exc}") from None
        oracle = bool(get_option(args, "oracle", False))
        no_motion = bool(get_option(args, "no_motion_planning", False))
        opts = {
            "dirt": list(dirt),
            "plates": list(plates),
            "dirt_per_plate": int(get_option(args, "dirt_per_plate", 1)),
            "stubbornness_max": float(get_option(args, "stubbornness_max", 1.0)),
            "oracle": oracle,
            "rounds": int(get_option(args, "rounds", 1 if oracle else 5)),
            "formulation": str(get_option(args, "formulation", "ordered")),
            "plan_motion": bool(get_option(args, "plan_motion", not no_motion)),
        }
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
                               "n_table_dirt": p["n_table_dirt"], "n_plates": p["n_plates"]}
        extra: dict[str, Any] = {}
        report: dict[str, Any] | None = None
        error = ""
        try:
            observer, row["observer"] = make_observer(p["oracle"])
            cfg = RandomSceneConfig(
                dirt_per_plate=p["dirt_per_plate"], stubbornness=(1.0, p["stubbornness_max"])
            )
            scene = random_scene(p["n_table_dirt"], p["n_plates"], seed=p["scene_seed"], config=cfg)
            pddl = problem_to_pddl(scene, f"e2e-trial-{spec.index:03d}")
            extra["pddl"] = pddl
            row["n_dirt"] = len(scene.dirt)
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
        import json

        rows = all_rows(results)
        files: dict[str, Path] = {"trials_csv": write_rows_csv(out_dir / "trials.csv", rows)}
        jsonl = out_dir / "trials.jsonl"
        with jsonl.open("w", encoding="utf-8") as fh:
            for r in results:
                rec = {"trial": r.index, "row": r.rows[0], "report": r.extra.get("report"),
                       "traceback": r.extra.get("traceback")}
                fh.write(json.dumps(json_ready(rec), allow_nan=False) + "\n")
        files["trials_jsonl"] = jsonl
        problems = out_dir / "problems"
        problems.mkdir(exist_ok=True)
        for r in results:
            if "pddl" in r.extra:
                (problems / f"trial_{r.index:03d}.pddl").write_text(r.extra["pddl"], encoding="utf-8")
        files["problems"] = problems
        files["e2e_png"] = _plot_trials(out_dir / "e2e.png", rows)
        traces = [(r.index, r.extra["force_trace"]) for r in results if r.extra.get("force_trace")]
        if traces:
            files["force_traces_png"] = _plot_traces(out_dir / "force_traces.png", traces)
        summary = _summary(rows, results, run)
        lines = _markdown(rows, results, run, summary, bool(traces))
        report = out_dir / "report.md"
        report.write_text("\n".join(lines) + "\n", encoding="utf-8")
        files["report"] = report
        return {"files": {k: str(v) for k, v in files.items()}, **summary}


def solve_command(
    options: Mapping[str, Any], problem: str = "problems/trial_NNN.pddl", seed: int | str = "SEED"
) -> str:
    """The ``tamp-wipe solve`` command that runs one trial's problem as the trial did."""
    words = ["tamp-wipe", "solve", problem, "--seed", str(seed), "--rounds", str(options["rounds"])]
    if options["oracle"]:
        words.append("--oracle")
    if options["formulation"] != "ordered":
        words += ["--formulation", options["formulation"]]
    if not options["plan_motion"]:
        words.append("--no-motion-planning")
    return " ".join(words)


def _solve(problem: Any, p: Mapping[str, Any], seed: int, observer: Observer) -> dict[str, Any]:
    from tamp_wipe.loop.run import run_solve
    from tamp_wipe.loop.solve import SolveConfig

    config = SolveConfig(
        formulation=p["formulation"], rounds=p["rounds"], seed=seed, plan_motion=p["plan_motion"]
    )
    return run_solve(problem, config, observer=observer)


def _num(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def _flatten(report: Mapping[str, Any] | None) -> dict[str, Any]:
    """One CSV row from a solve report (NaN where the report has no value)."""
    r = report or {}
    force = r.get("force") or {}
    timing = r.get("timing_s") or {}
    path = r.get("path") or {}
    windows = [v for v in (force.get("window_max_n") or {}).values() if _finite(v)]
    per_surface = force.get("per_surface") or {}
    plate_peaks = [float(v["max_n"]) for k, v in per_surface.items()
                   if k != "table" and isinstance(v, Mapping) and _finite(v.get("max_n"))]
    from tamp_wipe.loop.memory import NO_PROGRESS  # the loop's (heavy) package: import late

    reasons = sorted({str(f.get("reason", "")) for f in r.get("failures") or []})
    row: dict[str, Any] = {
        "success": bool(r.get("success", False)),
        "dirt_removed_pct": _num(r.get("dirt_removed_pct")),
        "dirt_clean": sum(bool(d.get("clean")) for d in r.get("dirt") or []),
        "rounds": int(r.get("rounds") or 0),
        "plan_actions": len(r.get("plan") or []),
        "unreachable": sum(u.get("reason") != NO_PROGRESS for u in r.get("unreachable") or []),
        "no_progress": sum(u.get("reason") == NO_PROGRESS for u in r.get("unreachable") or []),
        "failures": len(r.get("failures") or []),
        "failure_reasons": ";".join(reasons),
        "contact_length_m": _num(path.get("contact_length_m")),
        "free_length_m": _num(path.get("free_length_m")),
        "force_rms_error_n": _num(force.get("rms_error_n")),
        "force_rms_error_pct": _num(force.get("rms_error_pct")),
        "force_max_n": _num(force.get("max_n")),
        "plate_force_max_n": max(plate_peaks) if plate_peaks else math.nan,
        "force_window_min_n": min(windows) if windows else math.nan,
        "contact_loss_s": _num(force.get("contact_loss_s")),
        "orientation_max_err_deg": _num(r.get("orientation_max_err_deg")),
        "plates_max_displacement_m": _num(r.get("plates_max_displacement_m")),
        "arm_collisions": len(r.get("arm_collisions") or []),
        "sim_time_s": _num(r.get("sim_time_s")),
        "sim_speed_ratio": _num(r.get("sim_speed_ratio")),
    }
    for stage in (*STAGES, "total"):
        row[f"t_{stage}_s"] = _num(timing.get(stage))
    return row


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


def _summary(
    rows: Sequence[Mapping[str, Any]], results: Sequence[TrialResult], run: RunInfo
) -> dict[str, Any]:
    n = len(rows)
    ok = sum(bool(r["success"]) for r in rows)
    reachable = sum(not r["unreachable"] for r in rows)
    ok_reachable = sum(bool(r["success"]) and not r["unreachable"] for r in rows)
    observers = sorted({str(r.get("observer", "")) for r in rows if r.get("observer")})
    return {
        "trials": n,
        "observer": observers[0] if len(observers) == 1 else observers,
        "success_rate_pct": 100.0 * ok / n if n else math.nan,
        "successes": ok,
        "errors": sum(bool(r["error"]) for r in rows),
        "trials_with_arm_collisions": sum(r["arm_collisions"] > 0 for r in rows),
        "trials_with_unreachable_dirt": sum(r["unreachable"] > 0 for r in rows),
        "trials_given_up_for_no_progress": sum(r["no_progress"] > 0 for r in rows),
        "reachable_trials": reachable,
        "success_rate_reachable_pct": 100.0 * ok_reachable / reachable if reachable else math.nan,
        "metrics": {key: describe(r[key] for r in rows) for key, _ in METRICS},
        "stage_time_s": {s: describe(r[f"t_{s}_s"] for r in rows) for s in (*STAGES, "total")},
        "time_per_trial_s": describe(r.wall_s for r in results),
        "wall_s": run.wall_s,
        "workers": run.workers,
    }


def _markdown(
    rows: Sequence[Mapping[str, Any]],
    results: Sequence[TrialResult],
    run: RunInfo,
    summary: Mapping[str, Any],
    traced: bool,
) -> list[str]:
    o = run.options
    n = len(rows)
    lines = [
        "# Closed loop in simulation (e2e)", "",
        doc_body(__doc__), "",
        f"Scenes: {o['dirt'][0]}-{o['dirt'][1]} table dirt, {o['plates'][0]}-{o['plates'][1]} plates "
        f"with {o['dirt_per_plate']} dirt each, stubbornness 1-{o['stubbornness_max']:g}; observer "
        f"{summary['observer']}; at most {o['rounds']} round(s); formulation {o['formulation']}; "
        f"motion planning {'OMPL' if o['plan_motion'] else 'off (straight moves)'}.", "",
        f"Paper: {PAPER_NOTE}", "",
        *run_section(run, results),
        "## Outcome", "",
        f"- success (every patch clean, none unreachable): {summary['successes']} of {n} "
        f"({fmt(summary['success_rate_pct'], '.0f')} %)",
        f"- success where every patch is within the arm's reach: "
        f"{fmt(summary['success_rate_reachable_pct'], '.0f')} % of {summary['reachable_trials']} trials "
        "(the paper's dirt distribution reaches closer to the base than the flat sponge can)",
        f"- trials that raised an error: {summary['errors']}",
        f"- trials with arm collisions: {summary['trials_with_arm_collisions']}; with unreachable "
        f"dirt: {summary['trials_with_unreachable_dirt']}; with dirt given up after a round "
        f"without progress: {summary['trials_given_up_for_no_progress']}",
        "",
        *markdown_table(
            ["metric", "mean", "median", "min", "max", "trials"],
            [[label, fmt(d["mean"], ".4g"), fmt(d["median"], ".4g"), fmt(d["min"], ".4g"),
              fmt(d["max"], ".4g"), d["n"]]
             for (key, label), d in ((m, summary["metrics"][m[0]]) for m in METRICS)],
        ),
        "",
        "## Time per stage (wall, per solve)", "",
    ]
    total = summary["stage_time_s"]["total"]["mean"]
    lines += markdown_table(
        ["stage", "mean [s]", "median [s]", "max [s]", "share of total [%]"],
        [[s, fmt(d["mean"], ".3f"), fmt(d["median"], ".3f"), fmt(d["max"], ".3f"),
          fmt(100.0 * d["mean"] / total if total and math.isfinite(total) else math.nan, ".1f")]
         for s, d in summary["stage_time_s"].items()],
    )
    reasons: dict[str, int] = {}
    for r in rows:
        for reason in filter(None, str(r["failure_reasons"]).split(";")):
            reasons[reason] = reasons.get(reason, 0) + 1
    if reasons:
        lines += ["", "## Refinement and execution failures (trials with each reason)", "",
                  *markdown_table(["reason", "trials"], sorted(reasons.items(), key=lambda kv: -kv[1]))]
    errors = [r for r in rows if r["error"]]
    if errors:
        lines += ["", "## Errors", "", *(f"- trial {r['trial']}: {r['error']}" for r in errors[:30])]
    lines += [
        "", "## Trials", "",
        f"Each trial's problem is `problems/trial_NNN.pddl`; `{solve_command(o)}` re-runs it (SEED "
        "from the table). Full reports: `trials.jsonl`.", "",
        *markdown_table(
            ["trial", "seed", "dirt", "plates", "success", "removed %", "rounds", "force RMS [N]",
             "max force [N]", "plate disp. [mm]", "collisions", "sim [s]", "wall [s]", "failures / error"],
            [[r["trial"], r["seed"], r.get("n_dirt", "n/a"), r["n_plates"], bool(r["success"]),
              fmt(r["dirt_removed_pct"], ".1f"), r["rounds"], fmt(r["force_rms_error_n"], ".2f"),
              fmt(r["force_max_n"], ".1f"), fmt(1e3 * r["plates_max_displacement_m"], ".1f"),
              r["arm_collisions"], fmt(r["sim_time_s"], ".1f"), fmt(res.wall_s, ".1f"),
              (r["error"] or r["failure_reasons"] or "").replace("|", "/")]
             for r, res in zip(rows, results, strict=True)],
        ),
        "", "![per-trial results](e2e.png)", "",
    ]
    if traced:
        lines += ["![force traces](force_traces.png)", ""]
    else:
        lines += ["The solve report has no force trace yet (`force_trace`); e2e.png plots the per-trial "
                  "force RMS error and maximum instead.", ""]
    return lines


def _plot_trials(path: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    plt = pyplot()
    idx = np.array([r["trial"] for r in rows])
    ok = np.array([bool(r["success"]) for r in rows])
    colors = np.where(ok, "tab:green", "tab:red")
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.5))
    ax = axes[0, 0]
    ax.bar(idx, [r["dirt_removed_pct"] for r in rows], color=colors)
    ax.set_ylim(0, 105)
    ax.set_ylabel("dirt removed [%]")
    ax.set_title("removal per trial (green: success)", fontsize=10)
    ax = axes[0, 1]
    ax.bar(idx, [r["force_rms_error_n"] for r in rows], color=colors)
    ax.set_ylabel("force RMS error [N]")
    ax.set_title("force tracking error in contact", fontsize=10)
    ax = axes[1, 0]
    ax.plot(idx, [r["force_max_n"] for r in rows], ".", color="tab:gray",
            label="max normal force, any surface")
    ax.plot(idx, [r["plate_force_max_n"] for r in rows], "o", color="tab:blue",
            label="max normal force on plates")
    ax.plot(idx, [r["force_window_min_n"] for r in rows], "_", color="tab:red", ms=14,
            label="smallest plate window max (slip)")
    ax.set_ylabel("force [N]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("peak force on plates against their force window", fontsize=10)
    ax = axes[1, 1]
    bottom = np.zeros(len(rows))
    for s in STAGES:
        v = np.nan_to_num(np.array([r[f"t_{s}_s"] for r in rows], float))
        ax.bar(idx, v, bottom=bottom, label=s)
        bottom += v
    ax.set_ylabel("wall time [s]")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("time per stage", fontsize=10)
    from matplotlib.ticker import MaxNLocator

    for ax in axes.ravel():
        ax.set_xlabel("trial")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _plot_traces(path: Path, traces: Sequence[tuple[int, Mapping[str, Sequence[float]]]]) -> Path:
    plt = pyplot()
    shown = traces[:12]
    fig, axes = plt.subplots(len(shown), 1, figsize=(10, 1.8 * len(shown) + 0.6), squeeze=False, sharex=False)
    for ax, (i, tr) in zip(axes[:, 0], shown, strict=True):
        ax.plot(tr["t_s"], tr["force_n"], lw=0.7)
        ax.set_ylabel(f"trial {i}\nF [N]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
