"""The ``scaling`` experiment's report: time and length by dirt count, against the targets.

One table row and one plot point per (formulation, dirt count); ``paths.png`` draws scene 0
of every (formulation, size), like the paper's Fig. 3.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_wipe.experiments.base import RunInfo, TrialResult
from tamp_wipe.experiments.paper_scenes import PAPER_END_XY, PAPER_START_XY
from tamp_wipe.experiments.report import (
    all_rows,
    describe,
    fmt,
    markdown_table,
    pyplot,
    run_section,
    write_rows_csv,
)

TARGETS_S = {200: 1.0, 1000: 5.0}
"""The issue's solve-time targets for ``ordered`` [s] (median)."""

REFERENCE_NOTE = (
    "The paper has no numbers beyond 9 dirt (Table 2, strict: 18.3 s at 9 dirt; Table 3, "
    "objective: 0.338 s at 9 dirt, 33 % wiped). Measured on this kind of machine "
    "(ARCHITECTURE.md): LKH-3 through elkai orders 100 random points in 0.06 s and 1000 in 5.7 s."
)


def write_run_report(
    out_dir: Path, results: Sequence[TrialResult], run: RunInfo, *, description: str
) -> dict[str, Any]:
    """Write report.md, trials.csv, scaling.png (time and length), paths.png (one scene per size).

    Args:
        out_dir: Output folder.
        results: Every trial's result.
        run: How the run was made.
        description: The experiment's description (the report's first paragraph).

    Returns:
        ``files`` (name -> path) and ``by_size`` (per formulation/size: time and length
        statistics, smallest % reached).
    """
    rows = all_rows(results)
    files = {"trials_csv": write_rows_csv(out_dir / "trials.csv", rows)}
    groups = _groups(rows)
    lines = [
        "# Wipe-path scaling", "",
        description, "",
        f"Reference: {REFERENCE_NOTE}", "",
        "## Solve time and length by dirt count", "",
        "Solve time covers the order search and the cone solves for ordered (IPOPT calls for "
        "the paper's formulations). Times are medians and maxima over the scenes of a size.", "",
        *markdown_table(
            ["formulation", "# dirt", "scenes", "time median [s]", "time max [s]", "target [s]",
             "length median [m]", "length / lower bound", "% reached (min)", "order"],
            [
                [f, n, len(rs), fmt(_med(rs, "solve_time_s"), ".4f"),
                 fmt(max(r["solve_time_s"] for r in rs), ".4f"),
                 fmt(TARGETS_S[n], "g") if f == "ordered" and n in TARGETS_S else "-",
                 fmt(_med(rs, "length_m"), ".3f"), fmt(_ratio(rs), ".4f"),
                 fmt(min(r["pct_reached"] for r in rs), ".1f"), rs[0]["method"]]
                for (f, n), rs in groups.items()
            ],
        ),
        "",
        "Length / lower bound: median of the path length over ``ordered``'s certified lower "
        "bound where it has one (exact order search, small N; n/a beyond).", "",
        *run_section(run, results),
    ]
    files["scaling_png"] = _plot_scaling(out_dir / "scaling.png", groups)
    paths = [r.extra for r in results if r.extra]
    if paths:
        files["paths_png"] = _plot_paths(out_dir / "paths.png", results)
        lines += ["![scaling](scaling.png)", "", "![paths](paths.png)", ""]
    report = out_dir / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    files["report"] = report
    summary = {
        f"{f}/{n}": {"solve_time_s": describe(r["solve_time_s"] for r in rs),
                     "length_m": describe(r["length_m"] for r in rs),
                     "pct_reached_min": min(r["pct_reached"] for r in rs)}
        for (f, n), rs in groups.items()
    }
    return {"files": {k: str(v) for k, v in files.items()}, "by_size": summary}


def _groups(rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, int], list[Mapping[str, Any]]]:
    out: dict[tuple[str, int], list[Mapping[str, Any]]] = {}
    for r in rows:
        out.setdefault((r["formulation"], r["n_dirt"]), []).append(r)
    return out


def _med(rs: Sequence[Mapping[str, Any]], key: str) -> float:
    return describe(r[key] for r in rs)["median"]


def _ratio(rs: Sequence[Mapping[str, Any]]) -> float:
    return describe(r["length_m"] / r["lower_bound_m"] for r in rs
                    if math.isfinite(r["lower_bound_m"]) and r["lower_bound_m"] > 0)["median"]


def _plot_scaling(path: Path, groups: Mapping[tuple[str, int], Sequence[Mapping[str, Any]]]) -> Path:
    plt = pyplot()
    fig, (ax_t, ax_l) = plt.subplots(1, 2, figsize=(11, 4.2))
    for f in dict.fromkeys(f for f, _ in groups):
        ns = sorted(n for g, n in groups if g == f)
        t = [[r["solve_time_s"] for r in groups[(f, n)]] for n in ns]
        ax_t.loglog(ns, [np.median(x) for x in t], "-o", ms=4, label=f"{f} (median)")
        ax_t.fill_between(ns, [min(x) for x in t], [max(x) for x in t], alpha=0.2)
        ax_l.plot(ns, [np.median([r["length_m"] for r in groups[(f, n)]]) for n in ns], "-o", ms=4, label=f)
    shown = [(n, t) for n, t in TARGETS_S.items() if ("ordered", n) in groups]
    for j, (n, target) in enumerate(shown):
        ax_t.plot([n], [target], "rv", ms=8, label="target (ordered)" if j == 0 else None)
    ax_t.set_xlabel("number of dirt")
    ax_t.set_ylabel("solve time [s]")
    ax_t.grid(alpha=0.3, which="both")
    ax_t.legend(fontsize=8)
    ax_l.set_xscale("log")
    ax_l.set_xlabel("number of dirt")
    ax_l.set_ylabel("path length [m] (median)")
    ax_l.grid(alpha=0.3, which="both")
    ax_l.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot_paths(path: Path, results: Sequence[TrialResult]) -> Path:
    """Scene 0 of every (formulation, size): dirt and the path, like the paper's Fig. 3."""
    plt = pyplot()
    kept = [r for r in results if r.extra]
    cols = min(4, len(kept))
    nrows = math.ceil(len(kept) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(3.6 * cols, 3.9 * nrows), squeeze=False)
    for ax in axes.ravel()[len(kept):]:
        ax.set_axis_off()
    for ax, r in zip(axes.ravel(), kept, strict=False):
        row, ex = r.rows[0], r.extra
        d, wp = np.asarray(ex["dirt"]), np.asarray(ex["waypoints"])
        contact = np.asarray(ex["contact"], bool)
        ax.plot(d[:, 0], d[:, 1], ".", color="saddlebrown", ms=2 if len(d) > 100 else 5)
        for j in range(len(wp) - 1):
            ax.plot(wp[j:j + 2, 0], wp[j:j + 2, 1], "-" if contact[j] else "--", color="tab:blue", lw=0.8)
        ax.plot(*PAPER_START_XY, "g^", ms=7)
        ax.plot(*PAPER_END_XY, "rs", ms=6)
        ax.set_title(f"{row['formulation']}, {row['n_dirt']} dirt\nlength {row['length_m']:.2f} m, "
                     f"{row['solve_time_s']:.3f} s", fontsize=9)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
