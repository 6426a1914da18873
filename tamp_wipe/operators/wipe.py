"""``wipe ?d ?s``: slide the pressed sponge over the dirt of the contact segment.

Consecutive wipes on one surface form one contact segment: the segment's first wipe action
carries the whole contact plan (the optimiser's path over all its dirt); the later ones are
covered by it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp_wipe.core.errors import IKFailed, RefinementFailed
from tamp_wipe.core.operators import Action, Contact, ContactStep, Outcome, Refinement
from tamp_wipe.core.scene import TABLE, Scene
from tamp_wipe.core.state import RobotState
from tamp_wipe.loop.config import SolveConfig
from tamp_wipe.loop.context import RefineContext
from tamp_wipe.loop.operator import LoopOperator
from tamp_wipe.loop.runtime import Runtime
from tamp_wipe.motion.ik import sponge_down_rotation
from tamp_wipe.operators.contact_plan import plan_contact
from tamp_wipe.operators.costs import wipe_cost_facts, wipe_cost_mm
from tamp_wipe.operators.geometry import TRANSIT_HEIGHT_M, sponge_ik
from tamp_wipe.operators.segments import segment_here
from tamp_wipe.operators.strokes import Stroke
from tamp_wipe.skills import ascend, descend, move_to, wipe
from tamp_wipe.skills.headings import (
    heading_of,
    move_rotation,
    nearest_equal_heading,
    roll_after_turn,
    roll_limit_rad,
)


@dataclass(frozen=True)
class WipeGrounding:
    """The contact plan of a segment, as the segment's first wipe executes it.

    Attributes:
        surface: The surface pressed on.
        strokes: The strokes, first and last in contact.
        force_n: Normal force setpoint [N].
        surface_z_m: Height of the surface top [m].
        speed_mps: Sliding speed [m/s].
    """

    surface: str
    strokes: tuple[Stroke, ...]
    force_n: float
    surface_z_m: float
    speed_mps: float


@dataclass(frozen=True)
class CoveredWipe:
    """A later wipe of a segment: the strokes of its first wipe cover the dirt.

    Attributes:
        by: The dirt whose wipe carries the segment's strokes.
    """

    by: str


def contact_runs(strokes: tuple[Stroke, ...]) -> list[tuple[bool, list[Stroke]]]:
    """Group strokes into alternating (contact, strokes) runs."""
    runs: list[tuple[bool, list[Stroke]]] = []
    for s in strokes:
        if runs and runs[-1][0] == s.contact:
            runs[-1][1].append(s)
        else:
            runs.append((s.contact, [s]))
    return runs


GENTLE_TURN_RAD = math.radians(30.0)
"""A contact stroke turning the sponge by at most this much, slowly enough at
:data:`BEND_SPEED_MPS`, continues the piece before it (:func:`contact_pieces`) [rad]."""

BEND_SPEED_MPS = 0.05
"""A gentle bend continues its piece if the wipe skill can turn it sliding at least this
fast; the skill slows down on that stroke alone (:func:`contact_pieces`) [m/s]."""


def contact_pieces(
    run: list[Stroke], heading_rad: float, bend_speed_mps: float, max_angular_speed_radps: float,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Consecutive contact strokes as (headings (M,), polyline (M, 2)) pieces, one wipe call each.

    A stroke joins the piece before it where it turns the sponge gently: by at most
    :data:`GENTLE_TURN_RAD`, at most ``max_angular_speed_radps`` at ``bend_speed_mps``, and that
    piece itself turns that gently; the wipe skill turns along each segment to its vertex's
    heading (``wipe(rotations=...)``) without stopping at the bend (a path bent around the
    reach's edge came as 14 stops of 2 cm). A sharper turn starts a piece of its own, whose
    one turn the skill paces; strokes after it start the next piece, at its full heading.

    Args:
        run: Contact strokes in order.
        heading_rad: Sponge heading before the first stroke [rad].
        bend_speed_mps: Slowest speed the skill may slide a joined stroke at to turn it (it
            paces each stroke's turn on its own) [m/s].
        max_angular_speed_radps: The wipe skill's angular speed limit [rad/s].

    Returns:
        Per piece the planned heading at each vertex (the first: the heading before it) [rad]
        and the vertices [m].
    """
    pieces: list[tuple[list[float], list[np.ndarray], bool]] = []
    for s in run:
        turn = abs(s.heading_rad - heading_rad)
        gentle = turn <= GENTLE_TURN_RAD and turn * bend_speed_mps <= max_angular_speed_radps * s.length_m
        if pieces and gentle and pieces[-1][2]:
            pieces[-1][0].append(s.heading_rad)
            pieces[-1][1].append(s.end_xy)
        else:
            pieces.append(([heading_rad, s.heading_rad], [s.start_xy, s.end_xy], gentle))
        heading_rad = s.heading_rad
    return [(np.array(h), np.array(p)) for h, p, _ in pieces]


