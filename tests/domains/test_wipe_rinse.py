import math
from dataclasses import replace

import numpy as np

from tamp_wipe import DOMAINS_DIR
from tamp_wipe.core.registry import load_operators
from tamp_wipe.domains.wipe_rinse.operators import DIP_DEPTH_M, Rinse, RinseGrounding, wipes_per_fill
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.operators.geometry import HOVER_HEIGHT_M
from tamp_wipe.robots import default_robot
from tamp_wipe.task import load_problem
from tamp_wipe.task.planner import plan_task

Q_NOMINAL = default_robot().nominal_q

RINSE = DOMAINS_DIR / "wipe_rinse" / "problems" / "four_dirt_rinse.pddl"


def test_rinse_is_an_installed_operator_plugin():
    """The entry point group carries `rinse` next to the four built-ins."""
    assert load_operators()["rinse"] is Rinse


def test_problem_names_its_shipped_domain():
    """A wipe-rinse problem loads with the wipe-rinse domain without --domain."""
    lp = load_problem(RINSE)
    assert lp.domain_name == "wipe-rinse" and lp.scene.basins[0].name == "basin1"
    assert lp.scene.sponge.capacity == 0.0035


def test_levels_follow_capacity():
    """2 cm patches (0.00126 each) in 80 % of a 0.0035 sponge: two wipes per fill."""
    scene = load_problem(RINSE).scene
    assert wipes_per_fill(scene) == 2
    objects, facts = Rinse.task_facts(scene)
    assert objects == {"level": ["l0", "l1", "l2"]} and "(next-level l1 l2)" in facts
    assert wipes_per_fill(replace(scene, sponge=replace(scene.sponge, capacity=math.inf))) == 4


def test_plan_rinses_between_fills():
    """Four patches with two per fill need a rinse between the two contact segments."""
    lp = load_problem(RINSE)
    plan = plan_task(lp, operators=load_operators())
    actions = plan.actions
    names = [a[0] for a in actions]
    assert names.count("rinse") == 1 and names.count("wipe") == 4
    first_rinse = names.index("rinse")
    assert names[:first_rinse].count("wipe") == 2
    assert plan.cost == 2017  # mm of travel and wiping, plus 1 per other action, as before


def test_rinse_dips_below_the_rim_and_comes_back_to_hover():
    """The grounding goes DIP_DEPTH_M below the basin's rim and ends at the hover height above it."""
    lp = load_problem(RINSE)
    action = ("rinse", "basin1", "l2", "l0")
    context = RefineContext(lp.scene, (action,), np.asarray(Q_NOMINAL, dtype=float), load_operators())
    ref = next(Rinse().candidates(action, context))
    b = lp.scene.basin("basin1")
    assert isinstance(ref.payload, RinseGrounding) and ref.end_q is not None
    assert np.allclose(ref.payload.bottom_m, [b.x_m, b.y_m, b.rim_z_m - DIP_DEPTH_M])
    assert np.allclose(ref.payload.top_m, [b.x_m, b.y_m, b.rim_z_m + HOVER_HEIGHT_M])
