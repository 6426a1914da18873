from importlib.metadata import EntryPoint

import pytest

from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.registry import PluginLoadError
from tamp_wipe.experiments.base import Experiment, TrialSpec, UnknownExperiment
from tamp_wipe.experiments.registry import GROUP, experiments, get_experiment, load_experiments
from tamp_wipe.experiments.runner import run_trial


class Count(Experiment):
    name = "count"
    summary = "counts"
    default_trials = 1

    def options(self, args):
        return {}

    def specs(self, options, trials, seed):
        return [TrialSpec(self.name, i, seed) for i in range(trials)]

    def trial(self, spec):
        return [{"i": spec.index}], {}

    def report(self, out_dir, results, run):
        return {}


class CountAgain(Count):
    pass


class Early(Count):
    name = "early"
    rank = 1


def ep(name, target):
    return EntryPoint(name=name, value=f"{__name__}:{target}", group=GROUP)


def test_installed_experiments_keep_the_cli_order():
    """The shipped experiments come in `tamp-wipe eval --help` order, as instances."""
    table = experiments()
    assert list(table)[:4] == ["formulations", "e2e", "perception", "scaling"]
    assert all(isinstance(e, Experiment) and e.name == n for n, e in table.items())


def test_loads_experiments_by_name_in_rank_order():
    """Entry points load to their classes; a lower rank comes first."""
    got = load_experiments([ep("count", "Count"), ep("early", "Early")])
    assert got == {"early": Early, "count": Count} and list(got) == ["early", "count"]


def test_duplicate_experiments_are_rejected():
    """Two entry points with one name raise, naming both targets."""
    with pytest.raises(PluginLoadError, match="experiment 'count' is registered twice"):
        load_experiments([ep("count", "Count"), ep("count", "CountAgain")])


def test_key_must_equal_the_experiments_name():
    """An entry point whose key is not the class's name raises."""
    with pytest.raises(PluginLoadError, match="loads experiment named 'count'"):
        load_experiments([ep("tally", "Count")])


def test_experiment_load_error_names_the_entry_point():
    """An import failure is re-raised with the entry point's name."""
    bad = EntryPoint(name="broken", value="no_such_module_xyz:E", group=GROUP)
    with pytest.raises(PluginLoadError, match="experiment entry point 'broken'"):
        load_experiments([bad])


def test_non_experiment_is_rejected():
    """An entry point that is not an Experiment subclass raises."""
    with pytest.raises(PluginLoadError, match="is not an Experiment class"):
        load_experiments([ep("ep", "ep")])


def test_unknown_experiment_is_an_invalid_argument_listing_the_names():
    """get_experiment of an unknown name lists the installed ones (InvalidArgument: exit 2)."""
    with pytest.raises(UnknownExperiment, match="valid: formulations, e2e, perception, scaling") as e:
        get_experiment("nope")
    assert isinstance(e.value, InvalidArgument)


def test_a_trial_of_an_unknown_experiment_raises():
    """run_trial looks the spec's experiment up in the registry."""
    with pytest.raises(UnknownExperiment, match="'nope'"):
        run_trial(TrialSpec("nope", 0, 0))
