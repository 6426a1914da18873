"""`tamp-wipe eval`: run an experiment's trials (in parallel) and write its report.

Experiments: formulations (the paper's Tables 1-3 and Fig. 3), e2e (the closed loop in
simulation), perception (detection under lighting variations), scaling (wipe-path time
and length against dirt count). Each writes report.md, a CSV of every trial, PNG plots
and summary.json into --out (default out/EXPERIMENT); --json prints the summary alone on
stdout. A progress bar is drawn on stderr when it is a terminal.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from tamp_wipe.commands._common import print_json
from tamp_wipe.core.errors import InvalidArgument


def register(sub: argparse._SubParsersAction) -> None:
    """Add the `eval` sub-command with one sub-parser per experiment."""
    from tamp_wipe.experiments.registry import experiments
    from tamp_wipe.experiments.runner import EXECUTORS

    table = experiments()
    p = sub.add_parser("eval", help="run an experiment and write its report", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    kinds = p.add_subparsers(dest="experiment", metavar="EXPERIMENT", parser_class=type(p),
                             help=f"one of: {', '.join(table)}")
    kinds.required = True
    for exp in table.values():
        e = kinds.add_parser(exp.name, help=exp.summary, description=f"{exp.summary}.")
        e.add_argument("--trials", type=int, default=None,
                       help=f"{exp.trial_unit} (default {exp.default_trials})")
        e.add_argument("--workers", type=int, default=1, help="parallel worker processes (default 1)")
        e.add_argument("--executor", choices=EXECUTORS, default="local",
                       help="local processes or Ray tasks (pip install 'tamp-wipe[ray]')")
        e.add_argument("--seed", type=int, default=0, help="seed of the whole run (default 0)")
        e.add_argument("--out", type=Path, default=None, help=f"output folder (default out/{exp.name})")
        e.add_argument("--force", action="store_true", help="write into a non-empty output folder")
        e.add_argument("--json", action="store_true", help="print only the JSON summary on stdout")
        e.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
        exp.add_arguments(e)
        e.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the experiment, write its files, print the summary; exit 0."""
    from tamp_wipe.experiments.base import RunInfo
    from tamp_wipe.experiments.progress import ProgressBar
    from tamp_wipe.experiments.registry import get_experiment
    from tamp_wipe.experiments.runner import check_executor, prepare_out_dir, run_specs

    exp = get_experiment(args.experiment)
    trials = exp.default_trials if args.trials is None else args.trials
    if trials < 1:
        raise InvalidArgument(f"--trials must be >= 1, got {trials}")
    if args.workers < 1:
        raise InvalidArgument(f"--workers must be >= 1, got {args.workers}")
    options = exp.options(args)
    check_executor(args.executor)
    out = prepare_out_dir(args.out or Path("out") / exp.name, force=args.force)
    specs = exp.specs(options, trials, args.seed)
    bar = None
    if sys.stderr.isatty() and not args.no_progress:
        bar = ProgressBar(f"eval {exp.name}")
        bar.start(len(specs))
    t0 = time.perf_counter()
    try:
        results = run_specs(specs, workers=args.workers, executor=args.executor, progress=bar)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    info = RunInfo(
        experiment=exp.name, trials=trials, seed=args.seed, workers=args.workers, executor=args.executor,
        command=command_line(args, out), wall_s=wall, options=options,
    )
    summary: dict[str, Any] = {
        "experiment": exp.name, "command": info.command, "trials": trials, "tasks": len(specs),
        "seed": args.seed, "workers": args.workers, "executor": args.executor, "wall_s": wall,
        "out_dir": str(out), **exp.report(out, results, info),
    }
    from tamp_wipe.experiments.report import write_json

    write_json(out / "summary.json", summary)
    if args.json:
        print_json(summary)
    else:
        print(f"eval {exp.name}: {len(specs)} tasks in {wall:.1f} s on {args.workers} worker(s) "
              f"({args.executor}); report: {out / 'report.md'}")
        for name, path in summary.get("files", {}).items():
            print(f"  {name}: {path}")
    return 0


def command_line(args: argparse.Namespace, out: Path) -> str:
    """The command that reproduces this run, from the parsed arguments (canonical order)."""
    words = ["tamp-wipe", "eval", args.experiment]
    values = {k: v for k, v in vars(args).items() if k not in ("func", "command", "experiment")}
    values["out"] = out
    for k, v in values.items():
        if v is None or v is False or k in ("json", "no_progress", "force"):
            continue
        flag = "--" + k.replace("_", "-")
        if v is True:
            words.append(flag)
        elif isinstance(v, tuple):
            words += [flag, "-".join(str(x) for x in v)]
        else:
            words += [flag, str(v)]
    return shlex.join(words)
