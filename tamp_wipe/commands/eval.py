"""`tamp-wipe eval`: run an experiment's trials (in parallel) and write its report.

Experiments: formulations (the paper's Tables 1-3 and Fig. 3), e2e (the closed loop in
simulation), perception (detection under lighting variations), scaling (wipe-path time
and length against dirt count). Each writes report.md, a CSV of every trial, PNG plots
and summary.json into --out (default out/EXPERIMENT); --json prints the summary alone on
stdout. A progress bar is drawn on stderr when it is a terminal.

Every finished trial is written at once to journal.jsonl in --out. A run stopped early
(Ctrl-C, SIGTERM, a crash) leaves a PARTIAL file saying how far it got and a report of
the trials done so far, marked partial; --resume finishes it, running only the missing
trials, to the same tables as an uninterrupted run. A non-empty --out is refused unless
--resume or --force (start again) is given.
"""

from __future__ import annotations

import argparse
import contextlib
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tamp_wipe.commands._common import print_json, seed_value
from tamp_wipe.commands._help import is_verbosity_key
from tamp_wipe.core.errors import InvalidArgument, TampWipeError

if TYPE_CHECKING:
    from tamp_wipe.experiments.base import Experiment, TrialResult, TrialSpec
    from tamp_wipe.experiments.journal import JournalWriter