FLIP_IN_AIR_RAD = 0.5 * math.pi
"""A turn before a contact piece larger than this (the other of the two equal headings) is
made in the air above the piece's start, not while sliding [rad]."""


def _half_turn_in_quarters(
    state: RobotState, target: np.ndarray, limit: float
) -> tuple[np.ndarray, np.ndarray]:
    """Two sponge-down rotations that turn the sponge to ``target`` by way of the middle heading.

    A turn of about half a turn has no well-defined shortest way (``move_to``'s geodesic could
    tip the sponge over, or turn the roll joint into its stop): the way round is the one that
    leaves the roll joint (:func:`~tamp_wipe.skills.headings.roll_after_turn`) farther from its
    stops at +-``limit`` [rad].
    """
    now = heading_of(state.tip_rotation)
    d = heading_of(target) - now
    d = math.atan2(math.sin(d), math.cos(d))
    other = d - math.copysign(2.0 * math.pi, d)
    turn = max((d, other), key=lambda t: limit - abs(roll_after_turn(state, t)))
    return sponge_down_rotation(now + 0.5 * turn), target


def _turn_rad(current: np.ndarray, target: np.ndarray) -> float:
    """The size of the heading change from rotation ``current`` to ``target``, at most pi [rad]."""
    d = heading_of(target) - heading_of(current)
    return abs(math.atan2(math.sin(d), math.cos(d)))


def wipe_speed_mps(settings: SolveConfig, surface: str) -> float:
    """The top sliding speed on ``surface``: the loop's, on a plate at most the plate speed [m/s]."""
    if surface == TABLE:
        return settings.wipe_speed_mps
    return min(settings.wipe_speed_mps, settings.plate_wipe_speed_mps)


