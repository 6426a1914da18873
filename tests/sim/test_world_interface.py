"""The pybullet World implements core.world.WorldInterface (at runtime and for mypy)."""

import inspect
from pathlib import Path

import pytest

from tamp_wipe.core import Scene
from tamp_wipe.core.world import WorldInterface
from tamp_wipe.sim.world import World

_MEMBERS = sorted(name for name in dir(WorldInterface) if not name.startswith("_"))


def as_world_interface(world: World) -> WorldInterface:
    """Mypy checks this return: World must be structurally a WorldInterface."""
    return world


@pytest.fixture(scope="module")
def live():
    with World(Scene()) as w:
        yield w


def test_protocol_lists_what_skills_and_operators_use():
    """The protocol has the members its callers use (a smoke list, not all of them)."""
    for name in ("step", "time_s", "timestep_s", "robot_state", "arm_collisions", "render_top",
                 "render_rgb", "dirt_clean", "dirt_removed_pct", "sponge_load", "close"):
        assert name in _MEMBERS


def test_world_is_a_world_interface_at_runtime(live):
    """isinstance against the runtime-checkable protocol holds for a live World."""
    assert isinstance(live, WorldInterface)
    assert as_world_interface(live) is live


def test_an_object_without_the_members_is_not_a_world_interface():
    """The runtime check can fail: a plain object is no WorldInterface."""
    assert not isinstance(object(), WorldInterface)


@pytest.mark.parametrize("name", _MEMBERS)
def test_world_member_matches_the_protocol(live, name):
    """Every protocol member exists on World: methods with the same parameters, properties readable."""
    proto = inspect.getattr_static(WorldInterface, name)
    if isinstance(proto, property):  # a property or a plain attribute of the instance
        assert hasattr(live, name), name
        return
    impl = inspect.getattr_static(World, name, None)
    assert callable(impl), name
    want, got = inspect.signature(proto), inspect.signature(impl)
    assert [(p.name, p.kind, p.default) for p in got.parameters.values()] == [
        (p.name, p.kind, p.default) for p in want.parameters.values()
    ]
    assert got.return_annotation == want.return_annotation


def test_mypy_accepts_world_as_world_interface():
    """Mypy type-checks this module, whose as_world_interface returns a World as the protocol."""
    api = pytest.importorskip("mypy.api")
    out, err, status = api.run([
        "--follow-imports=silent", "--ignore-missing-imports", "--no-error-summary",
        str(Path(__file__)),
    ])
    assert status == 0, out + err
