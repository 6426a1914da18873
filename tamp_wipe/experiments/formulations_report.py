"""The ``formulations`` experiment's report: its rows, tables beside the paper's, plots.

:class:`TrialRow` is one formulation on one scene (a CSV row of ``trials.csv``);
:func:`report_markdown` sets the paper's Tables 1-3 beside ours and adds a table per
formulation; :func:`plot_fig3` draws every formulation on the paper's Fig. 3 scene and
:func:`plot_times` the solve times. Formulations are listed in
:data:`tamp_wipe.wipepath.FORMULATIONS` order.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.experiments.base import RunInfo, TrialResult
from tamp_wipe.experiments.paper_scenes import FIG3_DIRT_XY, PAPER_END_XY, PAPER_START_XY
from tamp_wipe.experiments.report import all_rows, describe, run_section
from tamp_wipe.wipepath import FORMULATIONS, WipePathConfig, plan_wipe_path

PAPER_TABLE1: dict[str, dict[int, tuple[float, float, float | None]]] = {
    "baseline": {1: (100, 0.186, None), 5: (100, 0.792, None)},
    "strict": {1: (100, 0.132, 0.089), 5: (100, 0.412, 4.02)},
    "threshold": {1: (100, 0.020, 0.164), 5: (100, 0.212, 25.7)},
    "objective": {1: (100, 0.005, 0.057), 5: (60, 0.025, 0.305)},
}
"""Paper Table 1: (% wiped, sum (dx)^2 [m^2], solver time [s]) for 1 and 5 dirt."""

PAPER_TABLE2 = {
    1: (100, 0.132, 0.089), 2: (100, 0.008, 1.34), 3: (100, 0.101, 2.97),
    4: (100, 0.162, 3.23), 5: (100, 0.213, 7.61), 6: (100, 0.412, 4.02),
    7: (100, 0.568, 11.62), 8: (100, 0.728, 13.3), 9: (100, 0.749, 18.3),
}
"""Paper Table 2 (strict): dirt count -> (% wiped, sum (dx)^2, solver time [s])."""

PAPER_TABLE3 = {
    1: (100, 0.005, 0.057), 2: (50, 0.004, 0.116), 3: (33, 0.014, 0.144),
    4: (0, 0.036, 0.223), 5: (60, 0.025, 0.305), 6: (17, 0.119, 0.301),
    7: (43, 0.085, 0.290), 8: (37, 0.173, 0.415), 9: (33, 0.085, 0.338),
}
"""Paper Table 3 (objective): dirt count -> (% wiped, sum (dx)^2, solver time [s])."""

DRAKE_SNOPT_NOTE = (
    "Measured on this kind of machine with the paper's strict formulation in Drake + SNOPT "
    "on its distribution (ARCHITECTURE.md): 2.96 s median at 9 dirt, every dirt reached "
    "in 71 % of scenes, paths 1.37x the optimal length (median); objective 70 ms, every "
    "dirt reached in 7 % of scenes."
)


@dataclass(frozen=True)
class TrialRow:
    """One formulation on one scene.

    Attributes:
        formulation: Formulation name.
        n_dirt: Dirt count K.
        trial: Trial index within K.
        seed: Seed of the formulation's random choices.
        pct_reached: % of dirt reached (paper's check).
        all_reached: Every dirt reached.
        solved: The solver reported success.
        optimal: Certified optimal (ordered).
        length_m: Path length [m].
        opt_length_m: Optimal length at the reference eps [m].
        ref_epsilon: The eps the optimum is computed for [m^2].
        length_ratio: length / optimum.
        sum_sq_steps: Sum of squared steps [m^2].
        solve_time_s: Solve time [s].
        attempts: Solver attempts (paper formulations; else 1).
        status: Solver status.
    """

    formulation: str
    n_dirt: int
    trial: int
    seed: int
    pct_reached: float
    all_reached: bool
    solved: bool
    optimal: bool
    length_m: float
    opt_length_m: float
    ref_epsilon: float
    length_ratio: float
    sum_sq_steps: float
    solve_time_s: float
    attempts: int
    status: str


@dataclass(frozen=True)
class ScalingRow:
    """``ordered`` on one large scene.

    Attributes:
        n_dirt: Dirt count.
        trial: Trial index.
        solve_time_s: Solve time [s].
        length_m: Path length [m].
        pct_reached: % of dirt reached.
        method: How the order was found.
    """

    n_dirt: int
    trial: int
    solve_time_s: float
    length_m: float
    pct_reached: float
    method: str


def write_csv(rows: Sequence[object], path: Path) -> Path:
    """Write dataclass rows to CSV."""
    if not rows:
        path.write_text("", encoding="utf-8")
        return path
    names = [f.name for f in fields(rows[0])]  # type: ignore[arg-type]
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=names)
        w.writeheader()
        for r in rows:
            w.writerow(asdict(r))  # type: ignore[call-overload]
    return path


def _sel(rows: Sequence[TrialRow], name: str, k: int) -> list[TrialRow]:
    return [r for r in rows if r.formulation == name and r.n_dirt == k]


def _fmt(v: float | None, spec: str) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def _stats(rs: Sequence[TrialRow]) -> dict[str, float]:
    if not rs:
        return {}
    a = np.array
    ratio = a([r.length_ratio for r in rs])
    return {
        "n": len(rs),
        "pct": float(np.mean([r.pct_reached for r in rs])),
        "success": 100.0 * float(np.mean([r.all_reached for r in rs])),
        "solved": 100.0 * float(np.mean([r.solved for r in rs])),
        "optimal": 100.0 * float(np.mean([r.optimal for r in rs])),
        "sumsq": float(np.median([r.sum_sq_steps for r in rs])),
        "t_med": float(np.median([r.solve_time_s for r in rs])),
        "t_max": float(np.max([r.solve_time_s for r in rs])),
        "ratio_med": float(np.median(ratio)),
        "ratio_max": float(np.max(ratio)),
        "within1": 100.0 * float(np.mean(ratio <= 1.01)),
    }


def report_markdown(
    rows: Sequence[TrialRow],
    scaling: Sequence[ScalingRow] = (),
    *,
    command: str = "",
    trials: int = 0,
    seed: int = 0,
    brute_force_max: int = 7,
) -> str:
    """The report: paper Tables 1-3 with ours beside them, per-formulation tables, scaling."""
    names = [n for n in FORMULATIONS if any(r.formulation == n for r in rows)]
    ks = sorted({r.n_dirt for r in rows})
    out = ["# Wipe-path formulations benchmark", ""]
    if command:
        out += ["Command:", "", f"    {command}", ""]
    out += [
        f"{trials} random scenes per dirt count (seed {seed}); the paper's distribution: dirt "
        "x in [0.35, 0.75], y in [-0.35, 0.35], start (0.8, 0.1), end (0.55, 0.0). All "
        "formulations run on the same scenes. Ours: % wiped is the mean over scenes, "
        "sum (dx)^2 and times are medians. The paper's numbers are single runs with SNOPT "
        "in Drake on its machine; ours use IPOPT (CasADi) for strict/threshold/objective.",
        "",
        "% wiped is the paper's check: a dirt centre is reached when a waypoint lies within "
        "sqrt(1e-3) m (for ordered and coverage a pressing segment that close counts too). "
        "Success = every dirt of the scene reached. Length ratio = path length / the "
        "shortest path with a vertex within sqrt(eps) of every dirt centre, eps = 5e-4 for "
        f"threshold and 1e-4 for the rest (brute force over all orders, one cone problem "
        f"each, up to {brute_force_max} dirt; above, the exact certified branch and bound, "
        "which is ordered's own algorithm with a larger budget, so ordered's ratio there is "
        "1 by construction). Solve time: IPOPT calls summed over all "
        "attempts (problem construction excluded, cached per size) for the paper's "
        "formulations; the whole order search + cone solves for ordered.",
        "",
        f"Reference: {DRAKE_SNOPT_NOTE}",
        "",
        *_goals(rows, scaling, brute_force_max),
        "## Table 1: single dirt (K = 1) and multi dirt (K = 5)",
        "",
        "| formulation | task | % wiped (ours / paper) | sum (dx)^2 [m^2] (ours / paper) "
        "| solver time [s] (ours / paper) |",
        "|---|---|---|---|---|",
    ]
    for name in names:
        for k, task in ((1, "single dirt"), (5, "multi dirt")):
            st = _stats(_sel(rows, name, k))
            if not st:
                continue
            p = PAPER_TABLE1.get(name, {}).get(k)
            pp = (_fmt(p[0], ".0f"), _fmt(p[1], ".3f"), _fmt(p[2], ".3f")) if p else ("-",) * 3
            t = "n/a" if name == "baseline" else _fmt(st["t_med"], ".4f")
            out.append(
                f"| {name} | {task} | {st['pct']:.0f} / {pp[0]} | {st['sumsq']:.3f} / {pp[1]} "
                f"| {t} / {pp[2]} |"
            )
    for title, name, paper in (
        ("Table 2: strict constraint formulation ablation", "strict", PAPER_TABLE2),
        ("Table 3: objective-based formulation ablation", "objective", PAPER_TABLE3),
    ):
        if name not in names:
            continue
        out += ["", f"## {title}", "",
                "| # dirt | % wiped (ours / paper) | sum (dx)^2 [m^2] (ours / paper) "
                "| solver time [s] (ours / paper) | success % | length ratio (median) |",
                "|---|---|---|---|---|---|"]
        for k in ks:
            st = _stats(_sel(rows, name, k))
            p = paper.get(k)
            pp = (f"{p[0]:.0f}", f"{p[1]:.3f}", f"{p[2]:.3f}") if p else ("-",) * 3
            out.append(
                f"| {k} | {st['pct']:.0f} / {pp[0]} | {st['sumsq']:.3f} / {pp[1]} "
                f"| {st['t_med']:.4f} / {pp[2]} | {st['success']:.0f} | {st['ratio_med']:.3f} |"
            )
    out += ["", "## All formulations by dirt count", "",
            "Success % = scenes with every dirt reached; solved % = solver reported success; "
            "within 1 % = scenes with length <= 1.01 x optimum; optimal % = certified optimal.",
            ""]
    for name in names:
        out += [f"### {name}", "",
                "| # dirt | success % | % wiped | solved % | length ratio median | max "
                "| within 1 % | optimal % | time median [s] | time max [s] |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for k in ks:
            st = _stats(_sel(rows, name, k))
            if not st:
                continue
            out.append(
                f"| {k} | {st['success']:.0f} | {st['pct']:.1f} | {st['solved']:.0f} "
                f"| {st['ratio_med']:.4f} | {st['ratio_max']:.4f} | {st['within1']:.0f} "
                f"| {st['optimal']:.0f} | {st['t_med']:.4f} | {st['t_max']:.4f} |"
            )
        out.append("")
    if "coverage" in names:
        out += ["Coverage wipes whole patches (radius as given to the benchmark) with sponge "
                "strokes and lifted transits, so its length is not the same quantity as the "
                "others'; its ratio is shown against the same 1e-4 optimum for scale.", ""]
    if scaling:
        out += ["## Scaling: ordered on large scenes", "",
                "| # dirt | trials | time median [s] | time max [s] | length median [m] "
                "| % reached (min) | order |",
                "|---|---|---|---|---|---|---|"]
        for k in sorted({s.n_dirt for s in scaling}):
            ss = [s for s in scaling if s.n_dirt == k]
            out.append(
                f"| {k} | {len(ss)} | {np.median([s.solve_time_s for s in ss]):.4f} "
                f"| {max(s.solve_time_s for s in ss):.4f} "
                f"| {np.median([s.length_m for s in ss]):.3f} "
                f"| {min(s.pct_reached for s in ss):.1f} | {ss[0].method} |"
            )
        out.append("")
    return "\n".join(out) + "\n"


def _goals(rows: Sequence[TrialRow], scaling: Sequence[ScalingRow], bf_max: int) -> list[str]:
    """The issue's targets for ordered, checked against this run."""
    od = [r for r in rows if r.formulation == "ordered"]
    if not od:
        return []
    bf = [r for r in od if r.n_dirt <= bf_max]
    t9 = [r.solve_time_s for r in od if r.n_dirt == 9]
    worst = max(r.length_ratio for r in od)
    lines = [
        "## Targets for ordered (eps = 1e-4)",
        "",
        f"- every dirt reached in {sum(r.all_reached for r in od)} of {len(od)} scenes",
        f"- length within 1 % of the optimum in {sum(r.length_ratio <= 1.01 for r in od)} of "
        f"{len(od)} scenes (worst ratio {worst:.9f}; against brute force, K <= {bf_max}: worst "
        f"{max((r.length_ratio for r in bf), default=math.nan):.9f} over {len(bf)} scenes)",
        f"- certified optimal in {sum(r.optimal for r in od)} of {len(od)} scenes",
    ]
    if t9:
        lines.append(f"- 9 dirt: median {1e3 * float(np.median(t9)):.1f} ms, max "
                     f"{1e3 * max(t9):.1f} ms (target <= 20 ms median)")
    for k, target in ((200, 1.0), (1000, 5.0)):
        ss = [s for s in scaling if s.n_dirt == k]
        if ss:
            lines.append(
                f"- {k} dirt: median {np.median([s.solve_time_s for s in ss]):.2f} s, max "
                f"{max(s.solve_time_s for s in ss):.2f} s over {len(ss)} scenes (target <= "
                f"{target:g} s), reached {min(s.pct_reached for s in ss):.0f} % (min)"
            )
    return [*lines, ""]


def plot_fig3(path: Path, config: WipePathConfig | None = None, seed: int = 0,
              dirt_radius_m: float = 0.02) -> Path:
    """Paths of every formulation on the paper's Fig. 3 scene, eps-disks drawn, to PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    cfg = config or WipePathConfig()
    dirt = np.array(FIG3_DIRT_XY)
    n_rows = math.ceil(len(FORMULATIONS) / 3)  # 2 x 3 for the six shipped formulations
    fig, axes = plt.subplots(n_rows, 3, figsize=(13, 4.5 * n_rows), sharex=True, sharey=True, squeeze=False)
    for ax in axes.ravel()[len(FORMULATIONS):]:
        ax.set_axis_off()
    for ax, name in zip(axes.ravel(), FORMULATIONS, strict=False):
        p = plan_wipe_path(name, dirt, PAPER_START_XY, PAPER_END_XY, config=cfg,
                           dirt_radii_m=np.full(len(dirt), dirt_radius_m), seed=seed)
        eps = p.epsilon or 1e-4
        for i, (x, y) in enumerate(dirt):
            ax.add_patch(Circle((x, y), math.sqrt(cfg.reach_epsilon), fill=False, ls=":",
                                color="0.5", lw=0.8))
            if name == "coverage":
                ax.add_patch(Circle((x, y), dirt_radius_m, color="saddlebrown", alpha=0.35))
            else:
                ax.add_patch(Circle((x, y), math.sqrt(eps), color="tab:orange", alpha=0.5))
            ax.annotate(str(i), (x, y), textcoords="offset points", xytext=(5, 5), fontsize=8)
        ax.plot(dirt[:, 0], dirt[:, 1], "k.", ms=5)
        wp = p.waypoints
        if name == "coverage":
            length, width = 0.08, 0.065  # the default sponge (along, across the stroke)
            for j in np.flatnonzero(p.contact):  # area swept by the footprint
                t = wp[j + 1] - wp[j]
                t = t / max(float(np.linalg.norm(t)), 1e-12)
                a, b = wp[j] - t * length / 2, wp[j + 1] + t * length / 2
                n = np.array([-t[1], t[0]]) * width / 2
                ax.add_patch(Polygon([a + n, b + n, b - n, a - n], color="tab:blue", alpha=0.12))
            for seg in range(len(wp) - 1):
                style = "-" if p.contact[seg] else "--"
                ax.plot(wp[seg : seg + 2, 0], wp[seg : seg + 2, 1], style, color="tab:blue", lw=1.5)
            ax.plot(wp[:, 0], wp[:, 1], ".", color="tab:blue", ms=4)
        else:
            ax.plot(wp[:, 0], wp[:, 1], "-o", color="tab:blue", ms=3, lw=1.2)
        ax.plot(*PAPER_START_XY, "g^", ms=9, label="start")
        ax.plot(*PAPER_END_XY, "rs", ms=8, label="end")
        extra = f", eps {eps:g}" if p.epsilon else ""
        ax.set_title(f"{name}{extra}\nlength {p.length_m:.3f} m, {p.pct_reached:.0f} % reached, "
                     f"sum sq {p.sum_sq_steps:.3f}", fontsize=9)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="lower right", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("x [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y [m]")
    fig.suptitle("Wipe paths on the paper's Fig. 3 scene (orange: eps-disks; dotted: "
                 "sqrt(1e-3) reach check; coverage: patches, area swept by the sponge, "
                 "strokes solid, lifted transits dashed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_times(rows: Sequence[TrialRow], path: Path) -> Path:
    """Median solve time per dirt count and formulation (log scale), to PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ks = sorted({r.n_dirt for r in rows})
    for name in FORMULATIONS:
        if name == "baseline" or not any(r.formulation == name for r in rows):
            continue
        med = [np.median([r.solve_time_s for r in _sel(rows, name, k)]) for k in ks]
        ax.semilogy(ks, med, "-o", label=name, ms=4)
    ax.semilogy(list(PAPER_TABLE2), [v[2] for v in PAPER_TABLE2.values()], "k--", label="paper strict")
    ax.semilogy(list(PAPER_TABLE3), [v[2] for v in PAPER_TABLE3.values()], "k:", label="paper objective")
    ax.set_xlabel("number of dirt")
    ax.set_ylabel("solve time [s] (median)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_benchmark(
    out_dir: Path,
    rows: Sequence[TrialRow],
    scaling: Sequence[ScalingRow] = (),
    *,
    trials: int = 0,
    seed: int = 0,
    dirt_radius_m: float = 0.02,
    command: str = "",
    brute_force_max: int = 7,
) -> dict[str, Path]:
    """Write report.md, trials.csv, scaling.csv, fig3.png and times.png from finished rows.

    Returns:
        Name -> written path.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        "trials_csv": write_csv(rows, out_dir / "trials.csv"),
        "scaling_csv": write_csv(scaling, out_dir / "scaling.csv"),
        "fig3": plot_fig3(out_dir / "fig3.png", seed=seed, dirt_radius_m=dirt_radius_m),
        "times": plot_times(rows, out_dir / "times.png"),
    }
    report = out_dir / "report.md"
    report.write_text(
        report_markdown(rows, scaling, command=command, trials=trials, seed=seed,
                        brute_force_max=brute_force_max),
        encoding="utf-8",
    )
    paths["report"] = report
    return paths


def write_run_report(out_dir: Path, results: Sequence[TrialResult], run: RunInfo) -> dict[str, Any]:
    """``tamp-wipe eval formulations``' files (the benchmark's, plus the run) and JSON summary.

    Returns:
        ``files`` (name -> path) and ``formulations`` (per formulation: scenes, mean %
        reached, success %, length ratio and solve time statistics).
    """
    rows = [TrialRow(**r) for r in all_rows(results)]
    paths = write_benchmark(out_dir, rows, (), trials=run.trials, seed=run.seed,
                            dirt_radius_m=run.options["dirt_radius_m"], command=run.command,
                            brute_force_max=run.options["brute_force_max"])
    (out_dir / "scaling.csv").unlink(missing_ok=True)  # empty here: see `eval scaling`
    paths.pop("scaling_csv", None)
    report = paths["report"]
    text = report.read_text(encoding="utf-8")
    extra = run_section(run, results) + [
        "Scaling of `ordered` to 1000 dirt is its own experiment: `tamp-wipe eval scaling`.", "",
    ]
    report.write_text(text + "\n" + "\n".join(extra), encoding="utf-8")
    per: dict[str, Any] = {}
    for name in run.options["formulations"]:
        rs = [r for r in rows if r.formulation == name]
        per[name] = {
            "scenes": len(rs),
            "pct_reached_mean": float(np.mean([r.pct_reached for r in rs])) if rs else math.nan,
            "success_pct": 100.0 * float(np.mean([r.all_reached for r in rs])) if rs else math.nan,
            "length_ratio": describe(r.length_ratio for r in rs),
            "solve_time_s": describe(r.solve_time_s for r in rs),
        }
    return {"files": {k: str(v) for k, v in paths.items()}, "formulations": per}
