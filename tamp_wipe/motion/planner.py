"""Collision-free joint-space motion planning with OMPL (2.0 Python bindings).

The state space is R^7 bounded by the joint limits. States are checked by a
:class:`~tamp_wipe.motion.collision.CollisionWorld`; motions by a motion validator that hands
whole segments to :meth:`CollisionWorld.segment_valid` (states ``check_step_rad`` apart,
forward kinematics batched, end first and then in bisection order). The straight segment is
tried first (most free-space moves above a table need nothing else); otherwise RRTConnect
(or another OMPL planner) plans within ``timeout_s``, the path is shortcut, re-checked
segment by segment and densified to ``output_step_rad``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from tamp_wipe.core.errors import InvalidArgument, NoMotionPlan
from tamp_wipe.core.scene import Scene
from tamp_wipe.motion.collision import Box, CollisionConfig, CollisionWorld
from tamp_wipe.motion.timing import TimingConfig, time_parameterize
from tamp_wipe.robots import RobotDescription

PLANNERS = ("RRTConnect", "AORRTC", "PRM")
"""OMPL geometric planners :func:`plan_motion` can use (AORRTC and PRM use the whole
timeout; single-tree RRT and RRT* were too slow here: no path around the tall-box test
obstacle within 2 s)."""

_seeded = False
# OMPL's random generator is process-wide: its seed can only be set before the first draw, so
# the first plan of a process seeds it and later plans continue the same stream.


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Motion planner settings.

    Attributes:
        planner: OMPL planner name (one of :data:`PLANNERS`).
        timeout_s: Planning time limit [s].
        simplify_s: Time budget of path shortcutting, checked between passes (a pass may
            overrun it) [s]; 0 returns the planner's raw path.
        check_step_rad: Largest joint-space step between checked states along a motion
            (Euclidean norm over the joints) [rad]. None: clearance / L, with L the world's
            :attr:`~CollisionWorld.max_point_speed_m_per_rad`, so that no point of the arm
            comes closer than half the clearance to an obstacle between two checks.
        output_step_rad: Largest joint-space step between states of the returned path [rad].
        range_rad: RRT extension length [rad]; 0 lets OMPL choose.
        seed: Seed of OMPL's random numbers, set once per process (by the first plan).
        try_direct: Return the straight segment when it is valid, without planning.
    """

    planner: str = "RRTConnect"
    timeout_s: float = 5.0
    simplify_s: float = 0.5
    check_step_rad: float | None = None
    output_step_rad: float = 0.05
    range_rad: float = 0.0
    seed: int = 0
    try_direct: bool = True

    def __post_init__(self) -> None:
        """Validate the fields."""
        if self.planner not in PLANNERS:
            raise InvalidArgument(
                f"unknown planner {self.planner!r} (available: {', '.join(PLANNERS)})"
            )
        for name in ("timeout_s", "check_step_rad", "output_step_rad"):
            v = getattr(self, name)
            if v is None and name == "check_step_rad":
                continue
            if not (v > 0.0 and math.isfinite(v)):
                raise InvalidArgument(f"PlannerConfig: {name} must be positive, got {v!r}")
        if self.simplify_s < 0.0 or self.range_rad < 0.0:
            raise InvalidArgument("PlannerConfig: simplify_s and range_rad must be >= 0")


class MotionPlan(NamedTuple):
    """A collision-free joint path.

    Every state on the path (not only the sampled ones) keeps at least
    :func:`guaranteed_clearance` from the environment (half the world's clearance with the
    default checking step), and every state the planner checked keeps the full clearance.

    Attributes:
        path: Joint positions (N, n_dof) from start to goal, consecutive states at most
            ``output_step_rad`` apart [rad].
        waypoints: The simplified path's vertices (M, n_dof) [rad] (straight between them).
        length_rad: Joint-space length of the path (sum of Euclidean steps) [rad].
        plan_time_s: Planner time, zero for a direct segment [s].
        simplify_time_s: Simplification time [s].
        total_time_s: Wall time of the call [s].
        planner: ``"direct"`` or the OMPL planner's name.
        checks: Validity queries run by the call (single states plus whole segments).
    """

    path: np.ndarray
    waypoints: np.ndarray
    length_rad: float
    plan_time_s: float
    simplify_time_s: float
    total_time_s: float
    planner: str
    checks: int


