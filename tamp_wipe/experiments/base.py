"""The types every experiment shares: the :class:`Experiment` ABC, trials, results, runs.

An experiment turns options into independent :class:`TrialSpec` s, runs one trial (in any
worker), and writes its report from all the trials' results. It is registered under the
entry-point group ``tamp_wipe.experiments`` (see :mod:`tamp_wipe.experiments.registry`);
an experiment module imports its heavy dependencies inside methods, so building the CLI
stays cheap. This module imports nothing else of the package but ``core``.
"""

from __future__ import annotations

import argparse
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from tamp_wipe.core.errors import InvalidArgument


class UnknownExperiment(InvalidArgument):
    """An experiment name is not registered; the message lists the valid ones."""


@dataclass(frozen=True)
class TrialSpec:
    """One independent trial.

    Attributes:
        experiment: Registered experiment name.
        index: Position of the trial in the run (results are returned in this order).
        seed: The trial's own seed (derived from the run's seed, see
            :func:`tamp_wipe.experiments.runner.derive_seed`).
        params: Picklable parameters the experiment's ``trial`` reads.
    """

    experiment: str
    index: int
    seed: int
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class TrialResult:
    """What one trial produced.

    Attributes:
        index: The spec's index.
        rows: CSV rows (one or more flat dicts).
        extra: Anything else the report needs (paths, traces, full JSON reports).
        wall_s: Wall time of the trial in its worker [s].
    """

    index: int
    rows: tuple[dict[str, Any], ...]
    extra: dict[str, Any]
    wall_s: float


@dataclass(frozen=True)
class RunInfo:
    """How a run was made, for the report.

    Attributes:
        experiment: Experiment name.
        trials: The ``--trials`` value.
        seed: The run's seed.
        workers: Worker processes.
        executor: ``local`` or ``ray``.
        command: The command line that made the run.
        wall_s: Wall time of all trials [s].
        options: The experiment's options as plain values.
    """

    experiment: str
    trials: int
    seed: int
    workers: int
    executor: str
    command: str = ""
    wall_s: float = 0.0
    options: Mapping[str, Any] = field(default_factory=dict)


class Experiment(ABC):
    """One kind of evaluation.

    Attributes:
        name: The CLI name (``tamp-wipe eval NAME``); the entry point's key.
        summary: One line for ``--help``.
        default_trials: ``--trials`` when not given.
        trial_unit: What one ``--trials`` unit is (for ``--help``).
        timing_columns: CSV columns that hold wall times (they differ between runs).
        rank: Position in ``tamp-wipe eval --help``: lower first, ties by name.
        uses_robot: Whether its trials run an arm, so ``--robot`` applies (its options then
            hold ``robot`` when it is not the default).
    """

    name: ClassVar[str]
    summary: ClassVar[str]
    default_trials: ClassVar[int]
    trial_unit: ClassVar[str] = "trials"
    timing_columns: ClassVar[frozenset[str]] = frozenset()
    rank: ClassVar[int] = 100
    uses_robot: ClassVar[bool] = False

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add the experiment's own options to its sub-parser (default: none)."""
        return None

    @abstractmethod
    def options(self, args: argparse.Namespace | Mapping[str, Any]) -> dict[str, Any]:
        """Validated options (plain, picklable values) from CLI arguments or a mapping.

        Raises:
            InvalidArgument: An option is out of range.
        """

    @abstractmethod
    def specs(self, options: Mapping[str, Any], trials: int, seed: int) -> list[TrialSpec]:
        """The run's independent trials; the same (options, trials, seed) give the same list."""

    @abstractmethod
    def trial(self, spec: TrialSpec) -> tuple[Sequence[Mapping[str, Any]], Mapping[str, Any]]:
        """Run one trial: (CSV rows, extra data for the report).

        Both are JSON values (numbers, NaN and infinities included, strings, lists, objects
        with string keys; numpy scalars and arrays are converted): the trials journal
        stores them so, and :meth:`report` gets them back from it, tuples as lists.
        """

    @abstractmethod
    def report(self, out_dir: Path, results: Sequence[TrialResult], run: RunInfo) -> dict[str, Any]:
        """Write report.md, the CSV of every trial and the plots; return the JSON summary."""


def get_option(options: argparse.Namespace | Mapping[str, Any], name: str, default: Any) -> Any:
    """An option from a Namespace or a mapping (``default`` when absent or None)."""
    value = getattr(options, name, None) if isinstance(options, argparse.Namespace) else options.get(name)
    return default if value is None else value


def choose_names(text: str | Sequence[str], known: Sequence[str], what: str) -> list[str]:
    """Names from ``a,b,c`` (or a sequence), each one of ``known``; ``all`` gives every one.

    Raises:
        InvalidArgument: An unknown name, or none.
    """
    if text == "all":
        return list(known)
    names = [n for n in (text.split(",") if isinstance(text, str) else text) if n]
    bad = [n for n in names if n not in known]
    if bad:
        raise InvalidArgument(f"unknown {what} {bad}; valid: {', '.join(known)}")
    if not names:
        raise InvalidArgument(f"no {what} given")
    return names
