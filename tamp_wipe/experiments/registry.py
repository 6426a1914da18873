"""The experiments ``tamp-wipe eval`` runs: entry points of the group ``tamp_wipe.experiments``.

Each entry point names one :class:`~tamp_wipe.experiments.base.Experiment` subclass, its key
equal to the class's ``name``; the loader of :mod:`tamp_wipe.core.registry` rejects
duplicates and names an entry point that fails to import. They are loaded once per
process and listed by ``rank``: formulations, e2e, perception, scaling, then any others.
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import cache
from importlib.metadata import EntryPoint

from tamp_wipe.core.registry import PluginGroup, load_plugins, ranked
from tamp_wipe.experiments.base import Experiment, UnknownExperiment

GROUP = "tamp_wipe.experiments"
"""Entry-point group of experiments."""

PLUGINS: PluginGroup[Experiment] = PluginGroup(GROUP, Experiment, "experiment")
"""The experiment plugin group."""


def load_experiments(eps: Iterable[EntryPoint] | None = None) -> dict[str, type[Experiment]]:
    """Load every registered experiment class, by name, in listing order (``rank``, name).

    Args:
        eps: Entry points to load (default: the installed ``tamp_wipe.experiments`` group).

    Returns:
        Name -> experiment class.

    Raises:
        PluginLoadError: An entry point fails to import, is not an Experiment subclass, or
            its key is not the class's ``name``; or two entry points register one name.
    """
    return ranked(load_plugins(PLUGINS, eps))


@cache
def _installed() -> dict[str, type[Experiment]]:
    return load_experiments()


def experiments() -> dict[str, Experiment]:
    """Every installed experiment by name, in CLI order (loaded once per process)."""
    return {name: cls() for name, cls in _installed().items()}


def get_experiment(name: str) -> Experiment:
    """The installed experiment called ``name``.

    Raises:
        UnknownExperiment: No such experiment (an InvalidArgument; the message lists the
            valid names).
    """
    table = _installed()
    if name not in table:
        raise UnknownExperiment(f"unknown experiment {name!r}; valid: {', '.join(table)}")
    return table[name]()