def densify(waypoints: np.ndarray, max_step: float) -> np.ndarray:
    """Linear interpolation through ``waypoints`` with steps of at most ``max_step``.

    Args:
        waypoints: (M, n) vertices.
        max_step: Largest Euclidean distance between consecutive output states.

    Returns:
        (N, n) states; the vertices are kept, the first and last exactly.
    """
    waypoints = np.asarray(waypoints, dtype=float)
    out = [waypoints[:1]]
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / max_step))
        s = np.arange(1, n + 1)[:, None] / n
        seg = a + s * (b - a)
        seg[-1] = b
        out.append(seg)
    return np.vstack(out)


def _make_planner(name: str, si: ob.SpaceInformation, range_rad: float):
    planner = getattr(og, name)(si)
    if range_rad > 0.0 and hasattr(planner, "setRange"):
        planner.setRange(range_rad)
    return planner


class _Counter:
    """Validity callable for OMPL (one state) that counts its calls."""

    __slots__ = ("world", "allow", "n", "calls")

    def __init__(self, world: CollisionWorld, allow: bool, n: int):
        self.world, self.allow, self.n, self.calls = world, allow, n, 0

    def __call__(self, state) -> bool:
        self.calls += 1
        return self.world.is_valid(_to_array(state, self.n), allow_sponge_contact=self.allow)


class _SegmentValidator(ob.MotionValidator):
    """OMPL motion validator: the world's batched segment check at a fixed joint step.

    Only the two-state ``checkMotion`` is provided, which the planners of :data:`PLANNERS`
    and the path simplifier use; planners that need the last valid state are not offered.
    """

    def __init__(self, si: ob.SpaceInformation, check: _Counter, step: float):
        super().__init__(si)
        self.check, self.step = check, step

    def checkMotion(self, s1, s2, *rest) -> bool:  # noqa: N802 (OMPL's name)
        """Whether the straight motion s1 -> s2 is valid (s1 itself is assumed valid)."""
        if rest:
            raise NotImplementedError("checkMotion with a last-valid state is not supported")
        self.check.calls += 1
        n = self.check.n
        return self.check.world.segment_valid(
            _to_array(s1, n), _to_array(s2, n), self.step, self.check.allow
        )


def _to_array(state, n: int) -> np.ndarray:
    return np.fromiter((state[i] for i in range(n)), dtype=float, count=n)


def _segment_valid(check: _Counter, a: np.ndarray, b: np.ndarray, step: float) -> bool:
    """Whether every state on the segment a-b, ``step`` apart, is valid (a excluded)."""
    check.calls += 1
    return check.world.segment_valid(a, b, step, check.allow)