class Wipe(LoopOperator[WipeGrounding | CoveredWipe]):
    """Follow the segment's strokes while holding the surface's force setpoint.

    It slides over ``action[1]`` on ``action[2]`` (its contact step); its cost is the dirt's
    diameter plus one sponge length (``wipe-cost``, :mod:`tamp_wipe.operators.costs`).
    """

    name = "wipe"

    @classmethod
    def cost_facts(cls, scene: Scene) -> list[str]:
        """``wipe-cost`` of every dirt patch [mm]."""
        return wipe_cost_facts(scene)

    @classmethod
    def action_cost(cls, action: Action, scene: Scene) -> int:
        """The contact travel to wipe ``action[1]`` [mm]."""
        return wipe_cost_mm(scene, action[1])

    @classmethod
    def unworkable(cls, scene: Scene, robot: Any = None) -> dict[str, RefinementFailed]:
        """The patches no flat pose of the sponge's footprint (held by ``robot``) covers any of.

        The reach test of :func:`~tamp_wipe.motion.footprint.patch_reach` (the footprint kept
        off plates on the table), as a yes/no test, screens every dirt once before planning;
        each is named as :func:`~tamp_wipe.operators.contact_plan.check_reach` names it.
        """
        from tamp_wipe.motion.footprint import centre_region, reach_line
        from tamp_wipe.motion.sweep import obstacle_check

        out: dict[str, RefinementFailed] = {}
        surfaces = {d.surface for d in scene.dirt}
        regions = {s: centre_region(scene, s, robot) for s in surfaces}
        blocked = {s: obstacle_check(scene, s) for s in surfaces}
        for d in scene.dirt:
            line = reach_line(d, scene.sponge, regions[d.surface], first=True, blocked=blocked[d.surface])
            if line is None:
                name = d.name
                z = scene.surface_top_z_m(d.surface)
                out[name] = IKFailed(
                    f"{name} at ({d.x_m:.3f}, {d.y_m:.3f}) is out of reach: no flat pose of the sponge's "
                    "footprint covers any of it",
                    info={"dirt": name, "target_position_m": [d.x_m, d.y_m, z], "covered_pct": 0.0},
                )
        return out

    @classmethod
    def contact_step(cls, action: Action) -> ContactStep:
        """Slides over dirt ``action[1]`` on ``action[2]``."""
        return ContactStep(Contact.SLIDE, action[2], action[1])

    def candidates(
        self, action: Action, context: RefineContext
    ) -> Iterator[Refinement[WipeGrounding | CoveredWipe]]:
        """Yield the contact plan (first wipe of a segment) after an IK check of its end.

        The refinement's ``partial`` names the segment's dirt its strokes cover only in part.
        """
        seg = segment_here(context)
        if seg is None or seg.surface != action[2]:
            raise RefinementFailed(f"{' '.join(action)} is not inside contact with {action[2]}")
        if action[1] != seg.dirt[0]:
            yield Refinement(action, CoveredWipe(seg.dirt[0]), summary=f"in the path of {seg.dirt[0]}")
            return
        plan = plan_contact(context, seg)  # its strokes are pulled into reach already
        last = plan.strokes[-1]
        end = np.array([last.end_xy[0], last.end_xy[1], plan.surface_z_m])
        try:
            q = sponge_ik(context, end, last.heading_rad).q
        except IKFailed as exc:
            raise IKFailed(
                f"wipe path on {plan.surface} ends out of reach: {exc}",
                info={**exc.info, "surface": plan.surface},
            ) from None
        grounding = WipeGrounding(
            surface=plan.surface,
            strokes=plan.strokes,
            force_n=plan.window.setpoint_n,
            surface_z_m=plan.surface_z_m,
            speed_mps=wipe_speed_mps(context.settings, plan.surface),
        )
        partial = plan.partial
        part = "".join(f"; {n} covered {100.0 * v:.0f} %" for n, v in partial.items())
        yield Refinement(
            action,
            grounding,
            end_q=q,
            summary=f"{len(plan.strokes)} strokes on {plan.surface} over {', '.join(seg.dirt)}{part}",
            partial=partial,
        )

    def execute(self, refinement: Refinement[WipeGrounding | CoveredWipe], runtime: Runtime) -> Outcome:
        """Wipe the contact runs; lift over the transits between them.

        Each piece is wiped at its planned heading or the equal one half a turn away
        (:func:`~tamp_wipe.skills.headings.reachable_heading`: the nearer, unless it would
        drive the wrist's roll joint into its limit).
        """
        g = refinement.payload
        if isinstance(g, CoveredWipe):
            return Outcome(refinement.action, True, {"covered_by": g.by})
        w, c, z, guard = runtime.world, runtime.controller, g.surface_z_m, runtime.guard
        skills = runtime.settings.skills
        heading = g.strokes[0].heading_rad
        roll_limit = roll_limit_rad(c.robot)
        for contact, run in contact_runs(g.strokes):
            if contact:
                speed, w_max = g.speed_mps, skills.wipe.max_angular_speed_radps
                for headings, poly in contact_pieces(run, heading, min(speed, BEND_SPEED_MPS), w_max):
                    rot = move_rotation(w, poly, float(headings[1]), pressed_on=g.surface,
                                        limit_rad=roll_limit)
                    if _turn_rad(w.robot_state().tip_rotation, rot) > FLIP_IN_AIR_RAD:
                        # The other equal heading (for the wrist's roll joint): a half turn spread
                        # over the piece would spin the sponge while it slides over the dirt
                        # (e2e seed 57, trial 86: one side got 22 % less); turn in the air first.
                        posture = w.robot_state().q.copy()
                        runtime.log(ascend(w, c, TRANSIT_HEIGHT_M, force_n=g.force_n, guard=guard,
                                           **skills.ascend.kwargs()))
                        above = np.array([poly[0][0], poly[0][1], z + TRANSIT_HEIGHT_M])
                        for quarter in _half_turn_in_quarters(w.robot_state(), rot, roll_limit):
                            runtime.log(move_to(w, c, above, quarter, posture_q=posture,
                                                **skills.move_to.kwargs()))
                        runtime.log(descend(w, c, z, g.force_n, surface=g.surface, guard=guard,
                                            **skills.descend.kwargs()))
                    at_vertex = None
                    if len(headings) > 2:  # later vertices: the equal heading that continues the first's
                        h = [heading_of(w.robot_state().tip_rotation), heading_of(rot)]
                        for planned in headings[2:]:
                            h.append(nearest_equal_heading(float(planned), h[-1]))
                        at_vertex = [sponge_down_rotation(x) for x in h]
                    runtime.log(wipe(w, c, poly, g.force_n, speed_mps=speed, guard=guard,
                                     rotation=rot if at_vertex is None else None, rotations=at_vertex,
                                     **skills.wipe.kwargs()))
                heading = run[-1].heading_rad
            else:
                heading = run[-1].heading_rad
                # Rise at the heading the sponge has (turning low could sweep it into a plate
                # beside it), turn on the way at transit height, where nothing is in reach.
                # The null space holds the posture the arm wiped in, as the contact skills do
                # (pulled toward the controller's nominal one, a posture far from it swings
                # the elbow round and drives the wrist's roll joint into its stop).
                runtime.log(ascend(w, c, TRANSIT_HEIGHT_M, force_n=g.force_n, guard=guard,
                                   **skills.ascend.kwargs()))
                posture = w.robot_state().q.copy()
                for s in run:  # every vertex: a transit bent around the reach's edge has several
                    end = s.end_xy
                    turn = move_rotation(w, end, s.heading_rad, limit_rad=roll_limit)
                    runtime.log(move_to(w, c, np.array([end[0], end[1], z + TRANSIT_HEIGHT_M]), turn,
                                        posture_q=posture, **skills.move_to.kwargs()))
                runtime.log(descend(w, c, z, g.force_n, surface=g.surface, guard=guard,
                                    **skills.descend.kwargs()))
        return Outcome(refinement.action, True)
