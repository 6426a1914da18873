"""The ``e2e`` experiment's report: outcome, metrics, time per stage, every trial, plots.

The rows are the flattened solve reports of :mod:`tamp_wipe.experiments.e2e`; besides
report.md and trials.csv it writes trials.jsonl (every full report), problems/ (every
trial's PDDL) and the plots e2e.png, force_traces.png and reach.png (the region of the
table the flat sponge's footprint reaches, with every trial's dirt by its reach test).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.core.scene import TABLE, Scene
from tamp_wipe.experiments.base import RunInfo, TrialResult
from tamp_wipe.experiments.report import (
    all_rows,
    describe,
    fmt,
    json_ready,
    markdown_table,
    pyplot,
    run_section,
    write_rows_csv,
)
from tamp_wipe.robots import DEFAULT_ROBOT, RobotDescription, get_robot

STAGES = ("task_planning", "motion_planning", "ik", "wipe_path", "perception", "simulation")
"""Stages of ``timing_s`` in the solve report (``total`` besides)."""

METRICS = (
    ("dirt_removed_pct", "dirt removed [%]"),
    ("rounds", "rounds"),
    ("force_rms_error_n", "force RMS error [N]"),
    ("force_rms_error_pct", "force RMS error [% of setpoint]"),
    ("force_max_n", "max normal force [N]"),
    ("force_max_10ms_n", "max 10 ms mean normal force [N]"),
    ("force_max_10ms_ratio", "max 10 ms mean force / setpoint"),
    ("force_guard_events", "force guard events"),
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


def write_run_report(
    out_dir: Path, results: Sequence[TrialResult], run: RunInfo, *, description: str
) -> dict[str, Any]:
    """Write report.md, trials.csv, trials.jsonl, problems/, e2e.png, force_traces.png (if traced).

    Args:
        out_dir: Output folder.
        results: Every trial's result.
        run: How the run was made.
        description: The experiment's description (the report's first paragraph).

    Returns:
        ``files`` (name -> path) and the summary: success rates, failure counts, metric
        and stage-time statistics.
    """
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
    patches = [p for r in results for p in r.extra.get("reach") or ()]
    if patches:
        robot = get_robot(run.options.get("robot", DEFAULT_ROBOT))
        files["reach_png"] = plot_reach(out_dir / "reach.png", patches, REACH_PLOT_STEP_DEG, robot)
    traces = [(r.index, r.extra["force_trace"]) for r in results if r.extra.get("force_trace")]
    if traces:
        files["force_traces_png"] = _plot_traces(out_dir / "force_traces.png", traces)
    summary = _summary(rows, results, run)
    lines = _markdown(rows, results, run, summary, bool(traces), description)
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
    if options.get("camera_noise", "ideal") != "ideal":
        words += ["--camera-noise", options["camera_noise"], "--camera-seed", str(seed)]
    return " ".join(words)


def _summary(
    rows: Sequence[Mapping[str, Any]], results: Sequence[TrialResult], run: RunInfo
) -> dict[str, Any]:
    n = len(rows)
    ok = sum(bool(r["success"]) for r in rows)
    reachable = sum(not r["unreachable"] for r in rows)
    ok_reachable = sum(bool(r["success"]) and not r["unreachable"] for r in rows)
    in_reach = [r for r in rows if r.get("footprint_reachable")]
    ok_in_reach = sum(bool(r["success"]) for r in in_reach)
    observers = sorted({str(r.get("observer", "")) for r in rows if r.get("observer")})
    return {
        "trials": n,
        "observer": observers[0] if len(observers) == 1 else observers,
        "camera_noise": run.options.get("camera_noise", "ideal"),
        "success_rate_pct": 100.0 * ok / n if n else math.nan,
        "successes": ok,
        "errors": sum(bool(r["error"]) for r in rows),
        "trials_with_arm_collisions": sum(r["arm_collisions"] > 0 for r in rows),
        "trials_with_unreachable_dirt": sum(r["unreachable"] > 0 for r in rows),
        "trials_given_up_for_no_progress": sum(r["no_progress"] > 0 for r in rows),
        "reachable_trials": reachable,
        "success_rate_reachable_pct": 100.0 * ok_reachable / reachable if reachable else math.nan,
        "footprint_reachable_trials": len(in_reach),
        "footprint_reachable_pct": 100.0 * len(in_reach) / n if n else math.nan,
        "success_rate_footprint_reachable_pct": 100.0 * ok_in_reach / len(in_reach) if in_reach else math.nan,
        "pose_bound_trials": sum(bool(r.get("pose_bound_full")) for r in rows),
        "pose_bound_pct": 100.0 * sum(bool(r.get("pose_bound_full")) for r in rows) / n if n else math.nan,
        "patches_partly_in_reach": sum(int(r.get("reach_partial", 0)) for r in rows),
        "patches_out_of_reach": sum(int(r.get("reach_none", 0)) for r in rows),
        "partially_covered_patches": sum(int(r.get("partially_covered", 0)) for r in rows),
        "trials_with_partially_covered_dirt": sum(int(r.get("partially_covered", 0)) > 0 for r in rows),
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
    description: str,
) -> list[str]:
    o = run.options
    n = len(rows)
    lines = [
        "# Closed loop in simulation (e2e)", "",
        description, "",
        f"Scenes: {o['dirt'][0]}-{o['dirt'][1]} table dirt, {o['plates'][0]}-{o['plates'][1]} plates "
        f"with {o['dirt_per_plate']} dirt each, stubbornness 1-{o['stubbornness_max']:g}; observer "
        f"{summary['observer']} (camera noise `{summary['camera_noise']}`); at most {o['rounds']} round(s); "
        f"formulation {o['formulation']}; "
        f"motion planning {'OMPL' if o['plan_motion'] else 'off (straight moves)'}.", "",
        f"Paper: {PAPER_NOTE}", "",
        *run_section(run, results),
        "## Outcome", "",
        f"- success (every patch clean, none unreachable): {summary['successes']} of {n} "
        f"({fmt(summary['success_rate_pct'], '.0f')} %)",
        f"- success where every patch is within the arm's reach: "
        f"{fmt(summary['success_rate_reachable_pct'], '.0f')} % of {summary['reachable_trials']} trials "
        "(the paper's dirt distribution reaches closer to the base than the flat sponge can)",
        f"- scenes whose every patch the sponge's footprint can cover whole, from poses this arm "
        f"reaches (the planner's reach test, `tamp_wipe.motion.footprint`): "
        f"{summary['footprint_reachable_trials']} of {n} "
        f"({fmt(summary['footprint_reachable_pct'], '.0f')} %), "
        "what the planner can clean of the paper's distribution; success among them: "
        f"{fmt(summary['success_rate_footprint_reachable_pct'], '.0f')} %",
        f"- geometric bound: scenes whose every cell some flat footprint pose in reach covers, "
        f"whatever the strokes (`pose_bound_share`): {summary['pose_bound_trials']} of {n} "
        f"({fmt(summary['pose_bound_pct'], '.0f')} %), an upper bound that also counts cells near the "
        "reach's edge which only a corner of the footprint reaches (a stroke there slides over them "
        "a few millimetres a pass)",
        f"- patches the footprint reaches only in part: {summary['patches_partly_in_reach']} (planned "
        f"partially covered: {summary['partially_covered_patches']}, in "
        f"{summary['trials_with_partially_covered_dirt']} trials, each with its covered share in "
        f"`partially_covered`); patches it cannot touch: {summary['patches_out_of_reach']} "
        "(see reach.png)",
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
        "![reach of the flat sponge on the table](reach.png)", "",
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
    ax.plot(idx, [r["plate_force_max_n"] for r in rows], "x", color="tab:cyan", ms=4,
            label="max normal force on plates, one step")
    # .get: a journal written before this column (resumed by a newer version) plots no marks
    ax.plot(idx, [r.get("plate_force_max_10ms_n", math.nan) for r in rows], "o", color="tab:blue",
            label="max 10 ms mean force on plates")
    ax.plot(idx, [r["force_window_min_n"] for r in rows], "_", color="tab:red", ms=14,
            label="smallest plate window max (slip)")
    ax.set_ylabel("force [N]")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("sustained force on plates against their force window", fontsize=10)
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


REACH_PLOT_STEP_DEG = 3.0
"""Ray spacing of the footprint's edge in reach.png [deg] (about 3 s of reach tests)."""