MAX_TRIALS = 100_000
"""Most trials one run takes (its trial list is built up front)."""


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
        e.add_argument("--seed", type=seed_value, default=0, help="seed of the whole run (default 0)")
        e.add_argument("--robot", default=None, metavar="NAME",
                       help="the arm (default iiwa14), for experiments that run one; an unknown "
                            "name lists the installed ones")
        e.add_argument("--out", type=Path, default=None, help=f"output folder (default out/{exp.name})")
        again = e.add_mutually_exclusive_group()
        again.add_argument("--force", action="store_true",
                           help="start again in a non-empty output folder (its earlier trials are dropped)")
        again.add_argument("--resume", action="store_true",
                           help="finish the partial run in --out: keep its trials, run the missing ones "
                                "(same experiment, options, seed and --trials)")
        e.add_argument("--json", action="store_true", help="print only the JSON summary on stdout")
        e.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
        exp.add_arguments(e)
        e.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the experiment (or the trials a partial run left), write its files, print the summary; exit 0.

    Every finished trial is journaled at once (``journal.jsonl``); if the run stops early,
    the trials done so far are reported, marked partial, and the stop is raised again.
    """
    from tamp_wipe.experiments.journal import RunIdentity
    from tamp_wipe.experiments.outdir import clear_partial, mark_partial, open_run
    from tamp_wipe.experiments.registry import get_experiment
    from tamp_wipe.experiments.runner import check_executor

    exp = get_experiment(args.experiment)
    trials = exp.default_trials if args.trials is None else args.trials
    if not 1 <= trials <= MAX_TRIALS:
        raise InvalidArgument(f"--trials must be between 1 and {MAX_TRIALS}, got {trials}")
    if args.workers < 1:
        raise InvalidArgument(f"--workers must be >= 1, got {args.workers}")
    _check_robot(exp, args)
    options = exp.options(args)
    check_executor(args.executor)
    specs = exp.specs(options, trials, args.seed)
    out = args.out or Path("out") / exp.name
    folder = open_run(out, RunIdentity.of(exp.name, options, args.seed, trials, specs),
                      force=args.force, resume=args.resume)
    ctx = _Context(exp, args, out, trials, len(specs), options, command_line(args, out), len(folder.kept))
    with folder.writer as journal:
        kept = {r.index for r in folder.kept}
        todo = [s for s in specs if s.index not in kept]
        mark_partial(out, experiment=exp.name, done=len(kept), tasks=len(specs), command=ctx.command,
                     why="running, or stopped before its report was written")
        (out / "summary.json").unlink(missing_ok=True)  # an earlier run's; rewritten at the end
        wall = _run_trials(ctx, journal, todo)
        summary = _write_report(ctx, list(journal.results()), wall)
        clear_partial(out)
    if args.json:
        print_json(summary)
    else:
        resumed = f", {ctx.resumed} kept from the earlier run" if ctx.resumed else ""
        print(f"eval {exp.name}: {len(todo)} tasks in {wall:.1f} s on {args.workers} worker(s) "
              f"({args.executor}){resumed}; report: {out / 'report.md'}")
        for name, path in summary.get("files", {}).items():
            print(f"  {name}: {path}")
    return 0


def _check_robot(exp: Experiment, args: argparse.Namespace) -> None:
    """``--robot``: an installed robot, and not the default only for an experiment that runs an arm.

    Raises:
        InvalidArgument: An unknown robot (the installed ones listed), or another robot than
            the default for an experiment without an arm.
    """
    from tamp_wipe.robots import DEFAULT_ROBOT, check_robot_name

    name = getattr(args, "robot", None)
    if name is None:
        return
    check_robot_name(name)
    if name != DEFAULT_ROBOT and not exp.uses_robot:
        raise InvalidArgument(f"eval {exp.name}: --robot does not apply (its trials run no arm)")


def _run_trials(ctx: _Context, journal: JournalWriter, todo: list[TrialSpec]) -> float:
    """Run ``todo``, journaling each trial as it ends; return the wall time [s].

    On any stop (an interrupt, a signal, an error), mark the folder partial, report the
    trials the journal holds, and raise the stop again.
    """
    from tamp_wipe.experiments.journal import JournalWriteError
    from tamp_wipe.experiments.outdir import mark_partial
    from tamp_wipe.experiments.progress import ProgressBar
    from tamp_wipe.experiments.runner import run_specs

    args = ctx.args
    bar = None
    if sys.stderr.isatty() and not args.no_progress:
        bar = ProgressBar(f"eval {ctx.exp.name}")
        bar.start(ctx.tasks, ctx.resumed)
    t0 = time.perf_counter()
    try:
        run_specs(todo, workers=args.workers, executor=args.executor, on_result=journal.append,
                  progress=None if bar is None else lambda done, _: bar(ctx.resumed + done, ctx.tasks))
    except BaseException as exc:
        if bar is not None:
            bar.close()
        try:
            done = list(journal.results())
        except TampWipeError:
            done = []
        why = " ".join((f"stopped by {type(exc).__name__}" + (f": {exc}" if str(exc) else "")).split())
        with contextlib.suppress(OSError):
            mark_partial(ctx.out, experiment=ctx.exp.name, done=len(done), tasks=ctx.tasks,
                         command=ctx.command, why=why[:200])
        if done and not isinstance(exc, JournalWriteError):
            _report_partial(ctx, done, time.perf_counter() - t0, why[:200])
        raise
    if bar is not None:
        bar.close()
    return time.perf_counter() - t0


@dataclass(frozen=True)
class _Context:
    """What the report of a run needs besides its results."""

    exp: Experiment
    args: argparse.Namespace
    out: Path
    trials: int
    tasks: int
    options: dict[str, Any]
    command: str
    resumed: int


def _write_report(ctx: _Context, results: list[TrialResult], wall: float) -> dict[str, Any]:
    """The experiment's report and summary.json from ``results``; return the summary.

    The summary's ``partial`` is true when some tasks are missing; ``resumed`` counts the
    tasks an earlier run of the same identity had done.
    """
    from tamp_wipe.experiments.base import RunInfo
    from tamp_wipe.experiments.report import write_json

    args = ctx.args
    info = RunInfo(experiment=ctx.exp.name, trials=ctx.trials, seed=args.seed, workers=args.workers,
                   executor=args.executor, command=ctx.command, wall_s=wall, options=ctx.options)
    summary: dict[str, Any] = {
        "experiment": ctx.exp.name, "command": ctx.command, "trials": ctx.trials, "tasks": ctx.tasks,
        "seed": args.seed, "workers": args.workers, "executor": args.executor, "wall_s": wall,
        "out_dir": str(ctx.out), "partial": len(results) < ctx.tasks, "tasks_done": len(results),
        "resumed": ctx.resumed, **ctx.exp.report(ctx.out, results, info),
    }
    write_json(ctx.out / "summary.json", summary)
    return summary


def _report_partial(ctx: _Context, results: list[TrialResult], wall: float, why: str) -> None:
    """Report the finished trials of a stopped run, marked partial; a report that fails is skipped.

    The stop is what the caller raises next, so an error here is noted in ``PARTIAL``, not raised.
    """
    from tamp_wipe.experiments.outdir import mark_partial, note_partial_report

    try:
        _write_report(ctx, results, wall)
        note_partial_report(ctx.out / "report.md", done=len(results), tasks=ctx.tasks, command=ctx.command)
    except Exception as exc:  # a report of a part may fail where the whole would not; keep the stop
        msg = " ".join(f"{type(exc).__name__}: {exc}".split())[:200]
        with contextlib.suppress(OSError):
            mark_partial(ctx.out, experiment=ctx.exp.name, done=len(results), tasks=ctx.tasks,
                         command=ctx.command, why=why, note=f"No partial report: it failed with {msg}.")


def command_line(args: argparse.Namespace, out: Path) -> str:
    """The command that reproduces this run, from the parsed arguments (canonical order)."""
    words = ["tamp-wipe", "eval", args.experiment]
    values = {k: v for k, v in vars(args).items()
              if k not in ("func", "command", "experiment") and not is_verbosity_key(k)}
    values["out"] = out
    for k, v in values.items():
        if v is None or v is False or k in ("json", "no_progress", "force", "resume"):
            continue
        flag = "--" + k.replace("_", "-")
        if v is True:
            words.append(flag)
        elif isinstance(v, tuple):
            words += [flag, "-".join(str(x) for x in v)]
        else:
            words += [flag, str(v)]
    return shlex.join(words)
