"""State shared by the operators while a plan is refined and executed."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tamp_wipe.core.errors import IKFailed
from tamp_wipe.core.operators import Action
from tamp_wipe.core.scene import DirtPatch, Scene
from tamp_wipe.loop.contact_plan import ContactPlan, build_contact_plan, clear_of_obstacles
from tamp_wipe.loop.segments import ContactSegment, contact_segments, next_segment, segment_of
from tamp_wipe.loop.strokes import Stroke, tangential_heading
from tamp_wipe.motion.ik import IKResult, IKSolver, default_solver, sponge_down_rotation
from tamp_wipe.wipepath import WipePathConfig

TRANSIT_HEIGHT_M = 0.03
"""Lift of the sponge for a transit within a contact segment (over a plate rim) [m]."""

HEADING_RAD = math.pi
"""Sponge heading a segment starts from: its x axis along world -x, as in the nominal posture."""

REACH_BISECTIONS = 8
"""Bisection steps when pulling a stroke end back into the arm's reach."""


@dataclass
class RefineContext:
    """What the operators read and update while refining a plan.

    Attributes:
        scene: The scene planned for (the perceived one in the closed loop).
        actions: The symbolic plan.
        q: The arm's configuration before the action being refined [rad].
        formulation: Wipe-path formulation.
        wipe_config: Wipe-path settings.
        ik: The IK solver.
        motion: Free-space motion planner (OMPL), or None for Cartesian moves.
        seed: Seed of the randomised parts.
        wipe_speed_mps: Sliding speed of the sponge in contact [m/s].
        index: Index of the action being refined.
        timing_s: Accumulated wall time per stage: ``ik``, ``motion_planning``, ``wipe_path``.
        ik_times_s: Wall time of each IK call [s].
        motion_times_s: Wall time of each motion-planner call [s].
    """

    scene: Scene
    actions: tuple[Action, ...]
    q: np.ndarray
    formulation: str = "ordered"
    wipe_config: WipePathConfig | None = None
    ik: IKSolver = field(default_factory=default_solver)
    motion: Any = None
    seed: int = 0
    wipe_speed_mps: float = 0.1
    index: int = 0
    timing_s: dict[str, float] = field(
        default_factory=lambda: {"ik": 0.0, "motion_planning": 0.0, "wipe_path": 0.0}
    )
    ik_times_s: list[float] = field(default_factory=list)
    motion_times_s: list[float] = field(default_factory=list)
    _segments: tuple[ContactSegment, ...] = ()
    _plans: dict[int, ContactPlan] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Split the plan into contact segments."""
        self._segments = contact_segments(self.actions)

    @property
    def segments(self) -> tuple[ContactSegment, ...]:
        """The plan's contact segments."""
        return self._segments

    def segment_here(self) -> ContactSegment | None:
        """The segment the current action belongs to (descend, wipe or ascend)."""
        return segment_of(self._segments, self.index)

    def segment_ahead(self) -> ContactSegment | None:
        """The segment the current approach leads to."""
        return next_segment(self._segments, self.index)

    def dirt(self, name: str) -> DirtPatch:
        """The dirt patch called ``name``."""
        return next(d for d in self.scene.dirt if d.name == name)

    @staticmethod
    def rotation(heading_rad: float = HEADING_RAD) -> np.ndarray:
        """Tool orientation over and on surfaces: sponge down, x axis at ``heading_rad``."""
        return sponge_down_rotation(heading_rad)

    def contact_plan(self, segment: ContactSegment) -> ContactPlan:
        """The (cached) contact plan of a segment; every dirt is checked for reach first.

        Raises:
            IKFailed: A dirt centre cannot be reached with the sponge flat on the surface
                (``info["dirt"]`` names it).
            ForceWindowEmpty, WipePathFailed: From :func:`build_contact_plan`.
        """
        if segment.descend_index in self._plans:
            return self._plans[segment.descend_index]
        dirt = tuple(self.dirt(n) for n in segment.dirt)
        z = self.scene.surface_top_z_m(segment.surface)
        for d in dirt:
            try:
                heading = tangential_heading(d.x_m, d.y_m, HEADING_RAD)
                self.solve_ik(np.array([d.x_m, d.y_m, z]), heading_rad=heading)
            except IKFailed as exc:
                raise IKFailed(
                    f"{d.name} at ({d.x_m:.3f}, {d.y_m:.3f}) is out of reach: {exc}",
                    info={**exc.info, "dirt": d.name},
                ) from None
        t0 = time.perf_counter()
        plan = build_contact_plan(
            self.scene,
            segment.surface,
            dirt,
            formulation=self.formulation,
            config=self.wipe_config,
            start_heading_rad=HEADING_RAD,
            seed=self.seed,
        )
        self.timing_s["wipe_path"] += time.perf_counter() - t0
        # Pulling vertices into reach can move the sponge near a plate: check clearance again.
        strokes = clear_of_obstacles(list(self._within_reach(plan, dirt)), self.scene, segment.surface)
        plan = plan._replace(strokes=tuple(strokes) or plan.strokes[:1])
        self._plans[segment.descend_index] = plan
        return plan

    def _within_reach(self, plan: ContactPlan, dirt: tuple[DirtPatch, ...]) -> tuple[Stroke, ...]:
        """The plan's strokes with every unreachable vertex pulled back into reach.

        A vertex the arm cannot reach (sponge flat, at its heading) moves toward the nearest
        dirt centre by bisection, so strokes near the edge of the reach get shorter.
        """
        strokes = list(plan.strokes)
        verts = [strokes[0].start_xy] + [s.end_xy for s in strokes]
        heads = [strokes[0].heading_rad] + [s.heading_rad for s in strokes]
        lift = [strokes[0].contact] + [s.contact for s in strokes]
        centres = np.array([(d.x_m, d.y_m) for d in dirt])
        q = self.q
        for k, (v, h) in enumerate(zip(verts, heads, strict=True)):
            z = plan.surface_z_m + (0.0 if lift[k] else TRANSIT_HEIGHT_M)
            try:
                q = self.solve_ik(np.array([v[0], v[1], z]), q_init=q, heading_rad=h).q
                continue
            except IKFailed:
                pass
            anchor = centres[int(np.argmin(np.linalg.norm(centres - v, axis=1)))]
            good, bad = anchor, v
            q_good = self.solve_ik(np.array([*anchor, z]), q_init=q, heading_rad=h).q
            for _ in range(REACH_BISECTIONS):
                mid = 0.5 * (good + bad)
                try:
                    q_good = self.solve_ik(np.array([*mid, z]), q_init=q_good, heading_rad=h).q
                    good = mid
                except IKFailed:
                    bad = mid
            verts[k], q = good, q_good
        out = [s._replace(start_xy=verts[i], end_xy=verts[i + 1]) for i, s in enumerate(strokes)]
        return tuple(s for s in out if s.length_m > 1e-6) or (out[0],)

    def solve_ik(
        self, position_m: np.ndarray, q_init: np.ndarray | None = None, heading_rad: float = HEADING_RAD
    ) -> IKResult:
        """IK for the sponge at ``position_m``, flat, x axis at ``heading_rad`` (timed).

        Raises:
            IKFailed: No solution within the solver's tolerances.
        """
        with self._timed("ik", self.ik_times_s):
            return self.ik.solve(
                position_m, self.rotation(heading_rad), self.q if q_init is None else q_init
            )

    @contextmanager
    def _timed(self, stage: str, log: list[float]) -> Iterator[None]:
        t0 = time.perf_counter()
        try:
            yield
        finally:
            dt = time.perf_counter() - t0
            self.timing_s[stage] += dt
            log.append(dt)

    def timed_motion(self) -> Any:
        """Context manager timing one motion-planner call."""
        return self._timed("motion_planning", self.motion_times_s)
