from importlib.metadata import EntryPoint

import pytest

from tamp_wipe.core.errors import OperatorNotFound, TampWipeError
from tamp_wipe.core.operators import Operator
from tamp_wipe.core.registry import (
    GROUP,
    OperatorLoadError,
    PluginGroup,
    PluginLoadError,
    get_operator,
    load_operators,
    load_plugins,
    ranked,
)


class Wave(Operator):
    name = "wave"

    def candidates(self, action, context):
        yield from ()

    def execute(self, refinement, runtime):
        raise NotImplementedError


class WaveAgain(Wave):
    pass


def ep(name, target):
    return EntryPoint(name=name, value=f"{__name__}:{target}", group=GROUP)


def test_loads_operator_classes_by_name():
    """An entry point loads to its operator class under its action name."""
    assert load_operators([ep("wave", "Wave")]) == {"wave": Wave}


def test_duplicate_names_are_rejected():
    """Two entry points with one name raise, naming both targets."""
    with pytest.raises(OperatorLoadError, match="registered twice"):
        load_operators([ep("wave", "Wave"), ep("wave", "WaveAgain")])


def test_load_error_names_the_entry_point():
    """An import failure is re-raised with the entry point's name."""
    bad = EntryPoint(name="broken", value="no_such_module_xyz:Op", group=GROUP)
    with pytest.raises(OperatorLoadError, match="'broken'"):
        load_operators([bad])


def test_non_operator_is_rejected():
    """An entry point that is not an Operator subclass raises."""
    with pytest.raises(OperatorLoadError, match="not an Operator"):
        load_operators([ep("wave", "ep")])


def test_missing_operator_lists_available():
    """OperatorNotFound names the available operators."""
    with pytest.raises(OperatorNotFound, match="available: wave"):
        get_operator("rinse", {"wave": Wave})


class Other:
    name = "wave"


def test_key_must_equal_the_operators_name():
    """An entry point whose key is not the operator's name raises, naming both."""
    with pytest.raises(OperatorLoadError, match="'splash'.*named 'wave'"):
        load_operators([ep("splash", "Wave")])


def test_a_group_checks_its_own_base_class():
    """A group of another base rejects an Operator, with the base's name and article."""
    group = PluginGroup("tamp_wipe.test", Other, "thing")
    assert load_plugins(group, [ep("wave", "Other")]) == {"wave": Other}
    with pytest.raises(PluginLoadError, match="is not an Other class"):
        load_plugins(group, [ep("wave", "Wave")])


def test_load_errors_name_the_groups_kind():
    """An import failure in another group says which kind of plugin failed."""
    group = PluginGroup("tamp_wipe.test", Other, "thing")
    bad = EntryPoint(name="broken", value="no_such_module_xyz:Thing", group="tamp_wipe.test")
    with pytest.raises(PluginLoadError, match="thing entry point 'broken'"):
        load_plugins(group, [bad])


def test_operator_load_error_is_a_plugin_load_error():
    """Operator load failures are PluginLoadErrors, hence TampWipeErrors (CLI exit 2)."""
    assert issubclass(OperatorLoadError, PluginLoadError)
    assert issubclass(PluginLoadError, TampWipeError)


def test_ranked_orders_by_rank_then_name():
    """ranked() sorts by the classes' rank, ties by name, whatever the input order."""
    first = type("First", (), {"rank": 1})
    late_a = type("LateA", (), {"rank": 9})
    late_b = type("LateB", (), {"rank": 9})
    assert list(ranked({"z": late_b, "y": late_a, "x": first})) == ["x", "y", "z"]
    assert list(ranked({"b": late_a, "a": late_b})) == ["a", "b"]
