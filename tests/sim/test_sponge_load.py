"""The sponge's load of dirt, its removal efficiency, and rinsing in a basin."""

import numpy as np
import pybullet as p
import pytest
from sim_drive import place_tip, press_and_slide, push_torque

from tamp_wipe.core import TABLE, Basin, DirtPatch, Scene, Sponge
from tamp_wipe.core.errors import InvalidArgument
from tamp_wipe.core.state import RinseEvent
from tamp_wipe.sim import World, build_dirt_maps
from tamp_wipe.sim.camera import perspective_camera
from tamp_wipe.sim.sponge_load import SpongeLoad

BASIN = Basin("basin1", 0.35, 0.55)
STROKE = (np.array([0.6, -0.06]), np.array([0.6, 0.06]))


def _scene(capacity: float = float("inf"), stubbornness: float = 4.0) -> Scene:
    """A thick patch under the test stroke (no cell is wiped to zero in one pass)."""
    return Scene(
        dirt=(DirtPatch("d1", TABLE, 0.6, 0.0, 0.05, stubbornness),),
        basins=(BASIN,),
        sponge=Sponge(capacity=capacity),
    )


def _removed_m2(w: World) -> float:
    """Dirt removed from the table map [thickness units x m^2]."""
    m = w.dirt_maps[TABLE]
    return (m.initial_total() - m.remaining_total()) * m.cell_m**2


def _stroke(w: World) -> None:
    press_and_slide(w, *STROKE, press_n=10.0)


def _dip(w: World, depth_m: float = 0.08, *, out: bool = True) -> None:
    """Lower the sponge from 5 cm over the basin's rim to ``depth_m`` below it (and back up)."""
    xy = np.array([BASIN.x_m, BASIN.y_m])
    top, bottom = BASIN.rim_z_m + 0.05, BASIN.rim_z_m - depth_m
    place_tip(w, np.array([*xy, top]))
    path = np.linspace(top, bottom, 800)
    for z in path:
        w.step(push_torque(w, xy, z_des=z))
    for _ in range(100):
        w.step(push_torque(w, xy, z_des=bottom))
    if out:
        for z in path[::-1]:
            w.step(push_torque(w, xy, z_des=z))


def test_load_equals_the_removed_dirt():
    """After a stroke the load is exactly the thickness removed times the cell area."""
    with World(_scene()) as w:
        assert w.sponge_load == 0.0
        _stroke(w)
        removed = _removed_m2(w)
        assert removed > 1e-3
        assert w.sponge_load == pytest.approx(removed, rel=1e-9, abs=1e-15)
        assert w.dirt_maps[TABLE].removed_total() * w.dirt_maps[TABLE].cell_m ** 2 == pytest.approx(
            removed, rel=1e-9
        )


def test_infinite_capacity_keeps_full_efficiency():
    """With capacity inf the efficiency is 1 however much the sponge holds."""
    with World(_scene()) as w:
        w.sponge_load = 1e6
        assert w.sponge_efficiency == 1.0
        _stroke(w)
        assert w.sponge_efficiency == 1.0
        assert w.sponge_load > 1e6


def test_full_sponge_removes_nothing():
    """A sponge holding its capacity wipes no dirt and its load does not change."""
    with World(_scene(capacity=0.01)) as w:
        w.sponge_load = 0.01
        assert w.sponge_efficiency == 0.0
        _stroke(w)
        assert _removed_m2(w) == 0.0
        assert w.dirt_removed_pct()["d1"] == 0.0
        assert w.sponge_load == pytest.approx(0.01, abs=1e-15)


def test_sponge_nine_tenths_full_removes_half():
    """The same stroke removes half as much at 90 % full (mid saturation band) as when empty."""
    removed = []
    for load in (0.0, 0.9):
        with World(_scene(capacity=1.0)) as w:
            w.sponge_load = load
            assert w.sponge_efficiency == pytest.approx(1.0 if load == 0.0 else 0.5)
            _stroke(w)
            removed.append(_removed_m2(w))
            assert w.sponge_load == pytest.approx(load + removed[-1], rel=1e-9)
    # the stroke itself picks up < 1 % of the capacity, so the efficiency barely drifts
    assert removed[0] < 0.01
    assert removed[1] / removed[0] == pytest.approx(0.5, abs=0.01)


