"""The experiments behind ``tamp-wipe eval`` and the ``eval/`` scripts.

An experiment is an :class:`Experiment` subclass in ``experiments/NAME.py`` (its options,
its trials, what one trial does), its report in ``experiments/NAME_report.py`` when it has
more than a few lines, registered as an entry point of the group
``tamp_wipe.experiments``. Shared: :mod:`.base` (the types), :mod:`.registry` (the
loader), :mod:`.runner` (inline, process-pool and Ray executors), :mod:`.report` (CSV,
statistics, Markdown), :mod:`.paper_scenes` (the paper's scene distribution).
"""

from tamp_wipe.experiments.base import Experiment, RunInfo, TrialResult, TrialSpec, UnknownExperiment
from tamp_wipe.experiments.registry import experiments, get_experiment, load_experiments

__all__ = [
    "Experiment",
    "RunInfo",
    "TrialResult",
    "TrialSpec",
    "UnknownExperiment",
    "experiments",
    "get_experiment",
    "load_experiments",
]