def plan_motion(
    world: CollisionWorld,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    config: PlannerConfig | None = None,
    *,
    allow_sponge_contact: bool = False,
) -> MotionPlan:
    """Plan a collision-free joint path from ``q_start`` to ``q_goal``.

    Args:
        world: Collision world of the scene.
        q_start: Start configuration (n_dof,) [rad].
        q_goal: Goal configuration (n_dof,) [rad].
        config: Planner settings; default :class:`PlannerConfig`.
        allow_sponge_contact: Let the sponge touch the environment along the path.

    Returns:
        The plan.

    Raises:
        NoMotionPlan: The start or goal is in collision or outside the joint limits, or no
            path was found within the time limit (info: which, colliding pairs, planner
            status, times).
        InvalidArgument: Configurations of the wrong size.
    """
    global _seeded
    cfg = config if config is not None else PlannerConfig()
    t0 = time.perf_counter()
    chain = world.chain
    n = chain.n_dof
    qs = _config(q_start, n, "q_start")
    qg = _config(q_goal, n, "q_goal")
    check = _Counter(world, allow_sponge_contact, n)
    step = check_step(world, cfg)
    for label, q in (("start", qs), ("goal", qg)):
        check.calls += 1
        if not world.is_valid(q, allow_sponge_contact=allow_sponge_contact):
            pairs = world.colliding_pairs(q, allow_sponge_contact)
            outside = bool(np.any(q < chain.lower_rad) or np.any(q > chain.upper_rad))
            why = "outside the joint limits" if outside else "in collision"
            raise NoMotionPlan(
                f"{label} configuration is {why}"
                + (f" ({', '.join(f'{a}-{b}' for a, b in pairs)})" if pairs else ""),
                info={
                    "reason": f"invalid_{label}",
                    "q": q.tolist(),
                    "colliding_pairs": pairs,
                    "outside_limits": outside,
                },
            )
    if cfg.try_direct and _segment_valid(check, qs, qg, step):
        wps = np.vstack((qs, qg))
        path = densify(wps, cfg.output_step_rad)
        return MotionPlan(
            path, wps, _length(path), 0.0, 0.0, time.perf_counter() - t0, "direct", check.calls
        )

    ou.setLogLevel(ou.LOG_NONE)
    if not _seeded:
        ou.RNG.setSeed(int(cfg.seed))
        _seeded = True
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i in range(n):
        bounds.setLow(i, float(chain.lower_rad[i]))
        bounds.setHigh(i, float(chain.upper_rad[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(check)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(step / space.getMaximumExtent())
    validator = _SegmentValidator(si, check, step)
    si.setMotionValidator(validator)
    start, goal = space.allocState(), space.allocState()
    for i in range(n):
        start[i] = float(qs[i])
        goal[i] = float(qg[i])
    ss.setStartAndGoalStates(start, goal)
    ss.setPlanner(_make_planner(cfg.planner, si, cfg.range_rad))
    t_plan = time.perf_counter()
    status = ss.solve(cfg.timeout_s)
    plan_time = time.perf_counter() - t_plan
    if not ss.haveExactSolutionPath():
        raise NoMotionPlan(
            f"{cfg.planner} found no path in {cfg.timeout_s:g} s ({status})",
            info={
                "reason": "no_path",
                "status": str(status),
                "planner": cfg.planner,
                "plan_time_s": plan_time,
                "checks": check.calls,
                "q_start": qs.tolist(),
                "q_goal": qg.tolist(),
            },
        )
    t_simp = time.perf_counter()
    sol = ss.getSolutionPath()
    raw = _waypoints(sol, n, qs, qg)
    wps = raw
    if cfg.simplify_s > 0.0:
        _simplify(og.PathSimplifier(si), sol, cfg.simplify_s)
        wps = _waypoints(sol, n, qs, qg)
    simplify_time = time.perf_counter() - t_simp
    # Re-check the path on its own segments' grids against the guaranteed clearance. Every
    # state of the path lies within step / 2 of a state the planner checked with the full
    # clearance c (a shortcut that splits a checked motion puts its grid between the checked
    # states), so it keeps c - L step / 2 (c / 2 with the default step). Should that fail,
    # fall back to the raw planner path, whose segments are the motions the planner checked.
    relaxed = _Counter(world.with_clearance(guaranteed_clearance(world, step)), check.allow, n)
    if not _path_valid(relaxed, wps, step):
        wps = raw
        if not _path_valid(relaxed, wps, step):
            raise NoMotionPlan(
                f"{cfg.planner} returned a path with an invalid segment",
                info={"reason": "invalid_path", "planner": cfg.planner, "waypoints": wps.tolist()},
            )
    path = densify(wps, cfg.output_step_rad)
    return MotionPlan(
        path,
        wps,
        _length(path),
        plan_time,
        simplify_time,
        time.perf_counter() - t0,
        cfg.planner,
        check.calls + relaxed.calls,
    )


def _waypoints(sol: og.PathGeometric, n: int, qs: np.ndarray, qg: np.ndarray) -> np.ndarray:
    wps = np.array([_to_array(sol.getState(k), n) for k in range(sol.getStateCount())])
    wps[0], wps[-1] = qs, qg
    return wps


def _path_valid(check: _Counter, wps: np.ndarray, step: float) -> bool:
    return all(_segment_valid(check, a, b, step) for a, b in zip(wps[:-1], wps[1:], strict=True))


def _simplify(ps: og.PathSimplifier, path: og.PathGeometric, budget_s: float) -> None:
    """Shorten the path: rope and partial shortcuts until no gain or the budget is spent.

    (OMPL's full ``simplify`` adds B-spline smoothing, which needs many more checks: on the
    tall-box test it took 3x longer and left 1.6x longer paths than this within 0.3 s.)
    """
    t_end = time.perf_counter() + budget_s
    for _ in range(3):
        changed = ps.ropeShortcutPath(path)
        changed = ps.partialShortcutPath(path) or changed
        if not changed or time.perf_counter() > t_end:
            break
    ps.reduceVertices(path)
    ps.collapseCloseVertices(path)


def check_step(world: CollisionWorld, config: PlannerConfig) -> float:
    """Joint-space checking step used for ``world`` under ``config`` [rad]."""
    if config.check_step_rad is not None:
        return config.check_step_rad
    c = world.config.clearance_m
    if c <= 0.0:
        return 0.005
    return min(0.02, max(0.001, c / world.max_point_speed_m_per_rad))


def guaranteed_clearance(world: CollisionWorld, step_rad: float) -> float:
    """Clearance kept by every state of a planned path: c - L * step / 2, at least 0 [m]."""
    return max(0.0, world.config.clearance_m - 0.5 * world.max_point_speed_m_per_rad * step_rad)


def _config(q: np.ndarray, n: int, name: str) -> np.ndarray:
    v = np.asarray(q, dtype=float).reshape(-1)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise InvalidArgument(f"{name} must be {n} finite joint positions, got shape {v.shape}")
    return v


def _length(path: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


class TimedMotion(NamedTuple):
    """A planned path and its time parameterization, ready for joint-trajectory tracking.

    Attributes:
        t_s: Sample times (T,) [s].
        q: Joint positions (T, n_dof) [rad].
        dq: Joint velocities (T, n_dof) [rad/s].
        ddq: Joint accelerations (T, n_dof) [rad/s^2].
        plan: The geometric plan the trajectory follows.
    """

    t_s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    plan: MotionPlan

    @property
    def duration_s(self) -> float:
        """Trajectory duration [s]."""
        return float(self.t_s[-1])


class MotionPlanner:
    """Plans and times free-space moves in one collision world.

    Args:
        world: Collision world of the scene.
        config: Planner settings.
        timing: Time-parameterization settings (limits: the world's robot's).
    """

    def __init__(
        self,
        world: CollisionWorld,
        config: PlannerConfig | None = None,
        timing: TimingConfig | None = None,
    ) -> None:
        self.world = world
        self.config = config if config is not None else PlannerConfig()
        self.timing = timing if timing is not None else TimingConfig()

    @classmethod
    def for_scene(
        cls,
        scene: Scene,
        obstacles: Sequence[Box] = (),
        *,
        seed: int = 0,
        collision: CollisionConfig | None = None,
        config: PlannerConfig | None = None,
        timing: TimingConfig | None = None,
        robot: RobotDescription | None = None,
    ) -> MotionPlanner:
        """A planner for ``scene`` (table, plates) plus extra boxes.

        Args:
            scene: The scene.
            obstacles: Extra axis-aligned boxes.
            seed: OMPL seed (overrides ``config.seed``; used by the process's first plan).
            collision: Clearance and checks; default :class:`CollisionConfig`.
            config: Planner settings.
            timing: Time-parameterization settings.
            robot: The arm (default :func:`~tamp_wipe.robots.default_robot`).
        """
        cfg = replace(config if config is not None else PlannerConfig(), seed=int(seed))
        return cls(CollisionWorld(scene, obstacles, collision, robot), cfg, timing)

    def plan(
        self, q_start: np.ndarray, q_goal: np.ndarray, *, allow_sponge_contact: bool = False
    ) -> TimedMotion:
        """Plan a collision-free path from ``q_start`` to ``q_goal`` and time it.

        Raises:
            NoMotionPlan: See :func:`plan_motion`.
        """
        plan = plan_motion(
            self.world, q_start, q_goal, self.config, allow_sponge_contact=allow_sponge_contact
        )
        traj = time_parameterize(plan.waypoints, self.timing, robot=self.world.robot)
        return TimedMotion(traj.t_s, traj.q, traj.dq, traj.ddq, plan)