def test_filling_sponge_stops_at_its_capacity():
    """A small sponge saturates: it takes up to its capacity (and not noticeably more)."""
    cap = 0.002  # a fifth of what one stroke over the thick patch removes with an empty sponge
    with World(_scene(capacity=cap)) as w:
        _stroke(w)
        assert w.sponge_load == pytest.approx(_removed_m2(w), rel=1e-9)
        assert 0.95 * cap < w.sponge_load <= 1.001 * cap
        assert w.sponge_efficiency < 0.05


def test_dipping_into_the_basin_empties_the_sponge():
    """Lowered below the rim inside the walls the sponge is rinsed: load 0, one event."""
    with World(_scene()) as w:
        _stroke(w)
        load = w.sponge_load
        assert load > 0.0 and w.rinse_count == 0
        _dip(w, out=False)
        assert w.sponge_in_basin() == BASIN.name
        assert w.sponge_load == 0.0
        assert w.rinse_count == 1
        ev = w.rinse_events[0]
        assert ev.basin == BASIN.name and ev.load == pytest.approx(load, rel=1e-12)
        assert w.arm_collisions() == []


def test_each_dip_is_one_rinse_event():
    """Two dips give two events; hovering over the basin above the rim rinses nothing."""
    with World(_scene()) as w:
        w.sponge_load = 0.5
        _dip(w, depth_m=-0.02)  # bottom stays 2 cm above the rim
        assert w.rinse_count == 0 and w.sponge_load == 0.5
        _dip(w)
        _dip(w)
        assert w.rinse_count == 2
        assert [e.load for e in w.rinse_events] == [0.5, 0.0]


def test_sponge_load_rejects_negative_values():
    """Assigning a negative or non-finite load raises InvalidArgument."""
    with World(Scene()) as w:
        for bad in (-1e-3, float("nan"), float("inf")):
            with pytest.raises(InvalidArgument):
                w.sponge_load = bad


def test_basin_walls_collide_with_the_sponge():
    """The sponge pushed into a basin wall's top has contact points with the basin body."""
    with World(_scene()) as w:
        wall_x = BASIN.x_m + 0.5 * BASIN.size_m[0] - 0.5 * BASIN.wall_m
        place_tip(w, np.array([wall_x, BASIN.y_m, BASIN.rim_z_m - 0.002]))
        cps = p.getContactPoints(
            bodyA=w.robot_id, bodyB=w.basin_ids[BASIN.name], linkIndexA=w.robot_body.sponge_link,
            physicsClientId=w.client_id,
        )
        assert cps
        assert w.sponge_in_basin() is None  # over the wall, not over the water


def test_basin_shows_water_in_a_render():
    """In the perspective view the basin's pixels include its water's blue."""
    with World(_scene()) as w:
        cam = perspective_camera(w.scene, 320, 240)
        img = w.render(cam, 320, 240)
        pix = img.rgb[img.segmentation == w.basin_ids[BASIN.name]].astype(float)
        assert len(pix) > 100
        blue = (pix[:, 2] > pix[:, 0] + 60) & (pix[:, 2] > pix[:, 1] + 20)
        assert blue.sum() > 20


def test_sponge_load_part_rinses_from_the_tool_position_alone():
    """SpongeLoad (no pybullet) rinses when the given tool frame is in a basin's water."""
    load = SpongeLoad(build_dirt_maps(_scene()), float("inf"), (BASIN,))
    load.set_load(0.5)
    inside = (BASIN.x_m, BASIN.y_m, BASIN.rim_z_m - 0.05)
    above = (BASIN.x_m, BASIN.y_m, BASIN.rim_z_m + 0.05)
    load.check_rinse(above, 1.0)
    assert load.events == () and load.load == 0.5
    load.check_rinse(inside, 2.0)
    load.check_rinse(inside, 2.001)
    assert load.events == (RinseEvent(2.0, BASIN.name, 0.5),) and load.load == 0.0
    assert load.basin_at(above) is None and load.basin_at(inside) == BASIN.name
