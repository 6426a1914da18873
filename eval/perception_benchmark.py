"""Benchmark dirt detection on rendered frames: recall, precision, centroid error, timing.

python eval/perception_benchmark.py --scenes 30 --clean 10 --seed 0 --out out/perception
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

from tamp_wipe.experiments.perception import CONDITIONS, DESCRIPTION, Condition, SceneSampler, run_trials
from tamp_wipe.experiments.perception_report import BenchmarkResult, thickness_table, write_csv, write_report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenes", type=int, default=30, help="dirty scenes per condition (default 30)")
    p.add_argument("--clean", type=int, default=10, help="clean scenes per condition (default 10)")
    p.add_argument("--seed", type=int, default=0, help="first scene seed (default 0)")
    p.add_argument("--out", type=Path, default=Path("out/perception"), help="output folder")
    p.add_argument(
        "--conditions",
        default=",".join(c.name for c in CONDITIONS),
        help="comma-separated subset of the conditions (default: all)",
    )
    p.add_argument(
        "--thickness-sweep",
        default="0.1,0.2,0.3,0.5,1.0",
        help="thicknesses of the thin-dirt sweep ('' to skip)",
    )
    p.add_argument("--sweep-scenes", type=int, default=8, help="scenes per sweep thickness")
    args = p.parse_args(argv)
    by_name = {c.name: c for c in CONDITIONS}
    names = [n for n in args.conditions.split(",") if n]
    bad = [n for n in names if n not in by_name]
    if bad or args.scenes < 0 or args.clean < 0:
        p.error(
            f"unknown conditions: {bad} (known: {', '.join(by_name)})" if bad else "scene counts must be >= 0"
        )
    given = argv if argv is not None else sys.argv[1:]
    command = "python eval/perception_benchmark.py " + shlex.join(given)
    t0 = time.perf_counter()
    result = run_trials(
        [by_name[n] for n in names],
        scenes=args.scenes,
        clean_scenes=args.clean,
        seed=args.seed,
        progress=print,
    )
    notes = {}
    sweep = [float(h) for h in args.thickness_sweep.split(",") if h]
    if sweep:
        thin = BenchmarkResult()
        for h in sweep:
            part = run_trials(
                [Condition("default", "default"), Condition("wood/default", "default", True)],
                scenes=args.sweep_scenes,
                clean_scenes=0,
                seed=args.seed + 5000,
                sampler=SceneSampler(stubbornness=(h, h)),
            )
            thin.dirt.extend(part.dirt)
            thin.frames.extend(part.frames)
        rows = thickness_table(thin)
        args.out.mkdir(parents=True, exist_ok=True)
        write_csv(args.out / "thickness_sweep.csv", rows)
        table = [
            "| condition | thickness | dirt | recall % | thickness estimate (median) | area ratio |",
            "|---|---|---|---|---|---|",
        ]
        for r in rows:
            table.append(
                f"| {r['condition']} | {r['thickness']:g} | {r['dirt']} | {r['recall_pct']:.1f} "
                f"| {r['thickness_est_median']:.2f} | {r['area_ratio_median']:.2f} |"
            )
        notes["Thin-dirt sweep (recall against dirt thickness, 1 = a fresh patch)"] = "\n\n" + "\n".join(
            table
        )
    paths = write_report(args.out, result, command=command, description=DESCRIPTION, notes=notes)
    print(f"done in {time.perf_counter() - t0:.1f} s")
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