REACH_COLOURS = {"full": "tab:green", "partial": "tab:orange", "none": "tab:red"}
"""Marker colour of a patch by its reach test (:attr:`tamp_wipe.motion.footprint.PatchReach.kind`)."""


def footprint_edge(
    scene: Scene, robot: RobotDescription | None, azimuth_step_deg: float = REACH_PLOT_STEP_DEG
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The footprint region's edge on the rays from the base that meet the table.

    Rays every ``azimuth_step_deg`` over the table's corners' span, one step beyond it each
    side; :func:`~tamp_wipe.motion.footprint.footprint_limits` on each.

    Returns:
        (azimuths (K,) [rad], inner (K,) [m], outer (K,) [m]), NaN where a ray reaches nothing.
    """
    from tamp_wipe.motion.footprint import footprint_limits

    t = scene.table
    x0, y0 = t.center_m[0] - 0.5 * t.size_m[0], t.center_m[1] - 0.5 * t.size_m[1]
    corners = np.array([(x0 + i * t.size_m[0], y0 + j * t.size_m[1]) for i in (0, 1) for j in (0, 1)])
    span = np.degrees(np.arctan2(corners[:, 1], corners[:, 0]))
    az = np.radians(np.arange(span.min() - azimuth_step_deg, span.max() + azimuth_step_deg + 1e-9,
                              azimuth_step_deg))
    f_in, f_out = footprint_limits(scene, TABLE, az, robot=robot)
    return az, f_in, f_out


def plot_reach(
    path: Path, patches: Sequence[Mapping[str, Any]], azimuth_step_deg: float = REACH_PLOT_STEP_DEG,
    robot: RobotDescription | None = None, *, scene: Scene | None = None, title: str | None = None,
    footprint: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> Path:
    """Draw the table with the flat sponge's reach and the trials' dirt by their reach test.

    The blue band is where the sponge centre can be held flat on the table (the reach map,
    less its margin, inside the table's edge margin); the green region (dashed edge) is
    where its footprint reaches, from :func:`~tamp_wipe.motion.footprint.footprint_limits`
    on rays every ``azimuth_step_deg``.
    Each patch is drawn at its size, green when the footprint can cover it whole, orange in
    part, red not at all. Only table dirt is drawn (plates move from scene to scene); the
    scene's own plates are drawn as outlines.

    Args:
        path: The PNG to write.
        patches: Per patch ``x_m``, ``y_m``, ``radius_m``, ``surface``, ``reach``.
        azimuth_step_deg: Ray spacing of the footprint's edge [deg].
        robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
        scene: Whose table (and plates) to draw (default the default scene: the paper's
            table, with the paper's region of dirt centres).
        title: The plot's title (default e2e's).
        footprint: The footprint's edge as :func:`footprint_edge` gives it, if already computed.
    """
    from matplotlib.patches import Circle, Polygon, Rectangle

    from tamp_wipe.motion.reach import REACH_MARGIN_M, reach_map
    from tamp_wipe.motion.sweep import surface_bounds

    plt = pyplot()
    paper = scene is None
    scene = Scene() if scene is None else scene
    t = scene.table
    x0, y0 = t.center_m[0] - 0.5 * t.size_m[0], t.center_m[1] - 0.5 * t.size_m[1]
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    table = Rectangle((x0, y0), t.size_m[0], t.size_m[1], fc="0.93", ec="0.3", lw=1.2, label="table")
    ax.add_patch(table)
    m = reach_map(scene.surface_top_z_m(TABLE), robot)
    phi = np.radians(np.arange(-180.0, 180.0, 1.0))
    rays = np.column_stack((np.cos(phi), np.sin(phi)))
    inner, outer = m.limits(rays, phi + 0.5 * np.pi)
    ok = ~np.isnan(inner)
    ring = np.vstack(((outer - REACH_MARGIN_M)[ok, None] * rays[ok],
                      ((inner + REACH_MARGIN_M)[ok, None] * rays[ok])[::-1]))
    band = ax.add_patch(Polygon(ring, closed=True, fc="tab:blue", alpha=0.25, ec="none",
                                label="sponge centre, flat (reach map)"))
    _, lo, hi = surface_bounds(scene, TABLE)  # the centre keeps off the table's edge
    inset = Rectangle(tuple(lo), *(np.asarray(hi) - lo), fc="none", ec="none")
    ax.add_patch(inset)
    band.set_clip_path(inset)
    az, f_in, f_out = footprint if footprint is not None else footprint_edge(scene, robot, azimuth_step_deg)
    good = ~np.isnan(f_in)
    if good.any():
        u = np.column_stack((np.cos(az), np.sin(az)))[good]
        poly = np.vstack((f_out[good, None] * u, (f_in[good, None] * u)[::-1]))
        reg = ax.add_patch(Polygon(poly, closed=True, fc="tab:green", alpha=0.18, ec="tab:green", ls="--",
                                   lw=1.0, label="sponge footprint (reach test)"))
        reg.set_clip_path(table)
    if paper:
        ax.add_patch(Rectangle((0.35, -0.35), 0.4, 0.7, fc="none", ec="0.4", ls=":", lw=1.0,
                               label="paper's dirt centres"))
    for plate in scene.plates:
        ax.add_patch(Circle((plate.x_m, plate.y_m), plate.radius_m, fc="white", ec="0.3", lw=1.0))
    counts = dict.fromkeys(REACH_COLOURS, 0)
    for p in patches:
        if p.get("surface") != TABLE:
            continue
        kind = str(p.get("reach"))
        counts[kind] = counts.get(kind, 0) + 1
        ax.add_patch(Circle((float(p["x_m"]), float(p["y_m"])), float(p["radius_m"]),
                            fc=REACH_COLOURS.get(kind, "k"), ec="none", alpha=0.75))
    for kind, colour in REACH_COLOURS.items():
        ax.plot([], [], "o", color=colour, label=f"dirt, {kind} in reach ({counts.get(kind, 0)})")
    ax.plot([0.0], [0.0], "k+", ms=12, label="robot base")
    ax.set_xlim(min(-0.05, x0 - 0.05), max(0.05, x0 + t.size_m[0] + 0.05))
    ax.set_ylim(min(-0.05, y0 - 0.05), max(0.05, y0 + t.size_m[1] + 0.05))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "reach of the flat sponge on the table (table dirt of every trial)", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
