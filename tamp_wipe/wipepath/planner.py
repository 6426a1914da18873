"""``plan_wipe_path``: one entry point for every wipe-path formulation.

It checks the input, looks the formulation up in the registry
(:mod:`tamp_wipe.wipepath.registry`), lets it refuse what it does not support, solves, and
measures the result the same way for every formulation (lengths, the paper's reach check).
"""

from __future__ import annotations

import math

import numpy as np

from tamp_wipe.wipepath.config import WipePathConfig
from tamp_wipe.wipepath.formulation import PathProblem
from tamp_wipe.wipepath.geometry import (
    reached_by_contact,
    reached_by_waypoints,
    step_lengths_m,
    sum_sq_steps,
)
from tamp_wipe.wipepath.registry import get_formulation
from tamp_wipe.wipepath.result import WipePath
from tamp_wipe.wipepath.validate import as_dirt, as_point, check_on_surface

_WAYPOINT_RULE = "waypoint within sqrt(reach_epsilon) (the paper's check)"
_CONTACT_RULE = "waypoint or pressing segment within sqrt(reach_epsilon)"


def plan_wipe_path(
    formulation: str,
    dirt_xy: np.ndarray,
    start_xy: np.ndarray | tuple[float, float],
    end_xy: np.ndarray | tuple[float, float],
    *,
    config: WipePathConfig | None = None,
    dirt_radii_m: np.ndarray | None = None,
    sponge_size_m: tuple[float, float] = (0.08, 0.065),
    seed: int = 0,
) -> WipePath:
    """Plan a wipe path over one surface with the named formulation.

    Formulations (see :data:`~tamp_wipe.wipepath.registry.FORMULATIONS`; each is a class in
    its own module):

    - ``baseline``: the paper's naive path, start, the dirt centres in the given order, end
      (:mod:`tamp_wipe.wipepath.baseline`).
    - ``strict``, ``threshold``, ``objective``: the paper's optimisation formulations
      (:mod:`tamp_wipe.wipepath.paper`): n waypoints, sum of squared steps, CasADi + IPOPT
      with random restarts.
    - ``ordered``: exact (or, beyond ``exact_max_dirt``, LKH-3) visiting order and the
      shortest path through the eps-disks, a cone problem solved by Clarabel
      (:mod:`tamp_wipe.wipepath.ordered`); certified optimal where the order is exact.
    - ``coverage``: overlapping sponge strokes over each patch of radius ``dirt_radii_m``
      and one tour through them, lifted transits marked (:mod:`tamp_wipe.wipepath.coverage`).

    Args:
        formulation: One of :data:`~tamp_wipe.wipepath.registry.FORMULATIONS`.
        dirt_xy: (K, 2) dirt centres in the world [m], K >= 1.
        start_xy: Path start (x, y) [m].
        end_xy: Path end (x, y) [m].
        config: Settings; default :class:`WipePathConfig()`.
        dirt_radii_m: (K,) patch radii [m] for ``coverage`` (default: point dirt).
        sponge_size_m: Sponge footprint (along the stroke, across it) [m]; used by
            ``coverage``.
        seed: Seed of the random initial guesses (paper formulations) and LKH.

    Returns:
        The path. ``solved`` is False when the solver did not succeed (the paper's
        formulations after all attempts); the path is still returned.

    Raises:
        UnknownFormulation: ``formulation`` is not a known name (lists them).
        InvalidArgument: Empty dirt, NaN, start/end/dirt off the surface, eps <= 0, too few
            waypoints for the dirt (the paper's formulations need n >= K + 2: start, one
            waypoint per dirt, end).
    """
    form = get_formulation(formulation)()
    cfg = config if config is not None else WipePathConfig()
    dirt = as_dirt(dirt_xy)
    start = as_point("start", start_xy)
    end = as_point("end", end_xy)
    check_on_surface("start", start, cfg)
    check_on_surface("end", end, cfg)
    check_on_surface("dirt", dirt, cfg)
    eps = form.epsilon(cfg)
    form.check(len(dirt), cfg)
    out = form.solve(PathProblem(dirt, start, end, eps, cfg, dirt_radii_m, sponge_size_m, seed))

    wp, contact = out.waypoints, out.contact
    reach_r = math.sqrt(cfg.reach_epsilon)
    if form.reach_by_contact:
        reached, rule = reached_by_contact(dirt, wp, contact, reach_r), _CONTACT_RULE
    else:
        reached, rule = reached_by_waypoints(dirt, wp, reach_r), _WAYPOINT_RULE
    info = dict(out.info)
    info["reached_rule"] = rule
    return WipePath(
        formulation=formulation,
        waypoints=wp,
        contact=contact,
        length_m=float(step_lengths_m(wp).sum()),
        sum_sq_steps=sum_sq_steps(wp),
        pct_reached=100.0 * float(reached.mean()),
        reached=reached,
        solve_time_s=float(out.solve_time_s),
        status=out.status,
        solved=bool(out.solved),
        optimal=bool(out.optimal),
        order=tuple(int(i) for i in out.order),
        epsilon=eps,
        lower_bound_m=float(out.lower_bound_m),
        info=info,
    )
